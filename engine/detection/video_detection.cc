#include "engine/detection/video_detection.h"

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "engine/core/error.h"

namespace skywatch {
namespace {

// Consecutive grab failures tolerated before the end of a stream whose
// length is known (a damaged packet is skipped, a truncated file ends).
constexpr int kMaxConsecutiveFailures = 16;

void RequireReadable(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read " + what);
  char c;
  if (!in.get(c)) throw InputError(path + ": empty " + what + " file");
}

}  // namespace

cv::Mat ReadMask(const std::string& path) {
  RequireReadable(path, "mask");
  cv::Mat mask;
  try {
    mask = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    mask.release();
  }
  if (mask.empty()) throw InputError(path + ": not a readable image (mask)");
  if (mask.depth() != CV_8U) throw InputError(path + ": mask must be an 8-bit image");
  if (mask.channels() == 3) {
    cv::cvtColor(mask, mask, cv::COLOR_BGR2GRAY);
  } else if (mask.channels() == 4) {
    cv::cvtColor(mask, mask, cv::COLOR_BGRA2GRAY);
  } else if (mask.channels() != 1) {
    throw InputError(path + ": mask must be a grey (or colour) 8-bit image");
  }
  return mask;
}

void ForEachVideoFrame(const std::string& video_path, const cv::Mat& mask,
                       const VideoFrameFunction& on_frame, VideoDetectionStats* stats) {
  RequireReadable(video_path, "video");
  cv::VideoCapture capture;
  try {
    capture.open(video_path, cv::CAP_FFMPEG);
  } catch (const cv::Exception&) {
    capture.release();
  }
  if (!capture.isOpened()) throw InputError(video_path + ": not a readable video");
  const double fps = capture.get(cv::CAP_PROP_FPS);
  const double reported_frames = capture.get(cv::CAP_PROP_FRAME_COUNT);
  const long known_frames = std::isfinite(reported_frames) && reported_frames > 0
                                ? static_cast<long>(reported_frames)
                                : -1;
  VideoDetectionStats local;
  cv::Mat frame;
  cv::Size frame_size;
  int failures = 0;
  for (FrameIndex index = 0;; ++index) {
    bool ok = false;
    try {
      ok = capture.grab() && capture.retrieve(frame) && !frame.empty();
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) {
      ++failures;
      const bool more_expected = known_frames > 0 && index + 1 < known_frames;
      if (!more_expected || failures > kMaxConsecutiveFailures) break;
      ++local.frames_skipped;
      continue;
    }
    failures = 0;
    if (frame.cols <= 0 || frame.rows <= 0) throw InputError(video_path + ": zero-size frames");
    if (frame_size.area() == 0) {
      frame_size = frame.size();
      if (!mask.empty() && mask.size() != frame_size) {
        throw InputError(video_path + ": mask is " + std::to_string(mask.cols) + "x" +
                         std::to_string(mask.rows) + " but the frames are " +
                         std::to_string(frame.cols) + "x" + std::to_string(frame.rows));
      }
    } else if (frame.size() != frame_size) {
      ++local.frames_skipped;  // a damaged frame of another size
      continue;
    }
    ++local.frames_decoded;
    const double t =
        fps > 0 ? static_cast<double>(index) / fps : capture.get(cv::CAP_PROP_POS_MSEC) * 1e-3;
    on_frame(frame, index, t);
  }
  if (local.frames_decoded == 0) {
    throw InputError(video_path + ": no decodable frame (corrupt or empty video)");
  }
  if (stats) {
    stats->frames_decoded = local.frames_decoded;
    stats->frames_skipped = local.frames_skipped;
  }
}

std::vector<Observation2d> DetectVideo(const std::string& video_path, const CameraId& camera,
                                       const cv::Mat& mask, const DetectorOptions& options,
                                       VideoDetectionStats* stats) {
  Detector detector(options);
  if (!mask.empty()) detector.SetMask(mask);
  std::vector<Observation2d> rows;
  VideoDetectionStats local;
  ForEachVideoFrame(
      video_path, mask,
      [&](const cv::Mat& frame, FrameIndex index, double t) {
        for (const Candidate& c : detector.Process(frame))
          rows.push_back(ToObservation(c, index, t, camera));
      },
      &local);
  local.detector = detector.stats();
  if (stats) *stats = local;
  return rows;
}

}  // namespace skywatch
