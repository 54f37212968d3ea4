import { describe, expect, it } from "vitest";
import type { Track } from "./model";
import { TrailBuffer } from "./trails";

const tr = (id: number, t: number, x: number): Track => ({ id, t, position: [x, 0, 10], velocity: [1, 0, 0], covariance: [], state: "confirmed", class: "unknown", class_score: 1 });

describe("TrailBuffer", () => {
  it("keeps each track's positions in time order", () => {
    const b = new TrailBuffer({ maxAgeS: 100, maxPoints: 100, forgetAfterS: 100 });
    for (let i = 0; i < 10; ++i) b.push(i, [tr(1, i, i), tr(2, i, -i)]);
    expect(b.ids()).toEqual([1, 2]);
    expect(b.get(1).map((p) => p.p[0])).toEqual([0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
    expect(b.get(2).map((p) => p.t)).toEqual([0, 1, 2, 3, 4, 5, 6, 7, 8, 9]);
  });

  it("drops points older than maxAgeS and keeps at most maxPoints", () => {
    const b = new TrailBuffer({ maxAgeS: 5, maxPoints: 1000, forgetAfterS: 100 });
    for (let i = 0; i <= 20; ++i) b.push(i * 0.5, [tr(1, i * 0.5, i)]);
    const ts = b.get(1).map((p) => p.t);
    expect(ts[0]).toBe(5); // newest 10, oldest kept 10 - 5
    expect(ts[ts.length - 1]).toBe(10);
    const c = new TrailBuffer({ maxAgeS: 1000, maxPoints: 3, forgetAfterS: 100 });
    for (let i = 0; i < 10; ++i) c.push(i, [tr(1, i, i)]);
    expect(c.get(1).map((p) => p.t)).toEqual([7, 8, 9]);
  });

  it("forgets tracks that left the frames", () => {
    const b = new TrailBuffer({ maxAgeS: 100, maxPoints: 100, forgetAfterS: 2 });
    b.push(0, [tr(1, 0, 0), tr(2, 0, 0)]);
    b.push(1, [tr(2, 1, 1)]);
    b.push(2, [tr(2, 2, 2)]);
    expect(b.ids()).toEqual([1, 2]); // track 1 last seen at 0: exactly 2 s ago
    b.push(3, [tr(2, 3, 3)]);
    expect(b.ids()).toEqual([2]);
    expect(b.get(1)).toEqual([]);
  });

  it("ignores repeated or older frames of a track; a clock restart clears", () => {
    const b = new TrailBuffer({ maxAgeS: 10, maxPoints: 100, forgetAfterS: 100 });
    b.push(5, [tr(1, 5, 5)]);
    b.push(5, [tr(1, 5, 99)]);
    b.push(4, [tr(1, 4, 98)]);
    expect(b.get(1).map((p) => p.p[0])).toEqual([5]);
    b.push(100, [tr(1, 100, 1)]);
    b.push(1, [tr(3, 1, 1)]); // source restarted: far back in time
    expect(b.ids()).toEqual([3]);
  });
});
