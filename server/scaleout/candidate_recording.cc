#include "server/scaleout/candidate_recording.h"

#include <chrono>

#include <nlohmann/json.hpp>

#include "engine/core/error.h"

namespace skywatch::scaleout {

using nlohmann::json;

CandidateRecorder::CandidateRecorder(const std::string& path)
    : out_(path, std::ios::app), path_(path) {
  if (!out_) throw InputError("record: cannot write " + path);
}

void CandidateRecorder::Write(const MqttMessage& message, TimeNs at) {
  // Bytes that are not UTF-8 (a garbage payload) become U+FFFD: still garbage.
  const std::string line =
      json{{"at_ns", at}, {"topic", message.topic}, {"payload", message.payload}}.dump(
          -1, ' ', false, json::error_handler_t::replace);
  std::lock_guard<std::mutex> lock(mutex_);
  out_ << line << '\n';
  out_.flush();
  ++written_;
}

std::int64_t CandidateRecorder::written() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return written_;
}

std::vector<RecordedMessage> ReadCandidateRecording(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the candidate recording");
  std::vector<RecordedMessage> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(n);
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || j.size() != 3 || !j.contains("at_ns") ||
        !j["at_ns"].is_number_integer() || !j.contains("topic") || !j["topic"].is_string() ||
        !j.contains("payload") || !j["payload"].is_string())
      throw InputError(where +
                       ": expected {\"at_ns\": <int>, \"topic\": \"...\", \"payload\": \"...\"}");
    RecordedMessage m;
    m.at = j["at_ns"].get<TimeNs>();
    m.message.topic = j["topic"].get<std::string>();
    m.message.payload = j["payload"].get<std::string>();
    if (!out.empty() && m.at < out.back().at) throw InputError(where + ": at_ns goes back in time");
    out.push_back(std::move(m));
  }
  return out;
}

CandidateReplay::CandidateReplay(std::vector<RecordedMessage> messages, double speed,
                                 std::function<void(TimeNs)> set_clock,
                                 std::function<void(const MqttMessage&)> receive)
    : messages_(std::move(messages)),
      speed_(speed),
      set_clock_(std::move(set_clock)),
      receive_(std::move(receive)) {
  thread_.Start([this](const StopSignal& stop) {
    const auto start = std::chrono::steady_clock::now();
    for (const RecordedMessage& m : messages_) {
      if (speed_ > 0) {
        const double s = static_cast<double>(m.at - messages_.front().at) * 1e-9 / speed_;
        if (stop.WaitUntil(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                       std::chrono::duration<double>(s))))
          return;
      } else if (stop.stopped()) {
        return;
      }
      set_clock_(m.at);
      receive_(m.message);
    }
    done_ = true;
  });
}

}  // namespace skywatch::scaleout
