// plumb.calibrate, plumb.Calibration, plumb.CalibrationResult, plumb.load_calibration.

#include <fmt/format.h>

#include "bindings.hpp"
#include "options.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/core/units.hpp"
#include "plumb/formats/json.hpp"
#include "plumb/formats/load_calibration.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/memory_log.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/report/calibration_summary.hpp"
#include "plumb/report/html_report.hpp"

namespace plumb::python {
namespace {

// What plumb.calibrate takes: the pipeline's options and the summary's.
struct CalibrateOptions {
  calib::CalibrationOptions calib;
  report::SummaryOptions summary;
  std::optional<models::ImuCalibration> accel_from;
  std::string accel_from_name;
  bool gyro_bias_given = false;  // gyro_bias passed: the bias is as given, whatever gyro_model
};

struct Result {
  std::shared_ptr<io::ImuLog> log;
  calib::CalibrationResult result;
  std::string summary;
};

py::object none_or(const std::optional<double>& v) {
  return v ? py::object(py::float_(*v)) : py::object(py::none());
}

std::string fspath(const py::handle& p) {
  return py::str(py::module_::import("os").attr("fspath")(p)).cast<std::string>();
}

using Opt = Option<CalibrateOptions>;

std::vector<Opt> accel_options() {
  return {
      {"output_units",
       "units of the calibrated acceleration: 'g' or 'm/s^2' (None: input units, g for counts)",
       [](const CalibrateOptions& o) -> py::object {
         const auto& u = o.calib.accel.output_units;
         return u ? py::object(py::str(std::string(to_string(*u)))) : py::object(py::none());
       },
       [](CalibrateOptions& o, const py::handle& v) {
         if (v.is_none()) return o.calib.accel.output_units.reset();
         o.calib.accel.output_units = *parse_accel_units(choice(v, "output_units", {"g", "m/s^2"}));
       }},
      {"gravity", "|g| in the output units (0: 1 g or 9.80665 m/s^2)",
       [](const CalibrateOptions& o) { return py::object(py::float_(o.calib.accel.gravity)); },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.accel.gravity = v.is_none() ? 0.0 : v.cast<double>();
       }},
      {"threshold", "still threshold, x the still start's variance (None: chosen by a sweep)",
       [](const CalibrateOptions& o) { return none_or(o.calib.accel.threshold_factor); },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.accel.threshold_factor =
             v.is_none() ? std::nullopt : std::optional<double>(v.cast<double>());
       }},
      {"window", "variance window [s]",
       [](const CalibrateOptions& o) {
         return py::object(py::float_(o.calib.accel.detector.window_s));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.accel.detector.window_s = v.cast<double>();
       }},
      {"min_pose", "shortest still pose kept [s]",
       [](const CalibrateOptions& o) {
         return py::object(py::float_(o.calib.accel.detector.min_pose_s));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.accel.detector.min_pose_s = v.cast<double>();
       }},
      {"min_still_start", "shortest still start [s]",
       [](const CalibrateOptions& o) {
         return py::object(py::float_(o.calib.accel.detector.min_still_start_s));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.accel.detector.min_still_start_s = v.cast<double>();
       }},
      {"acc_model",
       "accelerometer model: 'linear' (bias, scale, non-orthogonality: T*S*(raw - b)), "
       "'quadratic', 'asymmetric', 'temperature' (needs temp), or 'auto' (chosen by "
       "leave-one-pose-out cross-validation)",
       [](const CalibrateOptions& o) {
         const auto& a = o.calib.accel;
         return py::object(py::str(a.choose_model ? std::string("auto")
                                                  : std::string(models::to_string(a.fit.model))));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         const std::string s = choice(
             v, "acc_model", {"linear", "seed9", "quadratic", "asymmetric", "temperature", "auto"});
         o.calib.accel.choose_model = s == "auto";
         if (s != "auto") o.calib.accel.fit.model = *models::parse_accel_model_kind(s);
       }},
      {"acc_data",
       "accelerometer data: 'poses' (still poses), 'tumble' (the quasi-static samples of a slow "
       "motion), 'both', or 'auto' (poses, joined by the motion when it predicts held-out poses "
       "better; the tumble when there are no usable poses)",
       [](const CalibrateOptions& o) {
         return py::object(py::str(std::string(calib::to_string(o.calib.accel.data))));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.accel.data =
             calib::parse_accel_data(choice(v, "acc_data", {"poses", "tumble", "both", "auto"}));
       }},
      {"accel_from",
       "use this accelerometer calibration instead of fitting one: a Calibration, or a file "
       "(plumb YAML or imu_tk .calib)",
       [](const CalibrateOptions&) { return py::object(py::none()); },
       [](CalibrateOptions& o, const py::handle& v) {
         if (v.is_none()) return o.accel_from.reset();
         if (py::isinstance<Calibration>(v)) {
           o.accel_from = v.cast<Calibration&>().cal;
           o.accel_from_name = "the calibration given";
         } else {
           o.accel_from_name = fspath(v);
           o.accel_from = formats::load_calibration(o.accel_from_name);
         }
         if (!o.accel_from->accelerometer)
           throw InputError(fmt::format("{}: no accelerometer block", o.accel_from_name));
       }},
      {"no_accel",
       "do not calibrate the accelerometer (nor the gyroscope, which needs it): the "
       "magnetometer alone, in its own frame",
       [](const CalibrateOptions& o) { return py::object(py::bool_(!o.calib.calibrate_accel)); },
       [](CalibrateOptions& o, const py::handle& v) { o.calib.calibrate_accel = !v.cast<bool>(); }},
  };
}

std::vector<Opt> gyro_mag_options() {
  using Loss = calib::MagCalibrationOptions::Loss;
  return {
      {"gyro_output_units", "units of the calibrated rate: 'rad/s' or 'deg/s'",
       [](const CalibrateOptions& o) {
         return py::object(py::str(std::string(to_string(o.calib.gyro.output_units))));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.gyro.output_units =
             *parse_gyro_units(choice(v, "gyro_output_units", {"rad/s", "deg/s"}));
       }},
      {"gyro_model",
       "gyro model: 'matrix' (M*(raw - b)), 'g-sensitive' (also - G*a, G from the still poses) "
       "or 'auto' (the one that predicts each motion best from the fit made without it)",
       [](const CalibrateOptions& o) {
         const auto& g = o.calib.gyro;
         return py::object(py::str(g.choose_model && g.choice.vary_g_sensitivity ? "auto"
                                   : g.g_sensitive                               ? "g-sensitive"
                                                                                 : "matrix"));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         const std::string s = choice(v, "gyro_model", {"auto", "matrix", "seed", "g-sensitive"});
         o.calib.gyro.choose_model = true;
         o.calib.gyro.choice.vary_g_sensitivity = s == "auto";
         o.calib.gyro.g_sensitive = s == "g-sensitive";
       }},
      {"gyro_bias",
       "gyro bias: 'still' (mean of the still start), 'fit' (refined with the motions), "
       "'temperature' (linear in temperature; needs temp) or 'auto' (still or fit, chosen by "
       "held-out motions; the default with gyro_model='auto', else still)",
       [](const CalibrateOptions& o) {
         const auto& g = o.calib.gyro;
         return py::object(py::str(g.choose_model && g.choice.vary_bias ? "auto"
                                   : g.fit_bias                         ? "fit"
                                   : g.bias_temperature                 ? "temperature"
                                                                        : "still"));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         const std::string s = choice(v, "gyro_bias", {"auto", "still", "fit", "temperature"});
         o.gyro_bias_given = true;
         o.calib.gyro.choice.vary_bias = s == "auto";
         o.calib.gyro.fit_bias = s == "fit";
         o.calib.gyro.bias_temperature = s == "temperature";
       }},
      {"field_norm", "magnetometer: |calibrated field|, e.g. the local field strength in uT",
       [](const CalibrateOptions& o) { return py::object(py::float_(o.calib.mag.field_norm)); },
       [](CalibrateOptions& o, const py::handle& v) { o.calib.mag.field_norm = v.cast<double>(); }},
      {"mag_robust", "magnetometer: robust loss, 'huber', 'cauchy' or 'none'",
       [](const CalibrateOptions& o) {
         const Loss l = o.calib.mag.loss;
         return py::object(py::str(l == Loss::kHuber    ? "huber"
                                   : l == Loss::kCauchy ? "cauchy"
                                                        : "none"));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         const std::string s = choice(v, "mag_robust", {"huber", "cauchy", "none"});
         o.calib.mag.loss = s == "huber"    ? Loss::kHuber
                            : s == "cauchy" ? Loss::kCauchy
                                            : Loss::kNone;
       }},
      {"mag_robust_threshold",
       "magnetometer: spike threshold, x the residuals' robust standard deviation",
       [](const CalibrateOptions& o) {
         return py::object(py::float_(o.calib.mag.robust_threshold_sigmas));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.mag.robust_threshold_sigmas = v.cast<double>();
       }},
      {"mag_align_tolerance",
       "magnetometer alignment without still poses: use samples with | |a| - g | below this "
       "fraction of g",
       [](const CalibrateOptions& o) {
         return py::object(py::float_(o.calib.mag.align_gravity_tolerance));
       },
       [](CalibrateOptions& o, const py::handle& v) {
         o.calib.mag.align_gravity_tolerance = v.cast<double>();
       }},
      {"mag_no_align", "keep the magnetometer in its own frame (no alignment to the accelerometer)",
       [](const CalibrateOptions& o) { return py::object(py::bool_(!o.calib.align_mag)); },
       [](CalibrateOptions& o, const py::handle& v) { o.calib.align_mag = !v.cast<bool>(); }},
      {"no_gyro", "do not calibrate the gyroscope",
       [](const CalibrateOptions& o) { return py::object(py::bool_(!o.calib.calibrate_gyro)); },
       [](CalibrateOptions& o, const py::handle& v) { o.calib.calibrate_gyro = !v.cast<bool>(); }},
      {"no_mag", "do not calibrate the magnetometer",
       [](const CalibrateOptions& o) { return py::object(py::bool_(!o.calib.calibrate_mag)); },
       [](CalibrateOptions& o, const py::handle& v) { o.calib.calibrate_mag = !v.cast<bool>(); }},
      {"poses", "the summary lists the residual of every pose",
       [](const CalibrateOptions& o) { return py::object(py::bool_(o.summary.show_poses)); },
       [](CalibrateOptions& o, const py::handle& v) { o.summary.show_poses = v.cast<bool>(); }},
      {"motions", "the summary lists the residual of every motion",
       [](const CalibrateOptions& o) { return py::object(py::bool_(o.summary.show_motions)); },
       [](CalibrateOptions& o, const py::handle& v) { o.summary.show_motions = v.cast<bool>(); }},
      {"quiet", "the summary leaves out the threshold sweep's table (the CLI's -q)",
       [](const CalibrateOptions& o) { return py::object(py::bool_(o.summary.quiet)); },
       [](CalibrateOptions& o, const py::handle& v) { o.summary.quiet = v.cast<bool>(); }},
  };
}

const std::vector<Opt>& calibrate_options() {
  static const std::vector<Opt> all = [] {
    std::vector<Opt> v = accel_options();
    for (auto& o : gyro_mag_options()) v.push_back(std::move(o));
    return v;
  }();
  return all;
}

Result calibrate(const py::object& log_or_path, const py::kwargs& kwargs) {
  CalibrateOptions o = apply_kwargs(calibrate_options(), kwargs, "calibrate");
  // An explicit gyro model without gyro_bias keeps the still start's bias, as the CLI does.
  if (!o.gyro_bias_given && !o.calib.gyro.choice.vary_g_sensitivity)
    o.calib.gyro.choice.vary_bias = false;
  if (o.accel_from) {
    o.calib.accel_model_given = o.accel_from->accelerometer->model;
    o.summary.accel_given_by = o.accel_from_name;
  }
  Result r;
  r.log = log_of(log_or_path);
  py::gil_scoped_release release;
  r.result = calib::calibrate(*r.log, o.calib);
  r.summary = fmt::format("plumb {} calibrate\n{}", PLUMB_VERSION,
                          report::calibration_summary(*r.log, r.result, o.summary));
  return r;
}

Log apply(const Calibration& c, const py::object& log_or_path) {
  auto in = log_of(log_or_path);
  py::gil_scoped_release release;
  return Log{std::make_shared<io::ImuLog>(io::apply_calibration(c.cal, *in))};
}

report::ReportData report_of(const Result& r) {
  report::ReportOptions ro;
  ro.command = "plumb.calibrate(" + r.log->source + ")";
  return report::calibration_report(*r.log, r.result, ro);
}

}  // namespace

void bind_calibration(py::module_& m) {
  py::class_<Calibration>(m, "Calibration",
                          "The calibration of one IMU: a block per sensor (accelerometer, "
                          "gyroscope, magnetometer; None when absent), each with its model, its "
                          "1-sigma and the figures of its fit.")
      .def(
          "to_json", [](const Calibration& c) { return formats::to_json(c.cal); },
          "The calibration as JSON text: the calibration file's keys, every number at full "
          "precision.")
      .def(
          "to_yaml", [](const Calibration& c) { return io::to_yaml(c.cal); },
          "The calibration file's text (plumb-calibration/1 YAML), as save() writes it.")
      .def(
          "save",
          [](const Calibration& c, const py::object& path) {
            const std::string p = fspath(path);
            py::gil_scoped_release release;
            io::write_calibration(c.cal, p);
          },
          py::arg("path"),
          "Writes the calibration file (YAML) to path atomically: a complete file or none.")
      .def("apply", &apply, py::arg("log"),
           "The log (a Log or a path) with every sensor this calibration has a block for "
           "corrected (output units), everything else as it was: a new Log.")
      .def_property_readonly(
          "generator", [](const Calibration& c) { return c.cal.generator; },
          "What wrote it, e.g. 'plumb 0.2.0'.");

  m.def(
      "load_calibration",
      [](const py::object& spec) {
        const std::string s = fspath(spec);
        py::gil_scoped_release release;
        return Calibration{formats::load_calibration(s)};
      },
      py::arg("path"),
      "Reads a calibration: a plumb YAML file, or imu_tk's 'ACC.calib' / 'ACC.calib,GYRO.calib' "
      "(raw counts in, m/s^2 and rad/s out).");

  py::class_<Result>(m, "CalibrationResult",
                     "What plumb.calibrate found: the calibration, the summary the CLI prints, "
                     "the decisions and warnings, and the report.")
      .def_property_readonly(
          "summary", [](const Result& r) { return r.summary; },
          "The text `plumb calibrate` prints for the same log and options.")
      .def_property_readonly(
          "calibration", [](const Result& r) { return Calibration{r.result.calibration}; },
          "The calibration (plumb.Calibration).")
      .def_property_readonly(
          "notes", [](const Result& r) { return messages(r.result.diagnostics, Severity::kNote); },
          "Decisions taken on the way (units detected, threshold chosen), one line each.")
      .def_property_readonly(
          "warnings",
          [](const Result& r) { return messages(r.result.diagnostics, Severity::kWarning); },
          "What the user should know about the fits, one line each.")
      .def_property_readonly(
          "log", [](const Result& r) { return Log{r.log}; }, "The log that was calibrated.")
      .def(
          "report_html",
          [](const Result& r) {
            const report::ReportData data = report_of(r);
            py::gil_scoped_release release;
            return report::render_html(data);
          },
          "The calibration report (`plumb calibrate --report`): one self-contained HTML "
          "document with its plots.")
      .def(
          "save_report",
          [](const Result& r, const py::object& path) {
            const std::string p = fspath(path);
            const report::ReportData data = report_of(r);
            py::gil_scoped_release release;
            report::write_html_report(p, data, {r.log->source});
          },
          py::arg("path"), "Writes the calibration report (HTML) to path atomically.");

  m.def("calibrate", &calibrate, py::arg("log"),
        "Calibrates every sensor of a log (a plumb.Log or a path); keyword options as the "
        "CLI's flags. See plumb.calibrate's docstring for the list.");
  m.def(
      "_calibrate_options", [] { return describe(calibrate_options()); },
      "[(name, default, description)] of calibrate's keyword options.");
}

}  // namespace plumb::python
