// The gyroscope model choice by held-out motions (docs/gyro_model_choice.md): every candidate
// fitted, each motion predicted by the fit without it, the accelerometer's paired-t rule.

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <future>
#include <limits>
#include <optional>

#include "calib/gyro_problem_data.hpp"
#include "plumb/calib/accel_model_choice.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {
namespace {

// The candidates (g-sensitive, fitted bias) `o` leaves free, the simplest first.
std::vector<std::pair<bool, bool>> candidates(const GyroCalibrationOptions& o) {
  const bool vary_bias = o.choice.vary_bias && !o.bias_temperature;
  const std::vector<bool> gs = o.choice.vary_g_sensitivity ? std::vector<bool>{false, true}
                                                           : std::vector<bool>{o.g_sensitive};
  const std::vector<bool> fb =
      vary_bias ? std::vector<bool>{false, true} : std::vector<bool>{o.fit_bias};
  std::vector<std::pair<bool, bool>> out;
  for (const bool g : gs)
    for (const bool b : fb) out.emplace_back(g, b);
  return out;
}

// The motions every fitted candidate's fit used (its held-out error finite).
std::vector<std::size_t> common_motions(const std::vector<GyroModelTrial>& trials) {
  std::vector<std::size_t> common;
  const std::size_t n = trials.front().held_out_deg.size();
  for (std::size_t j = 0; j < n; ++j) {
    bool all = true;
    for (const auto& t : trials)
      if (t.model) all &= std::isfinite(t.held_out_deg[j]);
    if (all) common.push_back(j);
  }
  return common;
}

// The paired t statistic of the gain of `t` over `base` on the motions `idx`: the mean of
// e_base² − e_t² over its standard error.
double paired_t(const GyroModelTrial& base, const GyroModelTrial& t,
                const std::vector<std::size_t>& idx) {
  std::vector<double> eb, et;
  for (const std::size_t j : idx) {
    eb.push_back(base.held_out_deg[j]);
    et.push_back(t.held_out_deg[j]);
  }
  return paired_gain_t(eb, et);
}

// Scores the fitted trials on the common motions and sets chosen and reason (with the
// thresholds it quotes).
void decide(GyroModelChoice& c, const GyroModelChoiceOptions& o) {
  const auto idx = common_motions(c.trials);
  c.compared_motions = idx.size();
  for (auto& t : c.trials) {
    if (!t.model) continue;
    std::vector<double> e;
    for (const std::size_t j : idx) e.push_back(t.held_out_deg[j]);
    t.rms_held_out_deg = rms(e);
  }
  const auto& base = c.trials.front();
  std::optional<std::size_t> best;
  for (std::size_t i = 1; i < c.trials.size(); ++i) {
    auto& t = c.trials[i];
    if (!t.model || idx.size() < 3) continue;
    t.t_vs_simplest = paired_t(base, t, idx);
    const bool passes = t.t_vs_simplest > o.min_t &&
                        t.rms_held_out_deg < (1.0 - o.min_gain) * base.rms_held_out_deg;
    if (passes && (!best || t.rms_held_out_deg < c.trials[*best].rms_held_out_deg)) best = i;
  }
  c.chosen = best.value_or(0);
  c.reason = best ? GyroChoiceReason::kRicherPredictsBetter : GyroChoiceReason::kNoneBetter;
  c.min_t = o.min_t;
  c.min_gain = o.min_gain;
}

}  // namespace

bool GyroModelChoiceOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (!(min_t >= 0)) return bad("the gyro model choice's min_t must not be negative");
  if (!(min_gain >= 0 && min_gain < 1))
    return bad("the gyro model choice's min_gain must be in [0, 1)");
  return true;
}

std::string GyroModelTrial::name() const { return GyroModelSpec{g_sensitive, fit_bias}.name(); }

namespace {

// Runs task(0) ... task(n − 1), up to `threads` at once: on this thread and on threads of the
// call's own that each take the next task not yet taken.
template <typename Task>
void run_tasks(std::size_t n, int threads, const Task& task) {
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k; (k = next++) < n;) task(k);
  };
  std::vector<std::future<void>> others;
  const auto extra = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, threads))) - 1;
  for (std::size_t t = 0; t < extra; ++t) others.push_back(std::async(std::launch::async, worker));
  worker();
  for (auto& f : others) f.get();
}

}  // namespace

GyroCalibration choose_gyro_model(const GyroProblem& problem,
                                  const GyroCalibrationOptions& options) {
  // One task per g-sensitivity: the fit with the bias held and the one that refines it from
  // there (fit_candidates). The tasks share nothing but the problem.
  const auto cands = candidates(options);
  std::vector<detail::CandidateRequest> tasks;
  for (const auto& [g, fb] : cands) {
    if (tasks.empty() || tasks.back().g_sensitive != g) tasks.push_back({g, false, false, true});
    (fb ? tasks.back().fitted : tasks.back().held) = true;
  }
  const int threads = std::max(1, options.num_threads);
  const int concurrent = std::min(threads, static_cast<int>(tasks.size()));
  for (auto& t : tasks) t.solver_threads = std::max(1, threads / concurrent);
  std::vector<std::vector<detail::CandidateFit>> done(tasks.size());
  run_tasks(tasks.size(), concurrent,
            [&](std::size_t k) { done[k] = detail::fit_candidates(problem, tasks[k], options); });
  std::vector<detail::CandidateFit> fits;
  for (auto& d : done)
    for (auto& f : d) fits.push_back(std::move(f));
  std::vector<GyroModelTrial> trials(cands.size());
  for (std::size_t i = 0; i < cands.size(); ++i) {
    auto& t = trials[i];
    t.g_sensitive = cands[i].first;
    t.fit_bias = cands[i].second;
    t.parameters = 12 + (t.g_sensitive ? 9 : 0) + (options.bias_temperature ? 3 : 0);
    if (!fits[i].error) {
      t.status = fits[i].calibration.status;
      t.model = fits[i].calibration.model;
      t.rms_fit_deg = fits[i].calibration.rms_after_deg;
      t.held_out_deg = std::move(fits[i].held_out_deg);
      continue;
    }
    // A richer candidate the data cannot support is reported as not fitted; the simplest must fit.
    try {
      std::rethrow_exception(fits[i].error);
    } catch (const DataError& e) {
      if (i == 0) throw;
      t.status = FitStatus::kRefused;
      t.failure = e.what();
    }
  }
  GyroModelChoice choice;
  choice.trials = std::move(trials);
  decide(choice, options.choice);
  GyroCalibration out = std::move(fits[choice.chosen].calibration);
  out.model_choice = std::move(choice);
  return out;
}

}  // namespace plumb::calib
