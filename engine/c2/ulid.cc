#include "engine/c2/ulid.h"

#include <cstdio>

namespace skywatch::c2 {
namespace {

std::uint64_t Mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::string MakeUlid(std::uint64_t unix_ms, std::uint64_t hash_high, std::uint64_t hash_low) {
  static const char kAlphabet[] = "0123456789ABCDEFGHJKMNPQRSTVWXYZ";
  // 128 bits: 48 of time, 80 of "randomness" (16 from hash_high, 64 from hash_low).
  const std::uint64_t hi = ((unix_ms & 0xFFFFFFFFFFFFULL) << 16) | (hash_high & 0xFFFF);
  const std::uint64_t lo = hash_low;
  std::string out(26, '0');
  // Character i holds bits [128 - 5 (26 - i), ...): the first holds the top 3 bits.
  for (int i = 25; i >= 0; --i) {
    const int shift = 5 * (25 - i);  // bit offset from the least significant end
    std::uint64_t v;
    if (shift >= 64) {
      v = hi >> (shift - 64);
    } else if (shift > 59) {
      v = (lo >> shift) | (hi << (64 - shift));
    } else {
      v = lo >> shift;
    }
    out[i] = kAlphabet[v & 31];
  }
  return out;
}

std::uint64_t HashIdentity(const std::string& text, std::uint64_t salt) {
  std::uint64_t h = 0xcbf29ce484222325ULL ^ Mix(salt);
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return Mix(h);
}

std::string UuidV4FromSeed(const std::string& seed) {
  const std::uint64_t a = HashIdentity(seed, 1), b = HashIdentity(seed, 2);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%08x-%04x-4%03x-%04x-%012llx", static_cast<unsigned>(a >> 32),
                static_cast<unsigned>((a >> 16) & 0xFFFF), static_cast<unsigned>(a & 0xFFF),
                static_cast<unsigned>(0x8000 | ((b >> 48) & 0x3FFF)),
                static_cast<unsigned long long>(b & 0xFFFFFFFFFFFFULL));
  return buf;
}

bool IsLowerCaseUuidV4(const std::string& s) {
  if (s.size() != 36) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (i == 8 || i == 13 || i == 18 || i == 23) {
      if (c != '-') return false;
    } else if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) {
      return false;
    }
  }
  return s[14] == '4' && std::string("89ab").find(s[19]) != std::string::npos;
}

}  // namespace skywatch::c2
