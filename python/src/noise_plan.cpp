// plumb.noise (the streamed noise analysis of a log in memory or on disk) and plumb.plan.

#include <fmt/format.h>

#include "bindings.hpp"
#include "options.hpp"
#include "plumb/core/units.hpp"
#include "plumb/formats/kalibr.hpp"
#include "plumb/formats/load_calibration.hpp"
#include "plumb/io/log_rows.hpp"
#include "plumb/noise/noise_analysis.hpp"
#include "plumb/plan/plan.hpp"

namespace plumb::python {
namespace {

struct Noise {
  noise::NoiseAnalysis r;
  std::string rostopic;
  [[nodiscard]] formats::KalibrImuNoise kalibr() const { return {r.imu_noise(), rostopic, {}}; }
};

py::object f(double v) { return py::float_(v); }

// noise(log, **options): the registry's noise options and its reading options (into the
// analysis' read options); `calibration` may be a Calibration object too (Python only).
options::NoiseSettings noise_settings(const py::kwargs& kwargs) {
  options::NoiseSettings o;
  const auto& reg = options::noise_registry();
  for (const auto& item : kwargs) {
    const std::string k = py::str(item.first).cast<std::string>();
    if (reg.find(k) == reg.find("calibration") && py::isinstance<Calibration>(item.second)) {
      o.analysis.calibration = item.second.cast<Calibration&>().cal;
      continue;
    }
    if (!apply_keyword(reg, o, k, item.second) &&
        !apply_keyword(options::read_registry(), o.analysis.read, k, item.second))
      unknown_keyword("noise", k);
  }
  if (!o.calibration.empty()) o.analysis.calibration = formats::load_calibration(o.calibration);
  return o;
}

Noise run_noise(const py::object& log_or_path, const py::kwargs& kwargs) {
  const options::NoiseSettings o = noise_settings(kwargs);
  Noise n;
  n.rostopic = o.rostopic;
  if (py::isinstance<Log>(log_or_path)) {
    const auto log = log_or_path.cast<Log&>().log;
    py::gil_scoped_release release;
    const auto rows = io::rows_of(*log);
    n.r = noise::analyze_still_rows(*rows, o.analysis);
  } else {
    const std::string p = fspath(log_or_path);
    py::gil_scoped_release release;
    n.r = noise::analyze_still_log(p, o.analysis);
  }
  return n;
}

py::dict kalibr_dict(const Noise& n) {
  const formats::KalibrImuNoise k = n.kalibr();
  const models::ImuNoiseModel m = k.noise.model();
  py::dict d;
  if (k.noise.accel) {
    d["accelerometer_noise_density"] = *m.accel_noise_density;
    d["accelerometer_random_walk"] = *m.accel_random_walk;
  }
  if (k.noise.gyro) {
    d["gyroscope_noise_density"] = *m.gyro_noise_density;
    d["gyroscope_random_walk"] = *m.gyro_random_walk;
  }
  d["rostopic"] = k.rostopic;
  d["update_rate"] = k.noise.update_rate_hz;
  return d;
}

// {"accel": ns(tau (K,), adev/lo/hi (K, 3), axes), "gyro": ...}: each sensor's three axes
// share their averaging times (one sample count).
py::dict allan_dict(const noise::NoiseAnalysis& r) {
  py::dict out;
  py::object ns = py::module_::import("types").attr("SimpleNamespace");
  for (const bool gyro : {false, true}) {
    std::vector<const noise::AxisNoise*> axes;
    for (const auto& a : r.axes)
      if (a.gyro == gyro) axes.push_back(&a);
    if (axes.empty()) continue;
    std::size_t k = axes.front()->curve.points.size();
    for (const auto* a : axes) k = std::min(k, a->curve.points.size());
    const auto c = static_cast<Eigen::Index>(axes.size());
    Eigen::VectorXd tau(k);
    Eigen::MatrixXd adev(k, c), lo(k, c), hi(k, c);
    for (Eigen::Index j = 0; j < c; ++j)
      for (std::size_t i = 0; i < k; ++i) {
        const auto& p = axes[static_cast<std::size_t>(j)]->curve.points[i];
        if (j == 0) tau[static_cast<Eigen::Index>(i)] = p.tau_s;
        adev(static_cast<Eigen::Index>(i), j) = p.adev;
        lo(static_cast<Eigen::Index>(i), j) = p.adev_lo;
        hi(static_cast<Eigen::Index>(i), j) = p.adev_hi;
      }
    py::list names;
    for (const auto* a : axes) names.append(a->name);
    out[gyro ? "gyro" : "accel"] =
        ns(py::arg("tau") = to_array(tau), py::arg("adev") = to_array(adev),
           py::arg("lo") = to_array(lo), py::arg("hi") = to_array(hi), py::arg("axes") = names,
           py::arg("unit") = axes.front()->unit);
  }
  return out;
}

py::list axes_list(const noise::NoiseAnalysis& r) {
  py::list out;
  for (const auto& a : r.axes) {
    py::dict d;
    d["name"] = a.name;
    d["unit"] = a.unit;
    d["white"] = a.fit.fit.white;
    d["bias_instability"] = a.fit.fit.bias_instability;
    d["rate_random_walk"] = a.fit.random_walk_reported;
    d["random_walk_is_bound"] = a.fit.random_walk_is_bound;
    d["quantization"] = a.fit.fit.quantization;
    d["drift"] = a.fit.fit.drift;
    d["adev_1s"] = a.adev_1s;
    d["chi2_per_dof"] = a.fit.chi2_per_dof;
    d["notes"] = a.fit.notes;
    out.append(d);
  }
  return out;
}

// plan: the protocol's options (AccelPlanOptions, GyroPlanOptions) as keywords.
struct PlanOptions {
  plan::AccelPlanOptions accel;
  plan::GyroPlanOptions gyro;
  std::optional<double> accel_noise;  // the library has no default: a part's figure is needed
  std::string units = "g";
  double gyro_noise = 0;  // 0: no gyroscope part
  std::string gyro_units = "rad/s";
};
using POpt = Option<PlanOptions>;

const std::vector<POpt>& plan_options() {
  static const std::vector<POpt> all = {
      {"poses", "still poses, the still start included",
       [](const PlanOptions& o) { return py::object(py::int_(o.accel.poses)); },
       [](PlanOptions& o, const py::handle& v) { o.accel.poses = v.cast<int>(); }},
      {"hold_s", "time each pose is held still [s]",
       [](const PlanOptions& o) { return f(o.accel.hold_s); },
       [](PlanOptions& o, const py::handle& v) { o.accel.hold_s = v.cast<double>(); }},
      {"still_start_s", "still start, the first pose [s] (0: as long as the others)",
       [](const PlanOptions& o) { return f(o.accel.still_start_s); },
       [](PlanOptions& o, const py::handle& v) { o.accel.still_start_s = v.cast<double>(); }},
      {"rate_hz", "sample rate [Hz]", [](const PlanOptions& o) { return f(o.accel.rate_hz); },
       [](PlanOptions& o, const py::handle& v) { o.accel.rate_hz = v.cast<double>(); }},
      {"accel_noise", "accelerometer white noise density [units/sqrt(Hz)] (required)",
       [](const PlanOptions&) { return py::object(py::none()); },
       [](PlanOptions& o, const py::handle& v) { o.accel_noise = v.cast<double>(); }},
      {"units", "units of the noise density and the bias sigmas: 'g' or 'm/s^2'",
       [](const PlanOptions& o) { return py::object(py::str(o.units)); },
       [](PlanOptions& o, const py::handle& v) {
         o.units = choice(v, "units", {"g", "m/s^2"});
       }},
      {"directions", "gravity directions (K, 3) in the sensor frame, cycled to poses (None: cube)",
       [](const PlanOptions&) { return py::object(py::none()); },
       [](PlanOptions& o, const py::handle& v) {
         o.accel.directions =
             v.is_none() ? std::vector<Eigen::Vector3d>{} : to_vec3(v, "directions");
       }},
      {"acc_model", "plan for an extended model too: 'linear', 'quadratic' or 'asymmetric'",
       [](const PlanOptions& o) {
         return py::object(py::str(std::string(models::to_string(o.accel.model))));
       },
       [](PlanOptions& o, const py::handle& v) {
         // calibrate's accelerometer models and their aliases, from the registry
         const auto& model = *options::calibrate_registry().find("acc-model");
         const std::string s = py::str(v).cast<std::string>();
         const std::string c = options::resolve_choice(model, s);
         if (c.empty() || c == "auto")
           throw InputError(
               fmt::format("acc_model: expected one of linear, quadratic, "
                           "asymmetric, temperature, not '{}'",
                           s));
         o.accel.model = *models::parse_accel_model_kind(c);
       }},
      {"gyro_noise", "gyroscope white noise density [gyro_units/sqrt(Hz)] (0: no gyroscope part)",
       [](const PlanOptions& o) { return f(o.gyro_noise); },
       [](PlanOptions& o, const py::handle& v) { o.gyro_noise = v.cast<double>(); }},
      {"gyro_units", "units of the gyro noise density and bias sigmas: 'rad/s' or 'deg/s'",
       [](const PlanOptions& o) { return py::object(py::str(o.gyro_units)); },
       [](PlanOptions& o, const py::handle& v) {
         o.gyro_units = choice(v, "gyro_units", {"rad/s", "deg/s"});
       }},
      {"move_s", "time each rotation between poses takes [s]",
       [](const PlanOptions& o) { return f(o.gyro.move_s); },
       [](PlanOptions& o, const py::handle& v) { o.gyro.move_s = v.cast<double>(); }},
      {"gyro_bias", "gyro bias as calibrate will take it: 'still' or 'fit'",
       [](const PlanOptions& o) { return py::object(py::str(o.gyro.fit_bias ? "fit" : "still")); },
       [](PlanOptions& o, const py::handle& v) {
         o.gyro.fit_bias = choice(v, "gyro_bias", {"still", "fit"}) == "fit";
       }},
  };
  return all;
}

py::dict named(const std::vector<std::string>& names, const Eigen::VectorXd& v) {
  py::dict d;
  for (std::size_t i = 0; i < names.size() && static_cast<Eigen::Index>(i) < v.size(); ++i)
    d[py::str(names[i])] = v[static_cast<Eigen::Index>(i)];
  return d;
}

py::object run_plan(const py::kwargs& kwargs) {
  const PlanOptions a = apply_kwargs(plan_options(), kwargs, "plan");
  if (!a.accel_noise) throw InputError("plan: accel_noise is required (plumb.noise measures it)");
  plan::AccelPlanOptions o = a.accel;
  o.accel_noise_density = *a.accel_noise;
  o.gravity = a.units == "g" ? 1.0 : kStandardGravity;
  require_valid(o, "plan");
  const plan::AccelPlan p = plan::plan_accel(o);
  py::object ns = py::module_::import("types").attr("SimpleNamespace");
  py::list extra_names;
  for (Eigen::Index k = 0; k < p.extra_sigma.size(); ++k)
    extra_names.append(models::extra_param_name(o.model, static_cast<int>(k)));
  py::object gyro = py::none();
  if (a.gyro_noise > 0) {
    plan::GyroPlanOptions g = a.gyro;
    g.protocol = o;
    const double to_rad = a.gyro_units == "deg/s" ? 1.0 / kDegPerRad : 1.0;
    g.gyro_noise_density = a.gyro_noise * to_rad;
    require_valid(g, "plan");
    const plan::GyroPlan gp = plan::plan_gyro(g);
    Eigen::VectorXd s = gp.sigma;
    s.head<3>() /= to_rad;  // the bias in the units asked for
    gyro = ns(py::arg("sigma") = named(plan::gyro_param_names(), s),
              py::arg("motions") = gp.motions, py::arg("integrated_s") = gp.integrated_s,
              py::arg("sigma_angle_rad") = gp.sigma_angle_rad,
              py::arg("sigma_direction_rad") = gp.sigma_direction_rad,
              py::arg("turned_rad") = to_array(Eigen::VectorXd(gp.turned_rad)),
              py::arg("weak_parameters") = gp.weak_parameters, py::arg("advice") = gp.advice,
              py::arg("units") = a.gyro_units);
  }
  py::dict extra;
  for (Eigen::Index k = 0; k < p.extra_sigma.size(); ++k)
    extra[extra_names[static_cast<std::size_t>(k)]] = p.extra_sigma[k];
  return ns(
      py::arg("sigma") = named(plan::accel_param_names(), p.sigma), py::arg("extra_sigma") = extra,
      py::arg("covariance") = to_array(Eigen::MatrixXd(p.covariance)), py::arg("kept_s") = p.kept_s,
      py::arg("sigma_pose") = p.sigma_pose, py::arg("condition_number") = p.condition_number,
      py::arg("worst_amplification") = p.worst_amplification,
      py::arg("weak_parameters") = p.weak_parameters,
      py::arg("missing_orientations") = p.missing_orientations,
      py::arg("distinct_orientations") = p.distinct_orientations,
      py::arg("recording_s") = p.recording_s, py::arg("advice") = p.advice,
      py::arg("units") = a.units, py::arg("gyro") = gyro);
}

}  // namespace

void bind_noise_plan(py::module_& m) {
  py::class_<Noise>(m, "NoiseAnalysis",
                    "The noise of a still recording: Allan deviation of every accelerometer and "
                    "gyroscope axis (SI units), the fitted noise terms, Kalibr's figures.")
      .def_property_readonly(
          "kalibr", &kalibr_dict,
          "Kalibr's imu.yaml keys: accelerometer_noise_density [m/s^2/sqrt(Hz)], "
          "accelerometer_random_walk [m/s^3/sqrt(Hz)], gyroscope_noise_density "
          "[rad/s/sqrt(Hz)], gyroscope_random_walk [rad/s^2/sqrt(Hz)] (the "
          "largest axis), rostopic, update_rate [Hz].")
      .def_property_readonly(
          "kalibr_yaml", [](const Noise& n) { return formats::to_kalibr_yaml(n.kalibr()); },
          "The Kalibr imu.yaml text.")
      .def_property_readonly(
          "allan", [](const Noise& n) { return allan_dict(n.r); },
          "{'accel': ..., 'gyro': ...}: tau (K,) [s], adev, lo, hi (K, 3) [m/s^2 or rad/s] (the "
          "overlapping Allan deviation and its confidence interval), axes, unit.")
      .def_property_readonly(
          "axes", [](const Noise& n) { return axes_list(n.r); },
          "Per axis: name, unit, white (N), bias_instability (B), rate_random_walk (K), "
          "quantization, drift, adev_1s, chi2_per_dof, notes (SI units).")
      .def_property_readonly(
          "samples", [](const Noise& n) { return n.r.samples; }, "Rows used.")
      .def_property_readonly(
          "rate_hz", [](const Noise& n) { return n.r.rate_hz; }, "Mean rate used for tau [Hz].")
      .def_property_readonly(
          "duration_s", [](const Noise& n) { return n.r.duration_s; },
          "Sum of the stretches' spans [s].")
      .def_property_readonly(
          "decisions", [](const Noise& n) { return n.r.decisions; },
          "What was decided (units, rate, layout).")
      .def_property_readonly(
          "warnings", [](const Noise& n) { return n.r.warnings; }, "What the user should know.")
      .def(
          "save",
          [](const Noise& n, const py::object& path) {
            const std::string p = fspath(path);
            formats::write_kalibr_yaml(p, n.kalibr(), {n.r.source});
          },
          py::arg("path"), "Writes Kalibr's imu.yaml to path atomically.");
  m.def("noise", &run_noise, py::arg("log"),
        "The noise analysis of a still recording (a plumb.Log or a path), streamed as `plumb "
        "noise` does. See plumb.noise's docstring for the options.");
  m.def("_noise_options", [] {
    py::list all = describe(options::noise_registry());
    for (const auto& o : describe(options::read_registry())) all.append(o);
    return all;
  });
  m.def("plan", &run_plan,
        "Expected 1-sigma of each accelerometer (and with gyro_noise, gyroscope) parameter for a "
        "protocol, before recording it. See plumb.plan's docstring for the options.");
  m.def("_plan_options", [] { return describe(plan_options()); });
}

}  // namespace plumb::python
