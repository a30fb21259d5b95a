#include "plumb/report/envelope.hpp"

#include <algorithm>
#include <cmath>

#include "plumb/core/error.hpp"

namespace plumb::report {

EnvelopeDecimator::EnvelopeDecimator(std::size_t max_points)
    : max_buckets_(std::max<std::size_t>(2, (std::max<std::size_t>(max_points, 6) - 2) / 2)) {
  buckets_.reserve(max_buckets_);
}

void EnvelopeDecimator::add(double t_s, double value) {
  if (!std::isfinite(value) || !std::isfinite(t_s)) return;
  if (samples_++ == 0) t_first_ = t_s, v_first_ = value;
  t_last_ = t_s, v_last_ = value;
  if (open_count_ == 0) {
    open_ = {t_s, value, t_s, value};
  } else {
    // Ties keep the first occurrence, so a flat stretch gives one point per bucket.
    if (value < open_.v_min) open_.t_min = t_s, open_.v_min = value;
    if (value > open_.v_max) open_.t_max = t_s, open_.v_max = value;
  }
  if (++open_count_ == width_) close_bucket();
}

void EnvelopeDecimator::close_bucket() {
  buckets_.push_back(open_);
  open_count_ = 0;
  if (buckets_.size() < max_buckets_) return;
  // Merge neighbours in pairs: the extremes of both survive.
  std::size_t out = 0;
  for (std::size_t i = 0; i + 1 < buckets_.size(); i += 2) {
    const Bucket& a = buckets_[i];
    const Bucket& b = buckets_[i + 1];
    Bucket m = a;
    if (b.v_min < m.v_min) m.t_min = b.t_min, m.v_min = b.v_min;
    if (b.v_max > m.v_max) m.t_max = b.t_max, m.v_max = b.v_max;
    buckets_[out++] = m;
  }
  if (buckets_.size() % 2 == 1) buckets_[out++] = buckets_.back();
  buckets_.resize(out);
  width_ *= 2;
}

Series EnvelopeDecimator::finish(std::string name) const {
  Series s;
  s.name = std::move(name);
  std::vector<Bucket> all = buckets_;
  if (open_count_ > 0) all.push_back(open_);
  s.t_s.reserve(2 * all.size());
  s.value.reserve(2 * all.size());
  auto push = [&s](double t, double v) {
    if (!s.t_s.empty() && s.t_s.back() == t) return;  // the same sample
    s.t_s.push_back(t);
    s.value.push_back(v);
  };
  if (samples_ > 0) push(t_first_, v_first_);
  for (const Bucket& b : all) {
    if (b.t_min == b.t_max) {
      push(b.t_min, b.v_min);
    } else if (b.t_min < b.t_max) {
      push(b.t_min, b.v_min);
      push(b.t_max, b.v_max);
    } else {
      push(b.t_max, b.v_max);
      push(b.t_min, b.v_min);
    }
  }
  if (samples_ > 0) push(t_last_, v_last_);
  return s;
}

Series decimate_min_max(const std::vector<double>& t_s, const std::vector<double>& value,
                        std::size_t max_points, std::string name) {
  PLUMB_ENSURE(t_s.size() == value.size(), "times and values differ in length");
  EnvelopeDecimator d(max_points);
  for (std::size_t i = 0; i < t_s.size(); ++i) d.add(t_s[i], value[i]);
  return d.finish(std::move(name));
}

}  // namespace plumb::report
