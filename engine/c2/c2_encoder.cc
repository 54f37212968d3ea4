#include "engine/c2/c2_encoder.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "engine/core/error.h"

namespace skywatch::c2 {

const char* C2FormatName(C2Format format) {
  switch (format) {
    case C2Format::kCot:
      return "cot";
    case C2Format::kSapient:
      return "sapient";
    case C2Format::kAsterix:
      break;
  }
  return "asterix";
}

std::optional<C2Format> ParseC2Format(const std::string& name) {
  for (C2Format f : {C2Format::kCot, C2Format::kSapient, C2Format::kAsterix})
    if (name == C2FormatName(f)) return f;
  return std::nullopt;
}

namespace {

const C2Options& Checked(C2Format format, const C2Options& o) {
  switch (format) {
    case C2Format::kCot:
      o.cot.Check();
      break;
    case C2Format::kSapient:
      o.sapient.Check();
      break;
    case C2Format::kAsterix:
      o.asterix.Check();
      break;
  }
  return o;
}

}  // namespace

C2Encoder::C2Encoder(C2Format format, C2Options options, const GeodeticPoint& site, UtcNs epoch)
    : format_(format),
      options_(Checked(format, options)),
      site_(site),
      epoch_(epoch),
      asterix_(options_.asterix) {}

std::vector<std::string> C2Encoder::Encode(const C2Frame& frame) {
  const UtcNs time = UtcAt(epoch_, frame.t);
  std::vector<std::string> out;
  switch (format_) {
    case C2Format::kCot:
      for (const C2Track& t : frame.tracks)
        out.push_back(EncodeCotEvent(options_.cot, site_, time, t));
      break;
    case C2Format::kSapient:
      for (const C2Track& t : frame.tracks)
        out.push_back(FrameSapientMessage(
            EncodeSapientDetection(options_.sapient, site_, time, frame.frame, t)));
      break;
    case C2Format::kAsterix:
      if (!frame.tracks.empty()) out.push_back(asterix_.EncodeBlock(site_, time, frame.tracks));
      break;
  }
  return out;
}

std::string C2Encoder::ForFile(const std::string& message) const {
  return format_ == C2Format::kCot ? message + "\n" : message;
}

namespace {

// What a camera array's track can be; beyond it a row holds no track the
// C2 formats can say (time stamps are nanoseconds from the epoch, positions
// a local East-North-Up frame's), so the export refuses it instead of
// writing a wrapped date or a meaningless latitude.
constexpr double kMaxSecondsFromEpoch = 1e9;  // about 31.7 years
constexpr double kMaxRangeM = 1e6;            // 1000 km from the site origin
constexpr double kMaxSpeedMps = 1e4;

void CheckRow(const TrackRow& r) {
  const auto fail = [&](const std::string& what) {
    throw InputError("tracks: frame " + std::to_string(r.frame) + ", track " +
                     std::to_string(r.track_id) + ": " + what);
  };
  if (!(std::abs(r.t) <= kMaxSecondsFromEpoch))
    fail("t = " + std::to_string(r.t) + " s is more than 1e9 s from the epoch");
  if (!(std::hypot(r.x, r.y, r.z) <= kMaxRangeM))
    fail("position more than 1000 km from the site origin");
  if (!(std::hypot(r.vx, r.vy, r.vz) <= kMaxSpeedMps)) fail("speed above 10 km/s");
}

}  // namespace

std::vector<C2Frame> FramesFromTrackRows(const std::vector<TrackRow>& rows) {
  std::map<FrameIndex, std::size_t> index;
  std::vector<C2Frame> frames;
  for (const TrackRow& r : rows) {
    CheckRow(r);
    auto [it, inserted] = index.emplace(r.frame, frames.size());
    if (inserted) frames.push_back(C2Frame{r.frame, r.t, {}});
    C2Track t;
    t.id = r.track_id;
    t.position = {r.x, r.y, r.z};
    t.velocity = {r.vx, r.vy, r.vz};
    t.target_class = r.target_class;
    t.class_score = r.class_score;
    frames[it->second].tracks.push_back(t);
  }
  std::stable_sort(frames.begin(), frames.end(),
                   [](const C2Frame& a, const C2Frame& b) { return a.frame < b.frame; });
  return frames;
}

}  // namespace skywatch::c2
