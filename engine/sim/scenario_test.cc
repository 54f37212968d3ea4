#include "engine/sim/scenario.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/sim/preset_files.h"
#include "engine/sim/presets.h"

namespace skywatch::sim {
namespace {

using nlohmann::json;

json SmallScenario() {
  return json::parse(R"({
    "duration_s": 1, "frame_rate": 10,
    "rig": {"cameras": [{"id": "c1", "model": "kannala_brandt", "width": 200, "height": 200,
      "fov_deg": 160, "intrinsics": {"fx": 70, "fy": 70, "cx": 99.5, "cy": 99.5, "k": [0,0,0,0]},
      "mount": {"position": [0,0,0]}}]},
    "uavs": [{"id": "u1", "path": {"type": "hover", "position": [0, 0, 30]}}]
  })");
}

std::string ErrorOf(const json& doc) {
  try {
    ScenarioFromJson(doc.dump(), "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, EveryPresetParsesAndRoundTripsThroughItsJson) {
  const auto names = PresetNames();
  ASSERT_EQ(names.size(), 6u);
  for (const std::string& n : names) {
    const Scenario s = PresetScenario(n);
    EXPECT_EQ(s.name, n);
    EXPECT_FALSE(s.description.empty()) << n;
    // What --print-preset prints parses back to the same scenario.
    const Scenario back = ScenarioFromJson(json::parse(PresetJson(n)).dump(2), "printed");
    EXPECT_EQ(back.rig.cameras.size(), s.rig.cameras.size());
    EXPECT_EQ(back.uavs.size(), s.uavs.size());
    EXPECT_EQ(back.NumFrames(), s.NumFrames());
    for (const RigCamera& c : s.rig.cameras) {
      ASSERT_TRUE(c.world_from_cam.has_value());
      // Looking up (tilted by at most 10 degrees).
      EXPECT_GT(c.world_from_cam->rotation.col(2).z(), std::cos(10 * M_PI / 180)) << n;
    }
  }
  EXPECT_EQ(PresetScenario("swarm").uavs.size(), 5u);
  EXPECT_EQ(PresetScenario("swarm").rig.cameras.size(), 4u);
  EXPECT_EQ(PresetScenario("crossing").uavs.size(), 2u);
  EXPECT_EQ(PresetScenario("calibration-flight").mode, Mode::kNir);
  EXPECT_TRUE(PresetScenario("calibration-flight").uavs[0].lamp.has_value());
  EXPECT_EQ(PresetScenario("weather").precipitation.kind, Precipitation::kRain);
  EXPECT_EQ(PresetScenario("mixed").rig.cameras.size(),
            PresetScenario("crossing").rig.cameras.size());
  EXPECT_THROW(PresetJson("nope"), InputError);
}

TEST(Scenario, PresetsAreEmbeddedDataFilesWithTheirIncludesResolved) {
  // Every preset is a file; the parts ("lens/...", "rig/...") are not presets.
  std::vector<std::string> presets, parts;
  for (const PresetFile& f : PresetFiles())
    (f.name.find('/') == std::string::npos ? presets : parts).push_back(f.name);
  EXPECT_EQ(presets, PresetNames());
  EXPECT_FALSE(parts.empty());
  json lens;
  for (const PresetFile& f : PresetFiles())
    if (f.name == "lens/kb160-1024") lens = json::parse(f.text);
  ASSERT_TRUE(lens.contains("intrinsics"));
  for (const std::string& n : PresetNames()) {
    const std::string& text = PresetJson(n);
    EXPECT_EQ(text.find("@include"), std::string::npos) << n;
    // Every camera carries the shared lens, spliced in where the include stood.
    const json preset = json::parse(text);  // named: a range-for over a temporary's member dangles
    for (const json& c : preset.at("rig").at("cameras"))
      for (const auto& [key, value] : lens.items()) EXPECT_EQ(c.at(key), value) << n;
  }
}

TEST(Scenario, DistractorFieldsAreValidatedWithTheirPath) {
  json d = SmallScenario();
  d["insects"] = {{{"id", "fly"}, {"camera", "c9"}}};
  EXPECT_EQ(ErrorOf(d), "s.json: insects[0].camera: no camera 'c9' in rig");
  d["insects"][0]["camera"] = "c1";
  EXPECT_EQ(ErrorOf(d), "");
  d["insects"][0]["distance_m"] = {1.0, 0.5};
  EXPECT_NE(ErrorOf(d).find("s.json: insects[0].distance_m: expected [min, max]"),
            std::string::npos);
  d = SmallScenario();
  d["aircraft"] = {{{"id", "jet"}, {"position", {0, 0, 20}}}};
  EXPECT_EQ(ErrorOf(d), "s.json: aircraft[0].position: an aircraft flies at least 50 m up");
  d = SmallScenario();
  d["birds"] = {{{"id", "b"},
                 {"path", {{"type", "orbit"}, {"center", {0, 0, 30}}}},
                 {"flock", {{"count", 1}}}}};
  EXPECT_NE(ErrorOf(d).find("s.json: birds[0].flock.count:"), std::string::npos);
  d["birds"][0]["flock"] = {{"count", 3}, {"spcing_m", 2}};
  EXPECT_EQ(ErrorOf(d), "s.json: birds[0].flock.spcing_m: unknown key");
  // A flock's members are named <id>-k: one that clashes with another bird is an error.
  d["birds"][0]["flock"] = {{"count", 3}};
  d["birds"].push_back({{"id", "b-2"}, {"path", {{"type", "hover"}, {"position", {0, 0, 9}}}}});
  EXPECT_EQ(ErrorOf(d), "s.json: birds[1].id: duplicate id 'b-2' (flocks expanded)");
  d["birds"].erase(1);
  const Scenario s = ScenarioFromJson(d.dump(), "s.json");
  ASSERT_EQ(s.birds.size(), 3u);
  EXPECT_EQ(s.birds[0].id, "b-1");
  EXPECT_EQ(s.birds[0].follows, -1);
  EXPECT_EQ(s.birds[2].follows, 0);
  EXPECT_EQ(s.birds[0].path.type, PathType::kOrbit);
}

TEST(Scenario, UnknownKeysAreRejectedWithTheirPath) {
  json d = SmallScenario();
  EXPECT_EQ(ErrorOf(d), "");
  d["uavs"][0]["path"]["sped_mps"] = 3;
  EXPECT_EQ(ErrorOf(d), "s.json: uavs[0].path.sped_mps: unknown key");
  d = SmallScenario();
  d["rig"]["cameras"][0]["intrinsics"]["k3"] = 0;
  EXPECT_EQ(ErrorOf(d), "s.json: rig.cameras[0].intrinsics.k3: unknown key");
  d = SmallScenario();
  d["wether"] = json::object();
  EXPECT_EQ(ErrorOf(d), "s.json: wether: unknown key");
}

TEST(Scenario, WrongTypesAndValuesNameThePath) {
  json d = SmallScenario();
  d["duration_s"] = "ten";
  EXPECT_EQ(ErrorOf(d), "s.json: duration_s: expected a number, found string");
  d = SmallScenario();
  d["uavs"][0]["wheelbase_mm"] = -3;
  EXPECT_NE(ErrorOf(d).find("uavs[0].wheelbase_mm: must be in"), std::string::npos);
  d = SmallScenario();
  d["rig"]["cameras"][0]["mount"]["position"] = json::array({0, 0});
  EXPECT_NE(ErrorOf(d).find("rig.cameras[0].mount.position: expected 3 numbers"),
            std::string::npos);
  d = SmallScenario();
  d["uavs"][0]["path"]["type"] = "zigzag";
  EXPECT_NE(ErrorOf(d).find("uavs[0].path.type: unknown path type"), std::string::npos);
  d = SmallScenario();
  d["uavs"].push_back(d["uavs"][0]);
  EXPECT_EQ(ErrorOf(d), "s.json: uavs[1].id: duplicate id 'u1'");
  d = SmallScenario();
  d["rig"]["cameras"][0]["pose"] = {{"R_wc", {1, 0, 0, 0, 1, 0, 0, 0, 1}}, {"t_wc", {0, 0, 0}}};
  EXPECT_NE(ErrorOf(d).find("exactly one of 'pose' or 'mount'"), std::string::npos);
}

TEST(Scenario, NonFiniteNumbersNameThePath) {
  std::string text = SmallScenario().dump();
  // NaN is not JSON: the syntax error still names where it is.
  std::string nan_text = text;
  nan_text.replace(nan_text.find("\"duration_s\":1"), 14, "\"duration_s\":NaN");
  try {
    ScenarioFromJson(nan_text, "s.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.json:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(": duration_s: invalid JSON"), std::string::npos)
        << e.what();
  }
  std::string inf_text = text;
  inf_text.replace(inf_text.find("\"fx\":70"), 7, "\"fx\":1e999");
  try {
    ScenarioFromJson(inf_text, "s.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(": rig.cameras[0].intrinsics.fx: invalid JSON"),
              std::string::npos)
        << e.what();
  }
}

TEST(Scenario, MountTiltsTheOpticalAxisTowardsTheAzimuth) {
  EXPECT_LT((LookUpRotation(0, 0, 0) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  const Eigen::Matrix3d r = LookUpRotation(10, 90, 0);  // towards east
  const Eigen::Vector3d axis = r.col(2);
  EXPECT_NEAR(axis.x(), std::sin(10 * M_PI / 180), 1e-12);
  EXPECT_NEAR(axis.y(), 0, 1e-12);
  EXPECT_NEAR(axis.z(), std::cos(10 * M_PI / 180), 1e-12);
  const Eigen::Vector3d north_axis = LookUpRotation(20, 0, 0).col(2);
  EXPECT_NEAR(north_axis.y(), std::sin(20 * M_PI / 180), 1e-12);
  EXPECT_NEAR(std::abs(r.determinant() - 1), 0, 1e-12);
}

TEST(Scenario, LawnMowerExpandsToLanes) {
  json d = SmallScenario();
  d["uavs"][0]["path"] = {{"type", "lawnmower"},
                          {"corner", {-10, -20}},
                          {"size", {40, 30}},
                          {"spacing_m", 10},
                          {"altitude_m", 33}};
  const Scenario s = ScenarioFromJson(d.dump(), "s.json");
  const auto& p = s.uavs[0].path.points;
  ASSERT_EQ(p.size(), 10u);  // 5 lanes x 2 ends
  EXPECT_EQ(p[0], Eigen::Vector3d(-10, -20, 33));
  EXPECT_EQ(p[1], Eigen::Vector3d(-10, 10, 33));
  EXPECT_EQ(p[2], Eigen::Vector3d(0, 10, 33));
  EXPECT_EQ(p[8], Eigen::Vector3d(30, -20, 33));
  EXPECT_EQ(p[9], Eigen::Vector3d(30, 10, 33));
}

}  // namespace
}  // namespace skywatch::sim
