#include "server/wizard/calibration_report.h"

#include <cmath>

namespace skywatch::server {

using nlohmann::json;

namespace {
json Number(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
}  // namespace

json ExtrinsicReportJson(const ExtrinsicResult& r) {
  json cams = json::array();
  for (const auto& c : r.cameras) {
    cams.push_back({{"id", c.id},
                    {"calibrated", c.calibrated},
                    {"status", c.status},
                    {"linked_to", c.linked_to.empty() ? json(nullptr) : json(c.linked_to)},
                    {"reprojection_rms_px", Number(c.reproj_rms_px)},
                    {"spots", c.num_spots},
                    {"inliers", c.inliers},
                    {"outliers", c.outliers},
                    {"ransac_inliers", c.ransac_inliers},
                    {"coverage", c.coverage}});
  }
  json bl = json::array();
  for (const auto& b : r.baselines) {
    bl.push_back({{"a", b.a},
                  {"b", b.b},
                  {"measured_m", b.measured_m},
                  {"calibrated_m", Number(b.calibrated_m)},
                  {"error_m", Number(b.calibrated_m - b.measured_m)}});
  }
  return {{"cameras", cams},
          {"baselines", bl},
          {"metric_scale", r.metric_scale},
          {"baseline_rms_m", Number(r.scale_rms_m)},
          {"num_points", r.points.size()}};
}

}  // namespace skywatch::server
