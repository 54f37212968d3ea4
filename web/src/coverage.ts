// The coverage layer of the plan view: one altitude slice of the plan that
// POST /api/v1/plan answers (docs/planning.md), as an image of the bound on
// the position error (log colour scale) with blind cells grey.
export interface CoverageSlice {
  altitude: number;
  n: number;
  xMin: number;
  yMin: number;
  step: number;
  bound: (number | null)[]; // row-major, row 0 the southernmost
  lo: number; // smallest and largest bound of the covered cells, metres
  hi: number;
  median: number | null;
  blindFraction: number;
}

const finite = (v: unknown): v is number => typeof v === "number" && Number.isFinite(v);

// The slice `index` of a plan document; null when it is not one.
export function parseCoverage(plan: unknown, index = 0): CoverageSlice | null {
  if (typeof plan !== "object" || plan === null) return null;
  const p = plan as { grid?: Record<string, unknown>; altitudes?: unknown[] };
  const g = p.grid;
  const slice = Array.isArray(p.altitudes) ? (p.altitudes[index] as Record<string, unknown> | undefined) : undefined;
  if (!g || !slice || !finite(g.n) || !finite(g.x_min) || !finite(g.y_min) || !finite(g.step_m)) return null;
  const n = g.n;
  const rows = slice.bound_rms_m;
  if (!Array.isArray(rows) || rows.length !== n || !finite(slice.altitude_m)) return null;
  const bound: (number | null)[] = [];
  let lo = Infinity;
  let hi = -Infinity;
  for (const row of rows) {
    if (!Array.isArray(row) || row.length !== n) return null;
    for (const v of row) {
      const b = finite(v) && v > 0 ? v : null;
      bound.push(b);
      if (b !== null) {
        lo = Math.min(lo, b);
        hi = Math.max(hi, b);
      }
    }
  }
  const stats = slice.bound_rms_stats as { median?: unknown } | undefined;
  return {
    altitude: slice.altitude_m,
    n,
    xMin: g.x_min,
    yMin: g.y_min,
    step: g.step_m,
    bound,
    lo: Number.isFinite(lo) ? lo : 1,
    hi: Number.isFinite(hi) ? hi : 1,
    median: stats && finite(stats.median) ? stats.median : null,
    blindFraction: finite(slice.blind_fraction) ? slice.blind_fraction : 0,
  };
}

// Viridis at five stops, dark (accurate) to yellow (coarse): the PNG maps'.
const RAMP: [number, number, number][] = [
  [68, 1, 84],
  [59, 82, 139],
  [33, 145, 140],
  [94, 201, 98],
  [253, 231, 37],
];

// Position of a bound on the log scale [lo, hi], in [0, 1].
export function logFraction(v: number, lo: number, hi: number): number {
  if (!(hi > lo)) return 0;
  return Math.min(1, Math.max(0, Math.log(v / lo) / Math.log(hi / lo)));
}

export function rampColor(f: number): [number, number, number] {
  const x = Math.min(1, Math.max(0, f)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const t = x - i;
  return [0, 1, 2].map((k) => Math.round(RAMP[i][k] + t * (RAMP[i + 1][k] - RAMP[i][k]))) as [number, number, number];
}

export const BLIND_RGBA: [number, number, number, number] = [110, 110, 110, 90];
export const COVERED_ALPHA = 150;

// RGBA pixels of the slice, n x n, north up (image row 0 = the plan's last row).
export function coverageImage(s: CoverageSlice): Uint8ClampedArray<ArrayBuffer> {
  const out = new Uint8ClampedArray(new ArrayBuffer(s.n * s.n * 4));
  for (let j = 0; j < s.n; ++j) {
    for (let i = 0; i < s.n; ++i) {
      const b = s.bound[j * s.n + i];
      const o = ((s.n - 1 - j) * s.n + i) * 4;
      const rgba = b === null ? BLIND_RGBA : [...rampColor(logFraction(b, s.lo, s.hi)), COVERED_ALPHA];
      out.set(rgba, o);
    }
  }
  return out;
}

// Two slices drawn with the same colour scale (side by side: the same
// colour is the same bound in both maps).
export function withCommonScale(a: CoverageSlice, b: CoverageSlice): [CoverageSlice, CoverageSlice] {
  const lo = Math.min(a.lo, b.lo);
  const hi = Math.max(a.hi, b.hi);
  return [{ ...a, lo, hi }, { ...b, lo, hi }];
}

export interface SliceDifference {
  medianDelta: number | null; // b - a, metres; null when either has no median
  medianRatio: number | null; // b / a
  coveredDelta: number; // covered fraction b - a
}

// What layout b changes against layout a at the slice's altitude.
export function compareSlices(a: CoverageSlice, b: CoverageSlice): SliceDifference {
  const both = a.median !== null && b.median !== null;
  return {
    medianDelta: both ? b.median! - a.median! : null,
    medianRatio: both && a.median! > 0 ? b.median! / a.median! : null,
    coveredDelta: a.blindFraction - b.blindFraction,
  };
}

// One line for the map's caption: "median bound 0.63 m, covered 100 %".
export function sliceSummary(s: CoverageSlice): string {
  const median = s.median === null ? "-" : s.median.toPrecision(2);
  return `median bound ${median} m, covered ${(100 * (1 - s.blindFraction)).toFixed(1)} %`;
}

export function differenceSummary(d: SliceDifference): string {
  const median =
    d.medianDelta === null ? "median bound: -" : `median bound ${d.medianDelta >= 0 ? "+" : ""}${d.medianDelta.toPrecision(2)} m (${d.medianRatio === null ? "-" : `${(100 * (d.medianRatio - 1)).toFixed(0)} %`})`;
  const covered = `covered ${d.coveredDelta >= 0 ? "+" : ""}${(100 * d.coveredDelta).toFixed(1)} points`;
  return `${median}, ${covered}`;
}
