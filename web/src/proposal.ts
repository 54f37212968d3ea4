// A proposed camera layout (docs/console.md "Planner"): a copy of a rig
// document (spec "Rig file") the operator edits in the browser: cameras
// moved, re-aimed, added and removed. Every edit returns a new document (the
// old one is left as it was), so the active rig it started from is never
// changed; nothing here talks to the server.
import type { Vec3 } from "./model";

type Obj = Record<string, unknown>;
export interface RigDoc extends Obj {
  cameras: Obj[];
}

const isObj = (v: unknown): v is Obj => typeof v === "object" && v !== null && !Array.isArray(v);

// A deep copy of a rig document; null when it has no cameras array.
export function cloneRig(doc: unknown): RigDoc | null {
  if (!isObj(doc) || !Array.isArray(doc.cameras) || !doc.cameras.every(isObj)) return null;
  return JSON.parse(JSON.stringify(doc)) as RigDoc;
}

export interface Pose {
  R_wc: number[]; // row-major 3x3, camera to world
  t_wc: Vec3;
}

export function cameraPose(rig: RigDoc, id: string): Pose | null {
  const cam = rig.cameras.find((c) => c.id === id);
  if (!cam || !isObj(cam.pose)) return null;
  const { R_wc, t_wc } = cam.pose as { R_wc?: unknown; t_wc?: unknown };
  if (!Array.isArray(R_wc) || R_wc.length !== 9 || !Array.isArray(t_wc) || t_wc.length !== 3) return null;
  return { R_wc: R_wc as number[], t_wc: t_wc as Vec3 };
}

function withPose(rig: RigDoc, id: string, pose: Pose): RigDoc {
  const out = cloneRig(rig)!;
  const cam = out.cameras.find((c) => c.id === id);
  if (!cam) throw new Error(`proposal: no camera '${id}'`);
  cam.pose = { R_wc: pose.R_wc.slice(), t_wc: pose.t_wc.slice() };
  return out;
}

// The camera's centre moved to (x, y) on the plan; its height and
// orientation kept.
export function moveCamera(rig: RigDoc, id: string, x: number, y: number): RigDoc {
  const p = cameraPose(rig, id);
  if (!p) throw new Error(`proposal: camera '${id}' has no pose`);
  return withPose(rig, id, { R_wc: p.R_wc, t_wc: [x, y, p.t_wc[2]] });
}

export function setCameraHeight(rig: RigDoc, id: string, z: number): RigDoc {
  const p = cameraPose(rig, id);
  if (!p) throw new Error(`proposal: camera '${id}' has no pose`);
  return withPose(rig, id, { R_wc: p.R_wc, t_wc: [p.t_wc[0], p.t_wc[1], z] });
}

const deg = Math.PI / 180;

// Where the optical axis (third column of R_wc) points: tilt from the zenith
// and the azimuth of the tilt, clockwise from north (y) towards east (x),
// degrees: sim::LookUpRotation's convention.
export function cameraAim(R_wc: number[]): { tiltDeg: number; azimuthDeg: number } {
  const [ax, ay, az] = [R_wc[2], R_wc[5], R_wc[8]];
  const tiltDeg = Math.atan2(Math.hypot(ax, ay), az) / deg;
  const azimuthDeg = Math.hypot(ax, ay) < 1e-12 ? 0 : ((Math.atan2(ax, ay) / deg) % 360 + 360) % 360;
  return { tiltDeg, azimuthDeg };
}

const mul = (a: number[], b: number[]): number[] =>
  Array.from({ length: 9 }, (_, k) => {
    const r = Math.floor(k / 3);
    const c = k % 3;
    return a[3 * r] * b[c] + a[3 * r + 1] * b[3 + c] + a[3 * r + 2] * b[6 + c];
  });

// Rotation by `angle` (radians) about the unit axis k (Rodrigues).
function axisAngle(k: Vec3, angle: number): number[] {
  const c = Math.cos(angle);
  const s = Math.sin(angle);
  const v = 1 - c;
  const [x, y, z] = k;
  return [
    c + x * x * v, x * y * v - z * s, x * z * v + y * s,
    y * x * v + z * s, c + y * y * v, y * z * v - x * s,
    z * x * v - y * s, z * y * v + x * s, c + z * z * v,
  ];
}

// sim::LookUpRotation(tilt, azimuth, roll): looking up, tilted by tilt
// degrees towards the azimuth, rolled about the optical axis first.
export function lookUpRotation(tiltDeg: number, azimuthDeg: number, rollDeg = 0): number[] {
  const a = azimuthDeg * deg;
  return mul(axisAngle([-Math.cos(a), Math.sin(a), 0], tiltDeg * deg), axisAngle([0, 0, 1], rollDeg * deg));
}

// The camera re-aimed: R_wc turned by the smallest rotation that takes its
// optical axis to the new one, so the image's roll about the axis is kept
// (a zenith-looking lookUpRotation(0, a, roll) becomes
// lookUpRotation(tilt, azimuth, roll)).
export function aimCamera(rig: RigDoc, id: string, tiltDeg: number, azimuthDeg: number): RigDoc {
  const p = cameraPose(rig, id);
  if (!p) throw new Error(`proposal: camera '${id}' has no pose`);
  const from: Vec3 = [p.R_wc[2], p.R_wc[5], p.R_wc[8]];
  const t = tiltDeg * deg;
  const a = azimuthDeg * deg;
  const to: Vec3 = [Math.sin(t) * Math.sin(a), Math.sin(t) * Math.cos(a), Math.cos(t)];
  const k: Vec3 = [from[1] * to[2] - from[2] * to[1], from[2] * to[0] - from[0] * to[2], from[0] * to[1] - from[1] * to[0]];
  const s = Math.hypot(...k);
  const c = from[0] * to[0] + from[1] * to[1] + from[2] * to[2];
  let turn: number[];
  if (s > 1e-12) turn = axisAngle([k[0] / s, k[1] / s, k[2] / s], Math.atan2(s, c));
  else if (c > 0) turn = [1, 0, 0, 0, 1, 0, 0, 0, 1];
  else {
    // opposite: half a turn about any axis perpendicular to `from`
    const q: Vec3 = Math.abs(from[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const d = q[0] * from[0] + q[1] * from[1] + q[2] * from[2];
    const perp: Vec3 = [q[0] - d * from[0], q[1] - d * from[1], q[2] - d * from[2]];
    const n = Math.hypot(...perp);
    turn = axisAngle([perp[0] / n, perp[1] / n, perp[2] / n], Math.PI);
  }
  return withPose(rig, id, { R_wc: mul(turn, p.R_wc), t_wc: p.t_wc });
}

// An id not used by the rig: new1, new2, ...
export function freshId(rig: RigDoc, stem = "new"): string {
  const used = new Set(rig.cameras.map((c) => c.id));
  for (let i = 1; ; ++i) if (!used.has(`${stem}${i}`)) return `${stem}${i}`;
}

// One more camera with the lens of `template` (default the first camera) at
// `pose`; returns the new document and the new camera's id.
export function addCamera(rig: RigDoc, pose: Pose, template?: string): { rig: RigDoc; id: string } {
  const source = rig.cameras.find((c) => c.id === template) ?? rig.cameras[0];
  if (!source) throw new Error("proposal: no camera to copy the lens of");
  const out = cloneRig(rig)!;
  const id = freshId(rig);
  const cam = JSON.parse(JSON.stringify(source)) as Obj;
  cam.id = id;
  cam.pose = { R_wc: pose.R_wc.slice(), t_wc: pose.t_wc.slice() };
  out.cameras.push(cam);
  return { rig: out, id };
}

export function removeCamera(rig: RigDoc, id: string): RigDoc {
  const out = cloneRig(rig)!;
  out.cameras = out.cameras.filter((c) => c.id !== id);
  return out;
}

// The pose of POST /plan's one-more-camera suggestion (docs/planning.md
// "plan.json": position and R_wc in the rig's format); null without one.
export function suggestedPose(plan: unknown): Pose | null {
  if (!isObj(plan) || !isObj(plan.suggestion)) return null;
  const { position, R_wc } = plan.suggestion as { position?: unknown; R_wc?: unknown };
  const nums = (v: unknown, n: number): v is number[] => Array.isArray(v) && v.length === n && v.every((x) => typeof x === "number" && Number.isFinite(x));
  if (!nums(position, 3) || !nums(R_wc, 9)) return null;
  return { R_wc: R_wc.slice(), t_wc: [position[0], position[1], position[2]] };
}

// The mean of the cameras' centres on the plan (the plan's default grid
// centre); [0, 0] without posed cameras.
export function planCentre(rig: RigDoc): [number, number] {
  let n = 0;
  const sum = [0, 0];
  for (const c of rig.cameras) {
    const p = typeof c.id === "string" ? cameraPose(rig, c.id) : null;
    if (!p) continue;
    sum[0] += p.t_wc[0];
    sum[1] += p.t_wc[1];
    ++n;
  }
  return n === 0 ? [0, 0] : [sum[0] / n, sum[1] / n];
}
