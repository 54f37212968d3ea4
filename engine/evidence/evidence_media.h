#pragma once
// The media of one camera's evidence, as pure functions of buffered frames:
// JPEG snapshots with the target boxed, crops, and clips as WebM (VP8), which
// Debian's OpenCV 4.6 writes through FFmpeg/libvpx and both OpenCV and
// Chromium decode (docs/evidence.md "Formats": MJPEG in AVI does not play in
// a browser's <video>).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace skywatch::evidence {

// JPEG bytes; std::runtime_error when OpenCV cannot encode.
std::string EncodeJpeg(const cv::Mat& image, int quality);

// An 8-bit BGR copy of `image` (mono or BGR) with `box` drawn.
cv::Mat DrawBox(const cv::Mat& image, const cv::Rect2d& box);

// The box grown by `margin` x its size on each side, at least min_side
// square, clipped to the image. Empty when the box is outside it.
cv::Rect CropRect(const cv::Rect2d& box, cv::Size image, double margin, int min_side);

// Scale factor so the longer side is at most max_side (<= 1).
double FitScale(cv::Size size, int max_side);

// A WebM/VP8 clip of same-size 8-bit BGR frames at `fps`, written through a
// temporary file in `temp_dir` ("" = the system's) and returned as bytes.
// std::runtime_error when the writer cannot open (no VP8 encoder).
std::string EncodeWebmClip(const std::vector<cv::Mat>& frames, double fps,
                           const std::string& temp_dir);

}  // namespace skywatch::evidence
