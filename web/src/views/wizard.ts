// The guided calibration wizard (issue 10, docs/calibration.md "Wizard"):
// six steps over /api/v1/calibration. The server holds the session, so the
// page resumes wherever the operator left it; progress comes as `calibration`
// stream messages (onProgress) and from polling while the flight or the
// solve runs. Every error the server returns is shown as its message.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import "./wizard.css";
import { cloneRig } from "../proposal";
import { CoverageMap } from "./coverage_map";
import type { ApiClient, ApiResult } from "../api";
import { esc } from "./health_view";
import type { SceneView } from "./scene_data";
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
  WIZARD_STEPS,
  type BoardSet,
  type CameraCoverage,
  type Chessboard,
  type SiteCamera,
  type CameraFlight,
  type Review,
  type WizardState,
  type WizardStep,
} from "../wizard_state";

const TITLES: Record<WizardStep, string> = {
  cameras: "1 Cameras",
  baselines: "2 Baselines",
  flight: "3 Lamp flight",
  solve: "4 Solve",
  review: "5 Review",
  save: "6 Save",
};
const PALETTE = ["#7fc4ff", "#ffb347", "#9be37b", "#ff7a9c", "#c79bff", "#ffe066", "#5ee6d0", "#ff9f6b"];

// Step 1 on an Aravis site: the cameras Aravis finds, which site camera each
// is, and what does not match the site config (nothing elsewhere).
function discoveredTable(s: WizardState): string {
  const found = s.discovered_cameras ?? [];
  if (found.length === 0) return "";
  const rows = found
    .map((d) => `<tr><td>${esc(d.id)}</td><td>${esc(`${d.vendor} ${d.model}`)}</td><td>${esc(d.serial)}</td>
      <td>${esc(d.address)}</td><td>${esc(d.protocol)}</td><td>${d.camera === null ? "–" : esc(d.camera)}</td></tr>`)
    .join("");
  const guidance = discoveryGuidance(s).map((g) => `<li>${esc(g)}</li>`).join("");
  return `<h4>Cameras found on the network</h4>
    <table id="wz-discovered"><thead><tr><th>device</th><th>camera model</th><th>serial</th><th>address</th><th>protocol</th><th>site camera</th></tr></thead><tbody>${rows}</tbody></table>
    <ul class="wz-guidance" id="wz-discovery-guidance">${guidance}</ul>`;
}

// A file's bytes as base64 (the upload's `data`).
function fileBase64(file: File): Promise<string> {
  return new Promise((resolve, reject) => {
    const reader = new FileReader();
    reader.onload = () => resolve(String(reader.result).replace(/^data:[^,]*,/, ""));
    reader.onerror = () => reject(reader.error ?? new Error(`${file.name}: cannot be read`));
    reader.readAsDataURL(file);
  });
}

// A square canvas with a caption under it, drawn once by `draw`.
function canvasTile(size: number, label: string, draw: (g: CanvasRenderingContext2D, size: number) => void): HTMLElement {
  const tile = document.createElement("div");
  tile.className = "wz-cam";
  const canvas = document.createElement("canvas");
  canvas.width = canvas.height = size;
  const g = canvas.getContext("2d");
  if (g) draw(g, size);
  const caption = document.createElement("div");
  caption.textContent = label;
  tile.append(canvas, caption);
  return tile;
}

// A camera image (or the empty frame) with the lamp's spot circled; `spot`
// in the camera's raw pixels, `sourceWidth` wide.
function liveTile(id: string, bitmap: ImageBitmap | null, spot: { x: number; y: number } | null, sourceWidth: number, label: string): HTMLElement {
  const tile = canvasTile(200, label, (g, size) => {
    if (bitmap) g.drawImage(bitmap, 0, 0, size, (size * bitmap.height) / bitmap.width);
    if (spot) {
      const s = size / sourceWidth;
      g.strokeStyle = "#ff7a9c";
      g.lineWidth = 2;
      g.beginPath();
      g.arc(spot.x * s, spot.y * s, 7, 0, 2 * Math.PI);
      g.stroke();
    }
  });
  tile.dataset.cam = id;
  tile.dataset.live = bitmap ? "image" : "none";
  return tile;
}

export class Wizard {
  private root: HTMLElement;
  private state: WizardState | null = null;
  private review: Review | null = null;
  private shown: WizardStep = "cameras";
  private timer: number | null = null;
  private plot: uPlot | null = null;
  private progressText = "";
  private boardCam: string | null = null; // the camera whose chessboard panel is open
  private boardStatus = "";
  private scene3d: SceneView | null = null;
  private coverageMap: CoverageMap | null = null; // the review's coverage of the solved layout
  private frameCache = new Map<string, { key: string; bitmap: ImageBitmap }>(); // newest flight frame per camera

  constructor(private api: ApiClient) {
    this.root = document.createElement("div");
    this.root.id = "wizard";
    this.root.hidden = true;
    document.body.appendChild(this.root);
  }

  async open(): Promise<void> {
    this.root.hidden = false;
    await this.refresh(true);
  }

  close(): void {
    this.root.hidden = true;
    this.stopPolling();
  }

  // A `calibration` stream message: {stage, progress, message}.
  onProgress(data: { stage: string; progress: number; message: string }): void {
    this.progressText = `${data.stage} ${(data.progress * 100).toFixed(0)} % ${data.message}`;
    const el = this.root.querySelector<HTMLElement>("#wz-live");
    if (el) el.textContent = this.progressText;
    const bar = this.root.querySelector<HTMLProgressElement>("#wz-progress");
    if (bar) bar.value = data.progress;
    if (!this.root.hidden && (data.stage === "done" || data.stage === "failed" || data.progress >= 1)) void this.refresh(false);
  }

  private async call<T>(method: string, path: string, body?: unknown): Promise<ApiResult<T>> {
    const r = await this.api.request<T>(method, `/calibration${path}`, body);
    this.setError(r.ok ? "" : r.error);
    return r;
  }

  private setError(text: string): void {
    const el = this.root.querySelector<HTMLElement>("#wz-error");
    if (el) el.textContent = text;
  }

  private async refresh(jump: boolean): Promise<void> {
    const r = await this.api.get<unknown>("/calibration");
    if (!r.ok) {
      this.renderShell();
      this.setError(r.error);
      return;
    }
    try {
      this.state = parseWizardState(r.data);
    } catch (e) {
      this.renderShell();
      this.setError(String(e));
      return;
    }
    if (jump) this.shown = currentStep(this.state);
    if (!stepReachable(this.state, this.shown)) this.shown = currentStep(this.state);
    if (this.shown === "review" || this.shown === "save") {
      const rv = await this.api.get<Review>("/calibration/review");
      this.review = rv.ok ? rv.data : null;
    }
    this.render();
    const busy = this.state.flight.status === "running" || this.state.solve.status === "running";
    if (busy) this.startPolling();
    else this.stopPolling();
  }

  private startPolling(): void {
    if (this.timer !== null) return;
    this.timer = window.setInterval(() => void this.refresh(false), 700);
  }

  private stopPolling(): void {
    if (this.timer !== null) window.clearInterval(this.timer);
    this.timer = null;
  }

  private go(step: WizardStep): void {
    this.shown = step;
    void this.refresh(false);
  }

  private renderShell(): HTMLElement {
    this.root.innerHTML = `
      <div class="wz-row"><h2>Calibration wizard</h2><span class="wz-note" id="wz-site"></span>
        <span style="flex:1"></span><button type="button" id="wz-close">Close</button></div>
      <div class="wz-steps" id="wz-steps"></div>
      <div class="wz-page" id="wz-page"></div>
      <div class="wz-error" id="wz-error" role="alert"></div>`;
    this.root.querySelector("#wz-close")!.addEventListener("click", () => this.close());
    return this.root.querySelector<HTMLElement>("#wz-page")!;
  }

  private render(): void {
    const s = this.state!;
    this.scene3d?.dispose();
    this.scene3d = null;
    this.coverageMap?.dispose();
    this.coverageMap = null;
    const page = this.renderShell();
    this.root.querySelector("#wz-site")!.textContent = s.site;
    const steps = this.root.querySelector<HTMLElement>("#wz-steps")!;
    for (const step of WIZARD_STEPS) {
      const b = document.createElement("button");
      b.type = "button";
      b.id = `wz-step-${step}`;
      b.textContent = TITLES[step];
      b.disabled = !stepReachable(s, step);
      if (step === this.shown) b.setAttribute("aria-current", "step");
      b.addEventListener("click", () => this.go(step));
      steps.appendChild(b);
    }
    page.dataset.step = this.shown;
    if (s.error) this.setError(s.error);
    ({ cameras: () => this.renderCameras(page), baselines: () => this.renderBaselines(page), flight: () => this.renderFlight(page),
       solve: () => this.renderSolve(page), review: () => this.renderReview(page), save: () => this.renderSave(page) })[this.shown]();
  }

  private renderCameras(page: HTMLElement): void {
    const s = this.state!;
    const source = (c: SiteCamera) =>
      `<select class="wz-source" data-cam="${esc(c.id)}">
        <option value="stored" ${c.intrinsics_from !== "chessboard" ? "selected" : ""}>${c.intrinsics_from === "uploaded" ? "uploaded" : "stored"}</option>
        <option value="chessboard" ${c.intrinsics_from === "chessboard" ? "selected" : ""} ${c.chessboard?.rms_px != null ? "" : "disabled"}>chessboard${
          c.chessboard?.rms_px != null ? ` (RMS ${c.chessboard.rms_px.toFixed(3)} px)` : ""
        }</option></select>`;
    const rows = s.site_cameras
      .map((c) => `<tr><td><input type="checkbox" data-cam="${esc(c.id)}" ${s.cameras.length === 0 || s.cameras.includes(c.id) ? "checked" : ""}/></td>
        <td>${esc(c.id)}</td><td>${esc(c.model)}</td><td>${c.width} x ${c.height}</td><td>${c.fov_deg ?? "–"}°</td><td>${source(c)}</td>
        <td><button type="button" data-board="${esc(c.id)}" ${this.boardCam === c.id ? 'aria-pressed="true"' : ""}>Chessboard…</button></td>
        <td class="wz-note">${esc(boardSummary(c.chessboard))}</td></tr>`)
      .join("");
    page.innerHTML = `<h3>Cameras and intrinsics</h3>
      <p class="wz-note">The site's cameras with their stored intrinsics. For each, keep the stored intrinsics or calibrate them from chessboard images (Chessboard…); or paste a rig.json of calibrated intrinsics (optional).</p>
      <table><thead><tr><th></th><th>camera</th><th>model</th><th>image</th><th>field of view</th><th>intrinsics</th><th></th><th>chessboard</th></tr></thead><tbody>${rows}</tbody></table>
      ${discoveredTable(s)}
      <div class="wz-cams" id="wz-camera-views"></div>
      <div id="wz-board-host"></div>
      <textarea id="wz-intrinsics" rows="3" cols="80" placeholder="optional: rig.json with intrinsics"></textarea>
      <div class="wz-row"><button type="button" id="wz-cameras-next">Use these cameras</button></div>`;
    page.querySelectorAll<HTMLButtonElement>("button[data-board]").forEach((b) =>
      b.addEventListener("click", () => {
        this.boardCam = this.boardCam === b.dataset.board ? null : b.dataset.board!;
        this.render();
      }),
    );
    void this.showCameraViews(page.querySelector<HTMLElement>("#wz-camera-views")!, s.site_cameras);
    const cam = s.site_cameras.find((c) => c.id === this.boardCam);
    if (cam) this.renderBoardPanel(page.querySelector<HTMLElement>("#wz-board-host")!, cam);
    page.querySelector("#wz-cameras-next")!.addEventListener("click", async () => {
      const cameras = [...page.querySelectorAll<HTMLInputElement>("input[data-cam]")].filter((i) => i.checked).map((i) => i.dataset.cam!);
      const intrinsics_from: Record<string, string> = {};
      page.querySelectorAll<HTMLSelectElement>("select.wz-source").forEach((sel) => {
        const c = s.site_cameras.find((x) => x.id === sel.dataset.cam);
        // "stored" on an uploaded camera keeps the upload (the option reads "uploaded").
        if (sel.value === "chessboard" || c?.intrinsics_from === "chessboard") intrinsics_from[sel.dataset.cam!] = sel.value;
      });
      const text = page.querySelector<HTMLTextAreaElement>("#wz-intrinsics")!.value.trim();
      let intrinsics: unknown = null;
      if (text) {
        try {
          intrinsics = JSON.parse(text);
        } catch {
          this.setError("The intrinsics are not valid JSON.");
          return;
        }
      }
      const r = await this.call("PUT", "/cameras", { cameras, intrinsics, intrinsics_from });
      if (r.ok) this.go("baselines");
    });
  }

  // One camera's chessboard images: upload (files, or the demo site's set),
  // the list with what was found, and the fit with its RMS.
  private renderBoardPanel(host: HTMLElement, cam: SiteCamera): void {
    const s = this.state!;
    const set = cam.chessboard;
    const board = set?.board ?? { cols: 9, rows: 6, square_m: 0.05 };
    const p = set?.params;
    host.innerHTML = `<div class="wz-board" id="wz-board" data-cam="${esc(cam.id)}"><h3>${esc(cam.id)}: intrinsics from chessboard images</h3>
      <div class="wz-row">board <input id="wz-board-cols" size="3" value="${board.cols}"/> x <input id="wz-board-rows" size="3" value="${board.rows}"/> inner corners,
        squares <input id="wz-board-square" size="6" value="${board.square_m}"/> m</div>
      <div class="wz-row"><label>images (${cam.width} x ${cam.height}, PNG or JPEG) <input type="file" id="wz-board-files" multiple accept="image/*"/></label>
        ${s.demo_chessboards ? '<button type="button" id="wz-board-demo">Upload the demo site\'s chessboard set</button>' : ""}
        <button type="button" id="wz-board-calibrate" ${set && set.found > 0 ? "" : "disabled"}>Calibrate</button>
        <button type="button" id="wz-board-clear" ${set && set.images.length > 0 ? "" : "disabled"}>Clear</button>
        <span class="wz-note" id="wz-board-status">${esc(this.boardStatus)}</span></div>
      <div class="wz-row" id="wz-board-result">${esc(boardSummary(set))}${
        p ? ` · fx ${p[0].toFixed(2)} fy ${p[1].toFixed(2)} cx ${p[2].toFixed(2)} cy ${p[3].toFixed(2)} k ${p.slice(4, 8).map((v) => v.toFixed(4)).join(" ")}` : ""
      }</div>
      <ul class="wz-board-images" id="wz-board-images">${(set?.images ?? [])
        .map((im) => `<li class="${im.found ? "" : "wz-bad"}">${esc(im.name)}: ${im.found ? (im.rms_px !== null ? `${im.rms_px.toFixed(3)} px` : "board found") : esc(im.failure ?? "not used")}</li>`)
        .join("")}</ul></div>`;
    const spec = (): Chessboard | null => {
      const v = { cols: Number(host.querySelector<HTMLInputElement>("#wz-board-cols")!.value), rows: Number(host.querySelector<HTMLInputElement>("#wz-board-rows")!.value), square_m: Number(host.querySelector<HTMLInputElement>("#wz-board-square")!.value) };
      if (!Number.isInteger(v.cols) || !Number.isInteger(v.rows) || v.cols < 2 || v.rows < 2 || !(v.square_m > 0)) {
        this.setError("The board needs at least 2 x 2 inner corners and a positive square size in metres.");
        return null;
      }
      return v;
    };
    host.querySelector<HTMLInputElement>("#wz-board-files")!.addEventListener("change", async (e) => {
      const files = [...((e.target as HTMLInputElement).files ?? [])];
      const b = spec();
      if (!b || files.length === 0) return;
      const problems: string[] = [];
      const images: { name: string; data: string }[] = [];
      for (const f of files) {
        const problem = boardImageProblem(f.name, f.size);
        if (problem) problems.push(problem);
        else images.push({ name: f.name, data: await fileBase64(f) });
      }
      await this.uploadBoards(cam.id, b, images, problems);
    });
    host.querySelector("#wz-board-demo")?.addEventListener("click", async () => {
      this.showBoardStatus("rendering the demo set…");
      const r = await this.call<{ board: Chessboard; images: { name: string; data: string }[] }>("GET", `/chessboard/${encodeURIComponent(cam.id)}/demo`);
      if (r.ok) await this.uploadBoards(cam.id, r.data.board, r.data.images, []);
    });
    host.querySelector("#wz-board-calibrate")!.addEventListener("click", async () => {
      this.showBoardStatus("calibrating…");
      const r = await this.call("POST", `/chessboard/${encodeURIComponent(cam.id)}/calibrate`);
      this.boardStatus = r.ok ? "calibrated" : "";
      await this.refresh(false);
      if (!r.ok) this.setError(r.error);
    });
    host.querySelector("#wz-board-clear")!.addEventListener("click", async () => {
      if ((await this.call("DELETE", `/chessboard/${encodeURIComponent(cam.id)}`)).ok) void this.refresh(false);
    });
  }

  private showBoardStatus(text: string): void {
    this.boardStatus = text;
    const el = this.root.querySelector<HTMLElement>("#wz-board-status");
    if (el) el.textContent = text;
  }

  // Uploads one image per request (the server keeps the board's corners);
  // every refusal is listed with its file's name.
  private async uploadBoards(cam: string, board: Chessboard, images: { name: string; data: string }[], problems: string[]): Promise<void> {
    for (const [i, im] of images.entries()) {
      this.showBoardStatus(`uploading ${i + 1} / ${images.length}: ${im.name}`);
      const r = await this.api.request<BoardSet>("POST", `/calibration/chessboard/${encodeURIComponent(cam)}/images`, { name: im.name, board, data: im.data });
      if (!r.ok) problems.push(r.error);
      else if (r.data.images.some((x) => x.name === im.name && !x.found))
        problems.push(`${im.name}: the ${board.cols} x ${board.rows} board was not found (is the whole board in view, and the corner count right?)`);
    }
    this.boardStatus = `${images.length} uploaded`;
    await this.refresh(false);
    this.setError(problems.join("\n"));
  }

  private renderBaselines(page: HTMLElement): void {
    const s = this.state!;
    const options = (sel: string) => ["", ...s.cameras].map((c) => `<option value="${esc(c)}" ${c === sel ? "selected" : ""}>${esc(c) || "–"}</option>`).join("");
    const rows = [...s.baselines, ...Array.from({ length: Math.max(1, 3 - s.baselines.length) }, () => ({ a: "", b: "", distance_m: NaN }))];
    page.innerHTML = `<h3>Measured baselines</h3>
      <p class="wz-note">Distances between camera centres, measured on site (metres). At least one; more make the scale better.</p>
      <table><tbody>${rows
        .map((b, i) => `<tr data-row="${i}"><td><select class="wz-a">${options(b.a)}</select></td><td>to</td><td><select class="wz-b">${options(b.b)}</select></td>
          <td><input class="wz-d" size="8" value="${Number.isFinite(b.distance_m) ? b.distance_m : ""}"/> m</td></tr>`)
        .join("")}</tbody></table>
      <div class="wz-row"><button type="button" id="wz-baselines-next">Save baselines</button></div>`;
    page.querySelector("#wz-baselines-next")!.addEventListener("click", async () => {
      const form = [...page.querySelectorAll<HTMLElement>("tr[data-row]")].map((tr) => ({
        a: tr.querySelector<HTMLSelectElement>(".wz-a")!.value,
        b: tr.querySelector<HTMLSelectElement>(".wz-b")!.value,
        distance: tr.querySelector<HTMLInputElement>(".wz-d")!.value,
      }));
      const parsed = parseBaselineRows(form, s.cameras);
      if (!parsed.ok) {
        this.setError(parsed.error);
        return;
      }
      const r = await this.call("PUT", "/baselines", { baselines: parsed.baselines });
      if (r.ok) this.go("flight");
    });
  }

  private renderFlight(page: HTMLElement): void {
    const f = this.state!.flight;
    const running = f.status === "running";
    page.innerHTML = `<h3>Lamp flight</h3>
      <p class="wz-note">Fly the lamp through every camera's view. Shaded cells have spots; dark cells are outside the lens's field of view.</p>
      <div class="wz-row"><button type="button" id="wz-flight-start" ${running ? "disabled" : ""}>${f.status === "idle" ? "Start lamp flight" : "Fly again"}</button>
        <button type="button" id="wz-flight-stop" ${running ? "" : "disabled"}>Stop</button>
        <progress id="wz-progress" max="1" value="${f.progress}"></progress><span id="wz-flight-status">${esc(f.status)}, ${f.spots} spots</span></div>
      <div class="wz-note" id="wz-live">${esc(this.progressText)}</div>
      <ul class="wz-guidance" id="wz-guidance">${(f.coverage?.guidance ?? []).map((g) => `<li>${esc(g)}</li>`).join("")}</ul>
      <div class="wz-cams" id="wz-coverage"></div>
      <h3>Live view</h3><div class="wz-cams" id="wz-flight-views"></div>
      <div class="wz-row"><button type="button" id="wz-flight-next" ${f.spots > 0 && !running ? "" : "disabled"}>Next: solve</button></div>`;
    const host = page.querySelector<HTMLElement>("#wz-coverage")!;
    for (const cov of f.coverage?.cameras ?? []) {
      const live = f.cameras.find((c) => c.id === cov.id);
      host.appendChild(this.coverageTile(cov, live));
    }
    void this.showFlightViews(page.querySelector<HTMLElement>("#wz-flight-views")!, f.cameras);
    page.querySelector("#wz-flight-start")!.addEventListener("click", async () => {
      if ((await this.call("POST", "/flight")).ok) void this.refresh(false);
    });
    page.querySelector("#wz-flight-stop")!.addEventListener("click", async () => {
      if ((await this.call("DELETE", "/flight")).ok) void this.refresh(false);
    });
    page.querySelector("#wz-flight-next")!.addEventListener("click", () => this.go("solve"));
  }

  // Step 1: each camera's newest live image (GET /cameras/{id}/image).
  private async showCameraViews(host: HTMLElement, cameras: SiteCamera[]): Promise<void> {
    for (const cam of cameras) {
      const r = await this.api.image(cam.id);
      let bitmap: ImageBitmap | null = null;
      if (r.status === 200 && r.blob) bitmap = await createImageBitmap(r.blob).catch(() => null);
      if (!host.isConnected) return;
      host.appendChild(liveTile(cam.id, bitmap, null, cam.width, bitmap ? `${cam.id}: live` : `${cam.id}: no live image`));
    }
  }

  // Step 3: each camera's newest flight frame with the lamp's last spot.
  private async showFlightViews(host: HTMLElement, cameras: CameraFlight[]): Promise<void> {
    const r = await this.api.get<{ cameras: { id: string; frame: number; source_width: number; data: string }[] }>("/calibration/flight/images");
    if (!r.ok) return;
    for (const im of r.data.cameras) {
      const key = `${im.id}:${im.frame}`;
      let bitmap = this.frameCache.get(im.id);
      if (bitmap?.key !== key) {
        const blob = new Blob([Uint8Array.from(atob(im.data), (c) => c.charCodeAt(0))], { type: "image/jpeg" });
        const b = await createImageBitmap(blob).catch(() => null);
        if (!b) continue;
        bitmap = { key, bitmap: b };
        this.frameCache.set(im.id, bitmap);
      }
      if (!host.isConnected) return;
      const spot = cameras.find((c) => c.id === im.id)?.last_spot ?? null;
      host.appendChild(liveTile(im.id, bitmap.bitmap, spot, im.source_width, `${im.id}: frame ${im.frame}${spot ? `, lamp at ${spot.x.toFixed(0)}, ${spot.y.toFixed(0)} (frame ${spot.frame})` : ", no lamp yet"}`));
    }
  }

  private coverageTile(cov: CameraCoverage, live: CameraFlight | undefined): HTMLElement {
    const label = `${cov.id}: ${live?.spots ?? cov.spots} spots in ${live?.frames ?? 0} frames, ${(cov.fraction * 100).toFixed(0)} % of the view`;
    return canvasTile(160, label, (g, size) => {
      const cell = size / cov.grid;
      coverageCells(cov).forEach((v, i) => {
        const x = (i % cov.grid) * cell;
        const y = Math.floor(i / cov.grid) * cell;
        g.fillStyle = v === "out" ? "#000" : v === 0 ? "#1b2633" : `rgba(155, 227, 123, ${0.25 + 0.75 * v})`;
        g.fillRect(x + 0.5, y + 0.5, cell - 1, cell - 1);
      });
      if (live?.last_spot) {
        const w = this.state!.site_cameras.find((c) => c.id === cov.id);
        const sx = size / (w?.width ?? 1024);
        const sy = size / (w?.height ?? 1024);
        g.strokeStyle = "#ff7a9c";
        g.lineWidth = 2;
        g.beginPath();
        g.arc(live.last_spot.x * sx, live.last_spot.y * sy, 5, 0, 2 * Math.PI);
        g.stroke();
      }
    });
  }

  private renderSolve(page: HTMLElement): void {
    const s = this.state!;
    const running = s.solve.status === "running";
    page.innerHTML = `<h3>Self-calibration</h3>
      <p class="wz-note">${s.flight.spots} spots, ${s.baselines.length} measured baselines.</p>
      <div class="wz-row"><button type="button" id="wz-solve" ${running ? "disabled" : ""}>Solve</button>
        <progress id="wz-progress" max="1" value="${s.solve.progress}"></progress><span id="wz-solve-status">${esc(s.solve.status)} ${esc(s.solve.stage)}</span></div>
      <div class="wz-note" id="wz-live">${esc(this.progressText)}</div>
      <div class="wz-row"><button type="button" id="wz-solve-next" ${s.solve.status === "done" ? "" : "disabled"}>Next: review</button></div>`;
    page.querySelector("#wz-solve")!.addEventListener("click", async () => {
      if ((await this.call("POST", "/solve")).ok) void this.refresh(false);
    });
    page.querySelector("#wz-solve-next")!.addEventListener("click", () => this.go("review"));
  }

  private renderReview(page: HTMLElement): void {
    const rv = this.review;
    if (!rv) {
      page.innerHTML = `<p>No solved calibration yet.</p>`;
      return;
    }
    const fmt = (v: number | null, d = 3) => (v === null ? "–" : v.toFixed(d));
    page.innerHTML = `<h3>Review</h3>
      <table id="wz-review-cams"><thead><tr><th>camera</th><th>status</th><th>RMS px</th><th>inliers</th><th>outliers</th><th>coverage</th><th>position m</th></tr></thead><tbody>${rv.cameras
        .map((c) => `<tr><td>${esc(c.id)}</td><td>${esc(c.status)}</td><td>${fmt(c.reprojection_rms_px, 4)}</td><td>${c.inliers}</td><td>${c.outliers}</td>
          <td>${(c.coverage * 100).toFixed(0)} %</td><td>${c.position ? c.position.map((v) => v.toFixed(3)).join(", ") : "–"}</td></tr>`)
        .join("")}</tbody></table>
      <table id="wz-review-baselines"><thead><tr><th>baseline</th><th>measured m</th><th>calibrated m</th><th>error m</th></tr></thead><tbody>${rv.baselines
        .map((b) => `<tr><td>${esc(b.a)}–${esc(b.b)}</td><td>${b.measured_m.toFixed(3)}</td><td>${fmt(b.calibrated_m)}</td><td>${fmt(b.error_m, 4)}</td></tr>`)
        .join("")}</tbody></table>
      <div class="wz-cams"><div id="wz-histogram"></div><div class="wz-cam"><div id="wz-cloud" class="wz-cloud"></div><span class="wz-note" id="wz-cloud-note"></span></div></div>
      <div class="wz-cams" id="wz-residuals"></div>
      <div class="wz-row"><label>coverage of the solved layout at <select id="wz-plan-alt">${[5, 20, 50, 100]
        .map((a) => `<option value="${a}" ${a === 50 ? "selected" : ""}>${a} m</option>`)
        .join("")}</select></label></div>
      <div id="wz-plan-map" class="wz-plan-map"></div>
      <div class="wz-row"><button type="button" id="wz-accept">Accept</button><button type="button" id="wz-redo">Redo the flight</button></div>`;
    this.plot?.destroy();
    this.plot = new uPlot(
      {
        title: "reprojection residuals",
        width: 380,
        height: 240,
        scales: { x: { time: false } },
        axes: [{ stroke: "#8aa0b6", label: "px" }, { stroke: "#8aa0b6", label: "spots" }],
        series: [{}, ...rv.cameras.map((c, i) => ({ label: c.id, stroke: PALETTE[i % PALETTE.length], width: 1.5 }))],
      },
      histogramSeries(rv) as uPlot.AlignedData,
      page.querySelector<HTMLElement>("#wz-histogram")!,
    );
    void this.showCloud(page.querySelector<HTMLElement>("#wz-cloud")!, rv);
    const res = page.querySelector<HTMLElement>("#wz-residuals")!;
    for (const c of rv.cameras) res.appendChild(this.residualTile(c));
    // The console's coverage map (views/coverage_map.ts) of the cameras as solved.
    this.coverageMap = new CoverageMap(this.api, page.querySelector<HTMLElement>("#wz-plan-map")!, { name: "solved", title: "solved layout" });
    this.coverageMap.setLayout(cloneRig(rv.rig));
    page.querySelector("#wz-plan-alt")!.addEventListener("change", (e) => this.coverageMap?.setAltitude(Number((e.target as HTMLSelectElement).value)));
    page.querySelector("#wz-accept")!.addEventListener("click", () => this.go("save"));
    page.querySelector("#wz-redo")!.addEventListener("click", () => this.go("flight"));
  }

  // The cameras and the triangulated lamp points in the console's 3D view
  // (views/scene3d.ts, loaded on demand); without WebGL a plan view.
  private async showCloud(host: HTMLElement, rv: Review): Promise<void> {
    const note = this.root.querySelector<HTMLElement>("#wz-cloud-note");
    let mod: typeof import("./scene3d") | null = null;
    try {
      mod = await import("./scene3d");
    } catch {
      mod = null;
    }
    if (!host.isConnected) return; // the page changed meanwhile
    if (mod && mod.webglAvailable()) {
      this.scene3d?.dispose();
      this.scene3d = new mod.Scene3D(host);
      this.scene3d.update(reviewScene(rv, this.state?.site_cameras ?? []));
      host.dataset.view = "3d";
      if (note) note.textContent = `3D: cameras and ${rv.num_points} lamp points (drag to orbit, double-click to fit)`;
      return;
    }
    const canvas = document.createElement("canvas");
    canvas.width = 360;
    canvas.height = 260;
    host.appendChild(canvas);
    this.drawCloud(canvas, rv);
    host.dataset.view = "plan";
    if (note) note.textContent = `plan view (no WebGL): cameras and ${rv.num_points} lamp points`;
  }

  private drawCloud(canvas: HTMLCanvasElement, rv: Review): void {
    const g = canvas.getContext("2d");
    if (!g) return;
    const b = reviewBounds(rv);
    const scale = Math.min(canvas.width / (b.maxX - b.minX), canvas.height / (b.maxY - b.minY));
    const px = (x: number, y: number): [number, number] => [(x - b.minX) * scale, canvas.height - (y - b.minY) * scale];
    g.fillStyle = "#9be37b";
    for (const p of rv.points) {
      const [x, y] = px(p[0], p[1]);
      g.fillRect(x - 1, y - 1, 2, 2);
    }
    rv.cameras.forEach((c, i) => {
      if (!c.position) return;
      const [x, y] = px(c.position[0], c.position[1]);
      g.fillStyle = PALETTE[i % PALETTE.length];
      g.beginPath();
      g.arc(x, y, 5, 0, 2 * Math.PI);
      g.fill();
      g.fillText(c.id, x + 7, y - 7);
    });
  }

  // Residuals over the image: each spot's error vector, 200x.
  private residualTile(c: Review["cameras"][number]): HTMLElement {
    return canvasTile(180, `${c.id}: residuals x200`, (g, size) => {
      const s = size / Math.max(c.width, c.height);
      g.strokeStyle = "#1b2633";
      g.beginPath();
      g.arc(size / 2, size / 2, size / 2 - 1, 0, 2 * Math.PI);
      g.stroke();
      g.strokeStyle = "#ffb347";
      for (const [x, y, dx, dy] of c.residuals) {
        g.beginPath();
        g.moveTo(x * s, y * s);
        g.lineTo((x + 200 * dx) * s, (y + 200 * dy) * s);
        g.stroke();
      }
    });
  }

  private renderSave(page: HTMLElement): void {
    const s = this.state!;
    page.innerHTML = `<h3>Save the camera layout</h3>
      <div class="wz-row" title="The WGS84 position of the site frame's origin (x east, y north, z up there): C2 outputs and the tracks' latitude/longitude need it">
        site origin: latitude <input id="wz-site-lat" size="12" placeholder="51.1789"/> °,
        longitude <input id="wz-site-lon" size="12" placeholder="-1.8262"/> °,
        height above the WGS84 ellipsoid <input id="wz-site-alt" size="8" placeholder="100"/> m (empty: none)</div>
      <div class="wz-row"><button type="button" id="wz-save" ${this.review ? "" : "disabled"}>Save as the active layout</button>
        <span id="wz-saved">${s.saved_version !== null ? `saved as version ${s.saved_version}` : ""}</span></div>
      <h3>Layout versions</h3><table id="wz-layouts"><tbody></tbody></table><pre id="wz-layout-view" class="wz-note"></pre>`;
    const field = (id: string) => page.querySelector<HTMLInputElement>(`#${id}`)!;
    page.querySelector("#wz-save")!.addEventListener("click", async () => {
      const origin = siteOriginBody(field("wz-site-lat").value, field("wz-site-lon").value, field("wz-site-alt").value);
      if (origin !== null && "error" in origin) {
        this.setError(origin.error);
        return;
      }
      if ((await this.call("POST", "/save", origin ?? undefined)).ok) void this.refresh(false);
    });
    void this.loadSiteOrigin(page);
    void this.loadLayouts(page);
  }

  // The active layout's origin fills the fields (kept unless changed).
  private async loadSiteOrigin(page: HTMLElement): Promise<void> {
    const r = await this.api.get<{ site?: { lat_deg?: unknown; lon_deg?: unknown; alt_m?: unknown } }>("/rig");
    const site = r.ok ? r.data.site : undefined;
    if (!site || typeof site.lat_deg !== "number" || typeof site.lon_deg !== "number" || typeof site.alt_m !== "number") return;
    for (const [id, v] of [["wz-site-lat", site.lat_deg], ["wz-site-lon", site.lon_deg], ["wz-site-alt", site.alt_m]] as const) {
      const input = page.querySelector<HTMLInputElement>(`#${id}`);
      if (input && input.value === "") input.value = String(v);
    }
  }

  private async loadLayouts(page: HTMLElement): Promise<void> {
    const r = await this.api.get<{ version: number; active: boolean; changed_by: string; changed_at: number; cameras: number }[]>("/calibration/layouts");
    if (!r.ok) return;
    const body = page.querySelector<HTMLElement>("#wz-layouts tbody");
    if (!body) return;
    body.innerHTML = r.data
      .slice()
      .reverse()
      .map((v) => `<tr><td>version ${v.version}</td><td>${v.active ? "active" : ""}</td><td>${esc(v.changed_by)}</td>
        <td>${new Date(v.changed_at * 1000).toISOString().slice(0, 19)}</td><td>${v.cameras} cameras</td>
        <td><button type="button" data-view="${v.version}">View</button> <button type="button" data-restore="${v.version}" ${v.active ? "disabled" : ""}>Restore</button></td></tr>`)
      .join("");
    body.addEventListener("click", async (e) => {
      const t = e.target as HTMLElement;
      if (t.dataset.view) {
        const v = await this.call<{ rig: unknown }>("GET", `/layouts/${t.dataset.view}`);
        if (v.ok) page.querySelector("#wz-layout-view")!.textContent = JSON.stringify(v.data.rig, null, 1).slice(0, 4000);
      }
      if (t.dataset.restore && (await this.call("POST", `/layouts/${t.dataset.restore}/restore`)).ok) void this.refresh(false);
    });
  }
}
