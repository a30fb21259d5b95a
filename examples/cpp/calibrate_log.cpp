// Calibrate an IMU log from C++: read it, calibrate every sensor it holds, write the
// calibration file, and read it back to correct one reading.
//
//   calibrate_log LOG CALIB.yaml

#include <cstdio>
#include <plumb/plumb.hpp>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s LOG CALIB.yaml\n", argv[0]);
    return 1;
  }
  try {
    const plumb::ImuLog log = plumb::read_log(argv[1]);
    const plumb::CalibrationResult result = plumb::calibrate(log);
    plumb::write_calibration(result.calibration, argv[2]);

    // What the CLI prints, from the same result.
    std::fputs(plumb::report::calibration_summary(log, result).c_str(), stdout);

    // The calibration as a value: correct the first accelerometer sample with it.
    const plumb::ImuCalibration calibration = plumb::load_calibration(argv[2]);
    if (calibration.accelerometer && log.has_accel()) {
      const double temp_c = log.has_temp() ? log.temp_c.front() : plumb::kNoTemperature;
      const Eigen::Vector3d a =
          calibration.accelerometer->model.apply(log.accel_raw.front(), temp_c);
      std::printf("first sample calibrated: (%.5f, %.5f, %.5f) %s, |a| = %.5f\n", a.x(), a.y(),
                  a.z(), plumb::to_string(calibration.accelerometer->model.output_units).data(),
                  a.norm());
    }
  } catch (const plumb::InputError& e) {
    std::fprintf(stderr, "bad input: %s\n", e.what());
    return 2;
  } catch (const plumb::DataError& e) {
    std::fprintf(stderr, "the data cannot support the calibration: %s\n", e.what());
    return 3;
  }
  return 0;
}
