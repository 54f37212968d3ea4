#pragma once
// SHA-256 (FIPS 180-4), for hashing API tokens before they are stored. Small
// and dependency-free; checked against the FIPS test vectors in sha256_test.cc.
#include <array>
#include <cstdint>
#include <string>

namespace skywatch::db {

std::array<std::uint8_t, 32> Sha256(const std::string& data);
// Lower-case hex of Sha256(data).
std::string Sha256Hex(const std::string& data);

}  // namespace skywatch::db
