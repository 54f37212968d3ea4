#pragma once
// World <-> body frame transforms for recovery guidance (docs/recovery.md).
//
// World: the site frame, right-handed, z up (ENU-like: x east-ish, y
// north-ish; only "z up" is assumed). Body: FRD (x forward, y right, z down),
// the frame of MAVLink's MAV_FRAME_BODY_NED velocity set-points.
// Yaw `psi` is the angle from world +x to the body's forward axis, counter-
// clockwise seen from above (radians).
#include <Eigen/Core>
#include <cmath>

namespace skywatch::guidance {

inline double WrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

// World velocity (z up) -> body FRD velocity for a vehicle at yaw psi.
inline Eigen::Vector3d BodyFromWorldVelocity(const Eigen::Vector3d& v_world, double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * v_world.x() + s * v_world.y(), s * v_world.x() - c * v_world.y(), -v_world.z()};
}

// Inverse of BodyFromWorldVelocity.
inline Eigen::Vector3d WorldFromBodyVelocity(const Eigen::Vector3d& v_body, double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  return {c * v_body.x() + s * v_body.y(), s * v_body.x() - c * v_body.y(), -v_body.z()};
}

// Yaw in the world frame from the vehicle's compass.
//   compass_heading: the magnetometer's heading of the body x axis, clockwise
//                    from magnetic north (radians), as autopilots report it.
//   world_y_heading: heading of the world +y axis, clockwise from north,
//                    measured once at set-up (the seed's theta_North^Yw).
// The body axis is (compass_heading - world_y_heading) clockwise of world
// +y, i.e. pi/2 - that counter-clockwise of world +x.
inline double YawFromCompass(double compass_heading, double world_y_heading) {
  return WrapAngle(M_PI / 2 - (compass_heading - world_y_heading));
}

}  // namespace skywatch::guidance
