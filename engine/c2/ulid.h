#pragma once
// ULIDs (26 characters of Crockford base32: 48 bits of milliseconds since
// the Unix epoch, then 80 bits) for SAPIENT's report and object ids. Ours are
// deterministic: the 80 bits are a hash of what identifies the thing, so an
// export is reproducible and a track keeps its object id.
#include <cstdint>
#include <string>

namespace skywatch::c2 {

std::string MakeUlid(std::uint64_t unix_ms, std::uint64_t hash_high, std::uint64_t hash_low);
// A 64-bit hash (FNV-1a, then a SplitMix64 finaliser) of `text` and a salt.
std::uint64_t HashIdentity(const std::string& text, std::uint64_t salt);
// A lower-case version-4 UUID (the form SAPIENT's node_id takes) from a
// hash of `seed`.
std::string UuidV4FromSeed(const std::string& seed);
bool IsLowerCaseUuidV4(const std::string& text);

}  // namespace skywatch::c2
