// End-to-end test of the operator console in Debian's Chromium, driven by
// playwright-core (no downloaded browser).
//
//   node tests/e2e/console_e2e.mjs --skywatch build/x/server/skywatch   # real `skywatch serve`
//   SKYWATCH_BIN=... node tests/e2e/console_e2e.mjs                     # same, path from the env
//   node tests/e2e/console_e2e.mjs --fake                               # against tests/e2e/fake_server.mjs (a test double)
//
// Options: --web DIR (built console, default web/dist), --artifacts DIR
// (screenshots; default build/test-artifacts/e2e), --track-timeout S (15),
// --alert-timeout S (30), --keep (leave the temp folder).
//
// Checks: the console asks for the token and accepts it; at least two
// confirmed tracks are listed within 15 s of logging in; every camera panel
// draws its camera's image (real server only); an alert can be
// acknowledged (the button, then the server's GET /alerts agrees); the
// selected track's latitude and longitude near the demo's origin (real
// server only: GET /site, the demo's c2.site); history
// playback loads stored points; the plan view's coverage layer appears and
// follows the altitude (real server only); no console errors and no uncaught
// page errors.
// Prints one line per check and "N passed, M failed"; exit 0 only if all pass.
import crypto from "node:crypto";
import fs from "node:fs";
import path from "node:path";
import { makeChecks, openBrowser, parseE2eArgs, prepareRun, startSkywatch } from "./e2e_common.mjs";

const { check, run } = makeChecks();

// The real server's demo runs with this WGS84 origin (its c2.site).
const DEMO_ORIGIN = { lat_deg: 51.1789, lon_deg: -1.8262, alt_m: 100 };

function parseArgs(argv) {
  return parseE2eArgs(argv, import.meta.url, {
    defaults: { fake: false, trackTimeout: 15, alertTimeout: 30 },
    flags: {
      "--fake": (o) => (o.fake = true),
      "--track-timeout": (o, next) => (o.trackTimeout = Number(next())),
      "--alert-timeout": (o, next) => (o.alertTimeout = Number(next())),
    },
    needsSkywatch: (o) => !o.fake,
  });
}

async function main() {
  const o = parseArgs(process.argv.slice(2));
  const tmp = prepareRun(o, "console");

  let server;
  if (o.fake) {
    const { startFakeServer } = await import("./fake_server.mjs");
    server = await startFakeServer({ port: 0, webRoot: o.web, token: crypto.randomBytes(16).toString("hex") });
    console.log(`server: FAKE test double (tests/e2e/fake_server.mjs) on ${server.url}`);
  } else {
    // The demo with a WGS84 origin (c2.site, no outputs): the console shows
    // the selected track's latitude and longitude from GET /site. A config
    // replaces the built-in demo site's zones, so it gives the same two
    // (server/app/site_config.cc DemoSiteConfig) for the alert checks.
    const config = path.join(tmp, "site.json");
    const zones = [
      { id: "tower", type: "cylinder", center: [5, -17.5], radius: 8, z_min: 0, z_max: 80 },
      { id: "inner-field", type: "prism", polygon: [[-15, -5], [30, -5], [30, 30], [-15, 30]], z_min: 0, z_max: 60 },
    ];
    fs.writeFileSync(config, JSON.stringify({ source: { type: "demo", cameras: "simulated" }, zones, c2: { site: DEMO_ORIGIN, outputs: [] } }));
    server = await startSkywatch(o.skywatch, o.web, tmp, ["--config", config]);
    console.log(`server: ${o.skywatch} serve on ${server.url} (db and log in ${tmp})`);
  }

  const notes = [];
  let outage = false;
  let wrongToken = false;
  // The 401s of the wrong-token step and the refused connections of the
  // outage step are expected then: notes, not errors.
  const expected = (text, msg) => {
    if (wrongToken && /status of 401/.test(msg.text())) notes.push(`wrong token: ${text}`);
    else if (outage && /WebSocket connection to .* failed|ERR_CONNECTION_REFUSED/.test(msg.text())) notes.push(`during the outage: ${text}`);
    else return false;
    return true;
  };
  const { context, page, errors } = await openBrowser(tmp, { expected });
  try {

    await page.goto(server.url + "/", { waitUntil: "load" });
    await page.locator("#token-input").waitFor({ state: "visible", timeout: 10000 });
    check("console asks for a token", true);
    // A wrong token first: refused with a message, nothing else happens.
    // (Chromium logs the 401 of the check as a failed resource load: expected
    // in this phase only.)
    wrongToken = true;
    await page.fill("#token-input", "not-a-valid-token");
    await page.click("#token-submit");
    let refused = false;
    try {
      await page.waitForFunction(() => /rejected/i.test(document.getElementById("login-error")?.textContent ?? ""), null, { timeout: 10000 });
      refused = await page.isVisible("#token-input");
    } catch {
      // reported below
    }
    wrongToken = false;
    check("a wrong token is refused", refused, (await page.textContent("#login-error")) ?? "");
    await page.fill("#token-input", server.token);
    const loginAt = Date.now();
    await page.click("#token-submit");
    await page.locator("#login").waitFor({ state: "hidden", timeout: 10000 });
    check("token accepted", true);

    // At least two confirmed tracks within the track timeout of logging in.
    const confirmed = page.locator('#track-list tbody tr[data-state="confirmed"]');
    let nTracks = 0;
    try {
      await page.waitForFunction(() => document.querySelectorAll('#track-list tbody tr[data-state="confirmed"]').length >= 2, null, {
        timeout: o.trackTimeout * 1000,
        polling: 100,
      });
      nTracks = await confirmed.count();
    } catch {
      nTracks = await confirmed.count();
    }
    const trackS = (Date.now() - loginAt) / 1000;
    check(`>= 2 confirmed tracks within ${o.trackTimeout} s`, nTracks >= 2, `${nTracks} shown after ${trackS.toFixed(1)} s`);
    if (nTracks > 0) {
      // rows are live (10+ updates a second): a click must still select
      const row = confirmed.first();
      const id = await row.getAttribute("data-track-id");
      // click this row by id: `first()` re-resolves and may be another row by then
      await page.locator(`#track-list tbody tr[data-track-id="${id}"]`).click({ timeout: 5000 });
      // the console applies the selection at its next render (animation frame)
      const selectedRow = page.locator(`#track-list tbody tr[data-track-id="${id}"].selected`);
      await selectedRow.waitFor({ timeout: 3000 }).catch(() => {});
      const selected = await selectedRow.count();
      check("clicking a track row selects it", selected === 1, `track ${id}`);
      if (!o.fake) {
        // WGS84 of the selected track, from the server's origin (GET /site):
        // the demo's tracks are within ~100 m of it.
        const geo = page.locator("#track-geo");
        await geo.waitFor({ state: "visible", timeout: 3000 }).catch(() => {});
        const text = (await geo.isVisible()) ? await geo.innerText() : "";
        const m = text.match(/([0-9.]+)° N, ([0-9.]+)° W/);
        const near = m && Math.abs(Number(m[1]) - DEMO_ORIGIN.lat_deg) < 0.01 && Math.abs(Number(m[2]) + DEMO_ORIGIN.lon_deg) < 0.01;
        check("the selected track's latitude and longitude near the site origin", Boolean(near), text);
      }
    }
    if (nTracks > 0) {
      // Classes (docs/console.md "Classes"): every row names one; unticking
      // the classes the shown tracks have hides them all, ticking restores.
      const classes = await page.$$eval("#track-list tbody tr", (rows) => rows.map((r) => r.getAttribute("data-class")));
      const known = classes.every((c) => ["drone", "bird", "aircraft", "unknown"].includes(c ?? ""));
      check("every track row has a class", known && classes.length > 0, classes.join(","));
      const present = [...new Set(classes)];
      for (const c of present) await page.uncheck(`#class-filter input[data-class="${c}"]`);
      const hidden = await page
        .waitForFunction(
          (cs) => ![...document.querySelectorAll("#track-list tbody tr")].some((r) => cs.includes(r.getAttribute("data-class") ?? "")),
          present,
          { timeout: 3000 },
        )
        .then(() => true)
        .catch(() => false);
      for (const c of present) await page.check(`#class-filter input[data-class="${c}"]`);
      const back = await page
        .waitForFunction(() => document.querySelectorAll("#track-list tbody tr").length > 0, null, { timeout: 3000 })
        .then(() => true)
        .catch(() => false);
      check("the class filter hides and restores tracks", hidden && back, `classes ${present.join(",")}`);
    }
    const connState = await page.getAttribute("#conn-state", "data-state");
    check("WebSocket live", connState === "live", `state ${connState}`);

    // Camera panels: the real server sends each camera's image
    // (GET /cameras/{id}/image); the test double has none (204).
    if (!o.fake) {
      let imageDetail = "";
      let imagesOk = false;
      try {
        await page.waitForFunction(
          () => {
            const panels = [...document.querySelectorAll("#camera-panels .cam-panel")];
            return panels.length > 0 && panels.every((p) => p.dataset.imageT !== undefined);
          },
          null,
          { timeout: 10000, polling: 200 },
        );
        // Drawn, not only fetched: the panel's centre is the image's, not the
        // empty image circle's colour (#111a24).
        const centres = await page.evaluate(() =>
          [...document.querySelectorAll("#camera-panels .cam-panel")].map((p) => {
            const c = p.querySelector("canvas");
            const px = c.getContext("2d").getImageData(Math.floor(c.width / 2), Math.floor(c.height / 2), 1, 1).data;
            return { camera: p.dataset.camera, t: p.dataset.imageT, rgb: [px[0], px[1], px[2]] };
          }),
        );
        imagesOk = centres.every((c) => !(c.rgb[0] === 0x11 && c.rgb[1] === 0x1a && c.rgb[2] === 0x24));
        imageDetail = centres.map((c) => `${c.camera} t ${c.t} centre rgb ${c.rgb.join(",")}`).join("; ");
      } catch (e) {
        imageDetail = `not every panel shows an image within 10 s (${e instanceof Error ? e.message.split("\n")[0] : e})`;
      }
      check("camera panels show the cameras' images", imagesOk, imageDetail);
    }

    // Acknowledge an alert through the UI; the server must agree.
    const ackButton = page.locator('.alert[data-acknowledged="false"] button.ack').first();
    let acked = false;
    let detail = "";
    try {
      await ackButton.waitFor({ state: "visible", timeout: o.alertTimeout * 1000 });
      const item = ackButton.locator("xpath=ancestor::div[contains(@class,'alert')][1]");
      const id = await item.getAttribute("data-alert-id");
      // The list re-renders as alerts arrive (newest unacknowledged first), so
      // click the button of this alert, not whatever is first by then.
      await page.locator(`.alert[data-alert-id="${id}"] button.ack`).click({ timeout: 5000 });
      await page.locator(`.alert[data-alert-id="${id}"][data-acknowledged="true"]`).waitFor({ timeout: 5000 });
      const r = await fetch(`${server.url}/api/v1/alerts`, { headers: { Authorization: `Bearer ${server.token}` } });
      const list = await r.json();
      const a = Array.isArray(list) ? list.find((x) => String(x.id) === id) : null;
      acked = !!a && a.acknowledged === true;
      detail = `alert ${id}: server says acknowledged=${a ? a.acknowledged : "missing"}${a?.acknowledged_by ? ` by ${a.acknowledged_by}` : ""}`;
    } catch (e) {
      detail = `no acknowledgeable alert within ${o.alertTimeout} s (${e instanceof Error ? e.message.split("\n")[0] : e})`;
    }
    check("an alert can be acknowledged", acked, detail);

    // History playback of the last 30 s.
    await page.fill("#hist-from", "-30");
    await page.fill("#hist-to", "now");
    await page.click("#hist-load");
    let histText = "";
    try {
      await page.waitForFunction(() => /points of \d+ tracks|No stored track points/.test(document.getElementById("hist-status")?.textContent ?? ""), null, { timeout: 10000 });
    } catch {
      // reported below
    }
    histText = (await page.textContent("#hist-status")) ?? "";
    const m = histText.match(/^(\d+) points of (\d+) tracks/);
    check("history playback loads stored points", !!m && Number(m[1]) > 0, histText.trim());
    if (m) {
      const mode = await page.getAttribute("#mode-state", "data-state");
      check("playback mode shown", mode === "playback", `mode ${mode}`);
      await page.waitForTimeout(1500);
      await page.screenshot({ path: path.join(o.artifacts, "console-playback.png") });
      await page.click("#hist-live");
    }

    // Fake only: an outage of the server; the console must show it and
    // reconnect by itself. Chromium logs the refused WebSocket attempts of
    // the outage as console errors: those (and only those) are expected then.
    if (o.fake) {
      outage = true;
      const down = server.outage(3000);
      let sawDown = false;
      try {
        await page.waitForFunction(() => document.getElementById("conn-state")?.dataset.state !== "live", null, { timeout: 5000, polling: 50 });
        sawDown = true;
      } catch {
        // reported below
      }
      await down;
      let back = false;
      try {
        await page.waitForFunction(() => document.getElementById("conn-state")?.dataset.state === "live", null, { timeout: 20000, polling: 100 });
        back = true;
      } catch {
        // reported below
      }
      outage = false;
      const t1 = await page.textContent("#clock");
      await page.waitForTimeout(1000);
      const t2 = await page.textContent("#clock");
      check("reconnects after a server outage", sawDown && back && t1 !== t2, `down seen ${sawDown}, live again ${back}, frames flowing ${t1 !== t2}`);
    }

    // Both views, screenshots.
    await page.waitForTimeout(1000);
    const has3d = !(await page.isDisabled("#view-3d"));
    if (has3d) {
      await page.click("#view-3d");
      await page.waitForTimeout(1500);
      await page.screenshot({ path: path.join(o.artifacts, "console-3d.png") });
    } else {
      notes.push("WebGL unavailable in this Chromium: 3D view not exercised");
    }
    await page.click("#view-plan");
    await page.waitForTimeout(1000);
    if (!o.fake) {
      // The coverage layer (POST /plan of the active rig): appears, then
      // follows the altitude chosen.
      const note = async (want) => {
        try {
          await page.waitForFunction((w) => document.querySelector("#coverage-note")?.textContent?.includes(w), want, { timeout: 10000 });
        } catch {
          // reported by the check below
        }
        return (await page.textContent("#coverage-note")) ?? "";
      };
      await page.selectOption("#coverage-alt", "50");
      const at50 = await note("at 50 m: median");
      await page.selectOption("#coverage-alt", "100");
      const at100 = await note("at 100 m: median");
      check("the coverage layer appears and follows the altitude", at50.includes("at 50 m: median") && at100.includes("at 100 m: median"), `${at50} | ${at100}`);
      await page.screenshot({ path: path.join(o.artifacts, "console-coverage.png") });
      await page.selectOption("#coverage-alt", "");
    }
    const shot = path.join(o.artifacts, "console.png");
    await page.screenshot({ path: shot });
    console.log(`screenshot: ${shot}`);

    for (const n of notes) console.log(`note: ${n}`);
    check("no console errors", errors.length === 0, errors.length ? errors.slice(0, 10).join(" | ") : "");
  } finally {
    await context.close();
    const code = await server.close();
    if (!o.fake && code !== 0) console.log(`note: skywatch serve exited with ${code} on SIGTERM`);
    if (!o.keep) fs.rmSync(tmp, { recursive: true, force: true });
  }
}

await run(main);
