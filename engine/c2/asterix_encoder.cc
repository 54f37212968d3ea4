#include "engine/c2/asterix_encoder.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/geo/geo_track.h"

namespace skywatch::c2 {
namespace {

constexpr double kFeetPerMetre = 1.0 / 0.3048;
constexpr std::int64_t kNsPerDay = 86400LL * 1000000000LL;

void Put(std::string& out, std::uint64_t v, int octets) {  // big-endian
  for (int i = octets - 1; i >= 0; --i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}

// Rounded to the LSB and clamped to a signed field of `bits` bits.
std::int64_t Signed(double value, double lsb, int bits) {
  const double limit = std::ldexp(1.0, bits - 1);
  const double q = std::round(value / lsb);
  return static_cast<std::int64_t>(std::clamp(q, -limit, limit - 1));
}

std::uint64_t TwosComplement(std::int64_t v, int bits) {
  return static_cast<std::uint64_t>(v) & ((bits == 64 ? 0 : (1ULL << bits)) - 1);
}

void CheckByte(int v, const char* name) {
  if (v < 0 || v > 255) throw std::invalid_argument(std::string(name) + ": must be in [0, 255]");
}

}  // namespace

void AsterixOptions::Check() const {
  CheckByte(sac, "sac");
  CheckByte(sic, "sic");
  CheckByte(service_id, "service_id");
}

Cat062Encoder::Cat062Encoder(AsterixOptions options) : options_(options) { options_.Check(); }

std::string Cat062Encoder::EncodeBlock(const geo::SiteFrame& site, UtcNs time,
                                       const std::vector<C2Track>& tracks) {
  std::string block;
  block.push_back(62);
  Put(block, 0, 2);  // LEN, filled in below
  // Time of track: 1/128 s since midnight UTC.
  const std::int64_t of_day = ((time % kNsPerDay) + kNsPerDay) % kNsPerDay;
  const auto tod = static_cast<std::uint64_t>(std::llround(of_day * 128.0 / 1e9)) % (128 * 86400);
  for (const C2Track& track : tracks) {
    const geo::GeoTrackState g =
        geo::ToGeoTrackState(site, track.position, track.velocity, std::nullopt);
    const bool first = seen_.insert(track.id).second;
    std::string r;
    // FSPEC: FRN 1 (010), 3 (015), 4 (070), 5 (105), 7 (185) | 12 (040), 13 (080) | 18 (130), 20
    // (220).
    r.push_back(static_cast<char>(0xBB));
    r.push_back(static_cast<char>(0x0D));
    r.push_back(static_cast<char>(0x14));
    Put(r, static_cast<std::uint64_t>(options_.sac), 1);
    Put(r, static_cast<std::uint64_t>(options_.sic), 1);
    Put(r, static_cast<std::uint64_t>(options_.service_id), 1);
    Put(r, tod, 3);
    const double lsb_deg = 180.0 / 33554432.0;  // 180 / 2^25
    Put(r, TwosComplement(Signed(g.position.lat_deg, lsb_deg, 32), 32), 4);
    Put(r, TwosComplement(Signed(g.position.lon_deg, lsb_deg, 32), 32), 4);
    Put(r, TwosComplement(Signed(g.velocity_enu.x(), 0.25, 16), 16), 2);
    Put(r, TwosComplement(Signed(g.velocity_enu.y(), 0.25, 16), 16), 2);
    Put(r, static_cast<std::uint64_t>(track.id) & 0xFFFF, 2);
    // I062/080 octet 1: MON=1, SPI=0, MRH=1, SRC=3 (triangulation), CNF=0;
    // octet 2 only on the first record: TSB.
    r.push_back(static_cast<char>(0xAC | (first ? 0x01 : 0x00)));
    if (first) r.push_back(static_cast<char>(0x20));
    Put(r, TwosComplement(Signed(g.position.alt_m * kFeetPerMetre, 6.25, 16), 16), 2);
    Put(r, TwosComplement(Signed(g.velocity_enu.z() * kFeetPerMetre * 60.0, 6.25, 16), 16), 2);
    if (block.size() + r.size() > 65535) {
      ++dropped_;
      if (first) seen_.erase(track.id);
      continue;
    }
    block += r;
  }
  block[1] = static_cast<char>((block.size() >> 8) & 0xFF);
  block[2] = static_cast<char>(block.size() & 0xFF);
  return block;
}

}  // namespace skywatch::c2
