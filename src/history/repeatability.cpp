#include "plumb/history/repeatability.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "plumb/core/error.hpp"
#include "plumb/history/chi_square.hpp"

namespace plumb::history {
namespace {

// The pseudo-inverse of a covariance and its rank: a component a session reports no
// uncertainty for (sigma 0) carries no weight instead of infinite weight.
struct Information {
  Eigen::MatrixXd inverse;
  int rank = 0;
};

Information information(const Eigen::MatrixXd& c) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(c);
  const Eigen::VectorXd ev = es.eigenvalues();
  const double tol = 1e-12 * std::max(ev.cwiseAbs().maxCoeff(), 0.0);
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(ev.size());
  Information out;
  for (Eigen::Index k = 0; k < ev.size(); ++k)
    if (ev[k] > tol && ev[k] > 0) {
      inv[k] = 1.0 / ev[k];
      ++out.rank;
    }
  out.inverse = es.eigenvectors() * inv.asDiagonal() * es.eigenvectors().transpose();
  return out;
}

// x̄ = (Σ C_i⁻¹)⁻¹ Σ C_i⁻¹ x_i, its covariance, and the sessions' χ² about it.
struct WeightedMean {
  Eigen::VectorXd mean;
  Eigen::MatrixXd covariance;
  double chi2 = 0;
  int dof = 0;
};

WeightedMean weighted_mean(const std::vector<const ParameterGroup*>& groups) {
  const Eigen::Index n = groups.front()->value.size();
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd weighted = Eigen::VectorXd::Zero(n);
  std::vector<Information> each;
  int ranks = 0;
  for (const auto* g : groups) {
    each.push_back(information(g->covariance));
    info += each.back().inverse;
    weighted += each.back().inverse * g->value;
    ranks += each.back().rank;
  }
  const Information total = information(info);
  WeightedMean out{total.inverse * weighted, total.inverse, 0.0, ranks - total.rank};
  for (std::size_t i = 0; i < groups.size(); ++i) {
    const Eigen::VectorXd r = groups[i]->value - out.mean;
    out.chi2 += r.dot(each[i].inverse * r);
  }
  return out;
}

// The sessions' groups called `name` in the first one's unit and size, in order.
std::vector<const ParameterGroup*> groups_named(const std::vector<const Session*>& sessions,
                                                const std::string& name) {
  std::vector<const ParameterGroup*> out;
  for (const auto* s : sessions)
    if (const auto* g = s->group(name))
      if (out.empty() ||
          (g->unit == out.front()->unit && g->value.size() == out.front()->value.size()))
        out.push_back(g);
  return out;
}

std::vector<const Session*> calibrated(const std::vector<Session>& sessions) {
  std::vector<const Session*> out;
  for (const auto& s : sessions)
    if (!s.refused) out.push_back(&s);
  return out;
}

// Group names in the order the sessions first have them.
std::vector<std::string> group_names(const std::vector<const Session*>& sessions) {
  std::vector<std::string> out;
  for (const auto* s : sessions)
    for (const auto& g : s->groups)
      if (std::find(out.begin(), out.end(), g.name) == out.end()) out.push_back(g.name);
  return out;
}

GroupRepeatability repeatability_of(const std::vector<const ParameterGroup*>& groups,
                                    const HistoryOptions& o) {
  const ParameterGroup& first = *groups.front();
  const WeightedMean wm = weighted_mean(groups);
  GroupRepeatability r;
  r.group = first.name;
  r.unit = first.unit;
  r.names = first.names;
  r.sessions = groups.size();
  r.mean = wm.mean;
  r.mean_sigma = wm.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  r.chi2 = wm.chi2;
  r.dof = wm.dof;
  r.p_value = chi_square_sf(wm.chi2, wm.dof);
  r.consistent = r.p_value >= o.alpha;
  const auto n = static_cast<double>(groups.size());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(first.value.size()), var = sum, sigma2 = sum;
  for (const auto* g : groups) sum += g->value;
  for (const auto* g : groups) {
    var += (g->value - sum / n).cwiseAbs2();
    sigma2 += g->covariance.diagonal();
  }
  r.scatter = (var / (n - 1)).cwiseSqrt();
  r.predicted = (sigma2 / n).cwiseSqrt();
  return r;
}

GroupDrift drift_of(const ParameterGroup& now, const std::vector<const ParameterGroup*>& before,
                    const HistoryOptions& o) {
  const WeightedMean wm = weighted_mean(before);
  const Eigen::MatrixXd S = now.covariance + wm.covariance;
  const Information s = information(S);
  const Eigen::VectorXd d = now.value - wm.mean;
  GroupDrift out;
  out.group = now.name;
  out.unit = now.unit;
  const double d2 = d.dot(s.inverse * d);
  out.mahalanobis = std::sqrt(std::max(0.0, d2));
  out.dof = s.rank;
  out.p_value = s.rank > 0 ? chi_square_sf(d2, s.rank) : 1.0;
  std::vector<MovedParameter> all;
  for (Eigen::Index k = 0; k < d.size(); ++k)
    if (S(k, k) > 0) all.push_back({now.names[k], d[k], d[k] / std::sqrt(S(k, k))});
  std::sort(all.begin(), all.end(),
            [](const auto& a, const auto& b) { return std::abs(a.z) > std::abs(b.z); });
  out.drifted = out.p_value < o.drift_alpha || (!all.empty() && std::abs(all[0].z) >= o.drift_z);
  if (!out.drifted) return out;
  for (std::size_t k = 0; k < all.size(); ++k)
    if (k == 0 || std::abs(all[k].z) >= o.drift_z) out.moved.push_back(all[k]);
  return out;
}

}  // namespace

bool HistoryOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!(alpha > 0 && alpha < 1))
    return fail(fmt::format("alpha must lie in (0, 1), not {}", alpha));
  if (!(drift_alpha > 0 && drift_alpha < 1))
    return fail(fmt::format("drift_alpha must lie in (0, 1), not {}", drift_alpha));
  if (!(drift_z > 0)) return fail(fmt::format("drift_z must be positive, not {}", drift_z));
  return true;
}

bool SessionDrift::drifted() const {
  return std::any_of(groups.begin(), groups.end(), [](const auto& g) { return g.drifted; });
}

std::vector<GroupRepeatability> repeatability(const std::vector<Session>& sessions,
                                              const HistoryOptions& options) {
  require_valid(options, "history options");
  const auto ok = calibrated(sessions);
  std::vector<GroupRepeatability> out;
  for (const auto& name : group_names(ok)) {
    const auto groups = groups_named(ok, name);
    if (groups.size() < 2) continue;
    GroupRepeatability r = repeatability_of(groups, options);
    if (r.dof > 0) out.push_back(std::move(r));
  }
  return out;
}

std::vector<SessionDrift> drift(const std::vector<Session>& sessions,
                                const HistoryOptions& options) {
  require_valid(options, "history options");
  const auto ok = calibrated(sessions);
  std::vector<SessionDrift> out;
  for (std::size_t j = 1; j < ok.size(); ++j) {
    SessionDrift sd;
    sd.session_id = ok[j]->id;
    sd.earlier = j;
    const std::vector<const Session*> before(ok.begin(), ok.begin() + static_cast<long>(j));
    for (const auto& g : ok[j]->groups) {
      auto earlier = groups_named(before, g.name);
      std::erase_if(earlier, [&](const auto* e) {
        return e->unit != g.unit || e->value.size() != g.value.size();
      });
      if (!earlier.empty()) sd.groups.push_back(drift_of(g, earlier, options));
    }
    out.push_back(std::move(sd));
  }
  return out;
}

DeviceHistory device_history(const Store& store, const std::string& device,
                             const HistoryOptions& options) {
  DeviceHistory h;
  h.device = device;
  h.sessions = store.sessions(device);
  if (h.sessions.empty()) {
    const auto devices = store.devices();
    if (devices.empty()) throw InputError(store.path() + ": the store holds no sessions");
    throw InputError(fmt::format("{}: no device '{}' (the store holds {})", store.path(), device,
                                 fmt::join(devices, ", ")));
  }
  h.repeatability = repeatability(h.sessions, options);
  h.drift = drift(h.sessions, options);
  return h;
}

}  // namespace plumb::history
