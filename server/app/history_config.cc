#include "server/app/history_config.h"

#include "server/app/config_limits.h"

namespace skywatch::server {

HistorySettings ParseHistorySettings(io::StrictObject& site) {
  HistorySettings s;
  if (!site.Has("history")) return s;
  io::StrictObject o = site.Object("history");
  db::RetentionPolicy& r = s.retention;
  r.thin_after_s = o.Number("thin_after_s", r.thin_after_s, 0, kConfigTenYears_s);
  r.thin_interval_s = o.Number("thin_interval_s", r.thin_interval_s, 0.01, 3600);
  // Deletion comes after thinning; the default follows a shorter thin_after_s.
  const double delete_lo = r.thin_after_s;
  if (o.Has("delete_after_s")) {
    r.delete_after_s = o.Number("delete_after_s", r.delete_after_s, delete_lo, kConfigTenYears_s);
  } else if (r.delete_after_s < delete_lo) {
    r.delete_after_s = delete_lo;
  }
  s.every_s = o.Number("every_s", s.every_s, 1, 3600);
  o.Done();
  r.Check();  // the ranges above keep it
  return s;
}

}  // namespace skywatch::server
