#include "engine/pipeline/surveillance_pipeline.h"

#include <stdexcept>
#include <utility>

#include "engine/core/clock.h"
#include "engine/core/log_line.h"
#include "engine/localization/frame_candidates.h"
#include "engine/pipeline/health_events.h"

namespace skywatch {
namespace {

// "detect[2]" -> "detect[cam3]".
std::string NameByCamera(const std::string& name, const std::vector<CameraId>& ids) {
  const auto open = name.find('[');
  const auto close = name.find(']');
  if (open == std::string::npos || close == std::string::npos || close <= open + 1) return name;
  try {
    const std::size_t c = std::stoul(name.substr(open + 1, close - open - 1));
    if (c < ids.size()) return name.substr(0, open + 1) + ids[c] + name.substr(close);
  } catch (const std::exception&) {
  }
  return name;
}

StageStats TimedStage(const std::string& name, const TimingRecorder& timing) {
  StageStats s;
  s.name = name;
  s.timing = timing.Summary();
  return s;
}

}  // namespace

events::TrackUpdate ToTrackUpdate(FrameIndex frame, TimeNs time,
                                  const std::vector<TrackState>& tracks) {
  events::TrackUpdate update;
  update.t = NsToSeconds(time);
  update.frame = frame;
  for (const TrackState& s : tracks) {
    events::TrackState e;
    e.id = s.id;
    e.t = update.t;
    for (int i = 0; i < 3; ++i) {
      e.position[i] = s.position[i];
      e.velocity[i] = s.velocity[i];
      for (int j = 0; j < 3; ++j) e.covariance[3 * i + j] = s.position_covariance(i, j);
    }
    e.state = TrackStatusName(s.status);
    e.target_class = s.target_class;
    e.class_score = s.class_score;
    e.merged_with = s.merged_with;
    update.tracks.push_back(std::move(e));
  }
  return update;
}

CameraDetections ToObservations(FrameIndex frame, TimeNs time, const CameraId& camera_id,
                                const std::vector<Candidate>& candidates) {
  CameraDetections rows;
  rows.reserve(candidates.size());
  for (const Candidate& c : candidates)
    rows.push_back(ToObservation(c, frame, NsToSeconds(time), camera_id));
  return rows;
}

SurveillancePipeline::SurveillancePipeline(const Rig& rig,
                                           std::vector<std::unique_ptr<FrameSource>> sources,
                                           SurveillanceOptions options, Sink sink)
    : SurveillancePipeline(std::make_shared<const Rig>(rig), std::move(sources), std::move(options),
                           std::move(sink)) {}

SurveillancePipeline::SurveillancePipeline(std::shared_ptr<const Rig> rig,
                                           std::vector<std::unique_ptr<FrameSource>> sources,
                                           SurveillanceOptions options, Sink sink)
    : rig_(std::move(rig)),
      fusion_(rig_, FusionOptions{options.localizer, options.tracker, true,
                                  options.track_class}),  // null: it throws
      before_detect_(options.before_detect),
      before_fuse_(options.before_fuse) {
  if (sources.size() != rig_->cameras.size())
    throw std::invalid_argument("SurveillancePipeline: " + std::to_string(sources.size()) +
                                " sources for " + std::to_string(rig_->cameras.size()) +
                                " cameras");
  if (!sink) throw std::invalid_argument("SurveillancePipeline: no sink");
  for (const RigCamera& cam : rig_->cameras) camera_ids_.push_back(cam.id);
  const std::vector<ModalityChoice> modalities = CameraModalities(*rig_, options.modalities);
  for (int c = 0; c < static_cast<int>(rig_->cameras.size()); ++c) {
    if (options.detectors) {
      detect_.push_back(options.detectors(c));
      if (!detect_.back())
        throw std::invalid_argument("SurveillancePipeline: no detector for camera " +
                                    camera_ids_[c]);
      continue;
    }
    if (options.observations) {
      observe_.push_back(options.observations(c));
      if (!observe_.back())
        throw std::invalid_argument("SurveillancePipeline: no observations for camera " +
                                    camera_ids_[c]);
      continue;
    }
    CameraDetectStageOptions stage;
    stage.detector = options.detector;
    if (c < static_cast<int>(options.masks.size())) stage.mask = options.masks[c];
    stage.classifier = options.classifier;
    stage.classifier_options = options.classifier_options;
    stage.classifier_options.modality = modalities[static_cast<std::size_t>(c)];
    stage.background_start = options.background_start;
    stages_.push_back(std::make_unique<CameraDetectStage>(camera_ids_[c], stage));
  }

  PipelineStages<CameraDetections, SurveillanceResult> stages;
  stages.detect = [this](const Frame& f) {
    try {
      if (before_detect_) before_detect_(f.camera, f);
      // frame/t are the set's, filled in by Fuse().
      if (!stages_.empty()) return stages_[f.camera]->Process(f.image, 0, 0.0);
      if (!observe_.empty()) {
        CameraDetections rows = observe_[f.camera](f);
        for (Observation2d& row : rows) row.camera = camera_ids_[f.camera];
        return rows;
      }
      return ToObservations(0, 0, camera_ids_[f.camera], detect_[f.camera](f));
    } catch (const std::exception& e) {
      NoteError("detect[" + camera_ids_[f.camera] + "]", e);
      throw;
    }
  };
  stages.fuse = [this](const DetectedSet<CameraDetections>& set) {
    try {
      return Fuse(set);
    } catch (const std::exception& e) {
      NoteError("fusion", e);
      throw;
    }
  };
  stages.sink = [sink = std::move(sink)](const DetectedSet<CameraDetections>&,
                                         SurveillanceResult& result) { sink(result); };
  pipeline_ = std::make_unique<Pipeline<CameraDetections, SurveillanceResult>>(
      std::move(sources), options.pipeline, std::move(stages));
}

SurveillancePipeline::~SurveillancePipeline() { Stop(); }

void SurveillancePipeline::SetCameraStateCallback(CameraStateCallback callback) {
  pipeline_->SetCameraStateCallback(std::move(callback));
}
void SurveillancePipeline::Start() { pipeline_->Start(); }
void SurveillancePipeline::Stop() { pipeline_->Stop(); }
void SurveillancePipeline::Wait() { pipeline_->Wait(); }

SurveillanceResult SurveillancePipeline::Fuse(const DetectedSet<CameraDetections>& set) {
  if (before_fuse_) before_fuse_(set.frames);
  SurveillanceResult result;
  result.frame = set.frames.index;
  result.time = set.frames.time;
  result.cameras = set.frames.cameras;
  for (const auto& camera : set.detections) {
    if (!camera) continue;
    for (Observation2d row : *camera) {
      row.frame = result.frame;
      row.t = NsToSeconds(result.time);
      result.detections.push_back(std::move(row));
    }
  }
  RestartIfTimeWentBack(result.frame, result.time);
  const TimeNs t0 = SteadyNowNs();
  // Track-aided association (the confirmed tracks predicted to this set),
  // then points and single-view bearings to the tracker.
  const FrameCandidates candidates =
      MakeFrameCandidates(result.frame, result.time, *rig_, result.detections, "detections");
  result.points = fusion_.Localize(candidates);
  const TimeNs t1 = SteadyNowNs();
  result.tracks = fusion_.Track(candidates, result.points);
  const TimeNs t2 = SteadyNowNs();
  localize_timing_.Record(t1 - t0, t1);
  track_timing_.Record(t2 - t1, t2);
  result.update = ToTrackUpdate(result.frame, result.time, result.tracks);
  return result;
}

// A live stream's clock can go back: a camera that rebooted restarts its
// timestamps, a host clock is stepped (host timestamps). The tracks' states
// are on the old time line and the tracker refuses time going back, so every
// later set would fail until the clock caught up (an hour's step: an hour
// without tracks). Instead the tracks end and tracking restarts at once on
// the new time line; ids go on (no id is reused).
void SurveillancePipeline::RestartIfTimeWentBack(FrameIndex frame, TimeNs time) {
  if (last_set_time_ && time < *last_set_time_) {
    fusion_.Restart();
    const std::int64_t steps = ++time_steps_;
    const TimeNs now = SteadyNowNs();
    if (steps == 1 || now - last_step_log_ >= SecondsToNs(10.0)) {
      last_step_log_ = now;
      LogLine("skywatch: frame set ", frame, " is ", NsToSeconds(*last_set_time_ - time),
              " s before the previous one (a clock stepped back?): tracks restarted (", steps,
              " time step", steps == 1 ? "" : "s", " so far)");
    }
  }
  last_set_time_ = time;
}

void SurveillancePipeline::NoteError(const std::string& stage, const std::exception& e) {
  std::lock_guard<std::mutex> lock(error_mutex_);
  if (first_error_.empty()) first_error_ = stage + ": " + e.what();
}

std::string SurveillancePipeline::FirstStageError() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return first_error_;
}

PipelineStats SurveillancePipeline::Stats() const {
  PipelineStats stats = pipeline_->Stats();
  std::vector<StageStats> stages;
  for (StageStats& s : stats.stages) {
    s.name = NameByCamera(s.name, camera_ids_);
    const bool fusion = s.name == "fusion";
    stages.push_back(std::move(s));
    if (fusion) {
      stages.push_back(TimedStage("localize", localize_timing_));
      stages.push_back(TimedStage("track", track_timing_));
    }
  }
  stats.stages = std::move(stages);
  for (std::size_t c = 0; c < stats.cameras.size() && c < camera_ids_.size(); ++c)
    stats.cameras[c].name = camera_ids_[c];
  return stats;
}

events::HealthUpdate SurveillancePipeline::Health(double t) const {
  return ToHealthUpdate(Stats(), t, camera_ids_);
}

}  // namespace skywatch
