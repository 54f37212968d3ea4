// Two Aravis GigE Vision fake cameras (real GVCP control and GVSP streaming
// over UDP) in software-trigger mode feeding the pipeline: every trigger
// must become one frame set holding both cameras' frames of that trigger.
//
// The fake camera always binds 255.255.255.255:3956 as well, so it runs only
// inside a fresh network namespace with nothing but loopback: the test
// re-executes itself under `unshare -n` (root), checks that loopback is the
// only interface, brings it up with a second address for the second camera
// (127.0.0.2), and connects with arv_gv_device_new (no discovery broadcast).
// No packet ever leaves that namespace.
#include <arv.h>
#include <gtest/gtest.h>
#include <net/if.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "engine/capture/aravis_source.h"
#include "engine/pipeline/pipeline.h"

namespace skywatch {
namespace {

constexpr const char* kInNamespaceEnv = "SKYWATCH_GIGE_TEST_NETNS";
constexpr const char* kTestName = "GigEFakeCameras.SoftwareTriggerFormsOneFrameSetPerTrigger";
constexpr int kTriggers = 20;

// Runs `command` through the shell; returns (exit status, output).
std::pair<int, std::string> RunShell(const std::string& command) {
  std::string output;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

// The interfaces this process's network namespace has (not /sys/class/net,
// which shows the namespace sysfs was mounted in).
std::vector<std::string> Interfaces() {
  std::vector<std::string> names;
  if (struct if_nameindex* list = ::if_nameindex()) {
    for (struct if_nameindex* i = list; i->if_index != 0; ++i) names.emplace_back(i->if_name);
    ::if_freenameindex(list);
  }
  return names;
}

// What the fake cameras write into each frame: pixel 0 = camera tag,
// pixels 1..2 = the test's trigger number (little endian).
struct Pattern {
  std::uint8_t tag = 0;
  std::atomic<int>* trigger = nullptr;
};

void FillPattern(ArvBuffer* buffer, void* data, guint32, guint32, ArvPixelFormat) {
  const auto* pattern = static_cast<const Pattern*>(data);
  size_t size = 0;
  auto* pixels = static_cast<std::uint8_t*>(const_cast<void*>(arv_buffer_get_data(buffer, &size)));
  const int w = arv_buffer_get_image_width(buffer);
  const int h = arv_buffer_get_image_height(buffer);
  std::fill(pixels, pixels + static_cast<size_t>(w) * static_cast<size_t>(h), std::uint8_t{0});
  const int trigger = pattern->trigger->load();
  pixels[0] = pattern->tag;
  pixels[1] = static_cast<std::uint8_t>(trigger & 0xff);
  pixels[2] = static_cast<std::uint8_t>(trigger >> 8);
}

void RunInsideNamespace() {
  const std::vector<std::string> interfaces = Interfaces();
  ASSERT_EQ(interfaces, std::vector<std::string>{"lo"})
      << "refusing to start GigE Vision fake cameras: the namespace is not loopback-only";
  auto [status, output] = RunShell("ip link set lo up && ip addr add 127.0.0.2/8 dev lo");
  ASSERT_EQ(status, 0) << output;

  std::atomic<int> trigger{-1};
  Pattern patterns[2] = {{10, &trigger}, {20, &trigger}};
  const char* addresses[2] = {"127.0.0.1", "127.0.0.2"};
  const char* serials[2] = {"GV01", "GV02"};
  ArvGvFakeCamera* fakes[2] = {nullptr, nullptr};
  for (int c = 0; c < 2; ++c) {
    fakes[c] = arv_gv_fake_camera_new_full(addresses[c], serials[c], nullptr);
    ASSERT_TRUE(arv_gv_fake_camera_is_running(fakes[c])) << addresses[c];
    arv_fake_camera_set_fill_pattern(arv_gv_fake_camera_get_fake_camera(fakes[c]), FillPattern,
                                     &patterns[c]);
  }

  std::vector<std::unique_ptr<FrameSource>> sources;
  AravisSource* cameras[2];
  for (int c = 0; c < 2; ++c) {
    AravisOptions o;
    o.gv_address = addresses[c];
    o.gv_interface_address = "127.0.0.1";
    o.pixel_format = "Mono8";
    o.width = 640;
    o.height = 480;
    o.trigger = TriggerMode::kSoftware;
    o.exposure_us = 5000 + 1000 * c;  // read back below
    o.gain = 2 + c;
    o.name = serials[c];
    auto source = std::make_unique<AravisSource>(o);
    cameras[c] = source.get();
    sources.push_back(std::move(source));
  }

  PipelineOptions options;
  options.acquisition.sync.mode = SyncMode::kFrameId;
  options.acquisition.sync.frame_id_wrap = 65536;
  options.acquisition.sync.frame_id_skips_zero = true;
  // The fake sends its first frame up to ~100 ms late (it polls every 100 ms
  // until it streams): wait long enough for a slow first frame.
  options.acquisition.sync.max_wait = 1'000'000'000;
  options.acquisition.capture.stall_timeout = 5'000'000'000;  // frames only on triggers
  struct Seen {
    std::int64_t frame_id;
    int tag;
    int trigger;
  };
  using Det = Seen;
  std::mutex mutex;
  std::vector<DetectedSet<Det>> sets;
  PipelineStages<Det, int> stages;
  stages.detect = [](const Frame& f) {
    const cv::Mat& m = f.image;
    return Seen{f.frame_id, m.at<std::uint8_t>(0, 0),
                m.at<std::uint8_t>(0, 1) | (m.at<std::uint8_t>(0, 2) << 8)};
  };
  stages.fuse = [](const DetectedSet<Det>& s) { return s.frames.Count(); };
  stages.sink = [&](const DetectedSet<Det>& s, int&) {
    std::lock_guard<std::mutex> lock(mutex);
    sets.push_back(s);
  };
  Pipeline<Det, int> pipeline(std::move(sources), options, stages);
  pipeline.Start();
  // Frame ids count triggers, so both cameras must be armed before the first.
  for (int i = 0; i < 200 && !(cameras[0]->Health().open && cameras[1]->Health().open); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_TRUE(cameras[0]->Health().open && cameras[1]->Health().open);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // The next trigger only once both cameras delivered this one: the fake
  // fills a frame from its own thread, which a loaded machine can hold back
  // for more than a fixed 100 ms trigger period; it then read the next
  // trigger's number, or merged two triggers into one frame (its block ids
  // count frames, not triggers), and the test failed without any fault of
  // the pipeline (2 of 4 runs at load 7-10).
  for (int k = 0; k < kTriggers; ++k) {
    trigger = k;
    cameras[0]->SoftwareTrigger();
    cameras[1]->SoftwareTrigger();
    for (int i = 0; i < 500; ++i) {
      if (cameras[0]->Health().frames > k && cameras[1]->Health().frames > k) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  pipeline.Stop();
  const PipelineStats stats = pipeline.Stats();
  std::cout << FormatStats(stats);
  for (ArvGvFakeCamera* fake : fakes) g_object_unref(fake);

  ASSERT_EQ(static_cast<int>(sets.size()), kTriggers);
  for (int k = 0; k < kTriggers; ++k) {
    const DetectedSet<Det>& s = sets[k];
    EXPECT_EQ(s.frames.index, k);
    ASSERT_EQ(s.frames.cameras, CameraMask{0b11}) << "set " << k;
    for (int c = 0; c < 2; ++c) {
      ASSERT_TRUE(s.detections[c].has_value());
      EXPECT_EQ(s.detections[c]->tag, patterns[c].tag) << "camera " << c << " set " << k;
      EXPECT_EQ(s.detections[c]->trigger, k) << "camera " << c << " set " << k;
      EXPECT_EQ(s.frames.frames[c]->image.cols, 640);
      EXPECT_EQ(s.frames.frames[c]->image.rows, 480);
    }
    EXPECT_EQ(s.detections[0]->frame_id, s.detections[1]->frame_id);
  }
  EXPECT_EQ(stats.complete_sets, kTriggers);
  EXPECT_EQ(stats.partial_sets, 0);
  // The settings as the cameras accepted them, and exactly one frame per
  // trigger (none in the 400 ms without triggers at the end).
  for (int c = 0; c < 2; ++c) {
    const AravisApplied a = cameras[c]->applied();
    EXPECT_DOUBLE_EQ(a.exposure_us.value_or(-1), 5000 + 1000 * c);
    EXPECT_DOUBLE_EQ(a.gain.value_or(-1), 2 + c);
    EXPECT_EQ(a.trigger_mode, "On");
    EXPECT_EQ(a.trigger_source, "Software");
    EXPECT_EQ(a.pixel_format, "Mono8");
  }
  for (const CameraHealthStats& c : stats.cameras) {
    EXPECT_EQ(c.frames, kTriggers);
    EXPECT_EQ(c.source_errors, 0);
    EXPECT_EQ(c.faults, 0);
  }
}

TEST(GigEFakeCameras, SoftwareTriggerFormsOneFrameSetPerTrigger) {
  if (std::getenv(kInNamespaceEnv) != nullptr) {
    RunInsideNamespace();
    return;
  }
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to create a loopback-only network namespace";
  if (RunShell("unshare -n true").first != 0) {
    GTEST_SKIP() << "unshare -n is not permitted here (no loopback-only network namespace)";
  }
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  ASSERT_GT(n, 0);
  self[n] = '\0';
  const auto [status, output] = RunShell(std::string(kInNamespaceEnv) + "=1 unshare -n -- '" +
                                         self + "' --gtest_filter=" + kTestName);
  std::cout << output;
  EXPECT_EQ(status, 0);
  // It really ran (and was not skipped) inside the namespace.
  EXPECT_NE(output.find("[  PASSED  ] 1 test"), std::string::npos);
  EXPECT_EQ(output.find("SKIPPED"), std::string::npos);
}

}  // namespace
}  // namespace skywatch
