#pragma once
// A simulation scenario: the rig, the sensor, the objects in the airspace,
// the weather and the observation-mode error model. docs/simulator.md
// documents the JSON format key by key; ScenarioFromJson validates strictly
// (unknown keys, wrong types and non-finite numbers are errors naming the
// JSON path).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "engine/camera/rig.h"

namespace skywatch::sim {

enum class PathType { kWaypoints, kHover, kLawnmower, kRandom, kOrbit };

struct PathSpec {
  PathType type = PathType::kHover;
  // Waypoints (a lawn-mower pattern is expanded into waypoints when parsed).
  std::vector<Eigen::Vector3d> points;
  bool loop = true;
  double speed_mps = 8.0;
  // Hover: the point held and the amplitude of the wind-driven drift.
  Eigen::Vector3d position = Eigen::Vector3d(0, 0, 30);
  double drift_m = 0.3;
  // Random: targets drawn uniformly in center +- half_extent.
  Eigen::Vector3d center = Eigen::Vector3d(0, 0, 40);
  Eigen::Vector3d half_extent = Eigen::Vector3d(40, 40, 10);
  // Orbit: circles `center` (also used by random) at radius_m, starting at
  // compass bearing start_deg from the centre.
  double radius_m = 20;
  bool clockwise = false;
  double start_deg = 0;
};

// A near-infrared lamp under a UAV (calibration flights, mode "nir").
struct LampSpec {
  double peak = 600;                // grey level at the spot centre before saturation at 255
  double beam_half_angle_deg = 60;  // Gaussian beam: 1 sigma of the emission angle
  double spot_radius_m = 0.25;      // radius of the glow in the scene (bloom included)
  double min_spot_radius_px = 3;    // far away the spot does not shrink below this
  bool cone_profile = true;  // energy falls linearly to the rim (seed, Fig. 6), else Gaussian
};

struct UavSpec {
  std::string id;
  double wheelbase_m = 0.65;                                 // motor-to-motor diagonal
  Eigen::Vector3d colour_rgb = Eigen::Vector3d(40, 40, 45);  // as seen against the sky
  double rotor_flicker = 0.5;                                // 0..1 modulation of rotor discs
  double max_speed_mps = 18;
  double max_accel_mps2 = 4;
  PathSpec path;
  std::optional<LampSpec> lamp;
};

// Flapping and gliding: the bird flaps for flap_s, glides (wings held
// spread) for glide_s, and again; offset_s shifts the cycle. glide_s = 0:
// always flapping (the default).
struct GlideSpec {
  double flap_s = 1;
  double glide_s = 0;
  double offset_s = 0;
};

struct BirdSpec {
  std::string id;
  double wingspan_m = 0.5;
  Eigen::Vector3d colour_rgb = Eigen::Vector3d(30, 30, 30);
  double flap_hz = 4;
  double max_speed_mps = 15;
  double max_accel_mps2 = 8;
  PathSpec path;
  // Wing-beat phase (radians); unset: the bird's index in the list.
  std::optional<double> flap_phase;
  // 0..1: how much the wings' opacity drops when they are edge-on (up or
  // down) against spread, so the blob's brightness beats with the wings.
  double wingbeat_brightness = 0;
  GlideSpec glide;
  // Flock member ("flock" in the file is expanded when parsed into members
  // "<id>-1" .. "<id>-n"; member 1 flies the path): index of the bird this one
  // follows in Scenario::birds, its place in the leader's frame (forward,
  // left, up, metres) and the amplitude of its slow wander about it.
  int follows = -1;
  Eigen::Vector3d formation_m = Eigen::Vector3d::Zero();
  double wander_m = 0;
};

// An insect flying close to one camera's lens: large and fast in that
// camera's image, erratic; at the other cameras (metres away) it is below a
// pixel, and they do not draw or report it.
struct InsectSpec {
  std::string id;
  CameraId camera;
  int camera_index = 0;
  double size_m = 0.015;  // body length; the wing blur is about as wide
  Eigen::Vector3d colour_rgb = Eigen::Vector3d(25, 22, 20);
  double min_distance_m = 0.3, max_distance_m = 1.2;  // from the lens
  double cone_deg = 45;                               // largest angle from the optical axis
  double speed_mps = 1.5;                             // RMS speed
  double turn_s = 0.15;                               // time constant of its changes of velocity
};

// An aircraft: a straight line, high and fast (small angular speed).
struct AircraftSpec {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d(0, 0, 3000);  // at t = 0; z is the altitude
  double heading_deg = 0;                                  // clockwise from north
  double speed_mps = 70;
  double climb_mps = 0;
  double length_m = 38;
  double wingspan_m = 36;
  Eigen::Vector3d colour_rgb = Eigen::Vector3d(90, 90, 100);
};

struct LightSpec {
  std::string id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double intensity = 255;  // peak grey level added (saturates at 255)
  double radius_m = 0.3;
  double min_radius_px = 1.0;
  double blink_hz = 0;  // 0: steady
};

struct SkySpec {
  Eigen::Vector3d zenith_rgb = Eigen::Vector3d(120, 160, 215);
  Eigen::Vector3d horizon_rgb = Eigen::Vector3d(200, 215, 230);
};

struct CloudSpec {
  double cover = 0;  // fraction of the sky covered, 0 = clear
  double altitude_m = 1500;
  Eigen::Vector2d velocity_mps = Eigen::Vector2d(6, 2);
  double scale_m = 500;  // typical cloud size
  double opacity = 0.85;
  Eigen::Vector3d colour_rgb = Eigen::Vector3d(235, 235, 240);
  double update_period_s = 0.5;  // every pixel's cloud value is refreshed this often
};

struct SunSpec {
  bool enabled = false;
  double azimuth_deg = 135;  // clockwise from north
  double elevation_deg = 45;
  double glare = 0.5;  // 0..1
};

struct IlluminationSpec {
  double amplitude = 0;  // relative, gain = 1 + amplitude * sin(2 pi t / period)
  double period_s = 60;
};

enum class Precipitation { kNone, kRain, kSnow };
struct PrecipitationSpec {
  Precipitation kind = Precipitation::kNone;
  double drops_per_frame = 0;  // per camera
};

struct SensorSpec {
  double noise_sigma = 2.0;  // grey levels
  double exposure_s = 0.004;
  double psf_sigma_px = 0.6;
  int channels = 1;  // 1: mono, 3: BGR
  bool motion_blur = true;
  double vignetting = 0.25;  // relative darkening at the edge of the field
  double black_level = 6;    // outside the image circle
};

struct FalseTargetSpec {
  CameraId camera;
  Eigen::Vector2d position_px = Eigen::Vector2d::Zero();
  double jitter_px = 0.5;
  double probability = 1.0;  // per frame
};

// Observation mode: what a detector would report, without images.
struct ObservationSpec {
  double noise_sigma_px = 0.3;
  double miss_probability = 0.02;
  double clutter_per_frame = 0.2;  // per camera, Poisson, uniform in the image circle
  bool birds = true;               // birds are seen by the cameras that see them
  bool insects = true;             // insects by their camera
  bool aircraft = true;            // aircraft by the cameras that see them
  std::vector<FalseTargetSpec> false_targets;
};

enum class Mode { kVisible, kNir };

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 10;
  double frame_rate = 25;
  Mode mode = Mode::kVisible;
  SensorSpec sensor;
  Rig rig;  // every camera has a pose
  std::vector<UavSpec> uavs;
  std::vector<BirdSpec> birds;
  std::vector<InsectSpec> insects;
  std::vector<AircraftSpec> aircraft;
  std::vector<LightSpec> lights;
  SkySpec sky;
  CloudSpec clouds;
  SunSpec sun;
  IlluminationSpec illumination;
  PrecipitationSpec precipitation;
  ObservationSpec observations;

  long NumFrames() const;
};

// `source` names the text in errors. Throws InputError.
Scenario ScenarioFromJson(const std::string& json_text, const std::string& source);
Scenario ReadScenario(const std::string& path);

// Rotation of a camera on the ground looking up, tilted by `tilt_deg` from
// the zenith towards `tilt_azimuth_deg` (clockwise from north) and rolled
// about its optical axis. Untilted: camera x = east, y = north, z = up.
Eigen::Matrix3d LookUpRotation(double tilt_deg, double tilt_azimuth_deg, double roll_deg);

}  // namespace skywatch::sim
