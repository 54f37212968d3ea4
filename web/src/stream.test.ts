import { afterEach, beforeEach, describe, expect, it, vi } from "vitest";
import type { Envelope } from "./model";
import { Stream, type StreamState } from "./stream";

// A minimal stand-in for the browser's WebSocket: the test drives it.
class FakeSocket {
  static OPEN = 1;
  static instances: FakeSocket[] = [];
  readyState = 0;
  onopen: (() => void) | null = null;
  onclose: ((ev: { code: number; reason: string }) => void) | null = null;
  onerror: (() => void) | null = null;
  onmessage: ((ev: { data: unknown }) => void) | null = null;
  closed = false;
  constructor(public url: string) {
    FakeSocket.instances.push(this);
  }
  open() {
    this.readyState = 1;
    this.onopen?.();
  }
  message(data: unknown) {
    this.onmessage?.({ data });
  }
  drop(code = 1006) {
    this.readyState = 3;
    this.onclose?.({ code, reason: "" });
  }
  close() {
    this.closed = true;
    this.drop(1000);
  }
}

describe("Stream", () => {
  beforeEach(() => {
    FakeSocket.instances = [];
    vi.useFakeTimers();
    vi.stubGlobal("WebSocket", FakeSocket);
    vi.spyOn(Math, "random").mockReturnValue(0.999999);
  });
  afterEach(() => {
    vi.useRealTimers();
    vi.unstubAllGlobals();
    vi.restoreAllMocks();
  });

  it("delivers parsed envelopes and reconnects with growing delays", () => {
    const got: Envelope[] = [];
    const states: StreamState["state"][] = [];
    const s = new Stream(() => "ws://x/api/v1/stream?access_token=t", (e) => got.push(e), (st) => states.push(st.state));
    s.start();
    expect(FakeSocket.instances.length).toBe(1);
    const a = FakeSocket.instances[0];
    a.open();
    a.message('{"type":"health","status":"ok","engine":"none","cameras":[],"fps":0,"stages":[],"warnings":[]}');
    a.message("garbage");
    expect(got.map((e) => e.type)).toEqual(["health", "invalid"]);
    expect(s.invalid).toBe(1);

    a.drop();
    expect(states[states.length - 1]).toBe("waiting");
    vi.advanceTimersByTime(499);
    expect(FakeSocket.instances.length).toBe(1);
    vi.advanceTimersByTime(2);
    expect(FakeSocket.instances.length).toBe(2); // after ~500 ms
    FakeSocket.instances[1].drop(); // failed attempt: next delay ~1 s
    vi.advanceTimersByTime(990);
    expect(FakeSocket.instances.length).toBe(2);
    vi.advanceTimersByTime(20);
    expect(FakeSocket.instances.length).toBe(3);
    FakeSocket.instances[2].open(); // success resets the backoff
    FakeSocket.instances[2].drop();
    vi.advanceTimersByTime(501);
    expect(FakeSocket.instances.length).toBe(4);
    s.stop();
    vi.advanceTimersByTime(60000);
    expect(FakeSocket.instances.length).toBe(4);
    expect(states[states.length - 1]).toBe("idle");
  });

  it("closes a connection that went silent and a handler error does not kill it", () => {
    const s = new Stream(
      () => "ws://x",
      () => {
        throw new Error("view bug");
      },
      () => {},
      3000,
    );
    const warn = vi.spyOn(console, "warn").mockImplementation(() => {});
    s.start();
    const a = FakeSocket.instances[0];
    a.open();
    a.message('{"type":"tracks","t":1,"tracks":[]}');
    expect(warn).toHaveBeenCalledTimes(1);
    expect(a.closed).toBe(false);
    vi.advanceTimersByTime(4100); // > 3 s of silence
    expect(a.closed).toBe(true);
    s.stop();
  });
});
