// Which layout a configured site runs on (server/app/site_layout.h): the
// config's rig at the first start and whenever the config's rig is edited,
// otherwise the layout the calibration wizard saved, unless it has other
// cameras; the site's inputs follow the layout's camera order.
#include "server/app/site_layout.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/io/rig_io.h"

namespace skywatch::server {
namespace {

using nlohmann::json;

json Camera(const std::string& id, double fx, bool posed) {
  json c = {
      {"id", id},
      {"model", "kannala_brandt"},
      {"width", 640},
      {"height", 480},
      {"intrinsics", {{"fx", fx}, {"fy", fx}, {"cx", 320}, {"cy", 240}, {"k", {0, 0, 0, 0}}}}};
  if (posed) c["pose"] = {{"R_wc", {1, 0, 0, 0, 1, 0, 0, 0, 1}}, {"t_wc", {0, 0, 0}}};
  return c;
}

std::string RigText(std::vector<json> cameras) { return json{{"cameras", cameras}}.dump(); }

// A rig as the store keeps it (RigToJson's text).
std::string Stored(const std::string& text) { return RigToJson(ParseRig(text, "test rig")); }

SiteConfig Site(const std::string& rig_text) {
  SiteConfig site;
  site.name = "test";
  site.source = SiteSource::kVideo;
  site.rig = ParseRig(rig_text, "test rig");
  site.inputs = {{"a", "a.avi"}, {"b", "b.avi"}};
  return site;
}

std::unique_ptr<db::Store> MemoryStore() { return db::OpenSqliteStore({}); }

TEST(SiteLayout, ConfigRigFirstThenTheWizardsLayoutUntilTheConfigIsEdited) {
  auto store = MemoryStore();
  const std::string config_rig = RigText({Camera("a", 300, false), Camera("b", 300, false)});
  SiteLayout layout = ChooseSiteLayout(*store, Site(config_rig), 1);
  EXPECT_EQ(RigToJson(layout.rig), Stored(config_rig));
  EXPECT_EQ(store->RigVersions().size(), 1u);
  EXPECT_EQ(CameraWithoutPose(layout.rig), "a");

  // Same config again: nothing added.
  layout = ChooseSiteLayout(*store, Site(config_rig), 2);
  EXPECT_EQ(store->RigVersions().size(), 1u);

  // The wizard saves a calibrated layout (other camera order): it stays.
  const std::string wizard = RigText({Camera("b", 301, true), Camera("a", 299, true)});
  store->AddRigVersion(wizard, "admin (calibration wizard)", 3);
  layout = ChooseSiteLayout(*store, Site(config_rig), 4);
  EXPECT_EQ(RigToJson(layout.rig), Stored(wizard));
  EXPECT_NE(layout.note.find("calibration wizard"), std::string::npos) << layout.note;
  EXPECT_EQ(store->RigVersions().size(), 2u);
  EXPECT_EQ(CameraWithoutPose(layout.rig), "");
  const SiteConfig running = SiteOnLayout(Site(config_rig), layout.rig);
  ASSERT_EQ(running.inputs.size(), 2u);
  EXPECT_EQ(running.inputs[0].second, "b.avi");
  EXPECT_EQ(running.inputs[1].second, "a.avi");
  EXPECT_EQ(RigToJson(running.rig), Stored(wizard));

  // The installer edits the config's rig: the edit wins.
  const std::string edited = RigText({Camera("a", 310, true), Camera("b", 310, true)});
  layout = ChooseSiteLayout(*store, Site(edited), 5);
  EXPECT_EQ(RigToJson(layout.rig), Stored(edited));
  EXPECT_EQ(store->ActiveRig()->json, Stored(edited));
  EXPECT_EQ(store->ActiveRig()->changed_by, "site config");
}

TEST(SiteLayout, AWizardLayoutWithOtherCamerasGivesWayToTheConfigsRig) {
  auto store = MemoryStore();
  const std::string config_rig = RigText({Camera("a", 300, true), Camera("b", 300, true)});
  ChooseSiteLayout(*store, Site(config_rig), 1);
  store->AddRigVersion(RigText({Camera("a", 300, true), Camera("c", 300, true)}),
                       "admin (calibration wizard)", 2);
  const SiteLayout layout = ChooseSiteLayout(*store, Site(config_rig), 3);
  EXPECT_EQ(RigToJson(layout.rig), Stored(config_rig));
  EXPECT_NE(layout.note.find("has other cameras"), std::string::npos) << layout.note;
  EXPECT_EQ(store->ActiveRig()->json, Stored(config_rig));
  EXPECT_THROW(
      SiteOnLayout(Site(config_rig), ParseRig(RigText({Camera("a", 300, true)}), "test rig")),
      InputError);
  EXPECT_THROW(SiteOnLayout(Site(config_rig),
                            ParseRig(RigText({Camera("a", 300, true), Camera("c", 3, true)}), "t")),
               InputError);
}

// A store written by an older serve keeps the config's rig as the file's own
// text: the same rig is no edit (no new version, the wizard's layout stays).
TEST(SiteLayout, AVersionStoredAsTheFilesTextIsTheSameRig) {
  auto store = MemoryStore();
  const std::string config_rig = RigText({Camera("a", 300, false), Camera("b", 300, false)});
  ASSERT_NE(config_rig, Stored(config_rig));  // not RigToJson's text
  store->AddRigVersion(config_rig, "site config", 1);
  const std::string wizard = RigText({Camera("a", 301, true), Camera("b", 299, true)});
  store->AddRigVersion(wizard, "admin (calibration wizard)", 2);
  const SiteLayout layout = ChooseSiteLayout(*store, Site(config_rig), 3);
  EXPECT_EQ(store->RigVersions().size(), 2u);
  EXPECT_EQ(RigToJson(layout.rig), Stored(wizard));
  EXPECT_EQ(CameraWithoutPose(layout.rig), "");
}

}  // namespace
}  // namespace skywatch::server
