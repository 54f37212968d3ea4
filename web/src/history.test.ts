import { describe, expect, it } from "vitest";
import { buildRecording, historyPath, parseRangeInput, recordingAt } from "./history";
import type { Track } from "./model";

const pt = (id: number, t: number): Track => ({ id, t, position: [t, id, 0], velocity: [0, 0, 0], covariance: [], state: "confirmed", class: "unknown", class_score: 1 });

describe("history queries", () => {
  it("builds GET /tracks/history?from=&to=[&id=]", () => {
    expect(historyPath({ from: 10, to: 20.5 })).toBe("/tracks/history?from=10&to=20.5");
    expect(historyPath({ from: -1, to: 0, id: 7, limit: 100 })).toBe("/tracks/history?from=-1&to=0&id=7&limit=100");
  });

  it("rejects unusable ranges with a message for the operator", () => {
    expect(() => historyPath({ from: 5, to: 1 })).toThrow(/after/);
    expect(() => historyPath({ from: NaN, to: 1 })).toThrow(/numbers/);
    expect(() => historyPath({ from: 0, to: 1, id: 1.5 })).toThrow(/integer/);
    expect(() => historyPath({ from: 0, to: 1, limit: 0 })).toThrow(/limit/);
  });

  it("reads absolute, relative and 'now' times from the form", () => {
    expect(parseRangeInput("-60", "now", "", 1000)).toEqual({ from: 940, to: 1000 });
    expect(parseRangeInput("100", "", "3", 1000)).toEqual({ from: 100, to: 1000, id: 3 });
    expect(parseRangeInput("100", "200.5", " ", 1000)).toEqual({ from: 100, to: 200.5 });
    expect(() => parseRangeInput("abc", "now", "", 1000)).toThrow(/from/);
    expect(() => parseRangeInput("", "now", "", 1000)).toThrow(/from/);
    expect(() => parseRangeInput("-10", "-20", "", 1000)).toThrow(/after/);
    expect(() => parseRangeInput("0", "1", "x", 1000)).toThrow(/track id/);
  });
});

describe("playback", () => {
  const points = [pt(1, 3), pt(1, 1), pt(1, 2), pt(2, 2.5), pt(2, 3.5), pt(1, 10)];
  const rec = buildRecording(points);

  it("groups stored points by track, sorted by time", () => {
    expect(rec.from).toBe(1);
    expect(rec.to).toBe(10);
    expect(rec.count).toBe(6);
    expect(rec.byTrack.get(1)!.map((p) => p.t)).toEqual([1, 2, 3, 10]);
    expect(buildRecording([])).toMatchObject({ from: 0, to: 0, count: 0 });
  });

  it("shows the tracks alive at the cursor with their trails up to it", () => {
    const at = recordingAt(rec, 3.2, 1.0, 30);
    expect(at.tracks.map((t) => [t.id, t.t])).toEqual([
      [1, 3],
      [2, 2.5],
    ]);
    expect(at.trails.get(1)!.map((p) => p.t)).toEqual([1, 2, 3]);
    // track 1 has a gap from 3 to 10: hidden once its last point is older than holdS
    expect(recordingAt(rec, 5, 1.0).tracks.map((t) => t.id)).toEqual([]);
    expect(recordingAt(rec, 0.5).tracks).toEqual([]);
    expect(recordingAt(rec, 3.2, 1.0, 1.5).trails.get(1)!.map((p) => p.t)).toEqual([2, 3]);
  });
});
