// Browser test of the playground (docs/playground/index.html with the
// WebAssembly engine built by scripts/build-wasm.sh): a real headless
// Chromium (Debian's `chromium`) driven by playwright-core, the page opened
// from file://.
//
// Usage: node playground_test.mjs --covgame PATH/TO/covgame --source-dir REPO
//            [--page DIR] [--screenshots DIR]
// (ctest runs it as playground_browser_test). Exits 0 when every check
// passes, 1 with one line per failed check otherwise. --screenshots writes
// the page after each preset into DIR (for the documentation).
//
// Checks:
//   - the page loads from file:// with no console errors, no uncaught
//     exceptions and no network requests, and fits a 1280-px window;
//   - the gamma = 1 preset, run to t = 600, oscillates: over t in [450, 600]
//     H stays within the range of H over the limit cycle that
//     `covgame simulate` reports (H_min, H_max in summary.json), and reaches
//     both ends of it;
//   - dragging an adversary with the mouse moves it and changes the cells'
//     masses and the drawn density; dragging an agent changes the cells;
//   - the keyboard: on the focused map ] and [ choose a site, the arrow keys
//     move it by 1 % of the domain's extent (Shift: 10 %), exactly, through
//     the same edit as a drag; the labelled "Selected site" list chooses one
//     too; the aria-live line announces the site and its new position;
//     Delete removes the selected site;
//   - Analyze on the gamma = 3 preset finds the Hopf gamma of
//     `covgame analyze` to 1e-8;
//   - Export TOML: `covgame eval` on the exported text reproduces the page's
//     H to 1e-13;
//   - the gamma slider changes k_p, and its numeric field follows;
//   - an anisotropic scenario (one adversary, Sigma with standard deviations
//     30 and 8 rotated by 30 degrees): the state carries Sigma, the drawn
//     density along the major and minor axes and their mirror images
//     matches N(q; s, Sigma) (a flipped off-diagonal entry fails), the
//     sigma field scales Sigma to (det Sigma)^(1/4) = sigma, an added
//     adversary takes the last covariance, and `covgame eval` on the
//     exported TOML reproduces the page's H to 1e-13.
// Measured and printed (not checked: speed targets are benchmarks): frames
// per second at 3v3 and at (100, 10) with the (100, 10) slices' round trip
// broken down (window.covgamePlayground.trace), and the time of one 3v3
// field evaluation in the worker.
import { execFileSync } from "node:child_process";
import { createHash } from "node:crypto";
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { pathToFileURL } from "node:url";
import { argument, checker, findExecutable } from "./support.mjs";

const { failures, check, die } = checker("playground_browser_test");

const covgame = argument("--covgame");
const sourceDir = argument("--source-dir");
if (!covgame || !sourceDir) die("usage: node playground_test.mjs --covgame PATH --source-dir REPO [--page DIR] [--screenshots DIR]");
const pageDir = path.resolve(argument("--page") || path.join(sourceDir, "docs", "playground"));
const screenshots = argument("--screenshots");
for (const file of ["index.html", "worker.js", "covgame.js", "presets.js"]) {
  if (!existsSync(path.join(pageDir, file))) die(`${path.join(pageDir, file)} not found: build the page with \`bash scripts/build-wasm.sh\``);
}
if (!findExecutable([covgame])) die(`covgame executable not found at ${covgame}; build the covgame_cli target first`);
const chromiumPath = findExecutable([process.env.CHROMIUM, "chromium", "chromium-browser"].filter(Boolean));
if (!chromiumPath) die("chromium not found on PATH: run scripts/setup.sh or `apt-get install chromium` (or set CHROMIUM=/path/to/chromium)");
let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch {
  die("playwright-core is not installed: run `npm ci` in tests/browser (scripts/setup.sh does this)");
}
const cli = (args) => execFileSync(covgame, args, { encoding: "utf8", stdio: ["ignore", "pipe", "inherit"] });
const relative = (a, b) => Math.abs(a - b) / Math.max(Math.abs(b), 1);

const scratch = mkdtempSync(path.join(tmpdir(), "covgame-playground-test-"));
let browser;
const measured = {};
try {
  browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    // --no-sandbox: CI containers run as root, where Chromium's sandbox refuses to start.
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 1000 }, deviceScaleFactor: 1 });
  const consoleErrors = [];
  const externalRequests = [];
  page.on("console", (message) => { if (message.type() === "error") consoleErrors.push(message.text()); });
  page.on("pageerror", (error) => consoleErrors.push(`uncaught: ${error.message}`));
  await page.route("**/*", (route) => {
    const url = route.request().url();
    if (url.startsWith("file:") || url.startsWith("data:") || url.startsWith("blob:")) return route.continue();
    externalRequests.push(url);
    return route.abort();
  });
  await page.goto(pathToFileURL(path.join(pageDir, "index.html")).href, { waitUntil: "load" });
  await page.waitForFunction(() => window.covgamePlayground && window.covgamePlayground.ready && window.covgamePlayground.snapshot,
                             null, { timeout: 20000 });
  const widths = await page.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
  check(widths[0] <= widths[1], `page is ${widths[0]} px wide in a ${widths[1]} px window (horizontal scrollbar)`);
  const snapshot = () => page.evaluate(() => window.covgamePlayground.snapshot);
  const canvasHash = async () => createHash("sha256")
    .update(await page.evaluate(() => document.getElementById("map").toDataURL("image/png"))).digest("hex");
  const waitIdle = () => page.waitForFunction(() => !window.covgamePlayground.running, null, { timeout: 10000 });
  const choosePreset = async (file) => {
    const index = await page.evaluate((f) => window.COVGAME_PRESETS.findIndex((p) => p.file === f), file);
    check(index >= 0, `preset ${file} is not in presets.js`);
    await page.selectOption("#preset", String(index));
    await page.waitForFunction((f) => window.covgamePlayground.snapshot.state.source === f && window.covgamePlayground.snapshot.state.t === 0,
                               file, { timeout: 10000 });
  };
  const shoot = async (name, fullPage = false) => {
    if (!screenshots) return;
    mkdirSync(screenshots, { recursive: true });
    await page.evaluate(() => window.scrollTo(0, 0));
    await page.waitForTimeout(150);
    await page.screenshot({ path: path.join(screenshots, name), fullPage });
  };

  // ---- the gamma = 1 preset: H on the limit cycle ----
  const first = await snapshot();
  check(first.state.source === "paper_3v3_gamma1.toml", `the page starts with ${first.state.source}, expected the gamma = 1 preset`);
  // Frames/s at the default speed, then the fastest speed up to t = 600.
  const started = Date.now();
  await page.locator("#play").click();
  await page.waitForFunction(() => window.covgamePlayground.slices >= 10, null, { timeout: 20000 });
  const frames0 = await page.evaluate(() => [window.covgamePlayground.frames, performance.now()]);
  await page.waitForTimeout(1500);
  const frames1 = await page.evaluate(() => [window.covgamePlayground.frames, performance.now()]);
  measured.fps3v3 = 1000 * (frames1[0] - frames0[0]) / (frames1[1] - frames0[1]);
  measured.stepMs3v3 = await page.evaluate(() => { const s = window.covgamePlayground.stepMs.slice(-60); return s.reduce((a, b) => a + b, 0) / s.length; });
  measured.drawMs3v3 = await page.evaluate(() => { const s = window.covgamePlayground.drawMs.slice(-60); return s.reduce((a, b) => a + b, 0) / s.length; });
  await page.locator("#speed").focus();
  await page.keyboard.press("End");  // the fastest speed
  await page.waitForFunction(() => window.covgamePlayground.snapshot.state.t >= 600, null, { timeout: 60000 });
  await page.locator("#play").click();
  await waitIdle();
  measured.run600Seconds = (Date.now() - started) / 1000;
  const history = await page.evaluate(() => window.covgamePlayground.history);
  const tail = history.filter((q) => q.t >= 450 && q.t <= 600).map((q) => q.H);
  const run = path.join(scratch, "gamma1");
  cli(["simulate", path.join(sourceDir, "examples", "paper_3v3_gamma1.toml"), "--out", run, "--quiet"]);
  const cycle = JSON.parse(readFileSync(path.join(run, "summary.json"), "utf8"));
  check(cycle.status === "periodic", `covgame simulate on the gamma = 1 example: status ${cycle.status}, expected periodic`);
  const hMin = Math.min(...tail), hMax = Math.max(...tail);
  // Both sample H every output_dt = 0.5. On this cycle H peaks about 12 times
  // per period (80.2: three chases around four corners), so the page's
  // extremes over t in [450, 600] (~22 peaks, sampled at varying phases) and
  // the CLI's over one period both come close to the true extremes (measured:
  // within 0.02 of each other). 0.5 is 1% of the peak-to-peak range 46.6: a
  // trajectory off the cycle, or H not oscillating, misses it by far more.
  const kRangeSlack = 0.5;
  if (check(tail.length > 200 && cycle.cycle !== null, `too few H samples in t in [450, 600] (${tail.length}) or no H range from the CLI`)) {
    check(hMin >= cycle.cycle.H_min - kRangeSlack && hMax <= cycle.cycle.H_max + kRangeSlack,
          `H over t in [450, 600] is in [${hMin}, ${hMax}], outside the cycle's [${cycle.cycle.H_min}, ${cycle.cycle.H_max}] (+- ${kRangeSlack})`);
    check(hMin <= cycle.cycle.H_min + kRangeSlack && hMax >= cycle.cycle.H_max - kRangeSlack,
          `H over t in [450, 600] spans [${hMin}, ${hMax}], not the cycle's [${cycle.cycle.H_min}, ${cycle.cycle.H_max}]: no oscillation`);
  }
  measured.hRange = [hMin, hMax, cycle.cycle.H_min, cycle.cycle.H_max];
  await shoot("preset_3v3_gamma1.png");

  // ---- Export TOML: the CLI reproduces the page's H ----
  await page.locator("#export").click();
  await page.waitForFunction(() => document.getElementById("toml").value.includes("[agents]"), null, { timeout: 10000 });
  const exported = await page.locator("#toml").inputValue();
  const shownH = (await snapshot()).evaluation.H;
  const exportedFile = path.join(scratch, "exported.toml");
  writeFileSync(exportedFile, exported);
  const evalExported = JSON.parse(cli(["eval", exportedFile]));
  // Same evaluation in two builds (see playground_engine_test.mjs): 1e-13.
  check(relative(shownH, evalExported.H) <= 1e-13, `exported TOML: covgame eval gives H = ${evalExported.H}, the page shows ${shownH}`);

  // ---- drag an adversary, then an agent ----
  // (Export scrolled the page down; the map's top may be out of view.)
  await page.evaluate(() => window.scrollTo(0, 0));
  const before = await snapshot();
  const hashBefore = await canvasHash();
  // The adversary farthest from every agent, so that the press picks it
  // (the run stops near t = 600 at a slice's end, wherever the chase is).
  const clearance = (q) => Math.min(...before.state.p.map((p) => Math.hypot(p[0] - q[0], p[1] - q[1])));
  let dragged = 0;
  before.state.s.forEach((q, j) => { if (clearance(q) > clearance(before.state.s[dragged])) dragged = j; });
  const [sx, sy] = before.state.s[dragged];
  const target = [sx + (sx < 75 ? 25 : -25), sy + (sy < 75 ? 20 : -20)];   // towards the middle
  const from = await page.evaluate(([x, y]) => window.covgamePlayground.toClient(x, y), [sx, sy]);
  const to = await page.evaluate(([x, y]) => window.covgamePlayground.toClient(x, y), target);
  await page.mouse.move(from[0], from[1]);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) await page.mouse.move(from[0] + (to[0] - from[0]) * k / 10, from[1] + (to[1] - from[1]) * k / 10);
  await page.mouse.up();
  await page.waitForFunction(([j, x, y]) => {
    const s = window.covgamePlayground.snapshot.state.s[j];
    return Math.hypot(s[0] - x, s[1] - y) < 1.0;
  }, [dragged, ...target], { timeout: 10000 }).catch(() => {});
  const afterAdversary = await snapshot();
  const moved = Math.hypot(afterAdversary.state.s[dragged][0] - target[0], afterAdversary.state.s[dragged][1] - target[1]);
  // One canvas pixel is 150 / 688 ~ 0.22 domain units.
  check(moved < 1.0, `dragging adversary ${dragged + 1} from (${[sx, sy]}) to (${target}) left it at (${afterAdversary.state.s[dragged]}) (nearest agent ${clearance([sx, sy])} away; status "${await page.locator("#status").textContent()}")`);
  const massChange = Math.max(...afterAdversary.evaluation.agents.map((a, i) => Math.abs(a.mass - before.evaluation.agents[i].mass)));
  check(massChange > 1e-3, `dragging an adversary did not change the cells' masses (largest change ${massChange})`);
  await page.waitForTimeout(100);
  check((await canvasHash()) !== hashBefore, "dragging an adversary did not change the drawn map");
  const [px, py] = afterAdversary.state.p[0];
  const fromAgent = await page.evaluate(([x, y]) => window.covgamePlayground.toClient(x, y), [px, py]);
  const toAgent = await page.evaluate(([x, y]) => window.covgamePlayground.toClient(x, y), [px + 20, py + 15]);
  await page.mouse.move(fromAgent[0], fromAgent[1]);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) await page.mouse.move(fromAgent[0] + (toAgent[0] - fromAgent[0]) * k / 10, fromAgent[1] + (toAgent[1] - fromAgent[1]) * k / 10);
  await page.mouse.up();
  await page.waitForFunction((p0) => window.covgamePlayground.snapshot.state.p[0][0] > p0 + 15, px, { timeout: 10000 }).catch(() => {});
  const afterAgent = await snapshot();
  check(JSON.stringify(afterAgent.evaluation.agents[0].cell) !== JSON.stringify(afterAdversary.evaluation.agents[0].cell),
        "dragging an agent did not change its Voronoi cell");

  // ---- the keyboard: choose a site, move it with the arrow keys, remove it ----
  {
    const start = await snapshot();
    const M = start.state.p.length, N = start.state.s.length;
    const xs = start.state.domain.map((v) => v[0]), ys = start.state.domain.map((v) => v[1]);
    const box = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
    const h = Math.max(box[1] - box[0], box[3] - box[2]) / 100;   // the documented step
    // The adversary farthest from the bounding box's sides, so that no move
    // below is clamped to the box.
    const room = (q) => Math.min(q[0] - box[0], box[1] - q[0], q[1] - box[2], box[3] - q[1]);
    let j = 0;
    start.state.s.forEach((q, k) => { if (room(q) > room(start.state.s[j])) j = k; });
    check(room(start.state.s[j]) > 12 * h, `no adversary has room for the keyboard moves (${room(start.state.s[j])})`);
    await page.locator("#map").focus();
    check(await page.evaluate(() => document.activeElement.id === "map"), "the map does not take the keyboard focus");
    // The drags above selected agent p1; Escape clears the selection, and
    // ] then runs p1, ..., pM, s1, ...
    await page.keyboard.press("Escape");
    check(await page.evaluate(() => window.covgamePlayground.selected === null), "Escape did not clear the selection");
    check((await page.locator("#site-live").textContent()) === "no site selected", "the aria-live line does not announce the cleared selection");
    for (let k = 0; k < M + j + 1; k++) await page.keyboard.press("]");
    const chosen = await page.evaluate(() => window.covgamePlayground.selected);
    check(chosen && chosen.kind === "s" && chosen.index === j, `${M + j + 1} presses of ] selected ${JSON.stringify(chosen)}, expected adversary ${j + 1}`);
    check((await page.locator("#site").inputValue()) === `s${j}`, "the Selected site list does not follow ]");
    check((await page.locator("#site-live").textContent()).startsWith(`adversary s${j + 1} at (`), "the aria-live line does not announce the selected adversary");
    // 3 right, 1 left, 1 Shift+up, pressed faster than the worker answers.
    for (const key of ["ArrowRight", "ArrowRight", "ArrowRight", "ArrowLeft", "Shift+ArrowUp"]) await page.keyboard.press(key);
    const expected = [start.state.s[j][0] + 2 * h, start.state.s[j][1] + 10 * h];
    await page.waitForFunction(([k, x, y]) => {
      const q = window.covgamePlayground.snapshot.state.s[k];
      return Math.abs(q[0] - x) < 1e-9 && Math.abs(q[1] - y) < 1e-9;
    }, [j, ...expected], { timeout: 10000 }).catch(() => {});
    const keyed = await snapshot();
    // The page adds steps of h to the position in doubles; 1e-9 is far below
    // one step (1.5) and far above the rounding of five additions.
    check(Math.abs(keyed.state.s[j][0] - expected[0]) < 1e-9 && Math.abs(keyed.state.s[j][1] - expected[1]) < 1e-9,
          `arrow keys moved adversary ${j + 1} from (${start.state.s[j]}) to (${keyed.state.s[j]}), expected (${expected})`);
    check(JSON.stringify(keyed.state.p) === JSON.stringify(start.state.p), "moving an adversary with the keys moved an agent");
    const keyMassChange = Math.max(...keyed.evaluation.agents.map((a, i) => Math.abs(a.mass - start.evaluation.agents[i].mass)));
    check(keyMassChange > 1e-3, `moving an adversary with the keys did not change the cells' masses (largest change ${keyMassChange})`);
    const live = await page.locator("#site-live").textContent();
    check(live === `adversary s${j + 1} at (${expected[0].toFixed(2)}, ${expected[1].toFixed(2)})`, `aria-live after the moves: "${live}"`);
    // An agent chosen in the labelled list, moved down by one step.
    await page.selectOption("#site", `p${M - 1}`);
    await page.locator("#map").focus();
    await page.keyboard.press("ArrowDown");
    const agentTarget = start.state.p[M - 1][1] - h;
    await page.waitForFunction(([i, y]) => Math.abs(window.covgamePlayground.snapshot.state.p[i][1] - y) < 1e-9, [M - 1, agentTarget], { timeout: 10000 }).catch(() => {});
    const agentKeyed = await snapshot();
    check(Math.abs(agentKeyed.state.p[M - 1][1] - agentTarget) < 1e-9 && agentKeyed.state.p[M - 1][0] === start.state.p[M - 1][0],
          `ArrowDown moved agent ${M} from (${start.state.p[M - 1]}) to (${agentKeyed.state.p[M - 1]}), expected y = ${agentTarget}`);
    check(JSON.stringify(agentKeyed.evaluation.agents[M - 1].cell) !== JSON.stringify(keyed.evaluation.agents[M - 1].cell),
          "moving an agent with the keys did not change its Voronoi cell");
    // Delete removes the selected site (the last agent).
    await page.keyboard.press("Delete");
    await page.waitForFunction((m) => window.covgamePlayground.snapshot.state.p.length === m - 1, M, { timeout: 10000 }).catch(() => {});
    const afterDelete = await snapshot();
    check(afterDelete.state.p.length === M - 1 && afterDelete.state.s.length === N,
          `Delete on agent ${M}: ${afterDelete.state.p.length} agents and ${afterDelete.state.s.length} adversaries, expected ${M - 1} and ${N}`);
    check((await page.locator("#site-live").textContent()).startsWith(`removed agent p${M}`), "the aria-live line does not announce the removal");
  }

  // ---- the gamma slider and its numeric field ----
  const ks = afterAgent.state.k_s;
  await page.locator("#gamma-num").fill("2.5");
  await page.locator("#gamma-num").press("Enter");
  await page.waitForFunction((k) => Math.abs(window.covgamePlayground.snapshot.state.k_p - 2.5 * k) < 1e-12, ks, { timeout: 10000 }).catch(() => {});
  const afterGamma = await snapshot();
  check(Math.abs(afterGamma.state.k_p - 2.5 * ks) < 1e-12, `gamma field 2.5: k_p = ${afterGamma.state.k_p}, expected ${2.5 * ks}`);
  await page.locator("#gamma").focus();
  await page.keyboard.press("Home");
  await page.waitForFunction((k) => Math.abs(window.covgamePlayground.snapshot.state.k_p - 0.1 * k) < 1e-12, ks, { timeout: 10000 }).catch(() => {});
  check(Math.abs((await snapshot()).state.k_p - 0.1 * ks) < 1e-12, "gamma slider Home did not set gamma = 0.1");
  check(Math.abs(+(await page.locator("#gamma-num").inputValue()) - 0.1) < 1e-9, "the gamma field does not follow the slider");

  // ---- Analyze on the gamma = 3 preset against covgame analyze ----
  await choosePreset("paper_3v3_gamma3.toml");
  const freshReadout = await page.locator("#readout").textContent();
  check(!freshReadout.includes("last slice"), `after loading a preset the readout still reports the previous game's slice: "${freshReadout}"`);
  await page.locator("#analyze").click();
  await page.waitForFunction(() => window.covgamePlayground.analysis, null, { timeout: 60000 });
  const analysis = await page.evaluate(() => window.covgamePlayground.analysis);
  measured.analyzeSeconds = analysis.compute_ms / 1000;
  await page.locator("#export").click();
  await page.waitForFunction(() => document.getElementById("toml").value.includes("gain = 3.0"), null, { timeout: 10000 });
  writeFileSync(exportedFile, await page.locator("#toml").inputValue());
  const analysisDir = path.join(scratch, "analysis");
  cli(["analyze", exportedFile, "--out", analysisDir, "--quiet"]);
  const native = JSON.parse(readFileSync(path.join(analysisDir, "analysis.json"), "utf8"));
  const nativeBoundary = native.bifurcations.filter((b) => b.type === "hopf" && (b.unstable_above === 0 || b.unstable_below === 0));
  if (check(analysis.converged && nativeBoundary.length > 0 && analysis.hopf_gamma !== null,
            `Analyze: converged ${analysis.converged}, page Hopf gamma ${analysis.hopf_gamma}, CLI stability-boundary Hopf crossings ${nativeBoundary.length}`)) {
    // The crossing is bracketed to 1e-10 in gamma (stability.h) by both
    // builds from equilibria that agree to Newton's residual; 1e-8 leaves
    // two digits for the brackets' different last iterates.
    check(Math.abs(analysis.hopf_gamma - nativeBoundary[0].gamma) <= 1e-8,
          `Analyze: Hopf gamma ${analysis.hopf_gamma}, covgame analyze ${nativeBoundary[0].gamma}`);
    check(analysis.crossings.length === native.bifurcations.length,
          `Analyze: ${analysis.crossings.length} crossings, covgame analyze ${native.bifurcations.length}`);
    check(analysis.nash.class === native.nash, `Analyze: Nash class ${analysis.nash.class}, covgame analyze ${native.nash}`);
  }
  const markShown = await page.evaluate(() => getComputedStyle(document.getElementById("hopf-mark")).display !== "none");
  check(markShown, "Analyze did not mark the Hopf gamma on the slider");
  await shoot("preset_3v3_gamma3.png", true);
  for (const preset of ["paper_3v1_sigma20.toml", "paper_3v1_sigma60.toml"]) {
    if (!screenshots) break;
    await choosePreset(preset);
    await page.locator("#play").click();
    await page.waitForFunction(() => window.covgamePlayground.snapshot.state.t >= 150 || !window.covgamePlayground.running, null, { timeout: 30000 });
    if (await page.evaluate(() => window.covgamePlayground.running)) await page.locator("#play").click();
    await shoot(`preset_${preset.replace("paper_", "").replace(".toml", "")}.png`);
  }

  // ---- an anisotropic density: the full Sigma_j drawn, sigma scales it, export ----
  {
    // One adversary with standard deviations 30 and 8 along axes rotated by
    // 30 degrees: Sigma = R diag(30^2, 8^2) R^T, b > 0.
    const theta = Math.PI / 6, major = 30, minor = 8;
    const [cs, sn] = [Math.cos(theta), Math.sin(theta)];
    const sxx = major * major * cs * cs + minor * minor * sn * sn;
    const sxy = (major * major - minor * minor) * cs * sn;
    const syy = major * major * sn * sn + minor * minor * cs * cs;
    const centre = [75, 75];
    const text = `[domain]\nvertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]\n` +
      `[agents]\npositions = [[10.0, 140.0], [25.0, 140.0], [140.0, 10.0]]\ngain = 1.0\n` +
      `[adversaries]\npositions = [${JSON.stringify(centre)}]\ngain = 1.0\ncovariance = [[${sxx}, ${sxy}], [${sxy}, ${syy}]]\n`;
    const file = path.join(scratch, "anisotropic.toml");
    writeFileSync(file, text);
    await page.setInputFiles("#import", file);
    await page.waitForFunction(() => window.covgamePlayground.snapshot.state.source === "anisotropic.toml", null, { timeout: 20000 });
    const loaded = await snapshot();
    const cov = loaded.state.covariance;
    check(loaded.state.anisotropic === true && cov.length === 1 &&
          relative(cov[0][0][0], sxx) < 1e-15 && relative(cov[0][0][1], sxy) < 1e-15 && cov[0][1][0] === cov[0][0][1] && relative(cov[0][1][1], syy) < 1e-15,
          `the state's covariance is ${JSON.stringify(cov)} (anisotropic ${loaded.state.anisotropic}), the file's [[${sxx}, ${sxy}], [${sxy}, ${syy}]]`);
    // The density alone: cells, trails and centroids off.
    for (const id of ["#show-cells", "#show-trails", "#show-centroids"]) await page.locator(id).uncheck();
    await page.waitForTimeout(150);
    // Probes at distance d from s along directions phi: the drawn colour's
    // blue channel is 255 - 235 sqrt(u), u = phibar / max phibar (index.html),
    // so u = ((255 - B) / 235)^2, against exp(-d^2 e^T Sigma^-1 e / 2). The
    // directions: the major and minor axes (30 and 120 degrees) and their
    // mirror images (-30 and 60 degrees), where a flipped off-diagonal
    // entry would put the axes.
    const det = sxx * syy - sxy * sxy;
    const probes = [];
    for (const degrees of [30, 120, -30, 60, 0, 90]) {
      for (const d of [8, 16, 24]) {
        const phi = degrees * Math.PI / 180, e = [Math.cos(phi), Math.sin(phi)];
        const quad = (syy * e[0] * e[0] - 2 * sxy * e[0] * e[1] + sxx * e[1] * e[1]) / det;
        probes.push({ degrees, d, at: [centre[0] + d * e[0], centre[1] + d * e[1]], expected: Math.exp(-0.5 * d * d * quad) });
      }
    }
    const blue = await page.evaluate((points) => {
      const map = document.getElementById("map"), rect = map.getBoundingClientRect(), ctx = map.getContext("2d");
      return points.map(([x, y]) => {
        const [cx, cy] = window.covgamePlayground.toClient(x, y);
        const px = Math.round((cx - rect.left) * map.width / rect.width), py = Math.round((cy - rect.top) * map.height / rect.height);
        return ctx.getImageData(px, py, 1, 1).data[2];
      });
    }, probes.map((q) => q.at));
    // 0.04: the colour's rounding to bytes, the 1.25-unit display grid and
    // its bilinear smoothing; along the minor axis a mirrored Sigma gives
    // u off by 0.3 to 0.9.
    let worstProbe = { error: 0 };
    probes.forEach((q, k) => {
      const u = Math.pow((255 - blue[k]) / 235, 2), error = Math.abs(u - q.expected);
      if (error > worstProbe.error) worstProbe = { error, degrees: q.degrees, d: q.d, u, expected: q.expected };
    });
    measured.densityProbe = worstProbe.error;
    check(worstProbe.error <= 0.04,
          `anisotropic density: at ${worstProbe.d} from s along ${worstProbe.degrees} degrees the map shows u = ${worstProbe.u}, N(q; s, Sigma) gives ${worstProbe.expected}`);
    for (const id of ["#show-cells", "#show-trails", "#show-centroids"]) await page.locator(id).check();
    // The sigma field scales Sigma to (det Sigma)^(1/4) = sigma, shape and
    // orientation kept.
    await page.locator("#sigma-num").fill("20");
    await page.locator("#sigma-num").press("Enter");
    await page.waitForFunction(() => Math.abs(window.covgamePlayground.snapshot.state.sigma[0] - 20) < 1e-9, null, { timeout: 10000 }).catch(() => {});
    const scaled = await snapshot();
    const factor = 400 / (major * minor);
    const [[a2, b2], [, c2]] = scaled.state.covariance[0];
    check(scaled.state.anisotropic && relative(Math.pow(a2 * c2 - b2 * b2, 0.25), 20) < 1e-12 &&
          relative(a2, factor * sxx) < 1e-12 && relative(b2, factor * sxy) < 1e-12 && relative(c2, factor * syy) < 1e-12,
          `sigma = 20 on Sigma = [[${sxx}, ${sxy}], [${sxy}, ${syy}]] gave ${JSON.stringify(scaled.state.covariance[0])}, expected ${factor} times it`);
    // A new adversary (Add adversary, then a click) takes the last one's covariance.
    await page.locator("#mode-add-adversary").click();
    const addAt = await page.evaluate(() => window.covgamePlayground.toClient(110, 40));
    await page.mouse.click(addAt[0], addAt[1]);
    await page.waitForFunction(() => window.covgamePlayground.snapshot.state.s.length === 2, null, { timeout: 10000 }).catch(() => {});
    await page.locator("#mode-drag").click();
    await page.locator("#export").click();
    await page.waitForFunction(() => document.getElementById("toml").value.includes("covariance"), null, { timeout: 10000 }).catch(() => {});
    const exportedAniso = await page.locator("#toml").inputValue();
    const anisoFile = path.join(scratch, "anisotropic_exported.toml");
    writeFileSync(anisoFile, exportedAniso);
    const anisoCli = JSON.parse(cli(["eval", anisoFile]));
    const anisoShown = (await snapshot()).evaluation.H;
    check(exportedAniso.includes("covariance") && relative(anisoShown, anisoCli.H) <= 1e-13,
          `anisotropic export: covgame eval gives H = ${anisoCli.H}, the page shows ${anisoShown} (covariance exported: ${exportedAniso.includes("covariance")})`);
    const two = (await snapshot()).state.covariance;
    check(two.length === 2 && JSON.stringify(two[1]) === JSON.stringify(two[0]), `the added adversary's covariance ${JSON.stringify(two[1])} is not the first's ${JSON.stringify(two[0])}`);
    await shoot("anisotropic.png");
  }

  // ---- speed: the 3v3 field in the worker, and frames/s at (100, 10) ----
  await choosePreset("paper_3v3_gamma3.toml");
  const timing = await page.evaluate(() => window.covgamePlayground.call("timeField", { calls: 3000 }));
  measured.field3v3Us = timing.seconds_per_call * 1e6;
  {
    // 100 agents on a jittered grid and 10 adversaries in the paper's square,
    // sigma = 20 sqrt(3 / 10) as bench/eval_bench.cc's large cases.
    const agents = [], adversaries = [];
    for (let k = 0; k < 100; k++) agents.push([7.5 + 15 * (k % 10) + 3 * Math.sin(k), 7.5 + 15 * Math.floor(k / 10) + 3 * Math.cos(1.7 * k)]);
    for (let k = 0; k < 10; k++) adversaries.push([20 + 11 * k, 75 + 50 * Math.sin(k)]);
    const text = `[domain]\nvertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]\n` +
      `[agents]\npositions = ${JSON.stringify(agents)}\ngain = 3.0\n` +
      `[adversaries]\npositions = ${JSON.stringify(adversaries)}\ngain = 1.0\nsigma = ${20 * Math.sqrt(0.3)}\n`;
    const file = path.join(scratch, "large_100v10.toml");
    writeFileSync(file, text);
    await page.setInputFiles("#import", file);
    await page.waitForFunction(() => window.covgamePlayground.snapshot.state.p.length === 100, null, { timeout: 20000 });
    await page.locator("#speed").focus();
    for (let k = 0; k < 55; k++) await page.keyboard.press("ArrowLeft");  // back to the default speed
    // Five slices of this game first (the count runs from the page's load).
    const slicesBefore = await page.evaluate(() => window.covgamePlayground.slices);
    await page.locator("#play").click();
    await page.waitForFunction((n) => window.covgamePlayground.slices >= n + 5, slicesBefore, { timeout: 30000 }).catch(() => {});
    const counts = () => page.evaluate(() => [window.covgamePlayground.frames, window.covgamePlayground.slices, performance.now(), performance.timeOrigin + performance.now(),
                                                 window.covgamePlayground.snapshot.state.t]);
    const f0 = await counts();
    await page.waitForTimeout(2000);
    const f1 = await counts();
    measured.fps100v10 = 1000 * (f1[0] - f0[0]) / (f1[2] - f0[2]);
    measured.slices100v10 = 1000 * (f1[1] - f0[1]) / (f1[2] - f0[2]);
    // The round trips of the slices in the measured window
    // (window.covgamePlayground.trace, wall-clock marks; index.html).
    const trace = await page.evaluate(([from, to]) => window.covgamePlayground.trace.filter((q) => q.sent >= from && q.applied <= to), [f0[3], f1[3]]);
    const drawn = trace.filter((q) => q.drawEnd !== undefined);
    if (await page.evaluate(() => window.covgamePlayground.running)) await page.locator("#play").click();
    check((f1[1] - f0[1]) > 0 && trace.length > 0, "the (100, 10) game did not advance while running");
    const mean = (f) => trace.reduce((sum, q) => sum + f(q), 0) / Math.max(trace.length, 1);
    measured.stepMs100v10 = mean((q) => q.compute_ms);
    measured.drawMs100v10 = drawn.reduce((sum, q) => sum + q.drawEnd - q.drawStart, 0) / Math.max(drawn.length, 1);
    measured.breakdown100v10 = {
      to_worker: mean((q) => q.received - q.sent), step: mean((q) => q.step_ms), snapshot: mean((q) => q.compute_ms - q.step_ms),
      to_page: mean((q) => q.arrived - q.posted), apply: mean((q) => q.applied - q.arrived),
      next_request: trace.length > 1 ? trace.slice(1).reduce((sum, q, k) => sum + q.sent - trace[k].applied, 0) / (trace.length - 1) : NaN,
      wait_frame: drawn.reduce((sum, q) => sum + q.drawStart - q.applied, 0) / Math.max(drawn.length, 1),
      draw: measured.drawMs100v10, round_trip: trace.length > 1 ? (trace[trace.length - 1].sent - trace[0].sent) / (trace.length - 1) : NaN,
      field_evaluations: mean((q) => q.field_evaluations), model_time_per_s: 1000 * (f1[4] - f0[4]) / (f1[2] - f0[2]),
    };
    await shoot("large_100v10.png");
  }

  check(consoleErrors.length === 0, `console errors: ${consoleErrors.join(" | ")}`);
  check(externalRequests.length === 0, `network requests outside file:, data:, blob:: ${externalRequests.join(", ")}`);
} catch (error) {
  failures.push(`exception: ${error.stack || error}`);
} finally {
  if (browser) await browser.close();
  rmSync(scratch, { recursive: true, force: true });
}

const fmt = (v, d = 1) => (typeof v === "number" ? v.toFixed(d) : String(v));
console.log(`playground_browser_test: measured: 3v3 ${fmt(measured.fps3v3)} frames/s (slice ${fmt(measured.stepMs3v3, 2)} ms, draw ${fmt(measured.drawMs3v3, 2)} ms), ` +
            `(100, 10) ${fmt(measured.fps100v10)} frames/s (${fmt(measured.slices100v10)} slices/s, slice ${fmt(measured.stepMs100v10, 1)} ms, draw ${fmt(measured.drawMs100v10, 1)} ms), ` +
            `3v3 field ${fmt(measured.field3v3Us, 2)} us in the worker, t = 0..600 at the fastest speed in ${fmt(measured.run600Seconds)} s, ` +
            `Analyze ${fmt(measured.analyzeSeconds, 2)} s; H over t in [450, 600] ${JSON.stringify(measured.hRange)}; ` +
            `anisotropic density probe: largest error ${fmt(measured.densityProbe, 4)}`);
if (measured.breakdown100v10) {
  console.log("playground_browser_test: measured: (100, 10) mean per slice, ms: " +
              Object.entries(measured.breakdown100v10).map(([k, v]) => `${k} ${fmt(v, k === "model_time_per_s" ? 2 : 1)}`).join(", "));
}
if (failures.length > 0) {
  for (const failure of failures) console.error(`playground_browser_test: FAIL: ${failure}`);
  process.exit(1);
}
console.log("playground_browser_test: all checks passed");
