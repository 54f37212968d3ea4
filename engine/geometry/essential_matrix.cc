#include "engine/geometry/essential_matrix.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace skywatch {

namespace {

// Cubic polynomials in (x, y, z) as 20 coefficients, monomials in graded
// reverse lexicographic order: the ten cubic ones first (the leading
// monomials eliminated by the Groebner basis step), then the quotient
// ring's basis x^2, xy, y^2, xz, yz, z^2, x, y, z, 1.
enum Monomial {
  kX3,
  kX2Y,
  kXY2,
  kY3,
  kX2Z,
  kXYZ,
  kY2Z,
  kXZ2,
  kYZ2,
  kZ3,
  kX2,
  kXY,
  kY2,
  kXZ,
  kYZ,
  kZ2,
  kX,
  kY,
  kZ,
  k1,
  kNumMonomials
};
using Poly = std::array<double, kNumMonomials>;

// Exponents (of x, y, z) of each monomial, and the inverse table.
constexpr int kExp[kNumMonomials][3] = {{3, 0, 0}, {2, 1, 0}, {1, 2, 0}, {0, 3, 0}, {2, 0, 1},
                                        {1, 1, 1}, {0, 2, 1}, {1, 0, 2}, {0, 1, 2}, {0, 0, 3},
                                        {2, 0, 0}, {1, 1, 0}, {0, 2, 0}, {1, 0, 1}, {0, 1, 1},
                                        {0, 0, 2}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 0}};

int MonomialIndex(int a, int b, int c) {
  for (int m = 0; m < kNumMonomials; ++m)
    if (kExp[m][0] == a && kExp[m][1] == b && kExp[m][2] == c) return m;
  return -1;
}

// Product of two polynomials whose degrees add up to at most 3.
Poly Mul(const Poly& p, const Poly& q) {
  Poly r{};
  for (int i = 0; i < kNumMonomials; ++i) {
    if (p[i] == 0) continue;
    for (int j = 0; j < kNumMonomials; ++j) {
      if (q[j] == 0) continue;
      const int m =
          MonomialIndex(kExp[i][0] + kExp[j][0], kExp[i][1] + kExp[j][1], kExp[i][2] + kExp[j][2]);
      if (m < 0) throw std::logic_error("five-point: polynomial degree above 3");
      r[m] += p[i] * q[j];
    }
  }
  return r;
}

Poly Add(const Poly& p, const Poly& q, double s = 1.0) {
  Poly r;
  for (int i = 0; i < kNumMonomials; ++i) r[i] = p[i] + s * q[i];
  return r;
}

using PolyMatrix = std::array<std::array<Poly, 3>, 3>;

PolyMatrix MatMul(const PolyMatrix& a, const PolyMatrix& b, bool transpose_b) {
  PolyMatrix r{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        r[i][j] = Add(r[i][j], Mul(a[i][k], transpose_b ? b[j][k] : b[k][j]));
  return r;
}

// Stewenius, Engels and Nister, "Recent developments on direct relative
// orientation" (2006): E = x X + y Y + z Z + W from the null space of the
// five epipolar constraints; det(E) = 0 and 2 E E^T E - tr(E E^T) E = 0 are
// ten cubics in (x, y, z); Gauss-Jordan elimination of their ten cubic
// monomials gives the action matrix of multiplication by x on the quotient
// ring, whose real eigenvectors are the (up to ten) solutions.
std::vector<Eigen::Matrix3d> FivePoint(const std::vector<BearingPair>& samples) {
  Eigen::Matrix<double, 5, 9> A;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector3d& a = samples[i].f1;
    const Eigen::Vector3d& b = samples[i].f2;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A(i, 3 * r + c) = b[r] * a[c];
  }
  Eigen::JacobiSVD<Eigen::Matrix<double, 5, 9>> svd(A, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 9, 9>& V = svd.matrixV();
  // Null space basis X, Y, Z, W = the last four right singular vectors.
  PolyMatrix E{};
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      Poly& e = E[r][c];
      e.fill(0.0);
      e[kX] = V(3 * r + c, 5);
      e[kY] = V(3 * r + c, 6);
      e[kZ] = V(3 * r + c, 7);
      e[k1] = V(3 * r + c, 8);
    }
  }
  const PolyMatrix EEt = MatMul(E, E, true);
  const PolyMatrix EEtE = MatMul(EEt, E, false);
  const Poly trace = Add(Add(EEt[0][0], EEt[1][1]), EEt[2][2]);
  Eigen::Matrix<double, 10, kNumMonomials> M;
  int row = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const Poly eq = Add(EEtE[i][j], Mul(trace, E[i][j]), -0.5);  // (2EE^TE - tr E)/2
      for (int m = 0; m < kNumMonomials; ++m) M(row, m) = eq[m];
      ++row;
    }
  }
  const Poly det = Add(Add(Mul(E[0][0], Add(Mul(E[1][1], E[2][2]), Mul(E[1][2], E[2][1]), -1)),
                           Mul(E[0][1], Add(Mul(E[1][2], E[2][0]), Mul(E[1][0], E[2][2]), -1))),
                       Mul(E[0][2], Add(Mul(E[1][0], E[2][1]), Mul(E[1][1], E[2][0]), -1)));
  for (int m = 0; m < kNumMonomials; ++m) M(row, m) = det[m];

  const Eigen::Matrix<double, 10, 10> lead = M.leftCols<10>();
  const Eigen::FullPivLU<Eigen::Matrix<double, 10, 10>> lu(lead);
  if (!lu.isInvertible()) return {};
  const Eigen::Matrix<double, 10, 10> B = lu.solve(M.rightCols<10>().eval());
  // Row r of B: leading monomial r = -(B.row(r) . basis). Action matrix of x
  // on the basis (x^2, xy, y^2, xz, yz, z^2, x, y, z, 1).
  Eigen::Matrix<double, 10, 10> act = Eigen::Matrix<double, 10, 10>::Zero();
  act.row(0) = -B.row(kX3);
  act.row(1) = -B.row(kX2Y);
  act.row(2) = -B.row(kXY2);
  act.row(3) = -B.row(kX2Z);
  act.row(4) = -B.row(kXYZ);
  act.row(5) = -B.row(kXZ2);
  act(6, kX2 - kX2) = 1;  // x * x = x^2
  act(7, kXY - kX2) = 1;  // x * y = xy
  act(8, kXZ - kX2) = 1;  // x * z = xz
  act(9, kX - kX2) = 1;   // x * 1 = x
  Eigen::EigenSolver<Eigen::Matrix<double, 10, 10>> eig(act);
  if (eig.info() != Eigen::Success) return {};
  std::vector<Eigen::Matrix3d> out;
  for (int k = 0; k < 10; ++k) {
    if (std::abs(eig.eigenvalues()[k].imag()) > 1e-10 * (1 + std::abs(eig.eigenvalues()[k])))
      continue;
    const Eigen::Matrix<double, 10, 1> v = eig.eigenvectors().col(k).real();
    if (std::abs(v[9]) < 1e-12 * v.norm()) continue;
    const double x = v[kX - kX2] / v[9], y = v[kY - kX2] / v[9], z = v[kZ - kX2] / v[9];
    Eigen::Matrix<double, 9, 1> e = x * V.col(5) + y * V.col(6) + z * V.col(7) + V.col(8);
    e.normalize();
    Eigen::Matrix3d Em;
    Em << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
    if (Em.allFinite()) out.push_back(Em);
  }
  return out;
}

// Least-squares essential matrix of >= 8 correspondences (linear, on
// bearings), projected onto the essential manifold.
std::vector<Eigen::Matrix3d> EightPoint(const std::vector<BearingPair>& samples) {
  const int n = static_cast<int>(samples.size());
  Eigen::Matrix<double, 9, 9> AtA = Eigen::Matrix<double, 9, 9>::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = samples[i].f1;
    const Eigen::Vector3d& b = samples[i].f2;
    Eigen::Matrix<double, 9, 1> row;
    // b^T E a = sum_ij b_i E_ij a_j, E stored row-major in the null vector.
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) row(3 * r + c) = b[r] * a[c];
    AtA += row * row.transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(AtA, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 9, 1> e = svd.matrixV().col(8);
  if (!e.allFinite()) return {};
  Eigen::Matrix3d E;
  E << e(0), e(1), e(2), e(3), e(4), e(5), e(6), e(7), e(8);
  // Project onto the essential manifold: singular values (1, 1, 0).
  Eigen::JacobiSVD<Eigen::Matrix3d> s3(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return {s3.matrixU() * Eigen::Vector3d(1, 1, 0).asDiagonal() * s3.matrixV().transpose()};
}

}  // namespace

std::vector<Eigen::Matrix3d> EssentialMatrixEstimator::Estimate(
    const std::vector<Sample>& samples) const {
  const int n = static_cast<int>(samples.size());
  if (n == kMinNumSamples) return FivePoint(samples);
  if (n >= 8) return EightPoint(samples);
  return {};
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
