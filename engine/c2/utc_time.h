#pragma once
// UTC time stamps of the C2 messages: int64 nanoseconds since 1970-01-01T00:00:00Z
// (no leap seconds, as in POSIX time), parsed from and written as ISO 8601.
#include <cstdint>
#include <optional>
#include <string>

namespace skywatch::c2 {

using UtcNs = std::int64_t;

// "2026-06-01T12:00:00Z", with optional fractional seconds (up to 9 digits)
// and "Z", "+00:00" or "-00:00" (the zone must be UTC); nullopt for anything else.
std::optional<UtcNs> ParseUtcIso8601(const std::string& text);
// "2026-06-01T12:00:00.250Z": milliseconds, truncated towards the past.
std::string FormatUtcIso8601Ms(UtcNs t);
// epoch + seconds, rounded to the nanosecond.
UtcNs UtcAt(UtcNs epoch, double seconds);

}  // namespace skywatch::c2
