// Issue 6 acceptance on the simulator's observation mode, in process:
// sim::GenerateObservations -> Localizer -> Tracker, scored against the
// simulator's truth (drones; birds are "don't care"), 10 seeds a scenario.
#include "tests/tracking/sim_tracking.h"

#include <gtest/gtest.h>

#include <iostream>

#include "engine/sim/presets.h"

namespace skywatch::testing {
namespace {

constexpr int kSeeds = 10;

void Print(const std::string& name, int seed, const SimTrackingResult& r) {
  std::cout << name << " seed " << seed << ": MOTA " << r.mot.mota << " IDF1 " << r.identity.idf1
            << " IDSW " << r.mot.id_switches << " FN " << r.mot.false_negatives << " FP "
            << r.mot.false_positives << " of " << r.mot.num_truth << " RMSE " << r.mot.rmse_m
            << " (points " << r.point_rmse_m << ") bird reports " << r.bird_reports
            << " false points " << r.false_points << "/" << r.points << " closest approach "
            << r.min_separation_m << "\n";
}

void ExpectAcceptance(const sim::Scenario& scenario) {
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const SimTrackingResult r = RunSimTracking(scenario, seed);
    Print(scenario.name, seed, r);
    EXPECT_GE(r.mot.mota, 0.95) << scenario.name << " seed " << seed;
    EXPECT_GE(r.identity.idf1, 0.95) << scenario.name << " seed " << seed;
    EXPECT_EQ(r.mot.id_switches, 0) << scenario.name << " seed " << seed;
    EXPECT_EQ(r.mot.false_positives, 0) << scenario.name << " seed " << seed;
    EXPECT_LT(r.mot.rmse_m, r.point_rmse_m) << scenario.name << " seed " << seed;
  }
}

// The preset as it is: 4 s at 20 fps, so every frame of confirmation delay
// costs 1/80 of a drone's MOTA; with the score rule three-view drones are
// confirmed on their 4th point (docs/tracking.md).
TEST(SimTracking, CrossingPresetTenSeeds) {
  const sim::Scenario scenario = sim::PresetScenario("crossing");
  ExpectAcceptance(scenario);
}

TEST(SimTracking, TwoDronesCrossingAt30To150DegreesWithTenPercentMisses) {
  for (double angle : {30.0, 60.0, 90.0, 120.0, 150.0})
    ExpectAcceptance(CrossingScenario(2, angle));
}

TEST(SimTracking, ThreeToFiveDronesCrossingOnePoint) {
  ExpectAcceptance(CrossingScenario(3, 60.0));
  ExpectAcceptance(CrossingScenario(4, 45.0));
  ExpectAcceptance(CrossingScenario(5, 36.0));
}

// Track-aided association (Localizer::Localize with the tracker's
// predictions) against the plain localiser on the same candidates, and the
// track prior of the negative-evidence test (LocalizerOptions::
// track_prior_odds) against none. The observation simulator gives every
// drone its own candidate, never a merged blob, so the merged-blob rule
// (LocalizerOptions::merged_blob_radius_rad) can only cost views here (a
// drone beside a missed neighbour): the association is compared without it,
// and the defaults (with it) must not make more MOT errors, false tracks or
// switches.
TEST(SimTracking, TrackAidedAssociationInCrowdedFrames) {
  std::vector<sim::Scenario> scenarios = {sim::PresetScenario("swarm"), FormationScenario(5, 2.0),
                                          FormationScenario(6, 1.5), FormationScenario(8, 1.2)};
  enum { kPlain, kAidedNoPrior, kAided, kDefaults, kVariants };
  const char* names[kVariants] = {" plain", " aided, no track prior", " aided",
                                  " aided, merged-blob rule (defaults)"};
  for (const sim::Scenario& scenario : scenarios) {
    std::int64_t false_points[kVariants] = {}, errors[kVariants] = {}, switches[kVariants] = {};
    std::int64_t drone_points[kVariants] = {}, false_positives[kVariants] = {};
    for (int seed = 1; seed <= kSeeds; ++seed) {
      for (int v = 0; v < kVariants; ++v) {
        SimTrackingOptions o;
        o.track_aided = v != kPlain;
        if (v == kAidedNoPrior) o.localizer.track_prior_odds = 1.0;
        if (v != kDefaults) o.localizer.merged_blob_radius_rad = 0.0;
        const SimTrackingResult r = RunSimTracking(scenario, seed, o);
        Print(scenario.name + names[v], seed, r);
        false_points[v] += r.false_points;
        drone_points[v] += r.drone_points;
        errors[v] += r.mot.false_negatives + r.mot.false_positives + r.mot.id_switches;
        switches[v] += r.mot.id_switches;
        false_positives[v] += r.mot.false_positives;
      }
    }
    std::cout << scenario.name << " totals plain / aided without track prior / aided:";
    for (int v = 0; v < kVariants; ++v)
      std::cout << " | false points " << false_points[v] << " drone points " << drone_points[v]
                << " MOT errors " << errors[v] << " FP " << false_positives[v] << " IDSW "
                << switches[v];
    std::cout << "\n";
    // Never worse; in the formations (aligned with a baseline) most ghost
    // triangulations are gone and more drone points are found.
    EXPECT_LE(errors[kAided], errors[kPlain]) << scenario.name;
    EXPECT_LE(switches[kAided], switches[kPlain]) << scenario.name;
    // Also at start-up in the formations, where a fast-confirmed tentative
    // track could hop from drone to drone (ambiguous hits do not score).
    EXPECT_EQ(switches[kAided], 0) << scenario.name;
    EXPECT_LE(false_points[kAided], false_points[kPlain]) << scenario.name;
    EXPECT_GE(drone_points[kAided], drone_points[kPlain]) << scenario.name;
    if (scenario.name.rfind("formation", 0) == 0) {
      EXPECT_LE(5 * false_points[kAided], false_points[kPlain]) << scenario.name;
      EXPECT_GT(drone_points[kAided], drone_points[kPlain] + drone_points[kPlain] / 50)
          << scenario.name;
    }
    // The track prior keeps more of the tracked drones' two-view points
    // without feeding ghosts to the tracks: no more false points, false
    // positives or MOT errors than without it.
    EXPECT_LE(false_points[kAided], false_points[kAidedNoPrior]) << scenario.name;
    EXPECT_LE(false_positives[kAided], false_positives[kAidedNoPrior]) << scenario.name;
    EXPECT_LE(errors[kAided], errors[kAidedNoPrior]) << scenario.name;
    EXPECT_GE(drone_points[kAided], drone_points[kAidedNoPrior]) << scenario.name;
    // The defaults: views of drones beside a missed neighbour are left out,
    // and no more than 1 % more MOT errors (measured: the same or 2 more),
    // no false track and no switch.
    EXPECT_LE(errors[kDefaults], errors[kPlain]) << scenario.name;
    EXPECT_LE(100 * errors[kDefaults], 101 * errors[kAided]) << scenario.name;
    EXPECT_EQ(false_positives[kDefaults], 0) << scenario.name;
    EXPECT_EQ(switches[kDefaults], 0) << scenario.name;
  }
}

}  // namespace
}  // namespace skywatch::testing
