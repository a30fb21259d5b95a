// plumb._plumb: the module's entry point, its exceptions, and plumb.Log / plumb.read_log.

#include <fmt/format.h>

#include <cstring>

#include "bindings.hpp"
#include "options.hpp"
#include "plumb/core/diagnostic.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/units.hpp"
#include "plumb/io/log_reader.hpp"
#include "plumb/io/memory_log.hpp"

namespace plumb::python {

namespace {

PyObject* g_input_error = nullptr;
PyObject* g_data_error = nullptr;

// What to pass from Python for a Remedy: the module's words for it, as the CLI has its flags.
const char* remedy_hint(Remedy r) {
  switch (r) {
    case Remedy::kNone:
      return "";
    case Remedy::kNameColumns:
      return "pass columns='t,ax,ay,az,gx,gy,gz' (- skips a column)";
    case Remedy::kNameTimeColumn:
      return "name the time column in columns=..., or pass rate=HZ";
    case Remedy::kGiveRate:
      return "pass rate=HZ";
    case Remedy::kGiveTimeUnits:
      return "pass time_units='s'|'ms'|'us'|'ns'";
    case Remedy::kGiveTemperature:
      return "name the temperature column (columns=...,temp) or pass temp=";
    case Remedy::kGiveAccelScale:
      return "pass calibration=... or acc_lsb_per_g=...";
    case Remedy::kGiveGyroScale:
      return "pass calibration=... or gyro_lsb_per_dps=...";
    case Remedy::kGiveGyroUnits:
      return "pass gyro_units='rad/s'|'deg/s'|'counts'";
    case Remedy::kSplitAtGaps:
      return "pass split_gaps=True";
    case Remedy::kMagnetometerAlone:
      return "pass no_accel=True";
    case Remedy::kUseNineParameterModel:
      return "calibrate with acc_model='linear'";
    case Remedy::kUseStdin:
      return "";
    case Remedy::kLeaveGyroOut:
      return "pass no_gyro=True to calibrate the other sensors without it";
    case Remedy::kLeaveMagOut:
      return "pass no_mag=True to calibrate the other sensors without it";
  }
  return "";
}

// Raises `type` with the library's one line; the remedy in Python's words as `.remedy`.
void raise(PyObject* type, const Error& e) {
  py::object exc = py::reinterpret_steal<py::object>(PyObject_CallFunction(type, "s", e.what()));
  if (!exc) return;  // the call set its own error
  exc.attr("remedy") = py::str(remedy_hint(e.remedy()));
  PyErr_SetObject(type, exc.ptr());
}

template <typename Units>
std::optional<Units> units_arg(const std::optional<std::string>& s,
                               std::optional<Units> (*parse)(std::string_view), const char* what,
                               const char* expected) {
  if (!s) return std::nullopt;
  const auto u = parse(*s);
  if (!u) throw InputError(fmt::format("{}: expected {}, not '{}'", what, expected, *s));
  return u;
}

// read_log(path=None, **options): the registry's reading options (plumb/options), the
// per-sensor files among them; the path is Python's positional argument.
Log read_log(const py::object& path, const py::kwargs& kwargs) {
  io::ReadOptions o;
  io::SplitPaths split;
  for (const auto& item : kwargs) {
    const std::string k = py::str(item.first).cast<std::string>();
    if (!apply_keyword(options::read_registry(), o, k, item.second) &&
        !apply_keyword(options::split_registry(), split, k, item.second))
      unknown_keyword("read_log", k);
  }
  require_valid(o, "read options");
  const bool is_split = !split.accel.empty() || !split.gyro.empty() || !split.mag.empty();
  if (is_split == !path.is_none())
    throw InputError(is_split ? "give either a log or accel/gyro/mag files, not both"
                              : "no log given");
  std::string p = is_split ? std::string() : fspath(path);
  py::gil_scoped_release release;
  auto log =
      std::make_shared<io::ImuLog>(is_split ? io::read_split_logs(split, o) : io::read_log(p, o));
  return Log{std::move(log)};
}

Log make_log(const py::object& t, const py::object& acc, const py::object& gyro,
             const py::object& mag, const py::object& temp, const py::object& mag_t,
             std::optional<double> rate, const std::optional<std::string>& acc_units,
             const std::optional<std::string>& gyro_units,
             const std::optional<std::string>& mag_units, const std::string& source) {
  auto log = std::make_shared<io::ImuLog>();
  log->source = source;
  if (!t.is_none()) log->t_s = to_vec1(t, "t");
  if (!acc.is_none()) log->accel_raw = to_vec3(acc, "acc");
  if (!gyro.is_none()) log->gyro_raw = to_vec3(gyro, "gyro");
  if (!mag.is_none()) log->mag_raw = to_vec3(mag, "mag");
  if (!temp.is_none()) log->temp_c = to_vec1(temp, "temp");
  if (!mag_t.is_none()) log->mag_t_s = to_vec1(mag_t, "mag_t");
  log->accel_units = units_arg(acc_units, parse_accel_units, "acc_units", "g, m/s^2 or counts");
  log->gyro_units = units_arg(gyro_units, parse_gyro_units, "gyro_units", "rad/s, deg/s or counts");
  log->mag_units = units_arg(mag_units, parse_mag_units, "mag_units", "gauss, uT, nT or counts");
  io::finish_log(*log, rate);
  return Log{std::move(log)};
}

template <typename Units>
py::object units_or_none(const std::optional<Units>& u) {
  return u ? py::object(py::str(std::string(to_string(*u)))) : py::object(py::none());
}

}  // namespace

void bind_errors(py::module_& m) {
  py::object value_error = py::reinterpret_borrow<py::object>(PyExc_ValueError);
  g_input_error = PyErr_NewExceptionWithDoc(
      "plumb.InputError",
      "Bad input: a file that cannot be read as asked, an array of the wrong shape, options out "
      "of range. str(e) is the library's one line (naming the file, line and field); e.remedy "
      "says what to pass, when the library can tell.",
      value_error.ptr(), nullptr);
  // The library's DataError under its own name; UnsupportedFit, its name before, is kept.
  g_data_error = PyErr_NewExceptionWithDoc(
      "plumb.DataError",
      "The data cannot support the fit asked for (too few poses, an unexcited axis, no still "
      "start): the CLI's exit code 3. str(e) is the library's one line; e.remedy what to pass. "
      "Also called plumb.UnsupportedFit.",
      PyExc_RuntimeError, nullptr);
  m.add_object("InputError", py::handle(g_input_error));
  m.add_object("DataError", py::handle(g_data_error));
  m.add_object("UnsupportedFit", py::handle(g_data_error));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      raise(g_input_error, e);
    } catch (const DataError& e) {
      raise(g_data_error, e);
    }
  });
}

void bind_diagnostics(py::module_& m) {
  py::class_<Diagnostic>(m, "Diagnostic",
                         "One note or warning of a run: code (a stable name, e.g. "
                         "'weak_pose_set'), severity ('note' or 'warning'), sensor, message (the "
                         "line the CLI prints) and values (the figures it quotes, by name).")
      .def_property_readonly("code",
                             [](const Diagnostic& d) { return std::string(to_string(d.code)); })
      .def_property_readonly(
          "severity",
          [](const Diagnostic& d) { return d.severity == Severity::kWarning ? "warning" : "note"; })
      .def_property_readonly("sensor",
                             [](const Diagnostic& d) { return std::string(to_string(d.sensor)); })
      .def_readonly("message", &Diagnostic::message)
      .def_property_readonly("values",
                             [](const Diagnostic& d) {
                               py::dict v;
                               for (const auto& [k, x] : d.values) v[py::str(k)] = x;
                               return v;
                             })
      .def("__repr__", [](const Diagnostic& d) {
        return fmt::format("<plumb.Diagnostic {} {}: {}>", to_string(d.code),
                           d.severity == Severity::kWarning ? "warning" : "note", d.message);
      });
}

// The arrays of a Log: read-only float64 views of its memory, kept alive by the Log.
void bind_log_arrays(py::class_<Log>& cls) {
  cls.def_property_readonly(
         "t", [](py::object self) { return view1(self.cast<Log&>().log->t_s, self); },
         "Sample times (N,) [s].")
      .def_property_readonly(
          "acc",
          [](py::object self) {
            const auto& l = *self.cast<Log&>().log;
            return l.has_accel() ? view3(l.accel_raw, self) : py::object(py::none());
          },
          "Accelerometer readings (N, 3) [acc_units], None if absent.")
      .def_property_readonly(
          "accel",
          [](py::object self) {
            const auto& l = *self.cast<Log&>().log;
            return l.has_accel() ? view3(l.accel_raw, self) : py::object(py::none());
          },
          "The same as acc (the results' name for the accelerometer).")
      .def_property_readonly(
          "gyro",
          [](py::object self) {
            const auto& l = *self.cast<Log&>().log;
            return l.has_gyro() ? view3(l.gyro_raw, self) : py::object(py::none());
          },
          "Gyroscope readings (N, 3) [gyro_units], None if absent.")
      .def_property_readonly(
          "mag",
          [](py::object self) {
            const auto& l = *self.cast<Log&>().log;
            return l.has_mag() ? view3(l.mag_raw, self) : py::object(py::none());
          },
          "Magnetometer readings (M, 3) [mag_units], None if absent.")
      .def_property_readonly(
          "mag_t",
          [](py::object self) {
            const auto& l = *self.cast<Log&>().log;
            return l.has_mag() ? view1(l.mag_t_s, self) : py::object(py::none());
          },
          "Magnetometer sample times (M,) [s], None if absent.")
      .def_property_readonly(
          "temp",
          [](py::object self) {
            const auto& l = *self.cast<Log&>().log;
            return l.has_temp() ? view1(l.temp_c, self) : py::object(py::none());
          },
          "Temperature (N,) [degC], None if absent.");
}

void bind_log(py::module_& m) {
  auto cls = py::class_<Log>(
                 m, "Log",
                 R"doc(An IMU recording: timestamps and the raw readings of each sensor present.

Log(t=None, acc=None, gyro=None, mag=None, temp=None, mag_t=None, rate=None,
    acc_units=None, gyro_units=None, mag_units=None, source="arrays")

t: (N,) sample times [s], strictly increasing (or None with rate=HZ: t = i / rate).
acc, gyro, mag: (N, 3) readings in their units (any real dtype and memory order; converted
to float64 only when they are not already). mag may have its own times mag_t (M,).
temp: (N,) temperature [degC]. *_units: "g", "m/s^2", "counts"; "rad/s", "deg/s", "counts";
"gauss", "uT", "nT", "counts" (None: detected, as the CLI does).
The arrays read back (log.t, log.acc, ...) are read-only float64 views, None if absent.)doc")
                 .def(py::init(&make_log), py::kw_only(), py::arg("t") = py::none(),
                      py::arg("acc") = py::none(), py::arg("gyro") = py::none(),
                      py::arg("mag") = py::none(), py::arg("temp") = py::none(),
                      py::arg("mag_t") = py::none(), py::arg("rate") = py::none(),
                      py::arg("acc_units") = py::none(), py::arg("gyro_units") = py::none(),
                      py::arg("mag_units") = py::none(), py::arg("source") = "arrays");
  bind_log_arrays(cls);
  cls.def_property_readonly(
         "acc_units", [](const Log& l) { return units_or_none(l.log->accel_units); },
         "Units of acc ('g', 'm/s^2', 'counts'), None: to be detected.")
      .def_property_readonly(
          "accel_units", [](const Log& l) { return units_or_none(l.log->accel_units); },
          "The same as acc_units.")
      .def_property_readonly(
          "gyro_units", [](const Log& l) { return units_or_none(l.log->gyro_units); },
          "Units of gyro ('rad/s', 'deg/s', 'counts'), None: to be detected.")
      .def_property_readonly(
          "mag_units", [](const Log& l) { return units_or_none(l.log->mag_units); },
          "Units of mag ('gauss', 'uT', 'nT', 'counts'), None: counts or calibrated.")
      .def_property_readonly(
          "rate_hz", [](const Log& l) { return l.log->rate_hz; }, "Mean sampling rate [Hz].")
      .def_property_readonly(
          "duration_s", [](const Log& l) { return l.log->duration_s(); }, "Duration [s].")
      .def_property_readonly(
          "source", [](const Log& l) { return l.log->source; }, "The file(s) it came from.")
      .def_property_readonly(
          "decisions", [](const Log& l) { return l.log->decisions; },
          "What the reader decided (layout, units, time), one line each.")
      .def_property_readonly(
          "warnings", [](const Log& l) { return l.log->warnings; },
          "What the user should know (skipped rows, gaps), one line each.")
      .def("__len__", [](const Log& l) { return l.log->size(); })
      .def("__repr__", [](const Log& l) {
        const auto& g = *l.log;
        std::string sensors;
        auto add = [&sensors](bool has, const char* name) {
          if (!has) return;
          if (!sensors.empty()) sensors += ", ";
          sensors += name;
        };
        add(g.has_accel(), "acc");
        add(g.has_gyro(), "gyro");
        add(g.has_mag(), "mag");
        add(g.has_temp(), "temp");
        return fmt::format("<plumb.Log {}: {} samples, {:.1f} Hz, {:.1f} s; {}>", g.source,
                           g.size(), g.rate_hz, g.duration_s(), sensors);
      });

  m.def("read_log", &read_log, py::arg("path") = py::none(),
        "Reads a log file (CSV or whitespace text, or a bag) as the CLI does: keyword options "
        "as its reading flags. See plumb.read_log's docstring for the list.");
  m.def("_read_options", [] {
    py::list all = describe(options::split_registry());
    for (const auto& o : describe(options::read_registry())) all.append(o);
    return all;
  });
}

py::object view3(const std::vector<Eigen::Vector3d>& v, py::handle owner) {
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}},
                        {py::ssize_t{sizeof(Eigen::Vector3d)}, py::ssize_t{sizeof(double)}},
                        v.empty() ? nullptr : v.front().data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::object view1(const std::vector<double>& v, py::handle owner) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size())}, {py::ssize_t{sizeof(double)}},
                        v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

std::vector<Eigen::Vector3d> to_vec3(const py::handle& h, const char* what) {
  auto a = py::array_t<double, py::array::forcecast>::ensure(h);
  if (!a) throw InputError(fmt::format("{}: expected an array of numbers of shape (N, 3)", what));
  if (a.ndim() != 2 || a.shape(1) != 3)
    throw InputError(fmt::format("{}: expected an array of shape (N, 3), not {}", what,
                                 py::str(py::handle(h).attr("shape")).cast<std::string>()));
  const auto n = static_cast<std::size_t>(a.shape(0));
  std::vector<Eigen::Vector3d> v(n);
  if (a.strides(0) == 3 * sizeof(double) && a.strides(1) == sizeof(double)) {
    if (n) std::memcpy(v.front().data(), a.data(), n * sizeof(Eigen::Vector3d));
  } else {  // any other memory order: read through the strides, no intermediate copy
    const auto r = a.unchecked<2>();
    for (std::size_t i = 0; i < n; ++i) v[i] = Eigen::Vector3d(r(i, 0), r(i, 1), r(i, 2));
  }
  return v;
}

std::vector<double> to_vec1(const py::handle& h, const char* what) {
  auto a = py::array_t<double, py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 1)
    throw InputError(fmt::format("{}: expected a one-dimensional array of numbers", what));
  const auto r = a.unchecked<1>();
  std::vector<double> v(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = r(static_cast<py::ssize_t>(i));
  return v;
}

py::array_t<double> to_array(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c) w(r, c) = m(r, c);
  return a;
}

py::array_t<double> to_array(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  auto w = a.mutable_unchecked<1>();
  for (Eigen::Index i = 0; i < v.size(); ++i) w(i) = v[i];
  return a;
}

std::string fspath(const py::handle& p) {
  return py::str(py::module_::import("os").attr("fspath")(p)).cast<std::string>();
}

std::string expected_of(options::Kind k) {
  switch (k) {
    case options::Kind::kFlag:
      return "True or False";
    case options::Kind::kNumber:
      return "a number";
    case options::Kind::kInteger:
      return "a whole number";
    case options::Kind::kPath:
      return "a path";
    case options::Kind::kText:
    case options::Kind::kChoice:
    case options::Kind::kUnits:
      break;
  }
  return "a string";
}

py::object to_python(const options::Value& v, options::Kind k) {
  if (const auto* b = std::get_if<bool>(&v)) return py::bool_(*b);
  if (const auto* d = std::get_if<double>(&v))
    return k == options::Kind::kInteger ? py::object(py::int_(static_cast<long long>(*d)))
                                        : py::object(py::float_(*d));
  if (const auto* s = std::get_if<std::string>(&v)) return py::str(*s);
  return py::none();
}

void unknown_keyword(const char* function, const std::string& key) {
  throw py::type_error(fmt::format("{}() got an unexpected keyword argument '{}'", function, key));
}

std::shared_ptr<io::ImuLog> log_of(const py::handle& log_or_path) {
  if (py::isinstance<Log>(log_or_path)) return log_or_path.cast<Log&>().log;
  const std::string p = fspath(log_or_path);
  py::gil_scoped_release release;
  return std::make_shared<io::ImuLog>(io::read_log(p));
}

}  // namespace plumb::python

PYBIND11_MODULE(_plumb, m) {
  m.doc() = "plumb's C++ library, bound for Python (use the plumb package, not this module).";
  m.attr("__version__") = PLUMB_VERSION;
  plumb::python::bind_errors(m);
  plumb::python::bind_diagnostics(m);
  plumb::python::bind_log(m);
  plumb::python::bind_calibration(m);
  plumb::python::bind_noise_plan(m);
  plumb::python::bind_history(m);
  plumb::python::bind_replay(m);
}
