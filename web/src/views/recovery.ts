// The recovery panel (docs/console.md "Recovery"): pick a track in the track
// list, Arm, Start, Abort; the phase, the distance to the pad and the last
// command, live from the `recovery` stream messages. Buttons follow
// recoveryControls (disabled for a viewer token; the server enforces roles).
import type { ApiClient } from "../api";
import { fmtMetres, parseRecovery, recoveryControls, type RecoveryStatus } from "../recovery_model";
import { esc } from "./health_view";

export class RecoveryView {
  private status: RecoveryStatus | null = null;
  private picked: number | null = null;
  private pickedLive = false;
  private busy = false;
  private error = "";
  private el: HTMLElement;
  private buttons: Record<"arm" | "start" | "abort", HTMLButtonElement>;
  private body: HTMLElement;

  constructor(host: HTMLElement, private api: ApiClient) {
    this.el = document.createElement("div");
    this.el.className = "panel";
    this.el.id = "recovery-panel";
    this.el.innerHTML =
      `<h2>Recovery <span id="recovery-phase" class="badge" data-phase="idle">idle</span></h2>` +
      `<div class="form-row">` +
      `<button type="button" id="recovery-arm">Arm</button>` +
      `<button type="button" id="recovery-start">Start</button>` +
      `<button type="button" id="recovery-abort" class="danger">Abort</button></div>` +
      `<div id="recovery-body" class="small"></div>`;
    host.prepend(this.el);
    const q = (id: string) => this.el.querySelector<HTMLButtonElement>(`#${id}`)!;
    this.buttons = { arm: q("recovery-arm"), start: q("recovery-start"), abort: q("recovery-abort") };
    this.body = this.el.querySelector<HTMLElement>("#recovery-body")!;
    this.buttons.arm.addEventListener("click", () => void this.command("arm"));
    this.buttons.start.addEventListener("click", () => void this.command("start"));
    this.buttons.abort.addEventListener("click", () => void this.command("abort"));
    this.render();
  }

  async load(): Promise<void> {
    const r = await this.api.get("/recovery");
    if (r.ok) this.set(r.data);
    else this.error = `recovery: ${r.error}`;
    this.render();
  }

  // A `recovery` stream message (the caller's permission is GET's, kept).
  onMessage(status: RecoveryStatus): void {
    this.status = { ...status, mayCommand: this.status?.mayCommand ?? false };
    this.render();
  }

  // The track picked in the track list (null: none) and whether it is live.
  setPicked(id: number | null, live: boolean): void {
    if (id === this.picked && live === this.pickedLive) return;
    this.picked = id;
    this.pickedLive = live;
    this.render();
  }

  private set(data: unknown): void {
    try {
      this.status = parseRecovery(data);
      this.error = "";
    } catch (e) {
      this.error = e instanceof Error ? e.message : String(e);
    }
  }

  private async command(which: "arm" | "start" | "abort"): Promise<void> {
    if (this.busy) return;
    this.busy = true;
    this.render();
    const r = await this.api.post(`/recovery/${which}`, which === "arm" ? { track_id: this.picked } : undefined);
    this.busy = false;
    if (r.ok) {
      const may = this.status?.mayCommand ?? false;
      this.set(r.data);
      if (this.status) this.status.mayCommand = may;
    } else {
      this.error = `${which}: ${r.error}`;
    }
    this.render();
  }

  private render(): void {
    const s = this.status;
    const c = recoveryControls(s, this.picked, this.pickedLive);
    this.buttons.arm.disabled = this.busy || !c.arm;
    this.buttons.start.disabled = this.busy || !c.start;
    this.buttons.abort.disabled = this.busy || !c.abort;
    this.buttons.arm.textContent = this.picked !== null && c.arm ? `Arm T${this.picked}` : "Arm";
    const phase = this.el.querySelector<HTMLElement>("#recovery-phase")!;
    phase.textContent = s ? s.phase : "?";
    phase.dataset.phase = s ? s.phase : "unknown";
    const rows: [string, string][] = [];
    if (s) {
      rows.push(["track", s.armed ? `T${s.trackId}${s.trackUsable ? "" : " (not usable)"}` : "not armed"]);
      rows.push(["to pad", `${fmtMetres(s.distanceHorizontal)} horizontal, ${fmtMetres(s.distanceVertical)} above`]);
      const v = s.command.velocity;
      rows.push(["command", `v ${v.map((x) => x.toFixed(2)).join(", ")} m/s · yaw ${s.command.yawRate.toFixed(2)} rad/s${s.command.landSent ? " · LAND sent" : ""}`]);
      rows.push(["reason", s.reason || "–"]);
      rows.push(["vehicle", `${s.vehicle || "–"}${s.heartbeatAge !== null ? ` · heard ${s.heartbeatAge.toFixed(1)} s ago` : ""}`]);
    }
    this.body.innerHTML =
      rows.map(([k, v]) => `<div class="kv" data-key="${esc(k)}"><span class="muted">${esc(k)}</span> <span class="v">${esc(v)}</span></div>`).join("") +
      `<div id="recovery-hint" class="muted">${esc(c.hint)}</div>` +
      (this.error ? `<div id="recovery-error" class="error">${esc(this.error)}</div>` : "");
  }
}
