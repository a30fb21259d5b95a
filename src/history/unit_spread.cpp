// How each parameter spreads over units: each device's latest calibrated session.

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "plumb/core/stats.hpp"
#include "plumb/history/repeatability.hpp"

namespace plumb::history {
namespace {

struct Values {
  std::vector<double> value, sigma;
};

const Session* latest_calibrated(const DeviceHistory& d) {
  for (auto it = d.sessions.rbegin(); it != d.sessions.rend(); ++it)
    if (!it->refused) return &*it;
  return nullptr;
}

ParameterSpread spread_of(const std::tuple<std::string, std::string, std::string>& key,
                          const Values& v) {
  ParameterSpread p;
  std::tie(p.group, p.name, p.unit) = key;
  p.devices = v.value.size();
  double sum = 0;
  for (double x : v.value) sum += x;
  p.mean = sum / static_cast<double>(p.devices);
  double ss = 0;
  for (double x : v.value) ss += (x - p.mean) * (x - p.mean);
  p.sd = p.devices > 1 ? std::sqrt(ss / static_cast<double>(p.devices - 1)) : 0.0;
  p.min = *std::min_element(v.value.begin(), v.value.end());
  p.max = *std::max_element(v.value.begin(), v.value.end());
  p.median_sigma = median(v.sigma);
  return p;
}

}  // namespace

std::vector<ParameterSpread> unit_spread(const std::vector<DeviceHistory>& devices) {
  using Key = std::tuple<std::string, std::string, std::string>;  // group, name, unit
  std::vector<Key> order;
  std::map<Key, Values> values;
  for (const auto& d : devices) {
    const Session* s = latest_calibrated(d);
    if (!s) continue;
    for (const auto& g : s->groups) {
      const Eigen::VectorXd sigma = g.sigma();
      for (Eigen::Index k = 0; k < g.value.size(); ++k) {
        const Key key{g.name, g.names[k], g.unit};
        if (!values.count(key)) order.push_back(key);
        values[key].value.push_back(g.value[k]);
        values[key].sigma.push_back(sigma[k]);
      }
    }
  }
  // A group's units together, in the order the groups first appear.
  std::vector<std::string> groups;
  for (const auto& key : order)
    if (std::find(groups.begin(), groups.end(), std::get<0>(key)) == groups.end())
      groups.push_back(std::get<0>(key));
  std::stable_sort(order.begin(), order.end(), [&](const Key& a, const Key& b) {
    const auto rank = [&](const Key& k) {
      return std::find(groups.begin(), groups.end(), std::get<0>(k)) - groups.begin();
    };
    return rank(a) < rank(b);
  });
  std::vector<ParameterSpread> out;
  for (const auto& key : order) out.push_back(spread_of(key, values.at(key)));
  return out;
}

}  // namespace plumb::history
