// AravisSource against Aravis's in-process fake camera ("Fake" interface,
// device "Fake_1"): no sockets, real GenICam feature access and streaming.
#include "engine/capture/aravis_source.h"

#include <arv.h>
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "engine/capture/capture_testing.h"
#include "engine/capture/trigger_clock.h"

namespace skywatch {
namespace {

using capture_test::FakeAravisOptions;

std::vector<Frame> GrabFrames(AravisSource& source, int n) {
  std::vector<Frame> frames;
  for (int tries = 0; tries < 10 * n && static_cast<int>(frames.size()) < n; ++tries) {
    GrabResult r = source.Grab(std::chrono::milliseconds(500));
    if (r.status == GrabStatus::kFrame) frames.push_back(std::move(r.frame));
  }
  return frames;
}

// The fake's default pattern: pixel(x, y) = ((x + y + frame id) % 255) * scale.
int Ramp(int x, int y, std::int64_t frame_id, double scale) {
  const double v = static_cast<double>((x + y + frame_id) % 255) * scale;
  return static_cast<int>(std::min(255.0, v));
}

TEST(AravisSource, FakeCameraDeliversConfiguredFramesWithIdsAndTimes) {
  AravisSource source(FakeAravisOptions());
  source.Open();
  EXPECT_EQ(source.width(), 640);
  EXPECT_EQ(source.height(), 480);
  std::vector<Frame> frames = GrabFrames(source, 10);
  source.Close();
  ASSERT_EQ(frames.size(), 10u);
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    ASSERT_EQ(f.image.cols, 640);
    ASSERT_EQ(f.image.rows, 480);
    ASSERT_EQ(f.image.type(), CV_8UC1);
    // The pixels are those of this very frame id.
    for (const cv::Point p : {cv::Point(0, 0), cv::Point(13, 7), cv::Point(639, 479)}) {
      EXPECT_EQ(f.image.at<std::uint8_t>(p), Ramp(p.x, p.y, f.frame_id, 1.0)) << f.frame_id;
    }
    if (i > 0) {
      EXPECT_EQ(f.frame_id, frames[i - 1].frame_id + 1);  // no loss at 100 Hz x 300 kB
      EXPECT_GT(f.time, frames[i - 1].time);
    }
  }
  // Never faster than the configured 100 Hz (the fake's stream thread may run
  // late on a loaded machine, hence the loose upper bound).
  const double mean_period_ms =
      static_cast<double>(frames.back().time - frames.front().time) * 1e-6 / 9;
  EXPECT_GE(mean_period_ms, 9.0);
  EXPECT_LE(mean_period_ms, 60.0);
  EXPECT_GE(frames[0].frame_id, 65401);  // the fake's first id
  const SourceHealth h = source.Health();
  EXPECT_EQ(h.frames, 10);
  EXPECT_EQ(h.errors, 0);
  EXPECT_FALSE(h.open);
}

// Mono8 frames are the stream's buffers themselves (no copy), each back with
// the stream once the last Mat sharing it is released; at most half the pool
// is lent, later frames are copies, and nothing a frame holds is refilled by
// the camera while it is held.
TEST(AravisSource, FramesLendTheBuffersAndGiveThemBackWhenReleased) {
  if (kThreadSanitizerBuild) GTEST_SKIP() << "TSan build: frames are copies (lend_buffers off)";
  AravisOptions o = FakeAravisOptions();
  ASSERT_TRUE(o.lend_buffers);
  o.buffer_count = 8;
  AravisSource source(o);
  source.Open();
  std::vector<Frame> frames = GrabFrames(source, 3);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(source.lent_buffers(), 3);
  const cv::Mat shared = frames[0].image;  // a second Mat on the first buffer
  const std::int64_t shared_id = frames[0].frame_id;
  frames.clear();
  EXPECT_EQ(source.lent_buffers(), 1);
  EXPECT_EQ(shared.at<std::uint8_t>(5, 9), Ramp(9, 5, shared_id, 1.0));

  // 12 frames held at 100 Hz: 4 lent (half of 8), 8 copies, none lost; each
  // still shows its own id's pixels after the camera filled the later ones.
  frames = GrabFrames(source, 12);
  ASSERT_EQ(frames.size(), 12u);
  EXPECT_EQ(source.lent_buffers(), 4);
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    for (const cv::Point p : {cv::Point(0, 0), cv::Point(321, 17), cv::Point(639, 479)}) {
      EXPECT_EQ(f.image.at<std::uint8_t>(p), Ramp(p.x, p.y, f.frame_id, 1.0)) << i;
    }
    if (i > 0) {
      EXPECT_EQ(f.frame_id, frames[i - 1].frame_id + 1) << i;
    }
  }
  frames.clear();
  EXPECT_EQ(source.lent_buffers(), 1);  // `shared` still holds one
  std::vector<Frame> more = GrabFrames(source, 6);
  EXPECT_EQ(more.size(), 6u);  // the returned buffers stream again
  more.clear();
  source.Close();
  EXPECT_EQ(source.lent_buffers(), 0);  // closed: no stream, no count
}

// A lent frame outlives its source: the stream (and through it the device)
// stays alive until the frame is released; its pixels stay its own.
TEST(AravisSource, ALentFrameOutlivesItsSource) {
  if (kThreadSanitizerBuild) GTEST_SKIP() << "TSan build: frames are copies (lend_buffers off)";
  Frame kept;
  {
    AravisSource source(FakeAravisOptions());
    source.Open();
    std::vector<Frame> frames = GrabFrames(source, 2);
    ASSERT_EQ(frames.size(), 2u);
    ASSERT_EQ(source.lent_buffers(), 2);
    kept = frames[1];
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the fake keeps its rate
  EXPECT_EQ(kept.image.at<std::uint8_t>(479, 639), Ramp(639, 479, kept.frame_id, 1.0));
  EXPECT_EQ(kept.image.at<std::uint8_t>(0, 100), Ramp(100, 0, kept.frame_id, 1.0));
  kept.image.release();  // the buffer goes back to the closed stream, which is finalised
  AravisSource again(FakeAravisOptions());
  again.Open();
  EXPECT_EQ(GrabFrames(again, 2).size(), 2u);
}

TEST(AravisSource, GainOptionReachesTheCamera) {
  AravisOptions o = FakeAravisOptions();
  o.gain = 1;  // scale 2
  AravisSource source(o);
  source.Open();
  std::vector<Frame> frames = GrabFrames(source, 2);
  source.Close();
  ASSERT_EQ(frames.size(), 2u);
  for (const Frame& f : frames) {
    for (int x : {0, 50, 100, 200}) {
      EXPECT_EQ(f.image.at<std::uint8_t>(3, x), Ramp(x, 3, f.frame_id, 2.0));
    }
  }
}

// A custom fill pattern: Aravis may report a data size of 0 although the
// pixels are there; the source computes w * h * bytes per pixel.
void FillConstant(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat) {
  const int value = *static_cast<int*>(data);
  size_t size = 0;
  auto* pixels = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, &size)));
  const int w = arv_buffer_get_image_width(buffer);
  const int h = arv_buffer_get_image_height(buffer);
  for (int i = 0; i < w * h; ++i) pixels[i] = static_cast<std::uint8_t>(value + i % 3);
}

TEST(AravisSource, CustomFillPatternIsRead) {
  AravisSource source(FakeAravisOptions());
  source.Open();
  ArvCamera* camera = static_cast<ArvCamera*>(source.native_camera());
  ASSERT_NE(camera, nullptr);
  ArvFakeCamera* fake =
      arv_fake_device_get_fake_camera(ARV_FAKE_DEVICE(arv_camera_get_device(camera)));
  int value = 77;
  arv_fake_camera_set_fill_pattern(fake, FillConstant, &value);
  // Frames filled before the switch may still be queued: look for the pattern.
  bool seen = false;
  for (const Frame& f : GrabFrames(source, 15)) {
    if (f.image.at<std::uint8_t>(0, 0) != 77) continue;
    seen = true;
    EXPECT_EQ(f.image.at<std::uint8_t>(0, 1), 78);
    EXPECT_EQ(f.image.at<std::uint8_t>(0, 2), 79);
    EXPECT_EQ(f.image.at<std::uint8_t>(479, 639), 77 + (479 * 640 + 639) % 3);
  }
  source.Close();
  EXPECT_TRUE(seen);
}

TEST(AravisSource, UnknownDeviceFailsToOpenWithAMessage) {
  AravisOptions o = FakeAravisOptions();
  o.device_id = "No-Such-Camera-42";
  o.enable_fake_interface = false;
  AravisSource source(o);
  try {
    source.Open();
    FAIL() << "opened a camera that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("No-Such-Camera-42"), std::string::npos) << e.what();
  }
  EXPECT_THROW(source.Grab(std::chrono::milliseconds(1)), std::runtime_error);
}

// The settings reach the camera and what it accepted is read back: the
// fake keeps whole microseconds of exposure and whole raw gain steps, its
// frame period is whole microseconds, and it has GainRaw but no Gain (dB).
TEST(AravisSource, SettingsAreAppliedAndReadBack) {
  AravisOptions o = FakeAravisOptions();
  o.exposure_us = 1234.6;
  o.gain = 3;
  o.frame_rate_hz = 30;
  std::vector<AravisApplied> opened;
  o.on_open = [&](const AravisApplied& a) { opened.push_back(a); };
  AravisSource source(o);
  source.Open();
  ArvCamera* camera = static_cast<ArvCamera*>(source.native_camera());
  GError* error = nullptr;
  EXPECT_DOUBLE_EQ(arv_camera_get_exposure_time(camera, &error), 1234);
  EXPECT_DOUBLE_EQ(arv_camera_get_gain(camera, &error), 3);
  EXPECT_NEAR(arv_camera_get_frame_rate(camera, &error), 1e6 / 33333, 1e-9);
  EXPECT_STREQ(arv_camera_get_pixel_format_as_string(camera, &error), "Mono8");
  EXPECT_STREQ(arv_camera_get_string(camera, "TriggerMode", &error), "Off");
  ASSERT_EQ(error, nullptr);
  const AravisApplied a = source.applied();
  source.Close();
  ASSERT_EQ(opened.size(), 1u);
  EXPECT_EQ(opened[0].exposure_us, a.exposure_us);
  EXPECT_EQ(a.pixel_format, "Mono8");
  EXPECT_EQ(a.width, 640);
  EXPECT_EQ(a.height, 480);
  EXPECT_DOUBLE_EQ(*a.exposure_us, 1234);
  EXPECT_DOUBLE_EQ(*a.gain, 3);
  EXPECT_EQ(a.gain_feature, "GainRaw");
  EXPECT_NEAR(*a.frame_rate_hz, 30.0003, 1e-4);
  EXPECT_EQ(a.trigger_mode, "Off");
  ASSERT_EQ(a.warnings.size(), 1u);  // gain in raw steps, not dB
  EXPECT_NE(a.warnings[0].find("GainRaw"), std::string::npos) << a.warnings[0];
  const std::string line = FormatApplied(o, a);
  EXPECT_NE(line.find("exposure 1234 us (asked 1234.6)"), std::string::npos) << line;
  EXPECT_NE(line.find("free run at 30.0003 Hz (asked 30)"), std::string::npos) << line;
}

// Out of the camera's range: clamped to it, with a warning; the frames go on.
TEST(AravisSource, OutOfRangeValuesAreClampedWithAWarning) {
  AravisOptions o = FakeAravisOptions();
  o.exposure_us = 2;       // the fake's ExposureTimeAbs: [10, 1e7] us
  o.gain = 20;             // GainRaw: [0, 10]
  o.frame_rate_hz = 5000;  // [0.1, 1000] Hz
  AravisSource source(o);
  source.Open();
  const AravisApplied a = source.applied();
  EXPECT_EQ(GrabFrames(source, 2).size(), 2u);
  source.Close();
  EXPECT_DOUBLE_EQ(*a.exposure_us, 10);
  EXPECT_DOUBLE_EQ(*a.gain, 10);
  EXPECT_DOUBLE_EQ(*a.frame_rate_hz, 1000);
  int clamped = 0;
  for (const std::string& w : a.warnings)
    clamped += w.find("outside the camera's range") != std::string::npos;
  EXPECT_EQ(clamped, 3) << FormatApplied(o, a);
}

// Trigger modes as the camera reports them. (The in-process fake's stream
// ignores the trigger and runs at its own rate: one frame per trigger is
// asserted on the GigE Vision fake, tests/pipeline/gige_fake_camera_test.cc.)
TEST(AravisSource, TriggerModesReachTheCamera) {
  AravisOptions o = FakeAravisOptions();
  o.gain.reset();  // no GainRaw warning
  o.trigger = TriggerMode::kSoftware;
  {
    AravisSource source(o);
    source.Open();
    const AravisApplied a = source.applied();
    ArvCamera* camera = static_cast<ArvCamera*>(source.native_camera());
    GError* error = nullptr;
    EXPECT_STREQ(arv_camera_get_trigger_source(camera, &error), "Software");
    EXPECT_NO_THROW(source.SoftwareTrigger());
    source.Close();
    EXPECT_EQ(a.trigger_mode, "On");
    EXPECT_EQ(a.trigger_source, "Software");
    EXPECT_FALSE(a.frame_rate_hz.has_value()) << "no frame rate when triggered";
  }
  o.trigger = TriggerMode::kHardware;
  o.hardware_trigger_source = "Line0";
  o.trigger_activation = "RisingEdge";
  {
    AravisSource source(o);
    source.Open();
    const AravisApplied a = source.applied();
    source.Close();
    EXPECT_EQ(a.trigger_mode, "On");
    EXPECT_EQ(a.trigger_source, "Line0");
    EXPECT_EQ(a.trigger_activation, "RisingEdge");
    EXPECT_EQ(FormatApplied(o, a),
              "Mono8 640x480, exposure 10000 us, GainRaw 0, trigger Line0 "
              "RisingEdge (TriggerMode On)");
  }
}

// What the camera does not offer is a clear error at Open() naming what it
// does offer (the capture thread marks the camera down with that message).
TEST(AravisSource, SettingsTheCameraDoesNotOfferFailWithTheOffer) {
  const auto open_error = [](AravisOptions o) {
    AravisSource source(o);
    try {
      source.Open();
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("opened");
  };
  AravisOptions o = FakeAravisOptions();
  o.pixel_format = "Mono12";
  std::string e = open_error(o);
  EXPECT_NE(e.find("pixel format Mono12 is not offered by the camera (it offers"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("Mono16"), std::string::npos) << e;
  o = FakeAravisOptions();
  o.trigger = TriggerMode::kHardware;  // Line1 by default; the fake has Line0 only
  e = open_error(o);
  EXPECT_NE(e.find("TriggerSource Line1 is not offered by the camera (it offers Line0, Software)"),
            std::string::npos)
      << e;
  o.hardware_trigger_source = "Line0";
  o.trigger_activation = "FallingEdge";
  e = open_error(o);
  EXPECT_NE(e.find("TriggerActivation FallingEdge is not offered"), std::string::npos) << e;
}

// Mono16 -> 8 bit for the detector: the top 8 bits.
void FillMono16(ArvBuffer* buffer, void*, guint32, guint32, ArvPixelFormat) {
  size_t size = 0;
  auto* pixels = static_cast<std::uint16_t*>(const_cast<void*>(arv_buffer_get_data(buffer, &size)));
  const int n = arv_buffer_get_image_width(buffer) * arv_buffer_get_image_height(buffer);
  for (int i = 0; i < n; ++i) pixels[i] = static_cast<std::uint16_t>(0x1234 + 0x100 * (i % 4));
}

TEST(AravisSource, SixteenBitFramesConvertToEightBit) {
  AravisOptions o = FakeAravisOptions();
  o.pixel_format = "Mono16";
  o.to_8bit = true;
  AravisSource source(o);
  source.Open();
  ArvCamera* camera = static_cast<ArvCamera*>(source.native_camera());
  arv_fake_camera_set_fill_pattern(
      arv_fake_device_get_fake_camera(ARV_FAKE_DEVICE(arv_camera_get_device(camera))), FillMono16,
      nullptr);
  bool seen = false;
  for (const Frame& f : GrabFrames(source, 15)) {
    ASSERT_EQ(f.image.type(), CV_8UC1);
    if (f.image.at<std::uint8_t>(0, 0) != 0x12) continue;
    seen = true;
    EXPECT_EQ(f.image.at<std::uint8_t>(0, 1), 0x13);
    EXPECT_EQ(f.image.at<std::uint8_t>(0, 3), 0x15);
  }
  source.Close();
  EXPECT_TRUE(seen);
}

// The array's software trigger: no tick before every camera is open (their
// frame ids must count the same triggers), then every camera at each tick.
// The in-process fake's trigger register shows each one (its stream ignores
// it; frames per trigger are the GigE test's).
TEST(SoftwareTriggerClock, WaitsForEveryCameraThenTriggersAllAtEachTick) {
  AravisOptions o = FakeAravisOptions();
  o.trigger = TriggerMode::kSoftware;
  AravisSource a(o), b(o);
  a.Open();
  SoftwareTriggerClock clock({&a, &b}, 20);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_EQ(clock.ticks(), 0) << "camera b is not open yet";
  b.Open();
  const auto fake = [](AravisSource& s) {
    return arv_fake_device_get_fake_camera(
        ARV_FAKE_DEVICE(arv_camera_get_device(static_cast<ArvCamera*>(s.native_camera()))));
  };
  const auto start = std::chrono::steady_clock::now();
  // Polls rather than sleeps: a loaded machine may hold the clock back.
  const auto wait_for_ticks = [&](std::int64_t n) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (clock.ticks() < n && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return clock.ticks() >= n;
  };
  ASSERT_TRUE(wait_for_ticks(1));
  for (AravisSource* s : {&a, &b})
    EXPECT_TRUE(arv_fake_camera_check_and_acknowledge_software_trigger(fake(*s)));
  const std::int64_t acknowledged = clock.ticks();
  ASSERT_TRUE(wait_for_ticks(acknowledged + 2));
  for (AravisSource* s : {&a, &b})  // set again by a later tick
    EXPECT_TRUE(arv_fake_camera_check_and_acknowledge_software_trigger(fake(*s)));
  const std::int64_t ticks = clock.ticks();
  const std::int64_t triggers = clock.triggers();  // read after ticks: one more tick may be in
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LE(ticks, 20 * elapsed_s + 2) << "never a burst";
  EXPECT_GE(triggers, 2 * ticks);
  EXPECT_LE(triggers, 2 * (ticks + 1));
  b.Close();  // a closed camera is skipped, not an error
  ASSERT_TRUE(wait_for_ticks(ticks + 3));
  EXPECT_LT(clock.triggers(), 2 * clock.ticks());
  a.Close();
}

TEST(AravisSource, OptionsAreChecked) {
  AravisOptions o;
  EXPECT_THROW(o.Check(), std::invalid_argument);  // no device
  o.device_id = "x";
  o.gv_address = "127.0.0.1";
  EXPECT_THROW(o.Check(), std::invalid_argument);  // both
  o.gv_address.clear();
  o.buffer_count = 1;
  EXPECT_THROW(o.Check(), std::invalid_argument);
  o.buffer_count = 8;
  o.pixel_format = "YUV422";
  EXPECT_THROW(o.Check(), std::invalid_argument);  // not converted
  o.pixel_format = "Mono8";
  o.trigger_activation = "";
  EXPECT_THROW(o.Check(), std::invalid_argument);
}

}  // namespace
}  // namespace skywatch
