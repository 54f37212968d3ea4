import { describe, expect, it } from "vitest";
import {
  classHistoryText,
  evidenceByCamera,
  exportFileName,
  groupAlerts,
  IncidentList,
  parseIncident,
  parseIncidentDetails,
  trackIdsText,
  parseIncidentList,
  pathPositionAt,
  withAccessToken,
  type Incident,
} from "./incidents";
import { parseAlert, parseEnvelope, type Alert } from "./model";

// An incident as GET /incidents lists it (docs/openapi.yaml Incident).
const wire = (id: number, extra: Record<string, unknown> = {}) => ({
  id,
  track_id: 3,
  first_t: 10,
  last_t: 14.5,
  created_at: 1.7e9,
  alert_count: 2,
  media_count: 12,
  media_bytes: 700000,
  acknowledged: false,
  notes: "",
  exported: false,
  thumbnail: `/api/v1/incidents/${id}/media/1`,
  ...extra,
});

const alert = (id: number, t: number, incident?: number, acknowledged = false): Alert =>
  parseAlert({ id, t, kind: "zone_entry", track_id: 3, zone: "tower", message: "", acknowledged, incident_id: incident });

describe("incident parsing", () => {
  it("reads the list item, optional fields only when present", () => {
    const i = parseIncident(wire(7, { acknowledged: true, acknowledged_by: "token 2 (op)", acknowledged_at: 5 }));
    expect(i).toMatchObject({ id: 7, track_id: 3, alert_count: 2, media_count: 12, acknowledged: true, acknowledged_by: "token 2 (op)" });
    expect(i.thumbnail).toBe("/api/v1/incidents/7/media/1");
    const bare = parseIncident({ id: 8 });
    expect(bare.thumbnail).toBeUndefined();
    expect(bare.acknowledged).toBe(false);
    expect(bare.notes).toBe("");
    expect(() => parseIncident({ id: "8" })).toThrow(/integer/);
    expect(parseIncidentList([wire(1), null, { id: 2.5 }, wire(2)]).map((x) => x.id)).toEqual([1, 2]);
  });

  it("reads the details: alerts with their incident, media, path, class history, role", () => {
    const d = parseIncidentDetails({
      ...wire(4),
      may_edit: true,
      alerts: [{ id: 9, t: 10, kind: "loiter", track_id: 3, zone: "z", message: "m", acknowledged: false, incident_id: 4 }, "junk"],
      media: [
        { id: 2, camera: "cam2", kind: "clip", content_type: "video/webm", url: "/api/v1/incidents/4/media/2", t: 10, duration_s: 4.5, frames: 9, width: 320, height: 320 },
        { id: 3, camera: "cam1" }, // no url: skipped
      ],
      path: [{ t: 9, position: [1, 2, 3] }, { t: 10, position: [1, 2] }, { t: 11, position: [3, 4, 5] }],
      class_history: [{ t: 9, class: "unknown", class_score: 1 }, { t: 10.5, class: "drone", class_score: 0.87 }, { t: 12, class: "weird" }],
    });
    expect(d.alerts).toHaveLength(1);
    expect(d.alerts[0].incident_id).toBe(4);
    expect(d.media.map((m) => [m.camera, m.kind, m.frames])).toEqual([["cam2", "clip", 9]]);
    expect(d.path.map((p) => p.t)).toEqual([9, 11]); // the two-number position dropped
    expect(d.class_history.map((c) => c.class)).toEqual(["unknown", "drone", "unknown"]);
    expect(d.may_edit).toBe(true);
    expect(d.may_delete).toBe(false); // absent: not allowed
  });

  it("reads a swarm's tracks: ids, each one's path and class history; an older server's as one track", () => {
    const d = parseIncidentDetails({
      ...wire(6),
      track_ids: [3, 5, "x"],
      path: [{ t: 9, position: [1, 2, 3] }],
      tracks: [
        { track_id: 3, path: [{ t: 9, position: [1, 2, 3] }], class_history: [{ t: 9, class: "drone", class_score: 0.9 }] },
        { track_id: 5, path: [{ t: 9, position: [7, 8, 9] }, { t: 10, position: [8, 8, 9] }], class_history: [] },
        { path: [] }, // no track id: skipped
      ],
    });
    expect(d.track_ids).toEqual([3, 5]);
    expect(trackIdsText(d)).toBe("T3, T5");
    expect(d.tracks.map((t) => [t.track_id, t.path.length])).toEqual([[3, 1], [5, 2]]);
    expect(d.tracks[0].class_history[0].class).toBe("drone");
    const old = parseIncidentDetails({ ...wire(6), path: [{ t: 9, position: [1, 2, 3] }] });
    expect(old.track_ids).toEqual([3]);
    expect(old.tracks).toEqual([{ track_id: 3, path: [{ t: 9, position: [1, 2, 3] }], class_history: [] }]);
  });

  it("parses the incident stream message, refuses bad ones without throwing", () => {
    const created = parseEnvelope(JSON.stringify({ type: "incident", event: "created", id: 5, incident: wire(5) }));
    expect(created.type).toBe("incident");
    if (created.type === "incident") {
      expect(created.data.event).toBe("created");
      expect(created.data.incident?.media_count).toBe(12);
    }
    const deleted = parseEnvelope(JSON.stringify({ type: "incident", event: "deleted", id: 5 }));
    expect(deleted).toEqual({ type: "incident", data: { event: "deleted", id: 5 } });
    expect(parseEnvelope(JSON.stringify({ type: "incident", event: "exploded", id: 5 })).type).toBe("invalid");
    expect(parseEnvelope(JSON.stringify({ type: "incident", event: "updated", id: 5 })).type).toBe("invalid"); // no body
    expect(parseEnvelope(JSON.stringify({ type: "incident", event: "updated", id: 5, incident: wire(6) })).type).toBe("invalid");
  });

  it("alerts carry their incident id", () => {
    expect(alert(1, 0, 4).incident_id).toBe(4);
    expect(alert(1, 0).incident_id).toBeUndefined();
    expect(parseAlert({ id: 1, incident_id: "4" }).incident_id).toBeUndefined();
  });
});

describe("IncidentList", () => {
  it("is kept current by the stream: created, updated, deleted", () => {
    const list = new IncidentList();
    list.replaceAll([parseIncident(wire(1)), parseIncident(wire(2, { last_t: 30 }))]);
    expect(list.apply({ event: "created", id: 3, incident: parseIncident(wire(3, { last_t: 20, media_count: 0 })) })).toBe(true);
    expect(list.size).toBe(3);
    // The same state again changes nothing (a reconnect, a repeated message).
    expect(list.apply({ event: "updated", id: 3, incident: parseIncident(wire(3, { last_t: 20, media_count: 0 })) })).toBe(false);
    expect(list.apply({ event: "updated", id: 3, incident: parseIncident(wire(3, { last_t: 20, media_count: 12 })) })).toBe(true);
    expect(list.get(3)?.media_count).toBe(12);
    expect(list.apply({ event: "updated", id: 1, incident: parseIncident(wire(1, { acknowledged: true })) })).toBe(true);
    // Open first, newest activity first; then the acknowledged.
    expect(list.sorted().map((i) => i.id)).toEqual([2, 3, 1]);
    expect(list.sorted("open").map((i) => i.id)).toEqual([2, 3]);
    expect(list.sorted("acknowledged").map((i) => i.id)).toEqual([1]);
    expect(list.apply({ event: "deleted", id: 2 })).toBe(true);
    expect(list.apply({ event: "deleted", id: 2 })).toBe(false);
    expect(list.sorted().map((i) => i.id)).toEqual([3, 1]);
  });
});

describe("the alert list grouped per incident", () => {
  const incidents = new IncidentList();
  const i4: Incident = parseIncident(wire(4));
  incidents.replaceAll([i4]);

  it("puts the alerts of one incident into one group, newest first", () => {
    const groups = groupAlerts([alert(1, 10, 4), alert(2, 5, 5, true), alert(3, 14, 4, true), alert(4, 12, 4)], incidents);
    expect(groups.map((g) => g.key)).toEqual(["incident-4", "incident-5"]);
    expect(groups[0].alerts.map((a) => a.id)).toEqual([3, 4, 1]);
    expect(groups[0].open).toBe(2);
    expect(groups[0].lastT).toBe(14);
    expect(groups[0].incident).toBe(i4);
    expect(groups[1].incident).toBeUndefined(); // not loaded (yet): the group still shows
    expect(groups[1].open).toBe(0);
  });

  it("orders groups with open alerts first, then by their newest alert; an alert in no incident is a group alone", () => {
    const groups = groupAlerts([alert(1, 50, 4, true), alert(2, 20), alert(3, 30), alert(4, 10, 6)], incidents);
    expect(groups.map((g) => g.key)).toEqual(["alert-3", "alert-2", "incident-6", "incident-4"]);
    expect(groups[0].incidentId).toBeNull();
    expect(groups.reduce((n, g) => n + g.alerts.length, 0)).toBe(4); // every alert once
  });
});

describe("evidence helpers", () => {
  const m = (id: number, camera: string, kind: string, track_id = 3) => ({ id, track_id, camera, kind, content_type: "", url: `/m/${id}`, t: 0, duration_s: 0, frames: 1, width: 0, height: 0 });

  it("collects one snapshot, crop and clip per camera, cameras in natural order", () => {
    const cams = evidenceByCamera([m(1, "cam10", "clip"), m(2, "cam2", "snapshot"), m(3, "cam2", "clip"), m(4, "cam2", "snapshot"), m(5, "cam2", "other"), m(6, "cam10", "crop")]);
    expect(cams.map((c) => c.camera)).toEqual(["cam2", "cam10"]);
    expect(cams[0].snapshot?.id).toBe(2); // the first of a kind
    expect(cams[0].clip?.id).toBe(3);
    expect(cams[0].crop).toBeUndefined();
    expect(cams[1].crop?.id).toBe(6);
  });

  it("keeps each track's media of a camera apart (an incident of several tracks)", () => {
    const cams = evidenceByCamera([m(1, "cam2", "snapshot", 5), m(2, "cam2", "snapshot", 3), m(3, "cam1", "clip", 5)]);
    expect(cams.map((c) => [c.track_id, c.camera, (c.snapshot ?? c.clip)?.id])).toEqual([[3, "cam2", 2], [5, "cam1", 3], [5, "cam2", 1]]);
  });

  it("adds the access token for <img> and <video>", () => {
    expect(withAccessToken("/api/v1/incidents/1/media/2", "a b&c")).toBe("/api/v1/incidents/1/media/2?access_token=a%20b%26c");
    expect(withAccessToken("/x?y=1", "t")).toBe("/x?y=1&access_token=t");
  });

  it("interpolates the path at the alert's time", () => {
    const path = [
      { t: 0, position: [0, 0, 10] as [number, number, number] },
      { t: 2, position: [4, 2, 10] as [number, number, number] },
      { t: 3, position: [4, 6, 12] as [number, number, number] },
    ];
    expect(pathPositionAt(path, 1)).toEqual([2, 1, 10]);
    expect(pathPositionAt(path, 2.5)).toEqual([4, 4, 11]);
    expect(pathPositionAt(path, -5)).toEqual([0, 0, 10]);
    expect(pathPositionAt(path, 99)).toEqual([4, 6, 12]);
    expect(pathPositionAt([], 1)).toBeNull();
  });

  it("names the class history and the export file", () => {
    expect(classHistoryText([])).toBe("no stored class");
    expect(
      classHistoryText([
        { t: 0.1, class: "unknown", class_score: 1 },
        { t: 3.24, class: "drone", class_score: 0.871 },
      ]),
    ).toBe("unknown 1.00 (t 0.1 s) → drone 0.87 (t 3.2 s)");
    expect(exportFileName(12)).toBe("skywatch-incident-12.tar");
  });
});
