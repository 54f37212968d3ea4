import { describe, expect, it } from "vitest";
import {
  boardImageProblem,
  boardSummary,
  coverageCells,
  currentStep,
  discoveryGuidance,
  histogramSeries,
  parseBaselineRows,
  parseWizardState,
  reviewBounds,
  reviewScene,
  siteOriginBody,
  stepReachable,
  type Review,
  type WizardState,
} from "./wizard_state";

function state(step: string): WizardState {
  return parseWizardState({
    step,
    site: "demo",
    site_cameras: [],
    cameras: ["cam1", "cam2"],
    baselines: [],
    flight: { status: "idle", progress: 0, spots: 0, cameras: [], coverage: null },
    solve: { status: "idle", stage: "", progress: 0 },
    saved_version: null,
    demo_chessboards: false,
    error: null,
  });
}

describe("wizard state", () => {
  it("says which site cameras Aravis did not find and which found devices are not configured", () => {
    const camera = (id: string) => ({ id, model: "kannala_brandt", width: 1024, height: 1024, fov_deg: 160, intrinsics_from: "stored" as const, chessboard: null });
    const device = (id: string, cam: string | null) => ({ id, vendor: "Aravis", model: "Fake", serial: id.slice(-1), address: "", protocol: "GigEVision", camera: cam });
    const s = { ...state("cameras"), site_cameras: [camera("cam1"), camera("cam2")] };
    // Not an Aravis site (or nothing found): no guidance from discovery.
    expect(discoveryGuidance(s)).toEqual([]);
    expect(discoveryGuidance({ ...s, discovered_cameras: [device("Fake_1", "cam1"), device("Fake_2", "cam2")] })).toEqual([]);
    expect(discoveryGuidance({ ...s, discovered_cameras: [device("Fake_1", "cam1"), device("Fake_3", null)] })).toEqual([
      "cam2: its configured device was not found on the network",
      "Fake_3 (Aravis Fake 3) was found but is not in the site config",
    ]);
  });

  it("parses the server's state and rejects what it is not", () => {
    expect(state("flight").step).toBe("flight");
    expect(() => parseWizardState({ step: "flight" })).toThrow("'site_cameras' missing");
    expect(() => parseWizardState([])).toThrow("expected an object");
    expect(() => state("bogus")).toThrow("unknown step 'bogus'");
  });

  it("resumes at the server's step; later steps are locked", () => {
    const s = state("flight");
    expect(currentStep(s)).toBe("flight");
    expect(stepReachable(s, "cameras")).toBe(true);
    expect(stepReachable(s, "flight")).toBe(true);
    expect(stepReachable(s, "solve")).toBe(false);
    expect(currentStep(state("saved"))).toBe("save");
    expect(stepReachable(state("saved"), "review")).toBe(true);
    const solved = state("review");
    expect(stepReachable(solved, "save")).toBe(false);
    solved.solve.status = "done";
    expect(stepReachable(solved, "save")).toBe(true);
  });

  it("checks the baseline rows before they are sent", () => {
    const cams = ["cam1", "cam2", "cam3"];
    expect(parseBaselineRows([{ a: "", b: "", distance: "" }], cams)).toEqual({
      ok: false,
      error: "Enter at least one measured distance between two camera centres.",
    });
    expect(parseBaselineRows([{ a: "cam1", b: "cam1", distance: "3" }], cams)).toEqual({
      ok: false,
      error: "Baseline 1: the two cameras must differ.",
    });
    expect(parseBaselineRows([{ a: "cam1", b: "cam2", distance: "-1" }], cams).ok).toBe(false);
    expect(parseBaselineRows([{ a: "cam1", b: "cam2", distance: "" }], cams).ok).toBe(false);
    expect(parseBaselineRows([{ a: "cam1", b: "cam9", distance: "2" }], cams)).toEqual({
      ok: false,
      error: "Baseline 1: choose two of the chosen cameras.",
    });
    expect(
      parseBaselineRows(
        [
          { a: "cam1", b: "cam2", distance: "12.01" },
          { a: "", b: "", distance: " " },
          { a: "cam1", b: "cam3", distance: "11.99" },
        ],
        cams,
      ),
    ).toEqual({
      ok: true,
      baselines: [
        { a: "cam1", b: "cam2", distance_m: 12.01 },
        { a: "cam1", b: "cam3", distance_m: 11.99 },
      ],
    });
  });

  it("turns the review into plot data", () => {
    const cam = (id: string, hist: number[], position: [number, number, number] | null) => ({
      id,
      calibrated: true,
      status: "calibrated",
      reprojection_rms_px: 0.01,
      spots: 10,
      inliers: 10,
      outliers: 0,
      coverage: 0.2,
      width: 1024,
      height: 1024,
      position,
      rotation: null,
      histogram: hist,
      residuals: [],
    });
    const review: Review = {
      cameras: [cam("cam1", [3, 1, 0, 0], [0, 0, 0]), cam("cam2", [2, 2, 0, 1], [12, -4, 0])],
      histogram_bin_px: 0.25,
      points: [[6, 30, 25]],
      num_points: 1,
      baselines: [],
      metric_scale: true,
      baseline_rms_m: 0.01,
    };
    expect(histogramSeries(review)).toEqual([
      [0.125, 0.375, 0.625, 0.875],
      [3, 1, 0, 0],
      [2, 2, 0, 1],
    ]);
    const b = reviewBounds(review);
    expect(b.minX).toBeCloseTo(-1.7);
    expect(b.maxX).toBeCloseTo(13.7);
    expect(b.minY).toBeCloseTo(-5.7);
    expect(b.maxY).toBeCloseTo(31.7);
  });

  it("shades coverage cells relative to the fullest, outside the view apart", () => {
    expect(
      coverageCells({ id: "cam1", spots: 6, grid: 2, cells: [0, 4, 2, 0], in_view: [0, 1, 1, 1], fraction: 0.67, empty_regions: [] }),
    ).toEqual(["out", 1, 0.5, 0]);
  });
  it("sums up a chessboard set and refuses images too large to upload", () => {
    expect(boardSummary(null)).toBe("no chessboard images");
    const image = (name: string, found: boolean) => ({ name, found, used: false, failure: found ? null : "board not found", rms_px: null });
    const set = {
      board: { cols: 9, rows: 6, square_m: 0.05 },
      images: [image("a.jpg", true), image("b.jpg", true), image("c.jpg", false)],
      found: 2,
      min_views: 3,
      rms_px: null,
      first_stage_rms_px: null,
      params: null,
    };
    expect(boardSummary(set)).toBe("board found in 2 of 3 images (at least 3 needed)");
    set.images.push(image("d.jpg", true));
    set.found = 3;
    expect(boardSummary(set)).toBe("board found in 3 of 4 images, not calibrated yet");
    expect(boardSummary({ ...set, rms_px: 0.0812 })).toBe("RMS 0.081 px, board found in 3 of 4 images");
    expect(boardImageProblem("a.jpg", 300_000)).toBeNull();
    expect(boardImageProblem("big.png", 3_400_000)).toBe("big.png is 3.4 MB: images up to 700 kB can be uploaded (save it as JPEG)");
  });
  it("hands the review to the 3D view: solved cameras with the site's field of view, the lamp points", () => {
    const cam = (id: string, position: [number, number, number] | null) => ({
      id, calibrated: position !== null, status: "calibrated", reprojection_rms_px: 0.05, spots: 10, inliers: 10, outliers: 0, coverage: 0.5,
      width: 1024, height: 1024, position, rotation: position ? [1, 0, 0, 0, 1, 0, 0, 0, 1] : null, histogram: [], residuals: [],
    });
    const review: Review = {
      cameras: [cam("cam1", [0, 0, 0]), cam("cam2", null)],
      histogram_bin_px: 0.01,
      points: [[1, 2, 25], [3, 4, 26]],
      num_points: 2,
      baselines: [],
      metric_scale: true,
      baseline_rms_m: 0.01,
    };
    const scene = reviewScene(review, [{ id: "cam1", model: "kannala_brandt", width: 1024, height: 1024, fov_deg: 160, intrinsics_from: "stored", chessboard: null }]);
    expect(scene.cameras.map((c) => [c.id, c.fov_deg, c.t_wc])).toEqual([["cam1", 160, [0, 0, 0]], ["cam2", undefined, null]]);
    expect(scene.points).toEqual(review.points);
    expect(scene.tracks).toEqual([]);
  });
});

describe("siteOriginBody", () => {
  it("gives the layout's site, none when empty, errors naming the field", () => {
    expect(siteOriginBody("51.1789", " -1.8262", "100.5")).toEqual({ site: { lat_deg: 51.1789, lon_deg: -1.8262, alt_m: 100.5 } });
    expect(siteOriginBody("", " ", "")).toBeNull();
    expect(siteOriginBody("95", "0", "0")).toEqual({ error: "site.lat_deg: out of range (must be in [-90, 90])" });
    expect(siteOriginBody("10", "-180.5", "0")).toEqual({ error: "site.lon_deg: out of range (must be in [-180, 180])" });
    expect(siteOriginBody("10", "20", "")).toEqual({ error: "site.alt_m: expected a number" });
    expect(siteOriginBody("ten", "20", "3")).toEqual({ error: "site.lat_deg: expected a number" });
    expect(siteOriginBody("10", "20", "200000")).toEqual({ error: "site.alt_m: out of range (must be in [-12000, 100000])" });
  });
});
