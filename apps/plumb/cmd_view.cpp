// plumb view LOG: the live page for a finished log, its still intervals and poses found as
// `plumb inspect` finds them and replayed along the log's time, with a time slider over the
// states kept.

#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/calib/pipeline.hpp"
#include "plumb/core/error.hpp"
#include "plumb/report/calibration_report.hpp"
#include "plumb/report/html_report.hpp"
#include "plumb/view/replay.hpp"
#include "plumb/view/state_json.hpp"
#include "view_server.hpp"

namespace plumb::cli {
namespace {

struct ViewArgs {
  LogArgs log;
  detect::PoseDetectionOptions detection;
  options::ViewSettings view;
  bool quiet = false;
};

std::atomic<bool> g_stop{false};
extern "C" void on_stop(int) { g_stop = true; }

// The log calibrated as `plumb calibrate LOG` would; the page's end state shows it (nothing
// is written).
// Returns the HTML report, empty when the log does not calibrate.
std::string add_calibration(view::ViewState& end, const io::ImuLog& log) {
  try {
    calib::CalibrationOptions o;
    o.generator = std::string("plumb ") + PLUMB_VERSION + " view";
    const calib::CalibrationResult r = calib::calibrate(log, o);
    end.calibration = r.calibration;
    end.report = true;
    return report::render_html(report::calibration_report(log, r, {}));
  } catch (const Error& e) {
    end.calibration_error = e.what();
    return {};
  }
}

void run(ViewArgs& a) {
  a.log.check_one_source();
  check_files(a.log.inputs(), {});
  a.view.enabled = true;  // `plumb view` is the page
  const io::ImuLog log = a.log.read_log();
  if (!log.has_accel() && !log.has_mag())
    throw InputError(
        fmt::format("{}: no accelerometer or magnetometer columns to replay", log.source));
  view::ReplayOptions ro;
  ro.detection = a.detection;
  std::string why;
  if (!ro.detection.IsValid(&why)) throw CLI::ValidationError("view", why);
  const view::Replay replay =
      view::replay(log, ro, view::replay_step(view::replay_span_s(log)), log.source);

  view::ViewState end(replay.states.back(), true, "the log's end");
  end.replay = view::ReplayPosition{replay.t_s.back(), replay.end_s, replay.step_s};
  auto state_at = [&replay, &end](double t) {
    const std::size_t i = replay.index_at(t);
    if (i + 1 == replay.states.size()) return view::to_json(end);
    view::ViewState v(replay.states[i]);
    v.replay = view::ReplayPosition{replay.t_s[i], replay.end_s, replay.step_s};
    return view::to_json(v);
  };
  // Calibrated before the server starts: its threads read `end` from then on.
  std::string report_html = add_calibration(end, log);
  const auto server = start_view(a.view, state_at);
  if (!report_html.empty()) server->set_report(std::move(report_html));
  server->publish(view::to_json(end));
  const capture::RecorderState& last = end.live;
  note(a.quiet, fmt::format("view: {} replayed: {} poses, coverage {} of {} cells, {} states "
                            "every {:g} s",
                            log.source, last.poses, last.cells_covered, capture::kCoverageCells,
                            replay.states.size(), replay.step_s));
  if (!replay.detection_error.empty())
    note(a.quiet, "view: no still intervals: " + replay.detection_error);
  if (!end.calibration_error.empty())
    note(a.quiet, "view: not calibrated: " + end.calibration_error);

  g_stop = false;
  struct sigaction sa {
  }, old_int{}, old_term{};
  sa.sa_handler = on_stop;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &old_int);
  ::sigaction(SIGTERM, &sa, &old_term);
  serve_until(*server, g_stop);
  ::sigaction(SIGINT, &old_int, nullptr);
  ::sigaction(SIGTERM, &old_term, nullptr);
}

}  // namespace

void add_view(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  auto* sub = app.add_subcommand(
      "view", "Serve the live page for a finished log, its poses as inspect finds them");
  a->log.add_to(*sub);
  add_detection_flags(*sub, a->detection);
  add_view_flags(*sub, a->view);
  sub->add_flag("-q,--quiet", a->quiet, "Print only the address");
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
