// plumb.replay: a finished log replayed as `plumb view` shows it (view::replay), each state
// as the page's JSON reads it, parsed into Python's types.

#include "plumb/view/replay.hpp"

#include "bindings.hpp"
#include "plumb/view/state_json.hpp"

namespace plumb::python {
namespace {

struct Replay {
  view::Replay r;
};

// The state at or before `t` [s] as the page's /state?t= returns it, without the end's
// calibration (plumb.calibrate gives that).
py::object state_at(const Replay& self, double t) {
  const std::size_t i = self.r.index_at(t);
  view::ViewState v(self.r.states[i], i + 1 == self.r.states.size(),
                    i + 1 == self.r.states.size() ? "the log's end" : "");
  v.replay = view::ReplayPosition{self.r.t_s[i], self.r.end_s, self.r.step_s};
  return py::module_::import("json").attr("loads")(view::to_json(v));
}

}  // namespace

void bind_replay(py::module_& m) {
  py::class_<Replay>(m, "Replay",
                     "A finished log replayed as plumb view shows it: the still intervals and "
                     "poses inspect finds in the whole log, sliced along the log's time.")
      .def_property_readonly(
          "times",
          [](const Replay& s) { return py::array_t<double>(s.r.t_s.size(), s.r.t_s.data()); },
          "Time of each state kept, from the log's first sample [s].")
      .def_property_readonly(
          "step_s", [](const Replay& s) { return s.r.step_s; }, "Time between states [s].")
      .def_property_readonly(
          "end_s", [](const Replay& s) { return s.r.end_s; }, "The log's span [s].")
      .def_property_readonly(
          "poses", [](const Replay& s) { return s.r.detection.poses.size(); },
          "Poses found in the whole log (inspect's count).")
      .def_property_readonly(
          "detection_error", [](const Replay& s) { return s.r.detection_error; },
          "Why no poses were found, or ''.")
      .def("state", &state_at, py::arg("t"),
           "The state at or before t [s] as a dict, the page's JSON (docs/live_view.md).")
      .def("__len__", [](const Replay& s) { return s.r.states.size(); })
      .def("__repr__", [](const Replay& s) {
        return "<plumb.Replay " + std::to_string(s.r.states.size()) + " states, " +
               std::to_string(s.r.detection.poses.size()) + " poses>";
      });
  m.def(
      "replay",
      [](const py::object& log_or_path, std::optional<double> step_s) {
        const std::shared_ptr<io::ImuLog> log = log_of(log_or_path);
        py::gil_scoped_release release;
        const double step = step_s ? *step_s : view::replay_step(view::replay_span_s(*log));
        return Replay{view::replay(*log, {}, step, log->source)};
      },
      py::arg("log"), py::arg("step_s") = py::none(),
      "Replays a finished log (a plumb.Log or a path) as plumb view does: a state every "
      "step_s seconds (default: 0.25 s, or coarser to keep at most 2000).");
}

}  // namespace plumb::python
