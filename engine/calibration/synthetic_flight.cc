#include "engine/calibration/synthetic_flight.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace skywatch {

Camera MakeTestFisheye(double fov_deg) {
  // Equidistant-ish: 80 degrees of field angle at ~490 px from the centre.
  const double f = 340.0;
  return Camera(CameraModelId::kKannalaBrandt, 1024, 1024,
                {f, f * 1.001, 511.3, 512.6, 0.02, -0.004, 0.0008, 0.0, 0.0}, fov_deg);
}

SyntheticFlight MakeSyntheticFlight(const SyntheticFlightOptions& o) {
  if (o.num_cameras < 2) throw std::invalid_argument("SyntheticFlightOptions.num_cameras < 2");
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  SyntheticFlight out;

  // Camera centres.
  std::vector<Eigen::Vector3d> centres;
  for (int attempt = 0; static_cast<int>(centres.size()) < o.num_cameras; ++attempt) {
    if (attempt > 100000) throw std::invalid_argument("SyntheticFlightOptions: no layout found");
    Eigen::Vector3d c;
    if (o.line_spacing_m > 0) {
      c = Eigen::Vector3d(o.line_spacing_m * centres.size(), 2.0 * uni(rng) - 1.0, 1.0 * uni(rng));
    } else {
      const double r = o.max_baseline_m * 0.6 * std::sqrt(uni(rng));
      const double a = 2 * M_PI * uni(rng);
      c = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 2.0 * uni(rng));
      bool ok = true;
      for (const auto& d : centres) {
        const double dist = (c - d).norm();
        ok = ok && dist >= o.min_baseline_m && dist <= o.max_baseline_m;
      }
      if (!ok) continue;
    }
    centres.push_back(c);
  }
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();
  for (const auto& c : centres) middle += c / centres.size();

  for (int i = 0; i < o.num_cameras; ++i) {
    RigCamera rc;
    rc.id = "cam" + std::to_string(i + 1);
    rc.camera = MakeTestFisheye(o.fov_deg);
    // Looking up (camera z = world z) with a random tilt and yaw.
    const double yaw = 2 * M_PI * uni(rng);
    const double tilt = o.max_tilt_deg * M_PI / 180 * uni(rng);
    const double tilt_dir = 2 * M_PI * uni(rng);
    const Eigen::Matrix3d R =
        (Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(tilt_dir), std::sin(tilt_dir), 0)) *
         Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    rc.world_from_cam = Rigid3d{R, centres[i]};
    out.truth.cameras.push_back(rc);
    rc.world_from_cam.reset();
    out.intrinsics.cameras.push_back(rc);
  }
  out.truth_in_reference = out.truth;
  const Rigid3d ref_from_world = out.truth.cameras[0].world_from_cam->Inverse();
  for (auto& rc : out.truth_in_reference.cameras)
    rc.world_from_cam = ref_from_world * *rc.world_from_cam;

  // Lamp path: a sum of slow sinusoids with random phases (covers the sky
  // above the array without jumps).
  double ph[6], w[6];
  for (int k = 0; k < 6; ++k) {
    ph[k] = 2 * M_PI * uni(rng);
    w[k] = 0.05 + 0.1 * uni(rng);
  }
  const double mid_h = 0.5 * (o.min_height_m + o.max_height_m);
  const double amp_h = 0.5 * (o.max_height_m - o.min_height_m);
  const double reach_x =
      o.line_spacing_m > 0 ? 0.5 * o.line_spacing_m * (o.num_cameras - 1) + 10 : o.reach_m;
  for (int f = 0; f < o.num_frames; ++f) {
    const double t = f / o.frame_rate_hz;
    const Eigen::Vector3d lamp =
        middle +
        Eigen::Vector3d(reach_x * std::sin(w[0] * t + ph[0]) * std::cos(w[1] * t + ph[1]),
                        o.reach_m * std::sin(w[2] * t + ph[2]) * std::cos(w[3] * t + ph[3]), 0.0) +
        Eigen::Vector3d(0, 0, mid_h + amp_h * std::sin(w[4] * t + ph[4]));
    out.lamp_in_world.push_back(lamp);
    const bool false_light = uni(rng) < o.false_light_fraction;
    const int false_cam = static_cast<int>(uni(rng) * o.num_cameras) % o.num_cameras;
    for (int c = 0; c < o.num_cameras; ++c) {
      const RigCamera& rc = out.truth.cameras[c];
      const Camera& cam = rc.camera;
      auto random_pixel = [&] {
        // Inside the image circle (where real lights can appear).
        while (true) {
          const Eigen::Vector2d px(uni(rng) * cam.width() - 0.5, uni(rng) * cam.height() - 0.5);
          const auto b = cam.CamFromImg(px);
          if (b && Camera::FieldAngle(*b) < cam.MaxFieldAngle()) return px;
        }
      };
      Eigen::Vector2d px;
      if (cam.Sees(rc.world_from_cam->Inverse() * lamp, &px)) {
        if (uni(rng) < o.outlier_fraction) {
          px = random_pixel();
        } else {
          px += o.noise_px * Eigen::Vector2d(gauss(rng), gauss(rng));
        }
        if (cam.InImage(px)) out.spots.push_back({f, t, rc.id, px.x(), px.y()});
      }
      if (false_light && c == false_cam) {
        const Eigen::Vector2d q = random_pixel();
        out.spots.push_back({f, t, rc.id, q.x(), q.y()});
      }
    }
  }
  for (int c = 1; c < o.num_cameras; ++c) {
    const double d = (centres[c] - centres[0]).norm();
    const double sign = uni(rng) < 0.5 ? -1.0 : 1.0;
    out.baselines.push_back(
        {out.truth.cameras[0].id, out.truth.cameras[c].id, d + sign * o.baseline_error_m});
  }
  return out;
}

}  // namespace skywatch
