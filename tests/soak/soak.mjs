// Soak run of `skywatch serve` (issue 20, docs/reliability.md "Soak"): the
// demo at an accelerated clock with REST and WebSocket clients connecting
// and leaving, sampling the server's memory, file descriptors and database.
//
//   node tests/soak/soak.mjs --skywatch build/dev/server/skywatch [--minutes 15] [--speed 4]
//        [--sample-s 10] [--history-s S] [--cameras simulated|rendered] [--keep]
//        (the e2e tests' options: tests/e2e/e2e_common.mjs)
//
// --cameras: the demo's cameras (serve --demo-cameras; the site config's
// source.cameras with --history-s). simulated (the default here, and of the
// runs in docs/reliability.md "Soak"): observation mode, so the clock can
// run --speed times faster; rendered: the shipped default, whose real
// detector needs about a core at --speed 1.
//
// --history-s S: the demo site from a site config with a history retention
// of S seconds (thinned after S/2, deleted after S, a pass every 10 s;
// docs/server.md "Track history") and no zones, so that no alert protects
// the tracks' points; the run must be longer than S of demo time.
//
// Clients: every second one REST round (a new connection each time: health,
// tracks, alerts, incidents, metrics, a history window); WebSocket clients
// join every 2 s and leave after 1-10 s, one in four never reads (a stalled
// client the server must drop, not buffer for). Every --sample-s: VmRSS,
// open descriptors and the database files' size from /proc and the disk.
//
// Verdict (exit 1 if any fails): serve alive to the end; no 5xx; over the
// second half, RSS within +25 MiB of its level at the half-way mark and the
// descriptors within +8 (bounded, not leaking); the database grows no
// faster in the second half than in the first (the demo's rate is constant),
// or with --history-s, the database over the last third within 10 % (and
// 1 MiB) of its size at the two-thirds mark (bounded by the retention).
// Prints the samples as a table and a JSON summary line.
import fs from "node:fs";
import { createRequire } from "node:module";
import os from "node:os";
import path from "node:path";
import { parseE2eArgs, startSkywatch } from "../e2e/e2e_common.mjs";

const require = createRequire(new URL("../../web/package.json", import.meta.url));
const WebSocket = require("ws");

function parseArgs(argv) {
  const number = (key) => (o, next) => {
    o[key] = Number(next());
    if (!(o[key] > 0)) throw new Error(`${key} must be a positive number`);
  };
  return parseE2eArgs(argv, import.meta.url, {
    defaults: { minutes: 15, speed: 4, sampleS: 10, cameras: "simulated" },
    flags: {
      "--cameras": (o, next) => {
        o.cameras = next();
        if (!["simulated", "rendered"].includes(o.cameras)) throw new Error("--cameras must be simulated or rendered");
      },
      "--minutes": number("minutes"),
      "--speed": number("speed"),
      "--sample-s": number("sampleS"),
      "--history-s": number("historyS"),
    },
  });
}

function procSample(pid) {
  const status = fs.readFileSync(`/proc/${pid}/status`, "utf8");
  const rssKiB = Number(status.match(/VmRSS:\s+(\d+)/)[1]);
  const fds = fs.readdirSync(`/proc/${pid}/fd`).length;
  const threads = Number(status.match(/Threads:\s+(\d+)/)[1]);
  return { rssMiB: rssKiB / 1024, fds, threads };
}

function dbBytes(db) {
  let total = 0;
  for (const suffix of ["", "-wal", "-shm"]) {
    try {
      total += fs.statSync(db + suffix).size;
    } catch {
      // not there (yet)
    }
  }
  return total;
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  if (o.historyS && o.historyS >= o.minutes * 60 * o.speed) {
    throw new Error("--history-s must be shorter than the run's demo time");
  }
  const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "skywatch-soak-"));
  const args = ["--demo-speed", String(o.speed)];
  if (o.historyS) {
    const site = {
      source: { type: "demo", cameras: o.cameras },
      history: { thin_after_s: o.historyS / 2, thin_interval_s: 1, delete_after_s: o.historyS, every_s: 10 },
    };
    fs.writeFileSync(path.join(tmp, "site.json"), JSON.stringify(site));
    args.push("--config", path.join(tmp, "site.json"));
  } else {
    args.push("--demo-cameras", o.cameras);
  }
  // No console files; a starved machine may take long to start the demo.
  const server = await startSkywatch(o.skywatch, null, tmp, args, { listenTimeoutS: 120 });
  const pid = server.pid;
  const auth = { authorization: `Bearer ${server.token}` };
  const api = `${server.url}/api/v1`;
  console.log(`serve pid ${pid} on ${server.url}, --demo-speed ${o.speed}, ${o.minutes} min (db and log in ${tmp})`);

  const counts = { rest: 0, rest5xx: 0, restFailed: 0, wsOpened: 0, wsMessages: 0, wsErrors: 0, wsStalled: 0 };
  const exited = () => server.exited();

  // REST: a new connection for every request (no keep-alive agent).
  const restRound = async () => {
    const now = await fetch(`${api}/tracks`, { headers: { ...auth, connection: "close" } }).then((r) => r.json()).catch(() => []);
    const t = Array.isArray(now) && now.length ? now[0].t ?? 0 : 0;
    const paths = ["/health", "/tracks", "/alerts", "/incidents", "/metrics", `/tracks/history?from=${Math.max(0, t - 30)}&to=${t}&limit=500`];
    for (const p of paths) {
      try {
        const r = await fetch(api + p, { headers: { ...auth, connection: "close" } });
        await r.arrayBuffer();
        ++counts.rest;
        if (r.status >= 500) ++counts.rest5xx;
      } catch {
        ++counts.restFailed;
      }
    }
  };
  // WebSocket: join, stay 1-10 s, leave; every fourth never reads.
  const wsJoin = () => {
    const stalled = counts.wsOpened % 4 === 3;
    const ws = new WebSocket(`${server.url.replace("http", "ws")}/api/v1/stream?access_token=${server.token}`);
    ++counts.wsOpened;
    ws.on("open", () => {
      if (stalled) {
        ++counts.wsStalled;
        ws._socket.pause();
      }
    });
    ws.on("message", () => ++counts.wsMessages);
    ws.on("error", () => ++counts.wsErrors);
    setTimeout(() => ws.terminate(), 1000 + Math.random() * 9000);
  };

  const samples = [];
  const t0 = Date.now();
  const endAt = t0 + o.minutes * 60000;
  const sample = async () => {
    const h = await fetch(`${api}/health`).then((r) => r.json()).catch(() => ({}));
    const m = await fetch(`${api}/metrics`, { headers: auth }).then((r) => r.text()).catch(() => "");
    const metric = (name) => Number((m.match(new RegExp(`^${name} (\\S+)$`, "m")) ?? [])[1] ?? NaN);
    samples.push({
      min: (Date.now() - t0) / 60000,
      ...procSample(pid),
      dbMiB: dbBytes(server.db) / (1 << 20),
      fps: h.fps ?? NaN,
      wsClients: metric("skywatch_ws_clients"),
      closedSlow: metric("skywatch_ws_closed_slow_total"),
      written: metric("skywatch_store_written_points_total"),
    });
  };
  const restTimer = setInterval(() => void restRound(), 1000);
  const wsTimer = setInterval(wsJoin, 2000);
  await sample();
  while (Date.now() < endAt && !exited()) {
    await new Promise((r) => setTimeout(r, o.sampleS * 1000));
    if (!exited()) await sample();
  }
  clearInterval(restTimer);
  clearInterval(wsTimer);
  await new Promise((r) => setTimeout(r, 11000)); // the last clients leave

  console.log("min   rss_MiB  fds  threads  db_MiB  fps    ws  closed_slow  points_written");
  for (const s of samples) {
    console.log(
      `${s.min.toFixed(1).padStart(5)} ${s.rssMiB.toFixed(1).padStart(8)} ${String(s.fds).padStart(4)} ${String(s.threads).padStart(8)} ` +
        `${s.dbMiB.toFixed(1).padStart(7)} ${s.fps.toFixed(1).padStart(5)} ${String(s.wsClients).padStart(4)} ${String(s.closedSlow).padStart(12)} ${String(s.written).padStart(15)}`,
    );
  }
  const half = samples.filter((s) => s.min >= samples[samples.length - 1].min / 2);
  const first = samples.filter((s) => !half.includes(s));
  const failures = [];
  if (exited()) failures.push("serve exited during the soak");
  if (counts.rest5xx) failures.push(`${counts.rest5xx} 5xx answers`);
  if (half.length >= 2 && first.length >= 2) {
    const rssRise = Math.max(...half.map((s) => s.rssMiB)) - half[0].rssMiB;
    const fdRise = Math.max(...half.map((s) => s.fds)) - half[0].fds;
    if (rssRise > 25) failures.push(`RSS rose ${rssRise.toFixed(1)} MiB over the second half`);
    if (fdRise > 8) failures.push(`descriptors rose ${fdRise} over the second half`);
    if (o.historyS) {
      const third = samples.filter((s) => s.min >= (samples[samples.length - 1].min * 2) / 3);
      const limit = Math.max(third[0].dbMiB * 1.1, third[0].dbMiB + 1);
      const top = Math.max(...third.map((s) => s.dbMiB));
      if (top > limit) failures.push(`database not bounded by the retention: ${third[0].dbMiB.toFixed(1)} -> ${top.toFixed(1)} MiB over the last third`);
    } else {
      const rate = (xs) => (xs[xs.length - 1].dbMiB - xs[0].dbMiB) / (xs[xs.length - 1].min - xs[0].min);
      if (rate(half) > 1.5 * rate(first) + 0.05) failures.push(`database grows faster in the second half (${rate(half).toFixed(2)} vs ${rate(first).toFixed(2)} MiB/min)`);
    }
  } else {
    failures.push("too few samples for a verdict");
  }
  const last = samples[samples.length - 1];
  const summary = { ...counts, minutes: o.minutes, speed: o.speed, historyS: o.historyS ?? null, samples: samples.length, last, failures };
  console.log(JSON.stringify(summary));
  await server.close();
  if (!o.keep && !failures.length) fs.rmSync(tmp, { recursive: true, force: true });
  console.log(failures.length ? `soak FAILED: ${failures.join("; ")}` : "soak passed");
  process.exit(failures.length ? 1 : 0);
}

main().catch((e) => {
  console.error(`soak: ${e.message}`);
  process.exit(2);
});
