// Per-track trails for the 3D/plan view: a bounded history of positions per
// track id, fed with every tracks frame (the complete live list, not a delta).
import type { Track, Vec3 } from "./model";

export interface TrailPoint {
  t: number;
  p: Vec3;
}

export interface TrailOptions {
  maxAgeS: number; // points older than (newest t - maxAgeS) are dropped
  maxPoints: number; // per track
  forgetAfterS: number; // a track absent from frames for longer is removed
}

export const defaultTrailOptions: TrailOptions = { maxAgeS: 30, maxPoints: 600, forgetAfterS: 10 };

export class TrailBuffer {
  private trails = new Map<number, TrailPoint[]>();
  private lastSeen = new Map<number, number>();
  private newestT = -Infinity;

  constructor(private readonly options: TrailOptions = defaultTrailOptions) {}

  // Adds one frame's tracks. Points that go back in time for a track (a
  // replayed or reordered frame) are ignored; a jump of the clock backwards
  // by more than maxAgeS (a restarted source) clears everything.
  push(t: number, tracks: Track[]): void {
    if (t < this.newestT - this.options.maxAgeS) this.clear();
    this.newestT = Math.max(this.newestT, t);
    for (const track of tracks) {
      const pt = Number.isFinite(track.t) && track.t !== 0 ? track.t : t;
      let trail = this.trails.get(track.id);
      if (!trail) {
        trail = [];
        this.trails.set(track.id, trail);
      }
      const last = trail[trail.length - 1];
      if (last && pt <= last.t) continue;
      trail.push({ t: pt, p: [track.position[0], track.position[1], track.position[2]] });
      this.lastSeen.set(track.id, t);
    }
    this.prune();
  }

  private prune(): void {
    const oldest = this.newestT - this.options.maxAgeS;
    for (const [id, trail] of this.trails) {
      const seen = this.lastSeen.get(id) ?? -Infinity;
      if (seen < this.newestT - this.options.forgetAfterS) {
        this.trails.delete(id);
        this.lastSeen.delete(id);
        continue;
      }
      let drop = 0;
      while (drop < trail.length && trail[drop].t < oldest) ++drop;
      drop = Math.max(drop, trail.length - this.options.maxPoints);
      if (drop > 0) trail.splice(0, drop);
    }
  }

  get(id: number): readonly TrailPoint[] {
    return this.trails.get(id) ?? [];
  }

  ids(): number[] {
    return [...this.trails.keys()].sort((a, b) => a - b);
  }

  clear(): void {
    this.trails.clear();
    this.lastSeen.clear();
    this.newestT = -Infinity;
  }
}
