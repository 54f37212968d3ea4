#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <opencv2/core/utils/logger.hpp>

#include "engine/core/error.h"
#include "engine/detection/video_detection.h"
#include "engine/io/csv_io.h"
#include "server/cli/commands.h"

namespace skywatch::cli {

void AddDetectCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "detect", "Detection only: background model, morphology, region merging, candidates");
  struct Opts {
    std::vector<std::string> videos, masks;
    std::string out;
    bool adaptive_radius = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--video", o->videos, "ID=FILE, one per camera")->required();
  cmd->add_option("--mask", o->masks, "ID=FILE, 8-bit mask (0 = ignore)");
  cmd->add_option("--out", o->out, "detections.csv to write")->required();
  cmd->add_flag("--adaptive-radius", o->adaptive_radius,
                "Per-pixel background radius, for small faint targets on a calm sky (more false "
                "candidates on cluttered skies; docs/detection.md)");
  cmd->callback([run, o] {
    *run = [o] {
      const auto videos = ParseIdPairs(o->videos, "--video");
      const auto masks = ParseIdPairs(o->masks, "--mask");
      for (const auto& [id, file] : masks) {
        if (!videos.count(id)) {
          throw InputError("--mask " + id + "=" + file + ": no --video for camera '" + id + "'");
        }
      }
      // OpenCV/FFmpeg warnings would break the one-line error contract.
      // FFmpeg's own log ("moov atom not found" on a corrupt file) does not go
      // through OpenCV's logger: OpenCV reads OPENCV_FFMPEG_LOGLEVEL when it
      // opens a file, -8 is AV_LOG_QUIET (a value the user set is kept).
      cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
      setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
      DetectorOptions detector_options;
      detector_options.vibe.adaptive_radius = o->adaptive_radius;
      std::vector<Observation2d> rows;
      for (const auto& [id, file] : videos) {
        const auto mask_it = masks.find(id);
        const cv::Mat mask = mask_it == masks.end() ? cv::Mat() : ReadMask(mask_it->second);
        VideoDetectionStats stats;
        auto camera_rows = DetectVideo(file, id, mask, detector_options, &stats);
        std::cout << id << ": " << stats.frames_decoded << " frames, " << stats.frames_skipped
                  << " skipped (decode errors), " << camera_rows.size() << " candidates, "
                  << stats.detector.reinitializations << " model re-initialisations\n";
        rows.insert(rows.end(), camera_rows.begin(), camera_rows.end());
      }
      std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
        return a.frame != b.frame ? a.frame < b.frame : a.camera < b.camera;
      });
      WriteObservations(o->out, rows);
      return kExitOk;
    };
  });
}

}  // namespace skywatch::cli
