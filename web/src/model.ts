// Data the console receives (REST and WebSocket), parsed defensively: the
// server is trusted but the console must never throw on a message it does not
// understand (an unknown or malformed envelope is reported, not fatal).
//
// Shapes follow ../shared/spec/interfaces.md ("HTTP API") and the server's
// server/http/event_json.cc / server/http/hub.cc.
import { parseZones, type Zone } from "./zones";
import { parseRecovery, type RecoveryStatus } from "./recovery_model";
import { parseTargetClass, type TargetClass } from "./track_class";
import { parseIncidentMessage, type IncidentMessage } from "./incidents";

export type Vec3 = [number, number, number];

export interface Track {
  id: number;
  t: number;
  position: Vec3;
  velocity: Vec3;
  covariance: number[]; // 9 numbers, row-major, m^2 (position covariance)
  state: string;
  class: TargetClass; // "unknown" when the server sends none (older servers)
  class_score: number; // probability of that class; 1 for unknown without evidence
}

export interface TracksFrame {
  t: number;
  frame: number;
  seq: number;
  tracks: Track[];
}

export interface Alert {
  id: number;
  t: number;
  kind: string;
  track_id: number;
  zone: string;
  message: string;
  acknowledged: boolean;
  acknowledged_by?: string;
  acknowledged_at?: number;
  incident_id?: number; // the incident the server grouped it into (docs/evidence.md)
}

export interface CameraHealth {
  id: string;
  state: string;
  fps: number;
  drops: number;
  last_frame_age_s: number;
}

export interface StageTiming {
  stage: string;
  mean_ms: number;
  p99_ms: number;
}

// One live C2 output of the site config's "c2" section (docs/c2.md "Live outputs").
export interface C2OutputHealth {
  kind: string; // "cot", "sapient", "asterix"
  transport: string; // "udp", "tcp"
  address: string;
  connected: boolean;
  session?: string; // SAPIENT: "registered", "awaiting registration ack", ...
  frames: number;
  sent: number;
  lost: number;
  dropped_frames: number;
  last_error: string;
}

// An edge node of a scaled-out site (docs/scale-out.md "Fusion node").
export interface NodeHealth {
  id: string;
  state: string; // "online", "offline", "lost" (its last will), "clock", "unknown"
  clock_offset_ms: number;
  messages: number;
  rejected: number;
  cameras: string[];
}

// What a scaled-out site's split adds per frame set (docs/scale-out.md
// "Added latency of the split").
export interface SplitLatency {
  sets: number;
  p50_ms: number;
  p99_ms: number;
  max_ms: number;
}

export interface Health {
  status: string;
  engine: string;
  t?: number;
  fps: number;
  cameras: CameraHealth[];
  stages: StageTiming[];
  warnings: string[];
  clients?: number;
  c2?: C2OutputHealth[];
  nodes?: NodeHealth[]; // a scaled-out site only
  split_latency?: SplitLatency; // a scaled-out site only
}

export interface Calibration {
  t: number;
  stage: string;
  progress: number;
  message: string;
}

// 2D candidates of one camera at one frame set ("candidates" stream
// message, docs/server.md).
export interface Candidate {
  x: number;
  y: number;
  w?: number;
  h?: number;
  score?: number;
  point?: number; // index of the 3D point of that frame set it was triangulated into
  track_id?: number; // set when association assigned it to a confirmed track
}

export interface CameraCandidates {
  camera: string;
  candidates: Candidate[];
}

export interface CandidatesFrame {
  t: number;
  frame: number;
  cameras: CameraCandidates[];
}

export type Envelope =
  | { type: "tracks"; data: TracksFrame }
  | { type: "alert"; data: Alert }
  | { type: "health"; data: Health }
  | { type: "calibration"; data: Calibration }
  | { type: "candidates"; data: CandidatesFrame }
  | { type: "zones"; data: Zone[] }
  | { type: "recovery"; data: RecoveryStatus }
  | { type: "incident"; data: IncidentMessage }
  | { type: "unknown"; messageType: string }
  | { type: "invalid"; error: string };

type Json = unknown;
type Obj = Record<string, Json>;

function isObj(v: Json): v is Obj {
  return typeof v === "object" && v !== null && !Array.isArray(v);
}

function num(v: Json, fallback = NaN): number {
  return typeof v === "number" && Number.isFinite(v) ? v : fallback;
}

function str(v: Json, fallback = ""): string {
  return typeof v === "string" ? v : fallback;
}

function vec3(v: Json): Vec3 | null {
  if (!Array.isArray(v) || v.length !== 3) return null;
  const out = v.map((x) => num(x));
  return out.some((x) => Number.isNaN(x)) ? null : (out as Vec3);
}

export class ParseError extends Error {}

export function parseTrack(v: Json): Track {
  if (!isObj(v)) throw new ParseError("track: expected an object");
  const id = num(v.id);
  if (!Number.isInteger(id)) throw new ParseError("track: 'id' must be an integer");
  const position = vec3(v.position);
  if (!position) throw new ParseError(`track ${id}: 'position' must be 3 numbers`);
  const velocity = vec3(v.velocity) ?? [0, 0, 0];
  let covariance: number[] = [];
  if (Array.isArray(v.covariance) && v.covariance.length === 9) {
    covariance = v.covariance.map((x) => num(x, 0));
  }
  const score = num(v.class_score, 1);
  return {
    id,
    t: num(v.t, 0),
    position,
    velocity,
    covariance,
    state: str(v.state, "confirmed"),
    class: parseTargetClass(v.class),
    class_score: Math.min(1, Math.max(0, score)),
  };
}

export function parseTracksFrame(v: Obj): TracksFrame {
  if (!Array.isArray(v.tracks)) throw new ParseError("tracks: 'tracks' must be an array");
  return {
    t: num(v.t, 0),
    frame: num(v.frame, 0),
    seq: num(v.seq, 0),
    tracks: v.tracks.map(parseTrack),
  };
}

export function parseAlert(v: Json): Alert {
  if (!isObj(v)) throw new ParseError("alert: expected an object");
  const id = num(v.id);
  if (!Number.isInteger(id)) throw new ParseError("alert: 'id' must be an integer");
  const alert: Alert = {
    id,
    t: num(v.t, 0),
    kind: str(v.kind, "alert"),
    track_id: num(v.track_id, 0),
    zone: str(v.zone),
    message: str(v.message),
    acknowledged: v.acknowledged === true,
  };
  if (typeof v.acknowledged_by === "string") alert.acknowledged_by = v.acknowledged_by;
  if (typeof v.acknowledged_at === "number") alert.acknowledged_at = v.acknowledged_at;
  if (typeof v.incident_id === "number" && Number.isInteger(v.incident_id)) alert.incident_id = v.incident_id;
  return alert;
}

export function parseHealth(v: Json): Health {
  if (!isObj(v)) throw new ParseError("health: expected an object");
  const cameras: CameraHealth[] = Array.isArray(v.cameras)
    ? v.cameras.filter(isObj).map((c) => ({
        id: str(c.id, "?"),
        state: str(c.state, "?"),
        fps: num(c.fps, 0),
        drops: num(c.drops, 0),
        last_frame_age_s: num(c.last_frame_age_s, NaN),
      }))
    : [];
  const stages: StageTiming[] = Array.isArray(v.stages)
    ? v.stages.filter(isObj).map((s) => ({
        stage: str(s.stage, "?"),
        mean_ms: num(s.mean_ms, 0),
        p99_ms: num(s.p99_ms, 0),
      }))
    : [];
  const health: Health = {
    status: str(v.status, "?"),
    engine: str(v.engine, "?"),
    fps: num(v.fps, 0),
    cameras,
    stages,
    warnings: Array.isArray(v.warnings) ? v.warnings.filter((w) => typeof w === "string") : [],
  };
  if (typeof v.t === "number") health.t = v.t;
  if (typeof v.clients === "number") health.clients = v.clients;
  if (Array.isArray(v.c2)) {
    health.c2 = v.c2.filter(isObj).map((o) => {
      const out: C2OutputHealth = {
        kind: str(o.kind, "?"),
        transport: str(o.transport, "?"),
        address: str(o.address, "?"),
        connected: o.connected === true,
        frames: num(o.frames, 0),
        sent: num(o.sent, 0),
        lost: num(o.lost, 0),
        dropped_frames: num(o.dropped_frames, 0),
        last_error: str(o.last_error),
      };
      if (typeof o.session === "string") out.session = o.session;
      return out;
    });
  }
  if (Array.isArray(v.nodes)) {
    health.nodes = v.nodes.filter(isObj).map((n) => ({
      id: str(n.id, "?"),
      state: str(n.state, "?"),
      clock_offset_ms: num(n.clock_offset_ms, 0),
      messages: num(n.messages, 0),
      rejected: num(n.rejected, 0),
      cameras: Array.isArray(n.cameras) ? n.cameras.filter((c): c is string => typeof c === "string") : [],
    }));
  }
  if (isObj(v.split_latency)) {
    const s = v.split_latency;
    health.split_latency = { sets: num(s.sets, 0), p50_ms: num(s.p50_ms, NaN), p99_ms: num(s.p99_ms, NaN), max_ms: num(s.max_ms, NaN) };
  }
  return health;
}

// What the console says of a C2 output's link: "connected", "registered"
// (SAPIENT), "down" (a TCP receiver away) or the session's state; `bad`
// when the receiver does not get the messages.
export function c2OutputState(o: C2OutputHealth): { text: string; bad: boolean } {
  if (!o.connected) return { text: o.transport === "tcp" ? "down" : "no socket", bad: true };
  if (o.session !== undefined) return { text: o.session, bad: o.session !== "registered" };
  return { text: "connected", bad: false };
}

function parseCalibration(v: Obj): Calibration {
  return {
    t: num(v.t, 0),
    stage: str(v.stage, "?"),
    progress: Math.min(1, Math.max(0, num(v.progress, 0))),
    message: str(v.message),
  };
}

function parseCandidate(v: Json): Candidate | null {
  if (!isObj(v)) return null;
  const x = num(v.x);
  const y = num(v.y);
  if (Number.isNaN(x) || Number.isNaN(y)) return null;
  const c: Candidate = { x, y };
  if (typeof v.w === "number") c.w = v.w;
  if (typeof v.h === "number") c.h = v.h;
  if (typeof v.score === "number") c.score = v.score;
  if (typeof v.point === "number") c.point = v.point;
  if (typeof v.track_id === "number") c.track_id = v.track_id;
  return c;
}

function parseCandidates(v: Obj): CandidatesFrame {
  if (!Array.isArray(v.cameras)) throw new ParseError("candidates: 'cameras' must be an array");
  const cameras: CameraCandidates[] = v.cameras.filter(isObj).map((c) => ({
    camera: str(c.camera, str(c.id, "?")),
    candidates: Array.isArray(c.candidates)
      ? c.candidates.map(parseCandidate).filter((x): x is Candidate => x !== null)
      : [],
  }));
  return { t: num(v.t, 0), frame: num(v.frame, 0), cameras };
}

// One WebSocket message (text) -> a typed envelope. Never throws.
export function parseEnvelope(text: string): Envelope {
  let v: Json;
  try {
    v = JSON.parse(text);
  } catch {
    return { type: "invalid", error: "not JSON" };
  }
  if (!isObj(v)) return { type: "invalid", error: "not a JSON object" };
  if (typeof v.type !== "string") return { type: "invalid", error: "no 'type'" };
  try {
    switch (v.type) {
      case "tracks":
        return { type: "tracks", data: parseTracksFrame(v) };
      case "alert":
        return { type: "alert", data: parseAlert(v) };
      case "health":
        return { type: "health", data: parseHealth(v) };
      case "calibration":
        return { type: "calibration", data: parseCalibration(v) };
      case "candidates":
        return { type: "candidates", data: parseCandidates(v) };
      case "zones": // sent after every zone edit (docs/server.md)
        if (!Array.isArray(v.zones)) throw new ParseError("zones: 'zones' must be an array");
        return { type: "zones", data: parseZones(v) };
      case "recovery": // the recovery controller's status (docs/server.md "Recovery")
        return { type: "recovery", data: parseRecovery(v) };
      case "incident": // an incident created, updated or deleted (docs/server.md)
        return { type: "incident", data: parseIncidentMessage(v) };
      default:
        return { type: "unknown", messageType: v.type };
    }
  } catch (e) {
    return { type: "invalid", error: e instanceof Error ? e.message : String(e) };
  }
}

// GET /tracks and GET /tracks/history answer arrays of track objects; rows
// that do not parse are skipped (and counted).
export function parseTrackList(v: Json): { tracks: Track[]; skipped: number } {
  if (!Array.isArray(v)) throw new ParseError("expected an array of tracks");
  const tracks: Track[] = [];
  let skipped = 0;
  for (const row of v) {
    try {
      tracks.push(parseTrack(row));
    } catch {
      ++skipped;
    }
  }
  return { tracks, skipped };
}

export function parseAlertList(v: Json): Alert[] {
  if (!Array.isArray(v)) throw new ParseError("expected an array of alerts");
  const out: Alert[] = [];
  for (const row of v) {
    try {
      out.push(parseAlert(row));
    } catch {
      // skipped
    }
  }
  return out;
}
