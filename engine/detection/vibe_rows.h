#pragma once
// The row kernels of the ViBe model (vibe.h): the segmentation of one row
// and the column sorts of the radius refresh and the background medians,
// written for the vectoriser, with runtime-dispatched SIMD clones on x86-64
// (docs/detection.md "Speed"). Internal to Vibe; the results are the same
// bytes on every path (integer arithmetic only).
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "engine/detection/vibe.h"

// GCC/Clang vector extensions: the kernels that keep a chunk in registers
// (the mono segmentation; the refresh and the medians of the default N).
// Other compilers take the plain loops of SegmentRow and SortColumns.
#if defined(__GNUC__)
#define SKYWATCH_REGISTER_KERNELS 1
#endif

namespace skywatch::vibe_rows {

// Columns a chunk of the segmentation: one AVX-512 vector, two AVX2 ones.
constexpr int kChunk = 64;
// The register kernels' N and shortest window (the detector's defaults).
constexpr int kRegisterN = 20, kRegisterWindow = 10;

inline void ClearColumns(std::uint8_t* row, int begin, int end) {
  for (int x = begin; x < end; ++x) row[x] = 0;
}

// Batcher's odd-even merge sort for n values as comparators (a, b), a < b.
std::vector<std::pair<std::uint8_t, std::uint8_t>> SortingNetwork(int n);

struct SegmentRowArgs {
  int n, channels, min_matches, w, stride;  // stride: a multiple of kChunk >= w
  std::uint8_t* count;                      // stride bytes of scratch
  std::uint16_t* dist;                      // stride of scratch (colour)
  std::uint16_t* chunks;                    // stride / kChunk of scratch
};

// One row of the segmentation: N passes of byte arithmetic over the chunks
// of kChunk columns still undecided. After each plane from the #min-th on, a
// chunk whose pixels all have #min matches is dropped (typical of sky after
// two or three planes), so a row crossed by a drone only keeps working on
// the chunks around it. `f` are the row's channels and `samples` its model
// block (plane k, channel c at (k * channels + c) * stride), both padded to
// stride columns; the padding counts as matched from the start. Writes the
// row's mask (clearing what the previous frame wrote in `previous`), adds
// its foreground pixels to *count_out and returns their exact span.
RowSpan SegmentRow(const SegmentRowArgs& a, const std::uint8_t* const f[3],
                   const std::uint8_t* __restrict samples, const std::uint8_t* __restrict radius,
                   RowSpan previous, std::uint8_t* __restrict out, long* count_out);

// Sorts the columns of rows[0 .. n) (n rows of w bytes) by the comparators
// of `network`.
void SortColumns(std::uint8_t* rows, int w,
                 const std::vector<std::pair<std::uint8_t, std::uint8_t>>& network);

// From n rows of w column-sorted bytes: shorth[x] = the width of the
// shortest window of h sorted values of column x.
void ColumnShorth(const std::uint8_t* rows, int w, int n, int h, std::uint8_t* __restrict shorth);

// r[x] = base + the increments inc[j] of the thresholds t[j] <= shorth[x]
// (j < steps): a monotone table of the shorth byte as byte compares.
void RadiusFromShorth(const std::uint8_t* __restrict shorth, int w, std::uint8_t base,
                      const std::uint8_t* t, const std::uint8_t* inc, int steps,
                      std::uint8_t* __restrict r);

#ifdef SKYWATCH_REGISTER_KERNELS
// SegmentRow for one channel, a chunk at a time in registers (the same
// mask, count and span); `f` holds the row's w pixels (nothing is read past
// them), `samples` (plane k at k * stride) and `radius` are padded to stride
// columns.
RowSpan SegmentMonoRow(int n, int min_matches, int w, int stride, const std::uint8_t* __restrict f,
                       const std::uint8_t* __restrict samples,
                       const std::uint8_t* __restrict radius, RowSpan previous,
                       std::uint8_t* __restrict out, long* count_out);

// shorth[x] for x < stride (a multiple of kChunk): the width of the
// shortest window of kRegisterWindow of the kRegisterN samples of column x,
// sample k at samples + k * step.
void RegisterShorth(const std::uint8_t* samples, std::size_t step, int stride,
                    std::uint8_t* __restrict shorth);

// out[x] for x < used: the median of the kRegisterN samples of column x
// (sample k at samples + k * step, each sample row readable up to column
// `readable` >= used), with the operations of Vibe::BackgroundMedian.
void RegisterMedians(const std::uint8_t* samples, std::size_t step, int used, int readable,
                     float* __restrict out);
#endif

}  // namespace skywatch::vibe_rows
