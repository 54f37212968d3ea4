#include "server/app/history_config.h"

namespace skywatch::server {
namespace {

constexpr double kDay = 24 * 3600.0;
constexpr double kTenYears = 10 * 366 * kDay;

}  // namespace

HistorySettings ParseHistorySettings(io::StrictObject& site) {
  HistorySettings s;
  if (!site.Has("history")) return s;
  io::StrictObject o = site.Object("history");
  db::RetentionPolicy& r = s.retention;
  r.thin_after_s = o.Number("thin_after_s", r.thin_after_s, 0, kTenYears);
  r.thin_interval_s = o.Number("thin_interval_s", r.thin_interval_s, 0.01, 3600);
  // Deletion comes after thinning; the default follows a shorter thin_after_s.
  const double delete_lo = r.thin_after_s;
  if (o.Has("delete_after_s")) {
    r.delete_after_s = o.Number("delete_after_s", r.delete_after_s, delete_lo, kTenYears);
  } else if (r.delete_after_s < delete_lo) {
    r.delete_after_s = delete_lo;
  }
  s.every_s = o.Number("every_s", s.every_s, 1, 3600);
  o.Done();
  r.Check();  // the ranges above keep it
  return s;
}

}  // namespace skywatch::server
