// Browser test of the page written by `covgame view`: a real headless
// Chromium (Debian's `chromium`), driven by playwright-core.
//
// Usage: node viewer_test.mjs --covgame PATH/TO/covgame --source-dir REPO [--screenshots DIR]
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
//   - a screenshot of the page is not blank (many distinct colours);
//   - the density heat map uses each adversary's full covariance Sigma_j
//     when the run has one: around one adversary with a rotated, elongated
//     Sigma the map is darker (denser) along the major axis than along the
//     minor axis or the mirrored direction at the same distance, and every
//     probed pixel has the palette colour of
//     phi(q) = exp(-d^T Sigma^-1 d / 2) / (2 pi sqrt(det Sigma)); an
//     isotropic run of the same det Sigma is round and has the colours of
//     sigma^2 I, with no covariance in the page's data.
import { createHash } from "node:crypto";
import { execFileSync } from "node:child_process";
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import path from "node:path";
import { pathToFileURL } from "node:url";
import { argument, checker, findExecutable } from "./support.mjs";

const { failures, check, die } = checker("viewer_browser_test");

const covgame = argument("--covgame");
const sourceDir = argument("--source-dir");
const screenshots = argument("--screenshots");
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

  // ---- the density of an anisotropic Sigma, against an isotropic one ----
  // One adversary at the centre, three agents in the corners (so that no
  // marker covers a probe), frame 0 (t = 0: the adversary exactly at s).
  // Sigma = R(30 deg) diag(30^2, 8^2) R(30 deg)^T; the isotropic run has
  // sigma^2 = 30 * 8, the same det Sigma and so the same peak density.
  const theta = Math.PI / 6, lambda = [900, 64];
  const sigmaAniso = [[691.0, 361.99861878189535], [361.99861878189535, 273.0]];
  const PALETTE = [[255, 255, 255], [222, 235, 247], [158, 202, 225], [66, 146, 198], [8, 81, 156]];
  const paletteRed = (u) => {   // the viewer's colour(u), red channel
    u = Math.max(0, Math.min(1, u)) * (PALETTE.length - 1);
    const k = Math.min(PALETTE.length - 2, Math.floor(u)), w = u - k;
    return PALETTE[k][0] + w * (PALETTE[k + 1][0] - PALETTE[k][0]);
  };
  let densityDeviation = 0;
  const densityProbe = async (name, adversaryLines, inverse) => {
    const scenario = path.join(scratch, `${name}.toml`);
    writeFileSync(scenario, `[domain]\nvertices = [[0.0, 0.0], [150.0, 0.0], [150.0, 150.0], [0.0, 150.0]]\n` +
      `[agents]\npositions = [[12.0, 12.0], [138.0, 12.0], [12.0, 138.0]]\ngain = 1.0\n` +
      `[adversaries]\npositions = [[75.0, 75.0]]\ngain = 1.0\n${adversaryLines}\n` +
      `[simulation]\nt_end = 2.0\noutput_dt = 0.5\n`);
    const dir = path.join(scratch, name), html = path.join(scratch, `${name}.html`);
    execFileSync(covgame, ["simulate", scenario, "--out", dir, "-q"], { stdio: ["ignore", "ignore", "inherit"] });
    execFileSync(covgame, ["view", dir, "--out", html], { stdio: ["ignore", "ignore", "inherit"] });
    await page.goto(pathToFileURL(html).href, { waitUntil: "load" });
    await page.waitForFunction(() => window.covgameViewer && window.covgameViewer.frames > 1, null, { timeout: 10000 });
    for (const box of ["#show-cells", "#show-trails", "#show-centroids", "#show-labels"]) await page.locator(box).uncheck();
    await page.evaluate(() => window.covgameViewer.setFrame(0));
    const d = 20;
    const directions = { major: theta, minor: theta + Math.PI / 2, mirrored: -theta, x: 0, y: Math.PI / 2 };
    const probes = [];
    for (const [label, angle] of Object.entries(directions)) {
      for (const sign of [1, -1]) probes.push({ label, sign, q: [75 + sign * d * Math.cos(angle), 75 + sign * d * Math.sin(angle)] });
    }
    const sampled = await page.evaluate((points) => {
      const map = document.getElementById("map"), ctx = map.getContext("2d"), dpr = window.devicePixelRatio || 1;
      const r = map.getBoundingClientRect();
      return {
        covariance: JSON.parse(document.getElementById("covgame-data").textContent).covariance,
        red: points.map(([x, y]) => {
          const c = window.covgameViewer.toClient(x, y);
          return ctx.getImageData(Math.round((c.x - r.left) * dpr), Math.round((c.y - r.top) * dpr), 1, 1).data[0];
        }),
      };
    }, probes.map((p) => p.q));
    const red = {};
    probes.forEach((p, k) => {
      red[`${p.label}${p.sign > 0 ? "+" : "-"}`] = sampled.red[k];
      // Relative density exp(-d^T Sigma^-1 d / 2) (the page divides by the
      // peak, 1 / (2 pi sqrt(det Sigma)) with one adversary).
      const dx = p.q[0] - 75, dy = p.q[1] - 75;
      const expected = paletteRed(Math.exp(-0.5 * (inverse[0][0] * dx * dx + 2 * inverse[0][1] * dx * dy + inverse[1][1] * dy * dy)));
      densityDeviation = Math.max(densityDeviation, Math.abs(sampled.red[k] - expected));
      // 6 of 255 levels: the heat map is a 160 x 160 grid (0.94 domain units
      // a cell) drawn smoothed, so a pixel is an interpolation of cell
      // centres up to half a cell away; over 0.5 units the colour changes by
      // at most ~5 levels at these distances (largest slope of the red
      // channel along the minor axis; measured: at most 2.8 levels).
      check(Math.abs(sampled.red[k] - expected) <= 6,
            `${name}: density pixel ${p.label} ${p.sign > 0 ? "+" : "-"}${d} at (${p.q.map((v) => v.toFixed(2))}) has red ${sampled.red[k]}, ` +
            `the formula's colour has ${expected.toFixed(1)}`);
    });
    return { red, covariance: sampled.covariance };
  };
  const det = sigmaAniso[0][0] * sigmaAniso[1][1] - sigmaAniso[0][1] ** 2;
  const inverseAniso = [[sigmaAniso[1][1] / det, -sigmaAniso[0][1] / det], [-sigmaAniso[0][1] / det, sigmaAniso[0][0] / det]];
  const aniso = await densityProbe("anisotropic", `covariance = ${JSON.stringify(sigmaAniso)}`, inverseAniso);
  check(Array.isArray(aniso.covariance) && aniso.covariance.length === 1, "anisotropic run: the page's data carries no covariance");
  // Darker = denser (the palette's red falls from 255 to 8). At d = 20 the
  // relative density is exp(-200/900) = 0.80 along the major axis, 0.044
  // along the minor axis and 0.090 in the mirrored direction (60 deg off the
  // major axis): 100 levels apart is far beyond any interpolation error.
  for (const sign of ["+", "-"]) {
    check(aniso.red[`major${sign}`] + 100 < aniso.red[`minor${sign}`],
          `anisotropic run: major-axis pixel (red ${aniso.red[`major${sign}`]}) is not much denser than the minor-axis one (${aniso.red[`minor${sign}`]})`);
    check(aniso.red[`major${sign}`] + 100 < aniso.red[`mirrored${sign}`],
          `anisotropic run: major-axis pixel (red ${aniso.red[`major${sign}`]}) is not much denser than the mirrored direction (${aniso.red[`mirrored${sign}`]}): the rotation's sign is lost`);
  }
  const sigma2 = Math.sqrt(lambda[0] * lambda[1]);
  const iso = await densityProbe("isotropic", `sigma = ${Math.sqrt(sigma2)}`, [[1 / sigma2, 0], [0, 1 / sigma2]]);
  check(iso.covariance === undefined, "isotropic run: the page's data has a covariance");
  const isoReds = Object.values(iso.red);
  check(Math.max(...isoReds) - Math.min(...isoReds) <= 2, `isotropic run: the density is not round (red ${JSON.stringify(iso.red)})`);
  if (screenshots) {
    await page.goto(pathToFileURL(path.join(scratch, "anisotropic.html")).href, { waitUntil: "load" });
    await page.screenshot({ path: path.join(screenshots, "viewer_anisotropic.png") });
  }

  check(consoleErrors.length === 0, `console errors: ${consoleErrors.join(" | ")}`);
  check(externalRequests.length === 0, `page requested the network: ${externalRequests.join(", ")}`);
  console.log(`viewer_browser_test: ${frames} frames, screenshot ${png.length} bytes with ${colours} colours, ` +
              `density pixels within ${densityDeviation.toFixed(1)} levels of the formula, ` +
              `${failures.length} failed check(s) (Chromium at ${chromiumPath})`);
} catch (error) {
  failures.push(`unexpected error: ${error && error.message ? error.message.split("\n")[0] : error}`);
} finally {
  if (browser) await browser.close();
  rmSync(scratch, { recursive: true, force: true });
}

for (const failure of failures) console.error(`viewer_browser_test: FAIL: ${failure}`);
process.exit(failures.length === 0 ? 0 : 1);
