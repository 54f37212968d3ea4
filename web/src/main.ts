// The operator console: login, the live stream and REST calls, and the views.
import "./style.css";
import { formatGeodetic, parseSiteOrigin, siteToGeodetic, type GeodeticPoint } from "./geodesy";
import { ApiClient, loadToken, saveToken, streamUrl } from "./api";
import { parseCoverage, type CoverageSlice } from "./coverage";
import { covarianceEllipsoid, parseRig, type RigCamera } from "./geometry";
import { buildRecording, historyPath, parseRangeInput, recordingAt, type Recording } from "./history";
import { parseAlert, parseAlertList, type Envelope, parseHealth, parseTrackList, type Alert, type Health, type Track, type TracksFrame, type Vec3 } from "./model";
import { Stream, type StreamState } from "./stream";
import { TrailBuffer } from "./trails";
import { parseZones, type Zone } from "./zones";
import { CameraPanels } from "./views/camera_panels";
import { CLASS_STYLE, ClassFilter, classLabel, TARGET_CLASSES } from "./track_class";
import { trackColor } from "./views/colors";
import { HealthView } from "./views/health_view";
import { PlanView } from "./views/plan_view";
import { Planner } from "./views/planner";
import { RecoveryView } from "./views/recovery";
import { groupAlerts } from "./incidents";
import { alertGroupsHtml, IncidentsView } from "./views/incidents";
import { Wizard } from "./views/wizard";
import type { SceneData, SceneView } from "./views/scene_data";

const $ = <T extends HTMLElement = HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`console markup is missing #${id}`);
  return el as T;
};

const VIEW_KEY = "skywatch.view";

function loadPref(key: string): string {
  try {
    return localStorage.getItem(key) ?? "";
  } catch {
    return "";
  }
}

function savePref(key: string, value: string): void {
  try {
    localStorage.setItem(key, value);
  } catch {
    // storage disabled: not remembered
  }
}

class Console {
  private token = loadToken();
  private api = new ApiClient(() => this.token);
  private stream: Stream;
  private cameras: RigCamera[] = [];
  private rigDoc: unknown = null; // the active rig as GET /rig answered it
  private coverage: CoverageSlice | null = null; // the plan view's coverage layer
  private coverageRequest = 0; // only the newest answer is drawn
  private zones: Zone[] = [];
  private live: TracksFrame | null = null;
  private liveAt = 0;
  private trails = new TrailBuffer();
  private alerts = new Map<number, Alert>();
  private ackErrors = new Map<number, string>();
  private acking = new Set<number>();
  private health: Health | null = null;
  private selected: number | null = null;
  // The site frame's WGS84 origin (the rig's `site`, else the server's from
  // GET /site: the demo's c2.site), null when there is none: the selected
  // track's latitude/longitude (docs/c2.md).
  private siteOrigin: GeodeticPoint | null = null;
  private mode: "live" | "playback" = "live";
  private recording: Recording | null = null;
  private cursor = 0;
  private playing = false;
  private lastTick = 0;
  private viewKind: "3d" | "plan" = "plan";
  private view: SceneView | null = null;
  private has3d = false;
  private dirty = true;
  private started = false;
  private streamWasLive = false;
  private cameraPanels = new CameraPanels($("camera-panels"), (camera) => this.api.image(camera));
  private wizard = new Wizard(this.api);
  private planner = new Planner(this.api);
  private recoveryView = new RecoveryView($("right"), this.api);
  private incidentsView = new IncidentsView(
    this.api,
    () => this.token,
    () => ({ cameras: this.cameras, zones: this.zones }),
    () => this.renderAlerts(),
  );
  private healthView = new HealthView($("health-table"), $("health-warnings"), $("chart-fps"), $("chart-stages"));

  constructor() {
    this.stream = new Stream(
      () => streamUrl(location, this.token),
      (env) => this.onEnvelope(env),
      (s) => this.onStreamState(s),
    );
  }

  async init(): Promise<void> {
    this.bindUi();
    // The plan view is a 2D canvas (cheap everywhere); the 3D view needs WebGL
    // and is slow where WebGL is software-rendered, so it is opt-in and
    // remembered.
    this.setView("plan");
    window.addEventListener("resize", () => {
      this.view?.resize();
      this.dirty = true;
    });
    const loop = (now: number) => {
      this.tick(now);
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
    void this.refreshPublicHealth();
    if (this.token) await this.login(this.token);
    else this.showLogin("");
    await this.detect3d();
    if (this.has3d && loadPref(VIEW_KEY) === "3d") this.setView("3d");
    else this.setView(this.viewKind);
  }

  // ---- login -----------------------------------------------------------------

  private showLogin(error: string): void {
    $("login").hidden = false;
    $("login-error").textContent = error;
    const input = $<HTMLInputElement>("token-input");
    input.value = "";
    input.focus();
  }

  private async login(token: string): Promise<void> {
    this.token = token;
    const probe = await this.api.get("/tracks");
    if (!probe.ok) {
      if (probe.status === 401 || probe.status === 403) {
        saveToken("");
        this.token = "";
        this.showLogin(probe.status === 401 ? "Token rejected by the server." : probe.error);
      } else {
        this.showLogin(`Cannot reach the server: ${probe.error}`);
      }
      return;
    }
    saveToken(token);
    $("login").hidden = true;
    const list = parseTrackList(probe.data);
    if (list.tracks.length > 0) this.onTracks({ t: list.tracks[0].t, frame: 0, seq: 0, tracks: list.tracks });
    this.started = true;
    this.stream.start();
    await Promise.all([this.loadRig(), this.loadAlerts(), this.loadZones(), this.recoveryView.load(), this.incidentsView.load()]);
  }

  private logout(): void {
    this.stream.stop();
    this.started = false;
    saveToken("");
    this.token = "";
    this.showLogin("");
  }

  // ---- REST ------------------------------------------------------------------

  private async refreshPublicHealth(): Promise<void> {
    if (this.started) return;
    const r = await this.api.get("/health");
    if (r.ok) {
      try {
        this.onHealth(parseHealth(r.data));
      } catch {
        // shown as unknown
      }
    }
  }

  // GET /site's origin (null when the server has none or cannot say).
  private async serverSiteOrigin(): Promise<GeodeticPoint | null> {
    const r = await this.api.get("/site");
    return r.ok ? parseSiteOrigin({ site: (r.data as { origin?: unknown } | null)?.origin }) : null;
  }

  private async loadRig(): Promise<void> {
    // Ask for the versions first: GET /rig answers 404 while no layout is
    // stored, and the browser would log that as an error.
    const versions = await this.api.get<unknown[]>("/rig/versions");
    if (versions.ok && Array.isArray(versions.data) && versions.data.length === 0) {
      this.message("No camera layout stored yet (PUT /api/v1/rig).");
      this.cameraPanels.setCameras([]);
      return;
    }
    const r = await this.api.get("/rig");
    if (!r.ok) {
      this.message(`rig: ${r.error}`);
      this.cameraPanels.setCameras([]);
      return;
    }
    const rig = parseRig(r.data);
    this.siteOrigin = parseSiteOrigin(r.data) ?? (await this.serverSiteOrigin());
    this.cameras = rig.cameras;
    this.rigDoc = r.data;
    this.planner.setActive(r.data);
    void this.loadCoverage();
    if (rig.warnings.length) this.message(rig.warnings.join("; "));
    this.cameraPanels.setCameras(rig.cameras);
    // zones carried in the rig document, if any (docs/console.md)
    const rigZones = parseZones(r.data);
    if (rigZones.length > 0 && this.zones.length === 0) this.zones = rigZones;
    this.dirty = true;
  }

  // The selected track's WGS84 position under the track list.
  private renderSelectedGeo(tracks: Track[]): void {
    const host = $("track-geo");
    const track = tracks.find((tr) => tr.id === this.selected);
    const text = track && this.siteOrigin ? `T${track.id}: ${formatGeodetic(siteToGeodetic(this.siteOrigin, track.position))}` : "";
    if (host.textContent !== text) host.textContent = text;
    host.hidden = text === "";
  }

  private async loadZones(): Promise<void> {
    const r = await this.api.get("/zones");
    if (r.ok) {
      const zones = parseZones(r.data);
      if (zones.length > 0) this.zones = zones;
      this.dirty = true;
    }
    // 404: the server has no zones route (yet); zones from the rig are kept.
  }

  private async loadAlerts(): Promise<void> {
    const r = await this.api.get("/alerts");
    if (!r.ok) {
      this.message(`alerts: ${r.error}`);
      return;
    }
    try {
      for (const a of parseAlertList(r.data)) this.alerts.set(a.id, a);
    } catch (e) {
      this.message(`alerts: ${e instanceof Error ? e.message : e}`);
    }
    this.renderAlerts();
  }

  private async acknowledge(id: number): Promise<void> {
    if (this.acking.has(id)) return;
    this.acking.add(id);
    this.ackErrors.delete(id);
    this.renderAlerts();
    const r = await this.api.post(`/alerts/${id}/ack`);
    this.acking.delete(id);
    if (r.ok) {
      try {
        const a = parseAlert(r.data);
        this.alerts.set(a.id, a);
      } catch {
        await this.loadAlerts();
      }
    } else if (r.status === 409) {
      await this.loadAlerts(); // someone else was quicker
    } else if (r.status === 403) {
      this.ackErrors.set(id, "this token may not acknowledge (operator role needed)");
    } else {
      this.ackErrors.set(id, r.error);
    }
    this.renderAlerts();
  }

  private async loadHistory(ev: Event): Promise<void> {
    ev.preventDefault();
    const status = $("hist-status");
    const now = this.live?.t ?? this.health?.t ?? Date.now() / 1000;
    let path: string;
    try {
      const q = parseRangeInput($<HTMLInputElement>("hist-from").value, $<HTMLInputElement>("hist-to").value, $<HTMLInputElement>("hist-id").value, now);
      path = historyPath(q);
      status.textContent = `loading ${q.from.toFixed(1)} … ${q.to.toFixed(1)} s`;
    } catch (e) {
      status.textContent = e instanceof Error ? e.message : String(e);
      return;
    }
    const r = await this.api.get(path);
    if (!r.ok) {
      status.textContent = `history: ${r.error}`;
      return;
    }
    let rec: Recording;
    try {
      const { tracks, skipped } = parseTrackList(r.data);
      rec = buildRecording(tracks);
      status.textContent =
        `${rec.count} points of ${rec.byTrack.size} tracks, t ${rec.from.toFixed(1)} … ${rec.to.toFixed(1)} s` + (skipped ? ` (${skipped} rows skipped)` : "");
    } catch (e) {
      status.textContent = `history: ${e instanceof Error ? e.message : e}`;
      return;
    }
    if (rec.count === 0) {
      status.textContent = "No stored track points in that range.";
      return;
    }
    this.recording = rec;
    this.cursor = rec.from;
    this.mode = "playback";
    this.playing = true;
    this.updatePlaybackUi();
    this.dirty = true;
  }

  // ---- stream ----------------------------------------------------------------

  private onEnvelope(env: Envelope): void {
    switch (env.type) {
      case "tracks":
        this.onTracks(env.data);
        break;
      case "alert":
        this.alerts.set(env.data.id, env.data);
        this.renderAlerts();
        this.dirty = true;
        break;
      case "health":
        this.onHealth(env.data);
        break;
      case "calibration": {
        const el = $("calibration");
        el.hidden = false;
        el.textContent = `calibration ${env.data.stage} ${(env.data.progress * 100).toFixed(0)}% ${env.data.message}`;
        this.wizard.onProgress(env.data);
        break;
      }
      case "candidates":
        this.cameraPanels.setCandidates(env.data.cameras);
        break;
      case "zones":
        this.zones = env.data; // every stored zone: an empty list means none
        this.dirty = true;
        break;
      case "recovery":
        this.recoveryView.onMessage(env.data);
        break;
      case "incident":
        this.incidentsView.onMessage(env.data);
        break;
      case "unknown":
        break; // newer server: ignore what we do not know
      case "invalid":
        this.message(`stream: ignored a malformed message (${env.error})`);
        break;
    }
  }

  private onTracks(frame: TracksFrame): void {
    this.live = frame;
    this.liveAt = Date.now();
    this.trails.push(frame.t, frame.tracks);
    this.dirty = true;
  }

  private onHealth(h: Health): void {
    this.health = h;
    const el = $("engine-state");
    el.dataset.state = h.engine;
    el.textContent = `engine ${h.engine} · ${h.fps.toFixed(1)} fps`;
    this.healthView.update(h, Date.now() / 1000);
  }

  private onStreamState(s: StreamState): void {
    const el = $("conn-state");
    el.dataset.state = s.state;
    if (s.state === "live") {
      el.textContent = "live";
      // Incidents changed while the stream was down are not replayed: ask again.
      if (this.streamWasLive) void this.incidentsView.load();
      this.streamWasLive = true;
    } else if (s.state === "connecting") el.textContent = s.attempt ? `connecting (try ${s.attempt + 1})` : "connecting";
    else if (s.state === "waiting") {
      el.textContent = `reconnecting in ${Math.max(0, Math.ceil((s.retryAt - Date.now()) / 1000))} s`;
      el.title = s.reason;
      // If the token was revoked the upgrade keeps failing: check it over REST.
      if (s.attempt >= 3) void this.checkToken();
    } else el.textContent = "not connected";
  }

  private async checkToken(): Promise<void> {
    const r = await this.api.get("/tracks");
    if (!r.ok && r.status === 401) {
      this.stream.stop();
      this.started = false;
      saveToken("");
      this.token = "";
      this.showLogin("The token is no longer accepted.");
    }
  }

  // ---- views -----------------------------------------------------------------

  private async detect3d(): Promise<void> {
    try {
      const mod = await import("./views/scene3d");
      this.has3d = mod.webglAvailable();
      if (!this.has3d) $("view-note").textContent = "WebGL unavailable: plan view only";
    } catch {
      this.has3d = false;
    }
  }

  // The coverage layer at the chosen altitude: POST /plan of the active rig
  // (docs/console.md "Coverage layer").
  private async loadCoverage(): Promise<void> {
    const value = $<HTMLSelectElement>("coverage-alt").value;
    const request = ++this.coverageRequest;
    const note = $("coverage-note");
    if (value === "" || this.rigDoc === null) {
      this.coverage = null;
      note.textContent = "";
      this.dirty = true;
      return;
    }
    note.textContent = `coverage at ${value} m: computing`;
    const r = await this.api.post("/plan", { rig: this.rigDoc, options: { altitudes_m: [Number(value)], grid: 60 } });
    if (request !== this.coverageRequest) return;
    this.coverage = r.ok ? parseCoverage(r.data) : null;
    if (!r.ok) this.message(`coverage: ${r.error}`);
    const c = this.coverage;
    note.textContent = !c
      ? "coverage: unavailable"
      : `coverage at ${c.altitude} m: median bound ${c.median === null ? "-" : c.median.toPrecision(2)} m, blind ${(100 * c.blindFraction).toFixed(0)} %`;
    if (this.coverage && this.viewKind !== "plan") this.setView("plan");
    this.dirty = true;
  }

  private setView(kind: "3d" | "plan", remember = false): void {
    if (kind === "3d" && !this.has3d) kind = "plan";
    this.viewKind = kind;
    if (remember) savePref(VIEW_KEY, kind);
    $("view-3d").classList.toggle("on", kind === "3d");
    $("view-plan").classList.toggle("on", kind === "plan");
    ($("view-3d") as HTMLButtonElement).disabled = !this.has3d;
    this.view?.dispose();
    this.view = null;
    const host = $("view-host");
    if (kind === "plan") {
      this.view = new PlanView(host);
    } else {
      void import("./views/scene3d").then((mod) => {
        try {
          if (this.viewKind !== "3d") return;
          this.view = new mod.Scene3D(host);
          this.dirty = true;
        } catch (e) {
          this.has3d = false;
          $("view-note").textContent = `3D view failed (${e instanceof Error ? e.message : e}): plan view`;
          this.setView("plan");
        }
      });
    }
    this.dirty = true;
  }

  private currentTracks(): { tracks: Track[]; trails: Map<number, Vec3[]>; t: number | null } {
    if (this.mode === "playback" && this.recording) {
      const { tracks, trails } = recordingAt(this.recording, this.cursor);
      const out = new Map<number, Vec3[]>();
      for (const [id, list] of trails) out.set(id, list.map((p) => p.position));
      return { tracks, trails: out, t: this.cursor };
    }
    const tracks = this.live?.tracks ?? [];
    const trails = new Map<number, Vec3[]>();
    for (const id of this.trails.ids()) trails.set(id, this.trails.get(id).map((p) => p.p));
    return { tracks, trails, t: this.live?.t ?? null };
  }

  private tick(now: number): void {
    const dt = this.lastTick ? (now - this.lastTick) / 1000 : 0;
    this.lastTick = now;
    if (this.mode === "playback" && this.recording && this.playing) {
      const speed = Number($<HTMLSelectElement>("hist-speed").value) || 1;
      this.cursor = Math.min(this.recording.to, this.cursor + dt * speed);
      if (this.cursor >= this.recording.to) this.playing = false;
      this.updatePlaybackUi();
      this.dirty = true;
    }
    if (!this.dirty) return;
    this.dirty = false;
    const current = this.currentTracks();
    const { t } = current;
    const tracks = this.classFilter.apply(current.tracks);
    // No trail for a live track the filter hides (ended tracks keep theirs).
    const shown = new Set(tracks.map((tr) => tr.id));
    const hidden = new Set(current.tracks.filter((tr) => !shown.has(tr.id)).map((tr) => tr.id));
    const trails = hidden.size === 0 ? current.trails : new Map([...current.trails].filter(([id]) => !hidden.has(id)));
    tracks.sort((a, b) => a.id - b.id);
    const alerted = new Set<number>();
    for (const a of this.alerts.values()) if (!a.acknowledged) alerted.add(a.track_id);
    const data: SceneData = {
      cameras: this.cameras,
      zones: this.zones,
      tracks,
      trails,
      selected: this.selected,
      alertedTracks: alerted,
      coverage: this.coverage,
    };
    try {
      this.view?.update(data);
    } catch (e) {
      console.warn("skywatch console: view update failed:", e);
    }
    this.cameraPanels.setTracks(tracks, this.mode === "live");
    this.renderTrackList(tracks, alerted, current.tracks.length);
    this.renderSelectedGeo(tracks);
    this.recoveryView.setPicked(this.selected, this.mode === "live" && tracks.some((tr) => tr.id === this.selected));
    const stale = this.mode === "live" && this.live && Date.now() - this.liveAt > 3000;
    $("clock").textContent = t === null ? "t = –" : `t = ${t.toFixed(2)} s${stale ? " (no frames)" : ""}`;
  }

  // Rows are kept per track id and updated in place (the list changes 10+
  // times a second; replacing the rows would swallow clicks).
  private trackRows = new Map<number, { tr: HTMLTableRowElement; cells: HTMLTableCellElement[] }>();

  // Tracks of the classes ticked in the tracks panel's header are shown.
  private classFilter = new ClassFilter();

  private buildClassFilter(): void {
    const box = $("class-filter");
    for (const c of TARGET_CLASSES) {
      const label = document.createElement("label");
      label.className = "class-toggle";
      label.style.color = CLASS_STYLE[c].color;
      const input = document.createElement("input");
      input.type = "checkbox";
      input.checked = true;
      input.dataset.class = c;
      input.addEventListener("change", () => {
        this.classFilter.set(c, input.checked);
        this.dirty = true;
      });
      label.append(input, `${CLASS_STYLE[c].glyph} ${c}`);
      box.appendChild(label);
    }
  }

  private renderTrackList(tracks: Track[], alerted: Set<number>, total: number): void {
    const body = $("track-list").querySelector("tbody");
    if (!body) return;
    const seen = new Set<number>();
    let before: ChildNode | null = body.firstChild;
    for (const t of tracks) {
      seen.add(t.id);
      let row = this.trackRows.get(t.id);
      if (!row) {
        const tr = document.createElement("tr");
        tr.dataset.trackId = String(t.id);
        const cells = Array.from({ length: 8 }, () => tr.appendChild(document.createElement("td")));
        cells[0].innerHTML = `<span class="swatch" style="background:${trackColor(t.id)}"></span>T${t.id}`;
        row = { tr, cells };
        this.trackRows.set(t.id, row);
      }
      const e = covarianceEllipsoid(t.covariance, 1);
      const label = `${CLASS_STYLE[t.class].glyph} ${classLabel(t)}`;
      if (row.cells[1].textContent !== label) {
        row.cells[1].textContent = label;
        row.cells[1].style.color = CLASS_STYLE[t.class].color;
      }
      const text = [
        t.state,
        t.position[0].toFixed(1),
        t.position[1].toFixed(1),
        t.position[2].toFixed(1),
        Math.hypot(...t.velocity).toFixed(1),
        e ? e.radii[0].toFixed(2) : "–",
      ];
      text.forEach((v, i) => {
        if (row.cells[i + 2].textContent !== v) row.cells[i + 2].textContent = v;
      });
      row.tr.dataset.state = t.state;
      row.tr.dataset.class = t.class;
      row.tr.classList.toggle("selected", this.selected === t.id);
      row.tr.classList.toggle("alerted", alerted.has(t.id));
      if (row.tr !== before) body.insertBefore(row.tr, before);
      before = row.tr.nextSibling;
    }
    for (const [id, row] of this.trackRows) {
      if (seen.has(id)) continue;
      row.tr.remove();
      this.trackRows.delete(id);
    }
    $("track-empty").hidden = tracks.length > 0;
    $("track-count").textContent = tracks.length === total ? String(total) : `${tracks.length} of ${total}`;
  }

  private renderAlerts(): void {
    const list = [...this.alerts.values()].sort((a, b) => Number(a.acknowledged) - Number(b.acknowledged) || b.t - a.t || b.id - a.id);
    const open = list.filter((a) => !a.acknowledged).length;
    const count = $("alert-count");
    count.textContent = String(open);
    count.classList.toggle("hot", open > 0);
    const host = $("alert-list");
    if (list.length === 0) {
      host.innerHTML = `<div class="muted pad">No alerts.</div>`;
      this.alertsHtml = "";
      return;
    }
    // One card per incident with its alerts (docs/console.md "Incidents").
    const html = alertGroupsHtml(groupAlerts(list.slice(0, 200), this.incidentsView.list), {
      token: this.token,
      acking: this.acking,
      ackErrors: this.ackErrors,
    });
    // unchanged alerts (e.g. the same one again from a reconnect snapshot):
    // keep the elements, so a click in progress is not lost
    if (html !== this.alertsHtml) {
      host.innerHTML = html;
      this.alertsHtml = html;
    }
  }

  private alertsHtml = "";

  private updatePlaybackUi(): void {
    const playback = this.mode === "playback" && this.recording !== null;
    const slider = $<HTMLInputElement>("hist-slider");
    slider.disabled = !playback;
    ($("hist-play") as HTMLButtonElement).disabled = !playback;
    ($("hist-live") as HTMLButtonElement).disabled = !playback;
    $("hist-play").textContent = this.playing ? "Pause" : "Play";
    const mode = $("mode-state");
    mode.dataset.state = playback ? "playback" : "live";
    mode.textContent = playback ? "PLAYBACK" : "LIVE";
    if (playback && this.recording) {
      const span = Math.max(1e-9, this.recording.to - this.recording.from);
      slider.value = String(Math.round(((this.cursor - this.recording.from) / span) * 1000));
    }
  }

  private message(text: string): void {
    $("status-msg").textContent = text;
    $("status-msg").title = text;
  }

  private bindUi(): void {
    this.buildClassFilter();
    $("login-form").addEventListener("submit", (e) => {
      e.preventDefault();
      const token = $<HTMLInputElement>("token-input").value.trim();
      if (!token) {
        $("login-error").textContent = "Enter a token.";
        return;
      }
      $("login-error").textContent = "checking…";
      void this.login(token);
    });
    $("logout").addEventListener("click", () => this.logout());
    const calibrate = document.createElement("button");
    calibrate.type = "button";
    calibrate.id = "open-wizard";
    calibrate.textContent = "Calibrate";
    calibrate.title = "Guided calibration of the camera array (lamp flight)";
    calibrate.addEventListener("click", () => void this.wizard.open());
    $("logout").before(calibrate);
    const planner = document.createElement("button");
    planner.type = "button";
    planner.id = "open-planner";
    planner.textContent = "Planner";
    planner.title = "A proposed camera layout: its coverage, beside the active one (nothing saved unless you save it)";
    planner.addEventListener("click", () => this.planner.open());
    calibrate.before(planner);
    const incidents = document.createElement("button");
    incidents.type = "button";
    incidents.id = "open-incidents";
    incidents.textContent = "Incidents";
    incidents.title = "Incidents: the alerts of a track with the cameras' snapshots and clips, notes, export";
    incidents.addEventListener("click", () => void this.incidentsView.open());
    calibrate.before(incidents);
    $("view-3d").addEventListener("click", () => this.setView("3d", true));
    $("view-plan").addEventListener("click", () => this.setView("plan", true));
    $("view-fit").addEventListener("click", () => this.view?.fit());
    $("coverage-alt").addEventListener("change", () => void this.loadCoverage());
    $("alert-list").addEventListener("click", (e) => {
      const btn = (e.target as HTMLElement).closest<HTMLElement>("button[data-ack]");
      if (btn) void this.acknowledge(Number(btn.dataset.ack));
      const open = (e.target as HTMLElement).closest<HTMLElement>("button[data-incident-open]");
      if (open) void this.incidentsView.open(Number(open.dataset.incidentOpen));
    });
    $("track-list").addEventListener("click", (e) => {
      const row = (e.target as HTMLElement).closest<HTMLElement>("tr[data-track-id]");
      if (!row) return;
      const id = Number(row.dataset.trackId);
      this.selected = this.selected === id ? null : id;
      this.dirty = true;
    });
    $("history-form").addEventListener("submit", (e) => void this.loadHistory(e));
    $("hist-play").addEventListener("click", () => {
      if (!this.recording) return;
      if (!this.playing && this.cursor >= this.recording.to) this.cursor = this.recording.from;
      this.playing = !this.playing;
      this.updatePlaybackUi();
    });
    $("hist-slider").addEventListener("input", () => {
      if (!this.recording) return;
      const f = Number($<HTMLInputElement>("hist-slider").value) / 1000;
      this.cursor = this.recording.from + f * (this.recording.to - this.recording.from);
      this.playing = false;
      this.updatePlaybackUi();
      this.dirty = true;
    });
    $("hist-live").addEventListener("click", () => {
      this.mode = "live";
      this.recording = null;
      this.playing = false;
      this.updatePlaybackUi();
      $("hist-status").textContent = "";
      this.dirty = true;
    });
  }
}

window.addEventListener("unhandledrejection", (e) => {
  // Last resort: keep the page alive and say what happened, as a warning.
  e.preventDefault();
  console.warn("skywatch console: unhandled rejection:", e.reason);
});

const app = new Console();
void app.init();
