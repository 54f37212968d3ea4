// engine/evidence: the frame ring's bounds and copy-on-write, and the
// recorder's capture on an alert (snapshot boxed where the target is, crop
// around it, clip decodable by OpenCV) for exactly the cameras that saw the
// track.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "engine/evidence/evidence_media.h"
#include "engine/evidence/evidence_recorder.h"
#include "engine/evidence/frame_ring.h"

namespace skywatch::evidence {
namespace {

cv::Mat Decode(const std::string& bytes) {
  return cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_COLOR);
}

TEST(FrameRing, KeepsTheNewestSecondsAtTheDecimatedRate) {
  FrameRingOptions o;
  o.seconds = 2;
  o.fps = 10;
  FrameRing ring(o);
  const cv::Mat image(100, 200, CV_8UC1, cv::Scalar(7));
  int kept = 0;
  for (int i = 0; i < 250; ++i) kept += ring.Push(i / 25.0, i, image) ? 1 : 0;  // 10 s at 25 fps
  EXPECT_NEAR(kept, 100, 1);                                                    // 10 per second
  const auto frames = ring.Between(-1, 100);
  ASSERT_EQ(frames.size(), ring.size());
  EXPECT_EQ(frames.size(), 21u);  // 2 s at 10 fps, both ends
  EXPECT_GE(frames.front().t, frames.back().t - 2.0 - 1e-9);
  for (std::size_t i = 1; i < frames.size(); ++i)
    EXPECT_NEAR(frames[i].t - frames[i - 1].t, 0.1, 0.02 + 1e-9);  // 25 fps on a 10 fps grid
  EXPECT_EQ(ring.bytes(), ring.capacity() * 100 * 200);
  EXPECT_FALSE(ring.Push(frames.back().t, 999, image));  // not newer
}

TEST(FrameRing, MemoryCapDropsTheOldest) {
  FrameRingOptions o;
  o.seconds = 10;
  o.fps = 0;
  o.max_bytes = 5 * 1000;
  FrameRing ring(o);
  for (int i = 0; i < 20; ++i) ring.Push(i * 0.04, i, cv::Mat(10, 100, CV_8UC1, cv::Scalar(i)));
  EXPECT_EQ(ring.size(), 5u);
  EXPECT_LE(ring.bytes(), 5000u);
  EXPECT_EQ(ring.Between(-1, 100).front().frame_id, 15);
}

TEST(FrameRing, AReaderKeepsItsPixelsWhileTheRingWraps) {
  FrameRingOptions o;
  o.seconds = 0.5;
  o.fps = 10;
  FrameRing ring(o);
  for (int i = 0; i < 6; ++i) ring.Push(i * 0.1, i, cv::Mat(8, 8, CV_8UC1, cv::Scalar(i)));
  const auto held = ring.Between(-1, 100);
  ASSERT_EQ(held.size(), 6u);
  for (int i = 6; i < 40; ++i) ring.Push(i * 0.1, i, cv::Mat(8, 8, CV_8UC1, cv::Scalar(i)));
  for (std::size_t i = 0; i < held.size(); ++i)
    EXPECT_EQ(held[i].image.at<uchar>(3, 3), static_cast<uchar>(held[i].frame_id));
  EXPECT_EQ(ring.Between(-1, 100).back().image.at<uchar>(0, 0), 39);
}

TEST(EvidenceMedia, CropIsClippedAndAtLeastMinSide) {
  const cv::Rect r = CropRect(cv::Rect2d(5, 5, 10, 10), cv::Size(100, 80), 1.0, 64);
  EXPECT_EQ(r, cv::Rect(0, 0, 42, 42));  // 64 square around (10, 10), clipped at 0
  EXPECT_TRUE(CropRect(cv::Rect2d(500, 500, 10, 10), cv::Size(100, 80), 1.0, 8).empty());
}

// A target (bright square, 16 px) moving right at 50 px/s in cameras 0 and
// 1; camera 2 sees only sky. Camera 1's frames are given at half size.
cv::Point2d TargetAt(double t) { return {100 + 50 * t, 120}; }

cv::Mat Sky(int w, int h, double t, double scale, bool target) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(60));
  if (target) {
    const cv::Point2d p = TargetAt(t) * scale;
    cv::rectangle(m,
                  cv::Rect(cvRound(p.x - 8 * scale), cvRound(p.y - 8 * scale), cvRound(16 * scale),
                           cvRound(16 * scale)),
                  cv::Scalar(250), cv::FILLED);
  }
  return m;
}

TEST(EvidenceRecorder, AnAlertGivesSnapshotCropAndClipPerCameraThatSawTheTrack) {
  events::EventBus bus;
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<events::Evidence> captured;
  events::ScopedSubscription sub(bus, [&](const events::Event& e) {
    if (const auto* ev = std::get_if<events::Evidence>(&e)) {
      std::lock_guard<std::mutex> lock(mutex);
      captured.push_back(*ev);
      cv.notify_all();
    }
  });
  EvidenceOptions o;
  o.ring.seconds = 3;
  o.ring.fps = 10;
  o.pre_s = 1;
  o.post_s = 1;
  o.min_box_px = 16;
  o.min_crop_px = 48;
  o.temp_dir = SKYWATCH_TEST_TMP;
  std::filesystem::create_directories(o.temp_dir);
  EvidenceRecorder recorder(bus, {"cam1", "cam2", "cam3"}, o);
  const TrackId track = 7;
  for (int i = 0; i <= 100; ++i) {  // 4 s at 25 fps
    const double t = i / 25.0;
    recorder.AddFrame(0, t, i, Sky(640, 480, t, 1.0, true));
    recorder.AddFrame(1, t, i, Sky(320, 240, t, 0.5, true), 640, 480);
    recorder.AddFrame(2, t, i, Sky(640, 480, t, 1.0, false));
    events::CandidateUpdate update;
    update.t = t;
    for (const char* id : {"cam1", "cam2", "cam3"}) update.cameras.push_back({id, {}});
    const cv::Point2d p = TargetAt(t);
    update.cameras[0].candidates.push_back({p.x, p.y, 0, 0, 1, 0, track});
    update.cameras[1].candidates.push_back({p.x, p.y, 0, 0, 1, 0, track});
    update.cameras[2].candidates.push_back({300, 300, 0, 0, 1, 0, -1});  // clutter, no track
    bus.Publish(update);
    if (i == 50) {
      bus.Publish(events::Alert{11, t, "zone_entry", track, "north", "entered", {}});
      bus.Publish(events::Alert{12, t + 0.1, "loiter", track, "north", "again", {}});  // cooldown
    }
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(20), [&] { return !captured.empty(); }));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(captured.size(), 1u);
  EXPECT_EQ(recorder.Stats().skipped, 1);
  const events::Evidence& ev = captured.front();
  EXPECT_EQ(ev.track_id, track);
  EXPECT_EQ(ev.alert_id, 11);
  EXPECT_DOUBLE_EQ(ev.t, 2.0);
  std::map<std::string, std::vector<const events::EvidenceMedia*>> by_camera;
  for (const auto& m : ev.media) by_camera[m.camera].push_back(&m);
  ASSERT_EQ(by_camera.size(), 2u);  // cam3 never saw track 7
  for (const auto& [camera, media] : by_camera) {
    const double scale = camera == "cam1" ? 1.0 : 0.5;
    ASSERT_EQ(media.size(), 3u) << camera;
    const auto& snapshot = *media[0];
    EXPECT_EQ(snapshot.kind, "snapshot");
    EXPECT_NEAR(snapshot.t, 2.0, 1e-9);
    const cv::Mat shot = Decode(*snapshot.bytes);
    ASSERT_EQ(shot.cols, cvRound(640 * scale));
    // The box is drawn red around the target's true position.
    const cv::Point2d p = TargetAt(2.0) * scale;
    EXPECT_NEAR(snapshot.box[0] + snapshot.box[2] / 2, p.x, 1e-6);
    const cv::Vec3b edge = shot.at<cv::Vec3b>(cvRound(snapshot.box[1]), cvRound(p.x));
    EXPECT_GT(edge[2], 180) << camera;
    EXPECT_LT(edge[1], 90) << camera;
    EXPECT_GT(shot.at<cv::Vec3b>(cvRound(p.y), cvRound(p.x))[1], 200);  // the target inside
    const auto& crop = *media[1];
    EXPECT_EQ(crop.kind, "crop");
    const cv::Mat cropped = Decode(*crop.bytes);
    ASSERT_EQ(cropped.cols, crop.width);
    EXPECT_GT(cropped.at<cv::Vec3b>(cvRound(crop.box[1] + crop.box[3] / 2),
                                    cvRound(crop.box[0] + crop.box[2] / 2))[0],
              200);
    const auto& clip = *media[2];
    EXPECT_EQ(clip.kind, "clip");
    EXPECT_EQ(clip.content_type, "video/webm");
    EXPECT_EQ(clip.frames, 21);  // 1 s before to 1 s after at 10 fps
    const std::string path = std::string(SKYWATCH_TEST_TMP) + "/evidence_" + camera + ".webm";
    std::ofstream(path, std::ios::binary) << *clip.bytes;
    cv::VideoCapture video(path);
    ASSERT_TRUE(video.isOpened());
    int n = 0;
    cv::Mat f;
    while (video.read(f)) {
      ++n;
      EXPECT_EQ(f.cols, clip.width);
    }
    EXPECT_EQ(n, 21) << camera;
  }
  const EvidenceStats stats = recorder.Stats();
  EXPECT_EQ(stats.ring_bytes[0], 31u * 640 * 480);  // 3 s at 10 fps + 1 slots
  EXPECT_EQ(stats.ring_bytes[1], 31u * 320 * 240);
}

}  // namespace
}  // namespace skywatch::evidence
