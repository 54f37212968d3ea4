#pragma once
// From a foreground mask to candidate regions: connected components, then
// merging of components that lie close together (a drone's spinning
// propellers and its body often come out as separate blobs), then size and
// shape limits.
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/detection/vibe.h"

namespace skywatch {

struct RegionOptions {
  // Two components merge when the gap between their boxes is at most
  // max(merge_gap_px, merge_gap_rel * larger box side).
  double merge_gap_px = 3.0;
  double merge_gap_rel = 0.5;
  int min_area_px = 2;             // foreground pixels of a merged region
  double max_size_fraction = 0.2;  // max box side / min(image width, height)
  double max_elongation = 8.0;     // longer / shorter box side (+1 px each)
  int max_components = 3000;       // more: the mask is not usable (see Regions::usable)
  void Check() const;
};

struct Region {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive pixel box
  int area = 0;                        // foreground pixels
  std::vector<int> labels;             // member component labels
  int width() const { return x1 - x0 + 1; }
  int height() const { return y1 - y0 + 1; }
};

struct Regions {
  cv::Mat labels;                    // CV_32S component labels of the mask (0 = background)
  std::vector<int> region_of_label;  // label -> index into `regions`, -1 if none
  std::vector<Region> regions;       // after merging and limits
  int num_components = 0;
  bool usable = true;  // false when there were more than max_components
};

// `foreground`: CV_8UC1, non-zero = foreground. Only the bands of
// consecutive non-empty rows are labelled, each only over the columns its
// rows' spans cover (a sky is mostly empty; components cannot cross an empty
// row, so this is exact); label values outside the foreground are
// unspecified. `spans` (one per row, see RowSpan) bound the foreground; empty
// vector = unknown, the whole mask is scanned. `label_storage`, when it has
// the mask's size and CV_32S, is reused for `labels` (no per-frame allocation).
// `keep_component`, when set, sees each connected component (its label in
// `labels` and its box, area) before merging; components it rejects are
// neither merged nor reported (the detector drops ghosts there, before a
// ghost can merge with the object that left it).
using ComponentFilter = std::function<bool(const cv::Mat& labels, int label, const Region& box)>;
Regions ExtractRegions(const cv::Mat& foreground, const RegionOptions& options,
                       cv::Mat label_storage = cv::Mat(), const std::vector<RowSpan>& spans = {},
                       const ComponentFilter& keep_component = {});

// 3x3 median of a binary (0 / non-zero) mask, i.e. a majority vote of the 9
// neighbours (borders replicated), written as byte arithmetic that the
// compiler vectorises; `out` becomes 0 / 255.
void BinaryMedian3x3(const cv::Mat& in, cv::Mat* out);

// The same median of (`in` AND `mask`) (mask may be empty = everything),
// computed only next to the foreground: `in_spans` bound `in`'s non-zero
// pixels row by row. On entry `out_spans` bound where `out` may be non-zero
// (only those columns are cleared; an empty vector or an `out` of another
// size: all of it); on return they bound the new `out` tightly.
void SparseBinaryMedian3x3(const cv::Mat& in, const cv::Mat& mask,
                           const std::vector<RowSpan>& in_spans, cv::Mat* out,
                           std::vector<RowSpan>* out_spans);

}  // namespace skywatch
