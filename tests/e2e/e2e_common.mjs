// Shared by the browser tests (console, incidents, planner, recovery, wizard):
// Debian's Chromium through playwright-core, and `skywatch serve` as a child
// process.
import { spawn } from "node:child_process";
import { createRequire } from "node:module";
import crypto from "node:crypto";
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
export const repo = path.resolve(here, "../..");
const require = createRequire(path.join(repo, "web/package.json"));
export const { chromium } = require("playwright-core");

export const CHROMIUM = "/usr/bin/chromium";
export const CHROMIUM_ARGS = [
  "--headless",
  "--no-sandbox",
  "--disable-gpu",
  "--disable-quic",
  "--no-first-run",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
];

// Checks what every browser test needs (the built console in o.web and
// Chromium), creates o.artifacts and returns a new temporary folder
// skywatch-NAME-e2e-XXXXXX for the run (database, log, browser profile).
export function prepareRun(o, name) {
  if (!fs.existsSync(path.join(o.web, "index.html"))) throw new Error(`${o.web}/index.html missing: build the console first (cd web && npm run build)`);
  if (!fs.existsSync(CHROMIUM)) throw new Error(`${CHROMIUM} missing: run deploy/install-web-deps.sh`);
  fs.mkdirSync(o.artifacts, { recursive: true });
  return fs.mkdtempSync(path.join(os.tmpdir(), `skywatch-${name}-e2e-`));
}

// Access tokens in logged URLs (?access_token=...) masked.
export const maskTokens = (text) => text.replace(/access_token=[^&'"\s]+/g, "access_token=<token>");

// Launches Chromium on a fresh profile under `tmp` and returns its page and
// `errors`: every console error (with its source URL, tokens masked) and
// every uncaught page error, except the console errors `expected(text, msg)`
// claims by returning true (e.g. the 401s a test provokes on purpose).
// `viewport`, extra Chromium `args` and `acceptDownloads` as playwright's.
export async function openBrowser(tmp, { viewport = { width: 1600, height: 1000 }, args = [], acceptDownloads = false, expected = () => false } = {}) {
  const context = await chromium.launchPersistentContext(path.join(tmp, "chromium-profile"), {
    executablePath: CHROMIUM,
    headless: true,
    args: [...CHROMIUM_ARGS, ...args],
    viewport,
    acceptDownloads,
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const errors = [];
  page.on("console", (msg) => {
    if (msg.type() !== "error") return;
    const where = msg.location()?.url ?? "";
    const text = maskTokens(`${msg.text()}${where ? ` (${where})` : ""}`);
    if (!expected(text, msg)) errors.push(text);
  });
  page.on("pageerror", (e) => errors.push(`uncaught: ${e.message}`));
  return { context, page, errors };
}

// Starts `skywatch serve` on an ephemeral port (--listen 127.0.0.1:0) with a
// temporary database and an admin token from SKYWATCH_ADMIN_TOKEN; resolves
// when it prints the port it listens on (within `listenTimeoutS`), with the
// url, token, pid, database path and close(). `extraArgs` go after serve's
// own (e.g. ["--config", file]); `web` null serves no console.
export function startSkywatch(bin, web, tmp, extraArgs = [], { listenTimeoutS = 20 } = {}) {
  const token = crypto.randomBytes(24).toString("hex");
  const db = path.join(tmp, "skywatch.db");
  const args = ["serve", "--listen", "127.0.0.1:0", "--db", db, ...(web ? ["--web", web] : []), ...extraArgs];
  const child = spawn(path.resolve(bin), args, {
    env: { ...process.env, SKYWATCH_ADMIN_TOKEN: token },
    stdio: ["ignore", "pipe", "pipe"],
  });
  const log = fs.createWriteStream(path.join(tmp, "serve.log"));
  let stderr = "";
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => {
      child.kill("SIGKILL");
      reject(new Error(`skywatch serve did not report its port within ${listenTimeoutS} s; stderr:\n${stderr}`));
    }, listenTimeoutS * 1000);
    child.stdout.pipe(log);
    child.stderr.on("data", (chunk) => {
      log.write(chunk);
      stderr += chunk.toString();
      const m = stderr.match(/listening on http:\/\/([\d.]+):(\d+)/);
      if (m) {
        clearTimeout(timer);
        resolve({
          url: `http://${m[1]}:${m[2]}`,
          token,
          pid: child.pid,
          db,
          exited: () => child.exitCode !== null || child.signalCode !== null,
          stderr: () => stderr,
          async close() {
            if (child.exitCode !== null) return child.exitCode;
            const done = new Promise((r) => child.once("exit", (code, sig) => r(code ?? sig)));
            child.kill("SIGTERM");
            const t = setTimeout(() => child.kill("SIGKILL"), 10000);
            const code = await done;
            clearTimeout(t);
            return code;
          },
        });
      }
    });
    child.once("exit", (code) => {
      clearTimeout(timer);
      reject(new Error(`skywatch serve exited (${code}) before listening; stderr:\n${stderr}`));
    });
    child.once("error", (e) => {
      clearTimeout(timer);
      reject(e);
    });
  });
}


// The options every browser test takes: --skywatch PATH (or SKYWATCH_BIN),
// --web DIR (the built console; default web/dist), --artifacts DIR
// (screenshots; default $SKYWATCH_TEST_ARTIFACTS/e2e or build/test-artifacts/e2e),
// --keep (leave the temp folder), --help (the script's header comment).
// `flags` adds a script's own: {"--name": (o, next) => { o.name = next(); }};
// `defaults` their initial values; `needsSkywatch(o)` says whether the
// server binary is required.
export function parseE2eArgs(argv, script, { defaults = {}, flags = {}, needsSkywatch = () => true } = {}) {
  const o = {
    skywatch: process.env.SKYWATCH_BIN ?? "",
    web: path.join(repo, "web/dist"),
    artifacts: process.env.SKYWATCH_TEST_ARTIFACTS ? path.join(process.env.SKYWATCH_TEST_ARTIFACTS, "e2e") : path.join(repo, "build/test-artifacts/e2e"),
    keep: false,
    ...defaults,
  };
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    const next = () => {
      if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
      return argv[++i];
    };
    if (a === "--skywatch") o.skywatch = next();
    else if (a === "--web") o.web = path.resolve(next());
    else if (a === "--artifacts") o.artifacts = path.resolve(next());
    else if (a === "--keep") o.keep = true;
    else if (flags[a]) flags[a](o, next);
    else if (a === "--help" || a === "-h") {
      console.log(fs.readFileSync(fileURLToPath(script), "utf8").split("\n").filter((l) => l.startsWith("//")).join("\n"));
      process.exit(0);
    } else throw new Error(`unknown argument ${a}`);
  }
  if (needsSkywatch(o) && !o.skywatch) throw new Error("give --skywatch PATH (or SKYWATCH_BIN)");
  return o;
}

// One line per check ("PASS [12.3 s] name — detail", the time since the
// start); failures() counts the failed ones so far; finish() prints the
// totals and exits 0 only if every check passed; run(main) runs the test
// (an exception is one failed check, "test ran") and then finishes.
export function makeChecks() {
  const results = [];
  const t0 = Date.now();
  const checks = {
    check(name, ok, detail = "") {
      results.push({ name, ok });
      const at = ((Date.now() - t0) / 1000).toFixed(1);
      console.log(`${ok ? "PASS" : "FAIL"} [${at} s] ${name}${detail ? ` — ${detail}` : ""}`);
      return ok;
    },
    failures: () => results.filter((r) => !r.ok).length,
    finish() {
      const failed = checks.failures();
      console.log(`${results.length - failed} passed, ${failed} failed`);
      process.exit(failed === 0 ? 0 : 1);
    },
    async run(main) {
      try {
        await main();
      } catch (e) {
        checks.check("test ran", false, e instanceof Error ? e.message : String(e));
      }
      checks.finish();
    },
  };
  return checks;
}
