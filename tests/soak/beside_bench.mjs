// serve's demo beside a large `skywatch bench` (issue 24: "the console and
// the demo keep their rates while the bench runs large"). Starts `skywatch
// serve` on the demo, holds one WebSocket client on /api/v1/stream, and
// every second reads /health's fps and counts the stream's messages by type;
// first alone, then while a bench runs at each --nice given. Prints one
// line per phase (median fps, track messages a second) and exits 1 when a
// phase beside the bench at the default nice loses more than 10 % of the
// alone phase's track messages. Not in ctest: it runs minutes and needs a
// quiet machine.
//   node tests/soak/beside_bench.mjs [--skywatch PATH] [--alone-s 20]
//        [--bench "--cameras 8 --size 2448x2048 --frames 60 --rendered 4 --rate 0"]
//        [--nice 0,10] [--demo-cameras rendered|simulated]
// --demo-cameras: serve's (rendered, its default: the real detector on the
// demo's rendered frames, about a core; simulated: observation mode).
import { spawn } from "node:child_process";
import fs from "node:fs";
import { createRequire } from "node:module";
import os from "node:os";
import path from "node:path";
import { parseE2eArgs, startSkywatch } from "../e2e/e2e_common.mjs";

const require = createRequire(new URL("../../web/package.json", import.meta.url));
const WebSocket = require("ws");

const o = parseE2eArgs(process.argv.slice(2), import.meta.url, {
  defaults: {
    aloneS: 20,
    bench: "--cameras 8 --size 2448x2048 --frames 60 --rendered 4 --rate 0",
    nice: "0,10",
    demoCameras: "rendered",
  },
  flags: {
    "--demo-cameras": (x, next) => { x.demoCameras = next(); },
    "--alone-s": (x, next) => { x.aloneS = Number(next()); },
    "--bench": (x, next) => { x.bench = next(); },
    "--nice": (x, next) => { x.nice = next(); },
  },
});
const median = (v) => { const s = [...v].sort((a, b) => a - b); return s.length ? s[Math.floor(s.length / 2)] : NaN; };

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), "skywatch-beside-"));
const server = await startSkywatch(o.skywatch, null, tmp, ["--demo-cameras", o.demoCameras], { listenTimeoutS: 120 });
const api = `${server.url}/api/v1`;
const counts = {};
const ws = new WebSocket(`${server.url.replace("http", "ws")}/api/v1/stream?access_token=${server.token}`);
ws.on("message", (m) => {
  let type = "?";
  try { type = JSON.parse(m.toString()).type ?? "?"; } catch { /* not JSON */ }
  counts[type] = (counts[type] ?? 0) + 1;
});
await new Promise((r) => ws.once("open", r));
await new Promise((r) => setTimeout(r, 5000)); // the demo's start

async function phase(name, whileRunning) {
  const fps = [];
  const start = { ...counts };
  const t0 = Date.now();
  let running = true;
  const done = whileRunning().then(() => { running = false; });
  while (running) {
    await new Promise((r) => setTimeout(r, 1000));
    const h = await fetch(`${api}/health`).then((r) => r.json()).catch(() => ({}));
    if (running) fps.push(h.fps ?? NaN);
  }
  await done;
  const s = (Date.now() - t0) / 1000;
  const rate = (t) => ((counts[t] ?? 0) - (start[t] ?? 0)) / s;
  const row = { name, seconds: s, fpsMedian: median(fps), fpsMin: Math.min(...fps), tracksPerS: rate("tracks") };
  console.log(JSON.stringify(row));
  return row;
}

const rows = [await phase("alone", () => new Promise((r) => setTimeout(r, o.aloneS * 1000)))];
for (const nice of String(o.nice).split(",")) {
  rows.push(await phase(`bench --nice ${nice}`, () => new Promise((resolve) => {
    const b = spawn(path.resolve(o.skywatch), ["bench", ...o.bench.split(/\s+/), "--nice", nice], { stdio: ["ignore", "pipe", "ignore"] });
    let out = "";
    b.stdout.on("data", (c) => { out += c; });
    b.once("exit", () => {
      try { const j = JSON.parse(out); console.log(`  bench: ${j.frame_sets_per_s.toFixed(2)} sets/s, nice ${j.nice}`); } catch { console.log("  bench: no JSON"); }
      resolve();
    });
  })));
}
ws.terminate();
await server.close();
const alone = rows[0].tracksPerS;
const atDefault = rows.find((r) => r.name === "bench --nice 10");
if (atDefault && atDefault.tracksPerS < 0.9 * alone) {
  console.log(`FAIL: beside the bench at nice 10 the stream carried ${atDefault.tracksPerS.toFixed(1)} track messages/s, alone ${alone.toFixed(1)}`);
  process.exit(1);
}
if (!o.keep) fs.rmSync(tmp, { recursive: true, force: true });
