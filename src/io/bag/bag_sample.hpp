#pragma once
// Decoded samples of a bag's chosen topics, shared by read_bag and the bag's rows (internal).

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "io/bag/bag_stream.hpp"
#include "io/bag/ros_messages.hpp"
#include "plumb/io/log_reader.hpp"

namespace plumb::io::bag {

/// The topics read for each role; empty: none.
struct Selection {
  std::string imu, mag, temp;
  std::vector<std::string> decisions;  ///< which topics were taken and why
};
/// Chooses the topics from the options and the file's catalog; throws InputError when a
/// named topic is missing or holds another type, or when several Imu topics leave a choice.
Selection select_topics(const std::vector<Connection>& catalog, const ReadOptions& options,
                        const std::string& path);
/// "topic (type), ..." for messages.
std::string topic_list(const std::vector<Connection>& catalog);

struct Sample {
  MsgType role = MsgType::kOther;
  std::int64_t receive_ns = 0;
  std::uint64_t index = 0;
  Decoded value;
};

/// The messages of the chosen topics, decoded, in file order.
class SampleReader {
 public:
  SampleReader(const std::string& path, const ReadOptions& options);
  bool next(Sample& s);
  [[nodiscard]] const Selection& selection() const { return selection_; }
  [[nodiscard]] const std::string& damage() const { return stream_->damage(); }
  [[nodiscard]] std::string describe() const { return stream_->describe(); }
  [[nodiscard]] const std::vector<std::string>& notes() const { return notes_; }
  [[nodiscard]] std::uint64_t bytes_read() const { return stream_->bytes_read(); }
  [[nodiscard]] std::uint64_t total_bytes() const { return stream_->total_bytes(); }
  /// The messages the file's summary declares for `topic`; 0 when it has none.
  [[nodiscard]] std::uint64_t expected_messages(const std::string& topic) const {
    return stream_->expected_messages(topic);
  }

 private:
  MsgType role_of(std::size_t connection);
  std::string path_;
  ReadOptions options_;
  std::unique_ptr<MessageStream> stream_;
  Selection selection_;
  std::vector<MsgType> roles_;
  std::vector<std::string> notes_;
  bool noted_no_definition_ = false;
};

/// One role's samples as columns, the form read_bag keeps them in (no per-message struct):
/// `a` the Imu's acceleration or the MagneticField, `w` the Imu's rate, `temp` Temperature's.
struct Series {
  std::vector<std::int64_t> receive_ns, stamp_ns;
  std::vector<Eigen::Vector3d> a, w;
  std::vector<double> temp;
  [[nodiscard]] std::size_t size() const { return receive_ns.size(); }
  void reserve(std::size_t n, MsgType role);
  void push(const Sample& s);
};

/// The samples' times [ns]: header stamps unless `preferred` says receive or the stamps are
/// all zero or do not increase (then the receive time, with a note). Sorts `samples` by
/// receive time and drops those whose time repeats or goes back (counted in `dropped`).
std::vector<std::int64_t> choose_times(Series& samples, BagTime preferred, const std::string& what,
                                       std::vector<std::string>& notes, std::uint64_t& dropped);

/// Which streams hold raw counts rather than REP 103's units.
struct Units {
  bool accel_counts = false, gyro_counts = false, mag_counts = false;
};
Units detect_units(const std::vector<Eigen::Vector3d>& acc, const std::vector<Eigen::Vector3d>& gyr,
                   const std::vector<Eigen::Vector3d>& mag, std::vector<std::string>& notes);

}  // namespace plumb::io::bag

namespace plumb::io::bag {

/// What write_corrected_mcap does to the chosen topics' messages.
struct McapCorrection {
  /// The Imu's accelerometer and gyroscope: a Row with t, ax..gz in, corrected in place; the
  /// results times `accel_to_mps2` and `gyro_to_rads` are written (REP 103's units).
  std::function<void(Row&)> imu;
  double accel_to_mps2 = 1.0, gyro_to_rads = 1.0;
  /// The MagneticField (empty: copied as it is): the field as published times `mag_scale`
  /// in, the corrected field in the same units out, written divided by `mag_scale`.
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> mag;
  double mag_scale = 1.0;
};

/// Writes `out` (through AtomicFile, never over an input) as an MCAP file holding every
/// message of the bag `in` on its original topic with its original receive time; the chosen
/// Imu (and MagneticField) topic's messages carry `correct`'s values, every other field
/// (stamp, orientation, covariances, frame_id) as it was. Returns the messages written and
/// the Imu and MagneticField messages corrected.
struct McapWriteStats {
  std::uint64_t messages = 0, corrected = 0, mag_corrected = 0, skipped = 0;
};
McapWriteStats write_corrected_mcap(const std::string& in, const std::string& out,
                                    const ReadOptions& options, const McapCorrection& correct);

}  // namespace plumb::io::bag
