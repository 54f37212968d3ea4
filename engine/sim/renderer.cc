#include "engine/sim/renderer.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace skywatch::sim {
namespace {

constexpr int kTexture = 256;  // cloud texture side (power of two: wraps with a mask)
constexpr int kNoisePad = 64;  // the noise bank is this much larger than the image

double SmoothStep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Tileable fractal value noise in [0, 1]: four octaves of bilinearly
// (smoothstep) interpolated random lattices.
cv::Mat MakeCloudTexture(Rng* rng) {
  cv::Mat tex(kTexture, kTexture, CV_32F, cv::Scalar(0));
  double amplitude = 1, total = 0;
  for (int cells = 4; cells <= 32; cells *= 2, amplitude *= 0.5) {
    std::vector<double> lattice(cells * cells);
    for (double& v : lattice) v = rng->Uniform();
    const double step = static_cast<double>(cells) / kTexture;
    for (int y = 0; y < kTexture; ++y) {
      const double fy = y * step;
      const int y0 = static_cast<int>(fy) % cells, y1 = (y0 + 1) % cells;
      const double ty = SmoothStep(0, 1, fy - std::floor(fy));
      float* row = tex.ptr<float>(y);
      for (int x = 0; x < kTexture; ++x) {
        const double fx = x * step;
        const int x0 = static_cast<int>(fx) % cells, x1 = (x0 + 1) % cells;
        const double tx = SmoothStep(0, 1, fx - std::floor(fx));
        const double top = lattice[y0 * cells + x0] * (1 - tx) + lattice[y0 * cells + x1] * tx;
        const double bot = lattice[y1 * cells + x0] * (1 - tx) + lattice[y1 * cells + x1] * tx;
        row[x] += static_cast<float>(amplitude * (top * (1 - ty) + bot * ty));
      }
    }
    total += amplitude;
  }
  tex /= total;
  return tex;
}

float SampleWrapped(const cv::Mat& tex, double u, double v) {
  const double fu = std::floor(u), fv = std::floor(v);
  const int x0 = static_cast<int>(static_cast<long long>(fu) & (kTexture - 1));
  const int y0 = static_cast<int>(static_cast<long long>(fv) & (kTexture - 1));
  const int x1 = (x0 + 1) & (kTexture - 1), y1 = (y0 + 1) & (kTexture - 1);
  const float tx = static_cast<float>(u - fu), ty = static_cast<float>(v - fv);
  const float* r0 = tex.ptr<float>(y0);
  const float* r1 = tex.ptr<float>(y1);
  return (r0[x0] * (1 - tx) + r0[x1] * tx) * (1 - ty) + (r1[x0] * (1 - tx) + r1[x1] * tx) * ty;
}

// Second moments of a uniform flat ellipse with semi-axes a, b (along the
// unit vectors e1, e2) and thickness h along e3: the footprint of drone
// parts, wings, rotor discs.
Eigen::Matrix3d Moments(const Eigen::Vector3d& e1, double a, const Eigen::Vector3d& e2, double b,
                        const Eigen::Vector3d& e3, double h) {
  return 0.25 *
         (a * a * e1 * e1.transpose() + b * b * e2 * e2.transpose() + h * h * e3 * e3.transpose());
}

// Adds isotropic spread until the smaller axis has sigma >= min_sigma.
Eigen::Matrix2d AtLeast(const Eigen::Matrix2d& cov, double min_sigma) {
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()[0];
  const double add = min_sigma * min_sigma - lmin;
  return add > 0 ? Eigen::Matrix2d(cov + add * Eigen::Matrix2d::Identity()) : cov;
}

}  // namespace

double WingOpening(const BirdSpec& b, std::size_t index, double t) {
  double tau = t;
  if (b.glide.glide_s > 0) {
    const double cycle = b.glide.flap_s + b.glide.glide_s;
    tau = std::fmod(t - b.glide.offset_s, cycle);
    if (tau < 0) tau += cycle;
    if (tau >= b.glide.flap_s) return 1;                // gliding: wings held spread
    return std::abs(std::cos(M_PI * b.flap_hz * tau));  // each flapping phase starts spread
  }
  return std::abs(
      std::cos(M_PI * b.flap_hz * tau + b.flap_phase.value_or(static_cast<double>(index))));
}

CameraRenderer::CameraRenderer(const Scenario& scenario, int camera_index, std::uint64_t seed)
    : scenario_(&scenario),
      camera_(&scenario.rig.cameras[camera_index]),
      cam_from_world_(camera_->world_from_cam->Inverse()),
      channels_(scenario.sensor.channels),
      rng_(seed, 3000 + camera_index) {
  const Camera& cam = camera_->camera;
  const int w = cam.width(), h = cam.height();
  const int fc = CV_32FC(channels_);
  sky_.create(h, w, fc);
  glare_ = cv::Mat(h, w, fc, cv::Scalar::all(0));
  vignette_.create(h, w, CV_32F);
  cloud_uv_ = cv::Mat(h, w, CV_32FC3, cv::Scalar::all(0));
  valid_ = cv::Mat(h, w, CV_8U, cv::Scalar(0));

  const Eigen::Matrix3d& world_from_cam_r = camera_->world_from_cam->rotation;
  const Eigen::Vector3d centre = camera_->world_from_cam->translation;
  const SunSpec& sun = scenario.sun;
  const double az = sun.azimuth_deg * M_PI / 180, el = sun.elevation_deg * M_PI / 180;
  const Eigen::Vector3d sun_dir(std::sin(az) * std::cos(el), std::cos(az) * std::cos(el),
                                std::sin(el));
  double sun_rgb[3], ghost_rgb[3], zenith[3], horizon[3], ground[3];
  ToChannels({255, 248, 230}, 1, sun_rgb);
  ToChannels({170, 210, 255}, 1, ghost_rgb);
  ToChannels(scenario.sky.zenith_rgb, 1, zenith);
  ToChannels(scenario.sky.horizon_rgb, 1, horizon);
  ToChannels(scenario.sky.horizon_rgb * 0.45, 1, ground);
  CameraTruth sun_px;
  if (sun.enabled) sun_px = ProjectToCamera(*camera_, centre + sun_dir * 1e7);
  const Eigen::Vector2d ghost =
      2 * Eigen::Vector2d(cam.params()[2], cam.params()[3]) - sun_px.pixel;
  const double ghost_r = 0.05 * w;

  const CloudSpec& cl = scenario.clouds;
  texel_m_ = 4 * cl.scale_m / kTexture;
  const double max_angle = cam.MaxFieldAngle();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const auto b = cam.CamFromImg(Eigen::Vector2d(x, y));
      if (!b || !cam.InFieldOfView(*b)) continue;
      valid_.at<uchar>(y, x) = 1;
      const Eigen::Vector3d d = world_from_cam_r * *b;
      const double fa = Camera::FieldAngle(*b) / max_angle;
      const double v = 1 - scenario.sensor.vignetting * fa * fa;
      vignette_.at<float>(y, x) = static_cast<float>(v);
      const double up = std::sqrt(std::max(0.0, d.z()));
      float* sky = sky_.ptr<float>(y) + x * channels_;
      float* gl = glare_.ptr<float>(y) + x * channels_;
      for (int c = 0; c < channels_; ++c) {
        const double col = d.z() >= 0 ? horizon[c] + (zenith[c] - horizon[c]) * up : ground[c];
        sky[c] = static_cast<float>(v * col);
      }
      if (sun.enabled) {
        const double a = std::acos(std::clamp(d.dot(sun_dir), -1.0, 1.0));
        double g = sun.glare * (std::exp(-a / 0.02) + 0.35 * std::exp(-a / 0.2));
        if (a < 0.0047) g += 2;  // the disc itself saturates
        double gh = 0;
        if (sun_px.visible) {
          const double r = (Eigen::Vector2d(x, y) - ghost).norm() / ghost_r;
          gh = r < 1 ? 0.15 * sun.glare * (1 - r * r) : 0;
        }
        for (int c = 0; c < channels_; ++c)
          gl[c] = static_cast<float>(g * sun_rgb[c] + gh * ghost_rgb[c]);
      }
      if (cl.cover > 0 && d.z() > 0.03) {
        const double s = (cl.altitude_m - centre.z()) / d.z();
        float* uv = cloud_uv_.ptr<float>(y) + 3 * x;
        uv[0] = static_cast<float>((centre.x() + s * d.x()) / texel_m_);
        uv[1] = static_cast<float>((centre.y() + s * d.y()) / texel_m_);
        uv[2] = static_cast<float>(SmoothStep(0.03, 0.2, d.z()));  // fade at the horizon
      }
    }
  }
  if (cl.cover > 0) {
    // The same sky for every camera: the texture comes from the seed only.
    Rng cloud_rng(seed, 77);
    cloud_texture_ = MakeCloudTexture(&cloud_rng);
    std::vector<float> values(cloud_texture_.begin<float>(), cloud_texture_.end<float>());
    const std::size_t k =
        std::min(values.size() - 1, static_cast<std::size_t>((1 - cl.cover) * values.size()));
    std::nth_element(values.begin(), values.begin() + k, values.end());
    cloud_threshold_ = values[k];
  }
  const bool dynamic = cl.cover > 0 || scenario.illumination.amplitude > 0;
  update_stride_ =
      dynamic ? std::max(1, static_cast<int>(std::lround(cl.update_period_s * scenario.frame_rate)))
              : 0;
  background_.create(h, w, CV_8UC(channels_));
  UpdateBackgroundRows(0, 0, 1);

  const double sigma = scenario.sensor.noise_sigma;
  noise_pos_ = cv::Mat(h + kNoisePad, w + kNoisePad, CV_8UC(channels_), cv::Scalar::all(0));
  noise_neg_ = noise_pos_.clone();
  if (sigma > 0) {
    for (int y = 0; y < noise_pos_.rows; ++y) {
      uchar* p = noise_pos_.ptr<uchar>(y);
      uchar* n = noise_neg_.ptr<uchar>(y);
      for (int i = 0; i < noise_pos_.cols * channels_; ++i) {
        const double v = std::clamp(sigma * rng_.Normal(), -255.0, 255.0);
        p[i] = static_cast<uchar>(v > 0 ? std::lround(v) : 0);
        n[i] = static_cast<uchar>(v < 0 ? std::lround(-v) : 0);
      }
    }
  }
}

double CameraRenderer::Gain(double t) const {
  const IlluminationSpec& il = scenario_->illumination;
  return 1 + il.amplitude * std::sin(2 * M_PI * t / il.period_s);
}

void CameraRenderer::ToChannels(const Eigen::Vector3d& rgb, double gain, double* out) const {
  if (channels_ == 1) {
    out[0] = gain * (0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2]);
  } else {
    for (int c = 0; c < 3; ++c) out[c] = gain * rgb[2 - c];
  }
}

void CameraRenderer::UpdateBackgroundRows(double t, int phase, int stride) {
  const CloudSpec& cl = scenario_->clouds;
  const double gain = Gain(t);
  const double du = cl.velocity_mps.x() * t / texel_m_, dv = cl.velocity_mps.y() * t / texel_m_;
  double cloud[3];
  ToChannels(cl.colour_rgb, 1, cloud);
  const float black = static_cast<float>(scenario_->sensor.black_level);
  const bool clouds = cl.cover > 0;
  const float th = cloud_threshold_;
  for (int y = phase; y < background_.rows; y += stride) {
    uchar* out = background_.ptr<uchar>(y);
    const uchar* valid = valid_.ptr<uchar>(y);
    const float* sky = sky_.ptr<float>(y);
    const float* gl = glare_.ptr<float>(y);
    const float* vig = vignette_.ptr<float>(y);
    const float* uv = cloud_uv_.ptr<float>(y);
    for (int x = 0; x < background_.cols; ++x) {
      uchar* o = out + x * channels_;
      if (!valid[x]) {
        for (int c = 0; c < channels_; ++c) o[c] = static_cast<uchar>(black);
        continue;
      }
      float alpha = 0;
      if (clouds && uv[3 * x + 2] > 0) {
        const float dens = SampleWrapped(cloud_texture_, uv[3 * x] - du, uv[3 * x + 1] - dv);
        alpha = static_cast<float>(cl.opacity * uv[3 * x + 2] * SmoothStep(th, th + 0.12, dens));
      }
      for (int c = 0; c < channels_; ++c) {
        const int i = x * channels_ + c;
        const double v =
            gain * (sky[i] * (1 - alpha) + cloud[c] * vig[x] * alpha) + gl[i] * (1 - 0.6 * alpha);
        o[c] = static_cast<uchar>(std::clamp(v + 0.5, 0.0, 255.0));
      }
    }
  }
}

bool CameraRenderer::ProjectFootprint(const Eigen::Vector3d& centre, const Eigen::Matrix3d& moments,
                                      Splat* splat) const {
  const Eigen::Vector3d ray = cam_from_world_ * centre;
  const Camera& cam = camera_->camera;
  if (!cam.InFieldOfView(ray)) return false;
  Eigen::Matrix<double, 2, 3> j;
  const auto px = cam.ImgFromCam(ray, &j);
  if (!px) return false;
  const double margin = 64;
  if (px->x() < -margin || px->y() < -margin || px->x() > cam.width() + margin ||
      px->y() > cam.height() + margin)
    return false;
  const Eigen::Matrix<double, 2, 3> jw = j * cam_from_world_.rotation;
  splat->centre = *px;
  splat->cov = jw * moments * jw.transpose();
  return true;
}

std::vector<Splat> CameraRenderer::UavSplats(std::size_t index, const ObjectState& s,
                                             double t) const {
  std::vector<Splat> out;
  const UavSpec& u = scenario_->uavs[index];
  const SensorSpec& sensor = scenario_->sensor;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (scenario_->mode == Mode::kNir) {
    if (!u.lamp) return out;
    const LampSpec& lamp = *u.lamp;
    Splat sp;
    const double r = lamp.spot_radius_m;
    if (!ProjectFootprint(s.position, 0.25 * r * r * Eigen::Matrix3d::Identity(), &sp)) return out;
    const Eigen::Vector3d to_cam = (camera_->world_from_cam->translation - s.position).normalized();
    const double angle =
        std::acos(std::clamp(-to_cam.z(), -1.0, 1.0));  // from the beam axis (down)
    const double beam = lamp.beam_half_angle_deg * M_PI / 180;
    sp.cov = AtLeast(sp.cov, 0.5 * lamp.min_spot_radius_px);
    sp.profile = lamp.cone_profile ? SplatProfile::kCone : SplatProfile::kGaussian;
    sp.blend = SplatBlend::kAdd;
    sp.alpha = lamp.peak / 255.0 * std::exp(-0.5 * (angle / beam) * (angle / beam));
    for (double& c : sp.colour) c = 255;
    out.push_back(sp);
    return out;
  }
  const double d = u.wheelbase_m;
  const Eigen::Vector3d fwd(std::cos(s.yaw), std::sin(s.yaw), 0), left(-fwd.y(), fwd.x(), 0);
  double colour[3];
  ToChannels(u.colour_rgb, 1, colour);
  struct Part {
    Eigen::Vector3d offset;
    Eigen::Matrix3d moments;
    double alpha;
  };
  std::vector<Part> parts;
  parts.push_back(
      {Eigen::Vector3d::Zero(), Moments(fwd, 0.16 * d, left, 0.11 * d, up, 0.1 * d), 1});
  for (int k = 0; k < 4; ++k) {
    const double beta = s.yaw + M_PI / 4 + k * M_PI / 2;
    const Eigen::Vector3d e(std::cos(beta), std::sin(beta), 0), n(-e.y(), e.x(), 0);
    parts.push_back({e * (0.25 * d), Moments(e, 0.25 * d, n, 0.025 * d, up, 0.025 * d), 1});
    // Rotor discs: mostly transparent while spinning; the blades' position
    // at the exposure makes them flicker from frame to frame.
    const double phase = 2 * M_PI * (93.7 + 11.3 * k) * t + 1.7 * k + static_cast<double>(index);
    const double alpha = 0.3 * (1 - u.rotor_flicker * 0.5 * (1 + std::sin(phase)));
    parts.push_back(
        {e * (0.5 * d) + up * (0.03 * d), Moments(e, 0.27 * d, n, 0.27 * d, up, 0.005 * d), alpha});
  }
  // Motion blur: sub-samples over the exposure, about one per pixel moved.
  const int samples = BlurSamples(s);
  for (int i = 0; i < samples; ++i) {
    const double tau = sensor.exposure_s * ((i + 0.5) / samples - 0.5);
    const Eigen::Vector3d p = s.position + s.velocity * (samples > 1 ? tau : 0.0);
    for (const Part& part : parts) {
      Splat sp;
      if (!ProjectFootprint(p + part.offset, part.moments, &sp)) continue;
      std::copy(colour, colour + 3, sp.colour);
      sp.alpha = part.alpha / samples;
      out.push_back(ResolveSmallSplat(sp, sensor.psf_sigma_px));
    }
  }
  return out;
}

int CameraRenderer::BlurSamples(const ObjectState& s) const {
  const SensorSpec& sensor = scenario_->sensor;
  if (!sensor.motion_blur) return 1;
  const auto a = ProjectToCamera(*camera_, s.position - s.velocity * (0.5 * sensor.exposure_s));
  const auto b = ProjectToCamera(*camera_, s.position + s.velocity * (0.5 * sensor.exposure_s));
  if (!a.projects || !b.projects) return 1;
  return std::clamp(static_cast<int>(std::ceil((b.pixel - a.pixel).norm() / 0.75)), 1, 8);
}

void CameraRenderer::AddBirdSplats(double t, double gain, const std::vector<ObjectState>& birds,
                                   std::vector<Splat>* splats) const {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (std::size_t i = 0; i < birds.size(); ++i) {
    const BirdSpec& b = scenario_->birds[i];
    const ObjectState& s = birds[i];
    const double span = b.wingspan_m;
    const double open = WingOpening(b, i, t);
    const double flap = 0.35 + 0.65 * open;
    // Edge-on wings are thinner and show less of their dark underside.
    const double wing_alpha = 1 - b.wingbeat_brightness * (1 - open);
    const Eigen::Vector3d fwd(std::cos(s.yaw), std::sin(s.yaw), 0), left(-fwd.y(), fwd.x(), 0);
    const double half = 0.25 * span * flap;
    struct Part {
      Eigen::Vector3d centre;
      Eigen::Matrix3d moments;
      double alpha;
    };
    const Part parts[3] = {
        {s.position, Moments(fwd, 0.2 * span, left, 0.05 * span, up, 0.05 * span), 1},
        {s.position + left * half, Moments(left, half, fwd, 0.07 * span, up, 0.01 * span),
         wing_alpha},
        {s.position - left * half, Moments(left, half, fwd, 0.07 * span, up, 0.01 * span),
         wing_alpha}};
    for (const Part& part : parts) {
      Splat sp;
      if (!ProjectFootprint(part.centre, part.moments, &sp)) continue;
      ToChannels(b.colour_rgb, gain, sp.colour);
      sp.alpha = part.alpha;
      splats->push_back(ResolveSmallSplat(sp, scenario_->sensor.psf_sigma_px));
    }
  }
}

void CameraRenderer::AddInsectSplats(double gain, const std::vector<ObjectState>& insects,
                                     std::vector<Splat>* splats) const {
  const SensorSpec& sensor = scenario_->sensor;
  const Camera& cam = camera_->camera;
  // A lens focused far away blurs what is close: blur circle ~ aperture /
  // distance (a 1 mm aperture), as a Gaussian of a quarter of its diameter.
  constexpr double kAperture_m = 0.001;
  for (std::size_t i = 0; i < insects.size(); ++i) {
    const InsectSpec& in = scenario_->insects[i];
    if (&scenario_->rig.cameras[in.camera_index] != camera_) continue;
    const ObjectState& s = insects[i];
    const double dist = (s.position - camera_->world_from_cam->translation).norm();
    const double defocus = 0.25 * kAperture_m / std::max(dist, 0.01) / cam.PixelAngle();
    const Eigen::Vector3d fwd = s.velocity.norm() > 1e-6 ? Eigen::Vector3d(s.velocity.normalized())
                                                         : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d side = fwd.unitOrthogonal(), normal = fwd.cross(side);
    const double len = in.size_m;
    double colour[3];
    ToChannels(in.colour_rgb, gain, colour);
    const int samples = BlurSamples(s);
    for (int k = 0; k < samples; ++k) {
      const double tau = sensor.exposure_s * ((k + 0.5) / samples - 0.5);
      const Eigen::Vector3d p = s.position + s.velocity * (samples > 1 ? tau : 0.0);
      // The body, and the blur of the beating wings (hundreds of Hz: a
      // translucent disc at any exposure).
      const std::pair<Eigen::Matrix3d, double> parts[2] = {
          {Moments(fwd, 0.5 * len, side, 0.2 * len, normal, 0.2 * len), 1.0},
          {Moments(side, 0.7 * len, fwd, 0.4 * len, normal, 0.02 * len), 0.4}};
      for (const auto& part : parts) {
        Splat sp;
        if (!ProjectFootprint(p, part.first, &sp)) continue;
        sp.cov += defocus * defocus * Eigen::Matrix2d::Identity();
        std::copy(colour, colour + 3, sp.colour);
        sp.alpha = part.second / samples;
        splats->push_back(ResolveSmallSplat(sp, sensor.psf_sigma_px));
      }
    }
  }
}

void CameraRenderer::AddAircraftSplats(double gain, const std::vector<ObjectState>& aircraft,
                                       std::vector<Splat>* splats) const {
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (std::size_t i = 0; i < aircraft.size(); ++i) {
    const AircraftSpec& a = scenario_->aircraft[i];
    const ObjectState& s = aircraft[i];
    const Eigen::Vector3d fwd(std::cos(s.yaw), std::sin(s.yaw), 0), left(-fwd.y(), fwd.x(), 0);
    const double l = a.length_m, w = a.wingspan_m;
    // Fuselage, wings (a little forward of the middle) and tailplane.
    const std::pair<Eigen::Vector3d, Eigen::Matrix3d> parts[3] = {
        {s.position, Moments(fwd, 0.5 * l, left, 0.06 * l, up, 0.06 * l)},
        {s.position + fwd * (0.05 * l), Moments(left, 0.5 * w, fwd, 0.09 * w, up, 0.01 * w)},
        {s.position - fwd * (0.43 * l), Moments(left, 0.17 * w, fwd, 0.05 * w, up, 0.01 * w)}};
    for (const auto& part : parts) {
      Splat sp;
      if (!ProjectFootprint(part.first, part.second, &sp)) continue;
      ToChannels(a.colour_rgb, gain, sp.colour);
      splats->push_back(ResolveSmallSplat(sp, scenario_->sensor.psf_sigma_px));
    }
  }
}

void CameraRenderer::AddObjectSplats(double t, const AirspaceState& objects,
                                     std::vector<Splat>* splats) const {
  const double gain = Gain(t);
  for (std::size_t i = 0; i < objects.uavs.size(); ++i) {
    for (Splat& sp : UavSplats(i, objects.uavs[i], t)) {
      if (sp.blend == SplatBlend::kOver)
        for (double& c : sp.colour) c *= gain;
      splats->push_back(sp);
    }
  }
  if (scenario_->mode == Mode::kVisible) {
    AddBirdSplats(t, gain, objects.birds, splats);
    AddInsectSplats(gain, objects.insects, splats);
    AddAircraftSplats(gain, objects.aircraft, splats);
  }
  for (const LightSpec& l : scenario_->lights) {
    if (l.blink_hz > 0 && std::fmod(t * l.blink_hz, 1.0) >= 0.5) continue;
    Splat sp;
    if (!ProjectFootprint(l.position, 0.25 * l.radius_m * l.radius_m * Eigen::Matrix3d::Identity(),
                          &sp))
      continue;
    const double psf = scenario_->sensor.psf_sigma_px;
    sp.cov = AtLeast(sp.cov, 0.5 * l.min_radius_px) + psf * psf * Eigen::Matrix2d::Identity();
    sp.profile = SplatProfile::kGaussian;
    sp.blend = SplatBlend::kAdd;
    sp.alpha = l.intensity / 255.0;
    ToChannels({255, 240, 200}, 1, sp.colour);
    splats->push_back(sp);
  }
}

void CameraRenderer::DrawPrecipitation(double, cv::Mat* image) {
  const PrecipitationSpec& pr = scenario_->precipitation;
  if (pr.kind == Precipitation::kNone || pr.drops_per_frame <= 0) return;
  const bool rain = pr.kind == Precipitation::kRain;
  const Camera& cam = camera_->camera;
  const int n = rng_.Poisson(pr.drops_per_frame);
  double colour[3];
  ToChannels(rain ? Eigen::Vector3d(235, 238, 245) : Eigen::Vector3d(250, 250, 250), 1, colour);
  const Eigen::Vector3d fall =
      rain ? Eigen::Vector3d(1.0, 0.5, -7.5) : Eigen::Vector3d(0.6, 0.3, -1.2);
  // Drops are seen only close to the lens; slow exposure-length streaks.
  const double exposure = std::max(scenario_->sensor.exposure_s, rain ? 0.004 : 0.02);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d px(rng_.Uniform(0, cam.width()), rng_.Uniform(0, cam.height()));
    const double dist = rng_.Uniform(0.3, rain ? 4.0 : 6.0);
    const Eigen::Vector3d jitter(rng_.Normal(), rng_.Normal(), rng_.Normal());
    const auto b = cam.CamFromImg(px);
    if (!b || !cam.InFieldOfView(*b)) continue;
    const Eigen::Vector3d p = *b * dist;
    const Eigen::Vector3d v = cam_from_world_.rotation * (fall + 0.3 * jitter);
    const auto a = cam.ImgFromCam(p - v * (0.5 * exposure));
    const auto e = cam.ImgFromCam(p + v * (0.5 * exposure));
    if (!a || !e) continue;
    const double radius =
        rain ? std::clamp(1.2 / dist, 0.5, 4.0) : std::clamp(3.0 / dist, 0.8, 8.0);
    DrawStreak(*a, *e, radius, colour, rain ? 0.18 : 0.7, image);
  }
}

void CameraRenderer::Render(double t, const AirspaceState& objects, cv::Mat* image) {
  if (update_stride_ > 0 && frame_ > 0)
    UpdateBackgroundRows(t, static_cast<int>(frame_ % update_stride_), update_stride_);
  background_.copyTo(*image);
  std::vector<Splat> splats;
  AddObjectSplats(t, objects, &splats);
  for (const Splat& sp : splats) DrawSplat(sp, image);
  DrawPrecipitation(t, image);
  if (scenario_->sensor.noise_sigma > 0) {
    const int ox = static_cast<int>(rng_.Next() % kNoisePad);
    const int oy = static_cast<int>(rng_.Next() % kNoisePad);
    const cv::Rect roi(ox, oy, image->cols, image->rows);
    cv::add(*image, noise_pos_(roi), *image);
    cv::subtract(*image, noise_neg_(roi), *image);
  }
  ++frame_;
}

}  // namespace skywatch::sim
