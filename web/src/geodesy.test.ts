import { describe, expect, it } from "vitest";
import { formatGeodetic, parseSiteOrigin, siteToGeodetic } from "./geodesy";

// GeographicLib's CartConvert -r -l 51.1789 -1.8262 100 (../shared/reference/c2/README.md).
const ORIGIN = { lat_deg: 51.1789, lon_deg: -1.8262, alt_m: 100 };
const VECTORS: Array<[number[], number, number, number]> = [
  [[0, 0, 0], 51.1789, -1.8262, 100.0],
  [[100, 200, 50], 51.180697674, -1.824769923, 150.0039],
  [[-1500, 2500, 120], 51.201368779, -1.847660518, 220.6663],
  [[5000, -3000, 800], 51.151916045, -1.754749034, 902.6614],
];

describe("siteToGeodetic", () => {
  it("agrees with CartConvert to 1e-9 deg and 0.1 mm", () => {
    for (const [enu, lat, lon, h] of VECTORS) {
      const g = siteToGeodetic(ORIGIN, enu);
      expect(Math.abs(g.lat_deg - lat)).toBeLessThan(1e-9);
      expect(Math.abs(g.lon_deg - lon)).toBeLessThan(1e-9);
      expect(Math.abs(g.alt_m - h)).toBeLessThan(1e-4);
    }
  });
  it("moves north and east with the axes in the southern and eastern hemispheres", () => {
    const o = { lat_deg: -33.86, lon_deg: 151.21, alt_m: 10 };
    const north = siteToGeodetic(o, [0, 1000, 0]);
    const east = siteToGeodetic(o, [1000, 0, 0]);
    expect(north.lat_deg).toBeGreaterThan(o.lat_deg);
    expect(east.lon_deg).toBeGreaterThan(o.lon_deg);
    // 1 km of latitude is about 0.009 deg
    expect(north.lat_deg - o.lat_deg).toBeCloseTo(0.00902, 4);
  });
});

describe("formatGeodetic and parseSiteOrigin", () => {
  it("says hemispheres and the ellipsoidal height", () => {
    expect(formatGeodetic({ lat_deg: 51.180697674, lon_deg: -1.824769923, alt_m: 150.0039 })).toBe(
      "51.1806977° N, 1.8247699° W, 150.0 m",
    );
  });
  it("reads the GeoJSON collection's site and refuses anything else", () => {
    expect(parseSiteOrigin({ type: "FeatureCollection", site: ORIGIN })).toEqual(ORIGIN);
    expect(parseSiteOrigin({ site: { lat_deg: 91, lon_deg: 0, alt_m: 0 } })).toBeNull();
    expect(parseSiteOrigin({ site: { lat_deg: 1 } })).toBeNull();
    expect(parseSiteOrigin(null)).toBeNull();
    // a rig document (spec "Geo-referencing"); a site with only a name is no origin
    expect(parseSiteOrigin({ version: 1, cameras: [], site: ORIGIN })).toEqual(ORIGIN);
    expect(parseSiteOrigin({ version: 1, cameras: [], site: { name: "north field" } })).toBeNull();
  });
});
