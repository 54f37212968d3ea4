// Browser test of the console's planner (docs/console.md "Planner") against a
// real `skywatch serve` (the demo site), in Debian's Chromium through
// playwright-core.
//
//   node tests/e2e/planner_e2e.mjs --skywatch build/x/server/skywatch --web build/x/web-dist
//
// Options: --web DIR (built console, default web/dist), --artifacts DIR
// (screenshots; default build/test-artifacts/e2e), --keep (leave the temp
// folder).
//
// Checks: the planner opens on a proposal equal to the active layout (its
// median bound the same as the active layout's map beside it, over the same
// grid); dragging a camera on the proposal's map moves it (the x, y fields
// follow by the dragged distance) and its coverage layer is recomputed (the
// median bound shown changes, and equals POST /plan of the moved layout);
// the two maps and the difference line are shown side by side; "Keep as B"
// compares with the kept proposal (difference 0); the suggested camera can be
// accepted into the proposal (one more camera, median bound smaller); the
// active rig on the server is unchanged (GET /rig the same text before and
// after); no console errors.
// Prints one line per check and "N passed, M failed"; exit 0 only if all pass.
import fs from "node:fs";
import path from "node:path";
import { makeChecks, openBrowser, parseE2eArgs, prepareRun, startSkywatch } from "./e2e_common.mjs";

const { check, run } = makeChecks();

async function main() {
  const o = parseE2eArgs(process.argv.slice(2), import.meta.url);
  const tmp = prepareRun(o, "planner");
  const server = await startSkywatch(o.skywatch, o.web, tmp, ["--demo-cameras", "simulated"]);
  console.log(`server: ${o.skywatch} serve on ${server.url}`);
  const auth = { headers: { Authorization: `Bearer ${server.token}` } };
  const getRig = async () => (await fetch(server.url + "/api/v1/rig", auth)).text();
  const { context, page, errors } = await openBrowser(tmp);
  try {
    const rigBefore = await getRig();
    const active = JSON.parse(rigBefore);
    await page.goto(server.url + "/", { waitUntil: "load" });
    await page.fill("#token-input", server.token);
    await page.click("#token-submit");
    await page.locator("#login").waitFor({ state: "hidden", timeout: 10000 });
    const tOpen = Date.now();
    await page.click("#open-planner");

    const map = (name) => `#planner [data-map="${name}"]`;
    const median = async (name) => Number(await page.getAttribute(map(name), "data-median"));
    // Waits until the map is idle and its median satisfies `ok(median)`.
    const settle = async (name, other = null, timeout = 15000) => {
      await page
        .waitForFunction(
          ([sel, prev]) => {
            const el = document.querySelector(sel);
            return el && el.dataset.busy === "false" && el.dataset.median !== "" && (prev === null || Number(el.dataset.median) !== prev);
          },
          [map(name), other],
          { timeout, polling: 50 },
        )
        .catch(() => {});
      return median(name);
    };
    const m0 = await settle("proposal");
    const mActive = await settle("compare");
    console.log(`planner: both maps in ${Date.now() - tOpen} ms after opening`);
    check("the proposal starts as the active layout (same median bound, same grid)", m0 > 0 && m0 === mActive, `proposal ${m0} m, active ${mActive} m`);

    // Drag cam1 of the proposal 150 px east and 100 px south on its map.
    const canvas = page.locator(`${map("proposal")} canvas`);
    const box = await canvas.boundingBox();
    const cams = JSON.parse((await canvas.getAttribute("data-cameras")) ?? "{}");
    const cam = Object.keys(cams)[0];
    const [px, py] = cams[cam];
    const x0 = Number(await page.inputValue("#pl-x"));
    const y0 = Number(await page.inputValue("#pl-y"));
    const t0 = Date.now();
    await page.mouse.move(box.x + px, box.y + py);
    await page.mouse.down();
    for (let k = 1; k <= 6; ++k) await page.mouse.move(box.x + px + 25 * k, box.y + py + (50 * k) / 3);
    await page.mouse.up();
    const tUp = Date.now();
    const m1 = await settle("proposal", m0);
    const dragMs = Date.now() - t0;
    console.log(`planner: drag ${tUp - t0} ms (6 moves), then the new median in ${Date.now() - tUp} ms`);
    const x1 = Number(await page.inputValue("#pl-x"));
    const y1 = Number(await page.inputValue("#pl-y"));
    const cams1 = JSON.parse((await canvas.getAttribute("data-cameras")) ?? "{}");
    const moved = cams1[cam] && Math.abs(cams1[cam][0] - (px + 150)) <= 2 && Math.abs(cams1[cam][1] - (py + 100)) <= 2;
    // metres per pixel from the grid: 200 m over the square drawn
    check(
      `dragging ${cam} moves it east and south on the map and in the fields`,
      moved && x1 - x0 > 5 && y1 - y0 < -3 && Math.abs((x1 - x0) / (y0 - y1) - 1.5) < 0.1,
      `${cam} at ${JSON.stringify(cams1[cam])} px (from ${px}, ${py}); x ${x0} -> ${x1}, y ${y0} -> ${y1} m`,
    );
    check("the proposal's coverage layer is recomputed (median bound changes)", m1 > 0 && Math.abs(m1 - m0) / m0 > 0.01, `median ${m0} -> ${m1} m, ${dragMs} ms from the drag's start`);
    // The number shown is POST /plan's for the moved layout over the same grid.
    const proposal = JSON.parse(JSON.stringify(active));
    const c = proposal.cameras.find((q) => q.id === cam);
    c.pose.t_wc = [x1, y1, c.pose.t_wc[2]];
    const centre = [0, 1].map((i) => active.cameras.reduce((s, q) => s + q.pose.t_wc[i], 0) / active.cameras.length);
    const r = await fetch(server.url + "/api/v1/plan", {
      method: "POST",
      headers: { ...auth.headers, "Content-Type": "application/json" },
      body: JSON.stringify({ rig: proposal, options: { altitudes_m: [50], grid: 60, extent_m: 200, centre_m: centre } }),
    });
    const direct = (await r.json()).altitudes?.[0]?.bound_rms_stats?.median;
    // the fields show x, y to 0.01 m: the server's median of that layout within 1 %
    check("the median shown is the server's plan of the moved layout", Math.abs(direct - m1) / m1 < 0.01, `shown ${m1} m, POST /plan ${direct} m`);

    // Side by side: both maps drawn, the difference line, the same colour scale.
    const captions = await page.locator("#planner .cov-caption").allTextContents();
    const diff = (await page.textContent("#pl-diff")) ?? "";
    const delta = Number(await page.getAttribute("#pl-diff", "data-median-delta"));
    check(
      "two maps side by side with the difference of their median bounds",
      captions.length === 2 && captions.every((t) => /median bound [\d.]+ m, covered [\d.]+ %/.test(t)) && /median bound [+-][\d.]+ m/.test(diff) && Math.abs(delta - (m1 - mActive)) < 1e-9,
      `${captions.join(" | ")} | ${diff}`,
    );
    await page.screenshot({ path: path.join(o.artifacts, "planner.png") });

    // Keep as B: the right map is the kept proposal, the difference 0.
    await page.click("#pl-keep");
    await page.waitForFunction(() => document.querySelector("#pl-diff")?.textContent?.includes("proposal B"), null, { timeout: 15000 }).catch(() => {});
    const mB = await settle("compare", mActive);
    check("Keep as B compares the proposal with the kept one", mB === m1 && Number(await page.getAttribute("#pl-diff", "data-median-delta")) === 0, (await page.textContent("#pl-diff")) ?? "");

    // One more camera suggested, drawn dashed, accepted into the proposal.
    await page.click("#pl-suggest");
    await page.waitForFunction(() => !document.querySelector("#pl-accept")?.disabled, null, { timeout: 20000 }).catch(() => {});
    const note = (await page.textContent("#pl-suggestion")) ?? "";
    const ghost = JSON.parse((await canvas.getAttribute("data-cameras")) ?? "{}");
    await page.click("#pl-accept", { timeout: 2000 }).catch(() => {});
    const m2 = await settle("proposal", m1, 20000);
    const ids = await page.locator("#pl-cam option").allTextContents();
    check(
      "the suggested camera is shown and accepted: one more camera, a smaller median bound",
      "suggested" in ghost && ids.length === active.cameras.length + 1 && m2 < m1,
      `${note} | cameras ${ids.join(",")} | median ${m1} -> ${m2} m`,
    );
    // accepted with the suggested aim: the fields read the tilt and azimuth the server gave
    const [, tilt, azimuth] = /tilt ([\d.]+)° towards ([\d.]+)°/.exec(note) ?? [];
    const aim = [Number(await page.inputValue("#pl-tilt")), Number(await page.inputValue("#pl-azimuth"))];
    check("the accepted camera has the suggested tilt and azimuth", tilt !== undefined && Math.abs(aim[0] - Number(tilt)) < 0.05 && Math.abs(aim[1] - Number(azimuth)) < 0.05, `suggested ${tilt}° towards ${azimuth}°, fields ${aim.join(", ")}`);
    await page.screenshot({ path: path.join(o.artifacts, "planner-suggested.png") });
    await page.click("#pl-close");

    const rigAfter = await getRig();
    check("the active rig on the server is unchanged (GET /rig)", rigAfter === rigBefore, `${rigBefore.length} -> ${rigAfter.length} bytes`);
    check("no console errors", errors.length === 0, errors.slice(0, 10).join(" | "));
  } catch (e) {
    check("planner walk", false, String(e));
  } finally {
    await context.close();
    await server.close();
    if (!o.keep) fs.rmSync(tmp, { recursive: true, force: true });
  }
}

await run(main);
