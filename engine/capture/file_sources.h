#pragma once
// Recorded footage as frame sources: a video file (cv::VideoCapture) and a
// folder of image files. Both end with GrabStatus::kEnd. The frame id is the
// index of the frame in the file/folder, so frame sets of several recordings
// made together are formed by frame id; time = start_time + index / fps.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/videoio.hpp>

#include "engine/capture/frame_source.h"

namespace skywatch {

struct VideoFileOptions {
  std::string path;
  double fps = 0;         // 0: the file's own frame rate (25 when it has none)
  TimeNs start_time = 0;  // time of frame 0 on the rig clock
  bool realtime = false;  // pace Grab() at fps (a live replay) instead of as fast as possible
  bool grey = false;      // convert to single-channel grey
  // Consecutive undecodable frames after which the file counts as ended.
  int max_consecutive_failures = 25;
  void Check() const;
};

// Frames that fail to decode mid-stream are counted (Health().errors) and
// skipped: the ids of the frames that follow keep their index in the file,
// so a skipped frame shows up as a missing camera in its frame set.
class VideoFileSource : public FrameSource {
 public:
  explicit VideoFileSource(VideoFileOptions options);
  // InputError if the file cannot be opened. Opened again after a fault, it
  // resumes after the last frame it delivered (never replays the file).
  void Open() override;
  GrabResult Grab(std::chrono::milliseconds timeout) override;
  void Close() override;
  std::string Describe() const override { return "video:" + options_.path; }
  double fps() const { return fps_; }
  std::int64_t frame_count() const { return frame_count_; }  // as the container says; may be 0

 private:
  VideoFileOptions options_;
  cv::VideoCapture capture_;
  double fps_ = 25;
  std::int64_t frame_count_ = 0;
  std::int64_t next_index_ = 0;
  Pacer pacer_;
};

struct ImageFolderOptions {
  std::string folder;
  double fps = 25;
  TimeNs start_time = 0;
  bool realtime = false;
  bool grey = false;
  // Extensions (lower case, with the dot) that count as images.
  std::vector<std::string> extensions = {".png", ".jpg",  ".jpeg", ".bmp",
                                         ".tif", ".tiff", ".pgm",  ".ppm"};
  void Check() const;
};

// The images of a folder in lexicographic file-name order (zero-padded names
// sort as numbers). Frame id = position in that order; unreadable files are
// counted and skipped.
class ImageFolderSource : public FrameSource {
 public:
  explicit ImageFolderSource(ImageFolderOptions options);
  // InputError: missing folder or no image in it. Opened again, it resumes
  // after the last image it delivered.
  void Open() override;
  GrabResult Grab(std::chrono::milliseconds timeout) override;
  void Close() override;
  std::string Describe() const override { return "images:" + options_.folder; }
  const std::vector<std::string>& files() const { return files_; }

 private:
  ImageFolderOptions options_;
  std::vector<std::string> files_;
  size_t next_ = 0;
  Pacer pacer_;
};

}  // namespace skywatch
