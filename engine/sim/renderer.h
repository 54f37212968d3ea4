#pragma once
// Renders one camera of a scenario. Real time comes from doing little per
// frame: the sky (gradient, vignetting, sun glare) is computed once; clouds
// and the illumination gain are refreshed on an interleaved subset of rows
// each frame (every pixel once per clouds.update_period_s); sensor noise is
// a pre-drawn bank added at a random offset with saturating SIMD adds; the
// objects are drawn as small splats (see splat.h) only where they are.
#include <opencv2/core.hpp>
#include <vector>

#include "engine/sim/rng.h"
#include "engine/sim/scenario.h"
#include "engine/sim/splat.h"
#include "engine/sim/world.h"

namespace skywatch::sim {

// How far a bird's wings are open at time t: 1 spread (and while gliding),
// 0 edge-on (up or down); |cos(pi flap_hz t + phase)| while flapping, so
// the span and brightness it modulates beat at flap_hz. `index` is the
// bird's place in Scenario::birds (the default phase).
double WingOpening(const BirdSpec& bird, std::size_t index, double t);

class CameraRenderer {
 public:
  CameraRenderer(const Scenario& scenario, int camera_index, std::uint64_t seed);
  // Renders the frame at time t (non-decreasing between calls) into `image`
  // (8-bit, 1 or 3 channels as the scenario's sensor says).
  void Render(double t, const AirspaceState& objects, cv::Mat* image);

  // The splats of one UAV as this camera sees it (exposed for tests).
  std::vector<Splat> UavSplats(std::size_t uav_index, const ObjectState& state, double t) const;

 private:
  void UpdateBackgroundRows(double t, int phase, int stride);
  double Gain(double t) const;
  // Projects a flat 3D footprint (centre and 3x3 second moments, world) to a
  // splat; false when the centre is not visible to this camera.
  bool ProjectFootprint(const Eigen::Vector3d& centre, const Eigen::Matrix3d& moments,
                        Splat* splat) const;
  void ToChannels(const Eigen::Vector3d& rgb, double gain, double* out) const;
  void AddObjectSplats(double t, const AirspaceState& objects, std::vector<Splat>* splats) const;
  void AddBirdSplats(double t, double gain, const std::vector<ObjectState>& birds,
                     std::vector<Splat>* splats) const;
  void AddInsectSplats(double gain, const std::vector<ObjectState>& insects,
                       std::vector<Splat>* splats) const;
  void AddAircraftSplats(double gain, const std::vector<ObjectState>& aircraft,
                         std::vector<Splat>* splats) const;
  // Number of motion-blur sub-samples for an object moving at `velocity`:
  // about one per pixel moved during the exposure, 1 to 8.
  int BlurSamples(const ObjectState& s) const;
  void DrawPrecipitation(double t, cv::Mat* image);

  const Scenario* scenario_;
  const RigCamera* camera_;
  Rigid3d cam_from_world_;
  int channels_;
  Rng rng_;
  // Per pixel: sky colour with vignetting (float, channels_), additive sun
  // glare (float, channels_), vignetting factor, cloud texture coordinates
  // at t = 0 (NaN: no cloud there), and whether the pixel sees the sky.
  cv::Mat sky_, glare_, vignette_, cloud_uv_, valid_;
  cv::Mat background_;  // 8-bit, what the image shows before objects and noise
  cv::Mat noise_pos_, noise_neg_;
  cv::Mat cloud_texture_;  // float, tiled
  float cloud_threshold_ = 1;
  double texel_m_ = 1;
  int update_stride_ = 1;
  long frame_ = 0;
};

}  // namespace skywatch::sim
