#include "engine/pipeline/simulated_cameras.h"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace skywatch {
namespace {

constexpr std::int64_t kForgetAfterFrames = 64;
// Rendered sets (a few MB each) go sooner: a camera more than a second behind
// gets its newest frame again (the trigger's catch-up is at most 1 s).
constexpr std::int64_t kForgetRenderedAfterFrames = 16;

TimeNs FrameTime(std::int64_t k, double frame_rate) {
  return SecondsToNs(static_cast<double>(k) / frame_rate);
}

// One simulated camera: frame k = make(k) (frame_id and time set here), k
// from 0 to frames - 1 (frames < 0: endless). With a trigger, k is its tick
// (paced, the same instant on every camera of the array); without, the
// frames come as fast as asked.
std::unique_ptr<FrameSource> SimulatedSource(std::string name,
                                             std::shared_ptr<SharedTrigger> trigger,
                                             std::int64_t frames, double frame_rate,
                                             std::function<cv::Mat(std::int64_t)> make) {
  auto last = std::make_shared<std::int64_t>(-1);
  CallbackSourceOptions options;
  options.name = std::move(name);
  auto grab = [=](std::chrono::milliseconds timeout) {
    const std::int64_t k = trigger ? trigger->Next(*last, timeout) : *last + 1;
    if (k < 0) return GrabResult::Timeout();
    if (frames >= 0 && k >= frames) return GrabResult::End();
    *last = k;
    Frame f;
    f.frame_id = k;
    f.time = FrameTime(k, frame_rate);
    f.image = make(k);
    return GrabResult::Of(std::move(f));
  };
  return std::make_unique<CallbackSource>(std::move(grab), options);
}

std::shared_ptr<SharedTrigger> TriggerFor(double rate_hz) {
  return rate_hz > 0 ? std::make_shared<SharedTrigger>(rate_hz) : nullptr;
}

}  // namespace

RenderedCameras::RenderedCameras(const sim::Scenario& scenario, std::uint64_t seed, int sets)
    : num_cameras_(static_cast<int>(scenario.rig.cameras.size())),
      frame_rate_(scenario.frame_rate) {
  if (sets < 1) throw std::invalid_argument("RenderedCameras: sets must be >= 1");
  sim::Simulator simulator(scenario, seed);
  auto images = std::make_shared<std::vector<std::vector<cv::Mat>>>(sets);
  for (auto& set : *images) simulator.Render(&set);
  images_ = std::move(images);
}

int RenderedCameras::SetForFrame(std::int64_t k) const {
  const std::int64_t n = num_sets();
  if (n == 1) return 0;
  const std::int64_t period = 2 * (n - 1);
  const std::int64_t phase = k % period;
  return static_cast<int>(phase < n ? phase : period - phase);
}

std::unique_ptr<FrameSource> RenderedCameras::Source(int camera, std::int64_t frames,
                                                     std::shared_ptr<SharedTrigger> trigger) const {
  if (camera < 0 || camera >= num_cameras_)
    throw std::invalid_argument("RenderedCameras: no camera " + std::to_string(camera));
  return SimulatedSource("rendered[" + std::to_string(camera) + "]", std::move(trigger), frames,
                         frame_rate_, [this, images = images_, camera](std::int64_t k) {
                           return (*images)[SetForFrame(k)][camera].clone();
                         });
}

std::vector<std::unique_ptr<FrameSource>> RenderedCameras::Sources(std::int64_t frames,
                                                                   double rate_hz) const {
  const auto trigger = TriggerFor(rate_hz);
  std::vector<std::unique_ptr<FrameSource>> sources;
  for (int c = 0; c < num_cameras_; ++c) sources.push_back(Source(c, frames, trigger));
  return sources;
}

namespace {

// The index of the scenario's UAV `id`.
std::size_t UavIndex(const sim::Scenario& scenario, const std::string& id, const char* who) {
  for (std::size_t i = 0; i < scenario.uavs.size(); ++i)
    if (scenario.uavs[i].id == id) return i;
  throw std::invalid_argument(std::string(who) + ": the scenario has no UAV " + id);
}

sim::Simulator::PositionAt InSeconds(PositionAt position) {
  return [position = std::move(position)](double t) { return position(SecondsToNs(t)); };
}

}  // namespace

SimulatedObservations::SimulatedObservations(sim::Scenario scenario, std::uint64_t seed)
    : scenario_(std::move(scenario)),
      simulator_(scenario_, seed),
      rng_(seed, 7),
      sets_(static_cast<int>(scenario_.rig.cameras.size()), kForgetAfterFrames) {}

std::vector<std::unique_ptr<FrameSource>> SimulatedObservations::Sources(double rate_hz,
                                                                         std::int64_t frames) {
  const auto trigger = TriggerFor(rate_hz);
  std::vector<std::unique_ptr<FrameSource>> sources;
  for (const auto& camera : scenario_.rig.cameras) {
    // The candidates stand for the image.
    sources.push_back(
        SimulatedSource("simulated " + camera.id, trigger, frames, scenario_.frame_rate,
                        [](std::int64_t) { return cv::Mat(1, 1, CV_8UC1, cv::Scalar(0)); }));
  }
  return sources;
}

DetectorFactory SimulatedObservations::Detectors() {
  return [this](int camera) -> DetectFunction {
    return [this, camera](const Frame& f) { return Take(f.frame_id, camera); };
  };
}

void SimulatedObservations::SetExternalUav(const std::string& id, PositionAt position) {
  std::lock_guard<std::mutex> lock(mutex_);
  simulator_.SetExternalUav(UavIndex(scenario_, id, "SimulatedObservations"),
                            InSeconds(std::move(position)));
}

std::vector<Candidate> SimulatedObservations::Take(std::int64_t k, int camera) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::size_t num_cameras = scenario_.rig.cameras.size();
  while (simulator_.next_frame() <= k) {
    const sim::FrameTruth truth = simulator_.Skip();
    std::vector<std::vector<Candidate>> cameras(num_cameras);
    for (const Observation2d& o : sim::ObservationsForFrame(scenario_, truth, &rng_)) {
      const int c = scenario_.rig.IndexOf(o.camera);
      if (c < 0) continue;
      Candidate cand;
      cand.x = o.x;
      cand.y = o.y;
      cand.w = o.HasBox() ? o.w : 0;
      cand.h = o.HasBox() ? o.h : 0;
      cand.score = std::isfinite(o.score) ? o.score : 0;
      cameras[static_cast<std::size_t>(c)].push_back(cand);
    }
    sets_.Add(truth.frame, std::move(cameras));
  }
  return sets_.Take(k, camera).value_or(std::vector<Candidate>{});
}

SimulatedVideo::SimulatedVideo(sim::Scenario scenario, std::uint64_t seed)
    : scenario_(std::move(scenario)),
      simulator_(scenario_, seed),
      sets_(static_cast<int>(scenario_.rig.cameras.size()), kForgetRenderedAfterFrames),
      last_(scenario_.rig.cameras.size()) {}

std::vector<std::unique_ptr<FrameSource>> SimulatedVideo::Sources(double rate_hz,
                                                                  std::int64_t frames) {
  const auto trigger = TriggerFor(rate_hz);
  std::vector<std::unique_ptr<FrameSource>> sources;
  for (std::size_t c = 0; c < scenario_.rig.cameras.size(); ++c) {
    sources.push_back(SimulatedSource(
        "rendered " + scenario_.rig.cameras[c].id, trigger, frames, scenario_.frame_rate,
        [this, c](std::int64_t k) { return Take(k, static_cast<int>(c)); }));
  }
  return sources;
}

void SimulatedVideo::SetExternalUav(const std::string& id, PositionAt position) {
  std::lock_guard<std::mutex> lock(mutex_);
  simulator_.SetExternalUav(UavIndex(scenario_, id, "SimulatedVideo"),
                            InSeconds(std::move(position)));
}

std::int64_t SimulatedVideo::rendered() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return simulator_.next_frame();
}

cv::Mat SimulatedVideo::Take(std::int64_t k, int camera) {
  std::lock_guard<std::mutex> lock(mutex_);
  while (simulator_.next_frame() <= k) {
    std::vector<cv::Mat> images;
    const sim::FrameTruth truth = simulator_.Render(&images);
    sets_.Add(truth.frame, std::move(images));
  }
  cv::Mat& last = last_[static_cast<std::size_t>(camera)];
  if (std::optional<cv::Mat> image = sets_.Take(k, camera)) {
    last = *image;  // shared with the frame handed out, which nobody writes
    return *image;
  }
  // Set k is gone (this camera fell behind): its newest frame again, or at
  // the start the newest set's.
  if (last.empty()) last = sets_.Take(simulator_.next_frame() - 1, camera).value_or(cv::Mat());
  return last.clone();
}

}  // namespace skywatch
