#pragma once
// Unresolved targets: a drone a few tens of metres off, seen by a 1 MP
// fisheye, covers one or two pixels. ViBe marks its darkest pixel as
// foreground, but the 3x3 median filter, which keeps the sky's single-pixel
// noise out of the regions, removes it as well (docs/detection.md "Point
// targets"). This step puts such a pixel back when it is isolated (no
// filtered foreground within `isolation_px`) and stands out from its
// background estimate (the median of its samples) by at least `min_sigma`
// of the pixel's own noise (Vibe::NoiseSigma) and `min_step` grey levels:
// the pixel and its strongest 8-neighbour of the same sign (the blur's
// spread of the target) become a two-pixel region, provided the pixel also
// changed since the previous frame by `novelty` of its step in the same
// sense: the target moved there. A thin static structure (a wire, a pole's
// tip) whose samples ViBe's spatial propagation fills with the sky beside it
// is foreground now and then but did not change: it stays out. The
// contrast, ghost and temporal tests then judge a point like any region.
#include <opencv2/core.hpp>
#include <vector>

#include "engine/detection/vibe.h"

namespace skywatch {

struct PointTargetOptions {
  bool enabled = false;
  double min_sigma = 6.0;  // noise sigmas of the pixel
  double min_step = 8.0;   // grey levels (colour: mean over the channels)
  int isolation_px = 2;    // no filtered foreground within this Chebyshev distance
  double novelty = 0.5;    // change since the previous frame, share of the step
  void Check() const;      // throws std::invalid_argument naming the field
};

// `vibe`: the model after Apply on `image` (its foreground is the raw mask);
// `previous`: the frame before `image`, same size and type (empty: no point);
// `mask`: the camera mask (empty = everything); `filtered` (CV_8UC1, 0 /
// 255) the median-filtered mask, `filtered_spans` its row spans (empty =
// unknown, left so). Adds the point targets' pixels to both; returns how
// many points it added.
int RestorePointTargets(const Vibe& vibe, const cv::Mat& image, const cv::Mat& previous,
                        const cv::Mat& mask, const PointTargetOptions& options, cv::Mat* filtered,
                        std::vector<RowSpan>* filtered_spans);

}  // namespace skywatch
