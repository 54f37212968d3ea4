// Frame sources in an acquisition or a pipeline (engine/capture's sources,
// engine/pipeline's synchroniser and stages): recorded videos through the
// offline pipeline, Aravis fake cameras through frame-id synchronisation.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "engine/capture/aravis_source.h"
#include "engine/capture/capture_testing.h"
#include "engine/capture/file_sources.h"
#include "engine/pipeline/acquisition.h"
#include "engine/pipeline/pipeline.h"

namespace skywatch {
namespace {

namespace fs = std::filesystem;
using capture_test::DelayedOpen;
using capture_test::FakeAravisOptions;
using capture_test::TempDir;
using capture_test::WriteGreyVideo;

// What `skywatch track --video` does: recorded videos through the offline
// pipeline. Every frame index becomes one frame set; the camera whose frame
// 10 is undecodable is absent from set 10 only.
TEST(VideoFileSource, OfflinePipelineOverTwoRecordings) {
  const fs::path dir_a = TempDir("offline_a");
  const fs::path dir_b = TempDir("offline_b");
  const std::string a = WriteGreyVideo(dir_a, 20, 10.0);
  const std::string b = WriteGreyVideo(dir_b, 20, 10.0);
  {
    std::string bytes;
    {
      std::ifstream in(b, std::ios::binary);
      bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    size_t pos = 0;
    for (int i = 0; i <= 10; ++i) pos = bytes.find("\xff\xd8", pos + (i ? 2 : 0));
    const size_t next = bytes.find("\xff\xd8", pos + 2);
    ASSERT_NE(next, std::string::npos);
    for (size_t k = pos; k + 8 < next; ++k) bytes[k] = 0;
    std::ofstream out(b, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  std::vector<std::unique_ptr<FrameSource>> sources;
  for (const std::string& path : {a, b}) {
    VideoFileOptions o;
    o.path = path;
    o.grey = true;
    sources.push_back(std::make_unique<VideoFileSource>(o));
  }
  struct Mean {
    double value = 0;
  };
  std::vector<DetectedSet<Mean>> sets;
  PipelineStages<Mean, int> stages;
  stages.detect = [](const Frame& f) { return Mean{cv::mean(f.image)[0]}; };
  stages.fuse = [](const DetectedSet<Mean>& s) { return s.frames.Count(); };
  stages.sink = [&](const DetectedSet<Mean>& s, int&) { sets.push_back(s); };
  Pipeline<Mean, int> pipeline(std::move(sources), PipelineOptions::Offline(), stages);
  pipeline.Start();
  pipeline.Wait();
  ASSERT_EQ(sets.size(), 20u);
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(sets[k].frames.index, k);
    EXPECT_EQ(sets[k].frames.time, k * 100'000'000LL);
    EXPECT_EQ(sets[k].frames.cameras, k == 10 ? CameraMask{0b01} : CameraMask{0b11}) << k;
    for (int c = 0; c < 2; ++c) {
      if (sets[k].detections[c]) {
        EXPECT_NEAR(sets[k].detections[c]->value, 10 * k + 5, 2.0);
      }
    }
  }
  const PipelineStats stats = pipeline.Stats();
  EXPECT_EQ(stats.cameras[1].source_errors, 1);
  EXPECT_EQ(stats.cameras[1].missing, 1);
  EXPECT_EQ(stats.cameras[0].missing, 0);
  EXPECT_EQ(stats.dropped_sets, 0);
}

// Two fakes at the same frame rate fill their frames at the same instants
// (each sleeps to the next multiple of its period on the monotonic clock),
// as cameras on one trigger line do, but each counts its ids from its own
// start: camera 1 starts ~300 ms (7 frames) later. Frame-id sets with
// align_frame_ids put the frames of one instant together all the same.
TEST(AravisSource, FrameIdSetsAlignCamerasThatStartedLater) {
  AravisOptions o = FakeAravisOptions();
  o.width = 64;
  o.height = 48;
  o.frame_rate_hz = 25;
  o.host_timestamps = true;
  std::vector<std::unique_ptr<FrameSource>> sources;
  sources.push_back(std::make_unique<AravisSource>(o));
  sources.push_back(std::make_unique<DelayedOpen>(std::make_unique<AravisSource>(o),
                                                  std::chrono::milliseconds(300)));
  AcquisitionOptions a;
  a.sync.mode = SyncMode::kFrameId;
  a.sync.frame_id_wrap = 65536;
  a.sync.frame_id_skips_zero = true;
  a.sync.align_frame_ids = true;
  a.sync.align_window = 15'000'000;  // < half the 40 ms period
  a.set_queue_capacity = 64;
  Acquisition acquisition(std::move(sources), a);
  acquisition.Start();
  std::vector<FrameSet> sets;
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(1800);
  while (std::chrono::steady_clock::now() < end) {
    if (auto s = acquisition.output().PopFor(std::chrono::milliseconds(100)))
      sets.push_back(std::move(*s));
  }
  acquisition.Stop();
  int with_both = 0, after_join = 0, together = 0;
  std::optional<std::int64_t> offset;
  bool joined = false;
  for (const FrameSet& s : sets) {
    joined = joined || s.Has(1);
    if (!joined) continue;
    ++after_join;
    if (!(s.Has(0) && s.Has(1))) continue;
    ++with_both;
    const std::int64_t d = s.frames[0]->frame_id - s.frames[1]->frame_id;
    if (!offset) offset = d;
    EXPECT_EQ(d, *offset) << "one instant, one id offset";
    // Host reception times of one instant: apart by scheduling only.
    together += std::llabs(s.frames[0]->time - s.frames[1]->time) < 20'000'000;
  }
  ASSERT_TRUE(offset.has_value()) << sets.size() << " sets, none with both cameras";
  EXPECT_GE(*offset, 4) << "camera 1 counts from its own, later start";
  EXPECT_GE(with_both, 20);
  EXPECT_GE(with_both, after_join * 9 / 10) << with_both << " of " << after_join;
  EXPECT_GE(together, with_both * 9 / 10) << together << " of " << with_both;
}

// The fake's 16-bit GigE Vision style ids start at 65401: at 200 Hz they
// wrap within a second. Frame sets keep counting across the wrap.
TEST(AravisSource, FrameSetsCountAcrossTheFrameIdWrap) {
  AravisOptions o = FakeAravisOptions();
  o.width = 64;
  o.height = 48;
  o.frame_rate_hz = 200;
  std::vector<std::unique_ptr<FrameSource>> sources;
  sources.push_back(std::make_unique<AravisSource>(o));
  AcquisitionOptions a;
  a.sync.mode = SyncMode::kFrameId;
  a.sync.frame_id_wrap = 65536;
  a.sync.frame_id_skips_zero = true;
  a.capture.policy = QueuePolicy::kBlock;
  a.set_policy = QueuePolicy::kBlock;
  a.set_queue_capacity = 16;
  Acquisition acquisition(std::move(sources), a);
  acquisition.Start();
  std::vector<FrameSet> sets;
  while (sets.size() < 220) {
    std::optional<FrameSet> s = acquisition.output().PopFor(std::chrono::seconds(3));
    ASSERT_TRUE(s.has_value()) << "no frame set for 3 s";
    sets.push_back(std::move(*s));
  }
  acquisition.Stop();
  bool wrapped = false;
  for (size_t i = 1; i < sets.size(); ++i) {
    EXPECT_EQ(sets[i].key, sets[i - 1].key + 1) << i;
    EXPECT_EQ(sets[i].index, sets[i - 1].index + 1);
    const std::int64_t raw = sets[i].frames[0]->frame_id;
    if (raw < sets[i - 1].frames[0]->frame_id) {
      wrapped = true;
      EXPECT_EQ(sets[i - 1].frames[0]->frame_id, 65535);
      EXPECT_EQ(raw, 1);
    }
  }
  EXPECT_TRUE(wrapped);
}

}  // namespace
}  // namespace skywatch
