#include "engine/sim/splat.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace skywatch::sim {
namespace {

inline double Clamp01(double v) { return v < 0 ? 0 : (v > 1 ? 1 : v); }

inline void Blend(uchar* p, int channels, const double* colour, double a, SplatBlend blend) {
  for (int c = 0; c < channels; ++c) {
    double v = p[c];
    v = blend == SplatBlend::kOver ? v + a * (colour[c] - v) : v + a * colour[c];
    p[c] = static_cast<uchar>(std::clamp(v + 0.5, 0.0, 255.0));
  }
}

}  // namespace

Splat ResolveSmallSplat(const Splat& in, double psf) {
  Splat s = in;
  if (in.profile != SplatProfile::kUniform) return s;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(in.cov);
  const Eigen::Vector2d ev = eig.eigenvalues().cwiseMax(1e-8);  // ascending
  const double s_min = std::sqrt(ev[0]), s_max = std::sqrt(ev[1]);
  if (s_max < 1.0) {
    // Energy of the filled ellipse = alpha * area = alpha * 4 pi sqrt(det);
    // Gaussian energy = A * 2 pi sqrt(det').
    s.profile = SplatProfile::kGaussian;
    s.cov = in.cov + psf * psf * Eigen::Matrix2d::Identity();
    const double area = 4.0 * std::sqrt(ev[0] * ev[1]);
    s.alpha = in.alpha * area / (2.0 * std::sqrt(s.cov.determinant()));
    if (s.blend == SplatBlend::kOver) s.alpha = std::min(s.alpha, 1.0);
  } else if (s_min < 0.5) {
    const Eigen::Vector2d minor = eig.eigenvectors().col(0);
    s.cov += (0.25 - ev[0]) * minor * minor.transpose();
    s.alpha = in.alpha * s_min / 0.5;
  }
  return s;
}

void DrawSplat(const Splat& s, cv::Mat* image) {
  const int channels = image->channels();
  const double det = s.cov.determinant();
  if (!(det > 0) || !(s.alpha > 0) || !s.centre.allFinite()) return;
  const Eigen::Matrix2d P = s.cov.inverse();
  // The ellipse m <= k spans exactly +-k sqrt(cov_xx) in x and +-k sqrt(cov_yy) in y.
  const double k = s.profile == SplatProfile::kGaussian ? 3.5 : 2.0;
  const double rx = k * std::sqrt(s.cov(0, 0)) + 1.5, ry = k * std::sqrt(s.cov(1, 1)) + 1.5;
  const int x0 = std::max(0, static_cast<int>(std::floor(s.centre.x() - rx)));
  const int x1 = std::min(image->cols - 1, static_cast<int>(std::ceil(s.centre.x() + rx)));
  const int y0 = std::max(0, static_cast<int>(std::floor(s.centre.y() - ry)));
  const int y1 = std::min(image->rows - 1, static_cast<int>(std::ceil(s.centre.y() + ry)));
  for (int y = y0; y <= y1; ++y) {
    uchar* row = image->ptr<uchar>(y);
    const double dy = y - s.centre.y();
    for (int x = x0; x <= x1; ++x) {
      const double dx = x - s.centre.x();
      const double m2 = P(0, 0) * dx * dx + 2 * P(0, 1) * dx * dy + P(1, 1) * dy * dy;
      double w;
      switch (s.profile) {
        case SplatProfile::kGaussian:
          if (m2 > 12.25) continue;
          w = std::exp(-0.5 * m2);
          break;
        case SplatProfile::kCone:
          if (m2 >= 4) continue;
          w = 1.0 - 0.5 * std::sqrt(m2);
          break;
        default: {
          // Distance to the rim to first order: (2 - m) / |grad m|, with
          // grad m = P d / m; coverage ramps over one pixel across it.
          const double m = std::sqrt(m2);
          if (m < 1e-9) {
            w = 1;
          } else {
            const double gx = P(0, 0) * dx + P(0, 1) * dy, gy = P(0, 1) * dx + P(1, 1) * dy;
            w = Clamp01(0.5 + (2.0 - m) * m / std::sqrt(gx * gx + gy * gy));
          }
          if (w <= 0) continue;
        }
      }
      Blend(row + x * channels, channels, s.colour, s.alpha * w, s.blend);
    }
  }
}

void DrawStreak(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r,
                const double colour[3], double alpha, cv::Mat* image) {
  if (!a.allFinite() || !b.allFinite()) return;
  const int channels = image->channels();
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double reach = r + 1.5;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - reach)));
  const int x1 =
      std::min(image->cols - 1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - reach)));
  const int y1 =
      std::min(image->rows - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + reach)));
  for (int y = y0; y <= y1; ++y) {
    uchar* row = image->ptr<uchar>(y);
    for (int x = x0; x <= x1; ++x) {
      const Eigen::Vector2d p(x, y);
      const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const double d = (p - (a + t * ab)).norm();
      const double w = Clamp01(r + 0.5 - d);
      if (w > 0) Blend(row + x * channels, channels, colour, alpha * w, SplatBlend::kOver);
    }
  }
}

}  // namespace skywatch::sim
