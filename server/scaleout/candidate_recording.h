#pragma once
// Record and replay of the candidate stream (docs/scale-out.md "Record and
// replay"): the fusion node writes every message it receives, as it
// arrived, to a JSON-lines file
//   {"at_ns": <arrival, fusion wall clock>, "topic": "...", "payload": "..."}
// and a fusion node configured with "replay" re-runs an incident from it:
// the messages go through the same inbox in their recorded order and pace,
// with the recorded arrival times as the inbox's clock (so clock checks and
// frame sets come out as they did live).
#include <atomic>
#include <cstdint>
#include <fstream>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "engine/core/stoppable_thread.h"
#include "engine/core/types.h"
#include "server/scaleout/mosquitto_client.h"

namespace skywatch::scaleout {

class CandidateRecorder {
 public:
  explicit CandidateRecorder(const std::string& path);  // InputError when it cannot write
  void Write(const MqttMessage& message, TimeNs at);    // any thread; flushed per line
  std::int64_t written() const;

 private:
  mutable std::mutex mutex_;
  std::ofstream out_;
  std::string path_;
  std::int64_t written_ = 0;
};

struct RecordedMessage {
  TimeNs at = 0;
  MqttMessage message;
};

// InputError naming the file and line for anything but recorder lines.
std::vector<RecordedMessage> ReadCandidateRecording(const std::string& path);

// Feeds `messages` to `receive` from its own thread, paced as recorded
// (speed 2: twice as fast; 0: as fast as possible), setting `*clock` to each
// message's recorded arrival before handing it on. Stops when destroyed.
class CandidateReplay {
 public:
  CandidateReplay(std::vector<RecordedMessage> messages, double speed,
                  std::function<void(TimeNs at)> set_clock,
                  std::function<void(const MqttMessage&)> receive);
  bool done() const { return done_.load(); }

 private:
  std::vector<RecordedMessage> messages_;
  double speed_;
  std::function<void(TimeNs)> set_clock_;
  std::function<void(const MqttMessage&)> receive_;
  std::atomic<bool> done_{false};
  StoppableThread thread_;  // last
};

}  // namespace skywatch::scaleout
