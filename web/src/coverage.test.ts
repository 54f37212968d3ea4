import { describe, expect, it } from "vitest";
import { BLIND_RGBA, COVERED_ALPHA, compareSlices, coverageImage, differenceSummary, logFraction, parseCoverage, rampColor, sliceSummary, withCommonScale } from "./coverage";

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

  it("two layouts on one colour scale, and their difference", () => {
    const a = parseCoverage(plan, 0)!; // 0.1 .. 1.0 m, median 0.3, blind 50 %
    const b = { ...parseCoverage(plan, 1)!, median: 0.2, lo: 0.05, hi: 0.4 }; // blind 0 %
    const [sa, sb] = withCommonScale(a, b);
    expect([sa.lo, sa.hi, sb.lo, sb.hi]).toEqual([0.05, 1.0, 0.05, 1.0]);
    expect(sa.bound).toBe(a.bound);
    // the same bound is the same colour in both images
    // (0.1 m at the south-west cell: image row 1, column 0)
    expect(coverageImage(sa).slice(8, 12)).toEqual(coverageImage({ ...sb, bound: [0.1, null, null, null] }).slice(8, 12));
    expect(coverageImage(sa).slice(8, 12)).not.toEqual(coverageImage(a).slice(8, 12)); // its own scale draws it darker
    const d = compareSlices(a, b);
    expect(d.medianDelta).toBeCloseTo(-0.1, 12);
    expect(d.medianRatio).toBeCloseTo(2 / 3, 12);
    expect(d.coveredDelta).toBeCloseTo(0.5, 12);
    expect(differenceSummary(d)).toBe("median bound -0.10 m (-33 %), covered +50.0 points");
    expect(compareSlices(a, { ...b, median: null }).medianDelta).toBeNull();
    expect(sliceSummary(a)).toBe("median bound 0.30 m, covered 50.0 %");
  });
});
