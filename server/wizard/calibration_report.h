#pragma once
// The extrinsic self-calibration's report as JSON: what `skywatch calibrate
// extrinsics` prints (and writes with --report) and what the browser
// wizard's review (GET /calibration/review) extends with the poses, the
// residuals and the point cloud. One function, so the two never drift.
#include <nlohmann/json.hpp>

#include "engine/calibration/extrinsic_calibration.h"

namespace skywatch::server {

// {"cameras": [{id, calibrated, status, linked_to, reprojection_rms_px,
// spots, inliers, outliers, ransac_inliers, coverage}], "baselines": [{a, b,
// measured_m, calibrated_m, error_m}], "metric_scale", "baseline_rms_m",
// "num_points"}; non-finite numbers are null.
nlohmann::json ExtrinsicReportJson(const ExtrinsicResult& result);

}  // namespace skywatch::server
