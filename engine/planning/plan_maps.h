#pragma once
// Heat maps of a plan for people (docs/planning.md): one PNG per altitude,
// the bound RMS in colour (log scale, a colour bar in metres beside it),
// blind cells grey, north up, the cameras as white dots and the suggested
// camera as a ring.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/planning/plan.h"

namespace skywatch::planning {

struct MapMarks {
  std::vector<Eigen::Vector3d> cameras;      // world positions
  std::optional<Eigen::Vector3d> suggested;  // one more camera
};

cv::Mat RenderSliceMap(const AltitudeSlice& slice, const GridFrame& grid, double pixel_sigma_px,
                       const MapMarks& marks);
// Atomic: throws InputError when the file cannot be written.
void WritePng(const std::string& path, const cv::Mat& image);

}  // namespace skywatch::planning
