#include "plumb/calib/ellipsoid_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <complex>

#include "core/point_normaliser.hpp"

namespace plumb::calib {
namespace {

using detail::PointNormaliser;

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
  const PointNormaliser nrm(points);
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
  const PointNormaliser nrm(points);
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

namespace {

// Li & Griffiths' constraint matrix for k·J − I² (their eq. 7), 6×6 over (a, b, c, f, g, h).
Eigen::Matrix<double, 6, 6> constraint_matrix(double k) {
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Zero();
  const double m = k / 2.0 - 1.0;
  C.topLeftCorner<3, 3>().setConstant(m);
  C.topLeftCorner<3, 3>().diagonal().setConstant(-1.0);
  C.bottomRightCorner<3, 3>().diagonal().setConstant(-k);
  return C;
}

// The ellipsoid-specific fit for one k, on the reduced scatter matrix (their eqs. 11–14):
// the eigenvector of C1⁻¹·(S11 − S12·S22⁻¹·S21) with the largest eigenvalue, which is the only
// one with v1ᵀ·C1·v1 > 0.
std::optional<Ellipsoid> specific_fit_for_k(const Eigen::Matrix<double, 6, 6>& M,
                                            const Eigen::Matrix<double, 4, 6>& back, double k) {
  const Eigen::Matrix<double, 6, 6> C = constraint_matrix(k);
  const Eigen::Matrix<double, 6, 6> CinvM = C.inverse() * M;
  Eigen::EigenSolver<Eigen::Matrix<double, 6, 6>> es(CinvM);
  if (es.info() != Eigen::Success) return std::nullopt;
  int best = -1;
  for (int i = 0; i < 6; ++i) {
    const std::complex<double> l = es.eigenvalues()[i];
    if (std::abs(l.imag()) > 1e-9 * (1.0 + std::abs(l.real()))) continue;
    if (best < 0 || l.real() > es.eigenvalues()[best].real()) best = i;
  }
  if (best < 0) return std::nullopt;
  Eigen::Matrix<double, 6, 1> v1 = es.eigenvectors().col(best).real();
  if (!(v1.dot(C * v1) > 0)) return std::nullopt;
  const Eigen::Vector4d v2 = back * v1;
  // a, b, c, f (yz), g (xz), h (xy); p, q, r, d.
  Eigen::Matrix3d Q;
  Q << v1[0], v1[5], v1[4], v1[5], v1[1], v1[3], v1[4], v1[3], v1[2];
  Eigen::Vector3d lin = v2.head<3>();
  double d = v2[3];
  if (Q.trace() < 0) {
    Q = -Q;
    lin = -lin;
    d = -d;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> qs(Q);
  if (qs.info() != Eigen::Success || !(qs.eigenvalues().minCoeff() > 0)) return std::nullopt;
  const Eigen::Vector3d c = -Q.ldlt().solve(lin);
  const double rhs = c.dot(Q * c) - d;  // (x − c)ᵀ·Q·(x − c) = rhs
  if (!(rhs > 0) || !c.allFinite()) return std::nullopt;
  return Ellipsoid{c, Q / rhs};
}

}  // namespace

std::optional<Ellipsoid> fit_ellipsoid_specific(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 10) return std::nullopt;
  const PointNormaliser nrm(points);
  // Scatter matrix of the design rows (x², y², z², 2yz, 2xz, 2xy, 2x, 2y, 2z, 1), accumulated
  // row by row so 10⁶ points need no N×10 matrix.
  Eigen::Matrix<double, 10, 10> S = Eigen::Matrix<double, 10, 10>::Zero();
  for (const auto& x : points) {
    const Eigen::Vector3d p = nrm.to(x);
    Eigen::Matrix<double, 10, 1> row;
    row << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(), 2 * p.y() * p.z(), 2 * p.x() * p.z(),
        2 * p.x() * p.y(), 2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0;
    S.selfadjointView<Eigen::Lower>().rankUpdate(row);
  }
  S = S.selfadjointView<Eigen::Lower>();
  const Eigen::Matrix<double, 6, 6> S11 = S.topLeftCorner<6, 6>();
  const Eigen::Matrix<double, 6, 4> S12 = S.topRightCorner<6, 4>();
  const Eigen::Matrix4d S22 = S.bottomRightCorner<4, 4>();
  const auto S22_dec = S22.completeOrthogonalDecomposition();
  const Eigen::Matrix<double, 4, 6> back = -S22_dec.solve(S12.transpose());
  if (!back.allFinite()) return std::nullopt;
  const Eigen::Matrix<double, 6, 6> M = S11 + S12 * back;

  std::optional<Ellipsoid> best = specific_fit_for_k(M, back, 4.0);
  if (!best) return std::nullopt;
  // Bisection on k (in log k) for the largest k whose fit is still an ellipsoid: a larger k
  // is a weaker constraint, so that fit is closer to the unconstrained least squares.
  constexpr double kMax = 1e6;
  if (auto e = specific_fit_for_k(M, back, kMax)) {
    best = e;
  } else {
    double lo = std::log(4.0), hi = std::log(kMax);
    for (int it = 0; it < 40 && hi - lo > 1e-3; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (auto e = specific_fit_for_k(M, back, std::exp(mid))) {
        best = e;
        lo = mid;
      } else {
        hi = mid;
      }
    }
  }
  return nrm.back(*best);
}

}  // namespace plumb::calib
