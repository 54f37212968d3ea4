#include "engine/localization/testing/synthetic_scene.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace skywatch::testing {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d Centroid(const Rig& rig) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& cam : rig.cameras) c += cam.world_from_cam->translation;
  return c / static_cast<double>(rig.cameras.size());
}

// Uniform direction inside a cone of half-angle `half` around +z (camera).
Eigen::Vector3d RandomRayInCone(double half, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double cos_theta = 1.0 - u(*rng) * (1.0 - std::cos(half));
  const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  const double phi = 2 * M_PI * u(*rng);
  return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

}  // namespace

Rig MakeFisheyeRig(const SyntheticRigOptions& o, std::uint64_t seed) {
  if (o.num_cameras < 1) throw std::invalid_argument("MakeFisheyeRig: num_cameras < 1");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // Equidistant-like KB lens whose image circle fills the sensor at fov/2.
  const double k1 = 0.01, k2 = -0.002;
  const double half = o.fov_deg * kDeg / 2;
  const double t2 = half * half;
  const double theta_d = half * (1 + k1 * t2 + k2 * t2 * t2);
  const double f = 0.5 * o.image_size_px / theta_d;
  const double c = 0.5 * (o.image_size_px - 1);

  std::vector<Eigen::Vector3d> centers;
  const double radius = 0.5 * o.max_spread_m;
  for (int attempt = 0; static_cast<int>(centers.size()) < o.num_cameras; ++attempt) {
    if (attempt > 100000) throw std::invalid_argument("MakeFisheyeRig: cannot place cameras");
    const double r = radius * std::sqrt(u(rng)), phi = 2 * M_PI * u(rng);
    const Eigen::Vector3d p(r * std::cos(phi), r * std::sin(phi), 2.0 * u(rng));
    bool ok = true;
    for (const auto& q : centers) ok = ok && (p - q).head<2>().norm() >= o.min_spacing_m;
    if (ok) centers.push_back(p);
  }
  Rig rig;
  for (int i = 0; i < o.num_cameras; ++i) {
    RigCamera cam;
    cam.id = "cam" + std::to_string(i + 1);
    cam.camera = Camera(CameraModelId::kKannalaBrandt, o.image_size_px, o.image_size_px,
                        {f, f, c, c, k1, k2, 0.0, 0.0, 0.0}, o.fov_deg);
    const double tilt = o.max_tilt_deg * kDeg * u(rng), tilt_dir = 2 * M_PI * u(rng);
    const double yaw = 2 * M_PI * u(rng);
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_dir), std::sin(tilt_dir), 0)) *
         Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    cam.world_from_cam = Rigid3d{r, centers[i]};  // camera z = world up (tilted)
    rig.cameras.push_back(cam);
  }
  return rig;
}

SyntheticFrame MakeFrame(const Rig& rig, const SyntheticSceneOptions& o, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, o.pixel_sigma_px);
  const int num_cameras = static_cast<int>(rig.cameras.size());
  SyntheticFrame frame;
  frame.candidates.pixels.assign(num_cameras, {});
  frame.sources.assign(num_cameras, {});
  const Eigen::Vector3d centroid = Centroid(rig);
  const int num_targets = std::uniform_int_distribution<int>(o.min_targets, o.max_targets)(*rng);
  auto add = [&](int c, const Eigen::Vector2d& px, int source) {
    frame.candidates.pixels[c].push_back(px);
    frame.sources[c].push_back(source);
  };
  for (int t = 0; t < num_targets; ++t) {
    const double az = 2 * M_PI * u(*rng);
    const double el =
        (o.min_elevation_deg + (o.max_elevation_deg - o.min_elevation_deg) * u(*rng)) * kDeg;
    const double d = o.min_distance_m + (o.max_distance_m - o.min_distance_m) * u(*rng);
    const Eigen::Vector3d x =
        centroid +
        d * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    frame.targets.push_back(x);
    frame.detected_in.emplace_back();
    for (int c = 0; c < num_cameras; ++c) {
      const RigCamera& cam = rig.cameras[c];
      Eigen::Vector2d px;
      if (!cam.camera.Sees(cam.world_from_cam->Inverse() * x, &px)) continue;
      const double miss = u(*rng);
      const Eigen::Vector2d noisy = px + Eigen::Vector2d(noise(*rng), noise(*rng));
      if (miss < o.miss_probability || !cam.camera.InImage(noisy)) continue;
      add(c, noisy, t);
      frame.detected_in.back().push_back(c);
    }
  }
  for (int c = 0; c < num_cameras; ++c) {
    const Camera& camera = rig.cameras[c].camera;
    for (int k = 0; k < o.clutter_per_camera; ++k) {
      Eigen::Vector2d px;
      if (camera.Sees(RandomRayInCone(camera.MaxFieldAngle(), rng), &px)) add(c, px, kClutter);
    }
  }
  if (o.bird && num_cameras > 0) {
    const int c = std::uniform_int_distribution<int>(0, num_cameras - 1)(*rng);
    const Camera& camera = rig.cameras[c].camera;
    Eigen::Vector2d px;
    if (camera.Sees(RandomRayInCone(0.8 * camera.MaxFieldAngle(), rng), &px)) add(c, px, kBird);
  }
  // Shuffle each camera's list so the order carries no information.
  for (int c = 0; c < num_cameras; ++c) {
    std::vector<int> order(frame.candidates.pixels[c].size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), *rng);
    std::vector<Eigen::Vector2d> px;
    std::vector<int> src;
    for (int i : order) {
      px.push_back(frame.candidates.pixels[c][i]);
      src.push_back(frame.sources[c][i]);
    }
    frame.candidates.pixels[c] = std::move(px);
    frame.sources[c] = std::move(src);
  }
  return frame;
}

}  // namespace skywatch::testing
