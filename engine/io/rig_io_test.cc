#include "engine/io/rig_io.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace skywatch {
namespace {

const char* kRig = R"({
  "version": 1,
  "site": {"name": "test field"},
  "cameras": [
    {"id": "cam1", "model": "kannala_brandt", "width": 1024, "height": 1024, "fov_deg": 150,
     "intrinsics": {"fx": 391.2, "fy": 391.0, "cx": 512.3, "cy": 511.8, "k": [0.01, -0.002, 0.0, 0.0],
                    "vendor_serial": "A1"},
     "pose": {"R_wc": [1,0,0, 0,1,0, 0,0,1], "t_wc": [0,0,0]}, "note": "north mast"},
    {"id": "cam2", "model": "pinhole_radtan", "width": 640, "height": 480,
     "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 240, "dist": [-0.1, 0.01]}},
    {"id": "cam3", "model": "pinhole", "width": 640, "height": 480,
     "intrinsics": {"fx": 500, "fy": 500, "cx": 320, "cy": 240},
     "pose": {"R_wc": [0,-1,0, 1,0,0, 0,0,1], "t_wc": [5,0,1]}}
  ]})";

TEST(RigIo, ParsesAllModels) {
  const Rig rig = ParseRig(kRig, "rig.json");
  ASSERT_EQ(rig.cameras.size(), 3u);
  EXPECT_EQ(rig.cameras[0].camera.model(), CameraModelId::kKannalaBrandt);
  EXPECT_DOUBLE_EQ(*rig.cameras[0].camera.fov_deg(), 150.0);
  EXPECT_DOUBLE_EQ(rig.cameras[0].camera.params()[8], 0.0);  // k2nd absent
  EXPECT_DOUBLE_EQ(rig.cameras[1].camera.params()[5], 0.01);
  EXPECT_DOUBLE_EQ(rig.cameras[1].camera.params()[8], 0.0);  // padded
  EXPECT_FALSE(rig.cameras[1].world_from_cam.has_value());
  EXPECT_DOUBLE_EQ(rig.cameras[2].world_from_cam->rotation(0, 1), -1.0);  // row-major
  EXPECT_DOUBLE_EQ(rig.cameras[2].world_from_cam->translation.x(), 5.0);
  EXPECT_EQ(rig.IndexOf("cam3"), 2);
  EXPECT_FALSE(rig.HasAllPoses());
}

TEST(RigIo, RewritePreservesUnknownFields) {
  const Rig rig = ParseRig(kRig, "rig.json");
  const auto out = nlohmann::json::parse(RigToJson(rig));
  EXPECT_EQ(out["site"]["name"], "test field");
  EXPECT_EQ(out["cameras"][0]["note"], "north mast");
  EXPECT_EQ(out["cameras"][0]["intrinsics"]["vendor_serial"], "A1");
  const Rig again = ParseRig(out.dump(), "again");
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    EXPECT_EQ(again.cameras[i].camera.params(), rig.cameras[i].camera.params());
  }
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseRig(text, "r.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(RigIo, ErrorsNameTheJsonPath) {
  nlohmann::json doc = nlohmann::json::parse(kRig);
  auto with = [&](auto edit) {
    nlohmann::json d = doc;
    edit(d);
    return ErrorOf(d.dump());
  };
  EXPECT_EQ(with([](auto& d) { d["cameras"][0]["intrinsics"]["fx"] = "391"; }),
            "r.json: cameras[0].intrinsics.fx: expected a number, found string");
  EXPECT_EQ(with([](auto& d) { d["cameras"][1].erase("width"); }),
            "r.json: cameras[1]: missing required key 'width'");
  EXPECT_EQ(with([](auto& d) {
              d["cameras"][0]["intrinsics"]["k"] = {1, 2};
            }),
            "r.json: cameras[0].intrinsics.k: expected 4 numbers, found 2");
  EXPECT_EQ(with([](auto& d) { d["cameras"][2]["id"] = "cam1"; }),
            "r.json: cameras[2].id: duplicate camera id 'cam1'");
  EXPECT_EQ(with([](auto& d) {
              d["cameras"][0]["model"] = "fisheye";
            }).rfind("r.json: cameras[0].model: unknown camera model", 0),
            0u);
  EXPECT_EQ(with([](auto& d) {
              d["cameras"][0]["pose"]["R_wc"] = {2, 0, 0, 0, 1, 0, 0, 0, 1};
            }).rfind("r.json: cameras[0].pose.R_wc: not a rotation", 0),
            0u);
  EXPECT_EQ(with([](auto& d) { d["cameras"][0]["width"] = 1e12; }),
            "r.json: cameras[0].width: expected an integer");
  EXPECT_EQ(with([](auto& d) { d["cameras"][0]["width"] = -5; }),
            "r.json: cameras[0].width: must be in [1, 65536]");
  EXPECT_EQ(with([](auto& d) { d["cameras"][0]["intrinsics"]["fx"] = -1; }),
            "r.json: cameras[0]: fx and fy must be positive");
  EXPECT_EQ(with([](auto& d) { d["cameras"] = nlohmann::json::array(); }),
            "r.json: cameras: expected a non-empty array of cameras");
  EXPECT_EQ(ErrorOf("[1,2]"), "r.json: (top level): expected an object, found array");
  EXPECT_EQ(ErrorOf("{\"cameras\": [").rfind("r.json: invalid JSON", 0), 0u);
}

// The optional per-camera "modality" (docs/interfaces-extensions.md): read
// strictly, written when set, "auto" the same as none.
TEST(RigIo, CameraModalityRoundTrips) {
  nlohmann::json doc = nlohmann::json::parse(kRig);
  doc["cameras"][0]["modality"] = "mono-visible";
  doc["cameras"][1]["modality"] = "thermal";
  doc["cameras"][2]["modality"] = "auto";
  const Rig rig = ParseRig(doc.dump(), "r.json");
  EXPECT_EQ(rig.cameras[0].modality, ModalityChoice::kMonoVisible);
  EXPECT_EQ(rig.cameras[1].modality, ModalityChoice::kThermal);
  EXPECT_EQ(rig.cameras[2].modality, ModalityChoice::kAuto);
  EXPECT_EQ(ParseRig(kRig, "r.json").cameras[0].modality, ModalityChoice::kAuto);  // absent
  auto out = nlohmann::json::parse(RigToJson(rig));
  EXPECT_EQ(out["cameras"][0]["modality"], "mono-visible");
  EXPECT_EQ(out["cameras"][1]["modality"], "thermal");
  EXPECT_FALSE(out["cameras"][2].contains("modality"));
  EXPECT_FALSE(nlohmann::json::parse(RigToJson(ParseRig(kRig, "r.json")))["cameras"][0].contains(
      "modality"));
  // Set in code: written; cleared in code: gone from the rewrite.
  Rig edited = ParseRig(out.dump(), "again");
  EXPECT_EQ(edited.cameras[1].modality, ModalityChoice::kThermal);
  edited.cameras[1].modality = ModalityChoice::kAuto;
  edited.cameras[2].modality = ModalityChoice::kVisible;
  out = nlohmann::json::parse(RigToJson(edited));
  EXPECT_FALSE(out["cameras"][1].contains("modality"));
  EXPECT_EQ(out["cameras"][2]["modality"], "visible");
  EXPECT_EQ(ParseRig(out.dump(), "x").cameras[0].modality, ModalityChoice::kMonoVisible);
}

TEST(RigIo, CameraModalityErrorsNameTheCameraAndField) {
  nlohmann::json doc = nlohmann::json::parse(kRig);
  doc["cameras"][1]["modality"] = "infrared";
  EXPECT_EQ(ErrorOf(doc.dump()),
            "r.json: cameras[1].modality: camera 'cam2': 'infrared' is not auto, visible, thermal "
            "or mono-visible");
  doc["cameras"][1]["modality"] = "Thermal";  // exact words only
  EXPECT_NE(ErrorOf(doc.dump()).find("'Thermal' is not"), std::string::npos);
  doc["cameras"][1]["modality"] = 2;
  EXPECT_EQ(ErrorOf(doc.dump()), "r.json: cameras[1].modality: expected a string, found number");
}

// The precedence (engine/core/modality.h): given > the rig's > auto.
TEST(RigModality, GivenBeatsTheRigWhichBeatsAuto) {
  nlohmann::json doc = nlohmann::json::parse(kRig);
  doc["cameras"][0]["modality"] = "mono-visible";
  doc["cameras"][1]["modality"] = "thermal";
  const Rig rig = ParseRig(doc.dump(), "r.json");
  using C = ModalityChoice;
  EXPECT_EQ(CameraModalities(rig), (std::vector<C>{C::kMonoVisible, C::kThermal, C::kAuto}));
  EXPECT_EQ(CameraModalities(rig, {{"cam2", C::kVisible}, {"cam3", C::kMonoVisible}}),
            (std::vector<C>{C::kMonoVisible, C::kVisible, C::kMonoVisible}));
  // An explicit auto overrides the rig too (the frame's guess, on purpose).
  EXPECT_EQ(CameraModalities(rig, {{"cam1", C::kAuto}}),
            (std::vector<C>{C::kAuto, C::kThermal, C::kAuto}));
}

TEST(RigIo, SiteOriginRoundTripsAndKeepsTheSiteName) {
  nlohmann::json doc = nlohmann::json::parse(kRig);
  EXPECT_FALSE(ParseRig(doc.dump(), "r.json").site.has_value());  // a name only: no origin
  doc["site"]["lat_deg"] = 51.1789;
  doc["site"]["lon_deg"] = -1.8262;
  doc["site"]["alt_m"] = 100.25;
  const Rig rig = ParseRig(doc.dump(), "r.json");
  ASSERT_TRUE(rig.site.has_value());
  EXPECT_DOUBLE_EQ(rig.site->lat_deg, 51.1789);
  EXPECT_DOUBLE_EQ(rig.site->lon_deg, -1.8262);
  EXPECT_DOUBLE_EQ(rig.site->alt_m, 100.25);
  const auto out = nlohmann::json::parse(RigToJson(rig));
  EXPECT_EQ(out["site"]["name"], "test field");
  EXPECT_DOUBLE_EQ(out["site"]["lat_deg"].get<double>(), 51.1789);
  const Rig again = ParseRig(out.dump(), "again");
  ASSERT_TRUE(again.site.has_value());
  EXPECT_DOUBLE_EQ(again.site->lon_deg, -1.8262);
  EXPECT_DOUBLE_EQ(again.site->alt_m, 100.25);
  // Removing the origin in code removes it from the file, the name stays.
  Rig without = again;
  without.site.reset();
  const auto out2 = nlohmann::json::parse(RigToJson(without));
  EXPECT_FALSE(out2["site"].contains("lat_deg"));
  EXPECT_EQ(out2["site"]["name"], "test field");
}

TEST(RigIo, SiteOriginErrorsNameTheField) {
  nlohmann::json doc = nlohmann::json::parse(kRig);
  doc["site"] = {{"lat_deg", 51.0}, {"lon_deg", -1.0}, {"alt_m", 100.0}};
  auto with = [&](auto edit) {
    nlohmann::json d = doc;
    edit(d);
    return ErrorOf(d.dump());
  };
  EXPECT_EQ(ErrorOf(doc.dump()), "no error");
  EXPECT_EQ(with([](auto& d) { d["site"]["lat_deg"] = 90.5; }),
            "r.json: site.lat_deg: out of range (must be in [-90, 90])");
  EXPECT_EQ(with([](auto& d) { d["site"]["lon_deg"] = -181; }),
            "r.json: site.lon_deg: out of range (must be in [-180, 180])");
  EXPECT_EQ(with([](auto& d) { d["site"]["alt_m"] = 2e5; }),
            "r.json: site.alt_m: out of range (must be in [-12000, 100000])");
  EXPECT_EQ(with([](auto& d) { d["site"].erase("alt_m"); }),
            "r.json: site: missing required key 'alt_m'");
  EXPECT_EQ(with([](auto& d) { d["site"]["lat_deg"] = "51"; }),
            "r.json: site.lat_deg: expected a number, found string");
  EXPECT_EQ(with([](auto& d) { d["site"] = 5; }), "r.json: site: expected an object, found number");
}

}  // namespace
}  // namespace skywatch
