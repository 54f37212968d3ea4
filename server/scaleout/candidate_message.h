#pragma once
// The edge nodes' messages on the broker (docs/scale-out.md "Topics and
// payloads"), version 1, JSON:
//
//   skywatch/v1/<site>/<node>/candidates   one message per camera-frame
//   skywatch/v1/<site>/<node>/status       retained; the broker's last will
//                                          sets it to "lost"
//
// The decoders are strict (unknown keys, wrong types, non-finite numbers,
// out-of-range values and oversized payloads are rejected) and never fail
// but with InputError: every byte on a topic is foreign input (fuzzed by
// fuzz/candidate_fuzzer.cc).
#include <cstdint>
#include <string>
#include <vector>

#include "engine/core/observation.h"
#include "engine/core/types.h"

namespace skywatch::scaleout {

inline constexpr int kMessageVersion = 1;
inline constexpr std::size_t kMaxPayloadBytes = 1 << 20;
inline constexpr std::size_t kMaxCandidates = 4096;

// One camera's candidates of one frame, as its edge node detected and
// classified them (the per-camera detect stage's rows: raw pixels, box,
// contrast score, tracklet, class and class probabilities).
struct CandidateMessage {
  std::string node;
  CameraId camera;
  std::int64_t frame_id = 0;  // the camera's own frame id
  TimeNs time = 0;            // capture time, ns since the Unix epoch on the node's clock
  TimeNs sent = 0;            // when the node published it, same clock (clock offset estimate)
  std::string health = "ok";  // the camera's state on the node ("ok", "starting", ...)
  std::vector<Observation2d> candidates;  // frame, t and camera unset (the message's)
};

// A node's state, retained on its status topic.
struct NodeStatus {
  std::string node;
  std::string state;              // "online", "offline" (clean stop), "lost" (last will)
  std::vector<CameraId> cameras;  // the cameras it serves
  TimeNs time = 0;                // node clock when published (0 in the will)
};

std::string EncodeCandidates(const CandidateMessage& message);
// InputError("<source>: <problem>") for anything but a version-1 message.
CandidateMessage DecodeCandidates(const std::string& payload, const std::string& source);

std::string EncodeStatus(const NodeStatus& status);
NodeStatus DecodeStatus(const std::string& payload, const std::string& source);

// Topics. Site and node names: 1-64 of [A-Za-z0-9_.-] (no MQTT wildcards
// or separators); CheckName throws InputError naming `what`.
void CheckName(const std::string& name, const std::string& what);
std::string CandidatesTopic(const std::string& site, const std::string& node);
std::string StatusTopic(const std::string& site, const std::string& node);
std::string CandidatesFilter(const std::string& site);  // every node's
std::string StatusFilter(const std::string& site);
// The node of a topic of `site` and whether it is a candidates or status
// topic; false for anything else.
enum class TopicKind { kCandidates, kStatus };
bool ParseTopic(const std::string& topic, const std::string& site, std::string* node,
                TopicKind* kind);

}  // namespace skywatch::scaleout
