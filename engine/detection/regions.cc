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

void SparseBinaryMedian3x3(const cv::Mat& in, const cv::Mat& mask,
                           const std::vector<RowSpan>& in_spans, cv::Mat* out,
                           std::vector<RowSpan>* out_spans) {
  CV_Assert(in.type() == CV_8UC1 && in.data != out->data);
  CV_Assert(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == in.size()));
  const int w = in.cols, h = in.rows;
  CV_Assert(static_cast<int>(in_spans.size()) == h);
  if (out->size() != in.size() || out->type() != CV_8UC1 ||
      static_cast<int>(out_spans->size()) != h) {
    out->create(in.size(), CV_8UC1);
    out->setTo(0);
  } else {
    for (int y = 0; y < h; ++y) {
      const RowSpan s = (*out_spans)[y];
      if (!s.empty())
        std::fill(out->ptr<std::uint8_t>(y) + s.begin, out->ptr<std::uint8_t>(y) + s.end, 0);
    }
  }
  out_spans->assign(h, RowSpan{});
  std::vector<std::uint8_t> column(static_cast<std::size_t>(w) + 2);
  for (int y = 0; y < h; ++y) {
    const int ya = std::max(0, y - 1), yc = std::min(h - 1, y + 1);
    int lo = w, hi = 0;
    for (const int r : {ya, y, yc}) {
      if (in_spans[r].empty()) continue;
      lo = std::min(lo, in_spans[r].begin);
      hi = std::max(hi, in_spans[r].end);
    }
    // A majority of 9 needs 5 neighbours, so the output stays within the
    // input's columns (the replicated border included).
    if (lo >= hi) continue;
    const std::uint8_t* __restrict a = in.ptr<std::uint8_t>(ya);
    const std::uint8_t* __restrict b = in.ptr<std::uint8_t>(y);
    const std::uint8_t* __restrict c = in.ptr<std::uint8_t>(yc);
    std::uint8_t* __restrict col = column.data() + 1;
    const int x0 = std::max(0, lo - 1), x1 = std::min(w, hi + 1);
    if (mask.empty()) {
      for (int x = x0; x < x1; ++x) {
        col[x] = static_cast<std::uint8_t>((a[x] != 0) + (b[x] != 0) + (c[x] != 0));
      }
    } else {
      const std::uint8_t* __restrict ma = mask.ptr<std::uint8_t>(ya);
      const std::uint8_t* __restrict mb = mask.ptr<std::uint8_t>(y);
      const std::uint8_t* __restrict mc = mask.ptr<std::uint8_t>(yc);
      for (int x = x0; x < x1; ++x) {
        col[x] = static_cast<std::uint8_t>(((a[x] & ma[x]) != 0) + ((b[x] & mb[x]) != 0) +
                                           ((c[x] & mc[x]) != 0));
      }
    }
    col[x0 - 1] = x0 == 0 ? col[0] : 0;
    col[x1] = x1 == w ? col[w - 1] : 0;
    std::uint8_t* __restrict o = out->ptr<std::uint8_t>(y);
    for (int x = lo; x < hi; ++x) {
      o[x] = (col[x - 1] + col[x] + col[x + 1]) >= 5 ? 255 : 0;
    }
    while (lo < hi && !o[lo]) ++lo;
    while (hi > lo && !o[hi - 1]) --hi;
    if (lo < hi) (*out_spans)[y] = RowSpan{lo, hi};
  }
}

void BinaryMedian3x3(const cv::Mat& in, cv::Mat* out) {
  CV_Assert(in.type() == CV_8UC1);
  const std::vector<RowSpan> all(in.rows, RowSpan{0, in.cols});
  std::vector<RowSpan> out_spans;
  SparseBinaryMedian3x3(in, cv::Mat(), all, out, &out_spans);
}

Regions ExtractRegions(const cv::Mat& foreground, const RegionOptions& options,
                       cv::Mat label_storage, const std::vector<RowSpan>& spans,
                       const ComponentFilter& keep_component) {
  Regions out;
  if (label_storage.size() == foreground.size() && label_storage.type() == CV_32SC1) {
    out.labels = label_storage;
  } else {
    out.labels.create(foreground.size(), CV_32SC1);
  }
  // Bands of consecutive non-empty rows, each over the columns its spans
  // cover.
  std::vector<RowSpan> row_spans = spans;
  if (static_cast<int>(row_spans.size()) != foreground.rows) {
    row_spans.assign(foreground.rows, RowSpan{});
    for (int y = 0; y < foreground.rows; ++y) {
      const std::uint8_t* p = foreground.ptr<std::uint8_t>(y);
      int lo = 0, hi = foreground.cols;
      while (lo < hi && !p[lo]) ++lo;
      while (hi > lo && !p[hi - 1]) --hi;
      row_spans[y] = RowSpan{lo, hi};
    }
  }
  std::vector<cv::Rect> bands;
  bool open = false;
  for (int y = 0; y < foreground.rows; ++y) {
    const RowSpan s = row_spans[y];
    if (s.empty()) {
      open = false;
      continue;
    }
    if (!open) {
      bands.emplace_back(s.begin, y, s.end - s.begin, 1);
      open = true;
      continue;
    }
    cv::Rect& b = bands.back();
    const int x0 = std::min(b.x, s.begin), x1 = std::max(b.x + b.width, s.end);
    b = cv::Rect(x0, b.y, x1 - x0, b.height + 1);
  }
  cv::Mat stats(1, 5, CV_32S, cv::Scalar(0));  // row 0: background
  int n = 1;
  cv::Mat band_stats, centroids;
  for (const cv::Rect& band : bands) {
    cv::Mat band_labels = out.labels(band);
    const int bn = cv::connectedComponentsWithStats(foreground(band), band_labels, band_stats,
                                                    centroids, 8, CV_32S, cv::CCL_DEFAULT);
    if (bn <= 1) continue;
    if (n - 1 + bn - 1 > options.max_components) {
      n += bn - 1;
      break;
    }
    for (int y = 0; y < band_labels.rows; ++y) {
      int* l = band_labels.ptr<int>(y);
      for (int x = 0; x < band_labels.cols; ++x) l[x] += l[x] > 0 ? n - 1 : 0;
    }
    cv::Mat rows = band_stats.rowRange(1, bn).clone();
    rows.col(cv::CC_STAT_TOP) += band.y;
    rows.col(cv::CC_STAT_LEFT) += band.x;
    stats.push_back(rows);
    n += bn - 1;
  }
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
  std::vector<char> dropped(n, 0);
  if (keep_component) {
    for (int i = 1; i < n; ++i) {
      Region box;
      box.x0 = boxes[i].x0;
      box.y0 = boxes[i].y0;
      box.x1 = boxes[i].x1;
      box.y1 = boxes[i].y1;
      box.area = boxes[i].area;
      dropped[i] = keep_component(out.labels, i, box) ? 0 : 1;
    }
  }
  // Union-find over pairs of nearby boxes, pairs pruned by sorting on x.
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<int> order;
  for (int i = 1; i < n; ++i) {
    if (!dropped[i]) order.push_back(i);
  }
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
    if (dropped[i]) continue;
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
