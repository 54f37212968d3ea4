// End-to-end test of the calibration wizard (web/src/views/wizard.ts) in
// Debian's Chromium against a real `skywatch serve` (demo site: the
// simulated calibration flight, 2 fps x 30 s, rendered in the server).
//
//   node tests/e2e/wizard_e2e.mjs --skywatch build/x/server/skywatch --web web/dist [--artifacts DIR]
//
// Walks the six steps (cameras with cam1's intrinsics calibrated from
// chessboard images uploaded in the file input, baselines, lamp flight,
// solve, review, save with a site origin); on the way checks that bad input gets the server's message on the
// page (a missing baseline, a solve before the flight), that reloading the
// page resumes at the same step, and at the end that the active layout
// (GET /api/v1/rig) matches the simulator's truth (skywatch simulate
// --observations-only of the same scenario writes its rig.json) within
// 0.05 degrees and 0.5 % of the 12 m baseline. A screenshot of every step
// goes to DIR/wizard-N-step.png. Prints one line per check and exits 0 only
// if all pass.
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { makeChecks, openBrowser, parseE2eArgs, prepareRun, startSkywatch } from "./e2e_common.mjs";

const { check, failures, run } = makeChecks();

// The simulator's truth for the demo flight: same preset, same shortening
// as server/app/demo_calibration.h.
function truthRig(bin, tmp) {
  const preset = JSON.parse(execFileSync(bin, ["simulate", "--print-preset", "calibration-flight"], { encoding: "utf8" }));
  preset.frame_rate = 2;
  preset.duration_s = 30;
  fs.writeFileSync(path.join(tmp, "scenario.json"), JSON.stringify(preset));
  execFileSync(bin, ["simulate", "--scenario", path.join(tmp, "scenario.json"), "--out", path.join(tmp, "truth"), "--observations-only"]);
  return JSON.parse(fs.readFileSync(path.join(tmp, "truth/rig.json"), "utf8"));
}

const mul = (A, B) => [0, 1, 2].flatMap((r) => [0, 1, 2].map((c) => A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c]));
const tr = (A) => [0, 1, 2].flatMap((r) => [0, 1, 2].map((c) => A[3 * c + r]));
const apply = (A, v) => [0, 1, 2].map((r) => A[3 * r] * v[0] + A[3 * r + 1] * v[1] + A[3 * r + 2] * v[2]);

// Worst rotation (deg) and centre error (fraction of 12 m) of `got` against
// `truth` re-expressed in its first camera's frame.
function rigErrors(got, truth) {
  const R1 = truth.cameras[0].pose.R_wc;
  const t1 = truth.cameras[0].pose.t_wc;
  let rot = 0;
  let rel = 0;
  truth.cameras.forEach((tc, i) => {
    const R = mul(tr(R1), tc.pose.R_wc);
    const t = apply(tr(R1), tc.pose.t_wc.map((v, k) => v - t1[k]));
    const g = got.cameras[i].pose;
    const D = mul(tr(g.R_wc), R);
    const cos = Math.min(1, Math.max(-1, (D[0] + D[4] + D[8] - 1) / 2));
    rot = Math.max(rot, (Math.acos(cos) * 180) / Math.PI);
    rel = Math.max(rel, Math.hypot(...g.t_wc.map((v, k) => v - t[k])) / 12);
  });
  return { rot, rel };
}

async function main() {
  const o = parseE2eArgs(process.argv.slice(2), import.meta.url);
  const tmp = prepareRun(o, "wizard");
  const truth = truthRig(o.skywatch, tmp);
  const server = await startSkywatch(o.skywatch, o.web, tmp, ["--demo-cameras", "simulated"]);
  console.log(`server: ${o.skywatch} serve on ${server.url} (db and log in ${tmp})`);
  // The 4xx answers the test provokes are logged by Chromium as failed loads.
  const { context, page, errors } = await openBrowser(tmp, {
    viewport: { width: 1500, height: 1100 },
    expected: (text, msg) => /status of 40[09]/.test(msg.text()),
  });
  let shot = 0;
  try {
    // The wizard is a scrolling overlay: grow the viewport to its height for the shot.
    const screenshot = async (name) => {
      const height = await page.evaluate(() => document.getElementById("wizard")?.scrollHeight ?? 0);
      await page.setViewportSize({ width: 1500, height: Math.max(1100, Math.min(4000, height + 40)) });
      await page.screenshot({ path: path.join(o.artifacts, `wizard-${++shot}-${name}.png`), fullPage: true });
      await page.setViewportSize({ width: 1500, height: 1100 });
    };
    const error = async () => (await page.textContent("#wz-error")) ?? "";
    const waitStep = async (step, timeout = 10000) => {
      await page.waitForSelector(`#wz-page[data-step="${step}"]`, { timeout });
    };

    await page.goto(server.url + "/", { waitUntil: "load" });
    await page.fill("#token-input", server.token);
    await page.click("#token-submit");
    await page.locator("#login").waitFor({ state: "hidden", timeout: 10000 });
    await page.click("#open-wizard");
    await waitStep("cameras");
    check("wizard opens at step 1 with the site's cameras", (await page.locator("input[data-cam]").count()) === 4);
    await page.waitForFunction(() => document.querySelectorAll("#wz-camera-views [data-cam]").length === 4, null, { timeout: 15000 });
    const liveImages = await page.locator('#wz-camera-views [data-live="image"]').count();
    check("step 1 shows a live image of every camera", liveImages === 4, `${liveImages} of 4 with an image`);
    await screenshot("cameras");

    // Step 1, cam1's intrinsics from chessboard images chosen in the file
    // input: the demo site's set (rendered through the simulator's camera)
    // and a text file, which is refused by name.
    await page.click('button[data-board="cam1"]');
    await page.waitForSelector('#wz-board[data-cam="cam1"]');
    const auth = { headers: { Authorization: `Bearer ${server.token}` } };
    const demo = await (await fetch(server.url + "/api/v1/calibration/chessboard/cam1/demo", auth)).json();
    const boardFiles = demo.images.map((im) => ({ name: im.name, mimeType: im.type, buffer: Buffer.from(im.data, "base64") }));
    // A grey 1024 x 1024 PNG: an image of the right size without a board.
    const blank = await page.evaluate(() => {
      const c = document.createElement("canvas");
      c.width = c.height = 1024;
      const g = c.getContext("2d");
      g.fillStyle = "#555";
      g.fillRect(0, 0, 1024, 1024);
      return c.toDataURL("image/png").replace(/^data:[^,]*,/, "");
    });
    await page.setInputFiles("#wz-board-files", [
      { name: "notes.txt", mimeType: "text/plain", buffer: Buffer.from("not an image") },
      { name: "blank.png", mimeType: "image/png", buffer: Buffer.from(blank, "base64") },
      ...boardFiles,
    ]);
    await page.waitForFunction((n) => document.querySelectorAll("#wz-board-images li").length === n, boardFiles.length + 1, { timeout: 60000 });
    check("a file that is not an image is refused by name", /'notes.txt' is not an image/.test(await error()), await error());
    check("an image without the board is named in the page", /blank.png: the 9 x 6 board was not found/.test(await error()));
    await page.click("#wz-board-calibrate");
    await page.waitForFunction(() => /RMS \d/.test(document.getElementById("wz-board-result")?.textContent ?? ""), null, { timeout: 30000 });
    const boardResult = (await page.textContent("#wz-board-result")) ?? "";
    const boardRms = Number(/RMS ([\d.]+) px/.exec(boardResult)?.[1]);
    check("cam1 calibrated from the chessboard images, RMS shown", boardRms > 0 && boardRms < 0.15, boardResult);
    await screenshot("intrinsics");
    // cam2 with two images: too few views, said in the page.
    await page.click('button[data-board="cam2"]');
    await page.waitForSelector('#wz-board[data-cam="cam2"]');
    await page.setInputFiles("#wz-board-files", boardFiles.slice(0, 2));
    await page.waitForFunction(() => document.querySelectorAll("#wz-board-images li").length === 2, null, { timeout: 30000 });
    await page.click("#wz-board-calibrate");
    await page.waitForFunction(() => /at least 3 are needed/.test(document.getElementById("wz-error")?.textContent ?? ""), null, { timeout: 10000 });
    check("too few chessboard views are refused with a message", true, await error());
    await page.selectOption('select.wz-source[data-cam="cam1"]', "chessboard");
    await page.click("#wz-cameras-next");
    await waitStep("baselines");

    // Step 2: a missing baseline is refused in the page.
    await page.click("#wz-baselines-next");
    check("a missing baseline is refused with a message", /at least one measured distance/.test(await error()), await error());
    const rows = page.locator("tr[data-row]");
    await rows.nth(0).locator(".wz-a").selectOption("cam1");
    await rows.nth(0).locator(".wz-b").selectOption("cam2");
    await rows.nth(0).locator(".wz-d").fill("12.01");
    await rows.nth(1).locator(".wz-a").selectOption("cam1");
    await rows.nth(1).locator(".wz-b").selectOption("cam3");
    await rows.nth(1).locator(".wz-d").fill("11.99");
    await screenshot("baselines");
    await page.click("#wz-baselines-next");
    await waitStep("flight");

    // A solve before any flight: the server's message is shown.
    await page.click("#wz-step-solve", { timeout: 1000 }).catch(() => {}); // disabled: the click times out
    const solveLocked = await page.isDisabled("#wz-step-solve");
    check("the solve step is locked before the flight", solveLocked);

    // Leaving and coming back resumes at the flight step.
    await page.reload({ waitUntil: "load" });
    await page.click("#open-wizard");
    await waitStep("flight");
    check("reloading the page resumes at the lamp flight", true);

    // Step 3: the lamp flight with live coverage and guidance.
    await page.click("#wz-flight-start");
    await page.waitForFunction(() => /running/.test(document.getElementById("wz-flight-status")?.textContent ?? ""), null, { timeout: 20000 });
    await page.waitForFunction(() => /done/.test(document.getElementById("wz-flight-status")?.textContent ?? ""), null, { timeout: 180000 });
    const guidance = (await page.textContent("#wz-guidance")) ?? "";
    check("guidance says there are enough spots", /enough spots: \d+ \/ 40/.test(guidance), guidance.replace(/\s+/g, " ").slice(0, 200));
    check("coverage is drawn for every camera", (await page.locator("#wz-coverage canvas").count()) === 4);
    await page.waitForFunction(() => document.querySelectorAll('#wz-flight-views [data-live="image"]').length === 4, null, { timeout: 15000 }).catch(() => {});
    const flightViews = await page.locator('#wz-flight-views [data-live="image"]').allTextContents();
    check("the flight's newest frame of every camera is shown with the lamp's spot", flightViews.length === 4 && flightViews.every((t) => /lamp at \d+, \d+/.test(t)), flightViews.join(" | "));
    await screenshot("flight");
    await page.click("#wz-flight-next");
    await waitStep("solve");

    // Step 4: solve with progress.
    await page.click("#wz-solve");
    await page.waitForFunction(() => /done/.test(document.getElementById("wz-solve-status")?.textContent ?? ""), null, { timeout: 60000 });
    await screenshot("solve");
    await page.click("#wz-solve-next");
    await waitStep("review");

    // Step 5: review.
    const reviewRows = await page.locator("#wz-review-cams tbody tr").allTextContents();
    check("review lists four calibrated cameras", reviewRows.length === 4 && reviewRows.every((r) => /calibrated|reference/.test(r)), reviewRows.join(" | "));
    check("residual histogram plotted (uPlot)", (await page.locator("#wz-histogram .uplot").count()) === 1);
    const review = await (await fetch(server.url + "/api/v1/calibration/review", auth)).json();
    const worstRms = Math.max(...review.cameras.map((c) => c.reprojection_rms_px));
    const range = 20 * review.histogram_bin_px;
    check("histogram bins scale with the RMS (20 bins over 4-10 x the worst)", range >= 4 * worstRms && range <= 10 * worstRms, `worst RMS ${worstRms.toFixed(4)} px, bins of ${review.histogram_bin_px} px`);
    await page.waitForSelector("#wz-cloud[data-view]", { timeout: 15000 });
    const cloudView = await page.getAttribute("#wz-cloud", "data-view");
    const cloudCanvas = await page.locator("#wz-cloud canvas").count();
    check("cameras and lamp points drawn (3D view, or plan without WebGL)", cloudCanvas === 1, `${cloudView}: ${(await page.textContent("#wz-cloud-note")) ?? ""}`);
    // The coverage of the cameras as solved: the planner's map of the review's rig.
    const solved = '#wz-plan-map [data-map="solved"]';
    await page.waitForFunction((sel) => document.querySelector(sel)?.dataset.median, solved, { timeout: 15000 }).catch(() => {});
    const solvedMedian = Number(await page.getAttribute(solved, "data-median"));
    const plan = await (
      await fetch(server.url + "/api/v1/plan", {
        method: "POST",
        headers: { ...auth.headers, "Content-Type": "application/json" },
        body: JSON.stringify({ rig: review.rig, options: { altitudes_m: [50], grid: 60, extent_m: 200 } }),
      })
    ).json();
    const direct = plan.altitudes?.[0]?.bound_rms_stats?.median;
    check("the review shows the solved layout's coverage at 50 m (POST /plan of its rig)", solvedMedian > 0 && solvedMedian === direct, `${(await page.textContent(`${solved} .cov-caption`)) ?? ""} | POST /plan ${direct} m`);
    await screenshot("review");
    await page.click("#wz-accept");
    await waitStep("save");

    // Step 6: save with the site's WGS84 origin; the active layout is the
    // simulator's truth. A latitude out of range first gets the rig reader's message.
    await page.fill("#wz-site-lat", "95");
    await page.fill("#wz-site-lon", "-1.8262");
    await page.fill("#wz-site-alt", "100.5");
    await page.click("#wz-save");
    const siteError = (await page.textContent("#wz-error")) ?? "";
    check("a site origin out of range is refused naming the field", /site\.lat_deg: out of range/.test(siteError), siteError);
    await page.fill("#wz-site-lat", "51.1789");
    await page.click("#wz-save");
    await page.waitForFunction(() => /saved as version \d+/.test(document.getElementById("wz-saved")?.textContent ?? ""), null, { timeout: 10000 });
    await page.waitForSelector("#wz-layouts tbody tr", { timeout: 10000 });
    await screenshot("save");
    const rig = await (await fetch(server.url + "/api/v1/rig", { headers: { Authorization: `Bearer ${server.token}` } })).json();
    const e = rigErrors(rig, truth);
    check("the layout is saved with the site origin", rig.site?.lat_deg === 51.1789 && rig.site?.lon_deg === -1.8262 && rig.site?.alt_m === 100.5, JSON.stringify(rig.site));
    const state = await (await fetch(server.url + "/api/v1/calibration", { headers: { Authorization: `Bearer ${server.token}` } })).json();
    const fitted = state.site_cameras[0].chessboard.params;
    const used = rig.cameras[0].intrinsics;
    check("the solve used cam1's chessboard intrinsics", used.fx === fitted[0] && used.cx === fitted[2] && state.site_cameras[0].intrinsics_from === "chessboard", `fx ${used.fx} vs ${fitted[0]}`);
    check("active layout matches the truth within 0.05 deg and 0.5 %", e.rot < 0.05 && e.rel < 0.005, `rotation ${e.rot.toFixed(4)} deg, centre ${(100 * e.rel).toFixed(3)} %`);
    const versions = await page.locator("#wz-layouts tbody tr").count();
    check("earlier layout versions are listed", versions >= 2, `${versions} versions`);
    check("no console errors", errors.length === 0, errors.join(" | "));
  } catch (e) {
    check("wizard walk", false, String(e));
  } finally {
    await context.close();
    await server.close();
  }
  if (!o.keep && failures() === 0) fs.rmSync(tmp, { recursive: true, force: true });
}

await run(main);
