#include "engine/c2/c2_stream.h"

#include "engine/c2/sapient_session.h"

namespace skywatch::c2 {
namespace {

// CoT and ASTERIX: each frame set's messages, nothing else.
class EncoderStream : public C2Stream {
 public:
  EncoderStream(C2Format format, const C2Options& options, const GeodeticPoint& site, UtcNs epoch)
      : encoder_(format, options, site, epoch) {}
  std::vector<std::string> OnFrame(const C2Frame& frame) override { return encoder_.Encode(frame); }

 private:
  C2Encoder encoder_;
};

}  // namespace

std::unique_ptr<C2Stream> MakeC2Stream(C2Format format, const C2Options& options,
                                       const GeodeticPoint& site, UtcNs epoch) {
  if (format == C2Format::kSapient) return std::make_unique<SapientSession>(options, site, epoch);
  return std::make_unique<EncoderStream>(format, options, site, epoch);
}

}  // namespace skywatch::c2
