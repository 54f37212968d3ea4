#pragma once
// Internal to AravisSource (includes <arv.h>): the pixel formats it converts
// and how the camera settings of AravisOptions reach a GenICam camera.
#include <arv.h>

#include <string>

#include "engine/capture/aravis_source.h"

namespace skywatch::aravis {

struct PixelLayout {
  int cv_type = -1;
  int bytes_per_pixel = 0;
  int significant_bits = 8;  // Mono10 -> 10 (for to_8bit)
  int bayer_code = -1;       // cvtColor code to BGR, -1 if none
  bool rgb = false;          // RGB8 -> swap to BGR
};
// cv_type < 0 if the format is not one of AravisPixelFormats().
PixelLayout LayoutOf(ArvPixelFormat format);

// Applies pixel format, region, exposure, gain, trigger and frame rate to
// `camera` in that order, then reads every one back. Throws
// std::runtime_error ("<what>: ...") when the camera refuses a setting it
// has the feature for (a pixel format or trigger source it does not offer);
// a value out of the camera's range is clamped, and a feature the camera
// lacks is left alone: both are AravisApplied::warnings.
AravisApplied ApplySettings(ArvCamera* camera, const AravisOptions& options,
                            const std::string& what);

}  // namespace skywatch::aravis
