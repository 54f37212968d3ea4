#include "engine/display/camera_images.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace skywatch::display {

void CameraImageOptions::Check() const {
  if (!(rate_hz >= 0) || !std::isfinite(rate_hz))
    throw std::invalid_argument("camera images: rate_hz must be >= 0");
  if (max_side < 16 || max_side > 4096)
    throw std::invalid_argument("camera images: max_side must be in [16, 4096]");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    throw std::invalid_argument("camera images: jpeg_quality must be in [1, 100]");
}

events::CameraImage EncodeCameraImage(const CameraId& camera, const cv::Mat& image, double t,
                                      std::int64_t frame, const CameraImageOptions& options,
                                      int source_width, int source_height) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw std::invalid_argument("camera images: " + camera +
                                ": expected a non-empty 8-bit mono or BGR image");
  const int longer = std::max(image.cols, image.rows);
  cv::Mat small = image;
  if (longer > options.max_side) {
    const double s = static_cast<double>(options.max_side) / longer;
    cv::resize(image, small,
               cv::Size(std::max(1, static_cast<int>(std::lround(image.cols * s))),
                        std::max(1, static_cast<int>(std::lround(image.rows * s)))),
               0, 0, cv::INTER_AREA);
  }
  std::vector<unsigned char> bytes;
  cv::imencode(".jpg", small, bytes, {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality});
  events::CameraImage out;
  out.t = t;
  out.frame = frame;
  out.camera = camera;
  out.width = small.cols;
  out.height = small.rows;
  out.source_width = source_width > 0 ? source_width : image.cols;
  out.source_height = source_height > 0 ? source_height : image.rows;
  out.jpeg = std::make_shared<const std::string>(bytes.begin(), bytes.end());
  return out;
}

RateLimiter::RateLimiter(int num_slots, double rate_hz)
    : period_(rate_hz > 0 ? std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(1.0 / rate_hz))
                          : std::chrono::steady_clock::duration::max()),
      last_(static_cast<std::size_t>(std::max(0, num_slots))) {}

bool RateLimiter::Due(int slot) {
  if (period_ == std::chrono::steady_clock::duration::max()) return false;
  if (slot < 0 || slot >= static_cast<int>(last_.size())) return false;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mutex_);
  auto& last = last_[static_cast<std::size_t>(slot)];
  if (last && now - *last < period_) return false;
  last = now;
  return true;
}

Camera ScaledCamera(const Camera& camera, double scale) {
  if (!(scale > 0) || !std::isfinite(scale))
    throw std::invalid_argument("ScaledCamera: scale must be > 0");
  std::vector<double> p = camera.params();
  p[0] *= scale;
  p[1] *= scale;
  p[2] = (p[2] + 0.5) * scale - 0.5;
  p[3] = (p[3] + 0.5) * scale - 0.5;
  const int w = std::max(1, static_cast<int>(std::lround(camera.width() * scale)));
  const int h = std::max(1, static_cast<int>(std::lround(camera.height() * scale)));
  return Camera(camera.model(), w, h, std::move(p), camera.fov_deg());
}

}  // namespace skywatch::display
