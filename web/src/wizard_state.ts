import type { RigCamera } from "./geometry";
import type { SceneData } from "./views/scene_data";

// The calibration wizard's state logic (no DOM): the server's
// GET /api/v1/calibration answer parsed into the page's model, which step
// may be shown, the baseline form checked before it is sent, and the review
// data turned into plot series. The server owns the session (leaving the
// page and coming back resumes): the page only mirrors it.

export const WIZARD_STEPS = ["cameras", "baselines", "flight", "solve", "review", "save"] as const;
export type WizardStep = (typeof WIZARD_STEPS)[number];

export interface Chessboard {
  cols: number;
  rows: number;
  square_m: number;
}
// A camera's uploaded chessboard images and, once fitted, its intrinsics.
export interface BoardSet {
  board: Chessboard;
  images: { name: string; found: boolean; used: boolean; failure: string | null; rms_px: number | null }[];
  found: number;
  min_views: number;
  rms_px: number | null;
  first_stage_rms_px: number | null;
  params: number[] | null;
}
export type IntrinsicsSource = "stored" | "chessboard" | "uploaded";
export interface SiteCamera {
  id: string;
  model: string;
  width: number;
  height: number;
  fov_deg: number | null;
  intrinsics_from: IntrinsicsSource;
  chessboard: BoardSet | null;
}
export interface Baseline {
  a: string;
  b: string;
  distance_m: number;
}
export interface CameraFlight {
  id: string;
  frames: number;
  spots: number;
  last_spot: { frame: number; x: number; y: number } | null;
}
export interface CameraCoverage {
  id: string;
  spots: number;
  grid: number;
  cells: number[];
  in_view: number[];
  fraction: number;
  empty_regions: string[];
}
export interface Coverage {
  correspondences: number;
  target: number;
  enough: boolean;
  guidance: string[];
  cameras: CameraCoverage[];
}
export interface FlightState {
  status: "idle" | "running" | "done" | "cancelled" | "failed";
  progress: number;
  spots: number;
  cameras: CameraFlight[];
  coverage: Coverage | null;
}
export interface SolveState {
  status: "idle" | "running" | "done" | "failed";
  stage: string;
  progress: number;
}
// A camera Aravis finds on the network (Aravis sites; the server sends an
// empty list elsewhere), with the site camera configured on that device.
export interface DiscoveredCamera {
  id: string;
  vendor: string;
  model: string;
  serial: string;
  address: string;
  protocol: string;
  camera: string | null;
}
export interface WizardState {
  step: WizardStep | "saved";
  site: string;
  site_cameras: SiteCamera[];
  cameras: string[];
  baselines: Baseline[];
  flight: FlightState;
  solve: SolveState;
  saved_version: number | null;
  demo_chessboards: boolean;
  discovered_cameras?: DiscoveredCamera[];
  error: string | null;
}

export interface ReviewCamera {
  id: string;
  calibrated: boolean;
  status: string;
  reprojection_rms_px: number | null;
  spots: number;
  inliers: number;
  outliers: number;
  coverage: number;
  width: number;
  height: number;
  position: [number, number, number] | null;
  rotation: number[] | null; // world_from_cam, row-major 3x3
  histogram: number[];
  residuals: [number, number, number, number][]; // x, y, dx, dy
}
export interface Review {
  cameras: ReviewCamera[];
  histogram_bin_px: number;
  points: [number, number, number][];
  num_points: number;
  baselines: { a: string; b: string; measured_m: number; calibrated_m: number | null; error_m: number | null }[];
  metric_scale: boolean;
  baseline_rms_m: number | null;
  rig?: unknown; // the solved layout (rig.json): what save makes active
}

function isObject(v: unknown): v is Record<string, unknown> {
  return typeof v === "object" && v !== null && !Array.isArray(v);
}

// Throws with the field's name when the answer is not what the server sends.
export function parseWizardState(v: unknown): WizardState {
  if (!isObject(v)) throw new Error("calibration state: expected an object");
  for (const key of ["step", "site_cameras", "cameras", "baselines", "flight", "solve"]) {
    if (!(key in v)) throw new Error(`calibration state: '${key}' missing`);
  }
  const step = v.step as string;
  if (step !== "saved" && !(WIZARD_STEPS as readonly string[]).includes(step))
    throw new Error(`calibration state: unknown step '${step}'`);
  return v as unknown as WizardState;
}

// Plain guidance from the discovered cameras: site cameras whose device was
// not found (unplugged, wrong address, another subnet) and devices found but
// not in the site config. Nothing when no camera was discovered at all (not
// an Aravis site, or discovery found nothing: the camera views say more).
export function discoveryGuidance(state: WizardState): string[] {
  const found = state.discovered_cameras ?? [];
  if (found.length === 0) return [];
  const out: string[] = [];
  for (const c of state.site_cameras) {
    if (!found.some((d) => d.camera === c.id)) out.push(`${c.id}: its configured device was not found on the network`);
  }
  for (const d of found) {
    if (d.camera === null)
      out.push(`${d.id} (${[d.vendor, d.model, d.serial].filter((x) => x).join(" ")}) was found but is not in the site config`);
  }
  return out;
}

// The step the server says the operator is at, as one of the six pages
// ("saved" shows the save page with the version).
export function currentStep(state: WizardState): WizardStep {
  return state.step === "saved" ? "save" : state.step;
}

// Steps up to the current one may be revisited; later ones are locked,
// except saving once a solve is done (the review's "Accept").
export function stepReachable(state: WizardState, step: WizardStep): boolean {
  if (step === "save" && state.solve.status === "done") return true;
  return WIZARD_STEPS.indexOf(step) <= WIZARD_STEPS.indexOf(currentStep(state));
}

// The baseline form's rows ("cam1", "cam2", "12.01") -> baselines, or the
// first problem in the operator's words (the server checks again).
export function parseBaselineRows(
  rows: { a: string; b: string; distance: string }[],
  cameras: string[],
): { ok: true; baselines: Baseline[] } | { ok: false; error: string } {
  const out: Baseline[] = [];
  rows.forEach((r) => {
    if (r.a === "" && r.b === "" && r.distance.trim() === "") return; // empty row
    out.push({ a: r.a, b: r.b, distance_m: Number(r.distance.trim() === "" ? NaN : r.distance) });
  });
  if (out.length === 0) return { ok: false, error: "Enter at least one measured distance between two camera centres." };
  for (const [i, b] of out.entries()) {
    const row = `Baseline ${i + 1}`;
    if (!cameras.includes(b.a) || !cameras.includes(b.b)) return { ok: false, error: `${row}: choose two of the chosen cameras.` };
    if (b.a === b.b) return { ok: false, error: `${row}: the two cameras must differ.` };
    if (!Number.isFinite(b.distance_m) || b.distance_m <= 0)
      return { ok: false, error: `${row}: the distance must be a positive number of metres.` };
  }
  return { ok: true, baselines: out };
}

// uPlot's aligned data for the residual histogram: bin centres (px) and one
// series per camera.
export function histogramSeries(review: Review): number[][] {
  const bins = review.cameras.length > 0 ? review.cameras[0].histogram.length : 0;
  const x = Array.from({ length: bins }, (_, i) => (i + 0.5) * review.histogram_bin_px);
  return [x, ...review.cameras.map((c) => c.histogram.slice())];
}

// A coverage cell's look: outside the field of view, empty, or how full
// (0..1, relative to the camera's fullest cell).
export function coverageCells(c: CameraCoverage): ("out" | number)[] {
  const max = Math.max(1, ...c.cells);
  return c.cells.map((n, i) => (c.in_view[i] ? n / max : "out"));
}

// Plan-view (x, y) bounds of the cameras and the spot cloud, with a margin.
export function reviewBounds(review: Review): { minX: number; maxX: number; minY: number; maxY: number } {
  const xs: number[] = [];
  const ys: number[] = [];
  for (const c of review.cameras) {
    if (c.position) {
      xs.push(c.position[0]);
      ys.push(c.position[1]);
    }
  }
  for (const p of review.points) {
    xs.push(p[0]);
    ys.push(p[1]);
  }
  if (xs.length === 0) return { minX: -1, maxX: 1, minY: -1, maxY: 1 };
  const pad = 0.05 * Math.max(1, Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys));
  return { minX: Math.min(...xs) - pad, maxX: Math.max(...xs) + pad, minY: Math.min(...ys) - pad, maxY: Math.max(...ys) + pad };
}

// One line on a camera's chessboard set for the page.
export function boardSummary(set: BoardSet | null): string {
  if (!set || set.images.length === 0) return "no chessboard images";
  const found = `board found in ${set.found} of ${set.images.length} images`;
  if (set.rms_px === null)
    return set.found < set.min_views ? `${found} (at least ${set.min_views} needed)` : `${found}, not calibrated yet`;
  return `RMS ${set.rms_px.toFixed(3)} px, ${found}`;
}

// An image too large to upload: the server takes request bodies up to 1 MiB
// and the image travels as base64 (4/3 of its size) in JSON.
export const MAX_BOARD_IMAGE_BYTES = 700_000;
export function boardImageProblem(name: string, size: number): string | null {
  if (size > MAX_BOARD_IMAGE_BYTES)
    return `${name} is ${(size / 1e6).toFixed(1)} MB: images up to ${MAX_BOARD_IMAGE_BYTES / 1000} kB can be uploaded (save it as JPEG)`;
  return null;
}

// The review as the console's 3D view draws it: the solved cameras (pose,
// field of view from the site) and the triangulated lamp points.
export function reviewScene(review: Review, site: SiteCamera[]): SceneData {
  const cameras: RigCamera[] = review.cameras.map((c) => ({
    id: c.id,
    model: "kannala_brandt",
    width: c.width,
    height: c.height,
    fov_deg: site.find((s) => s.id === c.id)?.fov_deg ?? undefined,
    fx: 0,
    fy: 0,
    cx: c.width / 2,
    cy: c.height / 2,
    k: [],
    R_wc: c.rotation,
    t_wc: c.position,
  }));
  return { cameras, zones: [], tracks: [], trails: new Map(), selected: null, alertedTracks: new Set(), points: review.points };
}

// Step 6: the site's WGS84 origin the operator typed (the layout's `site`,
// spec "Geo-referencing"): all three empty -> no origin given (the save
// keeps the layout's own); otherwise each a number in the rig reader's
// range, or an error naming the field as the server would.
export type SiteOriginInput = { site: { lat_deg: number; lon_deg: number; alt_m: number } } | null;
export function siteOriginBody(lat: string, lon: string, alt: string): SiteOriginInput | { error: string } {
  if (lat.trim() === "" && lon.trim() === "" && alt.trim() === "") return null;
  const fields: Array<[string, string, number, number]> = [
    ["lat_deg", lat, -90, 90],
    ["lon_deg", lon, -180, 180],
    ["alt_m", alt, -12000, 100000],
  ];
  const site: Record<string, number> = {};
  for (const [key, text, lo, hi] of fields) {
    const v = text.trim() === "" ? NaN : Number(text);
    if (!Number.isFinite(v)) return { error: `site.${key}: expected a number` };
    if (v < lo || v > hi) return { error: `site.${key}: out of range (must be in [${lo}, ${hi}])` };
    site[key] = v;
  }
  return { site: { lat_deg: site.lat_deg, lon_deg: site.lon_deg, alt_m: site.alt_m } };
}
