#include "plumb/calib/accel_model_choice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <future>

#include "calib/accel_fit_detail.hpp"
#include "plumb/core/error.hpp"
#include "plumb/core/stats.hpp"

namespace plumb::calib {

double paired_gain_t(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t m = a.size();
  if (m < 3 || b.size() != m) return 0.0;
  double mean = 0, sq = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const double d = a[j] * a[j] - b[j] * b[j];
    mean += d;
    sq += d * d;
  }
  const auto n = static_cast<double>(m);
  mean /= n;
  const double var = std::max(0.0, sq / n - mean * mean) * n / (n - 1);
  const double se = std::sqrt(var / n);
  return se > 0 ? mean / se : (mean > 0 ? std::numeric_limits<double>::infinity() : 0.0);
}

bool AccelModelChoiceOptions::IsValid(std::string* error) const {
  auto bad = [&](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (candidates.empty()) return bad("the model choice needs at least one candidate");
  if (!(min_t >= 0)) return bad("min_t must not be negative");
  if (!(min_gain >= 0 && min_gain < 1)) return bad("min_gain must be in [0, 1)");
  return true;
}

AccelCrossValidation cross_validate_accel(const std::vector<detect::StillPose>& poses,
                                          const AccelFitOptions& options,
                                          const AccelFitSummary& full) {
  PLUMB_ENSURE(full.pose_sigma.size() == poses.size(),
               "cross_validate_accel: the fit is not of these poses");
  std::vector<std::size_t> held;
  for (std::size_t j = 0; j < poses.size(); ++j)
    if (poses[j].piece_of < 0 && !poses[j].quasi_static) held.push_back(j);
  // The refits are independent: every other one on a second thread, each with its own terms.
  std::vector<double> residual(held.size());
  auto run = [&](std::size_t first) {
    auto terms = detail::norm_terms(poses, full.model, full.pose_sigma);
    for (std::size_t i = first; i < held.size(); i += 2) {
      const std::size_t j = held[i];
      terms[j].included = false;
      const auto fit =
          detail::solve_norm(terms, full.model, full.gravity, options.max_iterations, false, true);
      terms[j].included = true;
      residual[i] =
          fit.model.apply(poses[j].accel_mean_raw, poses[j].temp_mean_c).norm() - full.gravity;
    }
  };
  auto odd = std::async(std::launch::async, [&run] { run(1); });
  run(0);
  odd.get();
  AccelCrossValidation cv;
  cv.held_out = std::move(held);
  cv.residual = std::move(residual);
  cv.rmse = rms(cv.residual);
  return cv;
}

AccelModelChoice choose_accel_model(const std::vector<detect::StillPose>& poses,
                                    const AccelFitOptions& base,
                                    const AccelModelChoiceOptions& options) {
  AccelModelChoice choice;
  std::vector<models::AccelModelKind> kinds = {models::AccelModelKind::kLinear};
  for (auto k : options.candidates)
    if (k != models::AccelModelKind::kLinear) kinds.push_back(k);
  for (auto kind : kinds) {
    AccelModelTrial t;
    t.kind = kind;
    t.parameters = 9 + models::extra_param_count(kind);
    AccelFitOptions o = base;
    o.model = kind;
    if (kind == models::AccelModelKind::kTemperature &&
        std::any_of(poses.begin(), poses.end(),
                    [](const detect::StillPose& p) { return !std::isfinite(p.temp_mean_c); })) {
      t.status = FitStatus::kRefused;
      t.failure = "no temperature column in the log";
      choice.trials.push_back(std::move(t));
      continue;
    }
    try {
      t.fit = fit_accel(poses, o);
      t.cv = cross_validate_accel(poses, o, *t.fit);
      t.status = t.fit->status;
    } catch (const DataError& e) {
      if (kind == models::AccelModelKind::kLinear) throw;
      t.status = FitStatus::kRefused;
      t.failure = e.what();
      t.fit.reset();
    }
    choice.trials.push_back(std::move(t));
  }
  const auto& seed = choice.trials.front().cv;
  const std::size_t m = seed.residual.size();
  std::optional<std::size_t> best;
  for (std::size_t i = 1; i < choice.trials.size(); ++i) {
    auto& t = choice.trials[i];
    if (!t.fit || t.cv.residual.size() != m || m < 3) continue;
    t.t_vs_linear = paired_gain_t(seed.residual, t.cv.residual);
    const bool passes =
        t.t_vs_linear > options.min_t && t.cv.rmse < (1.0 - options.min_gain) * seed.rmse;
    if (passes && (!best || t.cv.rmse < choice.trials[*best].cv.rmse)) best = i;
  }
  choice.chosen = best.value_or(0);
  choice.min_t = options.min_t;
  choice.min_gain = options.min_gain;
  return choice;
}

std::string describe(const AccelModelChoice& choice) {
  if (choice.chosen == 0)
    return fmt::format(
        "linear: no extended model predicts the held-out poses better by {:g} standard errors and "
        "{:g} %",
        choice.min_t, 100.0 * choice.min_gain);
  const auto& t = choice.trials[choice.chosen];
  return fmt::format(
      "{} predicts the held-out poses better than the linear model: RMSE {:.4g} vs {:.4g}, a "
      "gain of {:.1f} standard errors",
      models::to_string(t.kind), t.cv.rmse, choice.trials.front().cv.rmse, t.t_vs_linear);
}

}  // namespace plumb::calib
