import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { DebouncedRequest } from "./debounced_request";

// A request that answers when the test says so; each run records the state
// it read (the layout at the time) and its signal.
function fakeRun() {
  const runs: { signal: AbortSignal; resolve: (v: number) => void; state: number }[] = [];
  let state = 0;
  return {
    runs,
    setState: (s: number) => (state = s),
    run: (signal: AbortSignal) =>
      new Promise<number>((resolve, reject) => {
        runs.push({ signal, resolve, state });
        signal.addEventListener("abort", () => reject(new Error("aborted")));
      }),
  };
}

const timers = { setTimeout: (fn: () => void, ms: number) => setTimeout(fn, ms), clearTimeout: (h: unknown) => clearTimeout(h as number), now: () => Date.now() };

describe("debounced request", () => {
  beforeEach(() => vi.useFakeTimers());
  afterEach(() => vi.useRealTimers());

  it("runs once after the asks stop", async () => {
    const f = fakeRun();
    const got: number[] = [];
    const d = new DebouncedRequest(f.run, (v) => got.push(v), 100, 10_000, timers);
    for (let i = 0; i < 5; ++i) {
      d.ask();
      await vi.advanceTimersByTimeAsync(50);
    }
    expect(d.runs).toBe(0);
    await vi.advanceTimersByTimeAsync(60);
    expect(d.runs).toBe(1);
    expect(d.busy).toBe(true);
    f.runs[0].resolve(7);
    await vi.advanceTimersByTimeAsync(0);
    expect(got).toEqual([7]);
    expect(d.busy).toBe(false);
  });

  it("follows a long drag: a run every maxWait, one in flight, then the newest state", async () => {
    const f = fakeRun();
    const got: number[] = [];
    const d = new DebouncedRequest(f.run, (v) => got.push(v), 100, 300, timers);
    // a pointer move every 16 ms for a second; the server answers in 500 ms
    for (let t = 0; t < 1000; t += 16) {
      f.setState(t);
      d.ask();
      if (t === 800) f.runs[0].resolve(f.runs[0].state);
      await vi.advanceTimersByTimeAsync(16);
    }
    // the first run at ~300 ms; the asks due at ~600 and ~900 ms wait for it;
    // when it answers (at 800 ms) one run starts with the state of then
    expect(f.runs.map((r) => r.state)).toEqual([288, 800]);
    expect(got).toEqual([288]);
    expect(f.runs.every((r) => !r.signal.aborted)).toBe(true);
    // the drag ends (a flush on pointer up): the newest state runs after the one in flight
    d.flush();
    expect(d.runs).toBe(2);
    expect(d.busy).toBe(true);
    f.runs[1].resolve(800);
    await vi.advanceTimersByTimeAsync(0);
    expect(f.runs.map((r) => r.state)).toEqual([288, 800, 992]);
    expect(d.busy).toBe(true); // busy while the queued run goes, even as the older answer is delivered
    f.runs[2].resolve(992);
    await vi.advanceTimersByTimeAsync(200);
    expect(got).toEqual([288, 800, 992]);
    expect(d.runs).toBe(3);
    expect(d.busy).toBe(false);
  });

  it("restart aborts the obsolete answer; cancel delivers nothing", async () => {
    const f = fakeRun();
    const got: number[] = [];
    const d = new DebouncedRequest(f.run, (v) => got.push(v), 100, 300, timers);
    f.setState(1);
    d.flush();
    f.setState(2);
    d.restart(); // e.g. another altitude
    expect(f.runs.map((r) => [r.state, r.signal.aborted])).toEqual([[1, true], [2, false]]);
    f.runs[0].resolve(1); // too late: dropped
    f.runs[1].resolve(2);
    await vi.advanceTimersByTimeAsync(0);
    expect(got).toEqual([2]);
    d.ask();
    await vi.advanceTimersByTimeAsync(150);
    d.cancel();
    expect(f.runs[2].signal.aborted).toBe(true);
    f.runs[2].resolve(3);
    await vi.advanceTimersByTimeAsync(500);
    expect(got).toEqual([2]);
    expect([d.runs, d.aborted, d.busy]).toEqual([3, 2, false]);
  });
});
