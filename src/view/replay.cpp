#include "plumb/view/replay.hpp"

#include <algorithm>
#include <cmath>

#include "plumb/capture/mag_cloud.hpp"
#include "plumb/core/error.hpp"

namespace plumb::view {

std::size_t Replay::index_at(double t) const {
  if (t_s.empty()) return 0;
  const auto it = std::upper_bound(t_s.begin(), t_s.end(), t);
  return it == t_s.begin() ? 0 : static_cast<std::size_t>(it - t_s.begin()) - 1;
}

double replay_step(double span_s, std::size_t max_states, double finest_s) {
  return std::max(finest_s, span_s / static_cast<double>(std::max<std::size_t>(1, max_states)));
}

Replay replay(const io::ImuLog& log, const capture::LiveSessionOptions& options, double step_s,
              const std::string& source) {
  if (!(step_s > 0)) throw InputError("replay: the step must be positive");
  Replay r;
  r.step_s = step_s;
  capture::LiveSession session(options);
  const std::size_t n = log.t_s.size();
  if (n == 0) return r;
  const double t0 = log.t_s.front();
  r.end_s = log.t_s.back() - t0;
  // The magnetometer has its own times: its readings up to each state's time join the cloud.
  capture::MagCloud mag;
  std::size_t next_mag = 0;
  auto keep = [&](double t, std::size_t samples) {
    for (; next_mag < log.mag_raw.size() && log.mag_t_s[next_mag] - t0 <= t; ++next_mag)
      mag.add(log.mag_raw[next_mag]);
    capture::RecorderState st = capture::snapshot(session);
    st.mag_points = mag.points();
    st.mag_samples = mag.seen();
    st.source = source;
    st.samples = samples;
    st.layout_known = true;
    r.t_s.push_back(t);
    r.states.push_back(std::move(st));
  };
  double next = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    session.add(log.t_s[i], log.accel_raw[i], log.has_gyro() ? &log.gyro_raw[i] : nullptr);
    const double t = log.t_s[i] - t0;
    if (t >= next) {
      keep(t, i + 1);
      next = (std::floor(t / step_s) + 1) * step_s;
    }
  }
  if (r.t_s.back() < r.end_s) keep(r.end_s, n);
  return r;
}

}  // namespace plumb::view
