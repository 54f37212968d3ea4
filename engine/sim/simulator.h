#pragma once
// The simulator's library API, used by `skywatch simulate`, by the live
// pipeline as a frame source (the demo site of `skywatch serve`) and by
// tests of later stages:
//
//   Simulator sim(PresetScenario("demo"), seed);
//   std::vector<cv::Mat> images;
//   FrameTruth truth = sim.Render(&images);   // one image per camera
//
// or, without images (observation mode, thousands of frames per second):
//
//   std::vector<FrameTruth> truth;
//   auto rows = GenerateObservations(scenario, seed, &truth);
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/core/observation.h"
#include "engine/sim/scenario.h"
#include "engine/sim/world.h"

namespace skywatch::sim {

class CameraRenderer;

class Simulator {
 public:
  Simulator(Scenario scenario, std::uint64_t seed);
  ~Simulator();
  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;

  const Scenario& scenario() const { return *scenario_; }
  const Rig& rig() const { return scenario_->rig; }
  double frame_rate() const { return scenario_->frame_rate; }
  // Index of the frame set the next call renders.
  FrameIndex next_frame() const { return frame_; }
  // Time of frame i, seconds: i / frame_rate (the middle of its exposure).
  double FrameTime(FrameIndex i) const { return static_cast<double>(i) / frame_rate(); }

  // Renders the next frame set: `images` gets one 8-bit image per camera in
  // rig order (mono or BGR); returns that frame's ground truth. The
  // simulation runs on past the scenario's duration (a live source).
  FrameTruth Render(std::vector<cv::Mat>* images);
  // Advances one frame without rendering; returns its ground truth.
  FrameTruth Skip();

  // UAV `index` (scenario order) flies under outside control (the demo's
  // cooperative drone, flown by a vehicle simulator in a closed loop): every
  // frame advanced from now on takes its position from `position(frame
  // time, s)`, in the truth, its projections and the rendered images; its
  // velocity (motion blur) is the difference of the last two positions.
  using PositionAt = std::function<Eigen::Vector3d(double t)>;
  void SetExternalUav(std::size_t index, PositionAt position);

 private:
  FrameTruth Advance();

  std::unique_ptr<Scenario> scenario_;  // stable address for World/renderers
  std::uint64_t seed_;
  std::unique_ptr<World> world_;
  std::vector<std::unique_ptr<CameraRenderer>> renderers_;  // built on first Render
  FrameIndex frame_ = 0;
  struct External {
    std::size_t index = 0;
    PositionAt position;
    bool moved = false;  // last_* hold a previous frame's
    double last_t = 0;
    Eigen::Vector3d last_position = Eigen::Vector3d::Zero();
  };
  External external_;
};

// The 2D candidates a detector would report for one frame (truth from the
// same seed's World): visible UAVs (or lamps) with pixel noise and misses,
// birds where they are seen, the scenario's false targets and uniform
// clutter inside each image circle. Rows of one (frame, camera) are in
// random order.
std::vector<Observation2d> ObservationsForFrame(const Scenario& scenario, const FrameTruth& truth,
                                                Rng* rng);
// All frames of the scenario (NumFrames()); truth per frame if asked.
std::vector<Observation2d> GenerateObservations(const Scenario& scenario, std::uint64_t seed,
                                                std::vector<FrameTruth>* truth = nullptr);

}  // namespace skywatch::sim
