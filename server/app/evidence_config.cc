#include "server/app/evidence_config.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "server/app/config_limits.h"

namespace skywatch::server {
namespace {

// A byte count: a whole number in [lo, hi].
std::int64_t Bytes(io::StrictObject& o, const std::string& key, std::int64_t fallback,
                   std::int64_t lo, std::int64_t hi) {
  const double v = o.Number(key, static_cast<double>(fallback), static_cast<double>(lo),
                            static_cast<double>(hi));
  if (v != std::floor(v)) o.Fail(key, "expected a whole number of bytes");
  return static_cast<std::int64_t>(v);
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%g s", s);
  return text;
}

constexpr std::int64_t kMiB = std::int64_t{1} << 20;
constexpr std::int64_t kMaxBytes = std::int64_t{1} << 50;  // a petabyte: any disk

void ParseRing(io::StrictObject& evidence, evidence::FrameRingOptions& ring) {
  if (!evidence.Has("ring")) return;
  io::StrictObject o = evidence.Object("ring");
  ring.seconds = o.Number("seconds", ring.seconds, 1, 600);
  ring.fps = o.Number("fps", ring.fps, 0, 240);
  ring.max_bytes = static_cast<std::size_t>(
      Bytes(o, "max_bytes", static_cast<std::int64_t>(ring.max_bytes), kMiB, kMaxBytes));
  o.Done();
}

void ParseRetention(io::StrictObject& evidence, db::MediaRetentionPolicy& policy) {
  if (!evidence.Has("retention")) return;
  io::StrictObject o = evidence.Object("retention");
  policy.max_age_s = o.Number("max_age_s", policy.max_age_s, 60, kConfigTenYears_s);
  policy.max_bytes = Bytes(o, "max_bytes", policy.max_bytes, 0, kMaxBytes);
  policy.min_free_bytes = Bytes(o, "min_free_bytes", policy.min_free_bytes, 0, kMaxBytes);
  o.Done();
}

void ParseIncidents(io::StrictObject& evidence, db::IncidentGrouping& g) {
  if (!evidence.Has("incidents")) return;
  io::StrictObject o = evidence.Object("incidents");
  g.gap_s = o.Number("gap_s", g.gap_s, 0, kConfigDay_s);
  g.join_window_s = o.Number("join_window_s", g.join_window_s, 0, 3600);
  g.join_radius_m = o.Number("join_radius_m", g.join_radius_m, 0, 100000);
  o.Done();
}

}  // namespace

EvidenceSettings DefaultEvidenceSettings(bool simulated_frames) {
  EvidenceSettings s;
  if (simulated_frames) {
    // The demo has no full-size frames: its rings keep the console's renders
    // (320 px, 2 Hz), every one.
    s.recorder.ring.fps = 0;
    s.recorder.min_box_px = 32;
  }
  // Evidence gives way before the track history runs out of disk.
  s.retention.min_free_bytes = 512 * kMiB;
  return s;
}

EvidenceSettings ParseEvidenceSettings(io::StrictObject& site, bool simulated_frames) {
  EvidenceSettings s = DefaultEvidenceSettings(simulated_frames);
  if (!site.Has("evidence")) return s;
  io::StrictObject o = site.Object("evidence");
  evidence::EvidenceOptions& r = s.recorder;
  ParseRing(o, r.ring);
  r.pre_s = o.Number("pre_s", r.pre_s, 0, 300);
  r.post_s = o.Number("post_s", r.post_s, 0, 300);
  if (r.pre_s + r.post_s > r.ring.seconds) {
    o.Fail(o.Has("post_s")  ? "post_s"
           : o.Has("pre_s") ? "pre_s"
                            : "ring",
           "pre_s + post_s (" + Seconds(r.pre_s + r.post_s) + ") must fit in ring.seconds (" +
               Seconds(r.ring.seconds) + ")");
  }
  r.cooldown_s = o.Number("cooldown_s", r.cooldown_s, 0, kConfigDay_s);
  r.clip_max_side = o.Int("clip_max_side", r.clip_max_side, 16, 8192);
  r.jpeg_quality = o.Int("jpeg_quality", r.jpeg_quality, 1, 100);
  ParseRetention(o, s.retention);
  ParseIncidents(o, s.incidents);
  o.Done();
  r.Check();  // the ranges above keep it
  return s;
}

}  // namespace skywatch::server
