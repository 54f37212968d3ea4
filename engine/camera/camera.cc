#include "engine/camera/camera.h"

#include <ceres/jet.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace skywatch {
namespace {

template <typename T>
bool Dispatch(CameraModelId model, const T* params, const T* ray, T* uv) {
  switch (model) {
    case CameraModelId::kPinhole:
      return PinholeModel::ImgFromCam(params, ray, uv);
    case CameraModelId::kPinholeRadTan:
      return PinholeRadTanModel::ImgFromCam(params, ray, uv);
    case CameraModelId::kKannalaBrandt:
      return KannalaBrandtModel::ImgFromCam(params, ray, uv);
  }
  return false;
}

}  // namespace

Camera::Camera(CameraModelId model, int width, int height, std::vector<double> params,
               std::optional<double> fov_deg)
    : model_(model), width_(width), height_(height), params_(std::move(params)), fov_deg_(fov_deg) {
  const int n = CameraModelNumParams(model_);
  if (static_cast<int>(params_.size()) != n) {
    throw std::invalid_argument(std::string(CameraModelName(model_)) + " needs " +
                                std::to_string(n) + " parameters, got " +
                                std::to_string(params_.size()));
  }
  for (double p : params_) {
    if (!std::isfinite(p)) throw std::invalid_argument("camera parameters must be finite");
  }
  if (!(params_[0] > 0) || !(params_[1] > 0))
    throw std::invalid_argument("fx and fy must be positive");
  if (width_ <= 0 || height_ <= 0)
    throw std::invalid_argument("image width and height must be positive");
  if (fov_deg_ && !(*fov_deg_ > 0 && *fov_deg_ <= 360))
    throw std::invalid_argument("fov_deg must be in (0, 360]");

  double model_limit = M_PI / 2;
  if (model_ == CameraModelId::kKannalaBrandt) {
    valid_theta_ = KannalaBrandtModel::ValidTheta(params_.data());
    model_limit = valid_theta_;
  }
  max_field_angle_ = model_limit;
  if (fov_deg_) max_field_angle_ = std::min(model_limit, *fov_deg_ * M_PI / 360.0);
}

std::optional<Eigen::Vector2d> Camera::ImgFromCam(const Eigen::Vector3d& ray) const {
  Eigen::Vector2d uv;
  if (model_ == CameraModelId::kKannalaBrandt && FieldAngle(ray) > valid_theta_)
    return std::nullopt;
  if (!Dispatch(model_, params_.data(), ray.data(), uv.data())) return std::nullopt;
  return uv;
}

std::optional<Eigen::Vector2d> Camera::ImgFromCam(const Eigen::Vector3d& ray,
                                                  Eigen::Matrix<double, 2, 3>* jacobian) const {
  using Jet = ceres::Jet<double, 3>;
  if (model_ == CameraModelId::kKannalaBrandt && FieldAngle(ray) > valid_theta_)
    return std::nullopt;
  Jet ray_j[3], uv_j[2];
  std::vector<Jet> params_j(params_.size());
  for (int i = 0; i < 3; ++i) ray_j[i] = Jet(ray[i], i);
  for (std::size_t i = 0; i < params_.size(); ++i) params_j[i] = Jet(params_[i]);
  if (!Dispatch(model_, params_j.data(), ray_j, uv_j)) return std::nullopt;
  if (jacobian) {
    for (int r = 0; r < 2; ++r) jacobian->row(r) = uv_j[r].v.transpose();
  }
  return Eigen::Vector2d(uv_j[0].a, uv_j[1].a);
}

std::optional<Eigen::Vector3d> Camera::CamFromImg(const Eigen::Vector2d& pixel) const {
  if (!pixel.allFinite()) return std::nullopt;
  Eigen::Vector3d b;
  bool ok = false;
  switch (model_) {
    case CameraModelId::kPinhole:
      ok = PinholeModel::CamFromImg(params_.data(), pixel.x(), pixel.y(), b.data());
      break;
    case CameraModelId::kPinholeRadTan:
      ok = PinholeRadTanModel::CamFromImg(params_.data(), pixel.x(), pixel.y(), b.data());
      break;
    case CameraModelId::kKannalaBrandt:
      ok = KannalaBrandtModel::CamFromImg(params_.data(), pixel.x(), pixel.y(), b.data(),
                                          valid_theta_);
      break;
  }
  if (!ok) return std::nullopt;
  return b;
}

double Camera::FieldAngle(const Eigen::Vector3d& ray) {
  return std::atan2(ray.head<2>().norm(), ray.z());
}

bool Camera::InFieldOfView(const Eigen::Vector3d& ray) const {
  return FieldAngle(ray) <= max_field_angle_;
}

bool Camera::InImage(const Eigen::Vector2d& px) const {
  return px.x() >= -0.5 && px.y() >= -0.5 && px.x() < width_ - 0.5 && px.y() < height_ - 0.5;
}

bool Camera::Sees(const Eigen::Vector3d& ray, Eigen::Vector2d* pixel) const {
  if (!InFieldOfView(ray)) return false;
  const auto uv = ImgFromCam(ray);
  if (!uv || !InImage(*uv)) return false;
  if (pixel) *pixel = *uv;
  return true;
}

double Camera::PixelAngle() const { return 2.0 / (params_[0] + params_[1]); }

}  // namespace skywatch
