// One layout's coverage map (docs/console.md "Planner"): a plan view of the
// layout's cameras over its coverage layer at one altitude (POST /plan,
// asked again, debounced, whenever the layout changes; src/debounced_request.ts)
// with a caption giving the median bound and the covered
// fraction. The planner shows two side by side; the calibration wizard's
// review one of the solved layout.
import type { ApiClient } from "../api";
import { parseCoverage, sliceSummary, type CoverageSlice } from "../coverage";
import { DebouncedRequest } from "../debounced_request";
import { parseRig } from "../geometry";
import type { RigDoc } from "../proposal";
import { PlanView, type PlanViewOptions } from "./plan_view";
import type { SceneData } from "./scene_data";

export const PLAN_GRID = 60; // cells a side, as the console's coverage layer
export const PLAN_EXTENT_M = 200;

export interface CoverageMapOptions extends PlanViewOptions {
  name: string; // data-map of the element (the e2e test finds it by it)
  title: string;
  onSlice?: (slice: CoverageSlice | null) => void; // a new answer (null: none)
}

export class CoverageMap {
  readonly element: HTMLElement;
  private caption: HTMLElement;
  private view: PlanView;
  private rig: RigDoc | null = null;
  private altitude = 50;
  private centre: [number, number] | null = null; // the grid's centre; none: the cameras' mean
  private slice: CoverageSlice | null = null; // as the server answered
  private shown: CoverageSlice | null = null; // with the colour scale in use
  private error = "";
  private selectedCamera: string | null = null;
  private ghost: RigDoc | null = null; // cameras drawn dashed, not planned (a suggestion)
  private request: DebouncedRequest<{ slice: CoverageSlice | null; error: string }>;

  constructor(
    private api: ApiClient,
    parent: HTMLElement,
    private options: CoverageMapOptions,
  ) {
    this.element = document.createElement("div");
    this.element.className = "cov-map";
    this.element.dataset.map = options.name;
    this.caption = document.createElement("div");
    this.caption.className = "cov-caption";
    const host = document.createElement("div");
    host.className = "cov-host";
    this.element.append(this.caption, host);
    parent.appendChild(this.element);
    this.view = new PlanView(host, { onCameraDrag: options.onCameraDrag, fitCoverage: true });
    this.request = new DebouncedRequest(
      (signal) => this.ask(signal),
      (r) => {
        this.slice = r.slice;
        this.shown = r.slice;
        this.error = r.error;
        this.options.onSlice?.(r.slice);
        this.draw();
      },
    );
    this.draw();
  }

  // The layout to show. "replace": another layout (the answer in flight is
  // dropped); "now": an edit of this one (asked at once, or right after the
  // answer in flight); "debounce": a camera being dragged.
  setLayout(rig: RigDoc | null, how: "replace" | "now" | "debounce" = "replace"): void {
    this.rig = rig;
    this.draw();
    if (!rig) {
      this.request.cancel();
      this.slice = this.shown = null;
      this.options.onSlice?.(null);
      return;
    }
    if (how === "replace") this.request.restart();
    else if (how === "now") this.request.flush();
    else this.request.ask();
  }

  setAltitude(altitude: number, ask = true): void {
    this.altitude = altitude;
    if (this.rig && ask) this.request.restart();
  }

  setCentre(centre: [number, number] | null): void {
    this.centre = centre;
  }

  // Draw the answer with this colour scale (the other map's too).
  setShownSlice(slice: CoverageSlice | null): void {
    this.shown = slice;
    this.draw();
  }

  setMarks(selectedCamera: string | null, ghost: RigDoc | null): void {
    this.selectedCamera = selectedCamera;
    this.ghost = ghost;
    this.draw();
  }

  setTitle(title: string): void {
    this.options.title = title;
    this.draw();
  }

  get current(): CoverageSlice | null {
    return this.slice;
  }

  get busy(): boolean {
    return this.request.busy;
  }

  dispose(): void {
    this.request.cancel();
    this.view.dispose();
    this.element.remove();
  }

  private async ask(signal: AbortSignal): Promise<{ slice: CoverageSlice | null; error: string }> {
    this.draw();
    const options: Record<string, unknown> = { altitudes_m: [this.altitude], grid: PLAN_GRID, extent_m: PLAN_EXTENT_M };
    if (this.centre) options.centre_m = this.centre;
    const r = await this.api.request("POST", "/plan", { rig: this.rig, options }, signal);
    if (signal.aborted) throw new Error("aborted");
    if (!r.ok) return { slice: null, error: r.error };
    const slice = parseCoverage(r.data);
    return { slice, error: slice ? "" : "not a plan" };
  }

  private draw(): void {
    const s = this.slice;
    const state = this.request.busy ? " · computing" : "";
    let text: string;
    if (!this.rig) text = "no layout";
    else if (this.error) text = `unavailable (${this.error})`;
    else if (!s) text = "computing";
    else text = `at ${s.altitude} m: ${sliceSummary(s)}`;
    this.caption.textContent = `${this.options.title}: ${text}${s ? state : ""}`;
    this.element.dataset.median = s?.median != null ? String(s.median) : "";
    this.element.dataset.covered = s ? String(1 - s.blindFraction) : "";
    this.element.dataset.busy = String(this.request.busy);
    const ghosts = this.ghost ? parseRig(this.ghost).cameras : [];
    const data: SceneData = {
      cameras: [...(this.rig ? parseRig(this.rig).cameras : []), ...ghosts],
      zones: [],
      tracks: [],
      trails: new Map(),
      selected: null,
      alertedTracks: new Set(),
      coverage: this.shown,
      selectedCamera: this.selectedCamera,
      ghosts: ghosts.map((c) => c.id),
    };
    this.view.update(data);
  }
}
