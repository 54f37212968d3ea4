#pragma once
// Per-camera tracklet features for telling drones from birds and aircraft
// (docs/classification.md "Features"). A tracklet is the detector's temporal
// filter tracklet (Candidate::tracklet); its history holds the last
// `window_frames` observations, each with a measurement of the candidate's
// image patch (polarity and contrast against the sky around it).
#include <array>
#include <deque>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "engine/detection/detector.h"

namespace skywatch {

// The candidate's patch against the sky around it (grey frame).
struct PatchMeasure {
  double sky = 0;       // median of a ring around the box, grey levels
  double bright = 0;    // max(pixel - sky) over the box, >= 0
  double dark = 0;      // max(sky - pixel) over the box, >= 0
  double polarity = 0;  // (bright - dark) / (bright + dark + 1): > 0 brighter than the sky
  double signal = 0;    // sum over the box of |pixel - sky| above 3 ring sigmas
};
// `grey`: 8-bit mono, BGR or BGRA (BGR read as its luma). Ring of width max(3 px, half the box's
// larger side), subsampled to a few hundred pixels; boxes clipped to the image.
PatchMeasure MeasurePatch(const cv::Mat& grey, const Candidate& c);

// Fraction of the power of the linearly detrended, Hann-windowed `series`
// (uniform samples at `fps`) in [lo_hz, hi_hz], DC left out; 0 for a series
// without variation or shorter than 4 samples.
double BandPowerFraction(const std::vector<double>& series, double fps, double lo_hz, double hi_hz);
// RMS amplitude of the detrended series' components in [lo_hz, hi_hz] (same
// units as the series).
double BandAmplitude(const std::vector<double>& series, double fps, double lo_hz, double hi_hz);
// Mean curvature (1/px) of a path: Menger curvature of point triples
// (i, i+k, i+2k) whose chords are at least `min_chord_px`; 0 when no triple
// qualifies. A circle of radius r gives 1/r, a straight line 0.
double PathCurvature(const std::vector<double>& xs, const std::vector<double>& ys,
                     double min_chord_px);

struct FeatureOptions {
  int window_frames = 30;    // sliding window (1 s at 30 fps)
  int min_observations = 8;  // observations in the window before features exist
  double fps = 30.0;         // frame rate of the camera (series are per frame)
  double band_lo_hz = 2.0;   // wing beat band
  double band_hi_hz = 15.0;
  // A tracklet whose first observation is within edge_margin_px +
  // edge_margin_rel * size of the image border "entered from the edge".
  double edge_margin_px = 4.0;
  double edge_margin_rel = 1.0;
  void Check() const;  // throws std::invalid_argument naming the field
};

enum Feature : int {
  kLogSize = 0,         // log mean max(w, h), px
  kLogArea,             // log mean foreground area, px
  kSizeChange,          // |slope of log size| per second
  kAreaCv,              // std / mean of the area
  kFill,                // mean area / (w h)
  kAspect,              // mean min(w, h) / max(w, h)
  kPolarity,            // mean patch polarity (> 0 brighter than the sky)
  kLogContrast,         // log(1 + mean max(bright, dark))
  kLogScore,            // log mean detector score (local contrast)
  kContrastCv,          // std / mean of max(bright, dark)
  kAreaBandFraction,    // band power fraction of log area
  kAreaBandAmplitude,   // band RMS of log area
  kSignalBandFraction,  // band power fraction of log(1 + signal)
  kSignalBandAmplitude,
  kLogSpeed,          // log(1 + image speed px/s)
  kLogRelativeSpeed,  // log(1 + speed / size): body lengths per second
  kCurvature,         // log(1 + size * curvature)
  kStraightness,      // net displacement / path length (3-frame smoothed)
  kJitter,            // RMS residual of a quadratic path fit / size
  kSpeedCv,           // std / mean of the 5-frame chord speed (accelerating, hovering)
  kEnteredFromEdge,   // 1: first seen at the image border
  kNumFeatures
};
const std::array<const char*, kNumFeatures>& FeatureNames();
using FeatureVector = std::array<double, kNumFeatures>;

struct TrackletObservation {
  long frame = 0;
  Candidate candidate;
  PatchMeasure patch;
};

// One tracklet's sliding window.
class TrackletHistory {
 public:
  TrackletHistory() = default;
  TrackletHistory(int id, bool entered_from_edge)
      : id_(id), entered_from_edge_(entered_from_edge) {}
  void Add(const TrackletObservation& o, int window_frames);
  // Features over the window ending at the last observation; false while the
  // window holds fewer than options.min_observations observations.
  bool Features(const FeatureOptions& options, FeatureVector* out) const;
  int id() const { return id_; }
  long last_frame() const { return window_.empty() ? -1 : window_.back().frame; }
  long observations() const { return observations_; }
  bool entered_from_edge() const { return entered_from_edge_; }

 private:
  int id_ = -1;
  bool entered_from_edge_ = false;
  long observations_ = 0;
  std::deque<TrackletObservation> window_;
};

// True when `c` lies within the edge margin of a width x height image.
bool AtImageEdge(const Candidate& c, int width, int height, const FeatureOptions& options);

// The histories of one camera's tracklets: give it every frame with that
// frame's candidates (Candidate::tracklet from the detector); per candidate it
// says whether the tracklet has features yet and gives them. Tracklets not
// seen for `forget_after_frames` frames are dropped. One per camera.
class TrackletFeatureTracker {
 public:
  explicit TrackletFeatureTracker(FeatureOptions options = {}, int forget_after_frames = 15);
  // `frame`: 8-bit mono, BGR or BGRA, the frame the detector saw.
  // has_features[i] = 1 when features[i] is set; candidates with
  // tracklet < 0 never have features.
  void Process(const cv::Mat& frame, const std::vector<Candidate>& candidates,
               std::vector<char>* has_features, std::vector<FeatureVector>* features);
  long frame() const { return frame_; }
  int num_tracklets() const { return static_cast<int>(tracklets_.size()); }

 private:
  FeatureOptions options_;
  int forget_after_frames_;
  long frame_ = -1;
  std::map<int, TrackletHistory> tracklets_;
};

}  // namespace skywatch
