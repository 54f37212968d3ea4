#include "engine/detection/vibe_rows.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

namespace skywatch::vibe_rows {
namespace {

// Batcher's odd-even merge sort for the next power of two >= n, without the
// comparators that touch an index >= n (those pad with +infinity: no-ops):
// emit(a, b) for each comparator in order. constexpr, so the network of the
// default N is also a compile-time table (SortChunk).
template <typename Emit>
constexpr void BatcherNetwork(int n, Emit&& emit) {
  int p2 = 1;
  while (p2 < n) p2 *= 2;
  for (int p = 1; p < p2; p *= 2) {
    for (int k = p; k >= 1; k /= 2) {
      for (int j = k % p; j + k < p2; j += 2 * k) {
        for (int i = 0; i < std::min(k, p2 - j - k); ++i) {
          const int a = i + j, b = i + j + k;
          if (a / (2 * p) == b / (2 * p) && b < n) emit(a, b);
        }
      }
    }
  }
}

}  // namespace

std::vector<std::pair<std::uint8_t, std::uint8_t>> SortingNetwork(int n) {
  std::vector<std::pair<std::uint8_t, std::uint8_t>> out;
  BatcherNetwork(n, [&](int a, int b) {
    out.emplace_back(static_cast<std::uint8_t>(a), static_cast<std::uint8_t>(b));
  });
  return out;
}

// Runtime dispatch (GCC's function multi-versioning, an ifunc resolved at
// load time): the byte loops below get an AVX2 and an AVX-512BW clone on
// x86-64 besides the baseline SSE2 one, chosen by the CPU the program runs
// on; the results are the same bytes (integer arithmetic only). Not in
// GCC's sanitizer builds: they instrument the ifunc resolver, which runs while
// the dynamic loader relocates, before the sanitizer's runtime is up, and the
// TSan test executables crashed at load.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(__SANITIZE_THREAD__) && !defined(__SANITIZE_ADDRESS__)
#define SKYWATCH_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define SKYWATCH_SIMD_CLONES
#endif

#ifdef SKYWATCH_REGISTER_KERNELS
namespace {

// 64 bytes as one value: one AVX-512 register in the x86-64-v4 clone, two
// AVX2 or four SSE2 registers in the others.
typedef std::uint8_t Bytes64 __attribute__((vector_size(kChunk)));
typedef std::uint64_t Words8 __attribute__((vector_size(kChunk)));

// The lanes of a Words8 permuted by a compile-time index list: GCC's
// __builtin_shuffle and Clang's __builtin_shufflevector (Clang has no
// __builtin_shuffle; the clang tree builds these kernels too).
#if defined(__clang__)
#define SKYWATCH_PERMUTE_WORDS8(w, ...) __builtin_shufflevector(w, w, __VA_ARGS__)
#else
#define SKYWATCH_PERMUTE_WORDS8(w, ...) __builtin_shuffle(w, Words8{__VA_ARGS__})
#endif

// (Vector values are passed by reference: by value they would change the
// ABI between the clones.)
[[gnu::always_inline]] inline void Broadcast(std::uint8_t v, Bytes64& out) {
  for (int i = 0; i < kChunk; ++i) out[i] = v;
}

// Every byte of v >= the byte of need: the lanes below, OR-folded in halves.
[[gnu::always_inline]] inline bool AllAtLeast(const Bytes64& v, const Bytes64& need) {
  Words8 below = reinterpret_cast<Words8>(v < need);
  below |= SKYWATCH_PERMUTE_WORDS8(below, 4, 5, 6, 7, 0, 1, 2, 3);
  below |= SKYWATCH_PERMUTE_WORDS8(below, 2, 3, 0, 1, 6, 7, 4, 5);
  below |= SKYWATCH_PERMUTE_WORDS8(below, 1, 0, 3, 2, 5, 4, 7, 6);
  return below[0] == 0;
}

// The sorting of a chunk of 64 columns in registers, for the default N = 20
// and a window of 10 (the configurations the detector runs): the network is
// a compile-time table, so the 20 vectors of a chunk stay in registers
// through its 103 comparators (AVX-512: 20 of the 32 registers) instead of
// SortColumns' two loads and two stores a comparator. Other N and windows
// take SortColumns + ColumnShorth: the same values.
struct Comparator {
  int a = 0, b = 0;
};

template <int N>
constexpr int NetworkSize() {
  int size = 0;
  BatcherNetwork(N, [&](int, int) { ++size; });
  return size;
}

template <int N>
constexpr std::array<Comparator, NetworkSize<N>()> NetworkTable() {
  std::array<Comparator, NetworkSize<N>()> out{};
  int i = 0;
  BatcherNetwork(N, [&](int a, int b) { out[i++] = Comparator{a, b}; });
  return out;
}

[[gnu::always_inline]] inline void MinMax(Bytes64& a, Bytes64& b) {
  const Bytes64 lo = a < b ? a : b;
  b = a < b ? b : a;
  a = lo;
}

template <int N, std::size_t... I>
[[gnu::always_inline]] inline void SortChunk(Bytes64 (&v)[N], std::index_sequence<I...>) {
  constexpr std::array<Comparator, sizeof...(I)> network = NetworkTable<N>();
  (MinMax(v[network[I].a], v[network[I].b]), ...);
}

}  // namespace

// SegmentRow for one channel, a chunk at a time in registers: the chunk's
// match counts stay in a register through the sample planes, the chunk is
// done when all its pixels have #min matches (checked after each plane from
// the #min-th on). The same mask, count and span as SegmentRow.
SKYWATCH_SIMD_CLONES
RowSpan SegmentMonoRow(int n, int min_matches, int w, int stride, const std::uint8_t* __restrict f,
                       const std::uint8_t* __restrict samples,
                       const std::uint8_t* __restrict radius, RowSpan previous,
                       std::uint8_t* __restrict out, long* count_out) {
  ClearColumns(out, previous.begin, previous.end);
  Bytes64 need, lane;
  Broadcast(static_cast<std::uint8_t>(min_matches), need);
  for (int i = 0; i < kChunk; ++i) lane[i] = static_cast<std::uint8_t>(i);
  int lo = w, hi = 0;
  long fg = 0;
  for (int x0 = 0; x0 < stride; x0 += kChunk) {
    const int used = std::min(kChunk, w - x0);
    Bytes64 pixel, r;
    if (used == kChunk) {
      std::memcpy(&pixel, f + x0, kChunk);
    } else {
      // The last, partial chunk: f holds w pixels only (no padded copy of
      // the row); the padding lanes are matched from the start below.
      pixel = lane - lane;
      std::memcpy(&pixel, f + x0, static_cast<std::size_t>(used));
    }
    std::memcpy(&r, radius + x0, kChunk);
    // |pixel - sample| <= r <=> low <= sample <= high (clamped to [0, 255])
    // <=> (sample - low) mod 256 <= high - low: one compare a plane.
    const Bytes64 low = pixel > r ? pixel - r : pixel - pixel;
    const Bytes64 high = (pixel ^ 255) > r ? pixel + r : (pixel | 255);
    const Bytes64 span = high - low;
    // The padding counts as matched from the start.
    Bytes64 used_lanes;
    Broadcast(static_cast<std::uint8_t>(used), used_lanes);
    Bytes64 count = reinterpret_cast<Bytes64>(lane >= used_lanes) & need;
    int k = 0;
    for (; k < n; ++k) {
      Bytes64 sample;
      std::memcpy(&sample, samples + static_cast<std::size_t>(k) * stride + x0, kChunk);
      count -= reinterpret_cast<Bytes64>(sample - low <= span);
      if (k + 1 >= min_matches && AllAtLeast(count, need)) break;
    }
    if (k < n) continue;  // all background
    const Bytes64 mask = reinterpret_cast<Bytes64>(count < need);
    std::uint8_t m[kChunk];
    std::memcpy(m, &mask, kChunk);
    int first = -1, last = -1;
    for (int i = 0; i < used; ++i) {
      out[x0 + i] = m[i];
      if (!m[i]) continue;
      ++fg;
      if (first < 0) first = i;
      last = i;
    }
    if (first < 0) continue;
    lo = std::min(lo, x0 + first);
    hi = x0 + last + 1;
  }
  *count_out += fg;
  return fg > 0 ? RowSpan{lo, hi} : RowSpan{};
}

// shorth[x] for x < stride (a multiple of kChunk): the width of the
// shortest window of kRegisterWindow of the kRegisterN samples of column x,
// sample k at samples + k * step.
SKYWATCH_SIMD_CLONES
void RegisterShorth(const std::uint8_t* samples, std::size_t step, int stride,
                    std::uint8_t* __restrict shorth) {
  constexpr int n = kRegisterN, h = kRegisterWindow;
  for (int x0 = 0; x0 < stride; x0 += kChunk) {
    Bytes64 v[n];
    for (int k = 0; k < n; ++k) std::memcpy(&v[k], samples + k * step + x0, kChunk);
    SortChunk<n>(v, std::make_index_sequence<NetworkSize<n>()>());
    Bytes64 width = v[h - 1] - v[0];
    for (int i = 1; i + h - 1 < n; ++i) {
      const Bytes64 d = v[i + h - 1] - v[i];
      width = d < width ? d : width;
    }
    std::memcpy(shorth + x0, &width, kChunk);
  }
}

// out[x] for x < used: the median of the kRegisterN samples of column x
// (sample k at samples + k * step, each sample row readable up to column
// `readable` >= used), with the operations of BackgroundMedian.
SKYWATCH_SIMD_CLONES
void RegisterMedians(const std::uint8_t* samples, std::size_t step, int used, int readable,
                     float* __restrict out) {
  constexpr int n = kRegisterN;
  static_assert(n % 2 == 0, "the median of an even count");
  for (int x0 = 0; x0 < used; x0 += kChunk) {
    Bytes64 v[n];
    const int direct = std::min(kChunk, readable - x0);
    for (int k = 0; k < n; ++k) {
      v[k] = Bytes64{};
      std::memcpy(&v[k], samples + k * step + x0, static_cast<std::size_t>(direct));
    }
    SortChunk<n>(v, std::make_index_sequence<NetworkSize<n>()>());
    std::uint8_t below[kChunk], mid[kChunk];
    std::memcpy(below, &v[n / 2 - 1], kChunk);
    std::memcpy(mid, &v[n / 2], kChunk);
    const int count = std::min(kChunk, used - x0);
    for (int i = 0; i < count; ++i) {
      out[x0 + i] = 0.5f * (static_cast<float>(below[i]) + static_cast<float>(mid[i]));
    }
  }
}
#endif

SKYWATCH_SIMD_CLONES
RowSpan SegmentRow(const SegmentRowArgs& a, const std::uint8_t* const f[3],
                   const std::uint8_t* __restrict samples, const std::uint8_t* __restrict radius,
                   RowSpan previous, std::uint8_t* __restrict out, long* count_out) {
  const int n = a.n, w = a.w, stride = a.stride, min_matches_i = a.min_matches;
  const std::uint8_t min_matches = static_cast<std::uint8_t>(min_matches_i);
  std::uint8_t* __restrict count = a.count;
  std::uint16_t* __restrict chunks = a.chunks;
  std::fill(count, count + w, std::uint8_t{0});
  std::fill(count + w, count + stride, min_matches);
  int active = stride / kChunk;
  for (int i = 0; i < active; ++i) chunks[i] = static_cast<std::uint16_t>(i);
  for (int k = 0; k < n && active > 0; ++k) {
    if (a.channels == 1) {
      const std::uint8_t* __restrict s = samples + static_cast<std::size_t>(k) * stride;
      const std::uint8_t* __restrict fr = f[0];
      for (int i = 0; i < active; ++i) {
        const int x0 = chunks[i] * kChunk;
        for (int x = x0; x < x0 + kChunk; ++x) {
          const std::uint8_t d =
              static_cast<std::uint8_t>(std::max(fr[x], s[x]) - std::min(fr[x], s[x]));
          count[x] = static_cast<std::uint8_t>(count[x] + (d <= radius[x] ? 1 : 0));
        }
      }
    } else {
      std::uint16_t* __restrict dist = a.dist;
      const std::uint8_t* __restrict s0 = samples + static_cast<std::size_t>(3 * k) * stride;
      const std::uint8_t* __restrict s1 = s0 + stride;
      const std::uint8_t* __restrict s2 = s1 + stride;
      const std::uint8_t* __restrict f0 = f[0];
      const std::uint8_t* __restrict f1 = f[1];
      const std::uint8_t* __restrict f2 = f[2];
      for (int i = 0; i < active; ++i) {
        const int x0 = chunks[i] * kChunk;
        for (int x = x0; x < x0 + kChunk; ++x) {
          dist[x] = static_cast<std::uint16_t>(std::max(f0[x], s0[x]) - std::min(f0[x], s0[x]) +
                                               std::max(f1[x], s1[x]) - std::min(f1[x], s1[x]) +
                                               std::max(f2[x], s2[x]) - std::min(f2[x], s2[x]));
        }
        for (int x = x0; x < x0 + kChunk; ++x) {
          const std::uint16_t radius3 = static_cast<std::uint16_t>(3 * radius[x]);
          count[x] = static_cast<std::uint8_t>(count[x] + (dist[x] <= radius3 ? 1 : 0));
        }
      }
    }
    if (k + 1 >= min_matches_i) {
      int kept = 0;
      for (int i = 0; i < active; ++i) {
        const int x0 = chunks[i] * kChunk;
        std::uint8_t lowest = 255;
        for (int x = x0; x < x0 + kChunk; ++x) lowest = std::min(lowest, count[x]);
        if (lowest < min_matches) chunks[kept++] = chunks[i];
      }
      active = kept;
    }
  }
  // Foreground only in the chunks still undecided (in increasing order).
  ClearColumns(out, previous.begin, previous.end);
  int lo = w, hi = 0, fg = 0;
  for (int i = 0; i < active; ++i) {
    const int x0 = chunks[i] * kChunk, x1 = std::min(x0 + kChunk, w);
    int chunk_fg = 0;
    for (int x = x0; x < x1; ++x) {
      const std::uint8_t v = count[x] < min_matches ? 255 : 0;
      out[x] = v;
      chunk_fg += v & 1;
    }
    if (chunk_fg == 0) continue;
    fg += chunk_fg;
    int first = x0, last = x1 - 1;
    while (count[first] >= min_matches) ++first;
    while (count[last] >= min_matches) --last;
    lo = std::min(lo, first);
    hi = last + 1;
  }
  *count_out += fg;
  return fg > 0 ? RowSpan{lo, hi} : RowSpan{};
}

// Sorts the columns of rows[0 .. n) (n rows of w bytes) by the comparators
// of `network`.
SKYWATCH_SIMD_CLONES
void SortColumns(std::uint8_t* rows, int w,
                 const std::vector<std::pair<std::uint8_t, std::uint8_t>>& network) {
  for (const auto& [ia, ib] : network) {
    std::uint8_t* __restrict a = rows + ia * w;
    std::uint8_t* __restrict b = rows + ib * w;
    for (int x = 0; x < w; ++x) {
      const std::uint8_t u = std::min(a[x], b[x]), v = std::max(a[x], b[x]);
      a[x] = u;
      b[x] = v;
    }
  }
}

// From n rows of w column-sorted bytes: shorth[x] = the width of the
// shortest window of h sorted values of column x.
SKYWATCH_SIMD_CLONES
void ColumnShorth(const std::uint8_t* rows, int w, int n, int h, std::uint8_t* __restrict shorth) {
  std::fill(shorth, shorth + w, std::uint8_t{255});
  for (int i = 0; i + h - 1 < n; ++i) {
    const std::uint8_t* __restrict first = rows + i * w;
    const std::uint8_t* __restrict last = rows + (i + h - 1) * w;
    for (int x = 0; x < w; ++x) {
      shorth[x] = std::min(shorth[x], static_cast<std::uint8_t>(last[x] - first[x]));
    }
  }
}

// r[x] = base + the increments inc[j] of the thresholds t[j] <= shorth[x]
// (j < steps): a monotone table of the shorth byte as byte compares the
// compiler vectorises.
SKYWATCH_SIMD_CLONES
void RadiusFromShorth(const std::uint8_t* __restrict shorth, int w, std::uint8_t base,
                      const std::uint8_t* t, const std::uint8_t* inc, int steps,
                      std::uint8_t* __restrict r) {
  for (int x = 0; x < w; ++x) r[x] = base;
  for (int j = 0; j < steps; ++j) {
    const std::uint8_t tj = t[j], incj = inc[j];
    for (int x = 0; x < w; ++x)
      r[x] = static_cast<std::uint8_t>(r[x] + (shorth[x] >= tj ? incj : 0));
  }
}

}  // namespace skywatch::vibe_rows
