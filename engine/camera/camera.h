#pragma once
// A calibrated camera's intrinsics: model, image size, parameters and the
// optional field of view. Pixel <-> bearing conversions go through here; the
// templated model structs in camera_models.h are for Ceres cost functors.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "engine/camera/camera_models.h"

namespace skywatch {

class Camera {
 public:
  Camera() = default;
  // Throws std::invalid_argument on a wrong parameter count, non-finite or
  // non-positive focal lengths, or a non-positive image size.
  Camera(CameraModelId model, int width, int height, std::vector<double> params,
         std::optional<double> fov_deg = std::nullopt);

  CameraModelId model() const { return model_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<double>& params() const { return params_; }
  std::optional<double> fov_deg() const { return fov_deg_; }
  // Half field angle (radians) inside which a ray is visible: fov_deg / 2 if
  // set, else the model's own limit (pi/2 for pinholes, ValidTheta for KB).
  double MaxFieldAngle() const { return max_field_angle_; }

  // Projection of a ray in the camera frame (any length) to raw pixels.
  // nullopt where the model has no projection.
  std::optional<Eigen::Vector2d> ImgFromCam(const Eigen::Vector3d& ray_in_cam) const;
  // Same with the 2x3 Jacobian d(pixel)/d(ray).
  std::optional<Eigen::Vector2d> ImgFromCam(const Eigen::Vector3d& ray_in_cam,
                                            Eigen::Matrix<double, 2, 3>* jacobian) const;
  // Unit bearing of a raw pixel; nullopt outside the model's valid region.
  std::optional<Eigen::Vector3d> CamFromImg(const Eigen::Vector2d& pixel) const;

  // Angle between the ray and the optical axis, radians.
  static double FieldAngle(const Eigen::Vector3d& ray_in_cam);
  bool InFieldOfView(const Eigen::Vector3d& ray_in_cam) const;
  // Inside the image, pixel centres at integers: [-0.5, width-0.5).
  bool InImage(const Eigen::Vector2d& pixel) const;
  // Both of the above and a valid projection; writes the pixel if asked.
  bool Sees(const Eigen::Vector3d& ray_in_cam, Eigen::Vector2d* pixel = nullptr) const;

  // Approximate angular size of one pixel at the image centre (radians),
  // used to convert pixel noise to angles.
  double PixelAngle() const;

 private:
  CameraModelId model_ = CameraModelId::kPinhole;
  int width_ = 0;
  int height_ = 0;
  std::vector<double> params_;
  std::optional<double> fov_deg_;
  double max_field_angle_ = 0.0;
  double valid_theta_ = 0.0;  // KB only: the model's monotonic range
};

}  // namespace skywatch
