#include "engine/camera/camera_models.h"

#include <algorithm>
#include <stdexcept>

namespace skywatch {

const char* CameraModelName(CameraModelId id) {
  switch (id) {
    case CameraModelId::kPinhole:
      return "pinhole";
    case CameraModelId::kPinholeRadTan:
      return "pinhole_radtan";
    case CameraModelId::kKannalaBrandt:
      return "kannala_brandt";
  }
  return "unknown";
}

CameraModelId CameraModelFromName(const std::string& name) {
  if (name == "pinhole") return CameraModelId::kPinhole;
  if (name == "pinhole_radtan") return CameraModelId::kPinholeRadTan;
  if (name == "kannala_brandt") return CameraModelId::kKannalaBrandt;
  throw std::invalid_argument("unknown camera model '" + name +
                              "' (expected kannala_brandt, pinhole_radtan or pinhole)");
}

int CameraModelNumParams(CameraModelId id) {
  switch (id) {
    case CameraModelId::kPinhole:
      return PinholeModel::kNumParams;
    case CameraModelId::kPinholeRadTan:
      return PinholeRadTanModel::kNumParams;
    case CameraModelId::kKannalaBrandt:
      return KannalaBrandtModel::kNumParams;
  }
  return 0;
}

namespace {

void Normalise(double x, double y, double z, double* bearing) {
  const double n = std::sqrt(x * x + y * y + z * z);
  bearing[0] = x / n;
  bearing[1] = y / n;
  bearing[2] = z / n;
}

}  // namespace

bool PinholeModel::CamFromImg(const double* p, double u, double v, double* bearing) {
  Normalise((u - p[2]) / p[0], (v - p[3]) / p[1], 1.0, bearing);
  return std::isfinite(bearing[0]) && std::isfinite(bearing[1]);
}

bool PinholeRadTanModel::CamFromImg(const double* p, double u, double v, double* bearing) {
  const double xd = (u - p[2]) / p[0];
  const double yd = (v - p[3]) / p[1];
  // Newton on the 2D distortion map, started at the distorted point. The
  // Jacobian is formed analytically; OpenCV's fixed-point iteration stalls
  // for strong distortion, Newton converges quadratically.
  double x = xd, y = yd;
  for (int it = 0; it < 50; ++it) {
    double fx, fy;
    Distort(p, x, y, &fx, &fy);
    const double ex = fx - xd, ey = fy - yd;
    if (ex * ex + ey * ey < 1e-30) break;
    const double k1 = p[4], k2 = p[5], p1 = p[6], p2 = p[7], k3 = p[8];
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial = k1 + r2 * (2 * k2 + 3 * k3 * r2);  // d radial / d r2
    const double j00 = radial + 2 * x * x * dradial + 2 * p1 * y + 6 * p2 * x;
    const double j01 = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
    const double j10 = 2 * x * y * dradial + 2 * p1 * x + 2 * p2 * y;
    const double j11 = radial + 2 * y * y * dradial + 6 * p1 * y + 2 * p2 * x;
    const double det = j00 * j11 - j01 * j10;
    if (std::abs(det) < 1e-15) return false;
    x -= (j11 * ex - j01 * ey) / det;
    y -= (-j10 * ex + j00 * ey) / det;
    if (!std::isfinite(x) || !std::isfinite(y)) return false;
  }
  double fx, fy;
  Distort(p, x, y, &fx, &fy);
  if (std::hypot(fx - xd, fy - yd) > 1e-9 * (1 + std::hypot(xd, yd))) return false;
  Normalise(x, y, 1.0, bearing);
  return true;
}

double KannalaBrandtModel::ValidTheta(const double* p) {
  // Scan for the first angle where d(rho)/d(theta) <= 0 (the polynomial
  // folds back); bisect it to 1e-12.
  auto derivative = [p](double t) { return DistortAngleDerivative(p, t); };
  const double step = 1e-3;
  double prev = 0.0;
  for (double t = step; t <= MaxTheta(); t += step) {
    if (derivative(t) <= 0.0) {
      double lo = prev, hi = t;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (derivative(mid) > 0 ? lo : hi) = mid;
      }
      return lo;
    }
    prev = t;
  }
  return MaxTheta();
}

double KannalaBrandtModel::DistortAngleDerivative(const double* p, double theta) {
  const double t2 = theta * theta;
  const double theta_d = theta * (1 + t2 * (p[4] + t2 * (p[5] + t2 * (p[6] + t2 * p[7]))));
  const double dtheta_d = 1 + t2 * (3 * p[4] + t2 * (5 * p[5] + t2 * (7 * p[6] + t2 * 9 * p[7])));
  return dtheta_d * (1 + 3 * p[8] * theta_d * theta_d);
}

bool KannalaBrandtModel::CamFromImg(const double* p, double u, double v, double* bearing) {
  return CamFromImg(p, u, v, bearing, ValidTheta(p));
}

bool KannalaBrandtModel::CamFromImg(const double* p, double u, double v, double* bearing,
                                    double theta_max) {
  const double mx = (u - p[2]) / p[0];
  const double my = (v - p[3]) / p[1];
  const double rho = std::sqrt(mx * mx + my * my);
  if (!std::isfinite(rho)) return false;
  if (rho < 1e-15) {
    bearing[0] = mx;
    bearing[1] = my;
    bearing[2] = 1.0;
    Normalise(mx, my, 1.0, bearing);
    return true;
  }
  // Newton on rho(theta) = DistortAngle(theta), from the equidistant guess.
  // The whole map (both stages) is inverted at once, so k2nd needs no
  // separate inversion and the round trip is exact to rounding.
  if (rho > DistortAngle(p, theta_max)) return false;
  double theta = std::min(rho, theta_max);
  for (int it = 0; it < 60; ++it) {
    const double f = DistortAngle(p, theta) - rho;
    const double d = DistortAngleDerivative(p, theta);
    if (!(d > 0)) return false;
    const double step = f / d;
    theta = std::clamp(theta - step, 0.0, theta_max);
    if (std::abs(step) < 1e-15) break;
  }
  if (std::abs(DistortAngle(p, theta) - rho) > 1e-12 * (1 + rho)) return false;
  const double s = std::sin(theta) / rho;
  Normalise(mx * s, my * s, std::cos(theta), bearing);
  return true;
}

}  // namespace skywatch
