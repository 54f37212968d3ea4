#include "engine/calibration/spot_coverage.h"

#include <algorithm>
#include <map>
#include <set>
#include <stdexcept>

namespace skywatch {

void SpotCoverageOptions::Check() const {
  if (grid < 3) throw std::invalid_argument("SpotCoverageOptions.grid must be >= 3");
  if (target_correspondences < 1)
    throw std::invalid_argument("SpotCoverageOptions.target_correspondences must be >= 1");
}

const std::vector<std::string>& CoverageRegionNames() {
  static const std::vector<std::string> names = {"upper left", "top",    "upper right",
                                                 "left",       "centre", "right",
                                                 "lower left", "bottom", "lower right"};
  return names;
}

int CoverageCell(double px, int size, int grid) {
  return std::clamp(static_cast<int>((px + 0.5) * grid / size), 0, grid - 1);
}

std::vector<char> CellsInView(const Camera& cam, int grid) {
  std::vector<char> in_view(grid * grid, 0);
  for (int gy = 0; gy < grid; ++gy) {
    for (int gx = 0; gx < grid; ++gx) {
      const Eigen::Vector2d centre((gx + 0.5) * cam.width() / grid - 0.5,
                                   (gy + 0.5) * cam.height() / grid - 0.5);
      const auto ray = cam.CamFromImg(centre);
      if (!ray || Camera::FieldAngle(*ray) > cam.MaxFieldAngle()) continue;
      in_view[gy * grid + gx] = 1;
    }
  }
  return in_view;
}

namespace {

// 3x3 region of a grid cell (by its centre).
int Region(int g, int grid) { return std::clamp((2 * g + 1) * 3 / (2 * grid), 0, 2); }

CameraCoverage CoverCamera(const RigCamera& rc, const std::vector<const Observation2d*>& spots,
                           int grid) {
  const Camera& cam = rc.camera;
  CameraCoverage cov;
  cov.camera = rc.id;
  cov.grid = grid;
  cov.spots = static_cast<int>(spots.size());
  cov.cells.assign(grid * grid, 0);
  cov.in_view = CellsInView(cam, grid);
  for (const Observation2d* s : spots)
    ++cov.cells[CoverageCell(s->y, cam.height(), grid) * grid +
                CoverageCell(s->x, cam.width(), grid)];
  int valid = 0, hit = 0;
  std::vector<int> region_valid(9, 0), region_hit(9, 0);
  for (int gy = 0; gy < grid; ++gy) {
    for (int gx = 0; gx < grid; ++gx) {
      const int i = gy * grid + gx;
      if (!cov.in_view[i]) continue;
      const int r = Region(gy, grid) * 3 + Region(gx, grid);
      ++valid;
      ++region_valid[r];
      if (cov.cells[i] > 0) {
        ++hit;
        ++region_hit[r];
      }
    }
  }
  cov.fraction = valid > 0 ? static_cast<double>(hit) / valid : 0.0;
  for (int r = 0; r < 9; ++r) {
    if (region_valid[r] > 0 && region_hit[r] == 0)
      cov.empty_regions.push_back(CoverageRegionNames()[r]);
  }
  return cov;
}

std::string JoinRegions(const std::vector<std::string>& regions) {
  std::string out;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    if (i > 0) out += i + 1 == regions.size() ? " and " : ", ";
    out += regions[i];
  }
  return out;
}

}  // namespace

SpotCoverage AssessSpotCoverage(const Rig& rig, const std::vector<Observation2d>& spots,
                                const SpotCoverageOptions& options) {
  options.Check();
  std::vector<std::vector<const Observation2d*>> per_cam(rig.cameras.size());
  std::map<FrameIndex, std::set<int>> frames;
  for (const Observation2d& s : spots) {
    const int c = rig.IndexOf(s.camera);
    if (c < 0) continue;
    per_cam[c].push_back(&s);
    frames[s.frame].insert(c);
  }
  SpotCoverage out;
  out.target = options.target_correspondences;
  for (const auto& [frame, cams] : frames) out.correspondences += cams.size() >= 2;
  out.enough = out.correspondences >= out.target;
  for (std::size_t c = 0; c < rig.cameras.size(); ++c) {
    out.cameras.push_back(CoverCamera(rig.cameras[c], per_cam[c], options.grid));
    const CameraCoverage& cov = out.cameras.back();
    if (cov.spots == 0) {
      out.guidance.push_back(cov.camera + " has no spots: fly the lamp where it can see it");
    } else if (cov.empty_regions.size() == 9) {
      out.guidance.push_back(cov.camera + " has spots only outside its field of view");
    } else if (!cov.empty_regions.empty()) {
      out.guidance.push_back(cov.camera + " has no spots in its " + JoinRegions(cov.empty_regions));
    }
  }
  out.guidance.push_back((out.enough ? "enough spots: " : "more spots needed: ") +
                         std::to_string(out.correspondences) + " / " + std::to_string(out.target));
  return out;
}

}  // namespace skywatch
