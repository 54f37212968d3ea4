// What the 3D and plan views draw: one snapshot, live or from playback.
import type { RigCamera } from "../geometry";
import type { CoverageSlice } from "../coverage";
import type { Track, Vec3 } from "../model";
import type { Zone } from "../zones";

export interface SceneData {
  cameras: RigCamera[];
  zones: Zone[];
  tracks: Track[];
  trails: Map<number, Vec3[]>;
  selected: number | null;
  alertedTracks: Set<number>; // tracks with an unacknowledged alert
  points?: Vec3[]; // a static point cloud (the calibration wizard's triangulated lamp spots)
  coverage?: CoverageSlice | null; // the plan view's coverage layer (POST /plan of the layout)
  selectedCamera?: string | null; // the planner's camera being edited (plan view)
  ghosts?: string[]; // cameras drawn dashed: the planner's suggested camera not accepted yet
}

export interface SceneView {
  update(data: SceneData): void;
  resize(): void;
  fit(): void;
  dispose(): void;
}

// Axis-aligned bounds of everything in the scene (metres), with a margin.
export function sceneBounds(d: SceneData): { min: Vec3; max: Vec3 } {
  const min: Vec3 = [Infinity, Infinity, Infinity];
  const max: Vec3 = [-Infinity, -Infinity, -Infinity];
  const add = (p: Vec3) => {
    for (let i = 0; i < 3; ++i) {
      min[i] = Math.min(min[i], p[i]);
      max[i] = Math.max(max[i], p[i]);
    }
  };
  for (const c of d.cameras) if (c.t_wc) add(c.t_wc);
  for (const z of d.zones) {
    if (z.type === "prism") for (const [x, y] of z.polygon) add([x, y, z.zMin]);
    else {
      add([z.center[0] - z.radius, z.center[1] - z.radius, z.zMin]);
      add([z.center[0] + z.radius, z.center[1] + z.radius, z.zMin]);
    }
  }
  for (const t of d.tracks) add(t.position);
  for (const p of d.points ?? []) add(p);
  for (const trail of d.trails.values()) for (const p of trail) add(p);
  if (!Number.isFinite(min[0])) return { min: [-50, -50, 0], max: [50, 50, 50] };
  const span = Math.max(20, max[0] - min[0], max[1] - min[1]);
  const m = span * 0.1;
  return { min: [min[0] - m, min[1] - m, Math.min(0, min[2])], max: [max[0] + m, max[1] + m, max[2] + m] };
}
