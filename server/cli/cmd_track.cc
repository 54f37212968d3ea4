// skywatch track: association + 3D localisation (+ tracking) from 2D
// candidates (--observations) or from videos through the full pipeline
// (--video: detection per camera, then the same stages).
#include <cmath>
#include <iostream>
#include <map>
#include <opencv2/core/utils/logger.hpp>
#include <sstream>
#include <stdexcept>

#include "engine/capture/file_sources.h"
#include "engine/core/error.h"
#include "engine/detection/detector.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "engine/localization/frame_candidates.h"
#include "engine/localization/localizer.h"
#include "engine/pipeline/camera_detect_stage.h"
#include "engine/pipeline/surveillance_pipeline.h"
#include "engine/tracking/frame_fusion.h"
#include "engine/tracking/tracker.h"
#include "server/cli/commands.h"

namespace skywatch::cli {
namespace {

struct TrackOptions {
  std::string rig, observations, out, points_out, detections_out;
  std::vector<std::string> videos, modalities;
  double pixel_sigma_px = 0.5;
  std::string airspace;  // "xmin,ymin,zmin,xmax,ymax,zmax"
  double ground_z = -std::numeric_limits<double>::infinity();
  double max_range_m = std::numeric_limits<double>::infinity();
  double miss_probability = 0.1;
  DetectorOptions detector;      // video mode; the flags set its fields (docs/detection.md)
  std::string classifier_model;  // video mode: "" = the committed model
  bool no_classify = false;
};

LocalizerOptions MakeLocalizerOptions(const TrackOptions& o) {
  LocalizerOptions options;
  options.pixel_sigma_px = o.pixel_sigma_px;
  options.ground_z = o.ground_z;
  options.max_range_m = o.max_range_m;
  options.miss_probability = o.miss_probability;
  if (!o.airspace.empty()) {
    const std::vector<double> v = ParseNumberList(o.airspace, "--airspace");
    if (v.size() != 6) throw InputError("--airspace: expected xmin,ymin,zmin,xmax,ymax,zmax");
    options.airspace_min = Eigen::Vector3d(v[0], v[1], v[2]);
    options.airspace_max = Eigen::Vector3d(v[3], v[4], v[5]);
  }
  try {
    options.Check();
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("track options: ") + e.what());
  }
  return options;
}

Rig ReadCalibratedRig(const std::string& path) {
  Rig rig = ReadRig(path);
  for (const RigCamera& cam : rig.cameras) {
    if (!cam.world_from_cam)
      throw InputError(path + ": camera '" + cam.id +
                       "' has no pose (track needs a calibrated rig; run calibrate extrinsics)");
  }
  if (rig.cameras.empty()) throw InputError(path + ": the rig has no cameras");
  return rig;
}

PointRow ToPointRow(const LocalizedPoint& p) {
  PointRow row;
  row.frame = p.frame;
  row.t = NsToSeconds(p.time);
  row.x = p.position_in_world.x();
  row.y = p.position_in_world.y();
  row.z = p.position_in_world.z();
  row.n_views = p.NumViews();
  row.reproj_rms_px = p.reproj_rms_px;
  return row;
}

int RunObservations(const TrackOptions& o) {
  const Rig rig = ReadCalibratedRig(o.rig);
  const LocalizerOptions options = MakeLocalizerOptions(o);
  const std::vector<Observation2d> rows = ReadObservations(o.observations, &rig);
  const std::vector<FrameCandidates> frames = GroupByFrame(rows, rig, o.observations);

  // Association + localisation (aided by the tracks predicted to the set),
  // then tracking (points, then single-view bearings): one frame set at a
  // time, in time order. Confirmed (and briefly coasting) tracks only.
  FusionOptions fusion_options;
  fusion_options.localizer = options;
  FrameFusion fusion(rig, fusion_options);
  std::vector<PointRow> point_rows;
  std::vector<TrackRow> track_rows;
  for (const FrameCandidates& set : frames) {
    const std::vector<LocalizedPoint> points = fusion.Localize(set);
    for (const LocalizedPoint& p : points) point_rows.push_back(ToPointRow(p));
    try {
      for (const TrackState& s : fusion.Track(set, points)) track_rows.push_back(ToTrackRow(s));
    } catch (const std::invalid_argument& e) {
      throw InputError(o.observations + ": frame " + std::to_string(set.frame) + ": " + e.what());
    }
  }

  if (!o.points_out.empty()) WritePoints(o.points_out, point_rows);
  WriteTracks(o.out, track_rows);
  return kExitOk;
}

// The full pipeline on recorded videos (one per rig camera): every frame is
// processed (offline policies), frame sets by index in the file.
int RunVideos(const TrackOptions& o) {
  if (o.no_classify && !o.classifier_model.empty())
    throw InputError("--classifier-model and --no-classify exclude each other");
  if (o.no_classify && !o.modalities.empty())
    throw InputError("--modality and --no-classify exclude each other");
  const Rig rig = ReadCalibratedRig(o.rig);
  const auto videos = ParseIdPairs(o.videos, "--video");
  for (const auto& [id, file] : videos) {
    if (rig.IndexOf(id) < 0)
      throw InputError("--video " + id + "=" + file + ": camera '" + id + "' is not in " + o.rig);
  }
  std::set<std::string> ids;
  for (const RigCamera& cam : rig.cameras) ids.insert(cam.id);
  const ModalityChoices modalities = ParseModalities(o.modalities, ids, "--modality");
  // OpenCV/FFmpeg warnings would break the one-line error contract.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  std::vector<std::unique_ptr<FrameSource>> sources;
  std::vector<std::string> files;
  for (const RigCamera& cam : rig.cameras) {
    const auto it = videos.find(cam.id);
    if (it == videos.end()) throw InputError("--video: no video for camera '" + cam.id + "'");
    files.push_back(it->second);
    VideoFileOptions v;
    v.path = it->second;
    auto source = std::make_unique<VideoFileSource>(v);
    source->Open();  // bad files are input errors here, not camera faults later
    source->Close();
    sources.push_back(std::move(source));
  }
  SurveillanceOptions options;
  options.localizer = MakeLocalizerOptions(o);
  // The per-camera detect stage (detector, then classifier: the class
  // columns of --detections-out).
  options.detector = o.detector;
  if (!o.no_classify) options.classifier = LoadClassifierModel(o.classifier_model);
  options.modalities = modalities;  // over the rig's cameras' own
  // Frames of the wrong size would give pixels of another camera model.
  options.before_detect = [&rig](int c, const Frame& f) {
    const RigCamera& cam = rig.cameras[static_cast<std::size_t>(c)];
    if (f.image.cols != cam.camera.width() || f.image.rows != cam.camera.height())
      throw InputError("camera '" + cam.id + "': video frames are " + std::to_string(f.image.cols) +
                       "x" + std::to_string(f.image.rows) + ", the rig says " +
                       std::to_string(cam.camera.width()) + "x" +
                       std::to_string(cam.camera.height()));
  };
  std::vector<TrackRow> track_rows;
  std::vector<PointRow> point_rows;
  std::vector<Observation2d> detection_rows;
  SurveillancePipeline pipeline(rig, std::move(sources), options, [&](SurveillanceResult& r) {
    for (const TrackState& s : r.tracks) track_rows.push_back(ToTrackRow(s));
    for (const LocalizedPoint& p : r.points) point_rows.push_back(ToPointRow(p));
    detection_rows.insert(detection_rows.end(), r.detections.begin(), r.detections.end());
  });
  pipeline.Start();
  pipeline.Wait();
  if (const std::string error = pipeline.FirstStageError(); !error.empty())
    throw InputError("track: " + error);
  const PipelineStats stats = pipeline.Stats();
  for (std::size_t c = 0; c < files.size(); ++c) {
    if (stats.cameras[c].frames == 0) throw InputError(files[c] + ": no decodable frame");
  }
  std::cout << stats.frame_sets << " frame sets (" << stats.partial_sets << " partial), "
            << detection_rows.size() << " detections, " << point_rows.size() << " points, "
            << track_rows.size() << " track rows\n";
  if (!o.detections_out.empty()) WriteObservations(o.detections_out, detection_rows);
  if (!o.points_out.empty()) WritePoints(o.points_out, point_rows);
  WriteTracks(o.out, track_rows);
  return kExitOk;
}

}  // namespace

void AddTrackCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "track", "Association + 3D localisation + tracking (from observations or videos)");
  auto o = std::make_shared<TrackOptions>();
  cmd->add_option("--rig", o->rig, "Calibrated rig (rig.json)")->required();
  cmd->add_option("--observations", o->observations, "2D candidates (observations.csv)");
  cmd->add_option("--video", o->videos, "ID=FILE, one per camera (full pipeline with detection)");
  cmd->add_option("--out", o->out, "tracks.csv to write")->required();
  cmd->add_option("--points-out", o->points_out, "points.csv to write (per-frame 3D points)");
  cmd->add_option("--detections-out", o->detections_out, "detections.csv to write (video mode)");
  cmd->add_flag("--adaptive-radius", o->detector.vibe.adaptive_radius,
                "Video mode: per-pixel background radius, for small faint targets on a calm sky "
                "(more false candidates on cluttered skies; docs/detection.md)");
  cmd->add_flag(
      "--point-targets", o->detector.point_targets.enabled,
      "Video mode: Put back one- and two-pixel targets the median filter removes when they "
      "stand out from their noise (far small drones; docs/detection.md \"Point targets\")");
  cmd->add_option("--classifier-model", o->classifier_model,
                  "Video mode: per-camera classifier model (default: the committed model; "
                  "docs/classification.md)");
  cmd->add_flag("--no-classify", o->no_classify,
                "Video mode: detector only (no class columns in --detections-out)");
  cmd->add_option("--modality", o->modalities,
                  "Video mode: MODALITY or ID=MODALITY: auto (a colour frame is visible, a grey "
                  "one thermal), visible, thermal or mono-visible (a mono visible-light camera); "
                  "the classifier's weights and the model's detector settings for it; default: "
                  "the rig camera's \"modality\", else auto (docs/classification.md)");
  cmd->add_option("--pixel-sigma", o->pixel_sigma_px,
                  "Prior and least standard deviation of a candidate's position, pixels; each "
                  "camera's is then estimated online from the reprojection residuals, never below "
                  "this (default 0.5)");
  cmd->add_option(
      "--airspace", o->airspace,
      "Airspace box xmin,ymin,zmin,xmax,ymax,zmax in world metres (default: unbounded)");
  cmd->add_option("--ground-z", o->ground_z,
                  "World z of the ground (z up); points below are rejected (default: none)");
  cmd->add_option("--max-range", o->max_range_m,
                  "Largest distance of a point from its nearest camera, metres (default: none)");
  cmd->add_option("--miss-probability", o->miss_probability,
                  "Prior probability that a camera misses a visible target; each camera's "
                  "rate is then estimated online from the tracks (default 0.1)");
  cmd->callback([run, o] {
    *run = [o] {
      if (!o->observations.empty() && !o->videos.empty())
        throw InputError("track: give either --observations or --video, not both");
      if (!o->videos.empty()) return RunVideos(*o);
      if (!o->modalities.empty()) throw InputError("--modality: only with --video");
      if (o->observations.empty())
        throw InputError("track: --observations (or --video) is required");
      return RunObservations(*o);
    };
  });
}

}  // namespace skywatch::cli
