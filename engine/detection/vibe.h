#pragma once
// ViBe background subtraction (O. Barnich, M. Van Droogenbroeck, "ViBe: A
// universal background subtraction algorithm for video sequences", IEEE TIP
// 20(6), 2011), written from the paper.
//
// Each pixel keeps N samples of past values. A pixel is background when at
// least #min samples lie within radius R of its current value. Background
// pixels update the model conservatively: with probability 1/phi one random
// sample of the pixel is replaced by the current value, and, independently
// with probability 1/phi, one random sample of a random 8-neighbour (spatial
// propagation, which also erodes ghosts from their borders).
//
// Layout for speed: the samples are stored row by row, [y][k][c][x]: a row
// of the image holds its N samples as N (x channels) rows of bytes, each
// padded to a multiple of 64 columns, so the classification is N passes of
// byte arithmetic over a row that the compiler vectorises (no intrinsics; on
// x86-64 Linux with GCC the row function has AVX2 and AVX-512 clones chosen
// at load time, the baseline build stays SSE2), and a row's model is one
// contiguous block (20 KB at 1024 columns) that the row's updates, its
// neighbours' propagations and the radius refresh touch. The row is worked
// in chunks of 64 columns: a chunk is dropped as soon as each of its pixels
// has #min matches (most sky chunks after two planes), so only the chunks
// around a target or a noisy pixel read the later planes. Each row is
// updated right after the next row is classified (the classification of a
// row sees the model before any update of that frame, as in the paper).
// Random numbers come from precomputed tables as in the authors' reference
// code.
#include <cstdint>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

namespace skywatch {

// Columns [begin, end) of one image row that hold every non-zero pixel of a
// mask row (begin == end: the row is empty). Lets later stages skip empty sky.
struct RowSpan {
  int begin = 0, end = 0;
  bool empty() const { return begin >= end; }
};

struct VibeOptions {
  int num_samples = 20;   // N
  int radius = 20;        // R, in grey levels (colour: L1 over 3 channels <= 3R);
                          // with adaptive_radius the upper bound of each pixel's R
  int min_matches = 2;    // #min
  int subsampling = 16;   // phi: time subsampling factor of the updates
  bool propagate = true;  // spatial propagation of updates to a neighbour
  // A pixel that stays foreground this many frames in a row is used to update
  // the model anyway, so that objects that stopped (and ghosts of objects
  // that left) melt into the background. 0 disables it.
  int absorb_after_frames = 90;
  // Per-pixel matching radius (in the spirit of ViBe+ and PBAS; off by
  // default, see docs/detection.md for the measured trade-off): each pixel's
  // R is radius_per_sigma times the noise of its own samples (a robust sigma:
  // the shortest window holding radius_window of them, see NoiseSigma;
  // colour: the mean over the channels), at least min_radius and at most
  // `radius`. A calm sky pixel gets a small R, so faint point targets cross
  // it, while cluttered pixels keep up to the paper's R. Recomputed for
  // 1/radius_refresh_frames of the rows each frame (all rows at Initialize).
  bool adaptive_radius = false;
  double radius_window = 0.5;
  int min_radius = 6;
  double radius_per_sigma = 4.0;
  int radius_refresh_frames = 16;
  // Start-up without the first frame's objects in the model
  // (docs/detection.md "Start-up"). At (re-)initialisation a pixel that
  // differs from the median of its bootstrap_window_px x bootstrap_window_px
  // neighbourhood by more than the matching radius for the frame's noise (a
  // small object - a drone, a bird - or fine texture) takes its samples from
  // that median instead of from the frame. For bootstrap_frames frames such
  // a pixel is foreground only when it also differs from its own first-frame
  // value (so static texture is not foreground, but an object that moves off
  // its first-frame place is, without a ghost and without the 3x3 sampling
  // widening its footprint); after them the pixels that still match their
  // first-frame value (static) are absorbed. 0 = the paper's initialisation
  // from the frame's own pixels everywhere.
  int bootstrap_window_px = 15;
  int bootstrap_frames = 8;
  // The random tables (std::mt19937(seed)) and where each row's draws start
  // in them (xorshift32 from seed ^ 0x9e3779b9, one step a row).
  std::uint32_t seed = 1;
  void Check() const;  // throws std::invalid_argument naming the bad field
};

class Vibe {
 public:
  explicit Vibe(VibeOptions options = {});

  // (Re-)initialises the model from one frame (CV_8UC1 or CV_8UC3): every
  // sample is the value of a random pixel of the 3x3 neighbourhood.
  void Initialize(const cv::Mat& frame);
  bool initialized() const { return width_ > 0; }
  int width() const { return width_; }
  int height() const { return height_; }
  int channels() const { return channels_; }

  // Classifies `frame` (same size and type as at Initialize) into
  // `foreground` (CV_8UC1, 255 = foreground) and updates the model.
  void Apply(const cv::Mat& frame, cv::Mat* foreground);
  // The same, into the model's own mask (foreground()); the cheaper form:
  // only the rows and columns that held foreground are cleared and written.
  void Apply(const cv::Mat& frame);
  // The last foreground mask (CV_8UC1, 255 = foreground), its per-row spans
  // and its number of foreground pixels.
  const cv::Mat& foreground() const { return foreground_; }
  const std::vector<RowSpan>& foreground_spans() const { return spans_; }
  long foreground_count() const { return foreground_count_; }

  // Replaces every sample of the pixels of `roi` where `which` is non-zero
  // (CV_8UC1, roi-sized) by the current value: used to absorb a ghost at once.
  void Absorb(const cv::Mat& frame, const cv::Rect& roi, const cv::Mat& which);
  // Pixels inside these boxes are not absorbed by absorb_after_frames (they
  // still update the model when they are background) from the next Apply on,
  // until the next call or Initialize: the detector holds the targets that
  // stopped (TemporalFilter::Held, docs/detection.md "Hovering").
  void HoldFromAbsorption(std::vector<cv::Rect> boxes);

  // Mean of the samples of pixel (x, y) in channel c: the background estimate.
  float BackgroundMean(int x, int y, int c = 0) const;
  // Median of the samples of pixel (x, y) in channel c: a background
  // estimate that a minority of stale samples (a ghost's rim, the trail of a
  // slow object) does not pull.
  float BackgroundMedian(int x, int y, int c = 0) const;
  // BackgroundMedian(x, y, c) of the pixels x0 <= x < x1 of row y, into
  // out[x - x0]: the same values, for a row at once (a sorting network over
  // the row's samples, vectorised).
  void BackgroundMedians(int y, int x0, int x1, int c, float* out) const;
  // The samples of pixel (x, y), channel c (for inspection and tests).
  std::vector<std::uint8_t> Samples(int x, int y, int c = 0) const;
  // Matching radius of pixel (x, y) in grey levels (per channel): the last
  // refresh's RadiusFromSigma(NoiseSigma(x, y)), or `radius` when the
  // radius is not adaptive.
  int Radius(int x, int y) const { return radius_[static_cast<std::size_t>(y) * stride_ + x]; }
  // Robust noise of pixel (x, y) from its current samples, grey levels: the
  // width of the shortest window that holds radius_window of them (sorted)
  // over that width's mean for unit Gaussian noise (0.94 for half of 20);
  // colour: the mean over the channels. A minority of stale samples (a
  // ghost's rim, a slow object's trail) does not move it.
  float NoiseSigma(int x, int y) const;
  int RadiusFromSigma(float sigma) const;

  const VibeOptions& options() const { return options_; }
  // Pixels given samples from the neighbourhood median at the last
  // Initialize (see VibeOptions::bootstrap_window_px).
  long bootstrapped_pixels() const { return bootstrapped_; }
  // Those pixels as a mask of the last Initialize's frame (CV_8UC1, 1 =
  // differs from its neighbourhood median: the frame's small objects and
  // fine texture); empty when the bootstrap is off. The detector takes the
  // objects among them as the temporal filter's first observations.
  const cv::Mat& initial_objects() const { return initial_objects_; }

 private:
  // One frame's pass over the bootstrapped pixels, row by row in the order of
  // boot_pixels_ (ascending): `next` is the first pixel not yet visited, `t`
  // the neighbour table's position of the last frame's re-initialisation.
  struct BootstrapPass {
    bool active = false;  // a bootstrap frame
    bool last = false;    // its last: pixels are re-initialised, then dropped
    std::size_t next = 0;
    int t = 0;
  };
  // Classifies row y (SegmentRow) into foreground_ and spans_[y]; in a
  // bootstrap frame (`boot`) from BootstrapSegmentationRow.
  void SegmentRow(const cv::Mat& frame, int y, const BootstrapPass* boot = nullptr);
  // The consecutive-foreground counters and the conservative updates
  // (self and propagation) of row y; propagation writes rows y-1 .. y+1.
  void UpdateRow(const cv::Mat& frame, int y);
  // Recomputes the radius of rows [y0, y1) from their samples.
  void RefreshRadius(int y0, int y1);
  // Initialize's bootstrap (see VibeOptions::bootstrap_window_px): records
  // the small-object pixels and returns the frame with them replaced by the
  // neighbourhood median (the frame itself when the bootstrap is off).
  cv::Mat Bootstrap(const cv::Mat& frame);
  // Row y of the pass, right after SegmentRow(y) and before any update that
  // writes row y (row y - 1's): clears the foreground of bootstrapped pixels
  // that match their first-frame value; at the last frame re-initialises
  // them. The same as correcting the whole mask before any update.
  void ApplyBootstrapRow(const cv::Mat& frame, int y, BootstrapPass* pass);
  // Bootstrapped pixel i, at (x, y): within its radius of its first-frame
  // value (`frame_row` is row y).
  bool BootstrappedUnchanged(const std::uint8_t* frame_row, std::size_t i, int x, int y) const;
  // What row y's segmentation reads in a bootstrap frame (one channel): the
  // frame's row with each bootstrapped pixel that is unchanged replaced by
  // its sample 0, which it matches at once, so the chunk's early exit is not
  // lost to it (a bootstrapped pixel is foreground against its
  // median-replaced samples); the frame's own row when the row has none.
  // Only those pixels' mask can differ, and ApplyBootstrapRow clears it:
  // the same mask after the correction.
  const std::uint8_t* BootstrapSegmentationRow(const cv::Mat& frame, int y,
                                               const BootstrapPass& pass);
  // Sample k, channel c of the pixels of row y (stride_ bytes, width_ used).
  std::uint8_t* SampleRow(int y, int k, int c) {
    return samples_.data() +
           ((static_cast<std::size_t>(y) * options_.num_samples + k) * channels_ + c) * stride_;
  }
  const std::uint8_t* SampleRow(int y, int k, int c) const {
    return samples_.data() +
           ((static_cast<std::size_t>(y) * options_.num_samples + k) * channels_ + c) * stride_;
  }

  VibeOptions options_;
  int width_ = 0, height_ = 0, channels_ = 0;
  int stride_ = 0;  // width_ rounded up to whole chunks of 64 columns
  std::size_t plane_size_ = 0;
  std::vector<std::uint8_t> samples_;   // [y][k][c][stride_]
  std::vector<std::uint8_t> fg_run_;    // consecutive foreground frames, saturating
  std::vector<std::uint8_t> run_rows_;  // per row: some fg_run_ value is non-zero
  std::vector<cv::Rect> held_;          // HoldFromAbsorption's boxes
  cv::Mat foreground_;
  std::vector<RowSpan> spans_;  // of foreground_ (empty vector: not yet written)
  long foreground_count_ = 0;
  std::vector<cv::Mat> split_;                // colour input split into planes
  std::vector<std::uint8_t> row_count_;       // per-row match counters (stride_)
  std::vector<std::int8_t> row_dx_, row_dy_;  // Initialize: a row's neighbour offsets
  std::vector<std::uint8_t> row_frame_;       // Segment: a frame row per channel, padded
  std::vector<std::uint8_t> boot_row_;        // BootstrapSegmentationRow's row
  std::vector<std::uint16_t> row_dist_;       // per-row colour distance (stride_)
  std::vector<std::uint16_t> row_chunks_;     // Segment: a row's undecided chunks
  std::vector<std::uint8_t> radius_;          // per-pixel matching radius, [y][stride_]
  // Radius refresh: per-row scratch, the sorting network of N samples.
  std::vector<float> row_sigma_;
  std::vector<std::uint8_t> row_shorth_, sort_rows_;
  std::vector<std::pair<std::uint8_t, std::uint8_t>> network_;
  // One channel: R as a step function of the shorth byte (base, then +inc
  // from each threshold on), RadiusFromSigma(shorth / width_per_sigma_).
  std::uint8_t radius_base_ = 0;
  std::vector<std::uint8_t> radius_thresholds_, radius_increments_;
  int window_ = 10;                         // samples in the shortest window
  float width_per_sigma_ = 1;               // its expected width for unit Gaussian noise
  int refresh_row_ = 0;                     // next row of the radius refresh
  std::vector<std::uint32_t> boot_pixels_;  // bootstrapped pixels still pending
  std::vector<std::uint8_t> boot_values_;   // their first-frame values (channels each)
  cv::Mat boot_mask_;                       // during Initialize: 1 = bootstrapped
  cv::Mat initial_objects_;                 // boot_mask_ after Initialize
  int boot_frames_left_ = 0;
  long bootstrapped_ = 0;

  // Random tables (reference implementation style).
  static constexpr int kTableSize = 4096;  // > any row width / subsampling
  std::vector<std::uint16_t> jump_;        // 1 .. 2*phi-1, mean phi
  std::vector<std::uint8_t> sample_idx_;   // 0 .. N-1
  std::vector<std::int8_t> neighbour_dx_, neighbour_dy_;
  // Where a row's draws start in the tables: a fresh draw per row
  // (NextRowStart), as the authors' code draws a random shift per row.
  std::uint32_t row_draw_ = 0;
  int NextRowStart();
};

}  // namespace skywatch
