// Browser test of the console's recovery panel (docs/console.md "Recovery")
// against a real `skywatch serve` (the demo site and its cooperative drone),
// in Debian's Chromium through playwright-core.
//
//   node tests/e2e/recovery_e2e.mjs --skywatch build/x/server/skywatch --web build/x/web-dist
//
// Options: --web DIR (built console, default web/dist), --artifacts DIR
// (screenshots; default build/test-artifacts/e2e), --keep (leave the temp
// folder).
//
// Checks: with a viewer token the panel shows the status but every button is
// disabled; with the admin token: pick the drone's track in the track list,
// Arm, Start; the phase badge goes align -> approach (the distance to the pad
// shrinks, the command shown is not zero); Abort: the badge says abort, the
// command shown is zero and the vehicle hovers (its reported position moves
// < 0.3 m over 2 s); screenshots of the approach and the abort; no console
// errors. The full landing is the server test's (tests/server/recovery_api_test.cc).
// Prints one line per check and "N passed, M failed"; exit 0 only if all pass.
import fs from "node:fs";
import path from "node:path";
import { makeChecks, openBrowser, parseE2eArgs, prepareRun, startSkywatch } from "./e2e_common.mjs";

const { check, run } = makeChecks();

async function api(server, token, method, route, body) {
  const r = await fetch(`${server.url}/api/v1${route}`, {
    method,
    headers: { Authorization: `Bearer ${token}`, "Content-Type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  return { status: r.status, data: await r.json() };
}

// The confirmed track within 3 m of the drone's loiter circle (5 m above the
// demo pad at 8.5, 8; centre 3 m east and 2 m north of it); null (and the
// tracks seen, logged) if there is none within the timeout.
async function droneTrack(server, token, timeoutMs) {
  const end = Date.now() + timeoutMs;
  let data = [];
  while (Date.now() < end) {
    ({ data } = await api(server, token, "GET", "/tracks"));
    for (const t of data) {
      const [x, y, z] = t.position;
      if (Math.hypot(x - 11.5, y - 10, z - 5) < 3 && t.state === "confirmed") return t.id;
    }
    await new Promise((r) => setTimeout(r, 200));
  }
  const seen = data.map((t) => `T${t.id} ${t.state} at ${t.position.map((v) => v.toFixed(1)).join(", ")}`);
  console.log(`no drone track within ${timeoutMs / 1000} s; tracks: ${seen.join("; ") || "none"}`);
  return null;
}

const badge = (page) => page.textContent("#recovery-phase");
const waitPhase = (page, phases, timeout) =>
  page.waitForFunction((list) => list.includes(document.getElementById("recovery-phase")?.textContent ?? ""), phases, { timeout, polling: 100 });
const kv = (page, key) => page.textContent(`#recovery-body .kv[data-key="${key}"] .v`);

async function main() {
  const o = parseE2eArgs(process.argv.slice(2), import.meta.url);
  const tmp = prepareRun(o, "recovery");
  const server = await startSkywatch(o.skywatch, o.web, tmp, ["--demo-cameras", "simulated"]);
  console.log(`server: ${o.skywatch} serve on ${server.url}`);
  const { context, page, errors } = await openBrowser(tmp);
  try {
    // Logs in as an operator would: "Change token" if a token is in use (not
    // localStorage.clear(): a page still checking its stored token writes it
    // back when the check returns, and the next load logs in with it).
    await page.goto(server.url + "/", { waitUntil: "load" });
    const login = async (token) => {
      if (await page.locator("#login").isHidden()) await page.click("#logout");
      await page.fill("#token-input", token);
      await page.click("#token-submit");
      await page.locator("#login").waitFor({ state: "hidden", timeout: 10000 });
    };
    // Picks the drone's track in the track list. Its id is asked for again
    // each time: the demo drone's track may have been replaced since.
    const pickDroneTrack = async () => {
      const end = Date.now() + 20000;
      let seen = "";
      let id = null;
      while (Date.now() < end) {
        id = await droneTrack(server, server.token, 5000);
        const row = page.locator(`#track-list tbody tr[data-track-id="${id}"]`);
        try {
          // A click on the selected row unselects it.
          if (!(await row.evaluate((r) => r.classList.contains("selected"), null, { timeout: 2000 }))) await row.click({ timeout: 2000 });
          return id;
        } catch {
          seen = await page.evaluate(() => {
            const rows = [...document.querySelectorAll("#track-list tbody tr")].map((r) => r.dataset.trackId).join(",");
            const text = (id) => document.getElementById(id)?.textContent ?? "";
            return `rows [${rows}], login ${document.getElementById("login")?.hidden ? "hidden" : "shown"}, ${text("conn-state")}, ${text("engine-state")}, ${text("mode-state")}, status "${text("status-msg")}"`;
          });
        }
      }
      throw new Error(`the drone's track ${id} never appeared in the track list: ${seen}`);
    };

    if (!check("the demo drone is tracked", (await droneTrack(server, server.token, 20000)) !== null)) return;

    // A viewer sees the status, commands nothing.
    const viewer = await api(server, server.token, "POST", "/tokens", { role: "viewer", label: "e2e viewer" });
    await login(viewer.data.token);
    await pickDroneTrack();
    await page.waitForFunction(() => /read only/.test(document.getElementById("recovery-hint")?.textContent ?? ""), null, { timeout: 10000 });
    const disabled = await page.evaluate(() => ["arm", "start", "abort"].map((b) => document.getElementById(`recovery-${b}`).disabled));
    check("viewer token: Arm, Start and Abort disabled", disabled.every(Boolean), JSON.stringify(disabled));

    // The admin arms the drone's track and starts.
    await login(server.token);
    await pickDroneTrack();
    await page.waitForFunction(() => !document.getElementById("recovery-arm").disabled, null, { timeout: 10000 });
    await page.click("#recovery-arm");
    await page.waitForFunction(() => !document.getElementById("recovery-start").disabled, null, { timeout: 10000 });
    check("armed", /^T\d+$/.test((await kv(page, "track")) ?? ""), await kv(page, "track"));
    const before = await api(server, server.token, "GET", "/recovery");
    await page.click("#recovery-start");
    await waitPhase(page, ["align", "approach"], 10000);
    check("start: guidance aligns the drone", true, await badge(page));
    await waitPhase(page, ["approach", "descend"], 20000);
    // The approach has begun: wait (at most 15 s) until it has brought the
    // drone 0.5 m nearer the pad than at Start, then read the panel.
    let during = await api(server, server.token, "GET", "/recovery");
    for (const end = Date.now() + 15000; Date.now() < end && during.data.distance_horizontal_m > before.data.distance_horizontal_m - 0.5; ) {
      await page.waitForTimeout(200);
      during = await api(server, server.token, "GET", "/recovery");
    }
    await page.waitForTimeout(300);  // the panel shows the next stream message
    const toPad = await kv(page, "to pad");
    const command = (await kv(page, "command")) ?? "";
    check(
      "approach: the distance to the pad shrinks, shown live",
      during.data.distance_horizontal_m < before.data.distance_horizontal_m - 0.3 && /m horizontal/.test(toPad ?? ""),
      `${before.data.distance_horizontal_m.toFixed(2)} -> ${during.data.distance_horizontal_m.toFixed(2)} m; panel: ${toPad}`,
    );
    check("approach: a non-zero command is shown", !/^v 0\.00, 0\.00, 0\.00/.test(command) && /m\/s/.test(command), command);
    await page.screenshot({ path: path.join(o.artifacts, "recovery-approach.png") });

    // Abort at once: hover.
    await page.click("#recovery-abort");
    await waitPhase(page, ["abort"], 5000);
    const abortedCommand = (await kv(page, "command")) ?? "";
    check("abort: phase abort, zero velocity commanded", /^v 0\.00, 0\.00, 0\.00/.test(abortedCommand), abortedCommand);
    await page.waitForTimeout(1000);  // the vehicle brakes (0.35 s lag)
    const p0 = (await api(server, server.token, "GET", "/recovery")).data.vehicle_position;
    await page.waitForTimeout(2000);
    const after = (await api(server, server.token, "GET", "/recovery")).data;
    const moved = Math.hypot(...after.vehicle_position.map((v, k) => v - p0[k]));
    check("abort: the drone hovers", after.phase === "abort" && moved < 0.3, `moved ${moved.toFixed(3)} m in 2 s, ${after.distance_vertical_m?.toFixed(2)} m above the pad`);
    const shot = path.join(o.artifacts, "recovery-abort.png");
    await page.screenshot({ path: shot });
    console.log(`screenshot: ${shot}`);
    const audit = await api(server, server.token, "GET", "/audit");
    const actions = audit.data.map((e) => e.action).filter((a) => a.startsWith("recovery."));
    check("commands audit-logged", ["recovery.abort", "recovery.start", "recovery.arm"].every((a) => actions.includes(a)), actions.join(", "));
    check("no console errors", errors.length === 0, errors.slice(0, 10).join(" | "));
  } finally {
    await context.close();
    await server.close();
    if (!o.keep) fs.rmSync(tmp, { recursive: true, force: true });
  }
}

await run(main);
