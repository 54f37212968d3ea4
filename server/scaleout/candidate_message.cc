#include "server/scaleout/candidate_message.h"

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"
#include "engine/io/strict_json.h"

namespace skywatch::scaleout {

using nlohmann::json;

namespace {

constexpr double kMaxPixel = 1e6;  // far beyond any sensor, finite

bool NameChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-';
}

json Parse(const std::string& payload, const std::string& source) {
  if (payload.size() > kMaxPayloadBytes)
    throw InputError(source + ": payload of " + std::to_string(payload.size()) +
                     " bytes, the limit is " + std::to_string(kMaxPayloadBytes));
  json doc = json::parse(payload, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) throw InputError(source + ": not JSON");
  if (!doc.is_object()) throw InputError(source + ": expected a JSON object");
  return doc;
}

void CheckVersion(io::StrictObject& o) {
  const json& v = o.Get("v");
  if (!v.is_number_integer() || v.get<std::int64_t>() != kMessageVersion)
    o.Fail("v", "expected version " + std::to_string(kMessageVersion));
}

// Times are ns since the Unix epoch up to 2^62 (the year 2116): the
// differences the fusion node takes between two of them (clock offsets,
// frame-set windows) then never overflow.
constexpr std::int64_t kMaxTimeNs = std::int64_t{1} << 62;

std::int64_t Integer(io::StrictObject& o, const std::string& key, std::int64_t lo,
                     std::int64_t hi) {
  const json& v = o.Get(key);
  if (!v.is_number_integer()) o.Fail(key, "expected an integer");
  // Unsigned values above int64 are out of range, not a wrap-around.
  if (v.is_number_unsigned() &&
      v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    o.Fail(key, "out of range");
  const std::int64_t i = v.get<std::int64_t>();
  if (i < lo || i > hi) o.Fail(key, "out of range");
  return i;
}

std::string Name(io::StrictObject& o, const std::string& key) {
  const std::string s = o.String(key);
  try {
    CheckName(s, key);
  } catch (const InputError& e) {
    o.Fail(key, e.what());
  }
  return s;
}

double Optional(io::StrictObject& o, const std::string& key, double lo, double hi) {
  return o.Has(key) ? o.Number(key, 0, lo, hi) : kNoValue;
}

void PutIfFinite(json& j, const char* key, double v) {
  if (std::isfinite(v)) j[key] = v;
}

json CandidateJson(const Observation2d& c) {
  json j = {{"x", c.x}, {"y", c.y}};
  PutIfFinite(j, "w", c.w);
  PutIfFinite(j, "h", c.h);
  PutIfFinite(j, "score", c.score);
  if (c.tracklet >= 0) j["tracklet"] = c.tracklet;
  if (c.HasClass()) {
    j["class"] = TargetClassName(c.target_class);
    j["class_score"] = c.class_score;
    json p = json::array();
    for (double v : c.class_probabilities) p.push_back(std::isfinite(v) ? v : 0.0);
    j["p"] = std::move(p);
  }
  return j;
}

Observation2d ParseCandidate(const json& value, const std::string& path,
                             const std::string& source) {
  io::StrictObject o(value, path, &source);
  Observation2d c;
  c.x = o.RequiredNumber("x", -kMaxPixel, kMaxPixel);
  c.y = o.RequiredNumber("y", -kMaxPixel, kMaxPixel);
  c.w = Optional(o, "w", 0, kMaxPixel);
  c.h = Optional(o, "h", 0, kMaxPixel);
  c.score = Optional(o, "score", -1e12, 1e12);
  if (o.Has("tracklet")) c.tracklet = static_cast<int>(Integer(o, "tracklet", 0, 1 << 30));
  if (o.Has("class")) {
    if (!ParseTargetClass(o.String("class"), &c.target_class))
      o.Fail("class", "expected drone, bird, aircraft or unknown");
    c.class_score = o.RequiredNumber("class_score", 0, 1);
    const std::vector<double> p = o.Numbers("p", kNumTargetClasses, kNumTargetClasses);
    for (int k = 0; k < kNumTargetClasses; ++k) {
      const double v = p[static_cast<std::size_t>(k)];
      if (v < 0 || v > 1) o.Fail("p", "probabilities must be in [0, 1]");
      c.class_probabilities[static_cast<std::size_t>(k)] = v;
    }
  } else if (o.Has("class_score") || o.Has("p")) {
    o.Fail(o.Has("class_score") ? "class_score" : "p", "only with \"class\"");
  }
  o.Done();
  return c;
}

}  // namespace

void CheckName(const std::string& name, const std::string& what) {
  if (name.empty() || name.size() > 64)
    throw InputError(what + ": a name of 1 to 64 characters, found " + std::to_string(name.size()));
  for (char c : name) {
    if (!NameChar(c))
      throw InputError(what + ": \"" + name + "\": only letters, digits, '_', '.' and '-'");
  }
}

std::string CandidatesTopic(const std::string& site, const std::string& node) {
  return "skywatch/v1/" + site + "/" + node + "/candidates";
}
std::string StatusTopic(const std::string& site, const std::string& node) {
  return "skywatch/v1/" + site + "/" + node + "/status";
}
std::string CandidatesFilter(const std::string& site) { return CandidatesTopic(site, "+"); }
std::string StatusFilter(const std::string& site) { return StatusTopic(site, "+"); }

bool ParseTopic(const std::string& topic, const std::string& site, std::string* node,
                TopicKind* kind) {
  const std::string prefix = "skywatch/v1/" + site + "/";
  if (topic.compare(0, prefix.size(), prefix) != 0) return false;
  const std::string rest = topic.substr(prefix.size());
  const auto slash = rest.find('/');
  if (slash == std::string::npos || slash == 0) return false;
  const std::string leaf = rest.substr(slash + 1);
  if (leaf == "candidates") {
    *kind = TopicKind::kCandidates;
  } else if (leaf == "status") {
    *kind = TopicKind::kStatus;
  } else {
    return false;
  }
  *node = rest.substr(0, slash);
  for (char c : *node) {
    if (!NameChar(c)) return false;
  }
  return node->size() <= 64;
}

std::string EncodeCandidates(const CandidateMessage& m) {
  json candidates = json::array();
  for (const Observation2d& c : m.candidates) candidates.push_back(CandidateJson(c));
  const json j = {{"v", kMessageVersion}, {"node", m.node},
                  {"camera", m.camera},   {"frame", m.frame_id},
                  {"t_ns", m.time},       {"sent_ns", m.sent},
                  {"health", m.health},   {"candidates", std::move(candidates)}};
  return j.dump();
}

CandidateMessage DecodeCandidates(const std::string& payload, const std::string& source) {
  const json doc = Parse(payload, source);
  io::StrictObject o(doc, "", &source);
  CheckVersion(o);
  CandidateMessage m;
  m.node = Name(o, "node");
  m.camera = Name(o, "camera");
  m.frame_id = Integer(o, "frame", 0, std::numeric_limits<std::int64_t>::max());
  m.time = Integer(o, "t_ns", 0, kMaxTimeNs);
  m.sent = Integer(o, "sent_ns", 0, kMaxTimeNs);
  m.health = Name(o, "health");
  const json& candidates = o.Array("candidates");
  if (candidates.size() > kMaxCandidates)
    o.Fail("candidates", "more than " + std::to_string(kMaxCandidates));
  m.candidates.reserve(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i)
    m.candidates.push_back(ParseCandidate(candidates[i], io::IndexPath("candidates", i), source));
  o.Done();
  return m;
}

std::string EncodeStatus(const NodeStatus& s) {
  const json j = {{"v", kMessageVersion},
                  {"node", s.node},
                  {"state", s.state},
                  {"cameras", s.cameras},
                  {"t_ns", s.time}};
  return j.dump();
}

NodeStatus DecodeStatus(const std::string& payload, const std::string& source) {
  const json doc = Parse(payload, source);
  io::StrictObject o(doc, "", &source);
  CheckVersion(o);
  NodeStatus s;
  s.node = Name(o, "node");
  s.state = o.String("state");
  if (s.state != "online" && s.state != "offline" && s.state != "lost")
    o.Fail("state", "expected online, offline or lost");
  const json& cameras = o.Array("cameras");
  if (cameras.size() > 64) o.Fail("cameras", "more than 64");
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const std::string at = io::IndexPath("cameras", i);
    if (!cameras[i].is_string()) io::FailAt(source, at, "expected a camera id");
    const std::string id = cameras[i].get<std::string>();
    try {
      CheckName(id, at);
    } catch (const InputError& e) {
      throw InputError(source + ": " + e.what());
    }
    s.cameras.push_back(id);
  }
  s.time = Integer(o, "t_ns", 0, kMaxTimeNs);
  o.Done();
  return s;
}

}  // namespace skywatch::scaleout
