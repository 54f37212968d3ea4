#pragma once

// Bounds the site config's readers share for durations (server/app/*_config.cc):
// one day for gaps and cool-downs, ten years for ages and retention.

namespace skywatch::server {

inline constexpr double kConfigDay_s = 24 * 3600.0;
inline constexpr double kConfigTenYears_s = 10 * 366 * kConfigDay_s;

}  // namespace skywatch::server
