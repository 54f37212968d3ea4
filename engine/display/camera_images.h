#pragma once
// Camera images for the operator console: a camera's frame downscaled so its
// longer side is at most `max_side` pixels and JPEG-encoded, at most
// `rate_hz` per camera (docs/server.md "Camera images and candidates"). The
// engine makes them, the server only hands the bytes on.
#include <chrono>
#include <mutex>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/camera/camera.h"
#include "engine/events/events.h"

namespace skywatch::display {

struct CameraImageOptions {
  double rate_hz = 2;     // per camera; 0 = no images
  int max_side = 320;     // pixels of the JPEG's longer side (never upscaled)
  int jpeg_quality = 70;  // 1..100
  void Check() const;     // std::invalid_argument naming the field
};

// `image` (8-bit mono or BGR, any size) as a CameraImage: scaled to fit
// max_side (INTER_AREA), JPEG at jpeg_quality. source_width/height are the
// camera's raw size (the pixels candidates are in): image.cols/rows unless
// given (a render made at reduced size says the full size here).
events::CameraImage EncodeCameraImage(const CameraId& camera, const cv::Mat& image, double t,
                                      std::int64_t frame, const CameraImageOptions& options,
                                      int source_width = 0, int source_height = 0);

// "Is the next one due?" per slot (a camera) at rate_hz on the steady clock;
// thread-safe (each camera's detection thread asks for its own slot).
class RateLimiter {
 public:
  RateLimiter(int num_slots, double rate_hz);
  // True at most rate_hz times per second for each slot (and never for
  // rate 0); a true answer starts the slot's next period.
  bool Due(int slot);

 private:
  std::mutex mutex_;
  std::chrono::steady_clock::duration period_;
  std::vector<std::optional<std::chrono::steady_clock::time_point>> last_;
};

// The same lens seen at `scale` x the resolution: focal lengths and the
// principal point scaled (pixel centres at integers), distortion unchanged
// (every model distorts normalised coordinates), size rounded. A render with
// the scaled camera is the full-size image downscaled, at a fraction of the
// cost.
Camera ScaledCamera(const Camera& camera, double scale);

}  // namespace skywatch::display
