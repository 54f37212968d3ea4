#pragma once
// Camera models as a small static registry (after COLMAP): each model is a
// struct with a parameter count and static ImgFromCam / CamFromImg.
//
// * ImgFromCam is templated on the scalar so the same code serves doubles and
//   ceres::Jet (automatic Jacobians). It takes a ray in the camera frame (any
//   length; x right, y down, z along the optical axis) and writes raw pixel
//   coordinates (OpenCV convention). It returns false where the model has no
//   projection (behind a pinhole, past a fisheye's valid field angle).
// * CamFromImg is double only (it inverts the distortion iteratively) and
//   writes a unit bearing vector.
//
// Parameter layouts (docs/camera-models.md):
//   pinhole         fx fy cx cy
//   pinhole_radtan  fx fy cx cy k1 k2 p1 p2 k3
//   kannala_brandt  fx fy cx cy k1 k2 k3 k4 k2nd
#include <cmath>
#include <string>

namespace skywatch {

enum class CameraModelId { kPinhole = 0, kPinholeRadTan = 1, kKannalaBrandt = 2 };

const char* CameraModelName(CameraModelId id);
// Throws std::invalid_argument for an unknown name.
CameraModelId CameraModelFromName(const std::string& name);
int CameraModelNumParams(CameraModelId id);

namespace camera_detail {
// sqrt that is differentiable at 0 for Jets is not needed: callers branch on
// the squared radius before taking it.
using std::atan2;
using std::sqrt;
}  // namespace camera_detail

struct PinholeModel {
  static constexpr CameraModelId kId = CameraModelId::kPinhole;
  static constexpr int kNumParams = 4;

  template <typename T>
  static bool ImgFromCam(const T* p, const T* ray, T* uv) {
    if (!(ray[2] > T(0))) return false;
    uv[0] = p[0] * ray[0] / ray[2] + p[2];
    uv[1] = p[1] * ray[1] / ray[2] + p[3];
    return true;
  }
  static bool CamFromImg(const double* p, double u, double v, double* bearing);
};

struct PinholeRadTanModel {
  static constexpr CameraModelId kId = CameraModelId::kPinholeRadTan;
  static constexpr int kNumParams = 9;

  // Distortion of normalised coordinates (x, y) -> (xd, yd), OpenCV's order.
  template <typename T>
  static void Distort(const T* p, const T& x, const T& y, T* xd, T* yd) {
    const T& k1 = p[4];
    const T& k2 = p[5];
    const T& p1 = p[6];
    const T& p2 = p[7];
    const T& k3 = p[8];
    const T r2 = x * x + y * y;
    const T radial = T(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
    *xd = x * radial + T(2) * p1 * x * y + p2 * (r2 + T(2) * x * x);
    *yd = y * radial + p1 * (r2 + T(2) * y * y) + T(2) * p2 * x * y;
  }

  template <typename T>
  static bool ImgFromCam(const T* p, const T* ray, T* uv) {
    if (!(ray[2] > T(0))) return false;
    const T x = ray[0] / ray[2];
    const T y = ray[1] / ray[2];
    T xd, yd;
    Distort(p, x, y, &xd, &yd);
    uv[0] = p[0] * xd + p[2];
    uv[1] = p[1] * yd + p[3];
    return true;
  }
  static bool CamFromImg(const double* p, double u, double v, double* bearing);
};

// OpenCV's cv::fisheye model in angle form (holds past 90 degrees), plus the
// optional second-stage radial correction k2nd applied to the distorted
// normalised radius: rho = theta_d * (1 + k2nd * theta_d^2). See
// docs/camera-models.md for why this form rather than the seed's pinhole one.
struct KannalaBrandtModel {
  static constexpr CameraModelId kId = CameraModelId::kKannalaBrandt;
  static constexpr int kNumParams = 9;

  template <typename T>
  static T DistortAngle(const T* p, const T& theta) {
    const T t2 = theta * theta;
    const T theta_d = theta * (T(1) + t2 * (p[4] + t2 * (p[5] + t2 * (p[6] + t2 * p[7]))));
    return theta_d * (T(1) + p[8] * theta_d * theta_d);
  }

  template <typename T>
  static bool ImgFromCam(const T* p, const T* ray, T* uv) {
    using camera_detail::atan2;
    using camera_detail::sqrt;
    const T r2 = ray[0] * ray[0] + ray[1] * ray[1];
    const T z = ray[2];
    const T n2 = r2 + z * z;
    if (!(n2 > T(0))) return false;
    if (r2 <= T(1e-18) * n2) {
      // On the axis: theta ~ r/z, so rho * x / r -> x / z (first order).
      if (!(z > T(0))) return false;
      uv[0] = p[0] * ray[0] / z + p[2];
      uv[1] = p[1] * ray[1] / z + p[3];
      return true;
    }
    const T r = sqrt(r2);
    const T theta = atan2(r, z);
    if (!(theta <= T(MaxTheta()))) return false;
    const T rho = DistortAngle(p, theta);
    uv[0] = p[0] * rho * ray[0] / r + p[2];
    uv[1] = p[1] * rho * ray[1] / r + p[3];
    return true;
  }
  static bool CamFromImg(const double* p, double u, double v, double* bearing);
  // Same, with ValidTheta(p) computed once by the caller (it is not cheap).
  static bool CamFromImg(const double* p, double u, double v, double* bearing, double valid_theta);
  // d rho / d theta.
  static double DistortAngleDerivative(const double* p, double theta);

  // Largest field angle (radians) at which the distortion is still monotonic
  // (so invertible), capped at pi; the model is defined on [0, ValidTheta].
  static double ValidTheta(const double* p);
  static constexpr double MaxTheta() { return M_PI; }
};

}  // namespace skywatch
