// Every CSV reader of the spec's tables (observations/spots/detections,
// tracks, points, gt); the first byte picks the reader.
#include <sstream>

#include "engine/io/csv_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace skywatch;
  if (size == 0) return 0;
  std::istringstream in(fuzz::Text(data + 1, size - 1));
  fuzz::ExpectOnlyInputErrors([&] {
    switch (data[0] % 4) {
      case 0:
        (void)ReadObservations(in, "fuzz.csv");
        break;
      case 1:
        (void)ReadTracks(in, "fuzz.csv");
        break;
      case 2:
        (void)ReadPoints(in, "fuzz.csv");
        break;
      default:
        (void)ReadGroundTruth(in, "fuzz.csv");
    }
  });
  return 0;
}
