// TEST DOUBLE — not the Skywatch server.
//
// A small Node HTTP + WebSocket server that speaks the same API as
// `skywatch serve` (../../shared/spec/interfaces.md "HTTP API", the envelopes
// of server/http/hub.cc) with canned, simulated data: a four-camera rig, two zones,
// three drones flying scripted paths, health every second and alerts. It
// serves the built console (web/dist) so the console's behaviour can be tested
// end to end while the real demo engine does not publish tracks yet.
//
//   node tests/e2e/fake_server.mjs [--port 8090] [--web web/dist] [--token T]
//
// or `import { startFakeServer } from "./fake_server.mjs"`.
import { createRequire } from "node:module";
import http from "node:http";
import fs from "node:fs";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const repo = path.resolve(here, "../..");
const require = createRequire(path.join(repo, "web/package.json"));
const { WebSocketServer } = require("ws");

const TYPES = {
  ".html": "text/html; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".json": "application/json",
  ".svg": "image/svg+xml",
  ".png": "image/png",
};

// ---- the canned site ---------------------------------------------------------

function norm(v) {
  const n = Math.hypot(...v);
  return v.map((x) => x / n);
}
function cross(a, b) {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}

// Four fisheyes at the corners of a 60 m square, tilted 30 degrees inward
// from the zenith. R_wc columns are the camera axes in the world.
function makeRig() {
  const cameras = [];
  const corners = [
    [-30, -30],
    [30, -30],
    [30, 30],
    [-30, 30],
  ];
  corners.forEach(([x, y], i) => {
    const inward = norm([-x, -y, 0]);
    const tilt = (30 * Math.PI) / 180;
    const z = norm([inward[0] * Math.sin(tilt), inward[1] * Math.sin(tilt), Math.cos(tilt)]);
    const xc = norm(cross(z, [0, 0, 1])); // horizontal: the tilt is never 0 here
    const yc = cross(z, xc);
    cameras.push({
      id: `cam${i + 1}`,
      model: "kannala_brandt",
      width: 1024,
      height: 1024,
      fov_deg: 160,
      intrinsics: { fx: 358, fy: 358, cx: 511.5, cy: 511.5, k: [0, 0, 0, 0] },
      pose: { R_wc: [xc[0], yc[0], z[0], xc[1], yc[1], z[1], xc[2], yc[2], z[2]], t_wc: [x, y, 2] },
    });
  });
  return { version: 1, cameras };
}

const ZONES = [
  { id: "runway", type: "prism", polygon: [[-10, 35], [60, 35], [60, 55], [-10, 55]], z_min: 0, z_max: 120 },
  { id: "tower", type: "cylinder", center: [-45, -20], radius: 12, z_min: 0, z_max: 80 },
];

// Three drones: a circle, a straight crossing that enters the runway zone,
// and a slow climb. Position at rig time t (s since start).
function drones(t) {
  const out = [];
  const w = 0.12;
  out.push({ id: 1, p: [35 * Math.cos(w * t), 35 * Math.sin(w * t), 60], v: [-35 * w * Math.sin(w * t), 35 * w * Math.cos(w * t), 0] });
  // back and forth between x = -80 and +80 (a triangle wave, no teleport)
  const phase = (t * 6) % 320;
  const dir = phase < 160 ? 1 : -1;
  const s = phase < 160 ? phase - 80 : 240 - phase;
  out.push({ id: 2, p: [s, 0.6 * s + 10, 45], v: [6 * dir, 3.6 * dir, 0] });
  if (t > 1.5) out.push({ id: 3, p: [-15 + 0.5 * t, -20, 20 + ((t * 0.8) % 60)], v: [0.5, 0, 0.8] });
  return out;
}

function covariance(id, v) {
  // larger along the line of flight, larger in z
  const h = Math.atan2(v[1], v[0] || 1e-9);
  const a = 0.6 + 0.2 * id;
  const b = 0.25;
  const c = Math.cos(h);
  const s = Math.sin(h);
  const sxx = a * a * c * c + b * b * s * s;
  const syy = a * a * s * s + b * b * c * c;
  const sxy = (a * a - b * b) * c * s;
  const szz = 1.2;
  return [sxx, sxy, 0, sxy, syy, 0, 0, 0, szz];
}

function projectKb(cam, p) {
  const R = cam.pose.R_wc;
  const d = [p[0] - cam.pose.t_wc[0], p[1] - cam.pose.t_wc[1], p[2] - cam.pose.t_wc[2]];
  const X = [R[0] * d[0] + R[3] * d[1] + R[6] * d[2], R[1] * d[0] + R[4] * d[1] + R[7] * d[2], R[2] * d[0] + R[5] * d[1] + R[8] * d[2]];
  const r = Math.hypot(X[0], X[1]);
  const theta = Math.atan2(r, X[2]);
  if (theta > (cam.fov_deg * Math.PI) / 360 || r < 1e-9) return null;
  const { fx, fy, cx, cy } = cam.intrinsics;
  return [(fx * theta * X[0]) / r + cx, (fy * theta * X[1]) / r + cy];
}

// ---- the server ----------------------------------------------------------------

export async function startFakeServer({ port = 0, host = "127.0.0.1", webRoot = path.join(repo, "web/dist"), token = "fake-admin-token", rateHz = 10 } = {}) {
  const rig = makeRig();
  const t0 = Date.now();
  const rigTime = () => 1000 + (Date.now() - t0) / 1000; // rig clock: not wall time
  const history = [];
  const alerts = new Map();
  let nextAlertId = 1;
  let frame = 0;
  let seq = 0;
  let lastTracks = null;
  const inZone = new Set();
  const stats = { requests: 0, acks: 0, wsClients: 0 };

  const clients = new Set();
  function broadcast(obj) {
    const text = JSON.stringify(obj);
    for (const ws of clients) if (ws.readyState === 1) ws.send(text);
  }

  function addAlert(a) {
    const alert = { id: nextAlertId++, acknowledged: false, ...a };
    alerts.set(alert.id, alert);
    broadcast({ type: "alert", ...alert });
    return alert;
  }
  // one alert that exists before anyone connects
  addAlert({ t: rigTime(), kind: "predicted_entry", track_id: 2, zone: "runway", message: "T2 predicted to enter runway within 8 s" });

  function healthJson() {
    const t = rigTime();
    return {
      status: "ok",
      engine: "running",
      t,
      engine_update_age_s: 0.2,
      cameras: rig.cameras.map((c, i) => ({ id: c.id, state: "ok", fps: 25 - 0.3 * i + 0.2 * Math.sin(t + i), drops: Math.floor(t - 1000) * i % 7, last_frame_age_s: 0.04 + 0.01 * i })),
      fps: 24.8 + 0.3 * Math.sin(t / 3),
      stages: [
        { stage: "capture", mean_ms: 1.2 + 0.1 * Math.sin(t), p99_ms: 2.5 },
        { stage: "detect", mean_ms: 9.5 + Math.sin(t / 2), p99_ms: 14.1 },
        { stage: "associate", mean_ms: 2.1, p99_ms: 3.9 },
        { stage: "track", mean_ms: 0.8, p99_ms: 1.4 },
      ],
      warnings: [],
      clients: stats.wsClients,
    };
  }

  function trackJson(d, t) {
    return { id: d.id, t, position: d.p, velocity: d.v, covariance: covariance(d.id, d.v), state: "confirmed" };
  }

  const tick = setInterval(() => {
    const t = rigTime();
    const list = drones(t - 1000).map((d) => trackJson(d, t));
    for (const p of list) history.push(p);
    while (history.length > 200000) history.shift();
    lastTracks = { type: "tracks", t, frame: frame++, seq: ++seq, tracks: list };
    broadcast(lastTracks);
    broadcast({
      type: "candidates",
      t,
      frame: lastTracks.frame,
      cameras: rig.cameras.map((cam) => ({
        camera: cam.id,
        candidates: [
          ...list.map((tr) => ({ uv: projectKb(cam, tr.position), track_id: tr.id })).filter((c) => c.uv).map((c) => ({ x: c.uv[0] + 3, y: c.uv[1] - 2, w: 14, h: 10, score: 0.9, track_id: c.track_id })),
          { x: 300 + 40 * Math.sin(t), y: 700, w: 20, h: 12, score: 0.3 }, // clutter, not associated
        ],
      })),
    });
    for (const tr of list) {
      const [x, y, z] = tr.position;
      const inside = x >= -10 && x <= 60 && y >= 35 && y <= 55 && z <= 120;
      if (inside && !inZone.has(tr.id)) addAlert({ t, kind: "zone_entry", track_id: tr.id, zone: "runway", message: `T${tr.id} entered runway` });
      if (inside) inZone.add(tr.id);
      else inZone.delete(tr.id);
    }
  }, 1000 / rateHz);
  const healthTimer = setInterval(() => broadcast({ type: "health", ...healthJson() }), 1000);

  function send(res, status, body, type = "application/json") {
    const data = typeof body === "string" || Buffer.isBuffer(body) ? body : JSON.stringify(body);
    res.writeHead(status, { "Content-Type": type, "Cache-Control": "no-store" });
    res.end(data);
  }
  function authorized(req, url) {
    const h = req.headers.authorization ?? "";
    return h === `Bearer ${token}` || url.searchParams.get("access_token") === token;
  }

  const server = http.createServer((req, res) => {
    ++stats.requests;
    const url = new URL(req.url, "http://x");
    const p = url.pathname;
    if (!p.startsWith("/api/v1/")) {
      if (req.method !== "GET" && req.method !== "HEAD") return send(res, 405, { error: "static files are read-only" });
      const rel = decodeURIComponent(p === "/" ? "/index.html" : p);
      if (rel.split("/").includes("..")) return send(res, 400, { error: "path traversal rejected" });
      const file = path.join(webRoot, rel);
      fs.readFile(file, (err, data) => {
        if (err) return send(res, 404, { error: `not found: ${rel}` });
        send(res, 200, data, TYPES[path.extname(file)] ?? "application/octet-stream");
      });
      return;
    }
    const route = p.slice("/api/v1".length);
    if (route === "/health" && req.method === "GET") return send(res, 200, healthJson());
    if (!authorized(req, url)) return send(res, 401, { error: "a bearer token is required" });
    if (req.method === "GET" && route === "/tracks") return send(res, 200, lastTracks ? lastTracks.tracks : []);
    if (req.method === "GET" && route === "/tracks/history") {
      const from = Number(url.searchParams.get("from"));
      const to = Number(url.searchParams.get("to"));
      if (!url.searchParams.has("from") || !url.searchParams.has("to") || !Number.isFinite(from) || !Number.isFinite(to)) {
        return send(res, 400, { error: "query parameters 'from' and 'to' are required numbers" });
      }
      if (from > to) return send(res, 400, { error: "query: 'from' must not be after 'to'" });
      const id = url.searchParams.has("id") ? Number(url.searchParams.get("id")) : null;
      return send(res, 200, history.filter((h) => h.t >= from && h.t <= to && (id === null || h.id === id)));
    }
    if (req.method === "GET" && route === "/alerts") return send(res, 200, [...alerts.values()].sort((a, b) => b.id - a.id));
    const ack = route.match(/^\/alerts\/(\d+)\/ack$/);
    if (ack && req.method === "POST") {
      const alert = alerts.get(Number(ack[1]));
      if (!alert) return send(res, 404, { error: `no such alert: ${ack[1]}` });
      if (alert.acknowledged) return send(res, 409, { error: `alert ${alert.id} was already acknowledged by ${alert.acknowledged_by}` });
      alert.acknowledged = true;
      alert.acknowledged_by = "token 0 (fake admin)";
      alert.acknowledged_at = Date.now() / 1000;
      ++stats.acks;
      broadcast({ type: "alert", ...alert });
      return send(res, 200, alert);
    }
    if (req.method === "GET" && route === "/rig") return send(res, 200, rig);
    if (req.method === "GET" && route === "/rig/versions") return send(res, 200, [{ version: 1, active: true, changed_by: "fake", changed_at: t0 / 1000 }]);
    if (req.method === "GET" && route === "/zones") return send(res, 200, ZONES);
    // The canned rig has no WGS84 origin, nor does the double.
    if (req.method === "GET" && route === "/site") return send(res, 200, { origin: null });
    // The double has no recoverable vehicle: the real server's answer for a
    // site without a recovery controller (server/http/recovery_api.cc).
    if (req.method === "GET" && route === "/recovery") {
      return send(res, 200, {
        available: false, t: 0, armed: false, track_usable: false, phase: "idle", reason: "",
        pad: [0, 0, 0], command: { velocity: [0, 0, 0], yaw_rate_rps: 0, land_sent: false },
        vehicle: "", may_command: false,
      });
    }
    if (req.method === "POST" && /^\/recovery\/(arm|start|abort)$/.test(route)) {
      return send(res, 503, { error: "no recoverable vehicle on this site" });
    }
    // The double keeps no evidence: no incidents (its alerts carry no incident_id).
    if (req.method === "GET" && route === "/incidents") return send(res, 200, []);
    // The double has no camera images (the console then draws the image circle).
    if (req.method === "GET" && /^\/cameras\/[^/]+\/image$/.test(route)) {
      res.writeHead(204);
      return res.end();
    }
    if (route === "/stream") return send(res, 426, { error: "GET /api/v1/stream is a WebSocket: send an Upgrade request" });
    return send(res, 404, { error: `no such route: ${p}` });
  });

  const wss = new WebSocketServer({ noServer: true });
  server.on("upgrade", (req, socket, head) => {
    const url = new URL(req.url, "http://x");
    if (url.pathname !== "/api/v1/stream" || !authorized(req, url)) {
      socket.write("HTTP/1.1 401 Unauthorized\r\nContent-Length: 0\r\nConnection: close\r\n\r\n");
      socket.destroy();
      return;
    }
    wss.handleUpgrade(req, socket, head, (ws) => {
      clients.add(ws);
      stats.wsClients = clients.size;
      ws.on("close", () => {
        clients.delete(ws);
        stats.wsClients = clients.size;
      });
      ws.on("error", () => clients.delete(ws));
      // snapshot: latest tracks, health, unacknowledged alerts
      if (lastTracks) ws.send(JSON.stringify(lastTracks));
      ws.send(JSON.stringify({ type: "health", ...healthJson() }));
      for (const a of [...alerts.values()].reverse()) if (!a.acknowledged) ws.send(JSON.stringify({ type: "alert", ...a }));
    });
  });

  await new Promise((resolve, reject) => {
    server.once("error", reject);
    server.listen(port, host, resolve);
  });
  const actual = server.address().port;
  return {
    url: `http://${host}:${actual}`,
    port: actual,
    token,
    stats,
    alerts,
    // Simulates a server outage: drops every client, stops listening for
    // `ms`, then listens again on the same port (same state).
    async outage(ms) {
      for (const ws of clients) ws.terminate();
      clients.clear();
      server.closeAllConnections?.();
      await new Promise((resolve) => server.close(resolve));
      await new Promise((resolve) => setTimeout(resolve, ms));
      await new Promise((resolve, reject) => {
        server.once("error", reject);
        server.listen(actual, host, resolve);
      });
    },
    async close() {
      clearInterval(tick);
      clearInterval(healthTimer);
      for (const ws of clients) ws.terminate();
      wss.close();
      await new Promise((resolve) => server.close(resolve));
    },
  };
}

// CLI
if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const opt = (name, def) => {
    const i = args.indexOf(name);
    return i >= 0 && i + 1 < args.length ? args[i + 1] : def;
  };
  const s = await startFakeServer({
    port: Number(opt("--port", "8090")),
    webRoot: path.resolve(opt("--web", path.join(repo, "web/dist"))),
    token: opt("--token", "fake-admin-token"),
  });
  console.log(`FAKE skywatch test double on ${s.url} (token: ${s.token}); Ctrl-C stops`);
  const stop = async () => {
    await s.close();
    process.exit(0);
  };
  process.on("SIGINT", stop);
  process.on("SIGTERM", stop);
}
