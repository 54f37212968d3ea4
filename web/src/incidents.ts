// Incidents (docs/evidence.md): the REST shapes of GET /incidents and
// GET /incidents/{id}, the `incident` stream message, the live list the
// console keeps, and the alert list grouped per incident. Pure: unit-tested
// (src/incidents.test.ts); the DOM is src/views/incidents.ts.
import { parseAlertList, type Alert, type Vec3 } from "./model";
import { parseTargetClass, type TargetClass } from "./track_class";

export interface Incident {
  id: number;
  track_id: number; // the track that opened it
  track_ids: number[]; // every track of its alerts (a swarm: several), ascending
  first_t: number;
  last_t: number;
  created_at: number;
  alert_count: number;
  media_count: number;
  media_bytes: number;
  acknowledged: boolean;
  acknowledged_by?: string;
  acknowledged_at?: number;
  notes: string;
  exported: boolean;
  thumbnail?: string; // URL of its first snapshot
}

export interface IncidentMedia {
  id: number;
  track_id: number; // the track it shows (0: an older server's)
  camera: string;
  kind: string; // snapshot, crop, clip
  content_type: string;
  url: string;
  t: number;
  duration_s: number;
  frames: number;
  width: number;
  height: number;
}

export interface ClassChange {
  t: number;
  class: TargetClass;
  class_score: number;
}

export type PathPoint = { t: number; position: Vec3 };

// One track of an incident: its stored path around the alerts and its class changes.
export interface IncidentTrack {
  track_id: number;
  path: PathPoint[];
  class_history: ClassChange[];
}

export interface IncidentDetails extends Incident {
  alerts: Alert[];
  media: IncidentMedia[];
  path: PathPoint[]; // the opening track's
  class_history: ClassChange[];
  tracks: IncidentTrack[]; // every track (an older server: the opening one only)
  may_edit: boolean; // the caller may acknowledge, annotate, export
  may_delete: boolean; // the caller may delete (admin)
}

export type IncidentEvent = "created" | "updated" | "deleted";

export interface IncidentMessage {
  event: IncidentEvent;
  id: number;
  incident?: Incident; // absent when deleted
}

type Obj = Record<string, unknown>;
const isObj = (v: unknown): v is Obj => typeof v === "object" && v !== null && !Array.isArray(v);
const num = (v: unknown, fallback = 0): number => (typeof v === "number" && Number.isFinite(v) ? v : fallback);
const str = (v: unknown, fallback = ""): string => (typeof v === "string" ? v : fallback);

export class IncidentParseError extends Error {}

function id(v: unknown, what: string): number {
  if (typeof v !== "number" || !Number.isInteger(v)) throw new IncidentParseError(`${what}: 'id' must be an integer`);
  return v;
}

export function parseIncident(v: unknown): Incident {
  if (!isObj(v)) throw new IncidentParseError("incident: expected an object");
  const i: Incident = {
    id: id(v.id, "incident"),
    track_id: num(v.track_id),
    track_ids: [],
    first_t: num(v.first_t),
    last_t: num(v.last_t),
    created_at: num(v.created_at),
    alert_count: num(v.alert_count),
    media_count: num(v.media_count),
    media_bytes: num(v.media_bytes),
    acknowledged: v.acknowledged === true,
    notes: str(v.notes),
    exported: v.exported === true,
  };
  if (typeof v.acknowledged_by === "string") i.acknowledged_by = v.acknowledged_by;
  if (typeof v.acknowledged_at === "number") i.acknowledged_at = v.acknowledged_at;
  if (typeof v.thumbnail === "string") i.thumbnail = v.thumbnail;
  const ids = Array.isArray(v.track_ids) ? v.track_ids.filter((t): t is number => Number.isInteger(t)) : [];
  i.track_ids = ids.includes(i.track_id) ? ids : [i.track_id, ...ids].sort((a, b) => a - b);
  return i;
}

// "T1" or "T1, T2, T3" (a swarm).
export function trackIdsText(i: Incident): string {
  return i.track_ids.map((t) => `T${t}`).join(", ");
}

export function parseIncidentList(v: unknown): Incident[] {
  if (!Array.isArray(v)) throw new IncidentParseError("incidents: expected an array");
  const out: Incident[] = [];
  for (const row of v) {
    try {
      out.push(parseIncident(row));
    } catch {
      // skipped: one bad row does not hide the others
    }
  }
  return out;
}

function parseMedia(v: unknown): IncidentMedia | null {
  if (!isObj(v) || typeof v.url !== "string" || typeof v.id !== "number") return null;
  return {
    id: v.id,
    track_id: num(v.track_id),
    camera: str(v.camera, "?"),
    kind: str(v.kind),
    content_type: str(v.content_type),
    url: v.url,
    t: num(v.t),
    duration_s: num(v.duration_s),
    frames: num(v.frames, 1),
    width: num(v.width),
    height: num(v.height),
  };
}

export function parseIncidentDetails(v: unknown): IncidentDetails {
  const base = parseIncident(v);
  const o = v as Obj;
  const list = <T>(x: unknown, f: (e: unknown) => T | null): T[] =>
    Array.isArray(x) ? x.map(f).filter((e): e is T => e !== null) : [];
  const path = (x: unknown): PathPoint[] =>
    list(x, (p) => {
      if (!isObj(p) || !Array.isArray(p.position) || p.position.length !== 3) return null;
      const position = p.position.map((x) => num(x, NaN)) as Vec3;
      return position.some(Number.isNaN) ? null : { t: num(p.t), position };
    });
  const classes = (x: unknown): ClassChange[] =>
    list(x, (c) => (isObj(c) ? { t: num(c.t), class: parseTargetClass(c.class), class_score: num(c.class_score, 1) } : null));
  const own: IncidentTrack = { track_id: base.track_id, path: path(o.path), class_history: classes(o.class_history) };
  const tracks = list(o.tracks, (t) =>
    isObj(t) && Number.isInteger(t.track_id)
      ? { track_id: t.track_id as number, path: path(t.path), class_history: classes(t.class_history) }
      : null,
  );
  return {
    ...base,
    alerts: Array.isArray(o.alerts) ? parseAlertList(o.alerts) : [],
    media: list(o.media, parseMedia),
    path: own.path,
    class_history: own.class_history,
    tracks: tracks.length > 0 ? tracks : [own],
    may_edit: o.may_edit === true,
    may_delete: o.may_delete === true,
  };
}

// The `incident` stream message (docs/server.md "WebSocket").
export function parseIncidentMessage(v: Obj): IncidentMessage {
  const event = v.event;
  if (event !== "created" && event !== "updated" && event !== "deleted")
    throw new IncidentParseError(`incident: unknown event ${JSON.stringify(event)}`);
  const msg: IncidentMessage = { event, id: id(v.id, "incident") };
  if (event !== "deleted") {
    msg.incident = parseIncident(v.incident);
    if (msg.incident.id !== msg.id) throw new IncidentParseError("incident: 'id' and 'incident.id' differ");
  }
  return msg;
}

// The incidents the console knows, by id: filled by GET /incidents, kept
// current by `incident` messages.
export class IncidentList {
  private byId = new Map<number, Incident>();

  replaceAll(list: Incident[]): void {
    this.byId = new Map(list.map((i) => [i.id, i]));
  }

  // Applies a stream message; returns whether anything changed.
  apply(msg: IncidentMessage): boolean {
    if (msg.event === "deleted") return this.byId.delete(msg.id);
    if (!msg.incident) return false;
    const old = this.byId.get(msg.id);
    this.byId.set(msg.id, msg.incident);
    return !old || JSON.stringify(old) !== JSON.stringify(msg.incident);
  }

  get(id: number): Incident | undefined {
    return this.byId.get(id);
  }

  get size(): number {
    return this.byId.size;
  }

  // Open (unacknowledged) first, then newest activity first.
  sorted(filter: "all" | "open" | "acknowledged" = "all"): Incident[] {
    return [...this.byId.values()]
      .filter((i) => filter === "all" || (filter === "open") === !i.acknowledged)
      .sort((a, b) => Number(a.acknowledged) - Number(b.acknowledged) || b.last_t - a.last_t || b.id - a.id);
  }
}

export interface AlertGroup {
  key: string; // "incident-<id>", or "alert-<id>" for an alert in no incident
  incidentId: number | null;
  incident?: Incident;
  trackId: number;
  alerts: Alert[]; // newest first
  open: number; // unacknowledged alerts
  lastT: number;
}

// The alert list per incident: one group per incident holding its alerts
// (an alert without an incident, from an older server or after the incident
// was deleted, is a group of its own). Groups with unacknowledged alerts
// first, then by their newest alert.
export function groupAlerts(alerts: Iterable<Alert>, incidents: IncidentList): AlertGroup[] {
  const groups = new Map<string, AlertGroup>();
  for (const a of alerts) {
    const incidentId = a.incident_id ?? null;
    const key = incidentId === null ? `alert-${a.id}` : `incident-${incidentId}`;
    let g = groups.get(key);
    if (!g) {
      g = { key, incidentId, trackId: a.track_id, alerts: [], open: 0, lastT: -Infinity };
      const incident = incidentId === null ? undefined : incidents.get(incidentId);
      if (incident) g.incident = incident;
      groups.set(key, g);
    }
    g.alerts.push(a);
    if (!a.acknowledged) ++g.open;
    g.lastT = Math.max(g.lastT, a.t);
  }
  const out = [...groups.values()];
  for (const g of out) g.alerts.sort((a, b) => b.t - a.t || b.id - a.id);
  return out.sort((a, b) => Number(b.open > 0) - Number(a.open > 0) || b.lastT - a.lastT || b.key.localeCompare(a.key));
}

export interface CameraEvidence {
  camera: string;
  track_id: number;
  snapshot?: IncidentMedia;
  crop?: IncidentMedia;
  clip?: IncidentMedia;
}

// The gallery: one entry per camera that saw a track, by track, then camera id
// (an incident of several tracks has each one's media).
export function evidenceByCamera(media: IncidentMedia[]): CameraEvidence[] {
  const byCamera = new Map<string, CameraEvidence>();
  for (const m of media) {
    if (m.kind !== "snapshot" && m.kind !== "crop" && m.kind !== "clip") continue;
    const key = `${m.track_id}\u0000${m.camera}`;
    const e = byCamera.get(key) ?? { camera: m.camera, track_id: m.track_id };
    if (!e[m.kind]) e[m.kind] = m; // the first of a kind (the store lists by camera, kind, id)
    byCamera.set(key, e);
  }
  return [...byCamera.values()].sort(
    (a, b) => a.track_id - b.track_id || a.camera.localeCompare(b.camera, undefined, { numeric: true }),
  );
}

// A media URL an <img> or <video> can load: they cannot send the bearer
// header, the media route takes ?access_token= (docs/evidence.md).
export function withAccessToken(url: string, token: string): string {
  return `${url}${url.includes("?") ? "&" : "?"}access_token=${encodeURIComponent(token)}`;
}

// "unknown 1.00 (t 0.1) → drone 0.87 (t 3.2)": the class history, oldest first.
export function classHistoryText(history: ClassChange[]): string {
  if (history.length === 0) return "no stored class";
  return history.map((c) => `${c.class} ${c.class_score.toFixed(2)} (t ${c.t.toFixed(1)} s)`).join(" → ");
}

// The track's position at rig time t along its stored path (linear between
// the two points around t; the nearest end outside it); null without a path.
export function pathPositionAt(path: PathPoint[], t: number): Vec3 | null {
  if (path.length === 0) return null;
  if (t <= path[0].t) return path[0].position;
  for (let i = 1; i < path.length; ++i) {
    const a = path[i - 1];
    const b = path[i];
    if (t <= b.t) {
      const f = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0;
      return a.position.map((x, k) => x + f * (b.position[k] - x)) as Vec3;
    }
  }
  return path[path.length - 1].position;
}

export function exportFileName(id: number): string {
  return `skywatch-incident-${id}.tar`;
}
