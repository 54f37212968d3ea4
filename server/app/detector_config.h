#pragma once
// The site config's "detector" section as the detector's options
// (docs/server.md "Detector"): one key per DetectorOptions field, under the
// field's own name, nested as the struct is ("vibe", "regions",
// "temporal"); every key optional, with the struct's default. Strict: an
// unknown key or a wrong type is an InputError naming its path, a value out
// of range one naming the field with DetectorOptions::Check()'s reason
// (e.g. "site.json: detector.vibe.radius: must be in [1, 255]").
#include "engine/detection/detector.h"
#include "engine/io/strict_json.h"

namespace skywatch::server {

// Reads every detector key of `detector` (all but "modality", which needs the
// rig: site_config.cc); the caller calls Done(). The top-level
// "adaptive_radius" is the documented short form of "vibe.adaptive_radius"
// (one of the two, not both).
DetectorOptions ParseDetectorOptions(io::StrictObject& detector);

}  // namespace skywatch::server
