#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <iostream>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <filesystem>

#include "engine/calibration/extrinsic_calibration.h"
#include "engine/calibration/intrinsic_calibration.h"
#include "engine/calibration/lamp_spots.h"
#include "engine/calibration/spot_extractor.h"
#include "engine/capture/file_sources.h"
#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/csv_io.h"
#include "engine/io/json_text.h"
#include "engine/io/rig_io.h"
#include "server/cli/commands.h"
#include "server/wizard/calibration_report.h"

namespace skywatch::cli {
namespace {

using nlohmann::json;

json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// "A:B=D" -> baseline; throws InputError naming the flag value.
MeasuredBaseline ParseBaseline(const std::string& v) {
  const auto colon = v.find(':');
  const auto eq = v.find('=');
  if (colon == std::string::npos || eq == std::string::npos || colon == 0 || eq < colon + 2 ||
      eq + 1 == v.size()) {
    throw InputError("--baseline " + v + ": expected A:B=DISTANCE (metres)");
  }
  MeasuredBaseline b;
  b.a = v.substr(0, colon);
  b.b = v.substr(colon + 1, eq - colon - 1);
  const std::string d = v.substr(eq + 1);
  std::size_t used = 0;
  try {
    b.distance_m = std::stod(d, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != d.size() || !std::isfinite(b.distance_m) || !(b.distance_m > 0))
    throw InputError("--baseline " + v + ": distance must be a positive number of metres");
  return b;
}

int RunExtrinsics(const std::string& rig_path, const std::string& obs_path,
                  const std::vector<std::string>& baseline_args, const std::string& out,
                  const std::string& report_path, const ExtrinsicOptions& options) {
  const Rig rig = ReadRig(rig_path);
  const std::vector<Observation2d> spots = ReadObservations(obs_path, &rig);
  std::vector<MeasuredBaseline> baselines;
  for (const auto& v : baseline_args) baselines.push_back(ParseBaseline(v));
  const ExtrinsicResult result = CalibrateExtrinsics(rig, spots, baselines, options);
  const json report = server::ExtrinsicReportJson(result);
  if (!result.metric_scale) {
    std::cerr << "skywatch calibrate extrinsics: warning: no baseline joins two calibrated "
                 "cameras, the rig's scale is arbitrary\n";
  }
  WriteRig(out, result.rig);
  if (!report_path.empty()) {
    WriteFileAtomically(report_path, [&](std::ostream& os) { os << DumpJson(report, 2) << "\n"; });
  }
  std::cout << DumpJson(report, 2) << "\n";
  return kExitOk;
}

int RunIntrinsics(const std::string& dir, const std::string& board_arg, double square,
                  const std::string& model, const std::string& out) {
  if (model != "kannala_brandt")
    throw InputError("--model " + model + ": only kannala_brandt is calibrated here");
  ChessboardSpec board;
  const auto x = board_arg.find_first_of("xX");
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    std::size_t a = 0, b = 0;
    board.cols = std::stoi(board_arg.substr(0, x), &a);
    board.rows = std::stoi(board_arg.substr(x + 1), &b);
    if (a != x || b != board_arg.size() - x - 1) throw std::invalid_argument("trailing");
  } catch (const std::exception&) {
    throw InputError("--board " + board_arg + ": expected COLSxROWS inner corners, e.g. 9x6");
  }
  if (board.cols < 2 || board.rows < 2)
    throw InputError("--board " + board_arg + ": needs at least 2x2 inner corners");
  if (!(square > 0) || !std::isfinite(square))
    throw InputError("--square: must be a positive size in metres");
  board.square_m = square;
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": not a folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
        ext == ".tiff" || ext == ".pgm")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir + ": no images (png, jpg, bmp, tif, pgm)");
  std::vector<BoardView> views;
  std::vector<ImageReport> failed;
  int width = 0, height = 0;
  for (const auto& f : files) {
    const cv::Mat img = cv::imread(f.string(), cv::IMREAD_GRAYSCALE);
    const std::string name = f.filename().string();
    if (img.empty()) {
      failed.push_back({name, false, "cannot be read", kNoValue});
      continue;
    }
    if (width == 0) {
      width = img.cols;
      height = img.rows;
    } else if (img.cols != width || img.rows != height) {
      failed.push_back({name, false, "image size differs from the first image", kNoValue});
      continue;
    }
    if (auto v = DetectChessboard(img, board, name))
      views.push_back(std::move(*v));
    else
      failed.push_back({name, false, "board not found", kNoValue});
  }
  if (views.size() < 3)
    throw InputError(dir + ": the board was found in " + std::to_string(views.size()) +
                     " images, at least 3 are needed");
  const IntrinsicResult r = CalibrateIntrinsics(views, failed, width, height, board);
  Rig rig;
  RigCamera rc;
  rc.id = "cam1";
  rc.camera = r.camera;
  rig.cameras.push_back(rc);
  WriteRig(out, rig);
  json images = json::array();
  for (const auto& im : r.images) {
    images.push_back({{"image", im.name},
                      {"used", im.used},
                      {"rms_px", Number(im.rms_px)},
                      {"failure", im.failure.empty() ? json(nullptr) : json(im.failure)}});
  }
  const auto& p = r.camera.params();
  const json report = {{"rms_px", Number(r.rms_px)},
                       {"first_stage_rms_px", Number(r.first_stage_rms_px)},
                       {"fx", p[0]},
                       {"fy", p[1]},
                       {"cx", p[2]},
                       {"cy", p[3]},
                       {"k", {p[4], p[5], p[6], p[7]}},
                       {"k2nd", p[8]},
                       {"images", images}};
  std::cout << DumpJson(report, 2) << "\n";
  return kExitOk;
}

int RunSpots(const std::vector<std::string>& video_args, const std::string& out) {
  std::vector<LampSpotSource> sources;
  for (const auto& [id, path] : ParseIdPairs(video_args, "--video")) {
    VideoFileOptions video;
    video.path = path;
    sources.push_back({id, std::make_unique<VideoFileSource>(video), 0});
  }
  const SpotExtractionResult result = ExtractLampSpots(sources);
  for (const CameraSpotProgress& c : result.cameras) {
    std::cerr << "skywatch calibrate spots: " << c.camera << ": lamp found in " << c.spots << " of "
              << c.frames << " frames\n";
  }
  WriteObservations(out, result.spots);
  return kExitOk;
}

}  // namespace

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
  intr->callback([run, in] {
    *run = [in] { return RunIntrinsics(in->images, in->board, in->square, in->model, in->out); };
  });

  struct Spots {
    std::vector<std::string> videos;
    std::string out;
  };
  auto sp = std::make_shared<Spots>();
  auto* spots = cmd->add_subcommand(
      "spots", "Extract the lamp's centre from NIR videos (multi-layer ellipse fit)");
  spots->add_option("--video", sp->videos, "ID=FILE, one per camera")->required();
  spots->add_option("--out", sp->out, "spots.csv to write")->required();
  spots->callback([run, sp] { *run = [sp] { return RunSpots(sp->videos, sp->out); }; });

  struct Extr {
    std::string rig, observations, out, report;
    std::vector<std::string> baselines;
    ExtrinsicOptions options;
    bool progress = false;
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
  extr->add_option("--report", ex->report, "Also write the JSON report (printed anyway) here");
  extr->add_option("--seed", ex->options.seed, "RANSAC seed")->capture_default_str();
  extr->add_option("--inlier-threshold-px", ex->options.inlier_threshold_px,
                   "Angular inlier gate, pixels")
      ->capture_default_str();
  extr->add_option("--min-common-spots", ex->options.min_common_frames,
                   "Fewest spots shared to link a camera")
      ->capture_default_str();
  extr->add_flag("--refine-intrinsics", ex->options.refine_intrinsics,
                 "Also refine each camera's intrinsics in bundle adjustment");
  extr->add_flag("--progress", ex->progress,
                 "Print progress lines (stage, fraction) on stderr while calibrating");
  extr->callback([run, ex] {
    *run = [ex] {
      try {
        ex->options.Check();
      } catch (const std::invalid_argument& e) {
        throw InputError(e.what());
      }
      if (ex->progress) {
        ex->options.progress = [](const std::string& stage, double fraction) {
          std::cerr << "skywatch calibrate extrinsics: progress " << stage << " "
                    << static_cast<int>(std::lround(100 * fraction)) << " %\n";
        };
      }
      return RunExtrinsics(ex->rig, ex->observations, ex->baselines, ex->out, ex->report,
                           ex->options);
    };
  });
}

}  // namespace skywatch::cli
