#pragma once
// Which camera layout a configured site (`serve --config`) runs on
// (docs/server.md "Site configuration", "Layouts of a configured site"):
// the site config's rig is the layout the site was installed with, the
// store's active layout is its current one. An edited config wins (its rig
// becomes a new active version "site config"); otherwise a layout saved or
// restored in the browser's calibration wizard stays active across restarts,
// as long as it has the site's cameras.
#include <string>

#include "db/store.h"
#include "engine/camera/rig.h"
#include "server/app/site_config.h"

namespace skywatch::server {

struct SiteLayout {
  Rig rig;           // the active layout the engine runs on
  std::string note;  // why, for the start-up line
};

// Adds the config's rig as a new active version where the rules above say
// so (stored as RigToJson's text), and returns the active layout. "Edited"
// means another rig, not another text: a version stored as the file's own
// text (by an older serve) is the same layout as its rig.
SiteLayout ChooseSiteLayout(db::Store& store, const SiteConfig& site, double now);

// `site` running on `rig` (the same cameras, maybe in another order,
// with other intrinsics and poses): inputs and camera settings reordered to
// the rig's order. InputError if the camera sets differ.
SiteConfig SiteOnLayout(const SiteConfig& site, const Rig& rig);

// The first camera without a pose (empty: the layout is calibrated).
std::string CameraWithoutPose(const Rig& rig);

}  // namespace skywatch::server
