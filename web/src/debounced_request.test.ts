import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import { DebouncedRequest } from "./debounced_request";

// A request that answers when the test says so, recording its signals.
function fakeRun() {
  const pending: { signal: AbortSignal; resolve: (v: number) => void; state: number }[] = [];
  let state = 0;
  return {
    pending,
    setState: (s: number) => (state = s),
    run: (signal: AbortSignal) =>
      new Promise<number>((resolve, reject) => {
        const entry = { signal, resolve, state };
        pending.push(entry);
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
    f.pending[0].resolve(7);
    await vi.advanceTimersByTimeAsync(0);
    expect(got).toEqual([7]);
    expect(d.busy).toBe(false);
  });

  it("runs at least every maxWait during a long drag, aborting the run in flight", async () => {
    const f = fakeRun();
    const got: number[] = [];
    const d = new DebouncedRequest(f.run, (v) => got.push(v), 100, 300, timers);
    // a pointer move every 16 ms for a second
    for (let t = 0; t < 1000; t += 16) {
      f.setState(t);
      d.ask();
      await vi.advanceTimersByTimeAsync(16);
    }
    // runs at ~300, ~600, ~900 ms; each newer one aborted the one before
    expect(d.runs).toBe(3);
    expect(f.pending.map((p) => p.signal.aborted)).toEqual([true, true, false]);
    expect(d.aborted).toBe(2);
    // an aborted run's late answer is not delivered; only the newest is
    f.pending[0].resolve(1);
    f.pending[2].resolve(3);
    await vi.advanceTimersByTimeAsync(0);
    expect(got).toEqual([3]);
    // the drag ends: one more run after the delay
    await vi.advanceTimersByTimeAsync(100);
    expect(d.runs).toBe(4);
  });

  it("flush runs now, cancel delivers nothing", async () => {
    const f = fakeRun();
    const got: number[] = [];
    const d = new DebouncedRequest(f.run, (v) => got.push(v), 100, 300, timers);
    d.ask();
    void d.flush();
    expect(d.runs).toBe(1);
    await vi.advanceTimersByTimeAsync(500);
    expect(d.runs).toBe(1); // the pending ask was folded into the flush
    d.cancel();
    expect(f.pending[0].signal.aborted).toBe(true);
    f.pending[0].resolve(5);
    await vi.advanceTimersByTimeAsync(0);
    expect(got).toEqual([]);
    expect(d.busy).toBe(false);
  });
});
