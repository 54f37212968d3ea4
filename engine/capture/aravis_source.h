#pragma once
// GenICam cameras (GigE Vision, USB3 Vision) through Aravis 0.8. Options
// come from the site config: device, pixel format, region, exposure, gain,
// frame rate, trigger mode. The frame id is the ArvBuffer's (GigE Vision
// block id: 16 bits, wraps, 0 unused -> SynchronizerOptions.frame_id_wrap =
// 65536, frame_id_skips_zero = true), the time the buffer's timestamp (the
// camera's clock; host_timestamps = true takes the host's reception time).
//
// Aravis is a C/GLib library: its types stay inside aravis_source.cc.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/capture/frame_source.h"
#include "engine/core/thread_sanitizer.h"

namespace skywatch {

enum class TriggerMode {
  kFreeRun,   // the camera runs at its frame rate
  kSoftware,  // a frame per SoftwareTrigger() call (TriggerSource=Software)
  kHardware,  // a frame per edge on `hardware_trigger_source` (shared trigger line)
};

struct AravisApplied;

struct AravisOptions {
  // Either a device id as Aravis lists it (arv-tool-0.8: "Fake_1" for the
  // in-process fake with the "Fake" interface enabled, "<vendor>-<serial>",
  // or a camera's IP address) ...
  std::string device_id;
  // ... or a GigE Vision camera opened directly at this IPv4 address from
  // the local interface address `gv_interface_address`, with no discovery
  // broadcast.
  std::string gv_address;
  std::string gv_interface_address;
  bool enable_fake_interface = false;  // arv_enable_interface("Fake") first (tests, demos)

  // One of AravisPixelFormats(): Mono8, Mono10/12/14/16 (16 bit, or 8 bit
  // with to_8bit), RGB8, BGR8, BayerRG8/GR8/GB8/BG8 (-> BGR).
  std::string pixel_format = "Mono8";
  bool to_8bit = false;       // Mono10..16: deliver CV_8U (the top 8 significant bits)
  int width = 0, height = 0;  // region of interest; 0 = keep the camera's
  int x_offset = 0, y_offset = 0;
  std::optional<double> exposure_us;
  std::optional<double> gain;           // the camera's Gain (dB by SFNC) or, without one, GainRaw
  std::optional<double> frame_rate_hz;  // free run only
  TriggerMode trigger = TriggerMode::kFreeRun;
  std::string hardware_trigger_source = "Line1";
  std::optional<std::string> trigger_activation;  // kHardware: RisingEdge, FallingEdge, ...
  int buffer_count = 8;
  // Frames with no copy (Mono8, Mono10-16 as 16 bit): the frame's pixels are
  // the Aravis buffer's, which goes back to the camera's stream when the
  // last cv::Mat sharing them is released; at most buffer_count / 2 are out
  // at once, later frames are copies (docs/pipeline.md "Sources"). Off in
  // ThreadSanitizer builds, which cannot see Aravis's buffer hand-off.
  bool lend_buffers = !kThreadSanitizerBuild;
  int gv_packet_size = 0;  // 0 = Aravis's automatic negotiation
  bool host_timestamps = false;
  std::string name;  // Describe(); default "aravis:<device>"
  // Called at the end of every successful Open() (on the opening thread)
  // with what the camera accepted: to log it.
  std::function<void(const AravisApplied&)> on_open;
  void Check() const;  // throws std::invalid_argument naming the field
};

// The pixel formats AravisSource converts (GenICam SFNC names).
const std::vector<std::string>& AravisPixelFormats();

// What the camera reports after Open() applied the options (read back with
// arv_camera_get_*: a camera clamps and rounds). A value is nullopt when the
// camera has no such feature.
struct AravisApplied {
  std::string pixel_format;
  int width = 0, height = 0;
  std::optional<double> exposure_us;
  std::optional<double> gain;
  std::string gain_feature;             // "Gain" or "GainRaw" (raw steps, not dB)
  std::optional<double> frame_rate_hz;  // free run only
  std::string trigger_mode;             // TriggerMode of FrameStart: "Off" / "On" ("" if none)
  std::string trigger_source;           // when triggered
  std::string trigger_activation;       // when triggered and the camera has the feature
  // Asked for but not applied as asked: out of the camera's range (clamped)
  // or a feature the camera does not have (left at the camera's setting).
  std::vector<std::string> warnings;
};
// One line: "Mono8 640x480, exposure 1234 us (asked 1234.6), gain 3 GainRaw,
// trigger software, ...; warnings: ...".
// A camera Aravis finds on the machine's interfaces (GigE Vision, USB3
// Vision; with `enable_fake_interface` also its in-process Fake camera).
// `id` is what AravisOptions::device_id (and a site config) names.
struct AravisDeviceInfo {
  std::string id, vendor, model, serial, address, protocol;
};
// Rescans the interfaces (GigE Vision discovery waits for answers: up to
// about a second), serialised with the cameras' open.
std::vector<AravisDeviceInfo> DiscoverAravisDevices(bool enable_fake_interface = false);

std::string FormatApplied(const AravisOptions& asked, const AravisApplied& applied);

class AravisSource : public FrameSource {
 public:
  explicit AravisSource(AravisOptions options);
  ~AravisSource() override;
  void Open() override;  // std::runtime_error with Aravis's message on failure
  GrabResult Grab(std::chrono::milliseconds timeout) override;
  void Close() override;
  std::string Describe() const override;

  // Software trigger mode: asks the camera for one frame. Thread-safe with
  // respect to Grab(); throws if the camera is not open.
  void SoftwareTrigger();
  // The underlying ArvCamera* while open (nullptr otherwise), for features
  // the options do not cover and for tests (e.g. the fake camera's fill
  // pattern). Do not unref it.
  void* native_camera() const;
  // The region actually configured (after Open()).
  int width() const;
  int height() const;
  // What the camera accepted at the last Open() (thread-safe).
  AravisApplied applied() const;
  // Buffers of the open stream lent to frames and not yet returned
  // (lend_buffers; thread-safe).
  int lent_buffers() const;

 private:
  struct Impl;
  AravisOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skywatch
