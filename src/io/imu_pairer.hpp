#pragma once
// Accelerometer and gyroscope samples logged as separate messages, joined by sample time: the
// oldest of each with the same time are one sample; one older than the other's oldest has no
// partner and is given up. `Sample` has t_us, w, temp_c and index.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>

namespace plumb::io {

template <class Sample>
class ImuPairer {
 public:
  // Samples held for a partner before the oldest is given up: bounded memory when one of the
  // pair is logged much more often than the other.
  static constexpr std::size_t kMaxWaiting = 4096;

  // Adds an accelerometer (or gyroscope) sample; true, with `out`, when it completes a pair.
  bool add(const Sample& s, bool accel, Sample& out) {
    auto& q = accel ? accel_ : gyro_;
    q.push_back(s);
    if (q.size() > kMaxWaiting) {
      q.pop_front();
      ++unpaired_;
    }
    return pair(out);
  }
  // At the end of the log: what still waits has no partner.
  void finish() {
    unpaired_ += accel_.size() + gyro_.size();
    accel_.clear();
    gyro_.clear();
  }
  [[nodiscard]] std::uint64_t unpaired() const { return unpaired_; }

 private:
  bool pair(Sample& out) {
    while (!accel_.empty() && !gyro_.empty()) {
      const Sample &a = accel_.front(), &g = gyro_.front();
      if (a.t_us == g.t_us) {
        out = a;
        out.w = g.w;
        if (!std::isfinite(out.temp_c)) out.temp_c = g.temp_c;
        out.index = std::min(a.index, g.index);
        accel_.pop_front();
        gyro_.pop_front();
        return true;
      }
      ++unpaired_;
      (a.t_us < g.t_us ? accel_ : gyro_).pop_front();
    }
    return false;
  }

  std::deque<Sample> accel_, gyro_;
  std::uint64_t unpaired_ = 0;
};

}  // namespace plumb::io
