#pragma once
// The detection stage of one camera: ViBe background model, camera mask,
// global-change handling, median filter, connected components and region
// merging, candidate measurement (sub-pixel centre weighted by the absolute
// difference to the background estimate, box, area, local contrast), and a
// temporal filter (persistence and coherent motion). One instance per camera;
// not thread-safe (the live pipeline gives each camera its own worker).
// docs/detection.md explains every choice.
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "engine/core/observation.h"
#include "engine/detection/point_targets.h"
#include "engine/detection/regions.h"
#include "engine/detection/temporal_filter.h"
#include "engine/detection/vibe.h"

namespace skywatch {

struct Candidate {
  double x = 0, y = 0;  // sub-pixel centre, raw pixels (0,0 = centre of top-left pixel)
  double w = 0, h = 0;  // bounding box of the foreground pixels
  int area = 0;         // foreground pixels
  double score = 0;     // local contrast: signal / local background noise
  // Id of the candidate's per-camera tracklet in the temporal filter: stable
  // over frames within one Detector, never reused; -1 without the temporal
  // filter. Not part of the observation row (engine/classification reads it).
  int tracklet = -1;
};

// A candidate of camera `camera` at frame `frame` (time t, seconds) as a row
// of the observation format (spec: frame,t,camera,x,y,w,h,score).
inline Observation2d ToObservation(const Candidate& c, FrameIndex frame, double t,
                                   const CameraId& camera) {
  Observation2d o;
  o.frame = frame;
  o.t = t;
  o.camera = camera;
  o.x = c.x;
  o.y = c.y;
  o.w = c.w;
  o.h = c.h;
  o.score = c.score;
  return o;
}

enum class ColourMode {
  kAuto,    // colour model only when the first frame really has colour
  kMono,    // always convert to grey
  kColour,  // colour model for 3-channel input
};

struct DetectorOptions {
  VibeOptions vibe;
  RegionOptions regions;
  TemporalOptions temporal;
  ColourMode colour = ColourMode::kAuto;
  int median_size = 3;  // median filter of the foreground mask; 1 = off
  // Unresolved targets the median removes (one or two pixels), put back when
  // they stand out from their noise (point_targets.h; off by default).
  PointTargetOptions point_targets;
  // More foreground than this fraction of the unmasked image is a global
  // change (cloud shadow, auto exposure, camera knock): the model is
  // re-initialised from the current frame and the frame yields nothing.
  double reinit_foreground_fraction = 0.3;
  // Frames after (re-)initialisation during which nothing is reported. 0
  // since the start-up bootstrap (VibeOptions::bootstrap_window_px) keeps the
  // first frame's small objects out of the model: they leave no ghosts to
  // wait for (docs/detection.md "Start-up"); it was 2.
  int warmup_frames = 0;
  // Local contrast: mean |frame - background| of the region's pixels over the
  // RMS of (frame - background) in a ring around it (width
  // max(ring_px, ring_rel * size)), floored at noise_floor grey levels.
  double min_contrast = 4.0;
  double ring_px = 4.0;
  double ring_rel = 0.5;
  double noise_floor = 2.0;
  // Ghost test: a real object makes the current frame differ from its
  // surroundings, a ghost (the place an object left, or a model that lags)
  // makes the model differ from them. With D_frame = |mean frame value of
  // the region - mean of the ring| and D_model = |mean background estimate
  // of the region - mean of the ring|, D_frame < ghost_ratio * D_model is a
  // ghost; its pixels are absorbed into the background model at once.
  double ghost_ratio = 1.0;
  bool use_temporal_filter = true;
  void Check() const;  // throws std::invalid_argument naming the bad field
};

struct DetectorStats {
  long frames = 0;
  long reinitializations = 0;
  long point_targets = 0;  // points put back after the median (two pixels each)
  long raw_regions = 0;    // after merging and size/shape limits
  long low_contrast = 0;   // rejected by the contrast test
  long ghosts = 0;         // rejected (and absorbed) by the ghost test
  long unconfirmed = 0;    // rejected by the temporal filter
  long candidates = 0;     // reported
};

class Detector {
 public:
  explicit Detector(DetectorOptions options = {});
  // Per-camera mask: CV_8UC1, 0 = ignore. Must match the frame size (checked
  // on every frame; a mismatch throws InputError).
  void SetMask(const cv::Mat& mask);
  // One frame (CV_8UC1, CV_8UC3 BGR or CV_8UC4 BGRA; all frames of a camera
  // the same size). Throws InputError for an empty frame or a size change.
  std::vector<Candidate> Process(const cv::Mat& frame);
  // The last foreground mask after masking and the median filter.
  const cv::Mat& foreground() const { return filtered_; }
  const DetectorStats& stats() const { return stats_; }
  const DetectorOptions& options() const { return options_; }

 private:
  cv::Mat Prepare(const cv::Mat& frame);
  struct Measurement {
    Candidate candidate;
    double model_contrast = 0;  // vs the background model (the score)
    double frame_step = 0;      // D_frame of the ghost test
    double model_step = 0;      // D_model
  };
  // A region's pixels: foreground of the box whose label passes `member`.
  using Member = std::function<bool(int label)>;
  bool MeasureRegion(const cv::Mat& labels, const Region& box, const Member& member,
                     const cv::Mat& image, Measurement* out) const;
  void AbsorbRegion(const cv::Mat& labels, const Region& box, const Member& member,
                    const cv::Mat& image);
  // Keeps the temporal filter's stopped movers (a hovering drone) out of the
  // model's absorption (TemporalOptions::hold_frames).
  void HoldStoppedMovers();
  bool IsGhost(const Measurement& m) const {
    return m.frame_step < options_.ghost_ratio * m.model_step;
  }
  // (Re)initialises the background model on `image` and restarts the
  // temporal filter with the frame's small objects as its first hits.
  void Initialize(const cv::Mat& image);
  // Foreground pixels of the model's mask inside the camera mask.
  long MaskedCount(const cv::Mat& raw, const std::vector<RowSpan>& spans) const;

  DetectorOptions options_;
  Vibe vibe_;
  TemporalFilter temporal_;
  cv::Mat mask_;
  int mask_area_ = 0;
  cv::Mat foreground_;  // masked model foreground (only for median_size != 3)
  cv::Mat filtered_, labels_;
  cv::Mat previous_;                     // the last frame (only with point_targets)
  std::vector<RowSpan> filtered_spans_;  // of filtered_ (empty: unknown)
  bool use_colour_ = false;
  int frames_since_init_ = 0;
  DetectorStats stats_;
};

}  // namespace skywatch
