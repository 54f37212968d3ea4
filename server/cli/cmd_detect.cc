#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <opencv2/core/utils/logger.hpp>

#include "engine/core/error.h"
#include "engine/detection/video_detection.h"
#include "engine/io/csv_io.h"
#include "engine/io/rig_io.h"
#include "engine/pipeline/camera_detect_stage.h"
#include "server/cli/commands.h"

namespace skywatch::cli {

void AddDetectCommand(CLI::App& app, Action* run) {
  auto* cmd = app.add_subcommand(
      "detect",
      "Detection: background model, morphology, region merging, candidates, and the "
      "per-camera class of each candidate's tracklet (drone, bird, aircraft, unknown)");
  struct Opts {
    std::vector<std::string> videos, masks, modalities;
    std::string out, classifier_model, rig;
    bool no_classify = false;
    DetectorOptions detector;  // the flags set its fields
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--video", o->videos, "ID=FILE, one per camera")->required();
  cmd->add_option("--mask", o->masks, "ID=FILE, 8-bit mask (0 = ignore)");
  cmd->add_option("--out", o->out, "detections.csv to write")->required();
  cmd->add_flag("--adaptive-radius", o->detector.vibe.adaptive_radius,
                "Per-pixel background radius, for small faint targets on a calm sky (more false "
                "candidates on cluttered skies; docs/detection.md)");
  cmd->add_flag(
      "--point-targets", o->detector.point_targets.enabled,
      "Put back one- and two-pixel targets the median filter removes when they "
      "stand out from their noise (far small drones; docs/detection.md \"Point targets\")");
  cmd->add_option("--classifier-model", o->classifier_model,
                  "Per-camera classifier model (default: the committed model, "
                  "docs/classification.md)");
  cmd->add_flag("--no-classify", o->no_classify,
                "Detector only: no class,class_score,tracklet columns");
  cmd->add_option("--modality", o->modalities,
                  "MODALITY or ID=MODALITY: auto (a colour frame is visible, a grey one thermal), "
                  "visible, thermal or mono-visible (a mono visible-light camera); the "
                  "classifier's weights and the model's detector settings for it; default: the "
                  "--rig camera's \"modality\", else auto (docs/classification.md)");
  cmd->add_option("--rig", o->rig,
                  "rig.json whose cameras (the --video ids) say their \"modality\" (optional; "
                  "only the modality is read from it)");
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
      if (o->no_classify && !o->classifier_model.empty())
        throw InputError("--classifier-model and --no-classify exclude each other");
      std::set<std::string> ids;
      for (const auto& [id, file] : videos) ids.insert(id);
      const ModalityChoices given = ParseModalities(o->modalities, ids, "--modality");
      if (o->no_classify && !o->modalities.empty())
        throw InputError("--modality and --no-classify exclude each other");
      // Each camera's modality: --modality > the rig's > auto.
      ModalityChoices modalities;
      if (!o->rig.empty()) {
        const Rig rig = ReadRig(o->rig);
        for (const std::string& id : ids) {
          if (rig.IndexOf(id) < 0)
            throw InputError("--video " + id + "=" + videos.at(id) + ": camera '" + id +
                             "' is not in " + o->rig);
        }
        const std::vector<ModalityChoice> of_rig = CameraModalities(rig, given);
        for (std::size_t c = 0; c < rig.cameras.size(); ++c)
          modalities[rig.cameras[c].id] = of_rig[c];
      }
      for (const std::string& id : ids)
        modalities.emplace(id, ChooseModality(given, id, ModalityChoice::kAuto));
      CameraDetectStageOptions stage;
      stage.detector = o->detector;
      // The model first: a bad one fails before any video is decoded.
      if (!o->no_classify) stage.classifier = LoadClassifierModel(o->classifier_model);
      std::vector<Observation2d> rows;
      for (const auto& [id, file] : videos) {
        const auto mask_it = masks.find(id);
        stage.mask = mask_it == masks.end() ? cv::Mat() : ReadMask(mask_it->second);
        stage.classifier_options.modality = modalities.at(id);
        VideoDetectionStats stats;
        auto camera_rows = DetectVideo(file, id, stage, &stats);
        std::cout << id << ": " << stats.frames_decoded << " frames, " << stats.frames_skipped
                  << " skipped (decode errors), " << camera_rows.size() << " candidates, "
                  << stats.detector.reinitializations << " model re-initialisations";
        if (stage.classifier) {
          long drone = 0;
          for (const Observation2d& r : camera_rows)
            drone += r.target_class == TargetClass::kDrone ? 1 : 0;
          std::cout << ", " << drone << " called drone";
        }
        std::cout << "\n";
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
