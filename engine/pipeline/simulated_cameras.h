#pragma once
// The simulator as the pipeline's cameras (engine/sim), three ways:
//
// * RenderedCameras: frame sets rendered ahead of time and replayed forwards
//   and backwards (0, 1, ..., n-1, n-2, ..., 1, 0, 1, ...), so a long run
//   needs only n sets in memory and the motion stays continuous (targets
//   turn round at the ends). `skywatch bench` measures on these.
// * SimulatedObservations: no images; each camera's source delivers an empty
//   frame at the scenario's rate and its detection stage returns the
//   simulator's candidates for that frame (observation mode: pixel noise,
//   misses, clutter, birds). The demo site of `skywatch serve` runs on it at
//   a few percent of a core; everything after detection is the real code.
// * SimulatedVideo: each frame set rendered when the array's trigger reaches
//   it (a live, endless scenario), for the real detectors: the demo site's
//   default cameras.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "engine/capture/frame_source.h"
#include "engine/pipeline/frame_set_cache.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/sim/rng.h"
#include "engine/sim/scenario.h"
#include "engine/sim/simulator.h"

namespace skywatch {

class RenderedCameras {
 public:
  // Renders `sets` (>= 1) frame sets of `scenario`.
  RenderedCameras(const sim::Scenario& scenario, std::uint64_t seed, int sets);
  // Camera c's frames: `frames` frames (then kEnd), at the trigger's ticks
  // (null: as fast as asked); every frame is a fresh copy, as a camera's
  // buffer is.
  std::unique_ptr<FrameSource> Source(int camera, std::int64_t frames,
                                      std::shared_ptr<SharedTrigger> trigger) const;
  // Every camera, on one SharedTrigger at rate_hz (0 = as fast as asked).
  std::vector<std::unique_ptr<FrameSource>> Sources(std::int64_t frames, double rate_hz) const;
  int num_sets() const { return static_cast<int>(images_->size()); }
  // Bytes of the pixels of one rendered frame.
  std::size_t FrameBytes(int set, int camera) const {
    const cv::Mat& m = (*images_).at(set).at(camera);
    return m.total() * m.elemSize();
  }
  double frame_rate() const { return frame_rate_; }
  // Index of the rendered set replayed as frame k.
  int SetForFrame(std::int64_t k) const;

 private:
  std::shared_ptr<const std::vector<std::vector<cv::Mat>>> images_;  // [set][camera]
  int num_cameras_ = 0;
  double frame_rate_ = 0;
};

// The scenario's UAV `id` flies under outside control (e.g. the demo's
// cooperative drone, flown by a vehicle simulator in a closed loop): every
// frame not yet simulated takes its position from `position(frame time)`
// (sim::Simulator::SetExternalUav).
using PositionAt = std::function<Eigen::Vector3d(TimeNs)>;

class SimulatedObservations {
 public:
  SimulatedObservations(sim::Scenario scenario, std::uint64_t seed);
  // One source per rig camera on one SharedTrigger at rate_hz (0 = as fast
  // as asked), `frames` frames (< 0: endless). Frame k of every camera is
  // the simulator's frame k.
  std::vector<std::unique_ptr<FrameSource>> Sources(double rate_hz, std::int64_t frames = -1);
  // For SurveillanceOptions::detectors.
  DetectorFactory Detectors();
  // The candidates are drawn from the flown position as for any UAV.
  void SetExternalUav(const std::string& id, PositionAt position);
  const Rig& rig() const { return scenario_.rig; }

 private:
  // Camera c's candidates of frame k, simulated on first demand. Frames are
  // forgotten once every camera has taken them (or when far behind).
  std::vector<Candidate> Take(std::int64_t k, int camera);

  sim::Scenario scenario_;
  std::mutex mutex_;
  sim::Simulator simulator_;
  sim::Rng rng_;
  FrameSetCache<std::vector<Candidate>> sets_;
};

class SimulatedVideo {
 public:
  SimulatedVideo(sim::Scenario scenario, std::uint64_t seed);
  // One source per rig camera on one SharedTrigger at rate_hz (0 = as fast
  // as asked), `frames` frames (< 0: endless). Frame k of every camera is
  // the simulator's frame k, rendered (every set in order) by the first
  // camera that asks for it; every frame is the camera's own buffer.
  std::vector<std::unique_ptr<FrameSource>> Sources(double rate_hz, std::int64_t frames = -1);
  // The flown UAV is rendered where it flies.
  void SetExternalUav(const std::string& id, PositionAt position);
  const Rig& rig() const { return scenario_.rig; }
  // Frame sets rendered so far.
  std::int64_t rendered() const;

 private:
  cv::Mat Take(std::int64_t k, int camera);

  sim::Scenario scenario_;
  mutable std::mutex mutex_;
  sim::Simulator simulator_;
  FrameSetCache<cv::Mat> sets_;
  std::vector<cv::Mat> last_;  // per camera: handed out again for a set already gone
};

}  // namespace skywatch
