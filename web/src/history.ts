// History playback: building GET /api/v1/tracks/history queries and
// turning the stored points into something a cursor can play through.
import type { Track } from "./model";

export interface HistoryQuery {
  from: number; // seconds on the rig clock (the API's `t`)
  to: number;
  id?: number;
  limit?: number;
}

// Validates and builds the request path (relative to /api/v1). Throws an
// Error with a message meant for the operator when the range is unusable.
export function historyPath(q: HistoryQuery): string {
  if (!Number.isFinite(q.from) || !Number.isFinite(q.to)) throw new Error("from and to must be numbers (seconds)");
  if (q.from > q.to) throw new Error("'from' must not be after 'to'");
  const params = new URLSearchParams();
  params.set("from", String(q.from));
  params.set("to", String(q.to));
  if (q.id !== undefined) {
    if (!Number.isInteger(q.id) || q.id < 0) throw new Error("track id must be a non-negative integer");
    params.set("id", String(q.id));
  }
  if (q.limit !== undefined) {
    if (!Number.isInteger(q.limit) || q.limit < 1) throw new Error("limit must be >= 1");
    params.set("limit", String(q.limit));
  }
  return `/tracks/history?${params.toString()}`;
}

// Parses the form fields (strings) of the history panel. `now` is the newest
// live time, used for relative ranges such as "-60" (the last 60 s).
export function parseRangeInput(fromText: string, toText: string, idText: string, now: number): HistoryQuery {
  const parseTime = (text: string, name: string): number => {
    const s = text.trim();
    if (s === "" && name === "to") return now;
    if (s === "now") return now;
    const v = Number(s);
    if (s === "" || !Number.isFinite(v)) throw new Error(`${name}: expected seconds, 'now' or -N (N seconds before now)`);
    return s.startsWith("-") ? now + v : v;
  };
  const q: HistoryQuery = { from: parseTime(fromText, "from"), to: parseTime(toText, "to") };
  const idS = idText.trim();
  if (idS !== "") {
    const id = Number(idS);
    if (!Number.isInteger(id) || id < 0) throw new Error("track id: expected a non-negative integer");
    q.id = id;
  }
  historyPath(q); // validate
  return q;
}

export interface Recording {
  from: number;
  to: number;
  byTrack: Map<number, Track[]>; // sorted by t
  count: number;
}

export function buildRecording(points: Track[]): Recording {
  const byTrack = new Map<number, Track[]>();
  let from = Infinity;
  let to = -Infinity;
  for (const p of points) {
    let list = byTrack.get(p.id);
    if (!list) byTrack.set(p.id, (list = []));
    list.push(p);
    from = Math.min(from, p.t);
    to = Math.max(to, p.t);
  }
  for (const list of byTrack.values()) list.sort((a, b) => a.t - b.t);
  if (points.length === 0) from = to = 0;
  return { from, to, byTrack, count: points.length };
}

// Last index with list[i].t <= t, or -1.
function lastAtOrBefore(list: Track[], t: number): number {
  let lo = 0;
  let hi = list.length - 1;
  let best = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (list[mid].t <= t) {
      best = mid;
      lo = mid + 1;
    } else {
      hi = mid - 1;
    }
  }
  return best;
}

// The tracks alive at cursor time t (their latest stored point not older than
// `holdS`), and each track's trail up to t (at most `trailS` seconds).
export function recordingAt(rec: Recording, t: number, holdS = 1.0, trailS = 30): { tracks: Track[]; trails: Map<number, Track[]> } {
  const tracks: Track[] = [];
  const trails = new Map<number, Track[]>();
  for (const [id, list] of rec.byTrack) {
    const i = lastAtOrBefore(list, t);
    if (i < 0) continue;
    const p = list[i];
    if (t - p.t > holdS) continue;
    tracks.push(p);
    let j = i;
    while (j > 0 && list[j - 1].t >= t - trailS) --j;
    trails.set(id, list.slice(j, i + 1));
  }
  tracks.sort((a, b) => a.id - b.id);
  return { tracks, trails };
}
