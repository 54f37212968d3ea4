#include "server/cli/commands.h"

namespace skywatch::cli {

void AddTrackCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "track", "Association + 3D localisation + tracking (from observations or videos)");
  struct Opts {
    std::string rig, observations, out, points_out, detections_out;
    std::vector<std::string> videos;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--rig", o->rig, "Calibrated rig (rig.json)")->required();
  cmd->add_option("--observations", o->observations, "2D candidates (observations.csv)");
  cmd->add_option("--video", o->videos, "ID=FILE, one per camera (full pipeline with detection)");
  cmd->add_option("--out", o->out, "tracks.csv to write")->required();
  cmd->add_option("--points-out", o->points_out, "points.csv to write (per-frame 3D points)");
  cmd->add_option("--detections-out", o->detections_out, "detections.csv to write (video mode)");
  cmd->callback([run] {
    *run = [] {
      return NotImplemented("track", "association/localisation is issue 5, tracking issue 6");
    };
  });
}

}  // namespace skywatch::cli
