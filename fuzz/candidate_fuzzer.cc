// The scale-out's topic payloads (server/scaleout/candidate_message.h): the
// first byte picks the candidates or the status decoder; the fusion node's
// inbox then takes the same bytes as a message of a configured node.
#include "fuzz/fuzz_input.h"
#include "server/scaleout/candidate_inbox.h"
#include "server/scaleout/candidate_message.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace skywatch;
  if (size == 0) return 0;
  const std::string payload = fuzz::Text(data + 1, size - 1);
  const bool status = data[0] % 2 == 1;
  fuzz::ExpectOnlyInputErrors([&] {
    if (status) {
      const scaleout::NodeStatus s = scaleout::DecodeStatus(payload, "fuzz");
      (void)scaleout::DecodeStatus(scaleout::EncodeStatus(s), "re-encoded");
    } else {
      const scaleout::CandidateMessage m = scaleout::DecodeCandidates(payload, "fuzz");
      (void)scaleout::DecodeCandidates(scaleout::EncodeCandidates(m), "re-encoded");
    }
  });
  // The inbox never throws on a payload: it counts and logs it.
  static scaleout::CandidateInbox* inbox = [] {
    scaleout::InboxOptions o;
    o.site = "s";
    o.cameras = {"cam0", "cam1"};
    o.nodes = {{"n1", {"cam0", "cam1"}}};
    o.clock_tolerance = 1'000'000'000'000'000'000;  // any sent time is accepted
    o.now = [] { return TimeNs{1}; };
    o.log = [](const std::string&) {};
    return new scaleout::CandidateInbox(o);
  }();
  inbox->Receive(
      {status ? "skywatch/v1/s/n1/status" : "skywatch/v1/s/n1/candidates", payload, false});
  return 0;
}
