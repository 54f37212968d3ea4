#include "engine/geometry/epipolar.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

namespace skywatch {

std::optional<Eigen::Matrix3d> BearingCovariance(const Camera& camera,
                                                 const Eigen::Vector3d& bearing_in_cam,
                                                 double sigma_px) {
  const Eigen::Vector3d b = bearing_in_cam.normalized();
  Eigen::Matrix<double, 2, 3> j;
  if (!camera.ImgFromCam(b, &j)) return std::nullopt;
  // Orthonormal basis of the tangent plane at b.
  const Eigen::Vector3d helper =
      std::abs(b.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  Eigen::Matrix<double, 3, 2> tangent;
  tangent.col(0) = b.cross(helper).normalized();
  tangent.col(1) = b.cross(tangent.col(0));
  const Eigen::Matrix2d jt = j * tangent;  // pixels per radian in the tangent plane
  const double det = jt.determinant();
  if (!std::isfinite(det) || std::abs(det) < 1e-12) return std::nullopt;
  const Eigen::Matrix2d m = jt.inverse();  // radians per pixel
  return (sigma_px * sigma_px) * tangent * (m * m.transpose()) * tangent.transpose();
}

namespace {

// e = b_a . (b_b x t) and its variance from the bearings' covariances:
// de = (b_b x t) . db_a + (t x b_a) . db_b.
struct Coplanarity {
  Eigen::Vector3d bb_x_t, t_x_ba;
  double e = 0.0, var = 0.0;
};

Coplanarity CoplanarityOf(const Eigen::Vector3d& t, const Eigen::Vector3d& bearing_a,
                          const Eigen::Matrix3d& cov_a, const Eigen::Vector3d& bearing_b,
                          const Eigen::Matrix3d& cov_b) {
  Coplanarity c;
  c.bb_x_t = bearing_b.cross(t);
  c.t_x_ba = t.cross(bearing_a);
  c.e = bearing_a.dot(c.bb_x_t);
  c.var = c.bb_x_t.dot(cov_a * c.bb_x_t) + c.t_x_ba.dot(cov_b * c.t_x_ba);
  return c;
}

double Chi2(const Coplanarity& c) {
  return c.var > 0 ? c.e * c.e / c.var : std::numeric_limits<double>::infinity();
}

}  // namespace

double EpipolarChi2(const Eigen::Vector3d& center_a, const Eigen::Vector3d& bearing_a,
                    const Eigen::Matrix3d& cov_a, const Eigen::Vector3d& center_b,
                    const Eigen::Vector3d& bearing_b, const Eigen::Matrix3d& cov_b) {
  return Chi2(CoplanarityOf(center_b - center_a, bearing_a, cov_a, bearing_b, cov_b));
}

EpipolarError AngularEpipolarError(const Eigen::Vector3d& center_a,
                                   const Eigen::Vector3d& bearing_a, const Eigen::Matrix3d& cov_a,
                                   const Eigen::Vector3d& center_b,
                                   const Eigen::Vector3d& bearing_b, const Eigen::Matrix3d& cov_b) {
  EpipolarError out;
  const Eigen::Vector3d t = center_b - center_a;
  const Coplanarity c = CoplanarityOf(t, bearing_a, cov_a, bearing_b, cov_b);
  const double na = c.t_x_ba.norm();  // |t x b_a|
  const double nb = c.bb_x_t.norm();  // |t x b_b|
  out.angle_b = na > 0 ? std::asin(std::min(1.0, std::abs(c.e) / na)) : M_PI / 2;
  out.angle_a = nb > 0 ? std::asin(std::min(1.0, std::abs(c.e) / nb)) : M_PI / 2;
  out.symmetric = out.angle_a + out.angle_b;
  out.chi2 = Chi2(c);
  // Closest points: minimise |c_a + s b_a - c_b - u b_b|^2.
  const double ab = bearing_a.dot(bearing_b);
  const double denom = 1.0 - ab * ab;
  if (denom > 1e-15) {
    const double ta = t.dot(bearing_a), tb = t.dot(bearing_b);
    out.depth_a = (ta - ab * tb) / denom;
    out.depth_b = (ab * ta - tb) / denom;
  } else {
    out.depth_a = out.depth_b = -1.0;  // parallel: no intersection
  }
  return out;
}

}  // namespace skywatch
