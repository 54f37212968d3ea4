#include "engine/geometry/essential_matrix.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace skywatch {

std::vector<Eigen::Matrix3d> EssentialMatrixEstimator::Estimate(
    const std::vector<Sample>& samples) const {
  const int n = static_cast<int>(samples.size());
  if (n < kMinNumSamples) return {};
  Eigen::Matrix<double, Eigen::Dynamic, 9> A(n, 9);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = samples[i].f1;
    const Eigen::Vector3d& b = samples[i].f2;
    // b^T E a = sum_ij b_i E_ij a_j, E stored row-major in the null vector.
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(i, 3 * r + c) = b[r] * a[c];
  }
  Eigen::Matrix<double, 9, 1> e;
  if (n == 8) {
    // Square-ish system: the null vector of the 8x9 matrix.
    Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 9>> svd(A, Eigen::ComputeFullV);
    e = svd.matrixV().col(8);
  } else {
    const Eigen::Matrix<double, 9, 9> AtA = A.transpose() * A;
    Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(AtA, Eigen::ComputeFullV);
    e = svd.matrixV().col(8);
  }
  if (!e.allFinite()) return {};
  Eigen::Matrix3d E;
  E << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  // Project onto the essential manifold: singular values (1, 1, 0).
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d P =
      svd.matrixU() * Eigen::Vector3d(1, 1, 0).asDiagonal() * svd.matrixV().transpose();
  return {P};
}

double EpipolarAngle(const Eigen::Matrix3d& E, const Eigen::Vector3d& f1,
                     const Eigen::Vector3d& f2) {
  const Eigen::Vector3d n2 = E * f1;  // normal of the epipolar plane in camera 2
  const Eigen::Vector3d n1 = E.transpose() * f2;
  const double l2 = n2.norm();
  const double l1 = n1.norm();
  if (l1 < 1e-12 || l2 < 1e-12) return M_PI / 2;
  const double s2 = std::min(1.0, std::abs(f2.dot(n2)) / (l2 * f2.norm()));
  const double s1 = std::min(1.0, std::abs(f1.dot(n1)) / (l1 * f1.norm()));
  return std::asin(std::max(s1, s2));
}

void EssentialMatrixEstimator::Residuals(const std::vector<Sample>& samples, const Model& E,
                                         std::vector<double>* residuals) const {
  residuals->resize(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i)
    (*residuals)[i] = EpipolarAngle(E, samples[i].f1, samples[i].f2);
}

std::optional<Eigen::Vector2d> TwoViewDepths(const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                             const Eigen::Vector3d& f1, const Eigen::Vector3d& f2) {
  // Camera 2's centre in camera 1: c2 = -R^T t; its ray direction g = R^T f2.
  // Solve d1 f1 - d2 g = c2 in least squares.
  const Eigen::Vector3d c2 = -R.transpose() * t;
  const Eigen::Vector3d g = R.transpose() * f2;
  const double a = f1.dot(f1), b = f1.dot(g), c = g.dot(g);
  const double d = f1.dot(c2), e = g.dot(c2);
  const double den = a * c - b * b;
  if (den < 1e-12 * a * c) return std::nullopt;
  const double d1 = (d * c - b * e) / den;
  const double d2 = (b * d - a * e) / den;
  return Eigen::Vector2d(d1, d2);
}

std::optional<RelativePose> PoseFromEssential(const Eigen::Matrix3d& E,
                                              const std::vector<BearingPair>& pairs) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU();
  Eigen::Matrix3d V = svd.matrixV();
  if (U.determinant() < 0) U = -U;
  if (V.determinant() < 0) V = -V;
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d Rs[2] = {U * W * V.transpose(), U * W.transpose() * V.transpose()};
  const Eigen::Vector3d t0 = U.col(2).normalized();
  std::optional<RelativePose> best;
  for (const Eigen::Matrix3d& R : Rs) {
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector3d t = sign * t0;
      int front = 0;
      for (const BearingPair& p : pairs) {
        const auto d = TwoViewDepths(R, t, p.f1, p.f2);
        if (d && (*d)[0] > 0 && (*d)[1] > 0) ++front;
      }
      if (front > 0 && (!best || front > best->num_in_front)) best = RelativePose{R, t, front};
    }
  }
  return best;
}

}  // namespace skywatch
