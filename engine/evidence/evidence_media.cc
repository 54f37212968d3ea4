#include "engine/evidence/evidence_media.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "engine/core/atomic_file.h"

namespace skywatch::evidence {

std::string EncodeJpeg(const cv::Mat& image, int quality) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw std::runtime_error("evidence: JPEG encoding failed");
  return std::string(bytes.begin(), bytes.end());
}

cv::Mat DrawBox(const cv::Mat& image, const cv::Rect2d& box) {
  cv::Mat out;
  if (image.channels() == 1) {
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  } else {
    out = image.clone();
  }
  const int thickness =
      std::max(2, static_cast<int>(std::lround(std::max(out.cols, out.rows) / 400.0)));
  cv::rectangle(out,
                cv::Rect(cvRound(box.x), cvRound(box.y), cvRound(box.width), cvRound(box.height)),
                cv::Scalar(0, 0, 255), thickness);
  return out;
}

cv::Rect CropRect(const cv::Rect2d& box, cv::Size image, double margin, int min_side) {
  const double cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  const double w = std::max(box.width * (1 + 2 * margin), static_cast<double>(min_side));
  const double h = std::max(box.height * (1 + 2 * margin), static_cast<double>(min_side));
  const cv::Rect wanted(cvRound(cx - w / 2), cvRound(cy - h / 2), cvRound(w), cvRound(h));
  return wanted & cv::Rect(0, 0, image.width, image.height);
}

double FitScale(cv::Size size, int max_side) {
  const int longer = std::max(size.width, size.height);
  return longer > max_side ? static_cast<double>(max_side) / longer : 1.0;
}

std::string EncodeWebmClip(const std::vector<cv::Mat>& frames, double fps,
                           const std::string& temp_dir) {
  if (frames.empty()) throw std::runtime_error("evidence: a clip needs frames");
  static std::atomic<int> counter{0};
  const std::filesystem::path dir =
      temp_dir.empty() ? std::filesystem::temp_directory_path() : std::filesystem::path(temp_dir);
  const std::filesystem::path path = dir / ("skywatch-clip-" + std::to_string(::getpid()) + "-" +
                                            std::to_string(++counter) + ".webm");
  std::string bytes;
  try {
    cv::VideoWriter writer;
    if (!writer.open(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('V', 'P', '8', '0'),
                     fps, frames.front().size(), true))
      throw std::runtime_error("evidence: cannot open a WebM/VP8 writer at " + path.string());
    for (const cv::Mat& f : frames) writer.write(f);
    writer.release();
    bytes = ReadWholeFile(path.string());
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(path, ec);
    throw;
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return bytes;
}

}  // namespace skywatch::evidence
