#include "engine/capture/file_sources.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/core/error.h"

namespace skywatch {
namespace {

cv::Mat MaybeGrey(const cv::Mat& image, bool grey) {
  if (!grey || image.channels() == 1) return image;
  cv::Mat out;
  cv::cvtColor(image, out, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return out;
}

TimeNs FrameTime(TimeNs start, std::int64_t index, double fps) {
  return start + static_cast<TimeNs>(std::llround(static_cast<double>(index) * 1e9 / fps));
}

}  // namespace

void VideoFileOptions::Check() const {
  if (path.empty()) throw std::invalid_argument("VideoFileOptions.path is empty");
  if (!(fps >= 0)) throw std::invalid_argument("VideoFileOptions.fps must be >= 0");
  if (max_consecutive_failures < 1)
    throw std::invalid_argument("VideoFileOptions.max_consecutive_failures must be >= 1");
}

VideoFileSource::VideoFileSource(VideoFileOptions options) : options_(std::move(options)) {
  options_.Check();
}

void VideoFileSource::Open() {
  if (!std::filesystem::is_regular_file(options_.path)) {
    throw InputError(options_.path + ": no such video file");
  }
  if (!capture_.open(options_.path) || !capture_.isOpened()) {
    throw InputError(options_.path + ": cannot open the video (unknown format or codec)");
  }
  const double file_fps = capture_.get(cv::CAP_PROP_FPS);
  fps_ =
      options_.fps > 0 ? options_.fps : (file_fps > 0 && std::isfinite(file_fps) ? file_fps : 25);
  frame_count_ = static_cast<std::int64_t>(std::max(0.0, capture_.get(cv::CAP_PROP_FRAME_COUNT)));
  // A re-open resumes: decode forward to where the last one stopped (exact,
  // unlike seeking in a compressed stream).
  if (next_index_ > 0) {
    int failures = 0;
    for (std::int64_t grabbed = 0; failures < options_.max_consecutive_failures;) {
      if (!capture_.grab()) {
        ++failures;
        continue;
      }
      failures = 0;
      std::int64_t index = grabbed++;
      const double pos_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
      if (pos_ms > 0 && std::isfinite(pos_ms)) {
        index = std::max<std::int64_t>(index, std::llround(pos_ms * fps_ / 1000.0));
      }
      if (index >= next_index_ - 1) break;
    }
  }
  pacer_ = Pacer(options_.realtime ? fps_ : 0);
  SetOpen(true);
}

GrabResult VideoFileSource::Grab(std::chrono::milliseconds timeout) {
  if (!capture_.isOpened()) return GrabResult::End();
  if (!pacer_.Wait(timeout)) return GrabResult::Timeout();
  // FFmpeg's grab() returns false both at the end of the stream and for a
  // packet it cannot decode. Failures are retried: if a frame follows they
  // were undecodable frames (counted, their indices skipped); if nothing
  // follows the file has ended. The decoder's position, when it has one,
  // (presentation time) also reveals packets it dropped silently.
  int failures = 0;
  while (true) {
    if (!capture_.grab()) {
      const bool may_be_mid_stream = frame_count_ > 0 && next_index_ + failures < frame_count_;
      if (!may_be_mid_stream || ++failures >= options_.max_consecutive_failures) {
        return GrabResult::End();
      }
      continue;
    }
    // The frame's index from its presentation time (the container's own
    // identity of the frame), never behind the count of frames seen.
    std::int64_t index = next_index_ + failures;
    const double pos_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    if (pos_ms > 0 && std::isfinite(pos_ms)) {
      index = std::max<std::int64_t>(index, std::llround(pos_ms * fps_ / 1000.0));
    }
    for (std::int64_t lost = next_index_; lost < index; ++lost) {
      CountError("frame " + std::to_string(lost) + " could not be decoded");
    }
    next_index_ = index + 1;
    failures = 0;
    cv::Mat image;
    if (!capture_.retrieve(image) || image.empty()) {
      CountError("frame " + std::to_string(index) + " could not be decoded");
      continue;
    }
    Frame frame;
    frame.frame_id = index;
    frame.time = FrameTime(options_.start_time, index, fps_);
    frame.image = MaybeGrey(image, options_.grey);
    CountFrame();
    return GrabResult::Of(std::move(frame));
  }
}

void VideoFileSource::Close() {
  capture_.release();
  SetOpen(false);
}

void ImageFolderOptions::Check() const {
  if (folder.empty()) throw std::invalid_argument("ImageFolderOptions.folder is empty");
  if (!(fps > 0)) throw std::invalid_argument("ImageFolderOptions.fps must be > 0");
  if (extensions.empty()) throw std::invalid_argument("ImageFolderOptions.extensions is empty");
}

ImageFolderSource::ImageFolderSource(ImageFolderOptions options) : options_(std::move(options)) {
  options_.Check();
}

void ImageFolderSource::Open() {
  namespace fs = std::filesystem;
  if (!fs::is_directory(options_.folder)) {
    throw InputError(options_.folder + ": no such image folder");
  }
  files_.clear();
  for (const fs::directory_entry& entry : fs::directory_iterator(options_.folder)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (std::find(options_.extensions.begin(), options_.extensions.end(), ext) !=
        options_.extensions.end()) {
      files_.push_back(entry.path().string());
    }
  }
  if (files_.empty()) throw InputError(options_.folder + ": no image file in the folder");
  std::sort(files_.begin(), files_.end());
  pacer_ = Pacer(options_.realtime ? options_.fps : 0);
  SetOpen(true);
}

GrabResult ImageFolderSource::Grab(std::chrono::milliseconds timeout) {
  if (!pacer_.Wait(timeout)) return GrabResult::Timeout();
  while (next_ < files_.size()) {
    const size_t index = next_++;
    cv::Mat image =
        cv::imread(files_[index], options_.grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_UNCHANGED);
    if (image.empty()) {
      CountError(files_[index] + ": cannot read the image");
      continue;
    }
    Frame frame;
    frame.frame_id = static_cast<std::int64_t>(index);
    frame.time = FrameTime(options_.start_time, frame.frame_id, options_.fps);
    frame.image = std::move(image);
    CountFrame();
    return GrabResult::Of(std::move(frame));
  }
  return GrabResult::End();
}

void ImageFolderSource::Close() { SetOpen(false); }

}  // namespace skywatch
