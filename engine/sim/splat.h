#pragma once
// Anti-aliased elliptical footprints ("splats") drawn into 8-bit images:
// every visible thing (drone parts, birds, lights, lamp spots) is a few of
// them. A splat is given by its centre and the 2x2 second-moment matrix of
// its footprint in pixels, so a projected 3D shape keeps its true sub-pixel
// centre and its size and shape from the lens Jacobian.
#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace skywatch::sim {

enum class SplatProfile {
  kUniform,   // filled ellipse (boundary at Mahalanobis distance 2), AA edge
  kGaussian,  // Gaussian with the given covariance, amplitude `alpha`
  kCone,      // linear fall-off from the centre to the rim (NIR lamp, seed Fig. 6)
};
enum class SplatBlend { kOver, kAdd };

struct Splat {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Matrix2d cov = Eigen::Matrix2d::Identity();
  double colour[3] = {0, 0, 0};  // image channel order (grey in [0])
  double alpha = 1.0;            // opacity (over) or gain (add)
  SplatProfile profile = SplatProfile::kUniform;
  SplatBlend blend = SplatBlend::kOver;
};

// Turns a uniform footprint too small to draw as a filled ellipse into the
// equivalent one that can be: below ~1 px it becomes a Gaussian of the same
// energy blurred by the optics (psf_sigma_px); a thin one is widened to
// 0.5 px sigma with its opacity reduced in proportion.
Splat ResolveSmallSplat(const Splat& splat, double psf_sigma_px);

// Draws into an 8-bit image (1 or 3 channels), saturating.
void DrawSplat(const Splat& splat, cv::Mat* image);

// A thick anti-aliased segment (rain and snow streaks): radius in pixels.
void DrawStreak(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double radius_px,
                const double colour[3], double alpha, cv::Mat* image);

}  // namespace skywatch::sim
