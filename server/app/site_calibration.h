#pragma once
// The browser calibration wizard on a configured site (`serve --config`,
// docs/calibration.md "Wizard", "Configured sites"): the site's cameras with
// the intrinsics of the layout it runs on (poses ignored), and the lamp
// flight read from recordings: the camera's `calibration.flights` entry of
// the site config, else (video sites) the camera's own video. The flight
// opens its own readers, independent of the surveillance engine, and reads
// every frame as fast as it decodes (frame sets by frame id, as the video
// site's engine forms them). Aravis cameras fly from recordings only (named
// in `calibration.flights`); a live flight is refused with that advice. On
// an Aravis site step 1 also lists the cameras Aravis finds on the machine
// (rescanned at most every 10 s), each with the site camera configured on it.
#include "server/app/site_config.h"
#include "server/wizard/calibration_session.h"

namespace skywatch::server {

// `site` as SiteOnLayout returns it (rig: the layout in use).
CalibrationSite SiteCalibration(const SiteConfig& site);

}  // namespace skywatch::server
