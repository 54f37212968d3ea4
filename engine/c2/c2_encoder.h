#pragma once
// One encoder for the three C2 formats: the messages of one frame set as
// their transport carries them, the same for a live output and for
// `skywatch export` (spec "C2 exports"; docs/c2.md).
#include <optional>
#include <string>
#include <vector>

#include "engine/c2/asterix_encoder.h"
#include "engine/c2/c2_track.h"
#include "engine/c2/cot_encoder.h"
#include "engine/c2/sapient_encoder.h"
#include "engine/c2/utc_time.h"
#include "engine/core/geodetic.h"
#include "engine/core/observation.h"
#include "engine/geo/site_frame.h"

namespace skywatch::c2 {

enum class C2Format { kCot, kSapient, kAsterix };
// "cot", "sapient", "asterix".
const char* C2FormatName(C2Format format);
std::optional<C2Format> ParseC2Format(const std::string& name);

struct C2Options {
  CotOptions cot;
  SapientOptions sapient;
  AsterixOptions asterix;
};

class C2Encoder {
 public:
  // `epoch`: the UTC time of t = 0 on the rig clock. Checks the options of
  // `format` (std::invalid_argument naming the field).
  C2Encoder(C2Format format, C2Options options, const GeodeticPoint& site, UtcNs epoch);

  // CoT: one event per track (a UDP datagram each); SAPIENT: one framed
  // SapientMessage per track (back to back on the TCP link); ASTERIX: one
  // data block (one datagram). Time stamps: epoch + frame.t.
  std::vector<std::string> Encode(const C2Frame& frame);
  // The file form of one message: a CoT event ends with a newline (one event
  // a line); the binary formats are written back to back as sent.
  std::string ForFile(const std::string& message) const;

  C2Format format() const { return format_; }

 private:
  C2Format format_;
  C2Options options_;
  geo::SiteFrame site_;
  UtcNs epoch_;
  Cat062Encoder asterix_;
};

// tracks.csv rows grouped into frame sets, in the order of their frames
// (rows of one frame in file order) with each row's class and score (a row
// of a file without class columns reads unknown, 1); no covariance
// (tracks.csv has none). A row no camera array can have produced (t more
// than 1e9 s from the epoch, a position more than 1000 km from the site, a
// speed above 10 km/s) is InputError naming its frame and track.
std::vector<C2Frame> FramesFromTrackRows(const std::vector<TrackRow>& rows);

}  // namespace skywatch::c2
