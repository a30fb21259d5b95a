#pragma once
/// @file
/// Whether a device's sessions agree within the uncertainty each reports (repeatability),
/// whether a session moved away from the ones before it (drift), and how the parameters
/// spread over units. Each is computed per parameter group (parameters.hpp) from the
/// sessions' values and covariances; the method is docs/history.md's:
///
///  - repeatability: the covariance-weighted mean x̄ = (Σ C_i⁻¹)⁻¹ Σ C_i⁻¹ x_i and
///    χ² = Σ (x_i − x̄)ᵀ C_i⁻¹ (x_i − x̄) with (n − 1)·k degrees of freedom, whose p-value is
///    uniform when the sessions share one truth and their covariances are right;
///  - drift: session j against the weighted mean of the sessions before it, d = x_j − x̄,
///    D² = dᵀ (C_j + C_x̄)⁻¹ d with k degrees of freedom, and each component's z = d/σ_d.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "plumb/history/store.hpp"

namespace plumb::history {

struct HistoryOptions {
  /// A group's sessions are inconsistent when their chi-square's p-value is below this [1].
  double alpha = 0.01;
  /// A session has drifted in a group when its D²'s p-value is below this [1] ...
  double drift_alpha = 0.001;
  /// ... or a component's |z| is at least this [sigma]; a drifted group names those
  /// components (and always the largest). At 3 a component of a sensor that did not move
  /// is flagged 0.27 % of the time, and one that moved by 5 of its sigma (4.7 of the
  /// combined sigma after 8 sessions) 96 % of the time.
  double drift_z = 3.0;

  bool IsValid(std::string* error) const;
};

/// How one group's values scatter across a device's sessions.
struct GroupRepeatability {
  std::string group;  ///< "accel.bias", ..
  std::string unit;
  std::vector<std::string> names;
  std::size_t sessions = 0;    ///< sessions with this group (and its first session's unit)
  Eigen::VectorXd mean;        ///< covariance-weighted mean [unit]
  Eigen::VectorXd mean_sigma;  ///< its 1-sigma [unit]
  Eigen::VectorXd scatter;     ///< each component's sample standard deviation [unit]
  Eigen::VectorXd predicted;   ///< the RMS of the sessions' sigmas: the scatter expected [unit]
  double chi2 = 0;             ///< of the sessions about the mean
  int dof = 0;
  double p_value = 1;
  bool consistent = true;  ///< p_value >= HistoryOptions::alpha
};

/// A component that moved, in a drifted group.
struct MovedParameter {
  std::string name;   ///< "b_x", ..
  double change = 0;  ///< this session minus the earlier sessions' mean [unit]
  double z = 0;       ///< change over its combined 1-sigma
};

/// One session's group against the same group of the sessions before it.
struct GroupDrift {
  std::string group;
  std::string unit;
  double mahalanobis = 0;  ///< D = sqrt(D²) [sigma]
  int dof = 0;
  double p_value = 1;
  bool drifted = false;               ///< p_value < drift_alpha, or a component's |z| >= drift_z
  std::vector<MovedParameter> moved;  ///< with drifted: the components named, largest |z| first
};

struct SessionDrift {
  std::int64_t session_id = 0;
  std::size_t earlier = 0;         ///< calibrated sessions before it
  std::vector<GroupDrift> groups;  ///< those that both it and an earlier session have
  [[nodiscard]] bool drifted() const;
};

/// One device's sessions and what they say.
struct DeviceHistory {
  std::string device;
  std::vector<Session> sessions;  ///< by recording time, refused ones too
  std::vector<GroupRepeatability> repeatability;
  std::vector<SessionDrift> drift;  ///< every calibrated session after the first
};

/// The repeatability of each group over the calibrated sessions (refused ones skipped).
std::vector<GroupRepeatability> repeatability(const std::vector<Session>& sessions,
                                              const HistoryOptions& options = {});
/// Each calibrated session after the first against those before it (in the given order).
std::vector<SessionDrift> drift(const std::vector<Session>& sessions,
                                const HistoryOptions& options = {});
/// Both, for `device` of `store`. Throws InputError when the store has no such device.
DeviceHistory device_history(const Store& store, const std::string& device,
                             const HistoryOptions& options = {});

/// One parameter over units: each device's latest calibrated session.
struct ParameterSpread {
  std::string group, name, unit;
  std::size_t devices = 0;
  double mean = 0, sd = 0, min = 0, max = 0;  ///< over the devices [unit]
  double median_sigma = 0;  ///< the devices' median 1-sigma: the spread noise alone makes
};

/// The spread of every parameter over `devices` (a group in the unit most devices have).
std::vector<ParameterSpread> unit_spread(const std::vector<DeviceHistory>& devices);

}  // namespace plumb::history
