// The recovery controller's status (GET /api/v1/recovery, the command
// replies and the `recovery` stream message; docs/openapi.yaml
// RecoveryStatus) and what the console may do with it. Pure: unit-tested.

export type RecoveryPhase = "idle" | "align" | "approach" | "descend" | "land" | "landed" | "hold" | "abort";
const PHASES: RecoveryPhase[] = ["idle", "align", "approach", "descend", "land", "landed", "hold", "abort"];
// The phases in which guidance is flying the vehicle (abort is the failsafe hover).
const GUIDING: RecoveryPhase[] = ["align", "approach", "descend", "land", "hold"];

export interface RecoveryStatus {
  available: boolean;
  mayCommand: boolean; // the caller's token may arm/start/abort (operator or admin)
  t: number;
  armed: boolean;
  trackId: number | null;
  trackUsable: boolean;
  phase: RecoveryPhase;
  reason: string;
  position: [number, number, number] | null;
  pad: [number, number, number];
  distanceHorizontal: number | null;
  distanceVertical: number | null;
  command: { velocity: [number, number, number]; yawRate: number; landSent: boolean };
  vehicle: string;
  heartbeatAge: number | null;
}

type Obj = Record<string, unknown>;
const isObj = (v: unknown): v is Obj => typeof v === "object" && v !== null && !Array.isArray(v);
const num = (v: unknown): number | null => (typeof v === "number" && Number.isFinite(v) ? v : null);
function vec3(v: unknown): [number, number, number] | null {
  if (!Array.isArray(v) || v.length !== 3) return null;
  const out = v.map(num);
  return out.some((x) => x === null) ? null : (out as [number, number, number]);
}

export class RecoveryParseError extends Error {}

export function parseRecovery(v: unknown): RecoveryStatus {
  if (!isObj(v)) throw new RecoveryParseError("recovery: expected an object");
  const phase = v.phase as RecoveryPhase;
  if (!PHASES.includes(phase)) throw new RecoveryParseError(`recovery: unknown phase ${JSON.stringify(v.phase)}`);
  const pad = vec3(v.pad);
  if (!pad) throw new RecoveryParseError("recovery: 'pad' must be 3 numbers");
  const cmd = isObj(v.command) ? v.command : {};
  return {
    available: v.available === true,
    mayCommand: v.may_command === true,
    t: num(v.t) ?? 0,
    armed: v.armed === true,
    trackId: num(v.track_id),
    trackUsable: v.track_usable === true,
    phase,
    reason: typeof v.reason === "string" ? v.reason : "",
    position: vec3(v.position),
    pad,
    distanceHorizontal: num(v.distance_horizontal_m),
    distanceVertical: num(v.distance_vertical_m),
    command: { velocity: vec3(cmd.velocity) ?? [0, 0, 0], yawRate: num(cmd.yaw_rate_rps) ?? 0, landSent: cmd.land_sent === true },
    vehicle: typeof v.vehicle === "string" ? v.vehicle : "",
    heartbeatAge: num(v.heartbeat_age_s),
  };
}

export function isGuiding(phase: RecoveryPhase): boolean {
  return GUIDING.includes(phase);
}

export interface RecoveryControls {
  arm: boolean;
  start: boolean;
  abort: boolean;
  hint: string; // why something is disabled, or what to do next
}

// Which buttons are enabled for this status, the track picked in the list
// (null: none) and whether that track is live. The server decides in the
// end (403/409); this only keeps the buttons honest.
export function recoveryControls(s: RecoveryStatus | null, picked: number | null, pickedLive: boolean): RecoveryControls {
  const none = { arm: false, start: false, abort: false };
  if (!s) return { ...none, hint: "waiting for the recovery status" };
  if (!s.available) return { ...none, hint: "this site has no recoverable vehicle" };
  if (!s.mayCommand) return { ...none, hint: "read only: commanding needs an operator or admin token" };
  const guiding = isGuiding(s.phase);
  const arm = !guiding && picked !== null && pickedLive;
  const start = s.armed && s.phase === "idle" && s.trackUsable;
  const abort = guiding || s.armed;
  let hint = "";
  if (guiding) hint = "guiding: Abort hovers the vehicle at once";
  else if (!s.armed) hint = picked === null ? "pick the vehicle's track in the track list" : pickedLive ? `arm track T${picked}` : `track T${picked} is gone`;
  else if (s.phase === "idle") hint = s.trackUsable ? `armed on T${s.trackId}: Start to recover` : `armed on T${s.trackId}: track not usable (${s.reason})`;
  else hint = `${s.phase}: arm again to start afresh, Abort to disarm`;
  return { arm, start, abort, hint };
}

export function fmtMetres(v: number | null): string {
  return v === null ? "–" : `${v.toFixed(2)} m`;
}
