import { describe, expect, it } from "vitest";
import { BLIND_RGBA, COVERED_ALPHA, coverageImage, logFraction, parseCoverage, rampColor } from "./coverage";

// A 2 x 2 slice as POST /plan answers it: row 0 south (y = 5), row 1 north.
const plan = {
  grid: { n: 2, extent_m: 20, step_m: 10, x_min: -10, y_min: 0 },
  altitudes: [
    { altitude_m: 30, blind_fraction: 0.5, bound_rms_stats: { median: 0.3 }, bound_rms_m: [[0.1, null], [null, 1.0]] },
    { altitude_m: 60, blind_fraction: 0, bound_rms_m: [[0.2, 0.2], [0.2, 0.2]] },
  ],
};

describe("coverage layer", () => {
  it("reads a slice of the plan", () => {
    const s = parseCoverage(plan, 0)!;
    expect(s).not.toBeNull();
    expect([s.altitude, s.n, s.xMin, s.yMin, s.step]).toEqual([30, 2, -10, 0, 10]);
    expect(s.bound).toEqual([0.1, null, null, 1.0]);
    expect([s.lo, s.hi, s.median, s.blindFraction]).toEqual([0.1, 1.0, 0.3, 0.5]);
    expect(parseCoverage(plan, 1)!.median).toBeNull();
  });

  it("refuses what is not a plan", () => {
    expect(parseCoverage(null)).toBeNull();
    expect(parseCoverage({ grid: plan.grid, altitudes: [] })).toBeNull();
    expect(parseCoverage({ ...plan, grid: { ...plan.grid, n: 3 } })).toBeNull();
    expect(parseCoverage({ grid: plan.grid, altitudes: [{ altitude_m: 1, bound_rms_m: [[0.1], [0.2]] }] })).toBeNull();
  });

  it("colours on a log scale from dark (accurate) to yellow", () => {
    expect(logFraction(0.1, 0.1, 1)).toBe(0);
    expect(logFraction(1, 0.1, 1)).toBe(1);
    expect(logFraction(Math.sqrt(0.1), 0.1, 1)).toBeCloseTo(0.5, 12);
    expect(logFraction(5, 0.1, 1)).toBe(1);
    expect(rampColor(0)).toEqual([68, 1, 84]);
    expect(rampColor(1)).toEqual([253, 231, 37]);
    const brightness = (f: number) => rampColor(f).reduce((a, b) => a + b, 0);
    for (let k = 0; k < 10; ++k) expect(brightness((k + 1) / 10)).toBeGreaterThan(brightness(k / 10));
  });

  it("draws north up, blind cells grey", () => {
    const px = coverageImage(parseCoverage(plan, 0)!);
    const at = (row: number, col: number) => Array.from(px.slice((row * 2 + col) * 4, (row * 2 + col) * 4 + 4));
    // image row 1 (bottom) is the plan's row 0: 0.1 m (darkest) west, blind east
    expect(at(1, 0)).toEqual([68, 1, 84, COVERED_ALPHA]);
    expect(at(1, 1)).toEqual(BLIND_RGBA);
    expect(at(0, 0)).toEqual(BLIND_RGBA);
    expect(at(0, 1)).toEqual([253, 231, 37, COVERED_ALPHA]);
  });
});
