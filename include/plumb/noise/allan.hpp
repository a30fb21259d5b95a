#pragma once
/// @file
/// Overlapping Allan deviation of evenly sampled rate data (gyroscope rates, accelerometer
/// specific force), streamed: AllanAccumulator takes one sample of every channel at a time and
/// keeps only the cumulative sum per channel (8 bytes a channel a sample), so an hours-long log
/// is never held as rows.
///
/// For samples y_1..y_N at rate f (period τ0 = 1/f), cumulative sums S_0 = 0,
/// S_k = Σ_{i≤k} y_i, the averaging time τ = m·τ0 and the cluster averages
/// ȳ_k(m) = (S_{k+m} − S_k)/m, the overlapping Allan variance is (IEEE Std 952-1997, C.1;
/// NIST SP 1065, eq. 12 written with sums)
///
///     σ²(τ) = 1 / (2 m² (N − 2m + 1)) · Σ_{k=0}^{N−2m} (S_{k+2m} − 2 S_{k+m} + S_k)²
///
/// which is O(N) per τ. Confidence: the number of independent averages K = ⌊N/m⌋ and the
/// equivalent degrees of freedom of the overlapping estimator for white rate noise (Howe, Allan
/// and Barnes 1981; NIST SP 1065 Table 5); the interval is σ²·edf/χ²(edf).
///
/// Gaps: break_segment() starts a new stretch; clusters never straddle a break, and every τ
/// pools the terms of all stretches long enough for it.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace plumb::noise {

/// How the curve is sampled in τ.
struct AllanOptions {
  /// Averaging times per decade, log-spaced (distinct integer cluster sizes only) [1].
  int points_per_decade = 10;
  /// Longest τ as a fraction of the longest stretch (0.1: ten independent averages) [1].
  double max_tau_fraction = 0.1;
  /// Confidence level of the interval reported per point (0.683 = 1 sigma) [1].
  double confidence = 0.683;

  /// False with a reason when a field is out of range.
  bool IsValid(std::string* error) const;
};

/// One averaging time of one channel.
struct AllanPoint {
  double tau_s = 0;         ///< averaging time τ = m/rate [s]
  std::size_t m = 0;        ///< cluster size [samples]
  double adev = 0;          ///< overlapping Allan deviation σ(τ) [channel units]
  double adev_lo = 0;       ///< lower end of the confidence interval [channel units]
  double adev_hi = 0;       ///< upper end [channel units]
  double clusters = 0;      ///< independent averages K = Σ ⌊N_segment/m⌋ [1]
  double edf = 0;           ///< equivalent degrees of freedom of σ² (white rate noise) [1]
  std::uint64_t terms = 0;  ///< overlapping differences summed [1]
};

/// The curve of one channel.
struct AllanCurve {
  double rate_hz = 0;  ///< sampling rate the τ are computed with [Hz]
  std::vector<AllanPoint> points;
};

/// Cluster sizes m of a log-spaced grid from 1 to max_m (distinct integers, increasing,
/// ending on max_m).
std::vector<std::size_t> log_spaced_cluster_sizes(std::size_t max_m, int points_per_decade);

/// EDF of the overlapping Allan variance for white rate noise at cluster size m over n samples
/// (NIST SP 1065 Table 5, white FM, with n + 1 phase points).
double overlapping_adev_edf(std::size_t n, std::size_t m);

/// Chi-square quantile (Wilson–Hilferty approximation, within 1 % for edf ≥ 3).
double chi2_quantile(double p, double edf);

/// σ(τ)'s interval [lo, hi] at `confidence` for a deviation `adev` with `edf` degrees of freedom.
void adev_interval(double adev, double edf, double confidence, double& lo, double& hi);

/// Streaming accumulator of the cumulative sums of `channels` channels.
///
/// Cancellation: a raw accelerometer axis may read 16384 counts with a noise of 5 counts, and
/// S_k reaches N·16384 ≈ 10^12 over ten hours at 200 Hz. Two guards keep the second
/// differences S_{k+2m} − 2S_{k+m} + S_k (of size √m·σ) exact to far below the noise:
///  1. the first sample of each channel is subtracted from every sample (a fixed offset, so the
///     deviation is unchanged), which leaves |S_k| growing only with the residual mean
///     (drift, the first sample's own noise) instead of with the reading;
///  2. the running sum is carried in long double (64-bit mantissa on x86-64), so the rounding
///     of N additions (≈ √N·2⁻⁶⁴·|S|) never accumulates into the stored values, and each
///     stored S_k is rounded once to double (2⁻⁵³·|S_k|, independent from sample to sample).
/// Kahan summation in double would do the same as (2) at the same speed; long double is
/// simpler and its error is not data-dependent. The squared second differences are positive,
/// so their sum per τ has no cancellation and is accumulated in double.
///
/// Memory: 8 bytes per channel per sample, in blocks of 65536 samples (no reallocation peak).
class AllanAccumulator {
 public:
  explicit AllanAccumulator(int channels);
  ~AllanAccumulator();
  AllanAccumulator(AllanAccumulator&&) noexcept;
  AllanAccumulator& operator=(AllanAccumulator&&) noexcept;

  /// Adds one sample: `values[c]` for every channel c in [0, channels).
  void add(const double* values);
  /// Starts a new stretch (a gap in the data): no cluster spans the break.
  void break_segment();
  /// Starts a new stretch at sample index k, for a gap found after later samples were added
  /// (k between the current stretch's start and size()).
  void break_segment_at(std::size_t k);

  [[nodiscard]] int channels() const { return channels_; }
  /// Samples added so far.
  [[nodiscard]] std::size_t size() const { return n_; }
  /// Number of stretches with at least one sample.
  [[nodiscard]] std::size_t segments() const;
  /// Length of the longest stretch [samples].
  [[nodiscard]] std::size_t longest_segment() const;
  /// Mean of channel c over all samples [channel units].
  [[nodiscard]] double mean(int c) const;
  /// Bytes held for the sums.
  [[nodiscard]] std::size_t bytes() const;

  /// The curve of every channel, τ = m / rate_hz. Throws DataError with fewer than
  /// 2/max_tau_fraction samples in the longest stretch.
  [[nodiscard]] std::vector<AllanCurve> compute(double rate_hz,
                                                const AllanOptions& options = {}) const;
  /// The curve at the given cluster sizes (those a stretch supports; others are left out).
  [[nodiscard]] std::vector<AllanCurve> compute_at(double rate_hz,
                                                   const std::vector<std::size_t>& m,
                                                   double confidence = 0.683) const;

 private:
  static constexpr int kBlockShift = 16;
  static constexpr std::size_t kBlock = std::size_t{1} << kBlockShift;
  // S_k for k = 0..n_ (S_0 = 0), channel-interleaved.
  [[nodiscard]] const double* at(std::size_t k) const {
    return blocks_[k >> kBlockShift].get() + (k & (kBlock - 1)) * channels_;
  }
  void push_sum();

  int channels_;
  std::size_t n_ = 0;
  std::vector<std::unique_ptr<double[]>> blocks_;
  std::vector<long double> running_;        // Σ (y − offset) per channel
  std::vector<double> offset_;              // first sample per channel
  std::vector<long double> total_;          // Σ y per channel, for mean()
  std::vector<std::size_t> segment_begin_;  // sample index where each stretch starts
};

/// The overlapping Allan deviation of a stream in bounded memory, whatever its length: what
/// `plumb noise` uses on hours of data. Short averaging times are exact; long ones are computed
/// on strided cumulative sums, which is the overlapping estimator of the block-averaged series:
///
///   - cluster sizes m < 2·kFine use every offset k (exactly AllanAccumulator's σ(τ));
///   - a cluster size m in [kFine·2^j, 2·kFine·2^j), j ≥ 1, is rounded to a multiple of the
///     stride d = 2^j and summed over the offsets k that are multiples of d (from the start of
///     each stretch): the overlapping Allan variance of the series averaged in blocks of d
///     samples at cluster size m/d ≥ kFine. Unbiased, as the full sum is; with m/d ≥ 64 the
///     estimator's degrees of freedom are those of the full overlapping sum to within a few
///     percent (the interval uses edf(N/d, m/d), NIST SP 1065 Table 5 on the averaged series).
///
/// Memory: per level j one ring of 2·(2·kFine) + 1 strided sums per channel and the grid
/// points' sums (a few MB for every log: 24 levels reach 10^9 samples), not 8 bytes a sample.
/// Work: about 2.5 grid points per sample beyond the exact ones below 2·kFine.
///
/// The grid is the log-spaced one of AllanAccumulator::compute (distinct integers, rounded to
/// the strides above); the longest τ reported is the largest grid point at most
/// `max_tau_fraction` of the longest stretch (AllanAccumulator::compute ends on that bound
/// itself, which a stream cannot know in advance).
class StreamingAllan {
 public:
  /// The fine range: cluster sizes below 2·kFine are exact.
  static constexpr std::size_t kFine = 64;

  StreamingAllan(int channels, int points_per_decade);
  ~StreamingAllan();
  StreamingAllan(StreamingAllan&&) noexcept;
  StreamingAllan& operator=(StreamingAllan&&) noexcept;

  /// Adds one sample: `values[c]` for every channel c in [0, channels).
  void add(const double* values);
  /// Starts a new stretch (a gap in the data): no cluster spans the break.
  void break_segment();

  [[nodiscard]] int channels() const { return channels_; }
  [[nodiscard]] std::size_t size() const { return n_; }
  [[nodiscard]] std::size_t segments() const;
  [[nodiscard]] std::size_t longest_segment() const;
  [[nodiscard]] double mean(int c) const;
  /// Bytes held (rings and sums); bounded whatever the length of the stream.
  [[nodiscard]] std::size_t bytes() const;

  /// The curve of every channel, τ = m / rate_hz, up to options.max_tau_fraction of the
  /// longest stretch. options.points_per_decade must be the constructor's. Throws DataError
  /// when the longest stretch is too short.
  [[nodiscard]] std::vector<AllanCurve> compute(double rate_hz,
                                                const AllanOptions& options = {}) const;

 private:
  struct Level;
  void add_level();
  void start_stretch();

  int channels_;
  int points_per_decade_;
  std::size_t n_ = 0;
  std::vector<std::unique_ptr<Level>> levels_;
  std::vector<long double> running_;      // Σ (y − offset) per channel
  std::vector<double> offset_, current_;  // first sample; the running sums rounded
  std::vector<std::size_t> stretches_;    // the length of every stretch, the last growing
};

/// Convenience: the curve of one in-memory series.
AllanCurve allan_deviation(const std::vector<double>& samples, double rate_hz,
                           const AllanOptions& options = {});

}  // namespace plumb::noise
