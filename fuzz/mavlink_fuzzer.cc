// The MAVLink 2 decoder on arbitrary bytes, fed in two pieces (the split
// point from the first byte): never crashes, and every frame it returns
// decodes without reading outside its payload.
#include "engine/guidance/mavlink.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace skywatch;
  if (size == 0) return 0;
  const std::uint8_t* bytes = data + 1;
  const std::size_t n = size - 1;
  const std::size_t split = data[0] % (n + 1);
  mavlink::Decoder decoder;
  auto frames = decoder.Feed(bytes, split);
  auto more = decoder.Feed(bytes + split, n - split);
  frames.insert(frames.end(), more.begin(), more.end());
  for (const auto& f : frames) {
    (void)mavlink::DecodeHeartbeat(f);
    (void)mavlink::DecodeCommandAck(f);
  }
  return 0;
}
