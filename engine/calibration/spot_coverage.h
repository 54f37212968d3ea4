#pragma once
// Where the lamp has been seen, per camera, and what the operator should do
// next (the calibration wizard's lamp-flight step). The image is split into a
// grid of cells; cells whose centre is outside the camera model's field of
// view do not count. Plain guidance strings name the empty thirds of each
// image ("cam3 has no spots in its lower left") and compare the synchronised
// correspondences (frames in which two or more cameras see the lamp) with the
// target ("enough spots: 600 / 400").
#include <string>
#include <vector>

#include "engine/camera/rig.h"
#include "engine/core/observation.h"

namespace skywatch {

struct SpotCoverageOptions {
  int grid = 8;                      // cells per image side of the coverage map
  int target_correspondences = 400;  // "enough spots" from here on
  void Check() const;                // throws std::invalid_argument naming the field
};

struct CameraCoverage {
  CameraId camera;
  int spots = 0;
  int grid = 0;
  std::vector<int> cells;                  // spots per cell, row-major, row 0 at the image's top
  std::vector<char> in_view;               // cell centre inside the field of view
  double fraction = 0;                     // in-view cells holding a spot / in-view cells
  std::vector<std::string> empty_regions;  // of the 3x3 regions ("lower left", ...)
};

struct SpotCoverage {
  std::vector<CameraCoverage> cameras;  // rig order
  int correspondences = 0;              // frames with spots in >= 2 cameras
  int target = 0;
  bool enough = false;  // correspondences >= target
  std::vector<std::string> guidance;
};

// The nine 3x3 regions' names, row-major from the top left.
const std::vector<std::string>& CoverageRegionNames();

// The grid cell (column or row) of a pixel coordinate `px` on an image side
// of `size` pixels split into `grid` cells.
int CoverageCell(double px, int size, int grid);
// Per cell of a grid x grid split of the camera's image (row-major, row 0 at
// the top): 1 if the cell's centre is inside the model's field of view. Also
// the extrinsic calibration's coverage figure.
std::vector<char> CellsInView(const Camera& camera, int grid);

// Spots naming a camera that is not in `rig` are ignored.
SpotCoverage AssessSpotCoverage(const Rig& rig, const std::vector<Observation2d>& spots,
                                const SpotCoverageOptions& options = {});

}  // namespace skywatch
