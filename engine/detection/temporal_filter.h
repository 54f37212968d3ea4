#pragma once
// Temporal persistence and coherent motion of candidates: small 2D tracklets
// per camera (constant-velocity alpha-beta filter, greedy nearest-neighbour
// association). A candidate is reported only once its tracklet has been seen
// in `confirm_hits` of the last `window` frames and its motion is coherent
// (positions predicted by the tracklet within a fraction of its size).
// Right after the start (or a Reset, when the background model restarts)
// the window is shorter: `confirm_hits` scaled to the frames seen so far, at
// least two (docs/detection.md, "Start-up").
// Clutter from a real sky (cloud edges, swaying leaves, sensor flicker)
// rarely persists at one coherent place; a drone does.
#include <cstdint>
#include <vector>

namespace skywatch {

struct TemporalOptions {
  int window = 5;        // frames of history that count
  int confirm_hits = 3;  // hits among the last `window` frames to report
  int max_misses = 4;    // frames a tracklet coasts before it is dropped
  double gate_px = 6.0;  // association gate: gate_px + gate_rel * size
  double gate_rel = 1.0;
  // Coherence: running RMS of (measured - predicted) position, divided by
  // (size + gate_px), must stay below this to report.
  double max_incoherence = 0.4;
  // Movers that stop (a drone hovering, docs/detection.md "Hovering"): a
  // confirmed tracklet that has travelled more than hold_travel_rel * size +
  // gate_px from where it started is a mover; while it is seen and has not
  // moved that far again for at most hold_frames frames it is held(), and
  // the detector keeps its pixels out of the background model's absorption
  // (VibeOptions::absorb_after_frames). 0 = never held.
  int hold_frames = 900;
  double hold_travel_rel = 2.0;
  void Check() const;
};

struct TrackedPoint {
  double x = 0, y = 0;
  double size = 1;  // max(w, h) in pixels
};

class TemporalFilter {
 public:
  explicit TemporalFilter(TemporalOptions options = {});
  // Associates this frame's points; returns for each point whether it is
  // confirmed (persistent and coherent).
  std::vector<bool> Update(const std::vector<TrackedPoint>& points);
  // The tracklet id of each point of the last Update (same order): stable
  // while the tracklet lives, never reused within one filter (a Reset starts
  // new tracklets with new ids). Read by engine/classification.
  const std::vector<int>& ids() const { return ids_; }
  void Reset() {
    tracklets_.clear();
    frames_seen_ = 0;
  }
  int num_tracklets() const { return static_cast<int>(tracklets_.size()); }
  // The movers seen this Update that stopped at most hold_frames ago or are
  // still moving (see TemporalOptions::hold_frames): where they are now.
  std::vector<TrackedPoint> Held() const;

 private:
  struct Tracklet {
    double x, y, vx = 0, vy = 0, size;
    std::uint32_t hit_bits = 1;  // bit 0 = this frame
    int misses = 0;
    int hits = 1;
    double residual2 = 0;  // running mean of squared normalised residuals
    int id = 0;
    // Where it was when it last travelled hold_travel_rel * size + gate_px,
    // the frames since, and whether it ever did (a mover).
    double anchor_x = 0, anchor_y = 0;
    int still_frames = 0;
    bool mover = false;
  };
  TemporalOptions options_;
  std::vector<Tracklet> tracklets_;
  int frames_seen_ = 0;  // Update calls since the start or Reset, up to window
  int next_id_ = 0;      // not reset: ids stay unique over the filter's life
  std::vector<int> ids_;
};

}  // namespace skywatch
