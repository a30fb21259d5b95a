#include "plumb/calib/ellipsoid_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

namespace plumb::calib {
namespace {

// Points moved to their centroid and divided by their RMS spread: the fits below are solved
// in these coordinates and mapped back.
struct Normaliser {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double scale = 1.0;
  explicit Normaliser(const std::vector<Eigen::Vector3d>& p) {
    for (const auto& x : p) mean += x;
    mean /= static_cast<double>(p.size());
    double ss = 0;
    for (const auto& x : p) ss += (x - mean).squaredNorm();
    scale = std::sqrt(ss / static_cast<double>(p.size()));
    if (!(scale > 0)) scale = 1.0;
  }
  [[nodiscard]] Eigen::Vector3d to(const Eigen::Vector3d& x) const { return (x - mean) / scale; }
  // An ellipsoid in normalised coordinates back in the original ones.
  [[nodiscard]] Ellipsoid back(const Ellipsoid& e) const {
    return {mean + scale * e.center, e.shape / (scale * scale)};
  }
};

// From the quadric xᵀ·A3·x + 2·vᵀ·x = 1 to centre and shape, if it is an ellipsoid.
std::optional<Ellipsoid> from_quadric(const Eigen::Matrix3d& A3, const Eigen::Vector3d& v) {
  Eigen::LDLT<Eigen::Matrix3d> ldlt(A3);
  if (ldlt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d c = -ldlt.solve(v);
  const double k = 1.0 + c.dot(A3 * c);
  if (!(k > 0) || !c.allFinite()) return std::nullopt;
  Ellipsoid e{c, A3 / k};
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(e.shape);
  if (es.info() != Eigen::Success || !(es.eigenvalues().minCoeff() > 0)) return std::nullopt;
  return e;
}

}  // namespace

std::optional<Ellipsoid> fit_ellipsoid_general(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 9) return std::nullopt;
  const Normaliser nrm(points);
  Eigen::MatrixXd D(points.size(), 9);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = nrm.to(points[i]);
    const double x = p.x(), y = p.y(), z = p.z();
    D.row(static_cast<Eigen::Index>(i)) << x * x, y * y, z * z, 2 * x * y, 2 * x * z, 2 * y * z,
        2 * x, 2 * y, 2 * z;
  }
  const Eigen::VectorXd th = D.colPivHouseholderQr().solve(
      Eigen::VectorXd::Ones(static_cast<Eigen::Index>(points.size())));
  if (!th.allFinite()) return std::nullopt;
  Eigen::Matrix3d A3;
  A3 << th[0], th[3], th[4], th[3], th[1], th[5], th[4], th[5], th[2];
  auto e = from_quadric(A3, th.tail<3>());
  if (!e) return std::nullopt;
  return nrm.back(*e);
}

std::optional<Ellipsoid> fit_ellipsoid_axis_aligned(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 6) return std::nullopt;
  const Normaliser nrm(points);
  Eigen::MatrixXd D(points.size(), 6);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = nrm.to(points[i]);
    D.row(static_cast<Eigen::Index>(i)) << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), 2 * p.x(),
        2 * p.y(), 2 * p.z();
  }
  const Eigen::VectorXd th = D.colPivHouseholderQr().solve(
      Eigen::VectorXd::Ones(static_cast<Eigen::Index>(points.size())));
  if (!th.allFinite()) return std::nullopt;
  auto e = from_quadric(th.head<3>().asDiagonal(), th.tail<3>());
  if (!e) return std::nullopt;
  return nrm.back(*e);
}

std::optional<Ellipsoid> fit_sphere(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) return std::nullopt;
  const Normaliser nrm(points);
  // |p|² = 2·cᵀp + (r² − |c|²)
  Eigen::MatrixXd D(points.size(), 4);
  Eigen::VectorXd rhs(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = nrm.to(points[i]);
    const auto r = static_cast<Eigen::Index>(i);
    D.row(r) << 2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0;
    rhs[r] = p.squaredNorm();
  }
  const Eigen::Vector4d th = D.colPivHouseholderQr().solve(rhs);
  const Eigen::Vector3d c = th.head<3>();
  const double r2 = th[3] + c.squaredNorm();
  if (!(r2 > 0) || !c.allFinite()) return std::nullopt;
  return nrm.back({c, Eigen::Matrix3d::Identity() / r2});
}

}  // namespace plumb::calib
