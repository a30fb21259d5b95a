// plumb.Store: the calibration store (plumb/history/store.hpp) with its repeatability and
// drift (plumb/history/repeatability.hpp), as numpy arrays and dicts.

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "bindings.hpp"
#include "options.hpp"
#include "plumb/core/error.hpp"
#include "plumb/history/repeatability.hpp"
#include "plumb/history/store.hpp"

namespace plumb::python {
namespace {

struct PyStore {
  std::shared_ptr<history::Store> store;
};

// The registry's history options (options::history_registry()) from keywords.
history::HistoryOptions options_of(const py::kwargs& kwargs, const char* function) {
  history::HistoryOptions o;
  for (const auto& [k, v] : kwargs) {
    const std::string key = py::str(k);
    if (!apply_keyword(options::history_registry(), o, key, v)) unknown_keyword(function, key);
  }
  return o;
}

// One group over the sessions: values, sigmas and covariances, NaN where a session lacks it.
py::dict group_arrays(const std::vector<history::Session>& sessions, const std::string& name) {
  const history::ParameterGroup* first = nullptr;
  for (const auto& s : sessions)
    if (!first) first = s.group(name);
  const auto n = static_cast<py::ssize_t>(sessions.size()), k = first->value.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  py::array_t<double> value({n, k}), sigma({n, k}), cov({n, k, k});
  auto v = value.mutable_unchecked<2>();
  auto sg = sigma.mutable_unchecked<2>();
  auto c = cov.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto* g = sessions[i].group(name);
    const bool same = g && g->unit == first->unit && g->value.size() == k;
    for (py::ssize_t a = 0; a < k; ++a) {
      v(i, a) = same ? g->value[a] : nan;
      sg(i, a) = same ? std::sqrt(g->covariance(a, a)) : nan;
      for (py::ssize_t b = 0; b < k; ++b) c(i, a, b) = same ? g->covariance(a, b) : nan;
    }
  }
  py::dict d;
  d["unit"] = first->unit;
  d["names"] = first->names;
  d["value"] = value;
  d["sigma"] = sigma;
  d["covariance"] = cov;
  return d;
}

py::dict sessions_dict(const std::vector<history::Session>& sessions) {
  const auto n = static_cast<py::ssize_t>(sessions.size());
  py::array_t<long long> id(n);
  py::array_t<double> recorded(n), added(n);
  py::array_t<bool> refused(n);
  py::list device, log, sha, reason;
  std::vector<std::string> groups;
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& s = sessions[i];
    id.mutable_at(i) = s.id;
    recorded.mutable_at(i) = s.recording.recorded_unix_s;
    added.mutable_at(i) = s.added_unix_s;
    refused.mutable_at(i) = s.refused;
    device.append(s.recording.device);
    log.append(s.recording.log_name);
    sha.append(s.recording.log_sha256);
    reason.append(s.reason);
    for (const auto& g : s.groups)
      if (std::find(groups.begin(), groups.end(), g.name) == groups.end()) groups.push_back(g.name);
  }
  py::dict params;
  for (const auto& g : groups) params[py::str(g)] = group_arrays(sessions, g);
  py::dict d;
  d["id"] = id;
  d["device"] = device;
  d["recorded_unix_s"] = recorded;
  d["added_unix_s"] = added;
  d["log"] = log;
  d["log_sha256"] = sha;
  d["refused"] = refused;
  d["reason"] = reason;
  d["parameters"] = params;
  return d;
}

py::dict repeatability_dict(const history::GroupRepeatability& g) {
  py::dict d;
  d["group"] = g.group;
  d["unit"] = g.unit;
  d["names"] = g.names;
  d["sessions"] = g.sessions;
  d["mean"] = to_array(g.mean);
  d["mean_sigma"] = to_array(g.mean_sigma);
  d["scatter"] = to_array(g.scatter);
  d["predicted"] = to_array(g.predicted);
  d["chi2"] = g.chi2;
  d["dof"] = g.dof;
  d["p_value"] = g.p_value;
  d["consistent"] = g.consistent;
  return d;
}

py::list drift_list(const std::vector<history::SessionDrift>& drift) {
  py::list out;
  for (const auto& s : drift)
    for (const auto& g : s.groups) {
      py::dict d;
      d["session"] = s.session_id;
      d["group"] = g.group;
      d["unit"] = g.unit;
      d["mahalanobis"] = g.mahalanobis;
      d["dof"] = g.dof;
      d["p_value"] = g.p_value;
      d["drifted"] = g.drifted;
      py::list moved;
      for (const auto& m : g.moved) moved.append(py::make_tuple(m.name, m.change, m.z));
      d["moved"] = moved;
      out.append(d);
    }
  return out;
}

std::int64_t add(PyStore& s, const py::handle& result, const std::string& device,
                 const py::object& path) {
  std::shared_ptr<io::ImuLog> log;
  const auto* r = calibration_result_of(result, &log);
  if (!r) throw InputError("Store.add takes a plumb.CalibrationResult (from plumb.calibrate)");
  std::vector<std::string> files;
  if (!path.is_none())
    files.push_back(fspath(path));
  else if (std::filesystem::is_regular_file(log->source))
    files.push_back(log->source);
  return s.store->add(*r, history::recording_of(*log, files, device));
}

}  // namespace

void bind_history(py::module_& m) {
  py::class_<PyStore>(m, "Store",
                      "A calibration store (SQLite): every calibration of every device, with "
                      "repeatability and drift (docs/history.md).")
      .def(py::init([](const py::object& path, bool read_only) {
             return PyStore{std::make_shared<history::Store>(
                 fspath(path),
                 read_only ? history::Store::Access::kRead : history::Store::Access::kReadWrite)};
           }),
           py::arg("path"), py::arg("read_only") = false,
           "Opens the store at path (created when absent unless read_only).")
      .def("add", &add, py::arg("result"), py::kw_only(), py::arg("device"),
           py::arg("path") = py::none(),
           "Adds a plumb.calibrate result as a session of device; path: the log's file (its "
           "hash and time), by default the result's log. Returns the session's id.")
      .def("devices", [](const PyStore& s) { return s.store->devices(); })
      .def(
          "sessions",
          [](const PyStore& s, const std::string& device) {
            return sessions_dict(s.store->sessions(device));
          },
          py::arg("device") = "",
          "The sessions (of device, or all) as arrays: id, recorded_unix_s, refused, ..., and "
          "parameters: {group: {names, unit, value (n, k), sigma (n, k), covariance (n, k, k)}}.")
      .def(
          "repeatability",
          [](const PyStore& s, const std::string& device, const py::kwargs& kwargs) {
            const auto o = options_of(kwargs, "repeatability");
            py::list out;
            for (const auto& g : history::device_history(*s.store, device, o).repeatability)
              out.append(repeatability_dict(g));
            return out;
          },
          py::arg("device"),
          "Each group's chi-square of the sessions about their weighted mean, dof, p_value; "
          "keywords: the history options (alpha, drift_alpha, drift_z).")
      .def(
          "drift",
          [](const PyStore& s, const std::string& device, const py::kwargs& kwargs) {
            const auto o = options_of(kwargs, "drift");
            return drift_list(history::device_history(*s.store, device, o).drift);
          },
          py::arg("device"),
          "Each later session's groups against the sessions before: mahalanobis, p_value, "
          "drifted, moved [(name, change, z)]; keywords as repeatability's.")
      .def(
          "for_time",
          [](const PyStore& s, const std::string& device, double unix_s) -> py::object {
            const auto found = s.store->for_time(device, unix_s);
            if (!found) return py::none();
            py::dict d;
            d["session"] = found->id;
            d["recorded_unix_s"] = found->recording.recorded_unix_s;
            d["log"] = found->recording.log_name;
            d["calibration"] = py::cast(Calibration{*found->calibration, {}});
            return d;
          },
          py::arg("device"), py::arg("unix_s"),
          "The latest calibrated session of device recorded at or before unix_s (None if none).")
      .def("integrity_check", [](const PyStore& s) { return s.store->integrity_check(); });
  m.def(
      "_history_options", [] { return describe(options::history_registry()); },
      "The registry's history options: [{name, default, doc, kind, unit, ...}].");
}

}  // namespace plumb::python
