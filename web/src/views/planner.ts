// The planner (docs/console.md "Planner"): a proposed layout, started from
// the active one, edited on a map (drag a camera; x, y, z, tilt and azimuth
// in fields; add, remove, accept the suggested one more camera), its
// coverage recomputed as it changes, beside the active layout or a kept
// proposal B with the same colour scale and the difference of their median
// bounds and coverage. Nothing reaches the server but POST /plan, unless the
// operator saves the proposal (PUT /rig, admin).
import type { ApiClient } from "../api";
import { compareSlices, differenceSummary, withCommonScale } from "../coverage";
import {
  addCamera,
  aimCamera,
  cameraAim,
  cameraPose,
  cloneRig,
  lookUpRotation,
  moveCamera,
  planCentre,
  removeCamera,
  setCameraHeight,
  suggestedPose,
  type Pose,
  type RigDoc,
} from "../proposal";
import { CoverageMap, PLAN_EXTENT_M, PLAN_GRID } from "./coverage_map";
import { esc } from "./health_view";
import "./planner.css";

const ALTITUDES = [5, 20, 50, 100];
const FIELDS = ["x", "y", "z", "tilt", "azimuth"] as const;

export class Planner {
  private root: HTMLElement;
  private active: RigDoc | null = null;
  private proposal: RigDoc | null = null;
  private kept: RigDoc | null = null; // proposal B
  private selected: string | null = null;
  private suggestion: Pose | null = null;
  private altitude = 50;
  private mapA: CoverageMap | null = null;
  private mapB: CoverageMap | null = null;

  constructor(private api: ApiClient) {
    this.root = document.createElement("div");
    this.root.id = "planner";
    this.root.hidden = true;
    document.body.appendChild(this.root);
  }

  // The active layout (GET /rig); a proposal starts from it.
  setActive(rig: unknown): void {
    this.active = cloneRig(rig);
    if (this.root.hidden) return;
    if (!this.proposal) this.reset(); // opened before the rig was loaded
    else if (this.compareWith() === "active") this.mapB?.setLayout(this.active);
  }

  open(): void {
    this.root.hidden = false;
    this.render();
    if (!this.proposal) this.reset();
    else this.refreshAll();
  }

  close(): void {
    this.root.hidden = true;
    this.mapA?.dispose();
    this.mapB?.dispose();
    this.mapA = this.mapB = null;
  }

  private $<T extends HTMLElement = HTMLElement>(id: string): T {
    return this.root.querySelector<T>(`#${id}`)!;
  }

  private render(): void {
    this.root.innerHTML = `
      <div class="pl-row"><h2>Planner</h2>
        <span class="pl-note">a proposed layout: drag a camera on the left map, or edit it below. Nothing is saved unless you save it.</span>
        <span style="flex:1"></span><button type="button" id="pl-close">Close</button></div>
      <div class="pl-row">
        <label>altitude <select id="pl-alt">${ALTITUDES.map((a) => `<option value="${a}" ${a === this.altitude ? "selected" : ""}>${a} m</option>`).join("")}</select></label>
        <button type="button" id="pl-reset">Start again from the active layout</button>
        <button type="button" id="pl-add">Add a camera</button>
        <button type="button" id="pl-remove">Remove the camera</button>
        <button type="button" id="pl-suggest">Suggest one more camera</button>
        <button type="button" id="pl-accept" disabled>Accept the suggestion</button>
        <button type="button" id="pl-keep" title="Keep this proposal as B, to compare the next one with it">Keep as B</button>
        <label>compare with <select id="pl-compare"><option value="active">the active layout</option><option value="kept" ${this.kept ? "" : "disabled"}>proposal B</option></select></label>
        <button type="button" id="pl-download">Download rig.json</button>
        <button type="button" id="pl-save" title="PUT /api/v1/rig (admin token): the proposal becomes the active layout">Save as the active layout…</button>
      </div>
      <div class="pl-row" id="pl-camera">
        <label>camera <select id="pl-cam"></select></label>
        ${FIELDS.map((f) => `<label>${f} <input id="pl-${f}" type="number" step="${f === "tilt" || f === "azimuth" ? 1 : 0.5}" size="6" /></label>`).join("")}
        <span class="pl-note">m; tilt from the zenith, azimuth clockwise from north, degrees</span>
      </div>
      <div class="pl-maps" id="pl-maps"></div>
      <div class="pl-row"><span id="pl-diff"></span></div>
      <div class="pl-row"><span class="pl-note" id="pl-suggestion"></span></div>
      <div class="pl-error" id="pl-error" role="alert"></div>`;
    const maps = this.$("pl-maps");
    this.mapA?.dispose();
    this.mapB?.dispose();
    this.mapA = new CoverageMap(this.api, maps, {
      name: "proposal",
      title: "proposal",
      onCameraDrag: (id, x, y, done) => this.drag(id, x, y, done),
      onSlice: () => this.compare(),
    });
    this.mapB = new CoverageMap(this.api, maps, { name: "compare", title: "active layout", onSlice: () => this.compare() });
    this.$("pl-close").addEventListener("click", () => this.close());
    this.$("pl-alt").addEventListener("change", () => {
      this.altitude = Number(this.$<HTMLSelectElement>("pl-alt").value);
      this.mapA?.setAltitude(this.altitude);
      this.mapB?.setAltitude(this.altitude);
      this.setSuggestion(null);
    });
    this.$("pl-reset").addEventListener("click", () => this.reset());
    this.$("pl-add").addEventListener("click", () => this.add());
    this.$("pl-remove").addEventListener("click", () => this.remove());
    this.$("pl-suggest").addEventListener("click", () => void this.suggest());
    this.$("pl-accept").addEventListener("click", () => this.accept());
    this.$("pl-keep").addEventListener("click", () => this.keep());
    this.$("pl-compare").addEventListener("change", () => this.showCompared());
    this.$("pl-download").addEventListener("click", () => this.download());
    this.$("pl-save").addEventListener("click", () => void this.save());
    this.$("pl-cam").addEventListener("change", () => this.select(this.$<HTMLSelectElement>("pl-cam").value));
    for (const f of FIELDS) this.$(`pl-${f}`).addEventListener("change", () => this.editField(f));
  }

  private compareWith(): "active" | "kept" {
    return this.root.querySelector<HTMLSelectElement>("#pl-compare")?.value === "kept" ? "kept" : "active";
  }

  private setError(text: string): void {
    const el = this.root.querySelector<HTMLElement>("#pl-error");
    if (el) el.textContent = text;
  }

  // A new proposal: a copy of the active layout, over the active layout's square.
  private reset(): void {
    this.proposal = cloneRig(this.active);
    this.setError(this.proposal ? "" : "No active layout to start from (GET /api/v1/rig).");
    this.selected = (this.proposal?.cameras[0]?.id as string | undefined) ?? null;
    this.setSuggestion(null);
    this.refreshAll();
  }

  private refreshAll(): void {
    const centre = this.active ? planCentre(this.active) : this.proposal ? planCentre(this.proposal) : null;
    for (const m of [this.mapA, this.mapB]) {
      m?.setCentre(centre);
      m?.setAltitude(this.altitude, false); // asked with the layout below
    }
    this.mapA?.setLayout(this.proposal);
    this.showCompared();
    this.showCamera();
  }

  private showCompared(): void {
    const kept = this.compareWith() === "kept" && this.kept;
    const title = this.root.querySelector<HTMLElement>('[data-map="compare"]');
    if (title) title.dataset.layout = kept ? "kept" : "active";
    this.mapB?.setTitle(kept ? "proposal B" : "active layout");
    this.mapB?.setLayout(kept ? this.kept : this.active);
  }

  // Both answers in: the same colour scale, and what the proposal changes.
  private compare(): void {
    const a = this.mapA?.current ?? null;
    const b = this.mapB?.current ?? null;
    const diff = this.root.querySelector<HTMLElement>("#pl-diff");
    if (!diff) return;
    if (!a || !b || a.altitude !== b.altitude) {
      diff.textContent = "";
      diff.dataset.medianDelta = "";
      this.mapA?.setShownSlice(a);
      this.mapB?.setShownSlice(b);
      return;
    }
    const [sa, sb] = withCommonScale(a, b);
    this.mapA?.setShownSlice(sa);
    this.mapB?.setShownSlice(sb);
    const d = compareSlices(b, a);
    diff.textContent = `proposal against ${this.compareWith() === "kept" ? "proposal B" : "the active layout"} at ${a.altitude} m: ${differenceSummary(d)} (same colour scale, ${sa.lo.toPrecision(2)}-${sa.hi.toPrecision(2)} m)`;
    diff.dataset.medianDelta = d.medianDelta === null ? "" : String(d.medianDelta);
  }

  private changed(now: boolean): void {
    this.mapA?.setLayout(this.proposal, now ? "now" : "debounce");
    this.showCamera();
  }

  private drag(id: string, x: number, y: number, done: boolean): void {
    if (!this.proposal || !cameraPose(this.proposal, id)) return;
    this.proposal = moveCamera(this.proposal, id, x, y);
    this.selected = id;
    this.changed(done);
  }

  private select(id: string): void {
    this.selected = id;
    this.showCamera();
  }

  // The selected camera's fields and the marks on the map.
  private showCamera(): void {
    const cams = (this.proposal?.cameras ?? []).map((c) => String(c.id));
    if (this.selected && !cams.includes(this.selected)) this.selected = cams[0] ?? null;
    const sel = this.root.querySelector<HTMLSelectElement>("#pl-cam");
    if (!sel) return;
    const options = cams.map((id) => `<option value="${esc(id)}">${esc(id)}</option>`).join("");
    if (sel.innerHTML !== options) sel.innerHTML = options;
    sel.value = this.selected ?? "";
    const pose = this.proposal && this.selected ? cameraPose(this.proposal, this.selected) : null;
    const aim = pose ? cameraAim(pose.R_wc) : null;
    const values: Record<(typeof FIELDS)[number], number | null> = {
      x: pose?.t_wc[0] ?? null,
      y: pose?.t_wc[1] ?? null,
      z: pose?.t_wc[2] ?? null,
      tilt: aim?.tiltDeg ?? null,
      azimuth: aim?.azimuthDeg ?? null,
    };
    for (const f of FIELDS) {
      const input = this.$<HTMLInputElement>(`pl-${f}`);
      if (document.activeElement === input) continue; // being typed in
      input.value = values[f] === null ? "" : String(+values[f]!.toFixed(f === "tilt" || f === "azimuth" ? 1 : 2));
      input.disabled = values[f] === null;
    }
    this.mapA?.setMarks(this.selected, this.suggestion ? this.ghostRig() : null);
  }

  private editField(f: (typeof FIELDS)[number]): void {
    const id = this.selected;
    const pose = this.proposal && id ? cameraPose(this.proposal, id) : null;
    const v = Number(this.$<HTMLInputElement>(`pl-${f}`).value);
    if (!this.proposal || !id || !pose || !Number.isFinite(v)) return;
    if (f === "x") this.proposal = moveCamera(this.proposal, id, v, pose.t_wc[1]);
    else if (f === "y") this.proposal = moveCamera(this.proposal, id, pose.t_wc[0], v);
    else if (f === "z") this.proposal = setCameraHeight(this.proposal, id, v);
    else {
      const aim = cameraAim(pose.R_wc);
      const tilt = f === "tilt" ? Math.min(180, Math.max(0, v)) : aim.tiltDeg;
      const azimuth = f === "azimuth" ? v : aim.azimuthDeg;
      this.proposal = aimCamera(this.proposal, id, tilt, azimuth);
    }
    this.changed(true);
  }

  private add(): void {
    if (!this.proposal || this.proposal.cameras.length === 0) return;
    const [cx, cy] = this.active ? planCentre(this.active) : planCentre(this.proposal);
    const heights = this.proposal.cameras.map((c) => cameraPose(this.proposal!, String(c.id))?.t_wc[2] ?? 0);
    const z = heights.reduce((a, b) => a + b, 0) / Math.max(1, heights.length);
    const added = addCamera(this.proposal, { R_wc: lookUpRotation(0, 0), t_wc: [cx + 25, cy + 25, z] });
    this.proposal = added.rig;
    this.selected = added.id;
    this.changed(true);
  }

  private remove(): void {
    if (!this.proposal || !this.selected) return;
    this.proposal = removeCamera(this.proposal, this.selected);
    this.selected = null;
    this.changed(true);
  }

  private ghostRig(): RigDoc | null {
    if (!this.proposal || !this.suggestion) return null;
    const ghost = addCamera(this.proposal, this.suggestion).rig;
    return { ...ghost, cameras: ghost.cameras.slice(-1).map((c) => ({ ...c, id: "suggested" })) };
  }

  private setSuggestion(pose: Pose | null, text = ""): void {
    this.suggestion = pose;
    const accept = this.root.querySelector<HTMLButtonElement>("#pl-accept");
    if (accept) accept.disabled = pose === null;
    const note = this.root.querySelector<HTMLElement>("#pl-suggestion");
    if (note) note.textContent = text;
    this.mapA?.setMarks(this.selected, pose ? this.ghostRig() : null);
  }

  // POST /plan with "suggest": where one more camera shrinks the median
  // bound most (docs/planning.md "Suggestion"), drawn dashed until accepted.
  private async suggest(): Promise<void> {
    if (!this.proposal) return;
    this.setSuggestion(null, "searching 2625 layouts for one more camera…");
    const centre = this.active ? planCentre(this.active) : planCentre(this.proposal);
    const r = await this.api.post("/plan", {
      rig: this.proposal,
      options: { altitudes_m: [this.altitude], grid: PLAN_GRID, extent_m: PLAN_EXTENT_M, centre_m: centre, suggest: true },
    });
    if (!r.ok) {
      this.setSuggestion(null, `suggestion: ${r.error}`);
      return;
    }
    const pose = suggestedPose(r.data);
    if (!pose) {
      this.setSuggestion(null, "no suggestion (nothing covered)");
      return;
    }
    const s = (r.data as { suggestion: { median_bound_rms_m_before: number; median_bound_rms_m_after: number; tilt_deg: number; tilt_azimuth_deg: number } }).suggestion;
    this.setSuggestion(
      pose,
      `suggested camera (dashed) at ${pose.t_wc[0].toFixed(1)}, ${pose.t_wc[1].toFixed(1)} m, tilt ${s.tilt_deg}° towards ${s.tilt_azimuth_deg}°: ` +
        `median bound of the covered cells ${s.median_bound_rms_m_before.toPrecision(3)} -> ${s.median_bound_rms_m_after.toPrecision(3)} m`,
    );
  }

  private accept(): void {
    if (!this.proposal || !this.suggestion) return;
    const added = addCamera(this.proposal, this.suggestion);
    this.proposal = added.rig;
    this.selected = added.id;
    this.setSuggestion(null);
    this.changed(true);
  }

  private keep(): void {
    if (!this.proposal) return;
    this.kept = cloneRig(this.proposal);
    const sel = this.$<HTMLSelectElement>("pl-compare");
    sel.querySelector<HTMLOptionElement>('option[value="kept"]')!.disabled = false;
    sel.value = "kept";
    this.showCompared();
  }

  private download(): void {
    if (!this.proposal) return;
    const url = URL.createObjectURL(new Blob([JSON.stringify(this.proposal, null, 1)], { type: "application/json" }));
    const a = document.createElement("a");
    a.href = url;
    a.download = "proposal.rig.json";
    a.click();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  }

  // The only write: on the operator's confirmation, PUT /rig (admin).
  private async save(): Promise<void> {
    if (!this.proposal) return;
    if (!window.confirm("Make this proposal the site's active camera layout (a new layout version)?")) return;
    const r = await this.api.request("PUT", "/rig", this.proposal);
    this.setError(r.ok ? "" : `save: ${r.error}${r.status === 403 ? " (an admin token is needed)" : ""}`);
    if (r.ok) this.setActive(this.proposal);
  }
}
