#pragma once
// GenICam cameras (GigE Vision, USB3 Vision) through Aravis 0.8. Options
// come from the site config: device, pixel format, region, exposure, gain,
// frame rate, trigger mode. The frame id is the ArvBuffer's (GigE Vision
// block id: 16 bits, wraps, 0 unused -> SynchronizerOptions.frame_id_wrap =
// 65536, frame_id_skips_zero = true), the time the buffer's timestamp (the
// camera's clock; host_timestamps = true takes the host's reception time).
//
// Aravis is a C/GLib library: its types stay inside aravis_source.cc.
#include <memory>
#include <optional>
#include <string>

#include "engine/pipeline/frame_source.h"

namespace skywatch {

enum class TriggerMode {
  kFreeRun,   // the camera runs at its frame rate
  kSoftware,  // a frame per SoftwareTrigger() call (TriggerSource=Software)
  kHardware,  // a frame per edge on `hardware_trigger_source` (shared trigger line)
};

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

  std::string pixel_format = "Mono8";  // Mono8, Mono10/12/16 (as 16 bit), RGB8, BGR8, Bayer??8
  int width = 0, height = 0;           // region of interest; 0 = keep the camera's
  int x_offset = 0, y_offset = 0;
  std::optional<double> exposure_us;
  std::optional<double> gain;           // camera units (dB on most)
  std::optional<double> frame_rate_hz;  // free run only
  TriggerMode trigger = TriggerMode::kFreeRun;
  std::string hardware_trigger_source = "Line1";
  int buffer_count = 8;
  int gv_packet_size = 0;  // 0 = Aravis's automatic negotiation
  bool host_timestamps = false;
  std::string name;    // Describe(); default "aravis:<device>"
  void Check() const;  // throws std::invalid_argument naming the field
};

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

 private:
  struct Impl;
  AravisOptions options_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skywatch
