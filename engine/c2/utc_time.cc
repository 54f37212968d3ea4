#include "engine/c2/utc_time.h"

#include <cctype>
#include <cmath>
#include <cstdio>

namespace skywatch::c2 {
namespace {

constexpr std::int64_t kNsPerS = 1000000000;
constexpr std::int64_t kSPerDay = 86400;

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
std::int64_t DaysFromCivil(std::int64_t y, unsigned m, unsigned d) {
  y -= m <= 2;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<std::int64_t>(doe) - 719468;
}

void CivilFromDays(std::int64_t z, std::int64_t* y, unsigned* m, unsigned* d) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const unsigned doe = static_cast<unsigned>(z - era * 146097);
  const unsigned yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const unsigned doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const unsigned mp = (5 * doy + 2) / 153;
  *d = doy - (153 * mp + 2) / 5 + 1;
  *m = mp < 10 ? mp + 3 : mp - 9;
  *y = static_cast<std::int64_t>(yoe) + era * 400 + (*m <= 2);
}

bool Digits(const std::string& s, std::size_t at, std::size_t n, int* out) {
  if (at + n > s.size()) return false;
  int v = 0;
  for (std::size_t i = at; i < at + n; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    v = v * 10 + (s[i] - '0');
  }
  *out = v;
  return true;
}

unsigned DaysInMonth(int y, int m) {
  static const unsigned kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  return m == 2 && leap ? 29 : kDays[m - 1];
}

}  // namespace

std::optional<UtcNs> ParseUtcIso8601(const std::string& s) {
  int y, mo, d, h, mi, se;
  if (!Digits(s, 0, 4, &y) || s.size() < 20 || s[4] != '-' || !Digits(s, 5, 2, &mo) ||
      s[7] != '-' || !Digits(s, 8, 2, &d) || s[10] != 'T' || !Digits(s, 11, 2, &h) ||
      s[13] != ':' || !Digits(s, 14, 2, &mi) || s[16] != ':' || !Digits(s, 17, 2, &se))
    return std::nullopt;
  if (y < 1970 || mo < 1 || mo > 12 || d < 1 || d > static_cast<int>(DaysInMonth(y, mo)) ||
      h > 23 || mi > 59 || se > 59)
    return std::nullopt;
  std::size_t i = 19;
  std::int64_t nanos = 0;
  if (s[i] == '.') {
    ++i;
    int n = 0;
    std::int64_t scale = kNsPerS;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) {
      if (++n > 9) return std::nullopt;
      scale /= 10;
      nanos += (s[i] - '0') * scale;
      ++i;
    }
    if (n == 0) return std::nullopt;
  }
  const std::string zone = s.substr(i);
  if (zone != "Z" && zone != "+00:00" && zone != "-00:00") return std::nullopt;
  const std::int64_t days = DaysFromCivil(y, static_cast<unsigned>(mo), static_cast<unsigned>(d));
  return (days * kSPerDay + h * 3600 + mi * 60 + se) * kNsPerS + nanos;
}

std::string FormatUtcIso8601Ms(UtcNs t) {
  std::int64_t ms = t >= 0 ? t / 1000000 : -((-t + 999999) / 1000000);
  std::int64_t s = ms >= 0 ? ms / 1000 : -((-ms + 999) / 1000);
  const int millis = static_cast<int>(ms - s * 1000);
  std::int64_t days = s >= 0 ? s / kSPerDay : -((-s + kSPerDay - 1) / kSPerDay);
  const std::int64_t sod = s - days * kSPerDay;
  std::int64_t y;
  unsigned m, d;
  CivilFromDays(days, &y, &m, &d);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04lld-%02u-%02uT%02d:%02d:%02d.%03dZ", static_cast<long long>(y),
                m, d, static_cast<int>(sod / 3600), static_cast<int>(sod / 60 % 60),
                static_cast<int>(sod % 60), millis);
  return buf;
}

UtcNs UtcAt(UtcNs epoch, double seconds) {
  return epoch + static_cast<std::int64_t>(std::llround(seconds * 1e9));
}

}  // namespace skywatch::c2
