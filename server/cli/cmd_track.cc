// skywatch track: association + 3D localisation (+ tracking) from 2D
// candidates (--observations) or, later, from videos (--video).
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "engine/core/error.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "engine/localization/localizer.h"
#include "engine/tracking/tracker.h"
#include "server/cli/commands.h"

namespace skywatch::cli {
namespace {

struct TrackOptions {
  std::string rig, observations, out, points_out, detections_out;
  std::vector<std::string> videos;
  double pixel_sigma_px = 0.5;
  std::string airspace;  // "xmin,ymin,zmin,xmax,ymax,zmax"
  double ground_z = -std::numeric_limits<double>::infinity();
  double max_range_m = std::numeric_limits<double>::infinity();
  double miss_probability = 0.1;
};

// One synchronised frame set of the observation file.
struct FrameSet {
  double t = 0.0;
  FrameCandidates candidates;
};

std::map<FrameIndex, FrameSet> GroupByFrame(const std::vector<Observation2d>& rows, const Rig& rig,
                                            const std::string& path) {
  std::map<FrameIndex, FrameSet> frames;
  for (const Observation2d& row : rows) {
    auto [it, inserted] = frames.try_emplace(row.frame);
    FrameSet& set = it->second;
    if (inserted) {
      set.t = row.t;
      set.candidates.frame = row.frame;
      set.candidates.time = SecondsToNs(row.t);
      set.candidates.pixels.assign(rig.cameras.size(), {});
    } else if (std::abs(set.t - row.t) > 1e-3) {
      std::ostringstream msg;
      msg << path << ": frame " << row.frame << " has rows with different t (" << set.t << " and "
          << row.t << ")";
      throw InputError(msg.str());
    }
    set.candidates.pixels[rig.IndexOf(row.camera)].emplace_back(row.x, row.y);
  }
  return frames;
}

LocalizerOptions MakeLocalizerOptions(const TrackOptions& o) {
  LocalizerOptions options;
  options.pixel_sigma_px = o.pixel_sigma_px;
  options.ground_z = o.ground_z;
  options.max_range_m = o.max_range_m;
  options.miss_probability = o.miss_probability;
  if (!o.airspace.empty()) {
    std::vector<double> v;
    std::stringstream ss(o.airspace);
    std::string item;
    while (std::getline(ss, item, ',')) {
      std::size_t used = 0;
      double value = 0;
      try {
        value = std::stod(item, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != item.size() || !std::isfinite(value))
        throw InputError("--airspace: '" + item + "' is not a finite number");
      v.push_back(value);
    }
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

// Tracking: the per-frame points, in time order, through the multi-target
// tracker; confirmed (and briefly coasting) tracks only.
std::vector<TrackRow> TrackPoints(
    const std::vector<std::pair<FrameCandidates, std::vector<LocalizedPoint>>>& points_per_frame,
    const std::string& observations_path) {
  std::vector<TrackRow> rows;
  Tracker tracker;
  for (const auto& [set, points] : points_per_frame) {
    try {
      for (const TrackState& s : tracker.Update(set.frame, set.time, points))
        rows.push_back(ToTrackRow(s));
    } catch (const std::invalid_argument& e) {
      throw InputError(observations_path + ": frame " + std::to_string(set.frame) + ": " +
                       e.what());
    }
  }
  return rows;
}

int RunObservations(const TrackOptions& o) {
  const Rig rig = ReadRig(o.rig);
  for (const RigCamera& cam : rig.cameras) {
    if (!cam.world_from_cam)
      throw InputError(o.rig + ": camera '" + cam.id +
                       "' has no pose (track needs a calibrated rig; run calibrate extrinsics)");
  }
  if (rig.cameras.empty()) throw InputError(o.rig + ": the rig has no cameras");
  const LocalizerOptions options = MakeLocalizerOptions(o);
  const std::vector<Observation2d> rows = ReadObservations(o.observations, &rig);
  const auto frames = GroupByFrame(rows, rig, o.observations);

  // Association + localisation: one call per frame set.
  const Localizer localizer(rig, options);
  std::vector<std::pair<FrameCandidates, std::vector<LocalizedPoint>>> points_per_frame;
  std::vector<PointRow> point_rows;
  for (const auto& [frame, set] : frames) {
    std::vector<LocalizedPoint> points = localizer.Localize(set.candidates);
    for (const LocalizedPoint& p : points) {
      PointRow row;
      row.frame = frame;
      row.t = set.t;
      row.x = p.position_in_world.x();
      row.y = p.position_in_world.y();
      row.z = p.position_in_world.z();
      row.n_views = p.NumViews();
      row.reproj_rms_px = p.reproj_rms_px;
      point_rows.push_back(row);
    }
    points_per_frame.emplace_back(set.candidates, std::move(points));
  }

  const std::vector<TrackRow> track_rows = TrackPoints(points_per_frame, o.observations);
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
  cmd->add_option("--pixel-sigma", o->pixel_sigma_px,
                  "Standard deviation of a candidate's position, pixels (default 0.5)");
  cmd->add_option(
      "--airspace", o->airspace,
      "Airspace box xmin,ymin,zmin,xmax,ymax,zmax in world metres (default: unbounded)");
  cmd->add_option("--ground-z", o->ground_z,
                  "World z of the ground (z up); points below are rejected (default: none)");
  cmd->add_option("--max-range", o->max_range_m,
                  "Largest distance of a point from its nearest camera, metres (default: none)");
  cmd->add_option("--miss-probability", o->miss_probability,
                  "Probability that a camera misses a visible target (default 0.1)");
  cmd->callback([run, o] {
    *run = [o] {
      if (!o->observations.empty() && !o->videos.empty())
        throw InputError("track: give either --observations or --video, not both");
      if (!o->videos.empty())
        return NotImplemented("track --video", "the detection pipeline is not wired yet");
      if (o->observations.empty())
        throw InputError("track: --observations (or --video) is required");
      return RunObservations(*o);
    };
  });
}

}  // namespace skywatch::cli
