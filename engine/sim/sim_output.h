#pragma once
// Writes a simulation to a folder (what `skywatch simulate` does):
//   DIR/rig.json       the true calibration (rig file format)
//   DIR/gt.csv         frame,t,uav_id,x,y,z (spec)
//   DIR/gt_2d.csv      frame,t,uav_id,camera,x,y,visible (per-camera truth)
//   DIR/gt_distractors.csv  frame,t,id,kind,x,y,z (birds: not targets, "don't
//                      care" for the evaluation; kind = "bird")
//   DIR/<camera>.avi   one lossless FFV1 video per camera, or, in
//                      observation mode, DIR/observations.csv instead.
// Every file is written under a temporary name and renamed when complete.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/sim/scenario.h"
#include "engine/sim/world.h"

namespace skywatch::sim {

// Extension and FourCC of the videos: FFV1 in AVI is lossless, read back
// bit-exactly by OpenCV/FFmpeg, and (unlike Matroska, which stamps a random
// segment id) gives the same bytes for the same frames.
inline constexpr const char* kVideoExtension = "avi";

struct SimulationSummary {
  long frames = 0;
  std::vector<std::string> files;  // written, full paths
};

void WriteGroundTruth2d(const std::string& path, const Rig& rig,
                        const std::vector<FrameTruth>& truth);

// Truth of the distractors, one row per object per frame: birds, insects,
// aircraft (`kind` bird, insect, aircraft).
void WriteDistractorTruth(const std::string& path, const std::vector<FrameTruth>& truth);

// Throws InputError when the folder cannot be created or a file written.
SimulationSummary RunSimulation(const Scenario& scenario, std::uint64_t seed,
                                const std::string& out_dir, bool observations_only);

}  // namespace skywatch::sim
