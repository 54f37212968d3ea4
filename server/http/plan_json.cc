#include "server/http/plan_json.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace skywatch::server {
namespace {

using nlohmann::json;

// Four significant digits: a bound is an estimate, and a 200 x 200 grid of
// full doubles would be most of the file. The double nearest the decimal,
// so that the JSON holds the short text.
double Round4(double v) {
  if (!std::isfinite(v)) return v;
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", v);
  return std::strtod(text, nullptr);
}

json Vec(const Eigen::Vector3d& v) { return {Round4(v.x()), Round4(v.y()), Round4(v.z())}; }

// The rig file's R_wc: row-major (Eigen stores column-major).
std::vector<double> RowMajor(const Eigen::Matrix3d& R) {
  std::vector<double> out;
  for (int i = 0; i < 9; ++i) out.push_back(R(i / 3, i % 3));
  return out;
}

template <typename T>
json Rows(const std::vector<T>& cells, int n) {
  json rows = json::array();
  for (int j = 0; j < n; ++j) {
    json row = json::array();
    for (int i = 0; i < n; ++i) {
      const T& c = cells[static_cast<std::size_t>(j) * n + i];
      if constexpr (std::is_same_v<T, std::optional<double>>) {
        row.push_back(c ? json(Round4(*c)) : json(nullptr));
      } else {
        row.push_back(c);
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

json SummaryJson(const planning::Summary& s) {
  if (s.count == 0) return {{"count", 0}};
  return {{"count", s.count},       {"min", Round4(s.min)}, {"median", Round4(s.median)},
          {"mean", Round4(s.mean)}, {"p90", Round4(s.p90)}, {"max", Round4(s.max)}};
}

json SuggestionJson(const planning::Suggestion& s) {
  json altitudes = json::array();
  for (const auto& a : s.altitudes) {
    altitudes.push_back({{"altitude_m", a.altitude_m},
                         {"median_bound_rms_m_before", Round4(a.median_before_m)},
                         {"median_bound_rms_m_after", Round4(a.median_after_m)},
                         {"covered_fraction_before", Round4(a.covered_before)},
                         {"covered_fraction_after", Round4(a.covered_after)}});
  }
  return {{"position", Vec(s.position)},
          {"tilt_deg", s.tilt_deg},
          {"tilt_azimuth_deg", s.tilt_azimuth_deg},
          {"R_wc", RowMajor(s.camera.world_from_cam.rotation)},
          {"median_bound_rms_m_before", Round4(s.median_before_m)},
          {"median_bound_rms_m_after", Round4(s.median_after_m)},
          {"improvement", Round4(1.0 - s.median_after_m / s.median_before_m)},
          {"layouts_evaluated", s.layouts_evaluated},
          {"altitudes", altitudes}};
}

}  // namespace

RigPlan PlanRig(const Rig& rig, const PlanRequest& request) {
  RigPlan out;
  out.cameras = planning::PlannedCameras(rig);
  out.plan = planning::MakePlan(out.cameras, request.plan);
  if (request.suggest)
    out.suggestion = planning::SuggestCamera(out.cameras, out.plan, request.suggestion);
  return out;
}

json PlanToJson(const Rig& rig, const RigPlan& rig_plan) {
  const planning::Plan& plan = rig_plan.plan;
  const int n = plan.grid.n;
  json cameras = json::array();
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    const planning::DetectionRange& range = plan.detection_ranges[c];
    cameras.push_back({{"id", rig.cameras[c].id},
                       {"position", Vec(rig_plan.cameras[c].world_from_cam.translation)},
                       {"detection_range_m",
                        {{"on_axis", Round4(range.on_axis_m)},
                         {"field_edge", Round4(range.field_edge_m)},
                         {"edge_field_angle_deg", Round4(range.edge_field_angle_deg)}}}});
  }
  json altitudes = json::array();
  std::vector<double> pooled;
  double blind = 0;
  for (const planning::AltitudeSlice& s : plan.slices) {
    const auto covered = planning::CoveredValues(s.bound_rms_m);
    pooled.insert(pooled.end(), covered.begin(), covered.end());
    blind += s.blind_fraction;
    altitudes.push_back({{"altitude_m", s.altitude_m},
                         {"blind_fraction", Round4(s.blind_fraction)},
                         {"covered_fraction", Round4(1.0 - s.blind_fraction)},
                         {"bound_rms_stats", SummaryJson(s.rms)},
                         {"bound_worst_axis_stats", SummaryJson(s.worst_axis)},
                         {"views", Rows(s.views, n)},
                         {"detectable_views", Rows(s.detectable_views, n)},
                         {"bound_rms_m", Rows(s.bound_rms_m, n)},
                         {"bound_worst_axis_m", Rows(s.bound_worst_axis_m, n)}});
  }
  return {
      {"version", 1},
      {"pixel_sigma_px", plan.options.pixel_sigma_px},
      {"target",
       {{"size_m", plan.options.target.size_m}, {"min_pixels", plan.options.target.min_pixels}}},
      {"grid",
       {{"n", n},
        {"extent_m", plan.options.extent_m},
        {"step_m", plan.grid.step_m},
        {"x_min", plan.grid.x_min},
        {"y_min", plan.grid.y_min}}},
      {"cameras", cameras},
      {"summary",
       {{"bound_rms_stats", SummaryJson(planning::Summarise(pooled))},
        {"blind_fraction", Round4(blind / static_cast<double>(plan.slices.size()))}}},
      {"altitudes", altitudes},
      {"suggestion", rig_plan.suggestion ? SuggestionJson(*rig_plan.suggestion) : json(nullptr)}};
}

}  // namespace skywatch::server
