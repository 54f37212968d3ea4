#pragma once
// Runs a Detector over a recorded video (anything OpenCV/FFmpeg reads) and
// returns the candidates as observation rows. Used by `skywatch detect`.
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

// Detects on every frame of `video_path`; row t = frame / fps (or the
// container's time stamp when fps is unknown). InputError (naming the file)
// when the video cannot be opened, yields no decodable frame, has zero-size
// frames, or the mask does not match the frame size.
std::vector<Observation2d> DetectVideo(const std::string& video_path, const CameraId& camera,
                                       const cv::Mat& mask, const DetectorOptions& options,
                                       VideoDetectionStats* stats = nullptr);

}  // namespace skywatch
