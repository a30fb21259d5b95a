// plumb.calibrate, plumb.Calibration, plumb.CalibrationResult, plumb.load_calibration, and the
// result's tables (poses, motions, model choices) as numpy structured arrays.

#include <fmt/format.h>

#include <cmath>
#include <limits>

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

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// What plumb.calibrate takes: the registry's settings, and the accelerometer calibration
// accel_from names, read (Python also takes a Calibration object for it).
struct CalibrateOptions {
  options::CalibrateSettings settings;
  std::optional<models::ImuCalibration> accel_from;
  std::string accel_from_name;
};

/// res.accel: the accelerometer's poses and model choice, built once per result.
struct AccelView {
  py::object poses, model_choice;
  std::string data, input_units, output_units;
  double threshold_factor = 0, rmse_before = 0, rmse_after = 0, rmse_held_out = kNaN;
  bool given = false;
};

/// res.gyro: the gyroscope's motions and model choice.
struct GyroView {
  py::object motions, model_choice;
  std::size_t motions_used = 0;
  double rms_before_deg = 0, rms_after_deg = 0;
};

struct Result {
  std::shared_ptr<io::ImuLog> log;
  calib::CalibrationResult result;
  std::string summary;
  // The Python objects the properties return, made on first access and kept.
  py::object calibration, accel, gyro, diagnostics;
};

// ---- tables ----

/// A numpy structured array of `n` rows with fields [(name, dtype[, shape])], zeros.
py::object table(std::size_t n, const py::list& fields) {
  py::module_ np = py::module_::import("numpy");
  return np.attr("zeros")(n, py::arg("dtype") = np.attr("dtype")(fields));
}

py::tuple field(const char* name, const char* dtype) { return py::make_tuple(name, dtype); }

/// A text field wide enough for `texts`.
py::tuple text_field(const char* name, const std::vector<std::string>& texts) {
  std::size_t w = 1;
  for (const auto& t : texts) w = std::max(w, t.size());
  return py::make_tuple(name, fmt::format("U{}", w));
}

template <typename T>
py::array_t<T> column(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<double> column3(const std::vector<Eigen::Vector3d>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = v[i][k];
  return a;
}

py::array_t<bool> bool_column(const std::vector<bool>& v) {
  py::array_t<bool> a(static_cast<py::ssize_t>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = v[i];
  return a;
}

double at_or_nan(const std::vector<double>& v, std::size_t i) { return i < v.size() ? v[i] : kNaN; }

// One row per still pose the fit used, as the YAML's fit.poses counts them.
py::object poses_table(const calib::AccelCalibration& a) {
  const std::size_t n = a.poses.size();
  std::vector<double> t0(n), t1(n), before(n), after(n), held(n, kNaN);
  std::vector<Eigen::Vector3d> mean(n), sd(n);
  std::vector<std::int64_t> samples(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& p = a.poses[i];
    t0[i] = p.t_begin_s;
    t1[i] = p.t_end_s;
    mean[i] = p.accel_mean_raw;
    sd[i] = p.accel_cov_raw.diagonal().cwiseMax(0.0).cwiseSqrt();
    samples[i] = static_cast<std::int64_t>(p.samples());
    before[i] = at_or_nan(a.fit.residual_before, i);
    after[i] = at_or_nan(a.fit.residual_after, i);
  }
  const auto& cv = a.cross_validation;
  for (std::size_t k = 0; k < cv.held_out.size() && k < cv.residual.size(); ++k)
    if (cv.held_out[k] < n) held[cv.held_out[k]] = cv.residual[k];
  // Every pose of the table was fitted; the detector's rejects (moving, saturated) are not
  // poses, and say so in the notes.
  const std::vector<std::string> why(n);
  py::list fields;
  for (const char* f : {"t_begin_s", "t_end_s"}) fields.append(field(f, "f8"));
  fields.append(py::make_tuple("mean", "f8", 3));
  fields.append(py::make_tuple("std", "f8", 3));
  fields.append(field("samples", "i8"));
  for (const char* f : {"residual_before", "residual_after", "residual_held_out"})
    fields.append(field(f, "f8"));
  fields.append(field("used", "?"));
  fields.append(text_field("left_out_because", why));
  py::object t = table(n, fields);
  t["t_begin_s"] = column(t0);
  t["t_end_s"] = column(t1);
  t["mean"] = column3(mean);
  t["std"] = column3(sd);
  t["samples"] = column(samples);
  t["residual_before"] = column(before);
  t["residual_after"] = column(after);
  t["residual_held_out"] = column(held);
  t["used"] = bool_column(std::vector<bool>(n, true));
  return t;
}

// One row per motion between consecutive poses; the held-out error is the chosen model's.
py::object motions_table(const calib::GyroCalibration& g) {
  const std::size_t n = g.motions.size();
  const std::vector<double>* held = nullptr;
  if (g.model_choice && g.model_choice->chosen < g.model_choice->trials.size())
    held = &g.model_choice->trials[g.model_choice->chosen].held_out_deg;
  std::vector<std::int64_t> from(n), to(n);
  std::vector<double> t0(n), t1(n), angle(n), before(n), after(n), out(n, kNaN);
  std::vector<bool> used(n);
  std::vector<std::string> why(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& m = g.motions[i];
    from[i] = static_cast<std::int64_t>(m.from_pose);
    to[i] = static_cast<std::int64_t>(m.to_pose);
    t0[i] = m.t_begin_s;
    t1[i] = m.t_end_s;
    angle[i] = m.rotation_deg;
    before[i] = m.residual_before_deg;
    after[i] = m.residual_after_deg;
    if (held) out[i] = at_or_nan(*held, i);
    used[i] = m.used;
    why[i] = calib::left_out_reason(m);
  }
  py::list fields;
  for (const char* f : {"from_pose", "to_pose"}) fields.append(field(f, "i8"));
  for (const char* f : {"t_begin_s", "t_end_s", "angle_deg", "residual_before_deg",
                        "residual_after_deg", "residual_held_out_deg"})
    fields.append(field(f, "f8"));
  fields.append(field("used", "?"));
  fields.append(text_field("left_out_because", why));
  py::object t = table(n, fields);
  t["from_pose"] = column(from);
  t["to_pose"] = column(to);
  t["t_begin_s"] = column(t0);
  t["t_end_s"] = column(t1);
  t["angle_deg"] = column(angle);
  t["residual_before_deg"] = column(before);
  t["residual_after_deg"] = column(after);
  t["residual_held_out_deg"] = column(out);
  t["used"] = bool_column(used);
  t["left_out_because"] = py::cast(why);
  return t;
}

// A model choice's table as the CLI prints it (and --json lists it): one row per candidate.
py::object choice_table(const std::vector<report::ModelChoiceRow>& rows) {
  std::vector<std::string> names, failures;
  for (const auto& r : rows) {
    names.push_back(r.model);
    failures.push_back(r.failure);
  }
  py::list fields;
  fields.append(text_field("model", names));
  fields.append(field("parameters", "i8"));
  for (const char* f : {"rmse_fit", "rmse_held_out", "t_vs_simplest"})
    fields.append(field(f, "f8"));
  fields.append(text_field("failure", failures));
  fields.append(field("chosen", "?"));
  py::object t = table(rows.size(), fields);
  std::vector<std::int64_t> params;
  std::vector<double> fit, held, tt;
  std::vector<bool> chosen;
  for (const auto& r : rows) {
    params.push_back(r.parameters);
    fit.push_back(r.rmse_fit.value_or(kNaN));
    held.push_back(r.rmse_held_out.value_or(kNaN));
    tt.push_back(r.t_vs_simplest.value_or(kNaN));
    chosen.push_back(r.chosen);
  }
  t["model"] = py::cast(names);
  t["parameters"] = column(params);
  t["rmse_fit"] = column(fit);
  t["rmse_held_out"] = column(held);
  t["t_vs_simplest"] = column(tt);
  t["failure"] = py::cast(failures);
  t["chosen"] = bool_column(chosen);
  return t;
}

template <typename Choice>
py::object choice_of(const Choice& c) {
  return choice_table(report::model_choice_rows(c));
}

py::object accel_view(const calib::CalibrationResult& r) {
  if (!r.accel) return py::none();
  const auto& a = *r.accel;
  AccelView v;
  v.poses = poses_table(a);
  v.model_choice = a.model_choice ? choice_of(*a.model_choice) : py::object(py::none());
  v.data = std::string(calib::to_string(a.data));
  v.input_units = std::string(to_string(a.fit.model.input_units));
  v.output_units = std::string(to_string(a.fit.model.output_units));
  v.threshold_factor = a.threshold_factor;
  v.rmse_before = a.fit.rmse_before;
  v.rmse_after = a.fit.rmse_after;
  v.rmse_held_out = a.fit.rmse_held_out;
  v.given = r.accel_given;
  return py::cast(std::move(v));
}

py::object gyro_view(const calib::CalibrationResult& r) {
  if (!r.gyro) return py::none();
  const auto& g = *r.gyro;
  GyroView v;
  v.motions = motions_table(g);
  v.model_choice = g.model_choice ? choice_of(*g.model_choice) : py::object(py::none());
  v.motions_used = g.motions_used;
  v.rms_before_deg = g.rms_before_deg;
  v.rms_after_deg = g.rms_after_deg;
  return py::cast(std::move(v));
}

// ---- calibrate ----

CalibrateOptions calibrate_options_of(const py::kwargs& kwargs) {
  CalibrateOptions o;
  const auto& reg = options::calibrate_registry();
  const auto* accel_from = reg.find("accel-from");
  for (const auto& item : kwargs) {
    const std::string k = py::str(item.first).cast<std::string>();
    const py::handle v = item.second;
    if (reg.find(k) == accel_from && py::isinstance<Calibration>(v)) {  // Python only
      o.accel_from = v.cast<Calibration&>().cal;
      o.accel_from_name = "the calibration given";
      continue;
    }
    if (!apply_keyword(reg, o.settings, k, v)) unknown_keyword("calibrate", k);
  }
  if (!o.accel_from && !o.settings.accel_from.empty()) {
    o.accel_from_name = o.settings.accel_from;
    o.accel_from = formats::load_calibration(o.accel_from_name);
  }
  if (o.accel_from && !o.accel_from->accelerometer)
    throw InputError(fmt::format("{}: no accelerometer block", o.accel_from_name));
  return o;
}

Result calibrate(const py::object& log_or_path, const py::kwargs& kwargs) {
  const CalibrateOptions o = calibrate_options_of(kwargs);
  calib::CalibrationOptions co = options::resolved(o.settings);
  report::SummaryOptions so = o.settings.summary;
  if (o.accel_from) {
    co.accel_model_given = o.accel_from->accelerometer->model;
    so.accel_given_by = o.accel_from_name;
  }
  Result r;
  r.log = log_of(log_or_path);
  {
    py::gil_scoped_release release;
    r.result = calib::calibrate(*r.log, co);
    r.summary = fmt::format("plumb {} calibrate\n{}", PLUMB_VERSION,
                            report::calibration_summary(*r.log, r.result, so));
  }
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

// ---- the calibration's blocks ----

constexpr const char* kBlocks[] = {"accelerometer", "gyroscope", "magnetometer"};

/// A block's values as attributes show them: lists of numbers as float64 arrays, mappings
/// of such values as mappings, anything else as it is.
py::object as_value(const py::handle& v) {
  if (py::isinstance<py::dict>(v)) {
    py::dict out;
    for (const auto& item : py::reinterpret_borrow<py::dict>(v))
      out[item.first] = as_value(item.second);
    return out;
  }
  if (py::isinstance<py::list>(v)) {
    const auto list = py::reinterpret_borrow<py::list>(v);
    bool numeric = !list.empty();
    for (const auto& x : list)
      numeric = numeric && (PyLong_Check(x.ptr()) || PyFloat_Check(x.ptr()) || x.is_none() ||
                            py::isinstance<py::list>(x));
    if (numeric)
      return py::module_::import("numpy").attr("array")(list, py::arg("dtype") = "float64");
  }
  return py::reinterpret_borrow<py::object>(v);
}

py::object json_of(const models::ImuCalibration& c) {
  return py::module_::import("json").attr("loads")(formats::to_json(c));
}

/// The blocks, made from the calibration's JSON on first access and kept.
py::object& blocks_of(Calibration& c) {
  if (!c.blocks) {
    const py::object all = json_of(c.cal);
    py::dict blocks;
    for (const char* name : kBlocks) {
      const py::object b = all.attr("get")(name);
      blocks[name] = b.is_none() ? py::object(py::none())
                                 : py::cast(SensorBlock{name, b, py::dict(as_value(b))});
    }
    c.blocks = std::move(blocks);
  }
  return c.blocks;
}

void bind_sensor_block(py::module_& m) {
  py::class_<SensorBlock>(
      m, "SensorBlock",
      "One sensor's block of a Calibration, read-only: the calibration file's keys as "
      "attributes (numbers, strings, float64 arrays for vectors and matrices, dicts for sigma "
      "and fit). accelerometer: model, input_units, output_units, bias, scale, "
      "nonorthogonality, matrix (T*S: calibrated = matrix @ (raw - bias)), sigma, fit and the "
      "extended models' terms; gyroscope: bias, matrix (calibrated = matrix @ (raw - bias)), "
      "sigma, fit; magnetometer: offset, matrix, field_norm, aligned_to_accelerometer, dip_deg, "
      "sigma, fit.")
      .def("__getattr__",
           [](const SensorBlock& b, const std::string& key) -> py::object {
             if (!b.values.contains(key))
               throw py::attribute_error(fmt::format("the {} block has no '{}'", b.name, key));
             return b.values[py::str(key)];
           })
      .def("__dir__",
           [](const SensorBlock& b) {
             py::list keys = b.keys();
             keys.append("keys");
             keys.append("to_dict");
             return keys;
           })
      .def("keys", &SensorBlock::keys, "The block's keys, in the file's order.")
      .def(
          "to_dict",
          [](const SensorBlock& b) {
            py::module_ json = py::module_::import("json");
            return json.attr("loads")(json.attr("dumps")(b.raw));
          },
          "The block as plain Python types (JSON-serialisable).")
      .def("__repr__", [](const SensorBlock& b) {
        std::vector<std::string> keys;
        for (const auto& k : b.keys()) keys.push_back(py::str(k).cast<std::string>());
        return fmt::format("<plumb.SensorBlock {}: {}>", b.name, fmt::join(keys, ", "));
      });
}

void bind_calibration_class(py::module_& m) {
  auto cls = py::class_<Calibration>(
      m, "Calibration",
      "The calibration of one IMU: a block per sensor (accelerometer, gyroscope, magnetometer; "
      "None when absent), each with its model, its 1-sigma and the figures of its fit.");
  for (const char* name : kBlocks)
    cls.def_property_readonly(
        name, [name](Calibration& c) { return py::object(blocks_of(c)[name]); },
        fmt::format("The {} block (plumb.SensorBlock), None when absent; made once.", name)
            .c_str());
  cls.def(
         "to_json", [](const Calibration& c) { return formats::to_json(c.cal); },
         "The calibration as JSON text: the calibration file's keys, every number at full "
         "precision.")
      .def(
          "to_dict", [](const Calibration& c) { return json_of(c.cal); },
          "The calibration as plain Python types (JSON-serialisable): the calibration file's "
          "keys and nesting, every number at full precision (None where it is not finite).")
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
          "What wrote it, e.g. 'plumb 0.2.0'.")
      .def(
          "_repr_html_",
          [](const py::object& self) {
            return py::module_::import("plumb").attr("_calibration_html")(self);
          },
          "The calibration's blocks as tables (a notebook's display).")
      .def("__repr__", [](const Calibration& c) {
        std::vector<std::string> present;
        if (c.cal.accelerometer) present.emplace_back("accelerometer");
        if (c.cal.gyroscope) present.emplace_back("gyroscope");
        if (c.cal.magnetometer) present.emplace_back("magnetometer");
        return fmt::format("<plumb.Calibration: {}>", fmt::join(present, ", "));
      });
}

void bind_views(py::module_& m) {
  py::class_<AccelView>(m, "AccelResult",
                        "The accelerometer's part of a CalibrationResult: its poses and model "
                        "choice as numpy structured arrays.")
      .def_readonly("poses", &AccelView::poses,
                    "One row per pose fitted (the YAML's fit.poses): t_begin_s, t_end_s [s], "
                    "mean, std (3,) [input units], samples, residual_before, residual_after, "
                    "residual_held_out (|a| - g [output units]; NaN if not held out), used, "
                    "left_out_because.")
      .def_readonly("model_choice", &AccelView::model_choice,
                    "With acc_model='auto': one row per candidate (model, parameters, rmse_fit, "
                    "rmse_held_out [output units], t_vs_simplest, failure, chosen); else None.")
      .def_readonly("data", &AccelView::data, "The data fitted: poses, tumble or both.")
      .def_readonly("input_units", &AccelView::input_units)
      .def_readonly("output_units", &AccelView::output_units)
      .def_readonly("threshold_factor", &AccelView::threshold_factor,
                    "The still threshold, x the still start's variance.")
      .def_readonly("rmse_before", &AccelView::rmse_before, "[output units]")
      .def_readonly("rmse_after", &AccelView::rmse_after,
                    "RMS of poses['residual_after'] [output units]")
      .def_readonly("rmse_held_out", &AccelView::rmse_held_out,
                    "Leave-one-pose-out RMSE [output units], NaN if not computed.")
      .def_readonly("given", &AccelView::given, "The model was given (accel_from), not fitted.");
  py::class_<GyroView>(m, "GyroResult",
                       "The gyroscope's part of a CalibrationResult: its motions and model "
                       "choice as numpy structured arrays.")
      .def_readonly("motions", &GyroView::motions,
                    "One row per motion between consecutive poses: from_pose, to_pose (indices "
                    "into accel.poses), t_begin_s, t_end_s [s], angle_deg, residual_before_deg, "
                    "residual_after_deg, residual_held_out_deg (the chosen model's; NaN if not "
                    "held out), used, left_out_because.")
      .def_readonly("model_choice", &GyroView::model_choice,
                    "With gyro_model='auto': one row per candidate (model, parameters, "
                    "rmse_fit, rmse_held_out [deg], t_vs_simplest, failure, chosen); else None.")
      .def_readonly("motions_used", &GyroView::motions_used)
      .def_readonly("rms_before_deg", &GyroView::rms_before_deg)
      .def_readonly("rms_after_deg", &GyroView::rms_after_deg);
}

/// `slot`, made by `make` on first access.
template <typename Make>
py::object cached(py::object& slot, Make make) {
  if (!slot) slot = make();
  return slot;
}

void bind_result(py::module_& m) {
  py::class_<Result>(m, "CalibrationResult",
                     "What plumb.calibrate found: the calibration, the summary the CLI prints, "
                     "the tables behind it, the diagnostics, and the report.")
      .def_property_readonly(
          "summary", [](const Result& r) { return r.summary; },
          "The text `plumb calibrate` prints for the same log and options.")
      .def_property_readonly(
          "calibration",
          [](Result& r) {
            return cached(r.calibration, [&] {
              return py::cast(Calibration{r.result.calibration, {}});
            });
          },
          "The calibration (plumb.Calibration).")
      .def_property_readonly(
          "accel", [](Result& r) { return cached(r.accel, [&] { return accel_view(r.result); }); },
          "The accelerometer's poses and model choice (plumb.AccelResult), None if not "
          "calibrated.")
      .def_property_readonly(
          "gyro", [](Result& r) { return cached(r.gyro, [&] { return gyro_view(r.result); }); },
          "The gyroscope's motions and model choice (plumb.GyroResult), None if not "
          "calibrated.")
      .def_property_readonly(
          "diagnostics",
          [](Result& r) {
            return cached(r.diagnostics, [&] { return py::cast(r.result.diagnostics); });
          },
          "Every note and warning of the run, in order (plumb.Diagnostic: code, severity, "
          "sensor, message, values).")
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
          py::arg("path"), "Writes the calibration report (HTML) to path atomically.")
      .def(
          "_repr_html_",
          [](py::object self) { return py::module_::import("plumb").attr("_result_html")(self); },
          "The calibration report in an isolated frame, and the summary text.")
      .def("__repr__", [](const Result& r) {
        return fmt::format("<plumb.CalibrationResult of {}>", r.log->source);
      });
}

}  // namespace

const calib::CalibrationResult* calibration_result_of(const py::handle& h,
                                                      std::shared_ptr<io::ImuLog>* log) {
  if (!py::isinstance<Result>(h)) return nullptr;
  const Result& r = h.cast<const Result&>();
  if (log) *log = r.log;
  return &r.result;
}

void bind_calibration(py::module_& m) {
  bind_sensor_block(m);
  bind_calibration_class(m);
  bind_views(m);
  bind_result(m);
  m.def(
      "load_calibration",
      [](const py::object& spec) {
        const std::string s = fspath(spec);
        py::gil_scoped_release release;
        return Calibration{formats::load_calibration(s), {}};
      },
      py::arg("path"),
      "Reads a calibration: a plumb YAML file, or imu_tk's 'ACC.calib' / 'ACC.calib,GYRO.calib' "
      "(raw counts in, m/s^2 and rad/s out).");
  m.def("calibrate", &calibrate, py::arg("log"),
        "Calibrates every sensor of a log (a plumb.Log or a path); keyword options as the "
        "CLI's flags. See plumb.calibrate's docstring for the list.");
  m.def(
      "_calibrate_options", [] { return describe(options::calibrate_registry()); },
      "The registry's options of calibrate: [{name, default, doc, kind, unit, choices, ...}].");
}

}  // namespace plumb::python
