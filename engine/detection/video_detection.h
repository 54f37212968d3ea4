#pragma once
// Reads a recorded video (anything OpenCV/FFmpeg reads) frame by frame, and
// runs a Detector over it returning the candidates as observation rows.
#include <functional>
#include <string>
#include <vector>

#include "engine/core/observation.h"
#include "engine/detection/detector.h"

namespace skywatch {

struct VideoDetectionStats {
  long frames_decoded = 0;
  long frames_skipped = 0;  // failed to decode mid-stream (counted, not fatal)
  DetectorStats detector;
};

// Reads an 8-bit single-channel mask image (0 = ignore); InputError naming
// the file when it cannot be read or is not 8-bit.
cv::Mat ReadMask(const std::string& path);

// Every decodable frame of `video_path`, in order, with its index and time
// t = index / fps (or the container's time stamp when fps is unknown).
// A frame that fails to decode mid-stream, or has another size than the
// first, is skipped (counted in frames_skipped). InputError (naming the
// file) when the video cannot be opened, yields no decodable frame, has
// zero-size frames, or a non-empty `mask` does not match the frame size.
// Fills frames_decoded and frames_skipped of `stats`.
using VideoFrameFunction = std::function<void(const cv::Mat& frame, FrameIndex index, double t)>;
void ForEachVideoFrame(const std::string& video_path, const cv::Mat& mask,
                       const VideoFrameFunction& on_frame, VideoDetectionStats* stats = nullptr);

// The Detector alone on every frame of `video_path` (ForEachVideoFrame):
// rows without a class. `skywatch detect` and `track --video` run the
// per-camera detect stage instead (detector + classifier,
// engine/pipeline/camera_detect_stage.h), which gives the same rows with
// classification off.
std::vector<Observation2d> DetectVideo(const std::string& video_path, const CameraId& camera,
                                       const cv::Mat& mask, const DetectorOptions& options,
                                       VideoDetectionStats* stats = nullptr);

}  // namespace skywatch
