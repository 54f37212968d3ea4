#include "engine/capture/aravis_settings.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace skywatch {
namespace aravis {
namespace {

struct NamedFormat {
  const char* name;
  ArvPixelFormat format;
  PixelLayout layout;
};

// OpenCV names Bayer patterns by the second row's first two pixels.
const NamedFormat kFormats[] = {
    {"Mono8", ARV_PIXEL_FORMAT_MONO_8, {CV_8UC1, 1, 8, -1, false}},
    {"Mono10", ARV_PIXEL_FORMAT_MONO_10, {CV_16UC1, 2, 10, -1, false}},
    {"Mono12", ARV_PIXEL_FORMAT_MONO_12, {CV_16UC1, 2, 12, -1, false}},
    {"Mono14", ARV_PIXEL_FORMAT_MONO_14, {CV_16UC1, 2, 14, -1, false}},
    {"Mono16", ARV_PIXEL_FORMAT_MONO_16, {CV_16UC1, 2, 16, -1, false}},
    {"RGB8", ARV_PIXEL_FORMAT_RGB_8_PACKED, {CV_8UC3, 3, 8, -1, true}},
    {"BGR8", ARV_PIXEL_FORMAT_BGR_8_PACKED, {CV_8UC3, 3, 8, -1, false}},
    {"BayerRG8", ARV_PIXEL_FORMAT_BAYER_RG_8, {CV_8UC1, 1, 8, cv::COLOR_BayerBG2BGR, false}},
    {"BayerGR8", ARV_PIXEL_FORMAT_BAYER_GR_8, {CV_8UC1, 1, 8, cv::COLOR_BayerGB2BGR, false}},
    {"BayerGB8", ARV_PIXEL_FORMAT_BAYER_GB_8, {CV_8UC1, 1, 8, cv::COLOR_BayerGR2BGR, false}},
    {"BayerBG8", ARV_PIXEL_FORMAT_BAYER_BG_8, {CV_8UC1, 1, 8, cv::COLOR_BayerRG2BGR, false}},
};

std::string Num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

void ThrowIf(GError* error, const std::string& what) {
  if (error == nullptr) return;
  std::string message = what + ": " + error->message;
  g_error_free(error);
  throw std::runtime_error(message);
}

// Errors of optional queries are not failures: the feature is absent.
template <typename T, typename F>
std::optional<T> Query(F&& query) {
  GError* error = nullptr;
  T value = query(&error);
  if (error != nullptr) {
    g_error_free(error);
    return std::nullopt;
  }
  return value;
}

bool Available(ArvCamera* camera, const char* feature) {
  return Query<gboolean>(
             [&](GError** e) { return arv_camera_is_feature_available(camera, feature, e); })
      .value_or(FALSE);
}

std::string GetString(ArvCamera* camera, const char* feature) {
  if (!Available(camera, feature)) return "";
  const char* value = Query<const char*>([&](GError** e) {
                        return arv_camera_get_string(camera, feature, e);
                      }).value_or(nullptr);
  return value != nullptr ? value : "";
}

// The entries of an enumeration the camera offers, joined for a message;
// `found` tells whether `wanted` is among them. An enumeration the camera
// cannot list counts as offering everything (the set then decides).
std::string Offered(ArvCamera* camera, const char* feature, const std::string& wanted,
                    bool* found) {
  guint n = 0;
  GError* error = nullptr;
  const char** entries =
      arv_camera_dup_available_enumerations_as_strings(camera, feature, &n, &error);
  *found = error != nullptr || entries == nullptr;
  if (error != nullptr) g_error_free(error);
  std::string list;
  for (guint i = 0; entries != nullptr && i < n; ++i) {
    if (wanted == entries[i]) *found = true;
    list += (i > 0 ? ", " : "") + std::string(entries[i]);
  }
  g_free(entries);
  return list;
}

void RequireOffered(ArvCamera* camera, const char* feature, const std::string& wanted,
                    const std::string& what) {
  bool found = false;
  const std::string list = Offered(camera, feature, wanted, &found);
  if (!found) {
    throw std::runtime_error(what + ": " + feature + " " + wanted +
                             " is not offered by the camera (it offers " + list + ")");
  }
}

// A float setting (exposure, gain, frame rate) through Aravis's generic
// accessors, which know the vendors' feature names.
struct FloatFeature {
  const char* name;
  const char* unit;
  gboolean (*available)(ArvCamera*, GError**);
  void (*bounds)(ArvCamera*, double*, double*, GError**);
  void (*set)(ArvCamera*, double, GError**);
  double (*get)(ArvCamera*, GError**);
};

const FloatFeature kExposure = {"exposure",
                                " us",
                                arv_camera_is_exposure_time_available,
                                arv_camera_get_exposure_time_bounds,
                                arv_camera_set_exposure_time,
                                arv_camera_get_exposure_time};
const FloatFeature kGain = {"gain",
                            "",
                            arv_camera_is_gain_available,
                            arv_camera_get_gain_bounds,
                            arv_camera_set_gain,
                            arv_camera_get_gain};
const FloatFeature kFrameRate = {"frame rate",
                                 " Hz",
                                 arv_camera_is_frame_rate_available,
                                 arv_camera_get_frame_rate_bounds,
                                 arv_camera_set_frame_rate,
                                 arv_camera_get_frame_rate};

// Sets `asked` (if any), clamped into the camera's bounds, and returns what
// the camera then reports (nullopt: no such feature).
std::optional<double> ApplyFloat(ArvCamera* camera, const FloatFeature& f,
                                 const std::optional<double>& asked, const std::string& what,
                                 std::vector<std::string>& warnings) {
  const bool available =
      Query<gboolean>([&](GError** e) { return f.available(camera, e); }).value_or(FALSE);
  if (!available) {
    if (asked) {
      warnings.push_back(std::string("the camera has no ") + f.name + " control: " + Num(*asked) +
                         f.unit + " not applied");
    }
    return std::nullopt;
  }
  if (asked) {
    double value = *asked;
    double lo = 0, hi = 0;
    GError* error = nullptr;
    f.bounds(camera, &lo, &hi, &error);
    if (error != nullptr) {
      g_error_free(error);
    } else if (lo <= hi && (value < lo || value > hi)) {
      value = std::clamp(value, lo, hi);
      warnings.push_back(std::string(f.name) + " " + Num(*asked) + f.unit +
                         " is outside the camera's range [" + Num(lo) + ", " + Num(hi) +
                         "]: set to " + Num(value) + f.unit);
    }
    f.set(camera, value, &error);
    ThrowIf(error, what + ": " + f.name + " " + Num(value) + f.unit);
  }
  return Query<double>([&](GError** e) { return f.get(camera, e); });
}

void ApplyPixelFormat(ArvCamera* camera, const std::string& format, const std::string& what) {
  guint n = 0;
  GError* error = nullptr;
  const char** offered = arv_camera_dup_available_pixel_formats_as_strings(camera, &n, &error);
  if (error == nullptr && offered != nullptr && n > 0) {
    std::string list;
    bool found = false;
    for (guint i = 0; i < n; ++i) {
      found = found || format == offered[i];
      list += (i > 0 ? ", " : "") + std::string(offered[i]);
    }
    g_free(offered);
    if (!found) {
      throw std::runtime_error(what + ": pixel format " + format +
                               " is not offered by the camera (it offers " + list + ")");
    }
  } else {
    if (error != nullptr) g_error_free(error);
    g_free(offered);
  }
  error = nullptr;
  arv_camera_set_pixel_format_from_string(camera, format.c_str(), &error);
  ThrowIf(error, what + ": pixel format " + format);
}

void ApplyTrigger(ArvCamera* camera, const AravisOptions& o, const std::string& what,
                  AravisApplied& applied) {
  GError* error = nullptr;
  if (o.trigger == TriggerMode::kFreeRun) {
    arv_camera_clear_triggers(camera, &error);
    ThrowIf(error, what + ": free-run mode");
  } else {
    const std::string source =
        o.trigger == TriggerMode::kSoftware ? "Software" : o.hardware_trigger_source;
    if (Available(camera, "TriggerSource")) RequireOffered(camera, "TriggerSource", source, what);
    arv_camera_set_trigger(camera, source.c_str(), &error);
    ThrowIf(error, what + ": trigger on " + source);
    if (o.trigger == TriggerMode::kHardware && o.trigger_activation) {
      if (!Available(camera, "TriggerActivation")) {
        applied.warnings.push_back("the camera has no TriggerActivation: " + *o.trigger_activation +
                                   " not applied");
      } else {
        RequireOffered(camera, "TriggerActivation", *o.trigger_activation, what);
        arv_camera_set_string(camera, "TriggerActivation", o.trigger_activation->c_str(), &error);
        ThrowIf(error, what + ": TriggerActivation " + *o.trigger_activation);
      }
    }
  }
  if (Available(camera, "TriggerSelector")) {
    arv_camera_set_string(camera, "TriggerSelector", "FrameStart", &error);
    if (error != nullptr) g_clear_error(&error);
  }
  applied.trigger_mode = GetString(camera, "TriggerMode");
  if (o.trigger != TriggerMode::kFreeRun) {
    const char* source = Query<const char*>([&](GError** e) {
                           return arv_camera_get_trigger_source(camera, e);
                         }).value_or(nullptr);
    applied.trigger_source = source != nullptr ? source : "";
    applied.trigger_activation = GetString(camera, "TriggerActivation");
  }
}

}  // namespace

PixelLayout LayoutOf(ArvPixelFormat format) {
  for (const NamedFormat& f : kFormats) {
    if (f.format == format) return f.layout;
  }
  return {};
}

AravisApplied ApplySettings(ArvCamera* camera, const AravisOptions& o, const std::string& what) {
  AravisApplied applied;
  GError* error = nullptr;
  ApplyPixelFormat(camera, o.pixel_format, what);
  if (o.width > 0 || o.height > 0) {
    gint x, y, w, h;
    arv_camera_get_region(camera, &x, &y, &w, &h, &error);
    ThrowIf(error, what + ": region");
    arv_camera_set_region(camera, o.x_offset, o.y_offset, o.width > 0 ? o.width : w,
                          o.height > 0 ? o.height : h, &error);
    ThrowIf(error, what + ": region");
  }
  applied.exposure_us = ApplyFloat(camera, kExposure, o.exposure_us, what, applied.warnings);
  applied.gain = ApplyFloat(camera, kGain, o.gain, what, applied.warnings);
  if (applied.gain) {
    applied.gain_feature = Available(camera, "Gain") ? "Gain" : "GainRaw";
    if (o.gain && applied.gain_feature != "Gain") {
      applied.warnings.push_back("the camera has no Gain in dB: gain set as " +
                                 applied.gain_feature + " (raw steps)");
    }
  }
  ApplyTrigger(camera, o, what, applied);
  // Setting a frame rate switches the trigger off on most cameras (Aravis
  // does it itself for some vendors): free run only.
  if (o.trigger == TriggerMode::kFreeRun) {
    applied.frame_rate_hz = ApplyFloat(camera, kFrameRate, o.frame_rate_hz, what, applied.warnings);
  }
  gint x, y;
  arv_camera_get_region(camera, &x, &y, &applied.width, &applied.height, &error);
  ThrowIf(error, what + ": region");
  const char* format = arv_camera_get_pixel_format_as_string(camera, &error);
  ThrowIf(error, what + ": pixel format");
  applied.pixel_format = format != nullptr ? format : "";
  return applied;
}

}  // namespace aravis

const std::vector<std::string>& AravisPixelFormats() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const auto& f : aravis::kFormats) out.emplace_back(f.name);
    return out;
  }();
  return names;
}

std::string FormatApplied(const AravisOptions& asked, const AravisApplied& a) {
  const auto with_asked = [](double value, const std::optional<double>& wanted, const char* unit) {
    std::string text = aravis::Num(value) + unit;
    if (wanted && std::abs(*wanted - value) > 1e-9 * std::max(1.0, std::abs(*wanted)))
      text += " (asked " + aravis::Num(*wanted) + ")";
    return text;
  };
  std::string line =
      a.pixel_format + " " + std::to_string(a.width) + "x" + std::to_string(a.height);
  if (a.exposure_us) line += ", exposure " + with_asked(*a.exposure_us, asked.exposure_us, " us");
  if (a.gain) line += ", " + a.gain_feature + " " + with_asked(*a.gain, asked.gain, "");
  if (asked.trigger == TriggerMode::kFreeRun) {
    line += ", free run";
    if (a.frame_rate_hz) line += " at " + with_asked(*a.frame_rate_hz, asked.frame_rate_hz, " Hz");
  } else {
    line += ", trigger " + a.trigger_source;
    if (!a.trigger_activation.empty()) line += " " + a.trigger_activation;
    line += " (TriggerMode " + (a.trigger_mode.empty() ? std::string("?") : a.trigger_mode) + ")";
  }
  for (std::size_t i = 0; i < a.warnings.size(); ++i)
    line += (i == 0 ? "; warning: " : "; ") + a.warnings[i];
  return line;
}

}  // namespace skywatch
