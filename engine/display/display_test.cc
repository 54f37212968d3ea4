// engine/display: JPEG display images (size, content, throttling), the
// scaled lens, candidates with their point/track association, and the demo's
// rendered image feed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/display/camera_images.h"
#include "engine/display/candidate_views.h"
#include "engine/display/simulated_images.h"
#include "engine/sim/presets.h"

namespace skywatch::display {
namespace {

cv::Mat Decode(const events::CameraImage& image) {
  const std::vector<unsigned char> bytes(image.jpeg->begin(), image.jpeg->end());
  return cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
}

TEST(CameraImages, DownscaledJpegKeepsTheContentAndTheSourceSize) {
  cv::Mat frame(1024, 768, CV_8UC1, cv::Scalar(40));
  cv::rectangle(frame, cv::Rect(512, 0, 256, 1024), cv::Scalar(220), cv::FILLED);  // right third
  CameraImageOptions options;
  options.max_side = 256;
  const auto image = EncodeCameraImage("cam1", frame, 1.5, 42, options);
  EXPECT_EQ(image.camera, "cam1");
  EXPECT_DOUBLE_EQ(image.t, 1.5);
  EXPECT_EQ(image.frame, 42);
  EXPECT_EQ(image.width, 192);
  EXPECT_EQ(image.height, 256);
  EXPECT_EQ(image.source_width, 768);
  EXPECT_EQ(image.source_height, 1024);
  const cv::Mat decoded = Decode(image);
  ASSERT_EQ(decoded.cols, 192);
  ASSERT_EQ(decoded.rows, 256);
  EXPECT_NEAR(decoded.at<unsigned char>(128, 40), 40, 4);
  EXPECT_NEAR(decoded.at<unsigned char>(128, 170), 220, 4);
  // Far below the raw frame's 786 kB.
  EXPECT_LT(image.jpeg->size(), 8000u);
  // A small frame is not upscaled; a render made small names its full size.
  const auto small = EncodeCameraImage("cam2", cv::Mat(100, 120, CV_8UC3, cv::Scalar(1, 2, 3)), 0,
                                       0, options, 1024, 1000);
  EXPECT_EQ(small.width, 120);
  EXPECT_EQ(small.source_width, 1024);
  EXPECT_EQ(small.source_height, 1000);
  EXPECT_THROW(EncodeCameraImage("cam3", cv::Mat(), 0, 0, options), std::invalid_argument);
  options.jpeg_quality = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
}

TEST(CameraImages, RateLimiterLetsOnePerPeriodPerSlot) {
  RateLimiter limiter(2, 20);  // 50 ms
  EXPECT_TRUE(limiter.Due(0));
  EXPECT_FALSE(limiter.Due(0));
  EXPECT_TRUE(limiter.Due(1));   // slots are independent
  EXPECT_FALSE(limiter.Due(2));  // no such slot
  std::this_thread::sleep_for(std::chrono::milliseconds(60));
  EXPECT_TRUE(limiter.Due(0));
  RateLimiter never(1, 0);
  EXPECT_FALSE(never.Due(0));
}

TEST(CameraImages, ScaledCameraIsTheDownscaledImageOfTheSameLens) {
  const sim::Scenario demo = sim::PresetScenario("demo");
  const Camera& full = demo.rig.cameras[0].camera;
  const Camera small = ScaledCamera(full, 0.25);
  EXPECT_EQ(small.width(), full.width() / 4);
  for (const Eigen::Vector3d& ray : {Eigen::Vector3d(0.1, -0.2, 1), Eigen::Vector3d(1, 0.5, 0.4),
                                     Eigen::Vector3d(-0.3, 0.9, 0.2)}) {
    const auto p = full.ImgFromCam(ray);
    const auto q = small.ImgFromCam(ray);
    ASSERT_TRUE(p && q);
    EXPECT_NEAR(q->x(), (p->x() + 0.5) * 0.25 - 0.5, 1e-9);
    EXPECT_NEAR(q->y(), (p->y() + 0.5) * 0.25 - 0.5, 1e-9);
  }
  EXPECT_THROW(ScaledCamera(full, 0), std::invalid_argument);
}

Observation2d Row(const std::string& camera, double x, double y) {
  Observation2d o;
  o.camera = camera;
  o.x = x;
  o.y = y;
  o.w = 4;
  o.h = 3;
  o.score = 0.5;
  return o;
}

TEST(CandidateViews, EachCandidateNamesItsPointAndTrack) {
  SurveillanceResult r;
  r.frame = 7;
  r.time = 700'000'000;
  // cam1: a, b; cam2: c; cam3: none. Point 0 = cam1 b + cam2 c, confirmed
  // track 5; point 1 = cam1 a alone... (views say so), no track.
  r.detections = {Row("cam1", 10, 11), Row("cam2", 30, 31), Row("cam1", 20, 21)};
  r.points.resize(2);
  r.points[0].views = {{0, 1}, {1, 0}};
  r.points[1].views = {{0, 0}, {2, 0}};  // cam3 has no candidate 0: ignored
  TrackState confirmed;
  confirmed.id = 5;
  confirmed.assigned_point = 0;
  TrackState tentative;  // id -1: not a track the console knows
  tentative.assigned_point = 1;
  r.tracks = {confirmed, tentative};
  const auto u = ToCandidateUpdate(r, {"cam1", "cam2", "cam3"});
  EXPECT_DOUBLE_EQ(u.t, 0.7);
  EXPECT_EQ(u.frame, 7);
  ASSERT_EQ(u.cameras.size(), 3u);
  EXPECT_EQ(u.cameras[2].camera, "cam3");
  EXPECT_TRUE(u.cameras[2].candidates.empty());
  const auto& cam1 = u.cameras[0].candidates;
  ASSERT_EQ(cam1.size(), 2u);
  EXPECT_DOUBLE_EQ(cam1[0].x, 10);
  EXPECT_EQ(cam1[0].point, 1);
  EXPECT_EQ(cam1[0].track_id, -1);
  EXPECT_DOUBLE_EQ(cam1[1].x, 20);
  EXPECT_EQ(cam1[1].point, 0);
  EXPECT_EQ(cam1[1].track_id, 5);
  ASSERT_EQ(u.cameras[1].candidates.size(), 1u);
  EXPECT_EQ(u.cameras[1].candidates[0].track_id, 5);
  EXPECT_DOUBLE_EQ(u.cameras[1].candidates[0].w, 4);
}

TEST(SimulatedImages, TheFeedRendersTheFrameThePipelineReachedAtDisplaySize) {
  const sim::Scenario demo = sim::PresetScenario("demo");
  const sim::Scenario display = DisplayScenario(demo, 200);
  EXPECT_EQ(display.rig.cameras[0].camera.width(), 200);
  events::EventBus bus;
  std::mutex mutex;
  std::vector<events::CameraImage> images;
  events::ScopedSubscription sub(bus, [&](const events::Event& e) {
    if (const auto* image = std::get_if<events::CameraImage>(&e)) {
      std::lock_guard<std::mutex> lock(mutex);
      images.push_back(*image);
    }
  });
  std::atomic<double> t{2.0};
  CameraImageOptions options;
  options.rate_hz = 10;
  options.max_side = 200;
  {
    SimulatedImageFeed feed(
        bus, demo, 1, [&t] { return t.load(); }, options);
    std::this_thread::sleep_for(std::chrono::milliseconds(450));
  }
  std::lock_guard<std::mutex> lock(mutex);
  // One image per camera per tick while the time stands still: only the
  // first tick renders (2.0 s = frame 30 at 15 Hz).
  ASSERT_EQ(images.size(), demo.rig.cameras.size());
  for (std::size_t c = 0; c < images.size(); ++c) {
    EXPECT_EQ(images[c].camera, demo.rig.cameras[c].id);
    EXPECT_EQ(images[c].frame, 30);
    EXPECT_DOUBLE_EQ(images[c].t, 2.0);
    EXPECT_EQ(images[c].width, 200);
    EXPECT_EQ(images[c].source_width, demo.rig.cameras[c].camera.width());
    const cv::Mat decoded = Decode(images[c]);
    EXPECT_EQ(decoded.cols, 200);
    // The sky is rendered (not a blank image).
    cv::Scalar mean, stddev;
    cv::meanStdDev(decoded, mean, stddev);
    EXPECT_GT(mean[0], 20);
  }
}

}  // namespace
}  // namespace skywatch::display
