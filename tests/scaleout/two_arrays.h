#pragma once
// Two arrays in one site frame (issue 22, docs/scale-out.md "Several
// arrays"): four of the demo's lenses round (0, 0) looking west (array A,
// node e1) and four round (b_x, 0) looking east (array B, node e2), each
// tilted 45 degrees out, and one UAV flying at 40 m, 10 m/s, from 40 m west
// of A to 40 m east of B; no birds, no clutter, so every candidate is the
// UAV's. At b_x = 50 the coverage overlaps over the middle, at 110 it does
// not. The crossing's score against the simulator's truth: who saw the UAV
// frame by frame, which frames have a track on it, with which ids. Shared by
// the offline test (arrays_test.cc) and the one over the broker with two
// `skywatch edge` processes (handover_test.cc).
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "engine/events/events.h"
#include "engine/sim/scenario.h"

namespace skywatch::scaleout::testing {

std::string TwoArraysJson(double b_x);  // the scenario file's text
sim::Scenario TwoArrays(double b_x);

struct Crossing {
  std::map<char, int> seen;     // frames seen by 'A' alone, both ('2'), 'B' alone, neither ('-')
  std::map<char, int> matched;  // of these, frames with a track within 3 m of the UAV
  std::set<TrackId> ids;        // those tracks' ids
  int scored = 0, extra = 0;    // frames scored (from frame 10: the confirmation); other tracks
};

// The fusion's tracks of frames [0, frames) (tracks[k]: frame k's; a frame
// absent counts as no track) scored against the truth of seed 1, printed.
Crossing ScoreCrossing(const sim::Scenario& scenario,
                       const std::map<std::int64_t, std::vector<events::TrackState>>& tracks,
                       std::int64_t frames);

}  // namespace skywatch::scaleout::testing
