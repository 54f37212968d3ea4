import { describe, expect, it } from "vitest";
import { backoffDelay } from "./backoff";
import { streamUrl } from "./api";
import { SeriesRing } from "./series";
import { parseZones, zoneContains } from "./zones";

describe("backoffDelay", () => {
  it("doubles from 500 ms with jitter in [base/2, base], capped at 15 s", () => {
    expect(backoffDelay(0, 0)).toBe(250);
    expect(backoffDelay(0, 1)).toBe(500);
    expect(backoffDelay(3, 1)).toBe(4000);
    expect(backoffDelay(3, 0)).toBe(2000);
    expect(backoffDelay(30, 0.999)).toBeLessThanOrEqual(15000);
    expect(backoffDelay(30, 0)).toBe(7500);
    expect(backoffDelay(-2, 5)).toBe(500);
  });
});

describe("streamUrl", () => {
  it("puts the token in ?access_token= and follows the page's scheme", () => {
    expect(streamUrl({ protocol: "http:", host: "127.0.0.1:8080" }, "a b/c")).toBe("ws://127.0.0.1:8080/api/v1/stream?access_token=a%20b%2Fc");
    expect(streamUrl({ protocol: "https:", host: "h" }, "t")).toBe("wss://h/api/v1/stream?access_token=t");
  });
});

describe("zones", () => {
  const zones = parseZones([
    { id: "runway", type: "prism", polygon: [[0, 0], [10, 0], [10, 5], [0, 5]], z_min: 0, z_max: 50 },
    { id: "tower", type: "cylinder", center: [100, 0], radius: 10, altitude: [80, 20] },
    { id: "stored", json: '{"type":"cylinder","centre":{"x":1,"y":2},"radius":3}' },
    { id: "bad", type: "prism", polygon: [[0, 0], [1, 1]] },
    "junk",
  ]);

  it("parses prisms, cylinders and stored definitions, skipping bad ones", () => {
    expect(zones.map((z) => z.id)).toEqual(["runway", "tower", "stored"]);
    expect(zones[1]).toMatchObject({ type: "cylinder", zMin: 20, zMax: 80 });
    expect(zones[2]).toMatchObject({ type: "cylinder", center: [1, 2], radius: 3, zMin: 0, zMax: 100 });
    expect(parseZones({ zones: [{ type: "cylinder", center: [0, 0], radius: 1 }] })[0].id).toBe("zone1");
  });

  it("tests containment in 3D", () => {
    expect(zoneContains(zones[0], [5, 2, 10])).toBe(true);
    expect(zoneContains(zones[0], [5, 6, 10])).toBe(false);
    expect(zoneContains(zones[0], [5, 2, 60])).toBe(false);
    expect(zoneContains(zones[1], [105, 5, 50])).toBe(true);
    expect(zoneContains(zones[1], [108, 8, 50])).toBe(false);
    expect(zoneContains(zones[1], [100, 0, 10])).toBe(false);
  });
});

describe("SeriesRing", () => {
  it("aligns series that appear and disappear, with nulls", () => {
    const r = new SeriesRing(3);
    r.push(1, { a: 1 });
    r.push(2, { a: 2, b: 20 });
    r.push(3, { b: 30 });
    expect(r.aligned()).toEqual([["a", "b"], [[1, 2, 3], [1, 2, null], [null, 20, 30]]]);
    r.push(4, { b: 40 });
    r.push(5, { b: 50 }); // 'a' has no sample left
    expect(r.aligned()).toEqual([["b"], [[3, 4, 5], [30, 40, 50]]]);
    r.push(0, { c: 1 }); // clock went back: restart
    expect(r.length).toBe(1);
  });
});
