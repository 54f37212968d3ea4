#include "server/app/site_layout.h"

#include <algorithm>

#include "engine/core/error.h"
#include "engine/io/rig_io.h"

namespace skywatch::server {

namespace {

constexpr const char* kSiteConfig = "site config";

std::vector<CameraId> SortedIds(const Rig& rig) {
  std::vector<CameraId> ids;
  for (const RigCamera& c : rig.cameras) ids.push_back(c.id);
  std::sort(ids.begin(), ids.end());
  return ids;
}

// Whether a stored version's text is the rig whose RigToJson is `rig_json`.
bool SameRig(const std::string& stored, const std::string& rig_json) {
  if (stored == rig_json) return true;
  try {
    return RigToJson(ParseRig(stored, "stored layout")) == rig_json;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace

SiteLayout ChooseSiteLayout(db::Store& store, const SiteConfig& site, double now) {
  const auto versions = store.RigVersions();  // by id
  const db::RigVersion* from_config = nullptr;
  for (const auto& v : versions)
    if (v.changed_by == kSiteConfig) from_config = &v;
  const auto active = store.ActiveRig();
  const std::string config_json = RigToJson(site.rig);  // the store keeps rig.json text
  if (!active || from_config == nullptr || !SameRig(from_config->json, config_json)) {
    const auto id = store.AddRigVersion(config_json, kSiteConfig, now);
    return {site.rig, "the site config's rig (layout version " + std::to_string(id) + ")"};
  }
  Rig active_rig = ParseRig(active->json, "active layout");
  if (SortedIds(active_rig) != SortedIds(site.rig)) {
    const auto id = store.AddRigVersion(config_json, kSiteConfig, now);
    return {site.rig, "the site config's rig (layout version " + std::to_string(id) +
                          "; the active layout " + std::to_string(active->id) +
                          " has other cameras)"};
  }
  return {std::move(active_rig), "the active layout version " + std::to_string(active->id) + " (" +
                                     active->changed_by + ")"};
}

SiteConfig SiteOnLayout(const SiteConfig& site, const Rig& rig) {
  SiteConfig out = site;
  out.rig = rig;
  out.inputs.clear();
  out.aravis.cameras.clear();
  for (const RigCamera& camera : rig.cameras) {
    const auto it = std::find_if(site.inputs.begin(), site.inputs.end(),
                                 [&](const auto& input) { return input.first == camera.id; });
    if (it == site.inputs.end())
      throw InputError("layout: camera " + camera.id + " is not a camera of the site");
    out.inputs.push_back(*it);
    const auto c = static_cast<std::size_t>(it - site.inputs.begin());
    if (c < site.aravis.cameras.size()) out.aravis.cameras.push_back(site.aravis.cameras[c]);
  }
  if (out.inputs.size() != site.inputs.size())
    throw InputError("layout: " + std::to_string(rig.cameras.size()) + " cameras, the site has " +
                     std::to_string(site.inputs.size()));
  return out;
}

std::string CameraWithoutPose(const Rig& rig) {
  for (const RigCamera& c : rig.cameras)
    if (!c.world_from_cam) return c.id;
  return "";
}

}  // namespace skywatch::server
