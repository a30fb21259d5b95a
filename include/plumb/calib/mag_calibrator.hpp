#pragma once
/// @file
/// Magnetometer hard- and soft-iron calibration from a tumble, optionally aligned to the
/// calibrated accelerometer frame.
///
/// Fit. The raw readings m_i of a sensor turned through all directions lie on an ellipsoid;
/// the model (models::MagModel) m = A·(m_raw − h) maps it onto the sphere |m| = r (r the
/// field norm). An ellipsoid-specific algebraic fit (Li & Griffiths 2004) gives the start; a
/// Levenberg–Marquardt fit (Ceres) of the geometric residual
///
///     min_{h, A = Aᵀ}  Σ_i  ρ( (|A·(m_i − h)| − r) / r )
///
/// with a robust loss ρ (Huber by default) refines it, so a few spikes do not bend the fit.
/// Residuals are in fractions of the field (reported in percent). The robust threshold is
/// `robust_threshold_sigmas` times the residuals' robust standard deviation (1.4826 × their
/// median absolute value); samples beyond it are counted as spikes ("rejected").
///
/// Bias. Noise makes the geometric fit's A too small: with white noise of σ (fractions of the
/// field) per axis, |A·(m_i − h)| of the true A averages 1 + σ² and its square 1 + 3σ², so
/// least squares scales A by (1 + σ²)/(1 + 3σ²) ≈ 1 − 2σ². Against A's 1-sigma, which falls
/// as 1/√N, that bias grows as σ·√N (a third of a sigma for 3000 samples at 1 %, several for
/// 20000 at 3 %), so A is multiplied by 1 + 2σ̂², σ̂² the inliers' residual variance.
///
/// Alignment (dot-product method, e.g. Kok & Schön 2016, Li & Li 2012). With a calibrated
/// accelerometer sampled in the same log, the angle between gravity and the field (the dip)
/// is the same in every orientation. With ĝ_i the unit down direction (minus the calibrated
/// specific force) and m̂_i the unit calibrated field at the same instant,
///
///     min_{R_a_m ∈ SO(3), s}  Σ_i  ρ( ĝ_iᵀ · R_a_m · m̂_i − s ),     dip = asin(s)
///
/// gives the rotation R_a_m from the magnetometer into the accelerometer frame; the model's
/// matrix then becomes R_a_m·A. The dip is positive when the field points below the horizon
/// (northern hemisphere); its spread is the standard deviation of asin(ĝ_iᵀ·R_a_m·m̂_i).
/// Accelerometer samples are interpolated linearly to the magnetometer's timestamps.
///
/// Uncertainty. Both fits' covariances are the Gauss–Newton σ̂²·(JᵀJ)⁻¹ at the solution, σ̂²
/// the residuals' variance over the inliers (Σr²/(n − p)): the noise is not known, so the
/// residual scales it. The alignment rotation is perturbed on the left, R_a_m = Exp(δθ)·R̂,
/// δθ about the accelerometer frame's axes. Its error has two parts: the pairs' own noise
/// (the dip residuals), and the soft-iron fit's error carried through the field directions
/// f̂ = A·(m − h)/|A·(m − h)| the alignment is fitted to, δθ = K·δp with
/// K = −(J_θᵀJ_θ)⁻¹J_θᵀJ_p. For isotropic white noise the two are independent to first order
/// (the ellipsoid fit sees the radial component of the noise, the alignment the tangential
/// one), so cov(θ) = cov_pairs(θ) + K·cov(p)·Kᵀ and cov(θ, p) = K·cov(p); the aligned
/// matrix R_a_m·A takes its 1-sigma from both.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "plumb/calib/before_model.hpp"
#include "plumb/core/diagnostic.hpp"
#include "plumb/core/units.hpp"
#include "plumb/detect/static_detector.hpp"
#include "plumb/io/imu_log.hpp"
#include "plumb/models/accel_model.hpp"
#include "plumb/models/mag_model.hpp"

namespace plumb::calib {

/// Options of the magnetometer fit and of its alignment to the accelerometer.
struct MagCalibrationOptions {
  /// Robust loss on the geometric residual.
  enum class Loss { kHuber, kCauchy, kNone };

  /// |m| after calibration [field units], e.g. the local field strength in uT; 1: unit sphere.
  double field_norm = 1.0;
  /// Units of the raw readings; unset: the log's, else counts.
  std::optional<MagUnits> input_units;
  /// Fewest samples accepted (9 parameters; far more are needed for a useful coverage).
  std::size_t min_samples = 50;
  Loss loss = Loss::kHuber;
  /// Robust threshold (loss scale, and the spike count's limit), in robust standard
  /// deviations of the residuals [1].
  double robust_threshold_sigmas = 4.0;
  /// Floor of the robust threshold [fraction of the field], so noiseless data keep a scale.
  double min_robust_threshold = 1e-4;
  /// Refuse when the samples' thinnest principal spread is below this fraction of the
  /// widest (they lie in a plane: the sensor turned about one axis only) [1].
  double min_thickness = 0.05;
  /// Refuse when a parameter's error would exceed this many times the noise of one sample,
  /// times sqrt(samples) (dimensionless; about 1-3 for a full tumble) [1].
  double max_amplification = 50.0;
  /// Warn above this amplification [1].
  double warn_amplification = 8.0;
  /// Warn when fewer than this fraction of the icosphere's directions hold a sample [1].
  double warn_coverage = 0.75;
  /// Subdivisions of the icosahedron used for coverage (1: 42 directions, 2: 162).
  int coverage_subdivisions = 1;
  int max_iterations = 100;

  // Alignment.
  /// Without still intervals, use the samples where | |a| − g | < this × g (the sensor is
  /// turned gently, so the specific force is mostly gravity) [1].
  double align_gravity_tolerance = 0.02;
  /// A magnetometer sample farther than this from both neighbouring accelerometer samples
  /// is not used for the alignment [s].
  double max_accel_gap_s = 0.1;
  /// Fewest sample pairs the alignment needs.
  std::size_t min_align_samples = 50;
  /// Robust threshold of the alignment fit in robust standard deviations [1].
  double align_robust_sigmas = 3.0;

  /// True if the options are consistent; otherwise says why in `error`.
  bool IsValid(std::string* error) const;
};

/// The calibrated accelerometer an alignment refers to.
struct MagAlignmentReference {
  models::AccelModel accel;  ///< calibrated accelerometer (apply() gives specific force)
  double gravity = 1.0;      ///< |g| in the accelerometer's output units
  /// Still intervals of the log's accelerometer samples (indices into log.t_s); empty: use
  /// every sample with |a| ≈ g (see MagCalibrationOptions::align_gravity_tolerance).
  std::vector<detect::SampleRange> still;
};

/// Which accelerometer samples the alignment paired the magnetometer's with.
enum class MagPairSelection {
  kStillIntervals,  ///< the accelerometer's still intervals
  kNearGravity,     ///< every sample whose |a| is within a tolerance of g
};

/// The rotation between the magnetometer and accelerometer frames and the dip found with it.
struct MagAlignment {
  Eigen::Matrix3d R_a_m = Eigen::Matrix3d::Identity();  ///< mag frame -> accel frame
  double dip_deg = 0.0;                ///< inclination of the field below the horizon [deg]
  double dip_spread_deg = 0.0;         ///< standard deviation of the per-sample dip [deg]
  double dip_spread_before_deg = 0.0;  ///< same with R_a_m = identity [deg]
  std::size_t samples = 0;             ///< sample pairs used
  MagPairSelection selection = MagPairSelection::kStillIntervals;
  double gravity_tolerance = 0.0;  ///< kNearGravity: |a| within this fraction of g [1]
  bool converged = false;
  /// Covariance of (δθ [rad], s [1]) from the pairs' residuals alone (align_mag_to_accel);
  /// calibrate_mag adds the soft-iron fit's part to the rotation block.
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  /// 1-sigma of the rotation about the accelerometer frame's x, y, z (R_a_m = Exp(δθ)·R̂)
  /// [rad]: from the pairs alone, or, after calibrate_mag, with the soft iron's error too.
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Zero();
  double dip_sigma_deg = 0.0;  ///< 1-sigma of dip_deg [deg]
};

/// What the magnetometer fit found and how far to trust it.
struct MagCalibration {
  FitStatus status = FitStatus::kNotRun;
  std::string solver_message;  ///< the solver's own words on how it stopped
  int iterations = 0;
  models::MagModel model;                   ///< the calibration (aligned if `alignment`)
  models::MagModel initial;                 ///< the algebraic start
  models::MagModel unaligned;               ///< the fit in the magnetometer frame (A symmetric)
  std::size_t samples = 0;                  ///< magnetometer samples fitted
  std::size_t rejected = 0;                 ///< spikes beyond the robust threshold
  double robust_threshold_percent = 0.0;    ///< that threshold [% of the field]
  double rmse_before_percent = 0.0;         ///< RMS of |m| − r under a sphere fit [%]
  double rmse_initial_percent = 0.0;        ///< under the algebraic start [%]
  double rmse_after_percent = 0.0;          ///< under the calibration, every sample [%]
  double rmse_after_inliers_percent = 0.0;  ///< under the calibration, spikes left out [%]
  BeforeModel before_model = BeforeModel::kSphereFit;  ///< "before": offset and one scale
  /// Fraction of the icosphere's directions (calibrated field, magnetometer frame) with at
  /// least one sample [1].
  double coverage = 0.0;
  std::size_t coverage_directions = 0;  ///< directions on the icosphere grid
  /// Axis directions no sample's field came within 45° of, e.g. "+z".
  std::vector<std::string> missing_directions;
  double condition = 0.0;            ///< cond(A) = the ellipsoid's longest / shortest radius
  double worst_amplification = 0.0;  ///< see MagCalibrationOptions::max_amplification
  Eigen::Vector3d offset_sigma = Eigen::Vector3d::Zero();  ///< 1-sigma of h [input units]
  Eigen::Matrix3d matrix_sigma = Eigen::Matrix3d::Zero();  ///< 1-sigma of A (unaligned)
  /// Covariance of (h [input units], the upper triangle of A: a_xx, a_xy, a_xz, a_yy, a_yz,
  /// a_zz [field units per input unit]); zero when too few inliers to scale it.
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
  /// 1-sigma of model.matrix: matrix_sigma unaligned, that of R_a_m·A when aligned (the
  /// rotation's and A's errors with their correlation) [field units per input unit].
  Eigen::Matrix3d model_matrix_sigma = Eigen::Matrix3d::Zero();
  std::optional<MagAlignment> alignment;
  /// Decisions (units, samples chosen for the alignment) and warnings (coverage, spikes,
  /// weak determination, the dip's spread), in order (Sensor::kMag).
  Diagnostics diagnostics;
};

/// "still intervals" or "|a| within 2 % of g".
std::string describe(const MagAlignment& alignment);

/// Fits h and A to raw readings (no alignment). Throws DataError when the samples cannot pin
/// the ellipsoid: too few, in one plane (rotation about one axis only), or leaving a
/// parameter unpinned.
MagCalibration fit_mag(const std::vector<Eigen::Vector3d>& mag_raw,
                       const MagCalibrationOptions& options);

/// The rotation and dip from pairs of unit vectors at the same instants: `down_a` the
/// gravity (down) direction in the accelerometer frame, `field_m` the field direction in
/// the magnetometer frame. Throws DataError when there are too few pairs or they leave the
/// rotation undetermined.
MagAlignment align_mag_to_accel(const std::vector<Eigen::Vector3d>& down_a,
                                const std::vector<Eigen::Vector3d>& field_m,
                                const MagCalibrationOptions& options);

/// The whole calibration from a log: fit_mag on log.mag_raw, then, with `reference` and an
/// accelerometer in the log, the alignment on the samples `reference` selects.
MagCalibration calibrate_mag(const io::ImuLog& log, const MagCalibrationOptions& options,
                             const MagAlignmentReference* reference = nullptr);

/// Derivatives of one alignment residual r = ĝᵀ·Exp(δθ)·R_a_m·f̂ − s at δθ = 0, with
/// f̂ = A·(m_raw − h)/|A·(m_raw − h)| (A = unaligned.matrix, symmetric, h = unaligned.offset).
struct DipResidualJacobian {
  Eigen::Matrix<double, 1, 4> rotation_dip;  ///< d r / d(δθ [rad], s): ((R·f̂) × ĝ)ᵀ, −1
  /// d r / d(h [input units], a_xx, a_xy, a_xz, a_yy, a_yz, a_zz), a off-diagonal entry
  /// moving both of its places in A.
  Eigen::Matrix<double, 1, 9> mag;
};

/// The alignment residual's derivatives for one pair (see DipResidualJacobian).
DipResidualJacobian dip_residual_jacobian(const Eigen::Vector3d& down_a,
                                          const Eigen::Matrix3d& R_a_m,
                                          const models::MagModel& unaligned,
                                          const Eigen::Vector3d& mag_raw);

/// d B / d(a_xx, a_xy, a_xz, a_yy, a_yz, a_zz, δθ) of the aligned matrix B = Exp(δθ)·R_a_m·A
/// at δθ = 0, A symmetric: row 3·i + j is B(i, j) (9 × 9: 6 soft-iron entries, 3 angles).
Eigen::Matrix<double, 9, 9> aligned_matrix_jacobian(const Eigen::Matrix3d& R_a_m,
                                                    const Eigen::Matrix3d& A);

}  // namespace plumb::calib
