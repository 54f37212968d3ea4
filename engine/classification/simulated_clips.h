#pragma once
// Labelled clips from the simulator (docs/classification.md "Training
// data"): a preset rendered in process - the frames `skywatch simulate`
// writes to its lossless videos, mono ones as three equal channels as
// OpenCV decodes them - with the detector and the tracklet features on every
// camera, each candidate labelled from that frame's truth: the drones
// (gt_2d.csv), the birds and the aircraft (gt_distractors.csv, projected
// with the rig by the simulator). Insects are clutter for training (the
// spec has no insect class: they are to come out `unknown`) and are scored
// as their own kind.
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "engine/classification/labelled_clips.h"

namespace skywatch {

// Kinds of the simulator's objects, as scored (SimulatedScore).
enum SimKind : int { kSimDrone = 0, kSimBird, kSimAircraft, kSimInsect, kSimNone, kNumSimKinds };
const char* SimKindName(int kind);  // "drone", "bird", "aircraft", "insect", "none"

struct SimulatedClip {
  // One camera of one rendered preset: name "<preset>-s<seed>-<camera>";
  // boxes are the drones, birds and aircraft the camera sees (a square
  // around the truth pixel that MatchBox, growing it by a quarter on each
  // side, makes reach gate_px from it along x and y).
  ClipRecord record;
  std::map<long, std::vector<LabelledBox>> insects;  // scored only
  double frame_rate = 0;
};

struct SimulationOptions {
  double gate_px = 8.0;  // a candidate within gate_px (along x and y) of a truth pixel is on it
  long max_frames = 0;   // 0: the scenario's NumFrames()
};

// Detector options per modality (indexed by Modality).
using DetectorsByModality = std::array<DetectorOptions, kNumModalities>;

// Renders `preset` with `seed` and records every camera (rig order), each
// with the detector of its modality. Modality: the simulator's cameras are
// visible-light cameras, visible when the frames have colour and
// mono-visible when grey (never thermal: `--modality mono-visible` at run
// time, docs/classification.md "Modalities").
std::vector<SimulatedClip> RecordSimulation(const std::string& preset, std::uint64_t seed,
                                            const DetectorsByModality& detectors,
                                            const FeatureOptions& features,
                                            const SimulationOptions& options = {});
// The same detector for every modality.
std::vector<SimulatedClip> RecordSimulation(const std::string& preset, std::uint64_t seed,
                                            const DetectorOptions& detector,
                                            const FeatureOptions& features,
                                            const SimulationOptions& options = {});

// Scores the calls of one simulated clip from `first_frame` on: per kind
// (drone, bird, aircraft, insect, none = on no object) the candidates and
// their calls, and per kind the object-frames the camera sees, detected
// (any candidate on it) and called drone (any candidate on it called drone).
struct SimulatedScore {
  std::array<std::array<long, 4>, kNumSimKinds> calls{};  // [kind][TargetClass]
  std::array<long, kNumSimKinds> seen{}, detected{}, called_drone{};
  // Candidates whose tracklet has fewer than `min_evidence_frames` frames
  // with features (unknown for want of evidence, whatever the model says).
  std::array<long, kNumSimKinds> unsettled{};
  long frames = 0;
  void Add(const SimulatedScore& o);
};
SimulatedScore ScoreSimulated(const SimulatedClip& clip, const std::vector<Classification>& calls,
                              long first_frame, int min_evidence_frames);

}  // namespace skywatch
