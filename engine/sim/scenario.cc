#include "engine/sim/scenario.h"

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "engine/core/atomic_file.h"
#include "engine/core/error.h"
#include "engine/io/rig_io.h"
#include "engine/io/strict_json.h"

namespace skywatch::sim {
namespace {

using io::FailAt;
using io::IndexPath;
using io::NumberAt;
using io::ParseJsonWithPaths;
using io::StrictObject;
using nlohmann::json;

constexpr double kBig = 1e6;

void CheckId(StrictObject& o, const std::string& key, const std::string& id) {
  if (id.empty() || id.find_first_of(",\n\r\" =") != std::string::npos)
    o.Fail(key, "id must be non-empty and contain no comma, space, '=' or quote");
}

std::vector<Eigen::Vector3d> Points(StrictObject& o, const std::string& key) {
  const json& a = o.Array(key);
  if (a.empty()) o.Fail(key, "needs at least one point");
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string p = IndexPath(o.ChildPath(key), i);
    if (!a[i].is_array() || a[i].size() != 3) FailAt(o.source(), p, "expected [x, y, z]");
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = NumberAt(a[i][k], IndexPath(p, k), o.source());
    pts.push_back(v);
  }
  return pts;
}

// Boustrophedon over a rectangle at one altitude.
std::vector<Eigen::Vector3d> LawnMower(const Eigen::Vector2d& corner, const Eigen::Vector2d& size,
                                       double spacing, double altitude) {
  std::vector<Eigen::Vector3d> pts;
  const int lanes = std::max(1, static_cast<int>(std::floor(size.x() / spacing + 1e-9)) + 1);
  for (int i = 0; i < lanes; ++i) {
    const double x = corner.x() + std::min(size.x(), i * spacing);
    const double y0 = corner.y() + ((i % 2) ? size.y() : 0.0);
    const double y1 = corner.y() + ((i % 2) ? 0.0 : size.y());
    pts.emplace_back(x, y0, altitude);
    pts.emplace_back(x, y1, altitude);
  }
  return pts;
}

PathSpec ParsePath(StrictObject o) {
  PathSpec p;
  const std::string type = o.String("type");
  if (type == "waypoints") {
    p.type = PathType::kWaypoints;
    p.points = Points(o, "points");
    p.loop = o.Bool("loop", true);
    p.speed_mps = o.Number("speed_mps", 8, 0.1, 60);
  } else if (type == "hover") {
    p.type = PathType::kHover;
    p.position = o.Vec3("position");
    p.drift_m = o.Number("drift_m", 0.3, 0, 20);
  } else if (type == "lawnmower") {
    p.type = PathType::kLawnmower;
    const Eigen::Vector2d corner = o.Vec2("corner", Eigen::Vector2d(-30, -30));
    const Eigen::Vector2d size = o.Vec2("size", Eigen::Vector2d(60, 60));
    if (!(size.x() > 0 && size.y() > 0)) o.Fail("size", "both sides must be positive");
    const double spacing = o.Number("spacing_m", 10, 0.5, 1000);
    const double altitude = o.Number("altitude_m", 30, 0.5, 5000);
    p.points = LawnMower(corner, size, spacing, altitude);
    p.loop = o.Bool("loop", true);
    p.speed_mps = o.Number("speed_mps", 6, 0.1, 60);
  } else if (type == "random") {
    p.type = PathType::kRandom;
    p.center = o.Vec3("center");
    p.half_extent = o.Vec3("half_extent", Eigen::Vector3d(40, 40, 10));
    if ((p.half_extent.array() < 0).any()) o.Fail("half_extent", "must be non-negative");
    p.speed_mps = o.Number("speed_mps", 8, 0.1, 60);
  } else if (type == "orbit") {
    p.type = PathType::kOrbit;
    p.center = o.Vec3("center");
    p.radius_m = o.Number("radius_m", p.radius_m, 0.5, 1e4);
    p.speed_mps = o.Number("speed_mps", 8, 0.1, 60);
    p.clockwise = o.Bool("clockwise", p.clockwise);
    p.start_deg = o.Number("start_deg", p.start_deg, -360, 360);
  } else {
    o.Fail("type", "unknown path type '" + type + "' (waypoints, hover, lawnmower, random, orbit)");
  }
  o.Done();
  return p;
}

LampSpec ParseLamp(StrictObject o) {
  LampSpec l;
  l.peak = o.Number("peak", l.peak, 1, 1e5);
  l.beam_half_angle_deg = o.Number("beam_half_angle_deg", l.beam_half_angle_deg, 1, 180);
  l.spot_radius_m = o.Number("spot_radius_m", l.spot_radius_m, 0.001, 10);
  l.min_spot_radius_px = o.Number("min_spot_radius_px", l.min_spot_radius_px, 0.3, 100);
  const std::string profile = o.String("profile", "cone");
  if (profile != "cone" && profile != "gaussian") o.Fail("profile", "expected cone or gaussian");
  l.cone_profile = profile == "cone";
  o.Done();
  return l;
}

UavSpec ParseUav(StrictObject o) {
  UavSpec u;
  u.id = o.String("id");
  CheckId(o, "id", u.id);
  u.wheelbase_m = o.Number("wheelbase_mm", 650, 50, 5000) * 1e-3;
  u.colour_rgb = o.Colour("colour", u.colour_rgb);
  u.rotor_flicker = o.Number("rotor_flicker", u.rotor_flicker, 0, 1);
  u.max_speed_mps = o.Number("max_speed_mps", u.max_speed_mps, 0.1, 80);
  u.max_accel_mps2 = o.Number("max_accel_mps2", u.max_accel_mps2, 0.1, 50);
  u.path = ParsePath(o.Object("path"));
  if (o.Has("lamp")) u.lamp = ParseLamp(o.Object("lamp"));
  o.Done();
  return u;
}

// A bird entry of the file: one bird, or a flock of `flock_count`.
struct ParsedBird {
  std::string id;
  BirdSpec bird;
  int flock_count = 0;
  double flock_spacing_m = 2;
  std::string path;  // JSON path, for errors after expansion
};

ParsedBird ParseBird(StrictObject o) {
  ParsedBird p;
  p.path = o.path();
  BirdSpec& b = p.bird;
  b.id = o.String("id");
  CheckId(o, "id", b.id);
  p.id = b.id;
  b.wingspan_m = o.Number("wingspan_m", b.wingspan_m, 0.05, 3);
  b.colour_rgb = o.Colour("colour", b.colour_rgb);
  b.flap_hz = o.Number("flap_hz", b.flap_hz, 0, 30);
  b.max_speed_mps = o.Number("max_speed_mps", b.max_speed_mps, 0.1, 40);
  b.max_accel_mps2 = o.Number("max_accel_mps2", b.max_accel_mps2, 0.1, 50);
  b.path = ParsePath(o.Object("path"));
  if (o.Has("flap_phase_deg")) b.flap_phase = o.Number("flap_phase_deg", 0, -360, 360) * M_PI / 180;
  b.wingbeat_brightness = o.Number("wingbeat_brightness", b.wingbeat_brightness, 0, 1);
  if (o.Has("glide")) {
    StrictObject g = o.Object("glide");
    b.glide.flap_s = g.Number("flap_s", b.glide.flap_s, 0.05, 3600);
    b.glide.glide_s = g.Number("glide_s", 2, 0.05, 3600);
    b.glide.offset_s = g.Number("offset_s", 0, -3600, 3600);
    g.Done();
  }
  if (o.Has("flock")) {
    StrictObject f = o.Object("flock");
    p.flock_count = f.Int("count", 0, 2, 50);
    if (!f.Has("count")) f.Fail("", "missing required key 'count'");
    p.flock_spacing_m = f.Number("spacing_m", p.flock_spacing_m, 0.1, 100);
    b.wander_m = f.Number("wander_m", 0.5, 0, 50);
    f.Done();
  }
  o.Done();
  return p;
}

// Flocks become their members: "<id>-1" flies the path, the others follow
// it in a loose V (row r = (k + 1) / 2 back, alternating sides), each with
// its own wing-beat frequency (within +-8 %) and phase, gliding a little
// out of step.
std::vector<BirdSpec> ExpandFlocks(const std::vector<ParsedBird>& parsed,
                                   const std::string& source) {
  std::vector<BirdSpec> out;
  std::set<std::string> ids;
  for (const ParsedBird& p : parsed) {
    const int n = std::max(1, p.flock_count);
    const int leader = static_cast<int>(out.size());
    for (int k = 0; k < n; ++k) {
      BirdSpec b = p.bird;
      if (p.flock_count > 0) {
        b.id = p.id + "-" + std::to_string(k + 1);
        if (k > 0) {
          const int row = (k + 1) / 2;
          const double side = (k % 2) ? 1.0 : -1.0;
          const double s = p.flock_spacing_m;
          b.follows = leader;
          b.formation_m = Eigen::Vector3d(-0.7 * row * s, side * row * s, 0.15 * s * (k % 3 - 1));
          b.flap_hz = p.bird.flap_hz * (1 + 0.08 * std::sin(2.4 * k + 0.5));
          b.flap_phase = p.bird.flap_phase.value_or(leader) + 1.7 * k;
          b.glide.offset_s += 0.2 * k;
        } else {
          b.wander_m = 0;
        }
      }
      if (!ids.insert(b.id).second)
        FailAt(source, p.path + ".id", "duplicate id '" + b.id + "' (flocks expanded)");
      out.push_back(b);
    }
  }
  return out;
}

InsectSpec ParseInsect(StrictObject o, const Rig& rig) {
  InsectSpec in;
  in.id = o.String("id");
  CheckId(o, "id", in.id);
  in.camera = o.String("camera");
  in.camera_index = rig.IndexOf(in.camera);
  if (in.camera_index < 0) o.Fail("camera", "no camera '" + in.camera + "' in rig");
  in.size_m = o.Number("size_m", in.size_m, 0.002, 0.2);
  in.colour_rgb = o.Colour("colour", in.colour_rgb);
  if (o.Has("distance_m")) {
    const auto d = o.Numbers("distance_m", 2, 2);
    if (!(d[0] >= 0.05 && d[0] < d[1] && d[1] <= 20))
      o.Fail("distance_m", "expected [min, max] with 0.05 <= min < max <= 20");
    in.min_distance_m = d[0];
    in.max_distance_m = d[1];
  }
  in.cone_deg = o.Number("cone_deg", in.cone_deg, 1, 85);
  const auto fov = rig.cameras[in.camera_index].camera.fov_deg();
  if (fov && in.cone_deg > 0.5 * *fov) o.Fail("cone_deg", "wider than the camera's field of view");
  in.speed_mps = o.Number("speed_mps", in.speed_mps, 0.01, 20);
  in.turn_s = o.Number("turn_s", in.turn_s, 0.01, 10);
  o.Done();
  return in;
}

AircraftSpec ParseAircraft(StrictObject o) {
  AircraftSpec a;
  a.id = o.String("id");
  CheckId(o, "id", a.id);
  a.position = o.Vec3("position");
  if (a.position.z() < 50) o.Fail("position", "an aircraft flies at least 50 m up");
  a.heading_deg = o.Number("heading_deg", a.heading_deg, -360, 360);
  a.speed_mps = o.Number("speed_mps", a.speed_mps, 1, 400);
  a.climb_mps = o.Number("climb_mps", a.climb_mps, -50, 50);
  a.length_m = o.Number("length_m", a.length_m, 1, 100);
  a.wingspan_m = o.Number("wingspan_m", a.wingspan_m, 1, 100);
  a.colour_rgb = o.Colour("colour", a.colour_rgb);
  o.Done();
  return a;
}

LightSpec ParseLight(StrictObject o) {
  LightSpec l;
  l.id = o.String("id", "");
  l.position = o.Vec3("position");
  l.intensity = o.Number("intensity", l.intensity, 0, 1e5);
  l.radius_m = o.Number("radius_m", l.radius_m, 0.001, 100);
  l.min_radius_px = o.Number("min_radius_px", l.min_radius_px, 0.3, 100);
  l.blink_hz = o.Number("blink_hz", l.blink_hz, 0, 50);
  o.Done();
  return l;
}

RigCamera ParseCamera(StrictObject o) {
  RigCamera rc;
  rc.id = o.String("id");
  CheckId(o, "id", rc.id);
  const std::string model_name = o.String("model");
  CameraModelId model;
  try {
    model = CameraModelFromName(model_name);
  } catch (const std::invalid_argument& e) {
    o.Fail("model", e.what());
  }
  const int width = o.Int("width", 0, 1, 1 << 14);
  const int height = o.Int("height", 0, 1, 1 << 14);
  if (!o.Has("width")) o.Fail("", "missing required key 'width'");
  if (!o.Has("height")) o.Fail("", "missing required key 'height'");
  std::optional<double> fov;
  if (o.Has("fov_deg")) fov = o.Number("fov_deg", 0, 1, 360);
  StrictObject in = o.Object("intrinsics");
  const std::vector<double> params = ReadIntrinsicParams(in, model);
  in.Done();
  try {
    rc.camera = Camera(model, width, height, params, fov);
  } catch (const std::invalid_argument& e) {
    o.Fail("intrinsics", e.what());
  }
  const bool has_pose = o.Has("pose"), has_mount = o.Has("mount");
  if (has_pose == has_mount) o.Fail("", "needs exactly one of 'pose' or 'mount'");
  Rigid3d pose;
  if (has_pose) {
    StrictObject p = o.Object("pose");
    pose.rotation = ReadRotation(p, "R_wc");
    pose.translation = p.Vec3("t_wc");
    p.Done();
  } else {
    StrictObject m = o.Object("mount");
    pose.translation = m.Vec3("position");
    const double tilt = m.Number("tilt_deg", 0, 0, 90);
    const double azimuth = m.Number("tilt_azimuth_deg", 0, -360, 360);
    const double roll = m.Number("roll_deg", 0, -360, 360);
    pose.rotation = LookUpRotation(tilt, azimuth, roll);
    m.Done();
  }
  rc.world_from_cam = pose;
  o.Done();
  return rc;
}

void ParseWeather(StrictObject o, Scenario* s) {
  if (o.Has("sky")) {
    StrictObject k = o.Object("sky");
    s->sky.zenith_rgb = k.Colour("zenith", s->sky.zenith_rgb);
    s->sky.horizon_rgb = k.Colour("horizon", s->sky.horizon_rgb);
    k.Done();
  }
  if (o.Has("clouds")) {
    StrictObject c = o.Object("clouds");
    CloudSpec& cl = s->clouds;
    cl.cover = c.Number("cover", cl.cover, 0, 1);
    cl.altitude_m = c.Number("altitude_m", cl.altitude_m, 50, 20000);
    cl.velocity_mps = c.Vec2("velocity_mps", cl.velocity_mps);
    cl.scale_m = c.Number("scale_m", cl.scale_m, 10, 1e5);
    cl.opacity = c.Number("opacity", cl.opacity, 0, 1);
    cl.colour_rgb = c.Colour("colour", cl.colour_rgb);
    cl.update_period_s = c.Number("update_period_s", cl.update_period_s, 0.01, 60);
    c.Done();
  }
  if (o.Has("sun")) {
    StrictObject c = o.Object("sun");
    s->sun.enabled = true;
    s->sun.azimuth_deg = c.Number("azimuth_deg", s->sun.azimuth_deg, -360, 360);
    s->sun.elevation_deg = c.Number("elevation_deg", s->sun.elevation_deg, -90, 90);
    s->sun.glare = c.Number("glare", s->sun.glare, 0, 1);
    c.Done();
  }
  if (o.Has("illumination")) {
    StrictObject c = o.Object("illumination");
    s->illumination.amplitude = c.Number("amplitude", 0.1, 0, 0.9);
    s->illumination.period_s = c.Number("period_s", 60, 0.1, 1e6);
    c.Done();
  }
  if (o.Has("precipitation")) {
    StrictObject c = o.Object("precipitation");
    const std::string kind = c.String("kind");
    if (kind == "none") {
      s->precipitation.kind = Precipitation::kNone;
    } else if (kind == "rain") {
      s->precipitation.kind = Precipitation::kRain;
    } else if (kind == "snow") {
      s->precipitation.kind = Precipitation::kSnow;
    } else {
      c.Fail("kind", "expected none, rain or snow");
    }
    s->precipitation.drops_per_frame = c.Number("drops_per_frame", 40, 0, 5000);
    c.Done();
  }
  o.Done();
}

void ParseObservations(StrictObject o, Scenario* s) {
  ObservationSpec& ob = s->observations;
  ob.noise_sigma_px = o.Number("noise_sigma_px", ob.noise_sigma_px, 0, 100);
  ob.miss_probability = o.Number("miss_probability", ob.miss_probability, 0, 1);
  ob.clutter_per_frame = o.Number("clutter_per_frame", ob.clutter_per_frame, 0, 1000);
  ob.birds = o.Bool("birds", ob.birds);
  ob.insects = o.Bool("insects", ob.insects);
  ob.aircraft = o.Bool("aircraft", ob.aircraft);
  if (o.Has("false_targets")) {
    const json& a = o.Array("false_targets");
    for (std::size_t i = 0; i < a.size(); ++i) {
      StrictObject f(a[i], IndexPath(o.ChildPath("false_targets"), i), &o.source());
      FalseTargetSpec ft;
      ft.camera = f.String("camera");
      if (s->rig.IndexOf(ft.camera) < 0) f.Fail("camera", "no camera '" + ft.camera + "' in rig");
      ft.position_px = f.Vec2("position_px", Eigen::Vector2d::Zero());
      if (!f.Has("position_px")) f.Fail("", "missing required key 'position_px'");
      ft.jitter_px = f.Number("jitter_px", ft.jitter_px, 0, 100);
      ft.probability = f.Number("probability", ft.probability, 0, 1);
      f.Done();
      ob.false_targets.push_back(ft);
    }
  }
  o.Done();
}

template <typename T, typename F>
std::vector<T> ParseList(StrictObject& o, const std::string& key, F parse) {
  std::vector<T> out;
  if (!o.Has(key)) return out;
  const json& a = o.Array(key);
  std::set<std::string> ids;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::string path = IndexPath(o.ChildPath(key), i);
    out.push_back(parse(StrictObject(a[i], path, &o.source())));
    const std::string& id = out.back().id;
    if (!id.empty() && !ids.insert(id).second)
      FailAt(o.source(), path + ".id", "duplicate id '" + id + "'");
  }
  return out;
}

}  // namespace

long Scenario::NumFrames() const {
  return std::max(1L, static_cast<long>(std::floor(duration_s * frame_rate + 1e-9)));
}

Eigen::Matrix3d LookUpRotation(double tilt_deg, double tilt_azimuth_deg, double roll_deg) {
  const double a = tilt_azimuth_deg * M_PI / 180.0;
  const Eigen::Vector3d axis(-std::cos(a), std::sin(a), 0.0);  // up x (towards azimuth)
  return (Eigen::AngleAxisd(tilt_deg * M_PI / 180.0, axis) *
          Eigen::AngleAxisd(roll_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()))
      .toRotationMatrix();
}

Scenario ScenarioFromJson(const std::string& text, const std::string& source) {
  const json doc = ParseJsonWithPaths(text, source);
  StrictObject o(doc, "", &source);
  Scenario s;
  if (o.Has("version") && o.Int("version", 1, 1, 1) != 1) o.Fail("version", "unsupported");
  s.name = o.String("name", "");
  s.description = o.String("description", "");
  s.duration_s = o.Number("duration_s", s.duration_s, 0.01, 86400);
  s.frame_rate = o.Number("frame_rate", s.frame_rate, 0.1, 1000);
  const std::string mode = o.String("mode", "visible");
  if (mode == "visible") {
    s.mode = Mode::kVisible;
  } else if (mode == "nir") {
    s.mode = Mode::kNir;
  } else {
    o.Fail("mode", "expected visible or nir");
  }
  if (o.Has("sensor")) {
    StrictObject c = o.Object("sensor");
    SensorSpec& se = s.sensor;
    se.noise_sigma = c.Number("noise_sigma", se.noise_sigma, 0, 100);
    se.exposure_s = c.Number("exposure_s", se.exposure_s, 1e-6, 1.0);
    if (se.exposure_s > 1.0 / s.frame_rate + 1e-12)
      c.Fail("exposure_s", "longer than a frame interval (1 / frame_rate)");
    se.psf_sigma_px = c.Number("psf_sigma_px", se.psf_sigma_px, 0.3, 20);
    se.channels = c.Int("channels", se.channels, 1, 3);
    if (se.channels == 2) c.Fail("channels", "expected 1 (mono) or 3 (BGR)");
    se.motion_blur = c.Bool("motion_blur", se.motion_blur);
    se.vignetting = c.Number("vignetting", se.vignetting, 0, 1);
    se.black_level = c.Number("black_level", se.black_level, 0, 255);
    c.Done();
  }
  {
    StrictObject r = o.Object("rig");
    const json& cams = r.Array("cameras");
    if (cams.empty() || cams.size() > 64) r.Fail("cameras", "expected 1 to 64 cameras");
    std::set<std::string> ids;
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const std::string path = IndexPath(r.ChildPath("cameras"), i);
      s.rig.cameras.push_back(ParseCamera(StrictObject(cams[i], path, &source)));
      if (!ids.insert(s.rig.cameras.back().id).second)
        FailAt(source, path + ".id", "duplicate camera id '" + s.rig.cameras.back().id + "'");
    }
    r.Done();
  }
  // What the renders are, written in rig.json (docs/simulator.md "Outputs"):
  // a visible-light sky, grey (mono-visible) or colour (sensor.channels 3).
  for (RigCamera& camera : s.rig.cameras)
    camera.modality =
        s.sensor.channels == 3 ? ModalityChoice::kVisible : ModalityChoice::kMonoVisible;
  s.uavs = ParseList<UavSpec>(o, "uavs", ParseUav);
  s.birds = ExpandFlocks(ParseList<ParsedBird>(o, "birds", ParseBird), source);
  s.insects =
      ParseList<InsectSpec>(o, "insects", [&](StrictObject i) { return ParseInsect(i, s.rig); });
  s.aircraft = ParseList<AircraftSpec>(o, "aircraft", ParseAircraft);
  s.lights = ParseList<LightSpec>(o, "lights", ParseLight);
  if (o.Has("weather")) ParseWeather(o.Object("weather"), &s);
  if (o.Has("observations")) ParseObservations(o.Object("observations"), &s);
  o.Done();
  return s;
}

Scenario ReadScenario(const std::string& path) {
  return ScenarioFromJson(ReadWholeFile(path), path);
}

}  // namespace skywatch::sim
