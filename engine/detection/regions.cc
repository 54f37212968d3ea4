#include "engine/detection/regions.h"

#include <algorithm>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

namespace skywatch {
namespace {

void Require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("RegionOptions.") + field + ": " + what);
}

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

void RegionOptions::Check() const {
  Require(merge_gap_px >= 0, "merge_gap_px", "must be >= 0");
  Require(merge_gap_rel >= 0, "merge_gap_rel", "must be >= 0");
  Require(min_area_px >= 1, "min_area_px", "must be >= 1");
  Require(max_size_fraction > 0 && max_size_fraction <= 1, "max_size_fraction",
          "must be in (0, 1]");
  Require(max_elongation >= 1, "max_elongation", "must be >= 1");
  Require(max_components >= 1, "max_components", "must be >= 1");
}

Regions ExtractRegions(const cv::Mat& foreground, const RegionOptions& options) {
  Regions out;
  cv::Mat stats, centroids;
  const int n = cv::connectedComponentsWithStats(foreground, out.labels, stats, centroids, 8,
                                                 CV_32S, cv::CCL_DEFAULT);
  out.num_components = n - 1;
  out.region_of_label.assign(n, -1);
  if (n - 1 > options.max_components) {
    out.usable = false;
    return out;
  }
  struct Box {
    int x0, y0, x1, y1, area;
  };
  std::vector<Box> boxes(n);
  for (int i = 1; i < n; ++i) {
    const int* s = stats.ptr<int>(i);
    boxes[i] = {s[cv::CC_STAT_LEFT], s[cv::CC_STAT_TOP],
                s[cv::CC_STAT_LEFT] + s[cv::CC_STAT_WIDTH] - 1,
                s[cv::CC_STAT_TOP] + s[cv::CC_STAT_HEIGHT] - 1, s[cv::CC_STAT_AREA]};
  }
  // Union-find over pairs of nearby boxes, pairs pruned by sorting on x.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<int> order;
  for (int i = 1; i < n; ++i) order.push_back(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return boxes[a].x0 < boxes[b].x0; });
  const int max_side =
      static_cast<int>(options.max_size_fraction * std::min(foreground.cols, foreground.rows));
  const double widest_gap = std::max(options.merge_gap_px, options.merge_gap_rel * max_side);
  for (std::size_t a = 0; a < order.size(); ++a) {
    const Box& ba = boxes[order[a]];
    const int side_a = std::max(ba.x1 - ba.x0, ba.y1 - ba.y0) + 1;
    for (std::size_t b = a + 1; b < order.size(); ++b) {
      const Box& bb = boxes[order[b]];
      if (bb.x0 - ba.x1 > widest_gap) break;
      const int side_b = std::max(bb.x1 - bb.x0, bb.y1 - bb.y0) + 1;
      const double gap_limit =
          std::max(options.merge_gap_px, options.merge_gap_rel * std::max(side_a, side_b));
      const int gx = std::max(0, std::max(ba.x0, bb.x0) - std::min(ba.x1, bb.x1) - 1);
      const int gy = std::max(0, std::max(ba.y0, bb.y0) - std::min(ba.y1, bb.y1) - 1);
      if (std::max(gx, gy) <= gap_limit) parent[Find(parent, order[a])] = Find(parent, order[b]);
    }
  }
  std::vector<int> region_of_root(n, -1);
  std::vector<Region> merged;
  for (int i = 1; i < n; ++i) {
    const int root = Find(parent, i);
    if (region_of_root[root] < 0) {
      region_of_root[root] = static_cast<int>(merged.size());
      Region r;
      r.x0 = boxes[i].x0;
      r.y0 = boxes[i].y0;
      r.x1 = boxes[i].x1;
      r.y1 = boxes[i].y1;
      merged.push_back(r);
    }
    Region& r = merged[region_of_root[root]];
    r.x0 = std::min(r.x0, boxes[i].x0);
    r.y0 = std::min(r.y0, boxes[i].y0);
    r.x1 = std::max(r.x1, boxes[i].x1);
    r.y1 = std::max(r.y1, boxes[i].y1);
    r.area += boxes[i].area;
    r.labels.push_back(i);
  }
  for (Region& r : merged) {
    const int longer = std::max(r.width(), r.height());
    const int shorter = std::min(r.width(), r.height());
    if (r.area < options.min_area_px || longer > max_side ||
        static_cast<double>(longer + 1) > options.max_elongation * (shorter + 1)) {
      continue;
    }
    const int index = static_cast<int>(out.regions.size());
    for (int label : r.labels) out.region_of_label[label] = index;
    out.regions.push_back(std::move(r));
  }
  return out;
}

}  // namespace skywatch
