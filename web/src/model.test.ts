import { describe, expect, it } from "vitest";
import { parseAlertList, parseEnvelope, parseTrackList } from "./model";

// Messages exactly as server/http/hub.cc and server/http/event_json.cc build them.
const tracksMsg = JSON.stringify({
  type: "tracks",
  t: 12.5,
  frame: 250,
  seq: 7,
  tracks: [
    { id: 3, t: 12.5, position: [1, 2, 30], velocity: [0.5, 0, -0.1], covariance: [1, 0, 0, 0, 2, 0, 0, 0, 3], state: "confirmed", class: "drone", class_score: 0.875 },
    { id: 4, t: 12.5, position: [-5, 8, 41], velocity: [0, 0, 0], covariance: [1, 0, 0, 0, 1, 0, 0, 0, 1], state: "coasting" },
  ],
});

describe("parseEnvelope", () => {
  it("parses a tracks frame", () => {
    const e = parseEnvelope(tracksMsg);
    expect(e.type).toBe("tracks");
    if (e.type !== "tracks") return;
    expect(e.data.frame).toBe(250);
    expect(e.data.seq).toBe(7);
    expect(e.data.tracks.map((t) => t.id)).toEqual([3, 4]);
    expect(e.data.tracks[0].position).toEqual([1, 2, 30]);
    expect(e.data.tracks[0].covariance[8]).toBe(3);
    expect(e.data.tracks[1].state).toBe("coasting");
    expect(e.data.tracks[0].class).toBe("drone");
    expect(e.data.tracks[0].class_score).toBe(0.875);
    // A track object without the class fields (an older server): unknown, 1.
    expect(e.data.tracks[1].class).toBe("unknown");
    expect(e.data.tracks[1].class_score).toBe(1);
  });

  it("parses an alert with and without acknowledgement", () => {
    const open = parseEnvelope('{"type":"alert","id":5,"t":3.5,"kind":"zone_entry","track_id":3,"zone":"runway","message":"m","acknowledged":false}');
    expect(open).toEqual({ type: "alert", data: { id: 5, t: 3.5, kind: "zone_entry", track_id: 3, zone: "runway", message: "m", acknowledged: false } });
    const acked = parseEnvelope('{"type":"alert","id":5,"t":3.5,"kind":"loiter","track_id":3,"zone":"z","message":"","acknowledged":true,"acknowledged_by":"token 2 (ops)","acknowledged_at":1700000000.5}');
    expect(acked.type === "alert" && acked.data.acknowledged_by).toBe("token 2 (ops)");
    expect(acked.type === "alert" && acked.data.acknowledged_at).toBe(1700000000.5);
  });

  it("parses a zones message as Hub::BroadcastZones sends it", () => {
    const e = parseEnvelope(
      JSON.stringify({
        type: "zones",
        zones: [
          { id: "tower", type: "cylinder", center: [5, -17.5], radius: 8, z_min: 0, z_max: 80 },
          { id: "field", type: "prism", polygon: [[0, 0], [10, 0], [10, 10]], z_min: 0, z_max: 60 },
        ],
      }),
    );
    expect(e.type).toBe("zones");
    if (e.type !== "zones") return;
    expect(e.data).toEqual([
      { id: "tower", type: "cylinder", center: [5, -17.5], radius: 8, zMin: 0, zMax: 80 },
      { id: "field", type: "prism", polygon: [[0, 0], [10, 0], [10, 10]], zMin: 0, zMax: 60 },
    ]);
    expect(parseEnvelope('{"type":"zones","zones":[]}')).toEqual({ type: "zones", data: [] });
    expect(parseEnvelope('{"type":"zones"}').type).toBe("invalid");
  });

  it("parses health as Hub::Health builds it", () => {
    const e = parseEnvelope(
      JSON.stringify({
        type: "health",
        status: "warning",
        engine: "running",
        t: 9,
        cameras: [{ id: "cam1", state: "ok", fps: 24.5, drops: 3, last_frame_age_s: 0.04 }],
        fps: 24,
        stages: [{ stage: "detect", mean_ms: 9.1, p99_ms: 14 }],
        warnings: ["disk: only 12 MiB free where the database lives", 7],
        clients: 2,
        store: { queued_points: 0 },
      }),
    );
    expect(e.type).toBe("health");
    if (e.type !== "health") return;
    expect(e.data.cameras[0]).toEqual({ id: "cam1", state: "ok", fps: 24.5, drops: 3, last_frame_age_s: 0.04 });
    expect(e.data.stages[0].p99_ms).toBe(14);
    expect(e.data.warnings).toEqual(["disk: only 12 MiB free where the database lives"]);
    expect(e.data.clients).toBe(2);
  });

  it("health with no engine yet (engine none, empty lists)", () => {
    const e = parseEnvelope('{"type":"health","status":"ok","engine":"none","cameras":[],"fps":0,"stages":[],"warnings":[],"clients":0}');
    expect(e.type === "health" && e.data.engine).toBe("none");
    expect(e.type === "health" && e.data.t).toBeUndefined();
  });

  it("clamps calibration progress to 0..1", () => {
    const e = parseEnvelope('{"type":"calibration","t":1,"stage":"bundle_adjustment","progress":1.7,"message":"x"}');
    expect(e.type === "calibration" && e.data.progress).toBe(1);
  });

  it("parses candidates and drops malformed ones", () => {
    const e = parseEnvelope('{"type":"candidates","t":1,"frame":2,"cameras":[{"camera":"cam1","candidates":[{"x":1,"y":2,"w":3,"h":4,"point":0,"track_id":9},{"x":"bad","y":1},{"x":5,"y":6,"point":1}]}]}');
    expect(e.type).toBe("candidates");
    if (e.type !== "candidates") return;
    expect(e.data.cameras[0].candidates).toEqual([
      { x: 1, y: 2, w: 3, h: 4, point: 0, track_id: 9 },
      { x: 5, y: 6, point: 1 },
    ]);
  });

  it("reports unknown types and invalid messages without throwing", () => {
    expect(parseEnvelope('{"type":"weather","rain":1}')).toEqual({ type: "unknown", messageType: "weather" });
    expect(parseEnvelope("not json").type).toBe("invalid");
    expect(parseEnvelope("[1,2]").type).toBe("invalid");
    expect(parseEnvelope('{"no":"type"}').type).toBe("invalid");
    const bad = parseEnvelope('{"type":"tracks","tracks":[{"id":1,"position":[1,2]}]}');
    expect(bad.type).toBe("invalid");
    expect(bad.type === "invalid" && bad.error).toMatch(/position/);
    expect(parseEnvelope('{"type":"tracks"}').type).toBe("invalid");
    expect(parseEnvelope('{"type":"alert","id":"x"}').type).toBe("invalid");
  });

  it("defaults missing velocity and ignores a covariance of the wrong size", () => {
    const e = parseEnvelope('{"type":"tracks","t":1,"tracks":[{"id":1,"position":[0,0,1],"covariance":[1,2]}]}');
    expect(e.type === "tracks" && e.data.tracks[0].velocity).toEqual([0, 0, 0]);
    expect(e.type === "tracks" && e.data.tracks[0].covariance).toEqual([]);
  });
});

describe("REST lists", () => {
  it("skips rows that do not parse and counts them", () => {
    const r = parseTrackList([{ id: 1, t: 1, position: [0, 0, 0] }, { id: 2 }, "x"]);
    expect(r.tracks.map((t) => t.id)).toEqual([1]);
    expect(r.skipped).toBe(2);
    expect(() => parseTrackList({})).toThrow();
    expect(parseAlertList([{ id: 1 }, { id: "no" }]).map((a) => a.id)).toEqual([1]);
  });
});
