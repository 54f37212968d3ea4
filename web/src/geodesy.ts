// The site frame (East-North-Up at the rig's WGS84 origin, spec
// "Geo-referencing") to latitude, longitude and height above the WGS84
// ellipsoid, for the console's readout of the selected track (docs/c2.md).
// Exact ENU -> ECEF, then ECEF -> geodetic by iteration to convergence
// (../shared/reference/c2/README.md); the server's GeographicLib gives the
// same to 1e-9 deg and 0.1 mm.

export interface GeodeticPoint {
  lat_deg: number;
  lon_deg: number;
  alt_m: number;
}

const A = 6378137.0; // WGS84 semi-major axis, m
const F = 1 / 298.257223563;
const E2 = F * (2 - F);
const RAD = Math.PI / 180;

function ecef(p: GeodeticPoint): [number, number, number] {
  const f = p.lat_deg * RAD;
  const l = p.lon_deg * RAD;
  const n = A / Math.sqrt(1 - E2 * Math.sin(f) ** 2);
  return [(n + p.alt_m) * Math.cos(f) * Math.cos(l), (n + p.alt_m) * Math.cos(f) * Math.sin(l), (n * (1 - E2) + p.alt_m) * Math.sin(f)];
}

export function siteToGeodetic(origin: GeodeticPoint, enu: readonly number[]): GeodeticPoint {
  const f = origin.lat_deg * RAD;
  const l = origin.lon_deg * RAD;
  const [x0, y0, z0] = ecef(origin);
  const [e, n, u] = enu;
  const x = x0 - Math.sin(l) * e - Math.sin(f) * Math.cos(l) * n + Math.cos(f) * Math.cos(l) * u;
  const y = y0 + Math.cos(l) * e - Math.sin(f) * Math.sin(l) * n + Math.cos(f) * Math.sin(l) * u;
  const z = z0 + Math.cos(f) * n + Math.sin(f) * u;
  const p = Math.hypot(x, y);
  let lat = Math.atan2(z, p * (1 - E2));
  let h = 0;
  for (let i = 0; i < 10; ++i) {
    const nn = A / Math.sqrt(1 - E2 * Math.sin(lat) ** 2);
    h = p / Math.cos(lat) - nn;
    const next = Math.atan2(z, p * (1 - (E2 * nn) / (nn + h)));
    const done = Math.abs(next - lat) < 1e-15;
    lat = next;
    if (done) break;
  }
  return { lat_deg: lat / RAD, lon_deg: Math.atan2(y, x) / RAD, alt_m: h };
}

// "51.180697674° N, 1.824769923° W, 150.0 m" (height above the ellipsoid).
export function formatGeodetic(g: GeodeticPoint): string {
  const ns = g.lat_deg >= 0 ? "N" : "S";
  const ew = g.lon_deg >= 0 ? "E" : "W";
  return `${Math.abs(g.lat_deg).toFixed(7)}° ${ns}, ${Math.abs(g.lon_deg).toFixed(7)}° ${ew}, ${g.alt_m.toFixed(1)} m`;
}

// The origin from a rig document's `site` (or GET /tracks/geojson's foreign
// member `site`), or null.
export function parseSiteOrigin(doc: unknown): GeodeticPoint | null {
  if (typeof doc !== "object" || doc === null) return null;
  const s = (doc as { site?: unknown }).site;
  if (typeof s !== "object" || s === null) return null;
  const { lat_deg, lon_deg, alt_m } = s as Record<string, unknown>;
  if (typeof lat_deg !== "number" || typeof lon_deg !== "number" || typeof alt_m !== "number") return null;
  if (Math.abs(lat_deg) > 90 || Math.abs(lon_deg) > 180) return null;
  return { lat_deg, lon_deg, alt_m };
}
