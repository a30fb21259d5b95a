#pragma once
/// @file
/// Time series reduced for display without losing what matters to the eye: the samples are
/// grouped into buckets of consecutive samples and each bucket keeps its minimum and its
/// maximum, in time order. A polyline through those points covers exactly the pixels the full
/// series would (a bucket is narrower than a pixel column), so spikes and the extremes of the
/// log always stay visible, while an hours-long log draws from at most `max_points` points.
///
/// Streaming: EnvelopeDecimator takes one sample at a time and never holds more than
/// `max_points` points. Buckets start one sample wide; when `max_points / 2` buckets are full
/// they are merged in pairs (minimum of the minima, maximum of the maxima) and the width
/// doubles, so the count of samples need not be known in advance.

#include <cstddef>
#include <string>
#include <vector>

namespace plumb::report {

/// One trace to draw: points in increasing time.
struct Series {
  std::string name;           ///< legend entry, e.g. "x"
  std::vector<double> t_s;    ///< time of each point [s]
  std::vector<double> value;  ///< value at each point [the plot's unit]
};

/// Min/max envelope of a stream of samples; the first and last samples are kept too, so the
/// trace spans the whole stream.
class EnvelopeDecimator {
 public:
  /// At most `max_points` points (at least 6) come out of finish().
  explicit EnvelopeDecimator(std::size_t max_points = 2000);

  /// Adds the next sample; `t_s` must increase. Non-finite values are skipped.
  void add(double t_s, double value);
  /// Samples added (finite ones).
  [[nodiscard]] std::size_t samples() const { return samples_; }
  /// The envelope so far: the first sample, per bucket its minimum and maximum in time order
  /// (one point when they are the same sample), the last sample.
  [[nodiscard]] Series finish(std::string name) const;

 private:
  struct Bucket {
    double t_min = 0, v_min = 0, t_max = 0, v_max = 0;
  };
  void close_bucket();
  std::size_t max_buckets_;
  std::size_t width_ = 1;  // samples per bucket
  std::size_t samples_ = 0;
  std::size_t open_count_ = 0;
  Bucket open_;
  std::vector<Bucket> buckets_;
  double t_first_ = 0, v_first_ = 0, t_last_ = 0, v_last_ = 0;
};

/// The envelope of a whole in-memory series (`t_s` and `value` of the same length).
Series decimate_min_max(const std::vector<double>& t_s, const std::vector<double>& value,
                        std::size_t max_points, std::string name);

}  // namespace plumb::report
