// The C2 exports (spec "C2 exports", docs/c2.md): a tracks.csv text read as
// `skywatch export` reads it, then encoded as Cursor on Target, SAPIENT and
// ASTERIX CAT062 around a fixed site. A file the reader accepts must encode
// without an exception, a crash or undefined behaviour (positions far from
// the site, huge times, extreme speeds are all inputs the file can hold).
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "engine/c2/c2_encoder.h"
#include "engine/io/csv_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace skywatch;
  std::istringstream in(fuzz::Text(data, size));
  std::vector<TrackRow> rows;
  fuzz::ExpectOnlyInputErrors([&] { rows = ReadTracks(in, "tracks.csv"); });
  if (rows.empty()) return 0;
  std::vector<c2::C2Frame> frames;
  fuzz::ExpectOnlyInputErrors([&] { frames = c2::FramesFromTrackRows(rows); });
  const GeodeticPoint site{51.1789, -1.8262, 100.0};
  const c2::UtcNs epoch = 1'780'000'000'000'000'000;  // 2026-05-28
  c2::C2Options options;
  options.sapient.node_id = "0b8f1e6c-3f5a-4c1e-9a57-2d8c6b1f4e20";
  options.sapient.session_start = epoch;
  for (const c2::C2Format format :
       {c2::C2Format::kCot, c2::C2Format::kSapient, c2::C2Format::kAsterix}) {
    c2::C2Encoder encoder(format, options, site, epoch);
    for (const c2::C2Frame& frame : frames) {
      for (const std::string& message : encoder.Encode(frame)) {
        (void)encoder.ForFile(message);
        // Every CoT attribute has a value (a number too long for its buffer
        // once printed as nothing).
        if (format == c2::C2Format::kCot && message.find("=\"\"") != std::string::npos) {
          std::cerr << "empty attribute in " << message << "\n";
          std::abort();
        }
      }
    }
  }
  return 0;
}
