#include "plumb/noise/allan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "plumb/core/error.hpp"

namespace plumb::noise {

bool AllanOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* what) {
    if (error) *error = what;
    return false;
  };
  if (points_per_decade < 1 || points_per_decade > 1000)
    return fail("points_per_decade must be in 1..1000");
  if (!(max_tau_fraction > 0 && max_tau_fraction <= 0.5))
    return fail("max_tau_fraction must be in (0, 0.5]");
  if (!(confidence > 0 && confidence < 1)) return fail("confidence must be in (0, 1)");
  return true;
}

namespace {

// The largest cluster size the options allow on the longest stretch; a DataError when that
// leaves fewer than two (both accumulators share the rule).
std::size_t longest_cluster(std::size_t longest, const AllanOptions& options) {
  const auto max_m =
      static_cast<std::size_t>(std::floor(options.max_tau_fraction * static_cast<double>(longest)));
  if (max_m < 2)
    throw DataError(
        fmt::format("{} samples in the longest unbroken stretch: too few for an "
                    "Allan deviation (need at least {})",
                    longest, static_cast<std::size_t>(std::ceil(2 / options.max_tau_fraction))));
  return max_m;
}

}  // namespace

std::vector<std::size_t> log_spaced_cluster_sizes(std::size_t max_m, int points_per_decade) {
  PLUMB_ENSURE(points_per_decade > 0, "points_per_decade must be positive");
  std::vector<std::size_t> out;
  if (max_m < 1) return out;
  const double decades = std::log10(static_cast<double>(max_m));
  const int steps = static_cast<int>(std::floor(decades * points_per_decade + 1e-9));
  for (int i = 0; i <= steps; ++i) {
    const auto m = static_cast<std::size_t>(
        std::llround(std::pow(10.0, static_cast<double>(i) / points_per_decade)));
    if (m >= 1 && m <= max_m && (out.empty() || m > out.back())) out.push_back(m);
  }
  // End on max_m itself, so the curve reaches the longest τ asked for.
  if (out.empty() || out.back() < max_m) out.push_back(max_m);
  return out;
}

double overlapping_adev_edf(std::size_t n, std::size_t m) {
  // NIST SP 1065 (Riley 2008) Table 5, white FM, N = n + 1 phase points:
  // edf = [3(N−1)/(2m) − 2(N−2)/N] · 4m²/(4m² + 5).
  const double N = static_cast<double>(n) + 1.0, dm = static_cast<double>(m);
  const double edf =
      (3.0 * (N - 1.0) / (2.0 * dm) - 2.0 * (N - 2.0) / N) * 4.0 * dm * dm / (4.0 * dm * dm + 5.0);
  return std::max(edf, 1.0);
}

namespace {

// Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).
double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - lo) return -normal_quantile(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

// Σ_k (S_{k+2m} − 2 S_{k+m} + S_k)² over k in [k0, k1), every channel, for C channels known at
// compile time so that the inner loop vectorises.
template <int C>
void sum_runs(const double* p0, const double* p1, const double* p2, std::size_t n, double* acc) {
  double a[C] = {};
  for (std::size_t i = 0; i < n; ++i)
    for (int c = 0; c < C; ++c) {
      const double d = p2[i * C + c] - 2.0 * p1[i * C + c] + p0[i * C + c];
      a[c] += d * d;
    }
  for (int c = 0; c < C; ++c) acc[c] += a[c];
}

void sum_runs_any(int channels, const double* p0, const double* p1, const double* p2, std::size_t n,
                  double* acc) {
  switch (channels) {
    case 1:
      return sum_runs<1>(p0, p1, p2, n, acc);
    case 2:
      return sum_runs<2>(p0, p1, p2, n, acc);
    case 3:
      return sum_runs<3>(p0, p1, p2, n, acc);
    case 6:
      return sum_runs<6>(p0, p1, p2, n, acc);
    default:
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < channels; ++c) {
          const std::size_t j = i * static_cast<std::size_t>(channels) + c;
          const double d = p2[j] - 2.0 * p1[j] + p0[j];
          acc[c] += d * d;
        }
  }
}

}  // namespace

double chi2_quantile(double p, double edf) {
  // Wilson–Hilferty: χ²_p(ν) ≈ ν (1 − 2/(9ν) + z_p √(2/(9ν)))³.
  const double z = normal_quantile(p);
  const double h = 2.0 / (9.0 * edf);
  const double v = 1.0 - h + z * std::sqrt(h);
  return edf * std::max(v, 1e-6) * std::max(v, 1e-6) * std::max(v, 1e-6);
}

void adev_interval(double adev, double edf, double confidence, double& lo, double& hi) {
  const double alpha = 1.0 - confidence;
  lo = adev * std::sqrt(edf / chi2_quantile(1.0 - alpha / 2.0, edf));
  hi = adev * std::sqrt(edf / chi2_quantile(alpha / 2.0, edf));
}

AllanAccumulator::AllanAccumulator(int channels)
    : channels_(channels),
      running_(static_cast<std::size_t>(channels), 0.0L),
      offset_(static_cast<std::size_t>(channels), 0.0),
      total_(static_cast<std::size_t>(channels), 0.0L) {
  PLUMB_ENSURE(channels > 0, "AllanAccumulator needs at least one channel");
  push_sum();  // S_0 = 0
  segment_begin_.push_back(0);
}

AllanAccumulator::~AllanAccumulator() = default;
AllanAccumulator::AllanAccumulator(AllanAccumulator&&) noexcept = default;
AllanAccumulator& AllanAccumulator::operator=(AllanAccumulator&&) noexcept = default;

void AllanAccumulator::push_sum() {
  // Writes S_{n_} (the running sums) at slot n_.
  const std::size_t k = n_;
  if ((k >> kBlockShift) >= blocks_.size())
    blocks_.emplace_back(new double[kBlock * static_cast<std::size_t>(channels_)]);
  double* dst = blocks_[k >> kBlockShift].get() + (k & (kBlock - 1)) * channels_;
  for (int c = 0; c < channels_; ++c) dst[c] = static_cast<double>(running_[c]);
}

void AllanAccumulator::add(const double* values) {
  if (n_ == 0)
    for (int c = 0; c < channels_; ++c) offset_[c] = values[c];
  for (int c = 0; c < channels_; ++c) {
    running_[c] += static_cast<long double>(values[c]) - static_cast<long double>(offset_[c]);
    total_[c] += values[c];
  }
  ++n_;
  push_sum();
}

void AllanAccumulator::break_segment() {
  if (segment_begin_.back() != n_) segment_begin_.push_back(n_);
}

void AllanAccumulator::break_segment_at(std::size_t k) {
  PLUMB_ENSURE(k >= segment_begin_.back() && k <= n_,
               "break_segment_at: the break must lie in the current stretch");
  if (segment_begin_.back() != k) segment_begin_.push_back(k);
}

std::size_t AllanAccumulator::segments() const {
  std::size_t s = 0;
  for (std::size_t i = 0; i < segment_begin_.size(); ++i) {
    const std::size_t end = i + 1 < segment_begin_.size() ? segment_begin_[i + 1] : n_;
    if (end > segment_begin_[i]) ++s;
  }
  return s;
}

std::size_t AllanAccumulator::longest_segment() const {
  std::size_t best = 0;
  for (std::size_t i = 0; i < segment_begin_.size(); ++i) {
    const std::size_t end = i + 1 < segment_begin_.size() ? segment_begin_[i + 1] : n_;
    best = std::max(best, end - segment_begin_[i]);
  }
  return best;
}

double AllanAccumulator::mean(int c) const {
  return n_ == 0 ? 0.0 : static_cast<double>(total_[c] / static_cast<long double>(n_));
}

std::size_t AllanAccumulator::bytes() const {
  return blocks_.size() * kBlock * static_cast<std::size_t>(channels_) * sizeof(double);
}

std::vector<AllanCurve> AllanAccumulator::compute(double rate_hz,
                                                  const AllanOptions& options) const {
  require_valid(options, "Allan options");
  const std::size_t max_m = longest_cluster(longest_segment(), options);
  return compute_at(rate_hz, log_spaced_cluster_sizes(max_m, options.points_per_decade),
                    options.confidence);
}

std::vector<AllanCurve> AllanAccumulator::compute_at(double rate_hz,
                                                     const std::vector<std::size_t>& ms,
                                                     double confidence) const {
  PLUMB_ENSURE(rate_hz > 0, "the rate must be positive");
  std::vector<AllanCurve> curves(static_cast<std::size_t>(channels_));
  for (auto& c : curves) c.rate_hz = rate_hz;
  std::vector<double> acc(static_cast<std::size_t>(channels_));
  for (const std::size_t m : ms) {
    if (m < 1) continue;
    std::fill(acc.begin(), acc.end(), 0.0);
    std::uint64_t terms = 0;
    double clusters = 0, edf = 0;
    for (std::size_t s = 0; s < segment_begin_.size(); ++s) {
      const std::size_t b = segment_begin_[s];
      const std::size_t e = s + 1 < segment_begin_.size() ? segment_begin_[s + 1] : n_;
      const std::size_t len = e - b;
      if (len < 2 * m) continue;
      // Sums S_b..S_e belong to this stretch: k runs over [b, e − 2m].
      std::size_t k = b;
      const std::size_t k_end = e - 2 * m + 1;
      while (k < k_end) {
        // A run where none of the three indices crosses a block boundary.
        const std::size_t room0 = kBlock - (k & (kBlock - 1));
        const std::size_t room1 = kBlock - ((k + m) & (kBlock - 1));
        const std::size_t room2 = kBlock - ((k + 2 * m) & (kBlock - 1));
        const std::size_t n = std::min({room0, room1, room2, k_end - k});
        sum_runs_any(channels_, at(k), at(k + m), at(k + 2 * m), n, acc.data());
        k += n;
      }
      terms += len - 2 * m + 1;
      clusters += static_cast<double>(len / m);
      edf += overlapping_adev_edf(len, m);
    }
    if (terms == 0) continue;
    const double dm = static_cast<double>(m);
    for (int c = 0; c < channels_; ++c) {
      AllanPoint p;
      p.m = m;
      p.tau_s = dm / rate_hz;
      p.adev = std::sqrt(acc[c] / (2.0 * dm * dm * static_cast<double>(terms)));
      p.terms = terms;
      p.clusters = clusters;
      p.edf = edf;
      adev_interval(p.adev, p.edf, confidence, p.adev_lo, p.adev_hi);
      curves[c].points.push_back(p);
    }
  }
  return curves;
}

// ---------------------------------------------------------------------------------------
// StreamingAllan

namespace {

// The strided sums a level keeps: enough for its largest cluster (2·kFine strides) twice over.
constexpr std::size_t kRing = 512;
static_assert(kRing > 4 * StreamingAllan::kFine, "the ring must hold two clusters of 2·kFine");

}  // namespace

// One stride d = 2^j: the strided cumulative sums of the current stretch (the last kRing of
// them) and the grid points m = q·d it sums.
struct StreamingAllan::Level {
  struct Point {
    std::size_t q = 0;  // cluster size in strides
    std::uint64_t terms = 0;
    std::vector<double> sum;  // Σ (S_{p} − 2 S_{p−q} + S_{p−2q})² per channel
  };
  std::size_t stride = 1;
  std::size_t count = 0;  // strided sums pushed in this stretch
  std::size_t phase = 0;  // samples since the last strided sum
  std::size_t channels = 1;
  std::vector<double> ring;
  std::vector<Point> points;

  // The finest level (stride 1, every sample, a score of grid points) sums its points in
  // batches over a linear window of its sums rather than sample by sample: a loop over
  // kBatch samples per point vectorises, the per-sample one did not (4x the speed). The
  // window keeps 2·q_max sums of history before the sums not yet summed.
  static constexpr std::size_t kBatch = 2048;
  bool batched = false;
  std::vector<double> window;
  std::size_t history = 0;      // sums kept before the unsummed ones
  std::size_t window_base = 0;  // stretch index of window[0]
  std::size_t window_size = 0;  // sums in the window
  std::size_t summed = 0;       // stretch index of the first sum not yet in the points

  Level(std::size_t stride_, int channels_, int points_per_decade)
      : stride(stride_), channels(static_cast<std::size_t>(channels_)) {
    ring.assign(kRing * channels, 0.0);
    // The grid's cluster sizes this level sums, rounded to its stride.
    const std::size_t lo = stride == 1 ? 1 : kFine * stride, hi = 2 * kFine * stride;
    for (int i = 0;; ++i) {
      const auto m = static_cast<std::size_t>(
          std::llround(std::pow(10.0, static_cast<double>(i) / points_per_decade)));
      if (m >= hi) break;
      if (m < lo) continue;
      const std::size_t q = (m + stride / 2) / stride;
      if (points.empty() || q > points.back().q)
        points.push_back({q, 0, std::vector<double>(channels, 0.0)});
    }
    batched = stride == 1 && !points.empty();
    if (batched) {
      history = 2 * points.back().q;
      window.assign((history + kBatch) * channels, 0.0);
    }
  }

  // A sample's sums copied: for six channels (an IMU) inline, not the call to memmove that
  // std::copy becomes (a twentieth of the pass).
  void copy_sums(const double* s, double* d) const {
    if (channels == 6)
      std::memcpy(d, s, 6 * sizeof(double));
    else
      std::copy(s, s + channels, d);
  }

  void push(const double* s) {
    const std::size_t p = count++;
    copy_sums(s, ring.data() + (p & (kRing - 1)) * channels);
    if (batched) {
      if (window_size == history + kBatch) flush();
      copy_sums(s, window.data() + window_size * channels);
      ++window_size;
      return;
    }
    const double* dst = ring.data() + (p & (kRing - 1)) * channels;
    for (auto& pt : points) {
      if (p < 2 * pt.q) break;  // the points are in increasing q
      const double* s1 = ring.data() + ((p - pt.q) & (kRing - 1)) * channels;
      const double* s0 = ring.data() + ((p - 2 * pt.q) & (kRing - 1)) * channels;
      for (std::size_t c = 0; c < channels; ++c) {
        const double d = dst[c] - 2.0 * s1[c] + s0[c];
        pt.sum[c] += d * d;
      }
      ++pt.terms;
    }
  }

  // The window's sums not yet summed into point `pt`, added to `sum` (and counted in `terms`).
  void pending(const Point& pt, double* sum, std::uint64_t& terms) const {
    const std::size_t end = window_base + window_size;
    const std::size_t from = std::max(summed, 2 * pt.q);
    if (from >= end) return;
    const double* w = window.data();
    const std::size_t C = channels;
    sum_runs_any(static_cast<int>(C), w + (from - 2 * pt.q - window_base) * C,
                 w + (from - pt.q - window_base) * C, w + (from - window_base) * C, end - from,
                 sum);
    terms += end - from;
  }

  // Every pending sum into the points; the window keeps its history.
  void flush() {
    if (!batched) return;
    for (auto& pt : points) pending(pt, pt.sum.data(), pt.terms);
    summed = window_base + window_size;
    if (window_size > history) {
      const std::size_t drop = window_size - history;
      std::copy(window.begin() + static_cast<std::ptrdiff_t>(drop * channels),
                window.begin() + static_cast<std::ptrdiff_t>(window_size * channels),
                window.begin());
      window_base += drop;
      window_size = history;
    }
  }

  // A new stretch: what the last one left summed, then nothing held.
  void restart() {
    flush();
    count = phase = 0;
    window_base = window_size = summed = 0;
  }
};

StreamingAllan::StreamingAllan(int channels, int points_per_decade)
    : channels_(channels),
      points_per_decade_(points_per_decade),
      running_(static_cast<std::size_t>(channels), 0.0L),
      offset_(static_cast<std::size_t>(channels), 0.0),
      current_(static_cast<std::size_t>(channels), 0.0) {
  PLUMB_ENSURE(channels > 0, "StreamingAllan needs at least one channel");
  PLUMB_ENSURE(points_per_decade > 0, "points_per_decade must be positive");
  levels_.push_back(std::make_unique<Level>(1, channels_, points_per_decade_));
  stretches_.push_back(0);
  start_stretch();
}

StreamingAllan::~StreamingAllan() = default;
StreamingAllan::StreamingAllan(StreamingAllan&&) noexcept = default;
StreamingAllan& StreamingAllan::operator=(StreamingAllan&&) noexcept = default;

// Every level starts the stretch from the current sum (its strided entry 0).
void StreamingAllan::start_stretch() {
  for (auto& l : levels_) {
    l->restart();
    l->push(current_.data());
  }
}

// A level with twice the stride, made from the finest-but-one's history: every other of its
// strided sums, which its ring still holds whole (it is made when the coarsest level has
// pushed kRing/2 + 1 sums in this stretch).
void StreamingAllan::add_level() {
  const Level& from = *levels_.back();
  auto to = std::make_unique<Level>(2 * from.stride, channels_, points_per_decade_);
  const auto C = static_cast<std::size_t>(channels_);
  for (std::size_t p = 0; p < from.count; p += 2)
    to->push(from.ring.data() + (p & (kRing - 1)) * C);
  to->phase = (from.count - 1) % 2 == 0 ? 0 : from.stride;
  levels_.push_back(std::move(to));
}

void StreamingAllan::add(const double* values) {
  if (n_ == 0)
    for (int c = 0; c < channels_; ++c) offset_[c] = values[c];
  for (int c = 0; c < channels_; ++c) {
    running_[c] += static_cast<long double>(values[c]) - static_cast<long double>(offset_[c]);
    current_[c] = static_cast<double>(running_[c]);
  }
  ++n_;
  ++stretches_.back();
  for (auto& l : levels_) {
    if (++l->phase < l->stride) continue;
    l->phase = 0;
    l->push(current_.data());
  }
  if (levels_.back()->count == kRing / 2 + 1) add_level();
}

void StreamingAllan::break_segment() {
  if (stretches_.back() == 0) return;
  stretches_.push_back(0);
  start_stretch();
}

std::size_t StreamingAllan::segments() const {
  return static_cast<std::size_t>(
      std::count_if(stretches_.begin(), stretches_.end(), [](std::size_t n) { return n > 0; }));
}

std::size_t StreamingAllan::longest_segment() const {
  return *std::max_element(stretches_.begin(), stretches_.end());
}

double StreamingAllan::mean(int c) const {
  // From the running sum: a second long double sum per sample cost a sixth of the pass.
  return n_ == 0 ? 0.0
                 : static_cast<double>(static_cast<long double>(offset_[c]) +
                                       running_[c] / static_cast<long double>(n_));
}

std::size_t StreamingAllan::bytes() const {
  std::size_t b = stretches_.size() * sizeof(std::size_t);
  for (const auto& l : levels_)
    b += (l->ring.size() + l->window.size()) * sizeof(double) +
         l->points.size() * (sizeof(Level::Point) + static_cast<std::size_t>(channels_) * 8);
  return b;
}

std::vector<AllanCurve> StreamingAllan::compute(double rate_hz, const AllanOptions& options) const {
  require_valid(options, "Allan options");
  PLUMB_ENSURE(rate_hz > 0, "the rate must be positive");
  PLUMB_ENSURE(options.points_per_decade == points_per_decade_,
               "StreamingAllan::compute: the grid is the constructor's");
  const std::size_t max_m = longest_cluster(longest_segment(), options);
  std::vector<AllanCurve> curves(static_cast<std::size_t>(channels_));
  for (auto& c : curves) c.rate_hz = rate_hz;
  for (const auto& l : levels_)
    for (const auto& pt : l->points) {
      std::vector<double> sum = pt.sum;  // with the finest level's sums not yet flushed
      std::uint64_t terms = pt.terms;
      l->pending(pt, sum.data(), terms);
      const std::size_t m = pt.q * l->stride;
      if (m > max_m || terms == 0) continue;
      double clusters = 0, edf = 0;
      for (const std::size_t len : stretches_) {
        if (len / l->stride < 2 * pt.q) continue;
        clusters += static_cast<double>(len / m);
        edf += overlapping_adev_edf(len / l->stride, pt.q);
      }
      const double dm = static_cast<double>(m);
      for (int c = 0; c < channels_; ++c) {
        AllanPoint p;
        p.m = m;
        p.tau_s = dm / rate_hz;
        p.adev = std::sqrt(sum[c] / (2.0 * dm * dm * static_cast<double>(terms)));
        p.terms = terms;
        p.clusters = clusters;
        p.edf = edf;
        adev_interval(p.adev, p.edf, options.confidence, p.adev_lo, p.adev_hi);
        curves[c].points.push_back(p);
      }
    }
  return curves;
}

AllanCurve allan_deviation(const std::vector<double>& samples, double rate_hz,
                           const AllanOptions& options) {
  AllanAccumulator acc(1);
  for (const double& x : samples) acc.add(&x);
  return acc.compute(rate_hz, options).front();
}

}  // namespace plumb::noise
