// Browser test of the console's incidents view (docs/console.md "Incidents",
// docs/evidence.md) against a real `skywatch serve` running the demo site,
// in Debian's Chromium through playwright-core.
//
//   node tests/e2e/incidents_e2e.mjs --skywatch build/x/server/skywatch --web build/x/web-dist
//
// Options: --web DIR (built console, default web/dist), --artifacts DIR
// (screenshots; default build/test-artifacts/e2e), --keep (leave the temp
// folder).
//
// Checks: an alert of the demo gives an incident with media; the alert list
// groups its alerts in one card; the view shows a decoded snapshot for every
// camera with media, and those are the cameras that saw the track (from the
// `candidates` stream: association gave a candidate of that camera the
// incident's track within 5 s of the alert; every camera that saw it 10
// times has one); every camera's clip PLAYS in Chromium (readyState >= 2,
// videoWidth > 0, currentTime advances, a drawn frame is not blank); the
// path is on the plan; notes changed elsewhere show live, notes saved in the
// view survive a reload; acknowledging in the view is the server's state;
// the export downloads a tar whose listing (system tar) holds incident.json
// and every medium at its size; a viewer token (first, while the evidence
// comes in) gets read-only controls; the admin's delete removes it (view and
// REST); no console errors.
// Prints one line per check and "N passed, M failed"; exit 0 only if all pass.
import { execFileSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";
import { makeChecks, openBrowser, parseE2eArgs, prepareRun, repo, startSkywatch } from "./e2e_common.mjs";

const require = createRequire(path.join(repo, "web/package.json"));
const WebSocket = require("ws");
const { check, run } = makeChecks();

async function api(server, token, method, route, body) {
  const r = await fetch(`${server.url}/api/v1${route}`, {
    method,
    headers: { Authorization: `Bearer ${token}`, "Content-Type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await r.text();
  return { status: r.status, data: text ? JSON.parse(text) : null };
}

// Every (t, camera, track) association gave a candidate, from the stream.
function watchSightings(server) {
  const sightings = [];
  const ws = new WebSocket(`${server.url.replace("http", "ws")}/api/v1/stream?access_token=${server.token}`);
  ws.on("message", (data) => {
    const m = JSON.parse(data.toString());
    if (m.type !== "candidates") return;
    for (const c of m.cameras) for (const k of c.candidates) if (k.track_id !== undefined) sightings.push({ t: m.t, camera: c.camera, track: k.track_id });
  });
  return { sightings, close: () => ws.close() };
}

async function main() {
  const o = parseE2eArgs(process.argv.slice(2), import.meta.url);
  const tmp = prepareRun(o, "incidents");
  const server = await startSkywatch(o.skywatch, o.web, tmp, ["--demo-cameras", "simulated"]);
  console.log(`server: ${o.skywatch} serve on ${server.url}`);
  const watch = watchSightings(server);
  const { context, page, errors } = await openBrowser(tmp, { args: ["--autoplay-policy=no-user-gesture-required"], acceptDownloads: true });
  try {
    const login = async (token) => {
      if (await page.locator("#incidents").isVisible()) await page.click("#inc-close");
      if (await page.locator("#login").isHidden()) await page.click("#logout");
      await page.fill("#token-input", token);
      await page.click("#token-submit");
      await page.locator("#login").waitFor({ state: "hidden", timeout: 15000 });
    };
    const viewer = (await api(server, server.token, "POST", "/tokens", { role: "viewer", label: "e2e viewer" })).data.token;
    await page.goto(server.url + "/", { waitUntil: "load" });
    await login(viewer);
    // The view is open before the evidence is stored: its media come live.
    await page.click("#open-incidents");

    // The demo's first incident whose media are all stored (each camera's
    // three media arrive together; wait until the count stops growing).
    let incident = null;
    for (const end = Date.now() + 40000; Date.now() < end && !incident; ) {
      const list = (await api(server, server.token, "GET", "/incidents")).data;
      const withMedia = list.filter((i) => i.media_count > 0).sort((a, b) => a.id - b.id)[0];
      if (withMedia) {
        await new Promise((r) => setTimeout(r, 1500));
        const again = (await api(server, server.token, "GET", `/incidents/${withMedia.id}`)).data;
        if (again.media_count === withMedia.media_count) incident = again;
      } else await new Promise((r) => setTimeout(r, 300));
    }
    if (!check("an alert of the demo gives an incident with media", incident !== null, incident ? `incident ${incident.id}: track ${incident.track_id}, ${incident.alert_count} alerts, ${incident.media_count} media` : "none in 40 s")) return;
    const id = incident.id;
    const alertT = incident.alerts[0].t;

    // A viewer sees it read only.
    await page.click(`#inc-list .inc-card[data-incident-id="${id}"]`);
    await page.locator("#inc-notes").waitFor({ timeout: 15000 });
    await page.waitForFunction(() => document.getElementById("inc-notes")?.readOnly === true, null, { timeout: 15000 }).catch(() => {});
    const controls = await page.evaluate(() => ({
      notes: document.getElementById("inc-notes").readOnly,
      save: document.getElementById("inc-save-notes").disabled,
      ack: document.getElementById("inc-ack").disabled,
      exp: document.getElementById("inc-export").disabled,
      del: document.getElementById("inc-delete").disabled,
    }));
    check("a viewer token: notes, ack, export and delete read only", Object.values(controls).every(Boolean), JSON.stringify(controls));
    // The rest as the admin.
    await login(server.token);
    await page.click("#open-incidents");

    // The alert list: the incident's alerts in one group.
    const group = page.locator(`#alert-list .alert-group[data-group="incident-${id}"]`);
    await group.waitFor({ timeout: 15000 });
    const grouped = await group.locator(".alert").evaluateAll((els) => els.map((e) => Number(e.dataset.alertId)));
    const restAlerts = incident.alerts.map((a) => a.id);
    check(
      "the alert list groups the incident's alerts in one card",
      (await page.locator(`#alert-list .alert-group[data-group="incident-${id}"]`).count()) === 1 && restAlerts.every((a) => grouped.includes(a)),
      `group alerts [${grouped}], incident alerts [${restAlerts}]`,
    );

    // The gallery: a decoded snapshot per camera with media, and those are
    // the cameras that saw the track.
    await page.click(`#inc-list .inc-card[data-incident-id="${id}"]`);
    // The opening track's (an incident of tracks close together has each one's media).
    const own = incident.media.filter((m) => m.track_id === incident.track_id);
    const restCameras = [...new Set(own.filter((m) => m.kind === "snapshot").map((m) => m.camera))].sort();
    await page.waitForFunction(
      (n) => {
        const imgs = [...document.querySelectorAll("#inc-gallery img.inc-snapshot")];
        return imgs.length >= n && imgs.every((i) => i.complete && i.naturalWidth > 0);
      },
      restCameras.length,
      { timeout: 15000 },
    );
    const shown = await page.$$eval(
      "#inc-gallery .inc-cam",
      (cams, track) =>
        cams
          .filter((c) => c.dataset.track === String(track) && (c.querySelector("img.inc-snapshot")?.naturalWidth ?? 0) > 0)
          .map((c) => c.dataset.camera)
          .sort(),
      incident.track_id,
    );
    const seenBy = new Map();
    for (const s of watch.sightings) if (s.track === incident.track_id && Math.abs(s.t - alertT) <= 5) seenBy.set(s.camera, (seenBy.get(s.camera) ?? 0) + 1);
    const saw = [...seenBy.entries()].map(([c, n]) => `${c}:${n}`).join(" ");
    check(
      "a decoded snapshot for every camera that saw the track",
      shown.join() === restCameras.join() && shown.length >= 2 && shown.every((c) => seenBy.has(c)) && [...seenBy].every(([c, n]) => n < 10 || shown.includes(c)),
      `shown [${shown}], with media [${restCameras}], sightings ${saw || "none"}`,
    );

    // Every clip plays: decoded (readyState >= 2, size), time advances, a frame drawn is not blank.
    const played = await page.evaluate(async () => {
      const videos = [...document.querySelectorAll("#inc-gallery video.inc-clip")];
      const started = await Promise.all(
        videos.map((v) =>
          v.play().then(
            () => ({ v, t0: v.currentTime }),
            (e) => ({ v, error: String(e) }),
          ),
        ),
      );
      await new Promise((r) => setTimeout(r, 800));
      return started.map(({ v, t0, error }) => {
        const camera = v.closest(".inc-cam")?.dataset.camera;
        if (error) return { camera, error };
        const t1 = v.currentTime;
        v.pause();
        const c = document.createElement("canvas");
        c.width = v.videoWidth;
        c.height = v.videoHeight;
        const g = c.getContext("2d");
        g.drawImage(v, 0, 0);
        const px = g.getImageData(0, 0, c.width, c.height).data;
        let min = 765;
        let max = 0;
        for (let i = 0; i < px.length; i += 4) {
          const y = px[i] + px[i + 1] + px[i + 2];
          min = Math.min(min, y);
          max = Math.max(max, y);
        }
        return { camera, readyState: v.readyState, width: v.videoWidth, t0, t1, range: max - min, duration: v.duration };
      });
    });
    // Every clip of the gallery: each camera's of every track of the incident (a swarm has several).
    const clipsOk = played.length >= restCameras.length && played.every((p) => !p.error && p.readyState >= 2 && p.width > 0 && p.t1 > p.t0 && p.range > 0);
    check(
      "every camera's clip plays in Chromium",
      clipsOk,
      played.map((p) => (p.error ? `${p.camera}: ${p.error}` : `${p.camera}: ready ${p.readyState}, ${p.width} px, t ${p.t0.toFixed(2)}->${p.t1.toFixed(2)} of ${p.duration.toFixed(1)} s, range ${p.range}`)).join("; "),
    );
    // The path drawn is the one the server stores (it grows while the track
    // keeps alerting: at least what it was when the incident was read).
    const pathPoints = Number(await page.getAttribute("#inc-plan", "data-path-points"));
    check("the track's path is on the plan", pathPoints >= incident.path.length && pathPoints > 1, `${pathPoints} points drawn, ${incident.path.length} stored before`);
    await page.screenshot({ path: path.join(o.artifacts, "incidents.png") });

    // Notes: changed by someone else, shown live; saved here, kept over a reload.
    const elsewhere = `seen from the tower ${Date.now()}`;
    await api(server, server.token, "PUT", `/incidents/${id}/notes`, { notes: elsewhere });
    const live = await page
      .waitForFunction((t) => document.getElementById("inc-notes")?.value === t, elsewhere, { timeout: 15000 })
      .then(() => true)
      .catch(() => false);
    check("notes changed elsewhere appear live (incident message)", live);
    const mine = `two rotors, white, heading north (e2e ${Date.now()})`;
    await page.fill("#inc-notes", mine);
    await page.click("#inc-save-notes");
    await page.waitForFunction(() => document.getElementById("inc-notes-state")?.textContent === "saved", null, { timeout: 15000 });
    await page.reload({ waitUntil: "load" });
    await page.locator("#login").waitFor({ state: "hidden", timeout: 15000 });
    await page.click("#open-incidents");
    await page.click(`#inc-list .inc-card[data-incident-id="${id}"]`);
    await page.waitForFunction((t) => document.getElementById("inc-notes")?.value === t, mine, { timeout: 15000 }).catch(() => {});
    const afterReload = await page.inputValue("#inc-notes");
    const restNotes = (await api(server, server.token, "GET", `/incidents/${id}`)).data.notes;
    check("notes saved in the view survive a reload", afterReload === mine && restNotes === mine, JSON.stringify(afterReload));

    // Acknowledge in the view.
    await page.click("#inc-ack");
    await page.locator('#inc-ack-state[data-acknowledged="true"]').waitFor({ timeout: 15000 });
    const acked = (await api(server, server.token, "GET", `/incidents/${id}`)).data;
    check("acknowledged in the view, by the server", acked.acknowledged === true, `${acked.acknowledged_by ?? "-"}`);

    // Export: the download is a tar holding incident.json and every medium.
    const [download] = await Promise.all([page.waitForEvent("download", { timeout: 15000 }), page.click("#inc-export")]);
    const tarPath = path.join(tmp, download.suggestedFilename());
    await download.saveAs(tarPath);
    const listing = execFileSync("tar", ["-tvf", tarPath], { encoding: "utf8" }).trim().split("\n");
    const sizes = new Map(listing.map((l) => l.trim().split(/\s+/)).map((f) => [f[f.length - 1], Number(f[2])]));
    const media = (await api(server, server.token, "GET", `/incidents/${id}`)).data.media;
    const missing = media.filter((m) => sizes.get(`incident-${id}/media/${m.file}`) !== m.bytes).map((m) => m.file);
    check(
      "export downloads a tar with incident.json and every medium",
      download.suggestedFilename() === `skywatch-incident-${id}.tar` && sizes.has(`incident-${id}/incident.json`) && missing.length === 0 && sizes.size === media.length + 1,
      `${download.suggestedFilename()}: ${sizes.size} entries, ${media.length} media${missing.length ? `, missing or wrong size: ${missing.join(", ")}` : ""}`,
    );

    // The admin deletes it.
    await page.waitForFunction(() => document.getElementById("inc-delete")?.disabled === false, null, { timeout: 15000 });
    page.once("dialog", (d) => void d.accept());
    await page.click("#inc-delete");
    const gone = await page
      .locator(`#inc-list .inc-card[data-incident-id="${id}"]`)
      .waitFor({ state: "detached", timeout: 15000 })
      .then(() => true)
      .catch(() => false);
    const status = (await api(server, server.token, "GET", `/incidents/${id}`)).status;
    check("the admin deletes it (view and server)", gone && status === 404, `card gone ${gone}, GET ${status}`);
    check("no console errors", errors.length === 0, errors.slice(0, 10).join(" | "));
  } finally {
    watch.close();
    await context.close();
    await server.close();
    if (!o.keep) fs.rmSync(tmp, { recursive: true, force: true });
  }
}

await run(main);
