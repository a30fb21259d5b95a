// The gyroscope model choice by held-out motions (docs/gyro_model_choice.md): every candidate
// fitted, each motion predicted by the fit without it, the accelerometer's paired-t rule.

#include <fmt/format.h>

#include <cmath>
#include <exception>
#include <future>
#include <limits>
#include <optional>

#include "calib/gyro_choice_detail.hpp"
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

// Scores the fitted trials on the common motions and sets chosen and reason.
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
  const auto& t = c.trials[c.chosen];
  c.reason =
      best ? fmt::format(
                 "{} predicts the held-out motions better than {}: RMS {:.4f} vs {:.4f} "
                 "deg, a gain of {:.1f} standard errors",
                 t.name(), base.name(), t.rms_held_out_deg, base.rms_held_out_deg, t.t_vs_simplest)
           : fmt::format(
                 "{}: no richer model predicts the held-out motions better by {:g} "
                 "standard errors and {:g} %",
                 base.name(), o.min_t, 100.0 * o.min_gain);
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

std::string GyroModelTrial::name() const {
  return fmt::format("{}{}", g_sensitive ? "g-sensitive" : "matrix",
                     fit_bias ? " + fitted bias" : "");
}

GyroCalibration detail::choose_gyro_model(const io::ImuLog& log, const AccelCalibration& accel,
                                          const GyroCalibrationOptions& options) {
  // Two fits at a time (the machine's cores): each with the bias held, then the one that
  // refines it from its sibling's matrix and motions. Of the first two, the g-sensitive fit
  // takes the other's start (found on the rates as read) as soon as it is found.
  const auto cands = candidates(options);
  std::vector<GyroModelTrial> trials(cands.size());
  std::vector<GyroCalibration> fits(cands.size());
  std::vector<std::exception_ptr> errors(cands.size());
  std::vector<std::shared_ptr<const GyroFitMotions>> made(cands.size());
  auto sibling = [&](std::size_t i) -> std::optional<std::size_t> {
    for (std::size_t k = 0; k < cands.size(); ++k)
      if (cands[i].second && !cands[k].second && cands[k].first == cands[i].first) return k;
    return std::nullopt;
  };
  // Whatever a fit throws is kept for it, and nothing escapes: the other chain may be waiting
  // for this fit's start, which the fit gives as soon as it has it and which is given up (null)
  // here if it never had it.
  auto run = [&](std::size_t i, GyroShare share) {
    struct GiveUpStart {
      std::promise<std::shared_ptr<const GyroStart>>* promise;
      ~GiveUpStart() {
        if (promise == nullptr) return;
        try {
          promise->set_value(nullptr);
        } catch (const std::future_error&) {  // given already
        }
      }
    } give_up{share.start_out};
    auto& t = trials[i];
    try {
      GyroCalibrationOptions o = options;
      o.choose_model = false;
      o.g_sensitive = cands[i].first;
      o.fit_bias = cands[i].second;
      t.g_sensitive = o.g_sensitive;
      t.fit_bias = o.fit_bias;
      t.parameters = 12 + (o.g_sensitive ? 9 : 0) + (o.bias_temperature ? 3 : 0);
      const auto sib = sibling(i);
      bool has_sibling = false;  // some later fit starts from this one
      for (std::size_t k = 0; k < cands.size(); ++k) has_sibling |= sibling(k) == i;
      share.sibling = sib && trials[*sib].model ? &fits[*sib] : nullptr;
      share.sibling_motions = share.sibling ? made[*sib].get() : nullptr;
      share.made = has_sibling ? &made[i] : nullptr;
      fits[i] = calibrate_gyro_one(log, accel, o, &t.held_out_deg, share);
      t.model = fits[i].model;
      t.rms_fit_deg = fits[i].rms_after_deg;
    } catch (const DataError& e) {
      if (i == 0) errors[i] = std::current_exception();  // the simplest model must fit
      t.failure = e.what();
    } catch (...) {
      errors[i] = std::current_exception();
    }
  };
  // A chain per g-sensitivity: the fit with the bias held, then the one that refines it from
  // there. The chains run side by side, each refit as soon as its own first fit is done.
  std::vector<std::vector<std::size_t>> chains;
  for (std::size_t i = 0; i < cands.size(); ++i) {
    if (sibling(i)) continue;
    chains.push_back({i});
    for (std::size_t k = 0; k < cands.size(); ++k)
      if (sibling(k) == i) chains.back().push_back(k);
  }
  PLUMB_ENSURE(chains.size() <= 2, "at most two chains of gyroscope fits");
  std::vector<GyroShare> shares(chains.size());
  std::promise<std::shared_ptr<const GyroStart>> start;
  if (chains.size() == 2) {
    for (auto& sh : shares) sh.solver_threads = 1;
    const std::size_t a = chains[0].front(), b = chains[1].front();
    if (cands[a].first != cands[b].first) {
      // The matrix fit's start, on the rates as read, is the g-sensitive fit's too.
      const bool a_gives = !cands[a].first;
      shares[a_gives ? 0 : 1].start_out = &start;
      shares[a_gives ? 1 : 0].start_in = start.get_future().share();
    }
  }
  auto run_chain = [&](std::size_t c) {
    GyroShare share = shares[c];
    for (const std::size_t i : chains[c]) {
      run(i, share);
      share = GyroShare();  // the refit's sibling is set by run; no start to give or take
      share.solver_threads = shares[c].solver_threads;
    }
  };
  auto other = chains.size() == 2 ? std::async(std::launch::async, [&run_chain] { run_chain(1); })
                                  : std::future<void>();
  run_chain(0);
  if (other.valid()) other.get();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  GyroModelChoice choice;
  choice.trials = std::move(trials);
  decide(choice, options.choice);
  GyroCalibration out = std::move(fits[choice.chosen]);
  out.model_choice = std::move(choice);
  return out;
}

std::string GyroModelChoice::Table() const {
  std::string out = fmt::format(
      "gyroscope model choice: leave-one-motion-out, each of {} motions predicted by the fit "
      "made without it [deg]\n",
      compared_motions);
  out += fmt::format("  {:<26} {:>6}  {:>9}  {:>9}  {:>7}\n", "model", "params", "RMS fit",
                     "RMS held", "gain/se");
  for (std::size_t i = 0; i < trials.size(); ++i) {
    const auto& t = trials[i];
    if (!t.model) {
      out += fmt::format("  {:<26} {:>6}  not fitted: {}\n", t.name(), t.parameters, t.failure);
      continue;
    }
    out += fmt::format("  {:<26} {:>6}  {:>9.4f}  {:>9.4f}  {:>7}{}\n", t.name(), t.parameters,
                       t.rms_fit_deg, t.rms_held_out_deg,
                       i == 0 ? std::string("-") : fmt::format("{:.2f}", t.t_vs_simplest),
                       i == chosen ? "  <- chosen" : "");
  }
  out += "  " + reason + "\n";
  return out;
}

}  // namespace plumb::calib
