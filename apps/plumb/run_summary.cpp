#include "run_summary.hpp"

#include <fmt/format.h>

#include "plumb/formats/json.hpp"
#include "plumb/formats/json_writer.hpp"

namespace plumb::cli {
namespace {

using formats::json::num;
using formats::json::Object;
using formats::json::str;

std::string axis(const noise::AxisNoise& a, double rate_hz) {
  const auto& f = a.fit;
  Object o(6);
  o.add("name", str(a.name))
      .add("unit", str(a.unit))
      .add("adev_1s", num(a.adev_1s))
      .add("white", num(f.fit.white))
      .add("white_sigma", num(f.sigma.white))
      .add("white_discrete", num(f.fit.white_discrete(rate_hz)))
      .add("bias_instability", num(f.fit.bias_instability))
      .add("bias_instability_sigma", num(f.sigma.bias_instability))
      .add("random_walk", num(f.random_walk_reported))
      .add("random_walk_sigma", num(f.sigma.rate_random_walk))
      .add("random_walk_is_bound", f.random_walk_is_bound ? "true" : "false")
      .add("chi2_per_dof", num(f.chi2_per_dof));
  return o.text();
}

// A model choice's table as a JSON array, one object per candidate.
std::string trial_rows(const std::vector<RunSummary::ModelTrial>& trials, const char* t_key) {
  std::string rows = "[";
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const auto& t = trials[i];
    auto opt = [](const std::optional<double>& v) { return v ? num(*v) : std::string("null"); };
    Object row(4);
    row.add("model", str(t.model))
        .add("parameters", std::to_string(t.parameters))
        .add("rmse_fit", opt(t.rmse_fit))
        .add("rmse_held_out", opt(t.rmse_held_out))
        .add(t_key, opt(t.t_vs_simplest))
        .add("failure", t.failure.empty() ? "null" : str(t.failure))
        .add("chosen", t.chosen ? "true" : "false");
    rows += fmt::format("{}\n    {}", i ? "," : "", row.text());
  }
  return rows + "\n  ]";
}

// The run's diagnostics as a JSON array, one object each: code, severity, sensor, message and
// the figures it quotes.
std::string diagnostic_rows(const Diagnostics& diagnostics) {
  std::string rows = "[";
  for (std::size_t i = 0; i < diagnostics.size(); ++i) {
    const auto& d = diagnostics[i];
    Object values(6);
    for (const auto& [name, v] : d.values) values.add(name, num(v));
    Object row(4);
    row.add("code", str(to_string(d.code)))
        .add("severity", str(d.severity == Severity::kWarning ? "warning" : "note"))
        .add("sensor", str(to_string(d.sensor)))
        .add("message", str(d.message))
        .add("values", d.values.empty() ? std::string("{}") : values.text());
    rows += fmt::format("{}\n    {}", i ? "," : "", row.text());
  }
  return rows + (diagnostics.empty() ? "]" : "\n  ]");
}

}  // namespace

std::string_view status_name(ExitCode code) {
  switch (code) {
    case ExitCode::kOk:
      return "ok";
    case ExitCode::kUsage:
      return "usage";
    case ExitCode::kBadInput:
      return "bad_input";
    case ExitCode::kUnsupported:
      return "unsupported";
    case ExitCode::kInternal:
      break;
  }
  return "internal";
}

std::string summary_json(const RunSummary& s) {
  Object root(0);
  root.add("plumb", str(PLUMB_VERSION))
      .add("command", str(s.command))
      .add("exit_code", std::to_string(static_cast<int>(s.exit_code)))
      .add("status", str(status_name(s.exit_code)))
      .add("error", s.exit_code == ExitCode::kOk ? "null" : str(s.error));
  if (!s.log.empty()) {
    Object log(2);
    log.add("source", str(s.log))
        .add("samples", std::to_string(s.samples))
        .add("rate_hz", num(s.rate_hz))
        .add("duration_s", num(s.duration_s));
    for (const auto& [key, src] :
         {std::pair{"imu_source", &s.imu_source}, std::pair{"mag_source", &s.mag_source}}) {
      if (src->stage == io::AutopilotStage::kNotAutopilot) continue;
      Object o(4);
      o.add("message", str(src->message))
          .add("stage", str(src->stage == io::AutopilotStage::kRaw ? "raw" : "corrected"))
          .add("device_id", std::to_string(src->device_id));
      log.add(key, o.text());
    }
    root.add("log", log.text());
  }
  root.add("warnings", formats::json::strings(s.warnings))
      .add("written", formats::json::strings(s.written));
  if (!s.diagnostics.empty()) root.add("diagnostics", diagnostic_rows(s.diagnostics));
  if (s.calibration) {
    std::string cal = formats::to_json(*s.calibration);
    if (!cal.empty() && cal.back() == '\n') cal.pop_back();
    root.add("calibration", formats::json::indented(cal, 2));
  }
  if (!s.accel_model_choice.empty())
    root.add("accel_model_choice", trial_rows(s.accel_model_choice, "t_vs_linear"));
  if (!s.gyro_model_choice.empty())
    root.add("gyro_model_choice", trial_rows(s.gyro_model_choice, "t_vs_simplest"));
  if (s.noise) {
    std::string axes = "[";
    for (std::size_t i = 0; i < s.noise->axes.size(); ++i)
      axes += fmt::format("{}\n      {}", i ? "," : "", axis(s.noise->axes[i], s.noise->rate_hz));
    axes += s.noise->axes.empty() ? "]" : "\n    ]";
    Object noise(2);
    noise.add("segments", std::to_string(s.noise->segments)).add("axes", axes);
    root.add("noise", noise.text());
  }
  return root.text() + "\n";
}

}  // namespace plumb::cli
