// Browser test of the page written by `covgame view`: a real headless
// Chromium (Debian's `chromium`), driven by playwright-core.
//
// Usage: node viewer_test.mjs --covgame PATH/TO/covgame --source-dir REPO
// (ctest runs it as viewer_browser_test). Exits 0 when every check passes,
// 1 with one line per failed check otherwise. It never skips: a missing
// Chromium, playwright-core or covgame executable is a failure with a message
// that says what to install.
//
// Checks:
//   - the page loads from file:// with no console errors, no uncaught
//     exceptions and no network requests (the page must be self-contained);
//   - moving the time slider changes the frame and the drawn canvas pixels;
//   - the density toggle changes the drawn pixels;
//   - hovering over an agent shows its readout (position, mass);
//   - play advances the frame, at the chosen speed in simulation time units
//     per second;
//   - the map has axis ticks, a density colour bar and agent labels, and fits
//     the window at 1280 x 900 and 1280 x 720;
//   - a screenshot of the page is not blank (many distinct colours).
import { createHash } from "node:crypto";
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { pathToFileURL } from "node:url";
import { argument, checker, findExecutable } from "./support.mjs";

const { failures, check, die } = checker("viewer_browser_test");

const covgame = argument("--covgame");
const sourceDir = argument("--source-dir");
if (!covgame || !sourceDir) die("usage: node viewer_test.mjs --covgame PATH --source-dir REPO");
if (!findExecutable([covgame])) die(`covgame executable not found at ${covgame}; build the covgame_cli target first`);
const chromiumPath = findExecutable([process.env.CHROMIUM, "chromium", "chromium-browser"].filter(Boolean));
if (!chromiumPath) die("chromium not found on PATH: run scripts/setup.sh or `apt-get install chromium` (or set CHROMIUM=/path/to/chromium)");

let chromium;
try {
  ({ chromium } = await import("playwright-core"));
} catch {
  die("playwright-core is not installed: run `npm ci` in tests/browser (scripts/setup.sh does this)");
}

const scratch = mkdtempSync(path.join(tmpdir(), "covgame-browser-test-"));
let browser;
try {
  // A short run of the paper's 3v3 gamma = 1 scenario: enough motion for the
  // frames to differ.
  const runDir = path.join(scratch, "run");
  execFileSync(covgame, ["simulate", path.join(sourceDir, "examples", "paper_3v3_gamma1.toml"), "--out", runDir,
                         "--set", "simulation.t_end=40", "-q"], { stdio: ["ignore", "ignore", "inherit"] });
  const viewer = path.join(scratch, "viewer.html");
  execFileSync(covgame, ["view", runDir, "--out", viewer], { stdio: ["ignore", "ignore", "inherit"] });

  browser = await chromium.launch({
    executablePath: chromiumPath,
    headless: true,
    // --no-sandbox: CI containers run as root, where Chromium's sandbox refuses to start.
    args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
  });
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 }, deviceScaleFactor: 1 });
  const consoleErrors = [];
  const externalRequests = [];
  page.on("console", (message) => { if (message.type() === "error") consoleErrors.push(message.text()); });
  page.on("pageerror", (error) => consoleErrors.push(`uncaught: ${error.message}`));
  await page.route("**/*", (route) => {
    const url = route.request().url();
    if (url.startsWith("file:") || url.startsWith("data:")) return route.continue();
    externalRequests.push(url);
    return route.abort();
  });

  await page.goto(pathToFileURL(viewer).href, { waitUntil: "load" });
  await page.waitForFunction(() => window.covgameViewer && window.covgameViewer.frames > 1, null, { timeout: 10000 });
  const frames = await page.evaluate(() => window.covgameViewer.frames);
  // The layout fits a 1280-px window: no horizontal scrolling.
  const widths = await page.evaluate(() => [document.documentElement.scrollWidth, window.innerWidth]);
  check(widths[0] <= widths[1], `page is ${widths[0]} px wide in a ${widths[1]} px window (horizontal scrollbar)`);
  const canvasHash = async () => createHash("sha256")
    .update(await page.evaluate(() => document.getElementById("map").toDataURL("image/png")))
    .digest("hex");

  // Slider: focus it and press End, as a user would with the keyboard.
  const first = await canvasHash();
  await page.locator("#slider").focus();
  await page.keyboard.press("End");
  const frameAfterSlider = await page.evaluate(() => window.covgameViewer.frame);
  check(frameAfterSlider === frames - 1, `slider End: frame ${frameAfterSlider}, expected ${frames - 1}`);
  const last = await canvasHash();
  check(first !== last, "moving the slider from the first to the last frame did not change the canvas pixels");
  const readout = await page.locator("#readout").textContent();
  check(/^t\s+\S+/.test(readout) && readout.includes("H "), `readout does not show t and H: ${JSON.stringify(readout)}`);

  // Density toggle.
  await page.locator("#show-density").uncheck();
  check((await canvasHash()) !== last, "unchecking 'density' did not change the canvas pixels");
  await page.locator("#show-density").check();
  check((await canvasHash()) === last, "re-checking 'density' did not restore the frame");

  // Labels toggle.
  await page.locator("#show-labels").uncheck();
  check((await canvasHash()) !== last, "unchecking 'labels' did not change the canvas pixels");
  await page.locator("#show-labels").check();

  // Axis ticks: the 150 x 150 square gets ticks 0, 50, 100, 150 (steps of
  // 1, 2 or 5 times a power of ten, about five of them).
  const xTicks = await page.evaluate(() => window.covgameViewer.xTicks());
  check(JSON.stringify(xTicks) === JSON.stringify([0, 50, 100, 150]), `x ticks ${JSON.stringify(xTicks)}, expected [0,50,100,150]`);
  // The colour bar sits right of the domain: its pixels are the palette's
  // darkest blue near the top (u = 1) and white-ish at the bottom.
  const bar = await page.evaluate(() => {
    const map = document.getElementById("map"), ctx = map.getContext("2d"), dpr = window.devicePixelRatio || 1;
    const r = map.getBoundingClientRect(), top = window.covgameViewer.toClient(150, 150), bottom = window.covgameViewer.toClient(150, 0);
    const px = (cx, cy) => Array.from(ctx.getImageData(Math.round((cx - r.left) * dpr), Math.round((cy - r.top) * dpr), 1, 1).data);
    return { top: px(top.x + 28, top.y + 3), bottom: px(bottom.x + 28, bottom.y - 3) };
  });
  check(bar.top[2] > 120 && bar.top[0] < 40, `colour bar top pixel ${bar.top} is not the palette's dark blue`);
  check(bar.bottom[0] > 220 && bar.bottom[1] > 220, `colour bar bottom pixel ${bar.bottom} is not near white`);

  // Hover over agent p1 at the current frame.
  const target = await page.evaluate(() => {
    const data = JSON.parse(document.getElementById("covgame-data").textContent);
    const f = window.covgameViewer.frame;
    return window.covgameViewer.toClient(data.p[f][0], data.p[f][1]);
  });
  await page.mouse.move(target.x, target.y);
  const tooltip = page.locator("#tooltip");
  check(await tooltip.isVisible(), "hovering over agent p1 shows no tooltip");
  const tip = (await tooltip.textContent()) || "";
  check(tip.includes("agent p1") && tip.includes("position") && tip.includes("mass"),
        `hover readout of agent p1 lacks position or mass: ${JSON.stringify(tip)}`);
  await page.mouse.move(1, 1);

  // Play from the start advances the frame at `speed` time units per second:
  // t_end = 40 gives a default of 5 t/s (40 / 10 rounded up to 1, 2 or 5 times
  // a power of ten). The frame shown lags the playback time by at most one
  // output interval (0.5) and one animation frame; timers in a loaded
  // headless browser only run late, so the upper bound is strict and the
  // lower one generous.
  const speed = await page.evaluate(() => window.covgameViewer.speed);
  check(speed === 5, `default playback speed ${speed} t/s, expected 5`);
  await page.evaluate(() => window.covgameViewer.setFrame(0));
  const startedAt = await page.evaluate(() => performance.now());
  await page.locator("#play").click();
  await page.waitForTimeout(800);
  const played = await page.evaluate((t0) => {
    const data = JSON.parse(document.getElementById("covgame-data").textContent);
    return { t: data.t[window.covgameViewer.frame], wall: (performance.now() - t0) / 1000 };
  }, startedAt);
  await page.locator("#play").click();
  check(played.t > 0, "play did not advance the frame within 0.8 s");
  check(played.t <= speed * played.wall + 1e-9, `after ${played.wall.toFixed(2)} s of playback at ${speed} t/s the frame shows t = ${played.t}`);

  // The map fits the window, at 900 and at 720 px high.
  for (const height of [900, 720]) {
    await page.setViewportSize({ width: 1280, height });
    await page.waitForTimeout(100);
    const box = await page.evaluate(() => { const r = document.getElementById("map").getBoundingClientRect(); return { bottom: r.bottom, right: r.right, h: window.innerHeight, w: window.innerWidth }; });
    check(box.bottom <= box.h && box.right <= box.w, `at 1280 x ${height} the map ends at (${box.right}, ${box.bottom}), outside the ${box.w} x ${box.h} window`);
  }
  await page.setViewportSize({ width: 1280, height: 900 });

  // Screenshot: decode it in the page and count distinct colours; a blank or
  // single-colour page has a handful, the drawn map has hundreds.
  const screenshotPath = path.join(scratch, "viewer.png");
  const png = await page.screenshot({ path: screenshotPath, fullPage: true });
  check(png.length > 20000, `screenshot is only ${png.length} bytes`);
  const colours = await page.evaluate(async (base64) => {
    const image = new Image();
    image.src = "data:image/png;base64," + base64;
    await image.decode();
    const canvas = document.createElement("canvas");
    canvas.width = image.width; canvas.height = image.height;
    const ctx = canvas.getContext("2d");
    ctx.drawImage(image, 0, 0);
    const pixels = ctx.getImageData(0, 0, canvas.width, canvas.height).data, seen = new Set();
    for (let k = 0; k < pixels.length; k += 4) seen.add((pixels[k] << 16) | (pixels[k + 1] << 8) | pixels[k + 2]);
    return seen.size;
  }, png.toString("base64"));
  check(colours > 200, `screenshot looks blank: ${colours} distinct colours`);

  check(consoleErrors.length === 0, `console errors: ${consoleErrors.join(" | ")}`);
  check(externalRequests.length === 0, `page requested the network: ${externalRequests.join(", ")}`);
  console.log(`viewer_browser_test: ${frames} frames, screenshot ${png.length} bytes with ${colours} colours, ` +
              `${failures.length} failed check(s) (Chromium at ${chromiumPath})`);
} catch (error) {
  failures.push(`unexpected error: ${error && error.message ? error.message.split("\n")[0] : error}`);
} finally {
  if (browser) await browser.close();
  rmSync(scratch, { recursive: true, force: true });
}

for (const failure of failures) console.error(`viewer_browser_test: FAIL: ${failure}`);
process.exit(failures.length === 0 ? 0 : 1);
