#include "server/cli/commands.h"

namespace skywatch::cli {

void AddCalibrateCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "calibrate", "Camera calibration: intrinsics, lamp spots, extrinsic self-calibration");
  cmd->require_subcommand(1);

  struct Intr {
    std::string images, board, model = "kannala_brandt", out;
    double square = 0;
  };
  auto in = std::make_shared<Intr>();
  auto* intr = cmd->add_subcommand("intrinsics",
                                   "Chessboard intrinsic calibration with the double correction");
  intr->add_option("--images", in->images, "Folder of chessboard images")->required();
  intr->add_option("--board", in->board, "Inner corners, COLSxROWS (e.g. 9x6)")->required();
  intr->add_option("--square", in->square, "Square size in metres")->required();
  intr->add_option("--model", in->model, "Camera model")->capture_default_str();
  intr->add_option("--out", in->out, "cam.json to write")->required();
  intr->callback(
      [run] { *run = [] { return NotImplemented("calibrate intrinsics", "issue 7"); }; });

  struct Spots {
    std::vector<std::string> videos;
    std::string out;
  };
  auto sp = std::make_shared<Spots>();
  auto* spots = cmd->add_subcommand(
      "spots", "Extract the lamp's centre from NIR videos (multi-layer ellipse fit)");
  spots->add_option("--video", sp->videos, "ID=FILE, one per camera")->required();
  spots->add_option("--out", sp->out, "spots.csv to write")->required();
  spots->callback([run] { *run = [] { return NotImplemented("calibrate spots", "issue 7"); }; });

  struct Extr {
    std::string rig, observations, out;
    std::vector<std::string> baselines;
  };
  auto ex = std::make_shared<Extr>();
  auto* extr =
      cmd->add_subcommand("extrinsics", "Self-calibration of the array from the lamp's spots");
  extr->add_option("--rig", ex->rig, "Rig with intrinsics only")->required();
  extr->add_option("--observations", ex->observations, "spots.csv")->required();
  extr->add_option("--baseline", ex->baselines,
                   "A:B=D, measured distance between camera centres (m)")
      ->required();
  extr->add_option("--out", ex->out, "rig.json to write")->required();
  extr->callback(
      [run] { *run = [] { return NotImplemented("calibrate extrinsics", "issue 7"); }; });
}

}  // namespace skywatch::cli
