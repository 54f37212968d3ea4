// Self-calibration on real data (../shared/data/real/drone-tracking-datasets,
// CC BY-NC-SA 4.0, read in place, never copied): a drone flown past four
// consumer cameras; its labelled centre plays the lamp. Given the cameras'
// pinhole_radtan intrinsics and one baseline taken from the derived camera
// centres, the four poses are self-calibrated, aligned to the RTK frame by a
// similarity (Umeyama on the triangulated trajectory), and compared with the
// derived camera centres and the RTK track.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/calibration/extrinsic_calibration.h"

namespace skywatch {
namespace {

const std::string kRoot = std::string(SKYWATCH_SHARED_DIR) + "/data/real/drone-tracking-datasets/";

struct Dataset {
  Rig rig;
  std::vector<Eigen::Vector3d> centres_world;  // derived from RTK
  std::vector<Observation2d> spots;
  std::map<FrameIndex, Eigen::Vector3d> gt;  // 10 Hz grid
};

Dataset Load(const std::string& name) {
  Dataset d;
  std::ifstream jf(kRoot + name + "/derived/cameras_from_rtk.json");
  const auto j = nlohmann::json::parse(jf);
  for (const auto& c : j["cameras"]) {
    const auto& K = c["K"];
    std::vector<double> dist = c["dist_k1k2p1p2k3"].get<std::vector<double>>();
    dist.resize(5, 0.0);
    RigCamera rc;
    rc.id = "cam" + std::to_string(c["cam"].get<int>());
    rc.camera =
        Camera(CameraModelId::kPinholeRadTan, c["image_size"][0], c["image_size"][1],
               {K[0][0], K[1][1], K[0][2], K[1][2], dist[0], dist[1], dist[2], dist[3], dist[4]});
    d.rig.cameras.push_back(rc);
    const auto cw = c["center_world"];
    d.centres_world.emplace_back(cw[0], cw[1], cw[2]);
  }
  auto frame_of = [](double t) { return static_cast<FrameIndex>(std::llround(t * 10)); };
  std::ifstream sf(kRoot + name + "/derived/synced_detections_10hz.txt");
  std::string line;
  while (std::getline(sf, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    double t, x, y;
    int cam;
    is >> t >> cam >> x >> y;
    d.spots.push_back({frame_of(t), t, "cam" + std::to_string(cam), x, y});
  }
  std::ifstream gf(kRoot + name + "/derived/gt_10hz.txt");
  while (std::getline(gf, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    double t, x, y, z;
    is >> t >> x >> y >> z;
    d.gt[frame_of(t)] = Eigen::Vector3d(x, y, z);
  }
  return d;
}

void CheckDataset(const std::string& name) {
  if (!std::filesystem::exists(kRoot + name)) GTEST_SKIP() << "no " << kRoot << name;
  const Dataset d = Load(name);
  ASSERT_EQ(d.rig.cameras.size(), 4u);
  // One measured baseline: cam0-cam1 from the derived centres.
  const double b01 = (d.centres_world[0] - d.centres_world[1]).norm();
  ExtrinsicOptions opt;
  opt.inlier_threshold_px = 6.0;  // manual labels, rolling shutter, 10 Hz resampling
  opt.loss_scale_px = 2.0;
  const ExtrinsicResult r = CalibrateExtrinsics(d.rig, d.spots, {{"cam0", "cam1", b01}}, opt);
  for (const auto& c : r.cameras) {
    ASSERT_TRUE(c.calibrated) << name << " " << c.id << ": " << c.status;
  }
  // Similarity from the calibrated frame to RTK, on the trajectory.
  std::vector<Eigen::Vector3d> src, dst;
  for (const auto& p : r.points) {
    const auto it = d.gt.find(p.frame);
    if (it == d.gt.end()) continue;
    src.emplace_back(p.x, p.y, p.z);
    dst.push_back(it->second);
  }
  ASSERT_GT(src.size(), 500u);
  Eigen::Matrix3Xd S(3, src.size()), D(3, dst.size());
  for (std::size_t i = 0; i < src.size(); ++i) {
    S.col(i) = src[i];
    D.col(i) = dst[i];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(S, D, true);
  auto to_rtk = [&](const Eigen::Vector3d& x) {
    return Eigen::Vector3d((T * x.homogeneous()).head<3>());
  };
  std::vector<double> err;
  for (std::size_t i = 0; i < src.size(); ++i) err.push_back((to_rtk(src[i]) - dst[i]).norm());
  std::sort(err.begin(), err.end());
  const double median = err[err.size() / 2];
  const double scale = T.block<3, 3>(0, 0).col(0).norm();
  std::printf("%s: %zu points, median 3D error %.3f m, p90 %.3f m, similarity scale %.4f\n",
              name.c_str(), err.size(), median, err[err.size() * 9 / 10], scale);
  for (std::size_t c = 0; c < 4; ++c) {
    const Eigen::Vector3d centre = to_rtk(r.rig.cameras[c].world_from_cam->translation);
    const double e = (centre - d.centres_world[c]).norm();
    std::printf("  %s: centre error %.3f m, reprojection RMS %.2f px, inliers %d/%d\n",
                r.cameras[c].id.c_str(), e, r.cameras[c].reproj_rms_px, r.cameras[c].inliers,
                r.cameras[c].num_spots);
    EXPECT_LT(e, 0.5) << name << " " << r.cameras[c].id;
  }
  EXPECT_LE(median, 0.3) << name;
  // The baseline scale alone (before the similarity) is already metric.
  EXPECT_NEAR(scale, 1.0, 0.05);
}

TEST(RealDroneData, Dataset1SelfCalibrates) { CheckDataset("dataset1"); }
TEST(RealDroneData, Dataset2SelfCalibrates) { CheckDataset("dataset2"); }

}  // namespace
}  // namespace skywatch
