#include "server/app/detector_config.h"

#include <climits>
#include <stdexcept>
#include <string>

namespace skywatch::server {
namespace {

// One reader per field type; the value's current content is the default.
void Read(io::StrictObject& o, const char* key, int& v) { v = o.Int(key, v, INT_MIN, INT_MAX); }
void Read(io::StrictObject& o, const char* key, double& v) { v = o.Number(key, v); }
void Read(io::StrictObject& o, const char* key, bool& v) { v = o.Bool(key, v); }
void Read(io::StrictObject& o, const char* key, std::uint32_t& v) {
  v = static_cast<std::uint32_t>(o.Int(key, static_cast<int>(v), 0, INT_MAX));
}

void ReadVibe(io::StrictObject o, VibeOptions& v) {
  Read(o, "num_samples", v.num_samples);
  Read(o, "radius", v.radius);
  Read(o, "min_matches", v.min_matches);
  Read(o, "subsampling", v.subsampling);
  Read(o, "propagate", v.propagate);
  Read(o, "absorb_after_frames", v.absorb_after_frames);
  Read(o, "adaptive_radius", v.adaptive_radius);
  Read(o, "radius_window", v.radius_window);
  Read(o, "min_radius", v.min_radius);
  Read(o, "radius_per_sigma", v.radius_per_sigma);
  Read(o, "radius_refresh_frames", v.radius_refresh_frames);
  Read(o, "bootstrap_window_px", v.bootstrap_window_px);
  Read(o, "bootstrap_frames", v.bootstrap_frames);
  Read(o, "seed", v.seed);
  o.Done();
}

void ReadRegions(io::StrictObject o, RegionOptions& r) {
  Read(o, "merge_gap_px", r.merge_gap_px);
  Read(o, "merge_gap_rel", r.merge_gap_rel);
  Read(o, "min_area_px", r.min_area_px);
  Read(o, "max_size_fraction", r.max_size_fraction);
  Read(o, "max_elongation", r.max_elongation);
  Read(o, "max_components", r.max_components);
  o.Done();
}

void ReadTemporal(io::StrictObject o, TemporalOptions& t) {
  Read(o, "window", t.window);
  Read(o, "confirm_hits", t.confirm_hits);
  Read(o, "max_misses", t.max_misses);
  Read(o, "gate_px", t.gate_px);
  Read(o, "gate_rel", t.gate_rel);
  Read(o, "max_incoherence", t.max_incoherence);
  Read(o, "hold_frames", t.hold_frames);
  Read(o, "hold_travel_rel", t.hold_travel_rel);
  o.Done();
}

void ReadPointTargets(io::StrictObject o, PointTargetOptions& p) {
  Read(o, "enabled", p.enabled);
  Read(o, "min_sigma", p.min_sigma);
  Read(o, "min_step", p.min_step);
  Read(o, "isolation_px", p.isolation_px);
  Read(o, "novelty", p.novelty);
  o.Done();
}

ColourMode ReadColour(io::StrictObject& o, ColourMode fallback) {
  if (!o.Has("colour")) return fallback;
  const std::string c = o.String("colour");
  if (c == "auto") return ColourMode::kAuto;
  if (c == "mono") return ColourMode::kMono;
  if (c == "colour") return ColourMode::kColour;
  o.Fail("colour", "expected \"auto\", \"mono\" or \"colour\", found \"" + c + "\"");
}

// Check()'s "<Struct>.<field>: <why>" as the field's path in the section.
[[noreturn]] void FailCheck(const io::StrictObject& o, const std::string& message) {
  static const std::pair<const char*, const char*> kSections[] = {
      {"VibeOptions.", "vibe."},
      {"RegionOptions.", "regions."},
      {"TemporalOptions.", "temporal."},
      {"PointTargetOptions.", "point_targets."},
      {"DetectorOptions.", ""}};
  const auto colon = message.find(": ");
  for (const auto& [type, section] : kSections) {
    if (colon != std::string::npos && message.rfind(type, 0) == 0) {
      const std::string field =
          message.substr(std::string(type).size(), colon - std::string(type).size());
      o.Fail(section + field, message.substr(colon + 2));
    }
  }
  o.Fail("", message);
}

}  // namespace

DetectorOptions ParseDetectorOptions(io::StrictObject& o) {
  DetectorOptions d;
  if (o.Has("vibe")) ReadVibe(o.Object("vibe"), d.vibe);
  if (o.Has("adaptive_radius")) {
    if (o.Has("vibe") && o.Object("vibe").Has("adaptive_radius"))
      o.Fail("adaptive_radius", "give it here or in vibe, not both");
    Read(o, "adaptive_radius", d.vibe.adaptive_radius);
  }
  if (o.Has("regions")) ReadRegions(o.Object("regions"), d.regions);
  if (o.Has("temporal")) ReadTemporal(o.Object("temporal"), d.temporal);
  if (o.Has("point_targets")) ReadPointTargets(o.Object("point_targets"), d.point_targets);
  d.colour = ReadColour(o, d.colour);
  Read(o, "median_size", d.median_size);
  Read(o, "reinit_foreground_fraction", d.reinit_foreground_fraction);
  Read(o, "warmup_frames", d.warmup_frames);
  Read(o, "min_contrast", d.min_contrast);
  Read(o, "ring_px", d.ring_px);
  Read(o, "ring_rel", d.ring_rel);
  Read(o, "noise_floor", d.noise_floor);
  Read(o, "ghost_ratio", d.ghost_ratio);
  Read(o, "use_temporal_filter", d.use_temporal_filter);
  try {
    d.Check();
  } catch (const std::invalid_argument& e) {
    FailCheck(o, e.what());
  }
  return d;
}

}  // namespace skywatch::server
