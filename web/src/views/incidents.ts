// The incidents view (docs/console.md "Incidents", docs/evidence.md): a
// full-page overlay with the incidents (thumbnail cards, open first) and the
// chosen one's evidence: per camera the snapshot, the crop and the WebM clip
// (<video>, media URLs with ?access_token=), the track's path on a plan view
// of the site, its class history and alerts, the operator's acknowledgement
// and notes (editable with an operator token), the tar export and the
// admin's delete. Kept live by `incident` stream messages. Also renders the
// alert list grouped per incident (alertGroupsHtml). State logic: src/incidents.ts.
import "./incidents.css";
import type { ApiClient } from "../api";
import { API_BASE } from "../api";
import type { RigCamera } from "../geometry";
import {
  classHistoryText,
  evidenceByCamera,
  exportFileName,
  IncidentList,
  parseIncidentDetails,
  parseIncidentList,
  pathPositionAt,
  trackIdsText,
  withAccessToken,
  type AlertGroup,
  type IncidentDetails,
  type IncidentMessage,
} from "../incidents";
import type { Track } from "../model";
import type { Zone } from "../zones";
import { esc } from "./health_view";
import { PlanView } from "./plan_view";

export interface IncidentsSite {
  cameras: RigCamera[];
  zones: Zone[];
}

type Filter = "all" | "open" | "acknowledged";

export class IncidentsView {
  readonly list = new IncidentList();
  private root: HTMLElement;
  private selected: number | null = null;
  private details: IncidentDetails | null = null;
  private galleryKey = ""; // the media shown: the gallery is rebuilt only when they change
  private draft: string | null = null; // notes edited and not yet saved
  private plan: PlanView | null = null;
  private filter: Filter = "all";
  private loading = 0; // only the newest details answer is shown
  private headHtml = ""; // what #inc-head shows

  // `token` for the media URLs, `site` for the plan, `changed` after the
  // list changed (the alert list's groups show the incidents).
  constructor(
    private api: ApiClient,
    private token: () => string,
    private site: () => IncidentsSite,
    private changed: () => void,
  ) {
    this.root = document.createElement("div");
    this.root.id = "incidents";
    this.root.hidden = true;
    this.root.innerHTML = `
      <div class="inc-bar"><h2>Incidents</h2>
        <select id="inc-filter"><option value="all">all</option><option value="open">open</option><option value="acknowledged">acknowledged</option></select>
        <span id="inc-status" class="muted"></span><span class="spacer"></span>
        <button type="button" id="inc-close">Close</button></div>
      <div class="inc-body"><div id="inc-list"></div><div id="inc-details"><div class="muted pad">Choose an incident.</div></div></div>`;
    document.body.appendChild(this.root);
    this.$("inc-close").addEventListener("click", () => this.close());
    this.$<HTMLSelectElement>("inc-filter").addEventListener("change", (e) => {
      this.filter = (e.target as HTMLSelectElement).value as Filter;
      this.renderList();
    });
    this.$("inc-list").addEventListener("click", (e) => {
      const card = (e.target as HTMLElement).closest<HTMLElement>("[data-incident-id]");
      if (card) void this.select(Number(card.dataset.incidentId));
    });
  }

  private $<T extends HTMLElement = HTMLElement>(id: string): T {
    const el = this.root.querySelector<T>(`#${id}`);
    if (!el) throw new Error(`incidents view is missing #${id}`);
    return el;
  }

  // GET /incidents (after login).
  async load(): Promise<void> {
    const r = await this.api.get("/incidents?limit=500");
    if (!r.ok) {
      this.status(`incidents: ${r.error}`);
      return;
    }
    this.list.replaceAll(parseIncidentList(r.data));
    this.renderList();
    this.changed();
  }

  onMessage(msg: IncidentMessage): void {
    if (!this.list.apply(msg)) return;
    this.renderList();
    this.changed();
    if (msg.id !== this.selected || this.root.hidden) return;
    if (msg.event === "deleted") {
      this.showNone("This incident was deleted.");
      return;
    }
    void this.loadDetails(msg.id); // new media, alerts, notes or acknowledgement
  }

  async open(id?: number): Promise<void> {
    this.root.hidden = false;
    this.renderList();
    const first = id ?? this.selected ?? this.list.sorted(this.filter)[0]?.id;
    if (first !== undefined) await this.select(first);
  }

  close(): void {
    this.root.hidden = true;
    this.disposePlan();
    this.details = null;
    this.galleryKey = "";
    this.$("inc-details").innerHTML = `<div class="muted pad">Choose an incident.</div>`;
  }

  private status(text: string): void {
    this.$("inc-status").textContent = text;
  }

  // Cards are kept per incident and updated in place (incidents change every
  // few seconds while alerts come in; replacing the list would swallow clicks).
  private cards = new Map<number, { el: HTMLElement; html: string }>();

  private renderList(): void {
    if (this.root.hidden) return;
    const token = this.token();
    const host = this.$("inc-list");
    const items = this.list.sorted(this.filter);
    const shown = new Set(items.map((i) => i.id));
    for (const [id, card] of this.cards) {
      if (shown.has(id)) continue;
      card.el.remove();
      this.cards.delete(id);
    }
    host.querySelector(".inc-empty")?.remove();
    let before: ChildNode | null = host.firstChild;
    for (const i of items) {
      let card = this.cards.get(i.id);
      if (!card) {
        const el = document.createElement("div");
        el.className = "inc-card";
        el.dataset.incidentId = String(i.id);
        card = { el, html: "" };
        this.cards.set(i.id, card);
      }
      const html = `${i.thumbnail ? `<img class="inc-thumb" alt="" src="${esc(withAccessToken(i.thumbnail, token))}">` : `<div class="inc-thumb none">no image yet</div>`}
          <div><b>#${i.id}</b> ${trackIdsText(i)} <span class="muted">t ${i.first_t.toFixed(1)}…${i.last_t.toFixed(1)} s</span><br>
          ${i.alert_count} alert${i.alert_count === 1 ? "" : "s"} · ${i.media_count} media ·
          ${i.acknowledged ? `<span class="ok">acknowledged</span>` : `<span class="hot">open</span>`}${i.exported ? " · exported" : ""}</div>`;
      if (html !== card.html) {
        card.el.innerHTML = html;
        card.html = html;
      }
      card.el.dataset.acknowledged = String(i.acknowledged);
      card.el.classList.toggle("selected", i.id === this.selected);
      if (card.el !== before) host.insertBefore(card.el, before);
      before = card.el.nextSibling;
    }
    if (items.length === 0) host.insertAdjacentHTML("beforeend", `<div class="muted pad inc-empty">No incidents.</div>`);
  }

  private async select(id: number): Promise<void> {
    if (id !== this.selected) {
      this.draft = null;
      this.galleryKey = "";
      this.disposePlan();
    }
    this.selected = id;
    this.renderList();
    await this.loadDetails(id);
  }

  private async loadDetails(id: number): Promise<void> {
    const request = ++this.loading;
    const r = await this.api.get(`/incidents/${id}`);
    if (request !== this.loading || id !== this.selected) return;
    if (!r.ok) {
      this.showNone(r.status === 404 ? "This incident no longer exists." : `incident ${id}: ${r.error}`);
      return;
    }
    try {
      this.details = parseIncidentDetails(r.data);
    } catch (e) {
      this.showNone(`incident ${id}: ${e instanceof Error ? e.message : e}`);
      return;
    }
    this.renderDetails();
  }

  private showNone(text: string): void {
    this.details = null;
    this.galleryKey = "";
    this.disposePlan();
    this.$("inc-details").innerHTML = `<div class="muted pad">${esc(text)}</div>`;
  }

  private renderDetails(): void {
    const d = this.details;
    if (!d) return;
    const host = this.$("inc-details");
    if (!host.querySelector("#inc-head")) {
      this.headHtml = "";
      host.innerHTML = `<div id="inc-head"></div>
        <div class="inc-row"><div id="inc-gallery"></div></div>
        <div class="inc-row"><div class="inc-plan-box"><h3>Path (plan view)</h3><div id="inc-plan"></div></div>
          <div class="inc-side"><h3>Class</h3><div id="inc-class"></div><h3>Alerts</h3><div id="inc-alerts"></div>
          <h3>Notes</h3><textarea id="inc-notes" rows="4"></textarea>
          <div class="inc-actions"><button type="button" id="inc-save-notes">Save notes</button><span id="inc-notes-state" class="muted"></span></div></div></div>`;
      this.$("inc-head").addEventListener("click", (e) => {
        const action = (e.target as HTMLElement).closest<HTMLElement>("button[data-action]")?.dataset.action;
        if (action === "ack") void this.acknowledge();
        else if (action === "export") void this.exportArchive();
        else if (action === "delete") void this.remove();
      });
      const notes = this.$<HTMLTextAreaElement>("inc-notes");
      notes.addEventListener("input", () => {
        this.draft = notes.value;
        this.$("inc-notes-state").textContent = "not saved";
      });
      this.$("inc-save-notes").addEventListener("click", () => void this.saveNotes());
    }
    const last = d.class_history[d.class_history.length - 1];
    const head = `<h3>Incident #${d.id} · ${d.track_ids.length > 1 ? "tracks" : "track"} ${trackIdsText(d)}${last ? ` · ${esc(last.class)} ${last.class_score.toFixed(2)}` : ""}
        <span class="muted">t ${d.first_t.toFixed(1)} … ${d.last_t.toFixed(1)} s · ${d.alert_count} alerts · ${d.media_count} media (${(d.media_bytes / 1024).toFixed(0)} kB)</span></h3>
      <div class="inc-actions">
        <span id="inc-ack-state" data-acknowledged="${d.acknowledged}">${
          d.acknowledged
            ? `acknowledged${d.acknowledged_by ? ` by ${esc(d.acknowledged_by)}` : ""}${d.acknowledged_at ? ` at ${new Date(d.acknowledged_at * 1000).toLocaleTimeString()}` : ""}`
            : "open"
        }</span>
        <button type="button" data-action="ack" id="inc-ack" ${d.acknowledged || !d.may_edit ? "disabled" : ""}>Acknowledge</button>
        <button type="button" data-action="export" id="inc-export" ${d.may_edit ? "" : "disabled"} title="Download the incident as a tar: incident.json and every medium">Export${d.exported ? " again" : ""}</button>
        <button type="button" data-action="delete" id="inc-delete" class="danger" ${d.may_delete ? "" : "disabled"} title="Delete the incident and its media (admin)">Delete</button>
        ${d.may_edit ? "" : `<span class="muted">read only (viewer token)</span>`}
      </div>`;
    // Unchanged (the same state again): keep the buttons, so a click in progress is not lost.
    if (head !== this.headHtml) {
      this.$("inc-head").innerHTML = head;
      this.headHtml = head;
    }
    this.renderGallery(d);
    this.renderPlan(d);
    this.$("inc-class").textContent = classHistoryText(d.class_history);
    this.$("inc-alerts").innerHTML = d.alerts
      .map((a) => `<div>t ${a.t.toFixed(1)} s · ${esc(a.kind.replace(/_/g, " "))}${a.zone ? ` · ${esc(a.zone)}` : ""}${a.acknowledged ? " · acknowledged" : ""}</div>`)
      .join("");
    const notes = this.$<HTMLTextAreaElement>("inc-notes");
    notes.readOnly = !d.may_edit;
    if (this.draft === null) notes.value = d.notes; // an edit in progress is kept
    (this.$("inc-save-notes") as HTMLButtonElement).disabled = !d.may_edit;
  }

  private renderGallery(d: IncidentDetails): void {
    const key = `${d.id}:${d.media.map((m) => m.id).join(",")}`;
    if (key === this.galleryKey) return; // keep the videos playing
    this.galleryKey = key;
    const token = this.token();
    const cams = evidenceByCamera(d.media);
    const several = d.track_ids.length > 1; // say whose media each entry is
    this.$("inc-gallery").innerHTML =
      cams
        .map((c) => {
          const src = (m?: { url: string }) => (m ? esc(withAccessToken(m.url, token)) : "");
          return `<div class="inc-cam" data-camera="${esc(c.camera)}" data-track="${c.track_id}"><div class="inc-cam-title">${esc(c.camera)}${several ? ` · T${c.track_id}` : ""}</div>
            ${c.snapshot ? `<img class="inc-snapshot" alt="${esc(c.camera)} snapshot" src="${src(c.snapshot)}">` : `<div class="muted">no snapshot</div>`}
            <div class="inc-cam-row">${c.crop ? `<img class="inc-crop" alt="${esc(c.camera)} crop" src="${src(c.crop)}">` : ""}
            ${
              c.clip
                ? `<video class="inc-clip" controls muted playsinline preload="auto" src="${src(c.clip)}"></video>`
                : `<span class="muted">no clip</span>`
            }</div>
            ${c.clip ? `<div class="muted small">clip ${c.clip.frames} frames · ${c.clip.duration_s.toFixed(1)} s · ${c.clip.width}×${c.clip.height}</div>` : ""}</div>`;
        })
        .join("") || `<div class="muted pad">No media yet: the cameras' evidence is stored a few seconds after the alert.</div>`;
  }

  // Each track's stored path on a plan view of the site; its marker where
  // it was at its first alert, in the class it had then.
  private renderPlan(d: IncidentDetails): void {
    if (!this.plan) this.plan = new PlanView(this.$("inc-plan"));
    const site = this.site();
    const tracks: Track[] = [];
    for (const tr of d.tracks) {
      const at = d.alerts.find((a) => a.track_id === tr.track_id)?.t ?? d.first_t;
      const position = pathPositionAt(tr.path, at);
      if (!position) continue;
      const cls = [...tr.class_history].reverse().find((c) => c.t <= at) ?? tr.class_history[0];
      tracks.push({ id: tr.track_id, t: at, position, velocity: [0, 0, 0], covariance: [], state: "confirmed", class: cls?.class ?? "unknown", class_score: cls?.class_score ?? 1 });
    }
    this.plan.update({
      cameras: site.cameras,
      zones: site.zones,
      tracks,
      trails: new Map(d.tracks.map((tr) => [tr.track_id, tr.path.map((p) => p.position)])),
      selected: d.track_id,
      alertedTracks: d.acknowledged ? new Set() : new Set(d.track_ids),
    });
    this.$("inc-plan").dataset.pathPoints = String(d.tracks.reduce((n, tr) => n + tr.path.length, 0));
  }

  private disposePlan(): void {
    this.plan?.dispose();
    this.plan = null;
  }

  private async acknowledge(): Promise<void> {
    const d = this.details;
    if (!d) return;
    const r = await this.api.post(`/incidents/${d.id}/ack`);
    this.status(r.ok ? `incident #${d.id} acknowledged` : r.status === 403 ? "this token may not acknowledge (operator role needed)" : `acknowledge: ${r.error}`);
    await this.loadDetails(d.id);
  }

  private async saveNotes(): Promise<void> {
    const d = this.details;
    if (!d) return;
    const text = this.$<HTMLTextAreaElement>("inc-notes").value;
    const state = this.$("inc-notes-state");
    state.textContent = "saving…";
    const r = await this.api.request("PUT", `/incidents/${d.id}/notes`, { notes: text });
    if (!r.ok) {
      state.textContent = r.status === 403 ? "this token may not edit notes (operator role needed)" : `not saved: ${r.error}`;
      return;
    }
    this.draft = null;
    state.textContent = "saved";
    await this.loadDetails(d.id);
  }

  // GET /incidents/{id}/export with the bearer header, handed to the
  // browser as a download.
  private async exportArchive(): Promise<void> {
    const d = this.details;
    if (!d) return;
    this.status(`exporting incident #${d.id}…`);
    let blob: Blob;
    try {
      const response = await fetch(`${API_BASE}/incidents/${d.id}/export`, {
        headers: { Authorization: `Bearer ${this.token()}` },
        cache: "no-store",
      });
      if (!response.ok) {
        this.status(`export: ${response.status} ${response.status === 403 ? "(operator role needed)" : response.statusText}`);
        return;
      }
      blob = await response.blob();
    } catch (e) {
      this.status(`export: ${e instanceof Error ? e.message : e}`);
      return;
    }
    const url = URL.createObjectURL(blob);
    const a = document.createElement("a");
    a.href = url;
    a.download = exportFileName(d.id);
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 60000);
    this.status(`incident #${d.id} exported (${(blob.size / 1024).toFixed(0)} kB)`);
  }

  private async remove(): Promise<void> {
    const d = this.details;
    if (!d || !confirm(`Delete incident #${d.id} and its ${d.media_count} media? This cannot be undone.`)) return;
    const r = await this.api.request("DELETE", `/incidents/${d.id}`);
    if (!r.ok) {
      this.status(`delete: ${r.error}`);
      return;
    }
    this.list.apply({ event: "deleted", id: d.id });
    this.selected = null;
    this.showNone(`Incident #${d.id} deleted.`);
    this.renderList();
    this.changed();
  }
}

// The alert list, one card per incident holding its alerts (an alert in no
// incident is a card of its own), each alert with its Acknowledge button.
export function alertGroupsHtml(
  groups: AlertGroup[],
  o: { token: string; acking: Set<number>; ackErrors: Map<number, string> },
): string {
  return groups
    .map((g) => {
      const i = g.incident;
      const head =
        g.incidentId === null
          ? ""
          : `<div class="group-head">${i?.thumbnail ? `<img class="thumb" alt="" src="${esc(withAccessToken(i.thumbnail, o.token))}">` : ""}
            <span><b>Incident #${g.incidentId}</b> · ${i ? trackIdsText(i) : `T${g.trackId}`} · ${g.alerts.length} alert${g.alerts.length === 1 ? "" : "s"}${i ? ` · ${i.media_count} media${i.acknowledged ? " · acknowledged" : ""}` : ""}</span>
            <button type="button" class="open-incident" data-incident-open="${g.incidentId}">Open</button></div>`;
      const alerts = g.alerts
        .map((a) => {
          const err = o.ackErrors.get(a.id);
          const foot = a.acknowledged
            ? `acknowledged${a.acknowledged_by ? ` by ${esc(a.acknowledged_by)}` : ""}${a.acknowledged_at ? ` at ${new Date(a.acknowledged_at * 1000).toLocaleTimeString()}` : ""}`
            : `<button type="button" class="ack" data-ack="${a.id}" ${o.acking.has(a.id) ? "disabled" : ""}>Acknowledge</button>`;
          return (
            `<div class="alert" data-alert-id="${a.id}" data-acknowledged="${a.acknowledged}">` +
            `<div class="head"><span class="kind">${esc(a.kind.replace(/_/g, " "))}</span>` +
            `<span class="when">t ${a.t.toFixed(1)} s · #${a.id}</span></div>` +
            `<div class="where">track T${a.track_id}${a.zone ? ` · zone ${esc(a.zone)}` : ""}</div>` +
            (a.message ? `<div class="msg">${esc(a.message)}</div>` : "") +
            `<div class="foot">${foot}${err ? ` <span class="err">${esc(err)}</span>` : ""}</div></div>`
          );
        })
        .join("");
      return `<div class="alert-group" data-group="${g.key}" data-open="${g.open}">${head}${alerts}</div>`;
    })
    .join("");
}
