#include "engine/sim/simulator.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "engine/sim/presets.h"
#include "engine/sim/renderer.h"

namespace skywatch::sim {
namespace {

using nlohmann::json;

// A 400x400 165-degree fisheye looking up (tilted a little), flat sky, no
// noise: what the rendering tests need to see the drone alone.
json TestScenario() {
  return json::parse(R"({
    "duration_s": 2, "frame_rate": 10,
    "sensor": {"noise_sigma": 0, "vignetting": 0, "motion_blur": true},
    "rig": {"cameras": [
      {"id": "c1", "model": "kannala_brandt", "width": 400, "height": 400, "fov_deg": 165,
       "intrinsics": {"fx": 136, "fy": 136.2, "cx": 200.7, "cy": 198.9,
                      "k": [0.02, -0.004, 0.0008, 0]},
       "mount": {"position": [0, 0, 0], "tilt_deg": 7, "tilt_azimuth_deg": 30}},
      {"id": "c2", "model": "kannala_brandt", "width": 400, "height": 400, "fov_deg": 150,
       "intrinsics": {"fx": 140, "fy": 140, "cx": 199.5, "cy": 199.5, "k": [0.01, 0, 0, 0]},
       "mount": {"position": [20, 0, 0], "tilt_deg": 10, "tilt_azimuth_deg": 270}}]},
    "weather": {"sky": {"zenith": [200, 200, 200], "horizon": [200, 200, 200]}},
    "uavs": [{"id": "u1", "wheelbase_mm": 650, "colour": [20, 20, 20],
              "path": {"type": "hover", "position": [3, 4, 30], "drift_m": 0}}]
  })");
}

Scenario Parse(const json& j) { return ScenarioFromJson(j.dump(), "test"); }

// Centroid of |image - background| in a window; size = number of pixels
// differing by more than 10 % of the peak contrast.
struct Blob {
  Eigen::Vector2d centroid;
  double extent_px;  // larger side of the bounding box of those pixels
};
Blob Measure(const cv::Mat& img, const cv::Mat& bg, const Eigen::Vector2d& around, int half) {
  double s = 0, sx = 0, sy = 0, peak = 0;
  const int x0 = std::max(0, static_cast<int>(around.x()) - half);
  const int y0 = std::max(0, static_cast<int>(around.y()) - half);
  const int x1 = std::min(img.cols - 1, static_cast<int>(around.x()) + half);
  const int y1 = std::min(img.rows - 1, static_cast<int>(around.y()) + half);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      peak = std::max(peak, std::abs(double(img.at<uchar>(y, x)) - bg.at<uchar>(y, x)));
  int bx0 = img.cols, bx1 = -1, by0 = img.rows, by1 = -1;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double w = std::abs(double(img.at<uchar>(y, x)) - bg.at<uchar>(y, x));
      s += w;
      sx += w * x;
      sy += w * y;
      if (w > 0.1 * peak) {
        bx0 = std::min(bx0, x), bx1 = std::max(bx1, x);
        by0 = std::min(by0, y), by1 = std::max(by1, y);
      }
    }
  return {Eigen::Vector2d(sx / s, sy / s), static_cast<double>(std::max(bx1 - bx0, by1 - by0) + 1)};
}

TEST(Simulator, GroundTruthAgreesWithOpenCvFisheyeProjection) {
  json j = TestScenario();
  j["uavs"][0]["path"] = {
      {"type", "random"}, {"center", {10, 0, 30}}, {"half_extent", {40, 40, 15}}};
  const Scenario s = Parse(j);
  Simulator sim(s, 3);
  int checked = 0;
  for (int f = 0; f < 20; ++f) {
    const FrameTruth truth = sim.Skip();
    for (std::size_t c = 0; c < s.rig.cameras.size(); ++c) {
      const RigCamera& rc = s.rig.cameras[c];
      const Rigid3d cam_from_world = rc.world_from_cam->Inverse();
      const Eigen::Vector3d p = cam_from_world * truth.uavs[0].state.position;
      if (!(p.z() > 0.2 * p.norm())) continue;  // cv::fisheye needs z > 0
      const auto& k = rc.camera.params();
      cv::Matx33d K(k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1);
      cv::Vec4d D(k[4], k[5], k[6], k[7]);
      std::vector<cv::Point3d> in{{p.x(), p.y(), p.z()}};
      std::vector<cv::Point2d> out;
      cv::fisheye::projectPoints(in, out, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
      const CameraTruth& ct = truth.uavs[0].cameras[c];
      ASSERT_TRUE(ct.projects);
      EXPECT_NEAR(ct.pixel.x(), out[0].x, 1e-6);
      EXPECT_NEAR(ct.pixel.y(), out[0].y, 1e-6);
      // And back: the pixel's bearing points at the drone.
      const auto b = rc.camera.CamFromImg(ct.pixel);
      ASSERT_TRUE(b);
      EXPECT_LT(std::acos(std::min(1.0, b->dot(p.normalized()))), 1e-7);
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(Simulator, VisibilityFlagsMatchTheFieldOfView) {
  json j = TestScenario();
  // Flies low and far, so it leaves the 150-degree camera's field of view.
  j["uavs"][0]["path"] = {{"type", "waypoints"},
                          {"points", {{-120, 5, 6}, {140, 5, 6}}},
                          {"speed_mps", 30},
                          {"loop", false}};
  j["uavs"][0]["max_speed_mps"] = 30;
  j["duration_s"] = 8;
  const Scenario s = Parse(j);
  std::vector<FrameTruth> truth;
  GenerateObservations(s, 1, &truth);
  int seen = 0, unseen = 0;
  for (const FrameTruth& f : truth) {
    for (std::size_t c = 0; c < 2; ++c) {
      const RigCamera& rc = s.rig.cameras[c];
      const Eigen::Vector3d dir =
          (f.uavs[0].state.position - rc.world_from_cam->translation).normalized();
      const double angle = std::acos(dir.dot(rc.world_from_cam->rotation.col(2)));
      const bool in_fov = angle <= *rc.camera.fov_deg() * M_PI / 360;
      const CameraTruth& ct = f.uavs[0].cameras[c];
      const bool in_image = ct.projects && ct.pixel.x() >= -0.5 && ct.pixel.y() >= -0.5 &&
                            ct.pixel.x() < 399.5 && ct.pixel.y() < 399.5;
      EXPECT_EQ(ct.visible, in_fov && in_image) << f.frame << " " << c;
      (ct.visible ? seen : unseen)++;
    }
  }
  EXPECT_GT(seen, 10);
  EXPECT_GT(unseen, 10);
}

TEST(Simulator, BlobCentroidLiesWithinHalfAPixelOfTheProjection) {
  // Drones at several distances and field angles, hovering or crossing
  // fast (motion blur), rotor flicker on.
  const std::vector<std::vector<double>> positions = {{3, 4, 30}, {2, -1, 9},   {-14, 6, 12},
                                                      {5, 18, 8}, {20, 20, 15}, {-6, -10, 20}};
  int tested = 0;
  for (const auto& pos : positions) {
    for (const bool moving : {false, true}) {
      json j = TestScenario();
      if (moving) {
        j["uavs"][0]["path"] = {{"type", "waypoints"},
                                {"points", {pos, {pos[0] + 60, pos[1] + 20, pos[2]}}},
                                {"speed_mps", 15}};
      } else {
        j["uavs"][0]["path"]["position"] = pos;
      }
      json empty = j;
      empty.erase("uavs");
      Simulator sim(Parse(j), 1), bg_sim(Parse(empty), 1);
      std::vector<cv::Mat> img, bg;
      for (int f = 0; f < 3; ++f) {
        const FrameTruth truth = sim.Render(&img);
        bg_sim.Render(&bg);
        for (int c = 0; c < 2; ++c) {
          const CameraTruth& ct = truth.uavs[0].cameras[c];
          if (!ct.visible) continue;
          const Blob b = Measure(img[c], bg[c], ct.pixel, 40);
          if (b.extent_px <= 3) continue;
          EXPECT_LT((b.centroid - ct.pixel).norm(), 0.5)
              << "at " << json(pos).dump() << " moving " << moving << " cam " << c << " extent "
              << b.extent_px;
          ++tested;
        }
      }
    }
  }
  EXPECT_GT(tested, 30);
}

TEST(Simulator, ApparentSizeFollowsDistance) {
  double extent[2];
  int i = 0;
  for (const double z : {8.0, 300.0}) {
    json j = TestScenario();
    j["rig"]["cameras"][0]["width"] = 1024;
    j["rig"]["cameras"][0]["height"] = 1024;
    j["rig"]["cameras"][0]["intrinsics"] = {
        {"fx", 358}, {"fy", 358}, {"cx", 511.5}, {"cy", 511.5}, {"k", {0, 0, 0, 0}}};
    j["rig"]["cameras"].erase(1);
    j["uavs"][0]["path"]["position"] = {1, 1, z};
    json empty = j;
    empty.erase("uavs");
    Simulator sim(Parse(j), 1), bg_sim(Parse(empty), 1);
    std::vector<cv::Mat> img, bg;
    const FrameTruth truth = sim.Render(&img);
    bg_sim.Render(&bg);
    extent[i++] = Measure(img[0], bg[0], truth.uavs[0].cameras[0].pixel, 60).extent_px;
  }
  EXPECT_GT(extent[0], 30);  // near: dozens of pixels (1 m across at 8 m)
  EXPECT_GE(extent[1], 1);   // far: a few pixels
  EXPECT_LE(extent[1], 3.5);
}

TEST(Simulator, SameSeedSameImagesDifferentSeedDifferentNoise) {
  json j = TestScenario();
  j["sensor"]["noise_sigma"] = 3;
  j["sensor"]["channels"] = 3;
  j["weather"] = {{"clouds", {{"cover", 0.5}}},
                  {"sun", {{"azimuth_deg", 90}, {"elevation_deg", 60}}},
                  {"illumination", {{"amplitude", 0.2}, {"period_s", 2}}},
                  {"precipitation", {{"kind", "snow"}, {"drops_per_frame", 20}}}};
  j["birds"] = {{{"id", "b1"}, {"path", {{"type", "random"}, {"center", {0, 0, 15}}}}}};
  const Scenario s = Parse(j);
  Simulator a(s, 42), b(s, 42), c(s, 43);
  std::vector<cv::Mat> ia, ib, ic;
  for (int f = 0; f < 4; ++f) {
    a.Render(&ia);
    b.Render(&ib);
    c.Render(&ic);
    for (int k = 0; k < 2; ++k) {
      ASSERT_EQ(ia[k].type(), CV_8UC3);
      EXPECT_EQ(cv::norm(ia[k], ib[k], cv::NORM_INF), 0);
      EXPECT_GT(cv::norm(ia[k], ic[k], cv::NORM_L1), 0);
    }
  }
}

// A UAV flown from outside (the demo's cooperative drone): its truth, its
// projections and its image follow the given positions, and nothing else in
// the frame changes.
TEST(Simulator, AnExternallyFlownUavIsWhereItIsFlownInTruthAndImage) {
  const Scenario s = Parse(TestScenario());
  Simulator own(s, 3), flown(s, 3);
  const auto position = [](double t) { return Eigen::Vector3d(-6 + 2 * t, -5, 25); };
  flown.SetExternalUav(0, position);
  EXPECT_THROW(flown.SetExternalUav(1, position), std::invalid_argument);
  std::vector<cv::Mat> own_images, flown_images;
  for (int f = 0; f < 3; ++f) {
    const FrameTruth a = own.Render(&own_images);
    const FrameTruth b = flown.Render(&flown_images);
    ASSERT_EQ(b.uavs.size(), 1u);
    EXPECT_LT((b.uavs[0].state.position - position(b.t)).norm(), 1e-12);
    // The velocity is the difference of the flown positions (none at first).
    const Eigen::Vector3d v = f == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(2, 0, 0);
    EXPECT_LT((b.uavs[0].state.velocity - v).norm(), 1e-9) << "frame " << f;
    for (int c = 0; c < 2; ++c) {
      const CameraTruth& where = b.uavs[0].cameras[c];
      const CameraTruth expected = ProjectToCamera(s.rig.cameras[c], position(b.t));
      ASSERT_TRUE(where.visible && expected.visible);
      EXPECT_LT((where.pixel - expected.pixel).norm(), 1e-9);
      // The images differ where the drone is and where it would have been,
      // nowhere else (same seed: same sky and noise).
      cv::Mat diff;
      cv::absdiff(own_images[c], flown_images[c], diff);
      const Blob drone = Measure(flown_images[c], own_images[c], where.pixel, 12);
      EXPECT_LT((drone.centroid - where.pixel).norm(), 1.0) << "camera " << c;
      cv::Mat far(diff.size(), CV_8UC1, cv::Scalar(255));
      for (const Eigen::Vector2d& p : {where.pixel, a.uavs[0].cameras[c].pixel})
        cv::circle(far, cv::Point(cvRound(p.x()), cvRound(p.y())), 20, cv::Scalar(0), -1);
      double peak_far = 0, peak = 0;
      cv::minMaxLoc(diff, nullptr, &peak_far, nullptr, nullptr, far);
      cv::minMaxLoc(diff, nullptr, &peak);
      EXPECT_EQ(peak_far, 0) << "camera " << c;
      EXPECT_GT(peak, 50) << "camera " << c;
    }
  }
}

TEST(Simulator, NirLampIsABrightConeShapedSpotAndTheDroneIsDark) {
  Scenario s = PresetScenario("calibration-flight");
  s.sensor.noise_sigma = 0;
  s.lights.clear();
  Simulator sim(s, 1);
  std::vector<cv::Mat> img;
  int spots = 0;
  for (int f = 0; f < 30; ++f) {
    const FrameTruth truth = sim.Render(&img);
    for (std::size_t c = 0; c < img.size(); ++c) {
      const CameraTruth& ct = truth.uavs[0].cameras[c];
      if (!ct.visible) continue;
      double max_v;
      cv::Point max_at;
      cv::minMaxLoc(img[c], nullptr, &max_v, nullptr, &max_at);
      // The brightest thing in the dark image is the lamp, at its projection.
      EXPECT_GT(max_v, 150);
      EXPECT_LT((Eigen::Vector2d(max_at.x, max_at.y) - ct.pixel).norm(), 4);
      cv::Mat dark = img[c] > 40;
      EXPECT_LT(cv::countNonZero(dark), 2000);
      ++spots;
    }
  }
  EXPECT_GT(spots, 20);
}

TEST(Simulator, MotionStaysWithinSpeedAndAccelerationBounds) {
  const Scenario s = PresetScenario("swarm");
  std::vector<FrameTruth> truth;
  GenerateObservations(s, 5, &truth);
  const double dt = 1.0 / s.frame_rate;
  for (std::size_t i = 0; i < s.uavs.size(); ++i) {
    for (std::size_t f = 1; f < truth.size(); ++f) {
      const Eigen::Vector3d v = truth[f].uavs[i].state.velocity;
      EXPECT_LE(v.norm(), s.uavs[i].max_speed_mps + 1e-9);
      const Eigen::Vector3d a = (v - truth[f - 1].uavs[i].state.velocity) / dt;
      EXPECT_LE(a.norm(), s.uavs[i].max_accel_mps2 + 1.5);  // + wind gusts
    }
  }
}

TEST(Simulator, WaypointPathsPassTheirWaypoints) {
  json j = TestScenario();
  j["uavs"][0]["path"] = {{"type", "waypoints"},
                          {"points", {{0, 0, 30}, {40, 0, 30}, {40, 40, 35}}},
                          {"speed_mps", 10},
                          {"loop", false}};
  j["duration_s"] = 15;
  std::vector<FrameTruth> truth;
  GenerateObservations(Parse(j), 1, &truth);
  double closest = 1e9;
  for (const FrameTruth& f : truth)
    closest = std::min(closest, (f.uavs[0].state.position - Eigen::Vector3d(40, 0, 30)).norm());
  EXPECT_LT(closest, 6);
  // Stops at the last one.
  EXPECT_LT((truth.back().uavs[0].state.position - Eigen::Vector3d(40, 40, 35)).norm(), 1.5);
  EXPECT_LT(truth.back().uavs[0].state.velocity.norm(), 0.5);
}

TEST(Observations, ExactWhenNoiseFree) {
  json j = TestScenario();
  j["observations"] = {{"noise_sigma_px", 0}, {"miss_probability", 0}, {"clutter_per_frame", 0}};
  std::vector<FrameTruth> truth;
  const auto rows = GenerateObservations(Parse(j), 1, &truth);
  std::size_t expected = 0;
  for (const FrameTruth& f : truth)
    for (const CameraTruth& c : f.uavs[0].cameras) expected += c.visible;
  ASSERT_EQ(rows.size(), expected);
  for (const Observation2d& o : rows) {
    const CameraTruth& ct = truth[o.frame].uavs[0].cameras[o.camera == "c1" ? 0 : 1];
    EXPECT_NEAR(o.x, ct.pixel.x(), 1e-12);
    EXPECT_NEAR(o.y, ct.pixel.y(), 1e-12);
  }
}

TEST(Observations, NoiseMissesAndClutterFollowTheScenario) {
  json j = TestScenario();
  j["duration_s"] = 100;
  j["observations"] = {{"noise_sigma_px", 0.8},
                       {"miss_probability", 0.2},
                       {"clutter_per_frame", 1.5},
                       {"birds", false},
                       {"false_targets", {{{"camera", "c2"}, {"position_px", {50, 60}}}}}};
  std::vector<FrameTruth> truth;
  const Scenario s = Parse(j);
  const auto rows = GenerateObservations(s, 9, &truth);
  double sq = 0;
  int near = 0, far = 0, ft = 0;
  for (const Observation2d& o : rows) {
    const int c = o.camera == "c1" ? 0 : 1;
    const CameraTruth& ct = truth[o.frame].uavs[0].cameras[c];
    ASSERT_TRUE(s.rig.cameras[c].camera.InImage({o.x, o.y}));
    const double d = (Eigen::Vector2d(o.x, o.y) - ct.pixel).norm();
    if ((Eigen::Vector2d(o.x, o.y) - Eigen::Vector2d(50, 60)).norm() < 3 && c == 1) {
      ++ft;
    } else if (d < 4) {
      sq += d * d;
      ++near;
    } else {
      ++far;
    }
  }
  const double frames = static_cast<double>(truth.size());
  EXPECT_NEAR(near / (2 * frames), 0.8, 0.04);       // both cameras see it, 20 % missed
  EXPECT_NEAR(std::sqrt(sq / near / 2), 0.8, 0.06);  // per-axis sigma
  EXPECT_NEAR(far / (2 * frames), 1.5, 0.12);        // clutter per camera per frame
  EXPECT_EQ(ft, static_cast<int>(frames));           // probability 1
}

}  // namespace
}  // namespace skywatch::sim
