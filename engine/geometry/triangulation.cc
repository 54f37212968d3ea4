#include "engine/geometry/triangulation.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace skywatch {
namespace {

// Solves the 3x3 weighted cross-product system; nullopt if ill-conditioned.
std::optional<Eigen::Vector3d> SolveWeighted(const std::vector<Eigen::Vector3d>& centers,
                                             const std::vector<Eigen::Vector3d>& bearings,
                                             const std::vector<double>& weights,
                                             double min_ray_angle) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  double total_weight = 0.0;
  for (std::size_t i = 0; i < centers.size(); ++i) {
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - bearings[i] * bearings[i].transpose();
    a += weights[i] * p;
    rhs += weights[i] * (p * centers[i]);
    total_weight += weights[i];
  }
  // For two rays at angle alpha the smallest eigenvalue of sum(I - b b^T)
  // is 1 - cos(alpha) ~ alpha^2 / 2 (per unit weight).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);
  const double min_eig = eig.eigenvalues()(0);
  if (!(min_eig > total_weight * 0.25 * min_ray_angle * min_ray_angle)) return std::nullopt;
  return eig.eigenvectors() *
         (eig.eigenvalues().cwiseInverse().asDiagonal() * (eig.eigenvectors().transpose() * rhs));
}

struct ViewTerms {
  Eigen::Vector2d residual;
  Eigen::Matrix<double, 2, 3> jacobian;  // d pixel / d point_in_world
};

// Residuals and Jacobians of all views at x; false if a view does not project.
bool Linearize(const std::vector<PixelObservation>& views, const Eigen::Vector3d& x,
               std::vector<ViewTerms>* terms, double* cost) {
  *cost = 0.0;
  for (std::size_t i = 0; i < views.size(); ++i) {
    const PixelObservation& v = views[i];
    const Eigen::Matrix3d r_cw = v.world_from_cam.rotation.transpose();
    const Eigen::Vector3d ray = r_cw * (x - v.world_from_cam.translation);
    if (!(ray.dot(ray) > 0)) return false;
    Eigen::Matrix<double, 2, 3> j_ray;
    const auto uv = v.camera->ImgFromCam(ray, &j_ray);
    if (!uv || !uv->allFinite()) return false;
    (*terms)[i].residual = *uv - v.pixel;
    (*terms)[i].jacobian = j_ray * r_cw;
    *cost += (*terms)[i].residual.squaredNorm() / (v.sigma_px * v.sigma_px);
  }
  return std::isfinite(*cost);
}

void Normal(const std::vector<PixelObservation>& views, const std::vector<ViewTerms>& terms,
            Eigen::Matrix3d* h, Eigen::Vector3d* g) {
  h->setZero();
  g->setZero();
  for (std::size_t i = 0; i < views.size(); ++i) {
    const double w = 1.0 / (views[i].sigma_px * views[i].sigma_px);
    *h += w * terms[i].jacobian.transpose() * terms[i].jacobian;
    *g += w * terms[i].jacobian.transpose() * terms[i].residual;
  }
}

}  // namespace

void TriangulationOptions::Check() const {
  if (max_iterations < 1)
    throw std::invalid_argument("TriangulationOptions.max_iterations must be >= 1");
  if (!(relative_step_tolerance > 0))
    throw std::invalid_argument("TriangulationOptions.relative_step_tolerance must be > 0");
  if (!(min_ray_angle > 0 && min_ray_angle < M_PI))
    throw std::invalid_argument("TriangulationOptions.min_ray_angle must be in (0, pi)");
}

std::optional<Eigen::Vector3d> TriangulateBearings(
    const std::vector<Eigen::Vector3d>& centers_in_world,
    const std::vector<Eigen::Vector3d>& bearings_in_world, const TriangulationOptions& options) {
  const std::size_t n = centers_in_world.size();
  if (n < 2 || bearings_in_world.size() != n) return std::nullopt;
  std::vector<Eigen::Vector3d> unit(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double norm = bearings_in_world[i].norm();
    if (!(norm > 0) || !std::isfinite(norm) || !centers_in_world[i].allFinite())
      return std::nullopt;
    unit[i] = bearings_in_world[i] / norm;
  }
  std::vector<double> weights(n, 1.0);
  auto x = SolveWeighted(centers_in_world, unit, weights, options.min_ray_angle);
  if (!x) return std::nullopt;
  for (std::size_t i = 0; i < n; ++i) {
    const double d2 = (*x - centers_in_world[i]).squaredNorm();
    if (!(d2 > 0)) return std::nullopt;
    weights[i] = 1.0 / d2;
  }
  // Rescale so the conditioning test sees unit-order weights.
  double max_w = 0.0;
  for (double w : weights) max_w = std::max(max_w, w);
  for (double& w : weights) w /= max_w;
  x = SolveWeighted(centers_in_world, unit, weights, options.min_ray_angle);
  if (!x) return std::nullopt;
  for (std::size_t i = 0; i < n; ++i) {
    if (!((*x - centers_in_world[i]).dot(unit[i]) > 0)) return std::nullopt;
  }
  return x;
}

std::optional<TriangulatedPoint> RefinePoint(const std::vector<PixelObservation>& views,
                                             const Eigen::Vector3d& initial,
                                             const TriangulationOptions& options) {
  if (views.size() < 2 || !initial.allFinite()) return std::nullopt;
  for (const auto& v : views) {
    if (v.camera == nullptr || !(v.sigma_px > 0) || !v.pixel.allFinite()) return std::nullopt;
  }
  double min_dist = std::numeric_limits<double>::infinity();
  for (const auto& v : views)
    min_dist = std::min(min_dist, (initial - v.world_from_cam.translation).norm());
  const double step_tol = options.relative_step_tolerance * std::max(min_dist, 1e-6);

  std::vector<ViewTerms> terms(views.size()), trial_terms(views.size());
  Eigen::Vector3d x = initial;
  double cost = 0.0;
  if (!Linearize(views, x, &terms, &cost)) return std::nullopt;
  Eigen::Matrix3d h;
  Eigen::Vector3d g;
  Normal(views, terms, &h, &g);
  double lambda = 1e-6;
  int iteration = 0;
  for (; iteration < options.max_iterations; ++iteration) {
    bool accepted = false;
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
      Eigen::Matrix3d damped = h;
      damped.diagonal() *= 1.0 + lambda;
      step = -damped.ldlt().solve(g);
      if (!step.allFinite()) return std::nullopt;
      double trial_cost = 0.0;
      const Eigen::Vector3d trial = x + step;
      if (Linearize(views, trial, &trial_terms, &trial_cost) && trial_cost <= cost) {
        x = trial;
        cost = trial_cost;
        terms.swap(trial_terms);
        lambda = std::max(lambda * 0.1, 1e-12);
        accepted = true;
      } else {
        lambda *= 10.0;
      }
    }
    if (!accepted) break;  // no decrease possible: at the minimum
    Normal(views, terms, &h, &g);
    if (step.norm() < step_tol) break;
  }

  TriangulatedPoint result;
  result.position_in_world = x;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(h);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().minCoeff() > 0)) return std::nullopt;
  result.covariance = ldlt.solve(Eigen::Matrix3d::Identity());
  result.covariance = 0.5 * (result.covariance + result.covariance.transpose());
  if (!result.covariance.allFinite()) return std::nullopt;
  double sum_sq = 0.0;
  result.residuals_px.reserve(views.size());
  result.residual_dof.reserve(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    const ViewTerms& t = terms[i];
    result.residuals_px.push_back(t.residual);
    sum_sq += t.residual.squaredNorm();
    const double leverage = (t.jacobian * result.covariance * t.jacobian.transpose()).trace() /
                            (views[i].sigma_px * views[i].sigma_px);
    result.residual_dof.push_back(2.0 - leverage);
  }
  result.reproj_rms_px = std::sqrt(sum_sq / static_cast<double>(views.size()));
  result.chi2 = cost;
  result.num_iterations = iteration;
  return result;
}

std::optional<TriangulatedPoint> TriangulatePoint(const std::vector<PixelObservation>& views,
                                                  const TriangulationOptions& options) {
  std::vector<Eigen::Vector3d> centers, bearings;
  centers.reserve(views.size());
  bearings.reserve(views.size());
  for (const auto& v : views) {
    if (v.camera == nullptr) return std::nullopt;
    const auto b = v.camera->CamFromImg(v.pixel);
    if (!b) return std::nullopt;
    centers.push_back(v.world_from_cam.translation);
    bearings.push_back(v.world_from_cam.rotation * *b);
  }
  const auto x = TriangulateBearings(centers, bearings, options);
  if (!x) return std::nullopt;
  return RefinePoint(views, *x, options);
}

double ChiSquareQuantile(double p, int dof) {
  if (dof < 1 || !(p > 0 && p < 1))
    throw std::invalid_argument("ChiSquareQuantile: need dof >= 1 and p in (0, 1)");
  // Standard normal quantile (Acklam's rational approximation).
  auto normal_quantile = [](double q) {
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549732539343734e+00,
                               4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    const double lo = 0.02425;
    if (q < lo) {
      const double s = std::sqrt(-2 * std::log(q));
      return (((((c[0] * s + c[1]) * s + c[2]) * s + c[3]) * s + c[4]) * s + c[5]) /
             ((((d[0] * s + d[1]) * s + d[2]) * s + d[3]) * s + 1);
    }
    if (q > 1 - lo) {
      const double s = std::sqrt(-2 * std::log(1 - q));
      return -(((((c[0] * s + c[1]) * s + c[2]) * s + c[3]) * s + c[4]) * s + c[5]) /
             ((((d[0] * s + d[1]) * s + d[2]) * s + d[3]) * s + 1);
    }
    const double s = q - 0.5, r = s * s;
    return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * s /
           (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  };
  const double z = normal_quantile(p);
  if (dof == 1) return std::pow(normal_quantile(0.5 + 0.5 * p), 2);  // exact form
  const double k = dof;
  const double h = 2.0 / (9.0 * k);
  const double t = 1.0 - h + z * std::sqrt(h);
  return k * t * t * t;
}

}  // namespace skywatch
