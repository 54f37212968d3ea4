import { describe, expect, it } from "vitest";
import { c2OutputState, parseHealth } from "./model";

// /health's "c2" section as server/app/c2_outputs.cc writes it.
const HEALTH = {
  status: "ok",
  engine: "running",
  fps: 15,
  cameras: [],
  stages: [],
  warnings: [],
  c2: [
    { kind: "cot", transport: "udp", address: "239.2.3.1:6969", connected: true, frames: 90, sent: 270, lost: 0, dropped_frames: 0, last_error: "", epoch: "2026-12-24T08:00:00.000Z" },
    { kind: "sapient", transport: "tcp", address: "10.0.0.5:5020", connected: true, session: "registered", frames: 90, sent: 300, lost: 12, dropped_frames: 0, last_error: "connect: Connection refused", epoch: null },
    { kind: "sapient", transport: "tcp", address: "10.0.0.6:5020", connected: true, session: "awaiting registration ack", frames: 3, sent: 1, lost: 9, dropped_frames: 0, last_error: "" },
    { kind: "cot", transport: "tcp", address: "10.0.0.7:8087", connected: false, frames: 5, sent: 0, lost: 15, dropped_frames: 2, last_error: "connect: timeout" },
  ],
};

describe("C2 outputs in the health", () => {
  it("reads every output with its counters", () => {
    const h = parseHealth(HEALTH);
    expect(h.c2).toHaveLength(4);
    expect(h.c2?.[1]).toMatchObject({ kind: "sapient", session: "registered", sent: 300, lost: 12, dropped_frames: 0 });
    expect(h.c2?.[3]).toMatchObject({ connected: false, dropped_frames: 2, last_error: "connect: timeout" });
    expect(h.c2?.[0].session).toBeUndefined();
  });
  it("says whether the receiver gets the messages", () => {
    const h = parseHealth(HEALTH);
    expect(h.c2?.map(c2OutputState)).toEqual([
      { text: "connected", bad: false },
      { text: "registered", bad: false },
      { text: "awaiting registration ack", bad: true },
      { text: "down", bad: true },
    ]);
  });
  it("a site without C2 outputs has none", () => {
    expect(parseHealth({ ...HEALTH, c2: undefined }).c2).toBeUndefined();
  });
});

describe("a scaled-out site's edge nodes in the health", () => {
  // /health's "nodes" and "split_latency" as server/http/hub.cc writes them.
  const SCALED = {
    ...HEALTH,
    c2: undefined,
    nodes: [
      { id: "e1", state: "online", clock_offset_ms: 0.25, messages: 1200, rejected: 3, cameras: ["cam1", "cam2"] },
      { id: "e2", state: "lost", clock_offset_ms: -0.5, messages: 600, rejected: 0, cameras: ["cam3"] },
    ],
    split_latency: { sets: 900, p50_ms: 0.75, p99_ms: 4.5, max_ms: 9.25 },
  };
  it("reads every node and the split's latency", () => {
    const h = parseHealth(SCALED);
    expect(h.nodes).toHaveLength(2);
    expect(h.nodes?.[0]).toEqual(SCALED.nodes[0]);
    expect(h.nodes?.[1]).toMatchObject({ id: "e2", state: "lost", cameras: ["cam3"] });
    expect(h.split_latency).toEqual({ sets: 900, p50_ms: 0.75, p99_ms: 4.5, max_ms: 9.25 });
  });
  it("a site without nodes has neither", () => {
    const h = parseHealth(HEALTH);
    expect(h.nodes).toBeUndefined();
    expect(h.split_latency).toBeUndefined();
  });
});
