#include "engine/capture/aravis_source.h"

#include <arv.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "engine/capture/aravis_buffer_lender.h"
#include "engine/capture/aravis_settings.h"
#include "engine/core/thread_sanitizer.h"

namespace skywatch {
namespace {

// Throws with Aravis's message if `error` is set (and frees it).
void ThrowIf(GError* error, const std::string& what) {
  if (error == nullptr) return;
  std::string message = what + ": " + error->message;
  g_error_free(error);
  throw std::runtime_error(message);
}

// Opening and closing cameras is serialised process-wide: concurrent device
// creation from several capture threads has given crossed-up GigE Vision
// streams (one camera receiving nothing, another an extra frame).
std::mutex& DeviceSetupMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

void AravisOptions::Check() const {
  if (device_id.empty() == gv_address.empty())
    throw std::invalid_argument("AravisOptions: set exactly one of device_id and gv_address");
  if (!gv_address.empty() && gv_interface_address.empty())
    throw std::invalid_argument("AravisOptions.gv_interface_address is needed with gv_address");
  const auto& formats = AravisPixelFormats();
  if (std::find(formats.begin(), formats.end(), pixel_format) == formats.end())
    throw std::invalid_argument("AravisOptions.pixel_format '" + pixel_format +
                                "' is not one that is converted");
  if (width < 0 || height < 0 || x_offset < 0 || y_offset < 0)
    throw std::invalid_argument("AravisOptions: region values must be >= 0");
  if (exposure_us && !(*exposure_us > 0))
    throw std::invalid_argument("AravisOptions.exposure_us must be > 0");
  if (frame_rate_hz && !(*frame_rate_hz > 0))
    throw std::invalid_argument("AravisOptions.frame_rate_hz must be > 0");
  if (buffer_count < 2) throw std::invalid_argument("AravisOptions.buffer_count must be >= 2");
  if (gain && !std::isfinite(*gain))
    throw std::invalid_argument("AravisOptions.gain is not finite");
  if (trigger_activation && trigger_activation->empty())
    throw std::invalid_argument("AravisOptions.trigger_activation is empty");
  if (trigger == TriggerMode::kHardware && hardware_trigger_source.empty())
    throw std::invalid_argument("AravisOptions.hardware_trigger_source is empty");
}

struct AravisSource::Impl {
  ArvCamera* camera = nullptr;
  ArvStream* stream = nullptr;
  // Lends the stream's buffers to frames; frames lent keep the stream alive
  // after Release() until they are released.
  std::unique_ptr<aravis::BufferLender> lender;
  int width = 0, height = 0;
  ArvPixelFormat pixel_format = 0;
  aravis::PixelLayout layout;
  std::mutex control_mutex;  // GenICam feature access (trigger vs. open/close)
  mutable std::mutex applied_mutex;
  AravisApplied applied;

  void Release() {
    if (camera != nullptr) {
      GError* error = nullptr;
      arv_camera_stop_acquisition(camera, &error);
      if (error != nullptr) g_error_free(error);
    }
    lender.reset();
    if (stream != nullptr) {
      arv_stream_set_emit_signals(stream, FALSE);
      g_object_unref(stream);
      stream = nullptr;
    }
    if (camera != nullptr) {
      g_object_unref(camera);
      camera = nullptr;
    }
  }
};

AravisSource::AravisSource(AravisOptions options)
    : options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  options_.Check();
}

AravisSource::~AravisSource() { Close(); }

std::string AravisSource::Describe() const {
  if (!options_.name.empty()) return options_.name;
  return "aravis:" + (options_.device_id.empty() ? options_.gv_address : options_.device_id);
}

void* AravisSource::native_camera() const { return impl_->camera; }
int AravisSource::width() const { return impl_->width; }
int AravisSource::height() const { return impl_->height; }
AravisApplied AravisSource::applied() const {
  std::lock_guard<std::mutex> lock(impl_->applied_mutex);
  return impl_->applied;
}

std::vector<AravisDeviceInfo> DiscoverAravisDevices(bool enable_fake_interface) {
  std::lock_guard<std::mutex> setup_lock(DeviceSetupMutex());
  if (enable_fake_interface) arv_enable_interface("Fake");
  arv_update_device_list();
  const auto text = [](const char* s) { return s != nullptr ? std::string(s) : std::string(); };
  std::vector<AravisDeviceInfo> devices;
  for (unsigned i = 0, n = arv_get_n_devices(); i < n; ++i) {
    devices.push_back({text(arv_get_device_id(i)), text(arv_get_device_vendor(i)),
                       text(arv_get_device_model(i)), text(arv_get_device_serial_nbr(i)),
                       text(arv_get_device_address(i)), text(arv_get_device_protocol(i))});
  }
  return devices;
}

void AravisSource::Open() {
  std::lock_guard<std::mutex> setup_lock(DeviceSetupMutex());
  std::lock_guard<std::mutex> lock(impl_->control_mutex);
  impl_->Release();
  GError* error = nullptr;
  if (options_.enable_fake_interface) arv_enable_interface("Fake");
  if (!options_.gv_address.empty()) {
    GInetAddress* interface_address =
        g_inet_address_new_from_string(options_.gv_interface_address.c_str());
    GInetAddress* device_address = g_inet_address_new_from_string(options_.gv_address.c_str());
    if (interface_address == nullptr || device_address == nullptr) {
      if (interface_address) g_object_unref(interface_address);
      if (device_address) g_object_unref(device_address);
      throw std::invalid_argument("AravisOptions: gv_address / gv_interface_address is not IPv4");
    }
    ArvDevice* device = arv_gv_device_new(interface_address, device_address, &error);
    g_object_unref(interface_address);
    g_object_unref(device_address);
    ThrowIf(error, Describe() + ": cannot open the GigE Vision device");
    impl_->camera = arv_camera_new_with_device(device, &error);
    g_object_unref(device);  // the camera holds its own reference
  } else {
    impl_->camera = arv_camera_new(options_.device_id.c_str(), &error);
  }
  try {
    ThrowIf(error, Describe() + ": cannot open the camera");
    if (impl_->camera == nullptr) throw std::runtime_error(Describe() + ": no such camera");
    ArvCamera* cam = impl_->camera;

    AravisApplied applied = aravis::ApplySettings(cam, options_, Describe());
    if (arv_camera_is_gv_device(cam) && options_.gv_packet_size > 0) {
      arv_camera_gv_set_packet_size(cam, options_.gv_packet_size, &error);
      ThrowIf(error, Describe() + ": packet size");
    }
    gint x, y;
    arv_camera_get_region(cam, &x, &y, &impl_->width, &impl_->height, &error);
    ThrowIf(error, Describe() + ": region");
    impl_->pixel_format = arv_camera_get_pixel_format(cam, &error);
    ThrowIf(error, Describe() + ": pixel format");
    impl_->layout = aravis::LayoutOf(impl_->pixel_format);
    if (impl_->layout.cv_type < 0) {
      throw std::runtime_error(Describe() + ": pixel format " + options_.pixel_format +
                               " is not supported");
    }
    const guint payload = arv_camera_get_payload(cam, &error);
    ThrowIf(error, Describe() + ": payload size");

    impl_->stream = arv_camera_create_stream(cam, nullptr, nullptr, &error);
    ThrowIf(error, Describe() + ": cannot create the stream");
    if (impl_->stream == nullptr) throw std::runtime_error(Describe() + ": no stream");
    for (int i = 0; i < options_.buffer_count; ++i) {
      arv_stream_push_buffer(impl_->stream, arv_buffer_new(payload, nullptr));
    }
    // Half the pool stays with the camera: a pipeline holding frames never
    // starves the stream.
    if (options_.lend_buffers) {
      impl_->lender =
          std::make_unique<aravis::BufferLender>(impl_->stream, options_.buffer_count / 2);
    }
    arv_camera_set_acquisition_mode(cam, ARV_ACQUISITION_MODE_CONTINUOUS, &error);
    ThrowIf(error, Describe() + ": acquisition mode");
    arv_camera_start_acquisition(cam, &error);
    ThrowIf(error, Describe() + ": cannot start the acquisition");
    std::lock_guard<std::mutex> applied_lock(impl_->applied_mutex);
    impl_->applied = std::move(applied);
  } catch (...) {
    impl_->Release();
    throw;
  }
  SetOpen(true);
  if (options_.on_open) options_.on_open(applied());
}

void AravisSource::SoftwareTrigger() {
  std::lock_guard<std::mutex> lock(impl_->control_mutex);
  if (impl_->camera == nullptr) throw std::runtime_error(Describe() + ": not open");
  GError* error = nullptr;
  arv_camera_software_trigger(impl_->camera, &error);
  ThrowIf(error, Describe() + ": software trigger");
}

GrabResult AravisSource::Grab(std::chrono::milliseconds timeout) {
  ArvStream* stream = impl_->stream;
  if (stream == nullptr) throw std::runtime_error(Describe() + ": not open");
  ArvBuffer* buffer = arv_stream_timeout_pop_buffer(
      stream,
      static_cast<guint64>(std::chrono::duration_cast<std::chrono::microseconds>(timeout).count()));
  if (buffer == nullptr) return GrabResult::Timeout();
  GrabResult result = GrabResult::Timeout();
  if (arv_buffer_get_status(buffer) != ARV_BUFFER_STATUS_SUCCESS) {
    CountError("buffer status " + std::to_string(static_cast<int>(arv_buffer_get_status(buffer))));
  } else {
    const aravis::PixelLayout& layout = impl_->layout;
    const int w = arv_buffer_get_image_width(buffer);
    const int h = arv_buffer_get_image_height(buffer);
    size_t size = 0;
    const void* data = arv_buffer_get_image_data(buffer, &size);
    // A custom fill pattern of the fake camera leaves the reported size 0
    // although the pixels are there: the payload is w * h * bytes per pixel.
    const size_t expected = static_cast<size_t>(w) * static_cast<size_t>(h) *
                            static_cast<size_t>(layout.bytes_per_pixel);
    if (data == nullptr || w <= 0 || h <= 0 || (size != 0 && size < expected)) {
      CountError("malformed buffer");
    } else {
      cv::Mat view(h, w, layout.cv_type, const_cast<void*>(data));
      Frame frame;
      frame.frame_id = static_cast<std::int64_t>(arv_buffer_get_frame_id(buffer));
      frame.time =
          static_cast<TimeNs>(options_.host_timestamps ? arv_buffer_get_system_timestamp(buffer)
                                                       : arv_buffer_get_timestamp(buffer));
      const bool as_is = layout.bayer_code < 0 && !layout.rgb &&
                         !(options_.to_8bit && layout.significant_bits > 8);
      if (as_is && impl_->lender != nullptr) {
        frame.image = impl_->lender->Lend(buffer, const_cast<void*>(data), h, w, layout.cv_type,
                                          view.step[0]);
        if (!frame.image.empty()) buffer = nullptr;  // the frame owns it now
      }
      if (frame.image.empty()) {
        // The pixels came from Aravis's stream thread through GAsyncQueue, a
        // hand-off TSan cannot see (engine/core/thread_sanitizer.h).
        const TsanIgnoredAccesses handed_over;
        if (layout.bayer_code >= 0) {
          cv::cvtColor(view, frame.image, layout.bayer_code);
        } else if (layout.rgb) {
          cv::cvtColor(view, frame.image, cv::COLOR_RGB2BGR);
        } else if (!as_is) {
          view.convertTo(frame.image, CV_8U, 1.0 / (1 << (layout.significant_bits - 8)));
        } else {
          frame.image = view.clone();  // the buffer goes back to the stream
        }
      }
      CountFrame();
      result = GrabResult::Of(std::move(frame));
    }
  }
  if (buffer != nullptr) arv_stream_push_buffer(stream, buffer);
  return result;
}

int AravisSource::lent_buffers() const {
  std::lock_guard<std::mutex> lock(impl_->control_mutex);
  return impl_->lender != nullptr ? impl_->lender->loans() : 0;
}

void AravisSource::Close() {
  std::lock_guard<std::mutex> setup_lock(DeviceSetupMutex());
  std::lock_guard<std::mutex> lock(impl_->control_mutex);
  impl_->Release();
  SetOpen(false);
}

}  // namespace skywatch
