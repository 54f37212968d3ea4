#pragma once
// The calibration lamp in near-infrared video: a bright, compact, roughly
// elliptical cone of energy. Per frame:
//   1. candidates: connected regions above a detection threshold (robust
//      background + k * noise, and a floor);
//   2. interfering lights rejected by size, shape (fill of the fitted
//      ellipse, axis ratio) and brightness, then by temporal consistency
//      (the lamp moves smoothly; lights that do not move are remembered and
//      dropped);
//   3. sub-pixel centre (the seed's multi-layer ellipse fit): iso-intensity
//      contours at five levels between the local background and the peak,
//      found to sub-pixel by linear interpolation along pixel edges, each
//      fitted by a conic (least squares) whose centre is taken; the five
//      centres are averaged (the seed's choice). The median was measured
//      against it (spot_extractor_test, docs/calibration.md): with white
//      noise the mean is closer to the Cramer-Rao bound at every SNR tried,
//      10 included (1.03-1.12x against 1.11-1.30x), so the mean is default.
#include <opencv2/core.hpp>

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace skywatch {

enum class CentreCombine { kMedian, kMean };

struct SpotCentreOptions {
  // Contour levels as fractions between background (0) and peak (1).
  std::vector<double> levels = {0.2, 0.35, 0.5, 0.65, 0.8};
  CentreCombine combine = CentreCombine::kMean;
  void Check() const;
};

struct SpotCentre {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // raw pixels
  double peak = 0.0;                                 // above background
  double background = 0.0;
  int num_levels = 0;     // levels whose ellipse fit succeeded
  double major_px = 0.0;  // half axes of the middle level's ellipse
  double minor_px = 0.0;
};

// Sub-pixel centre of a spot inside `roi` of `image` (CV_8U, CV_16U or
// CV_32F, one channel). The ROI should hold the spot with a margin of
// background around it. nullopt if no level could be fitted.
std::optional<SpotCentre> LocateSpotCentre(const cv::Mat& image, const cv::Rect& roi,
                                           const SpotCentreOptions& options = {});

struct SpotExtractorOptions {
  // Detection threshold: max(min_threshold, background + k_sigma * noise),
  // in the image's grey levels (8-bit scale for CV_8U).
  double min_threshold = 30.0;
  double k_sigma = 8.0;
  double min_peak = 40.0;  // above background
  int min_area_px = 3;
  int max_area_px = 4000;
  double max_axis_ratio = 3.0;  // of the fitted ellipse (major/minor)
  double min_fill = 0.5;        // region area / area of its bounding ellipse
  int roi_margin_px = 4;
  // Temporal consistency: a candidate within max_jump_px of the lamp's
  // predicted position wins; a light that stays within static_radius_px for
  // static_frames frames is remembered as an interfering light.
  double max_jump_px = 40.0;
  double static_radius_px = 1.0;
  int static_frames = 50;
  SpotCentreOptions centre;
  void Check() const;
};

struct LampSpot {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double width_px = 0, height_px = 0;  // bounding box of the region
  double score = 0;                    // peak above background
};

// Stateful per camera (temporal consistency): feed the frames in order.
class SpotExtractor {
 public:
  explicit SpotExtractor(const SpotExtractorOptions& options = {});
  // The lamp in this frame, or nullopt (not visible, or only rejected lights).
  std::optional<LampSpot> Process(const cv::Mat& frame);
  // All candidates that passed size/shape/brightness in the last frame.
  const std::vector<LampSpot>& candidates() const { return candidates_; }

 private:
  struct StaticLight {
    Eigen::Vector2d position;
    int frames = 0;
  };
  SpotExtractorOptions options_;
  std::vector<LampSpot> candidates_;
  std::vector<StaticLight> lights_;     // positions seen still for a while
  std::vector<Eigen::Vector2d> track_;  // last lamp positions (up to 2)
  int frames_since_lamp_ = 0;
};

}  // namespace skywatch
