import { describe, expect, it } from "vitest";
import { parseEnvelope } from "./model";
import { fmtMetres, isGuiding, parseRecovery, RecoveryParseError, recoveryControls, type RecoveryStatus } from "./recovery_model";

// A status as the server sends it (docs/openapi.yaml RecoveryStatus).
const wire = {
  available: true,
  may_command: true,
  t: 12.5,
  armed: true,
  track_id: 4,
  track_usable: true,
  phase: "idle",
  reason: "armed on track 4",
  position: [11.5, 10.0, 5.0],
  pad: [8.5, 8.0, 0.0],
  distance_horizontal_m: 3.6056,
  distance_vertical_m: 5.0,
  command: { velocity: [0, 0, 0], yaw_rate_rps: 0, land_sent: false },
  vehicle: "simulated",
  heartbeat_age_s: 0,
};

const status = (over: Partial<RecoveryStatus>): RecoveryStatus => ({ ...parseRecovery(wire), ...over });

describe("parseRecovery", () => {
  it("reads every field, absent ones as null", () => {
    const s = parseRecovery(wire);
    expect(s.trackId).toBe(4);
    expect(s.phase).toBe("idle");
    expect(s.distanceHorizontal).toBeCloseTo(3.6056, 6);
    expect(s.pad).toEqual([8.5, 8, 0]);
    expect(s.mayCommand).toBe(true);
    const bare = parseRecovery({ available: false, t: 0, armed: false, track_usable: false, phase: "idle", reason: "", pad: [0, 0, 0], command: {}, vehicle: "" });
    expect(bare.trackId).toBeNull();
    expect(bare.position).toBeNull();
    expect(bare.distanceVertical).toBeNull();
    expect(bare.heartbeatAge).toBeNull();
    expect(bare.mayCommand).toBe(false);
    expect(bare.command.velocity).toEqual([0, 0, 0]);
  });
  it("rejects an unknown phase or a missing pad", () => {
    expect(() => parseRecovery({ ...wire, phase: "cruise" })).toThrow(RecoveryParseError);
    expect(() => parseRecovery({ ...wire, pad: [1, 2] })).toThrow(/pad/);
    expect(() => parseRecovery([])).toThrow(/object/);
  });
  it("is a stream envelope of type recovery", () => {
    const env = parseEnvelope(JSON.stringify({ ...wire, type: "recovery", phase: "descend" }));
    expect(env.type).toBe("recovery");
    if (env.type === "recovery") expect(env.data.phase).toBe("descend");
    expect(parseEnvelope(JSON.stringify({ ...wire, type: "recovery", phase: 3 })).type).toBe("invalid");
  });
});

describe("recoveryControls", () => {
  it("disables everything for a viewer token or a site without a vehicle", () => {
    const viewer = recoveryControls(status({ mayCommand: false }), 4, true);
    expect([viewer.arm, viewer.start, viewer.abort]).toEqual([false, false, false]);
    expect(viewer.hint).toMatch(/operator or admin/);
    const none = recoveryControls(status({ available: false }), 4, true);
    expect([none.arm, none.start, none.abort]).toEqual([false, false, false]);
    expect(recoveryControls(null, 4, true).arm).toBe(false);
  });
  it("arms a live picked track, starts when armed on a usable track, aborts while guiding", () => {
    const idle = status({ armed: false, trackId: null });
    expect(recoveryControls(idle, null, false)).toMatchObject({ arm: false, start: false, abort: false });
    expect(recoveryControls(idle, 7, true)).toMatchObject({ arm: true, start: false, abort: false, hint: "arm track T7" });
    expect(recoveryControls(idle, 7, false)).toMatchObject({ arm: false, hint: "track T7 is gone" });
    expect(recoveryControls(status({}), 4, true)).toMatchObject({ arm: true, start: true, abort: true });
    expect(recoveryControls(status({ trackUsable: false, reason: "track stale" }), 4, true)).toMatchObject({ start: false, abort: true });
    for (const phase of ["align", "approach", "descend", "land", "hold"] as const) {
      expect(isGuiding(phase)).toBe(true);
      expect(recoveryControls(status({ phase }), 4, true)).toMatchObject({ arm: false, start: false, abort: true });
    }
    for (const phase of ["landed", "abort"] as const) {
      expect(isGuiding(phase)).toBe(false);
      // after a landing or an abort: arm again (afresh) or disarm; no start
      expect(recoveryControls(status({ phase }), 4, true)).toMatchObject({ arm: true, start: false, abort: true });
    }
  });
  it("formats distances", () => {
    expect(fmtMetres(null)).toBe("–");
    expect(fmtMetres(3.14159)).toBe("3.14 m");
  });
});
