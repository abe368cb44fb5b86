// The page written by `covgame view` (see covgame/render/html_viewer.h). This file is
// an HTML document wrapped in a C++ raw string literal; html_viewer.cc
// includes it and replaces __COVGAME_TITLE__ (HTML-escaped text) and
// __COVGAME_DATA__ (JSON, with "</" escaped). The page must stay
// self-contained: no external URLs, fonts or scripts.
R"covgame_html(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<link rel="icon" href="data:,">
<title>covgame viewer: __COVGAME_TITLE__</title>
<style>
  :root { --agent: #e66100; --adversary: #1a9850; --ink: #222; --muted: #666; --panel: #f6f7f9; }
  * { box-sizing: border-box; }
  body { margin: 0; font: 14px/1.4 system-ui, -apple-system, "Segoe UI", sans-serif; color: var(--ink); background: #fff; }
  header { padding: 8px 16px; border-bottom: 1px solid #ddd; display: flex; gap: 16px; align-items: baseline; flex-wrap: wrap; }
  header h1 { font-size: 16px; margin: 0; }
  header .status { color: var(--muted); }
  main { display: flex; gap: 16px; padding: 12px 16px; flex-wrap: wrap; }
  /* The map is square and fits the viewport: as wide as the row allows, at
     most the window height minus the header and padding. */
  #stage { position: relative; flex: 1 1 560px; min-width: 320px; max-width: min(900px, calc(100vh - 64px)); }
  #map { width: 100%; aspect-ratio: 1 / 1; display: block; border: 1px solid #ccc; background: #fff; cursor: crosshair; }
  #tooltip { position: absolute; pointer-events: none; background: rgba(255,255,255,0.95); border: 1px solid #999;
             border-radius: 4px; padding: 4px 8px; font-size: 12px; white-space: pre; display: none; box-shadow: 0 1px 4px rgba(0,0,0,.2); }
  aside { flex: 0 1 360px; min-width: 280px; display: flex; flex-direction: column; gap: 12px; }
  .panel { background: var(--panel); border: 1px solid #e2e4e8; border-radius: 6px; padding: 10px 12px; }
  .controls { display: flex; gap: 8px; align-items: center; flex-wrap: wrap; }
  #slider { width: 100%; }
  button { font: inherit; padding: 4px 12px; border: 1px solid #aaa; border-radius: 4px; background: #fff; cursor: pointer; }
  button:hover { background: #eef; }
  label { user-select: none; }
  #readout { font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: 13px; white-space: pre; overflow-x: auto; }
  #chart { width: 100%; height: 170px; display: block; background: #fff; border: 1px solid #ddd; cursor: pointer; }
  .legend span { display: inline-flex; align-items: center; gap: 4px; margin-right: 12px; }
  .swatch { width: 18px; height: 0; border-top: 3px solid; display: inline-block; }
  .muted { color: var(--muted); font-size: 12px; }
</style>
</head>
<body>
<header>
  <h1>covgame viewer: __COVGAME_TITLE__</h1>
  <span class="status" id="status"></span>
</header>
<main>
  <div id="stage">
    <canvas id="map" aria-label="domain, Voronoi cells, risk density and trajectories"></canvas>
    <div id="tooltip"></div>
  </div>
  <aside>
    <div class="panel">
      <div class="controls">
        <button id="play" type="button" title="play / pause (space)">Play</button>
        <label>speed <select id="speed" title="simulation time units per second of playback"></select></label>
        <span id="frame-label" class="muted"></span>
      </div>
      <input id="slider" type="range" min="0" max="0" value="0" step="1" aria-label="time">
      <div class="controls">
        <label><input type="checkbox" id="show-cells" checked> cells</label>
        <label><input type="checkbox" id="show-density" checked> density</label>
        <label><input type="checkbox" id="show-trails" checked> trails</label>
        <label><input type="checkbox" id="show-centroids"> centroids</label>
        <label><input type="checkbox" id="show-labels" checked> labels</label>
      </div>
    </div>
    <div class="panel"><div id="readout"></div></div>
    <div class="panel">
      <canvas id="chart" aria-label="H over time; click to seek"></canvas>
      <div class="muted">H(t), log scale; click to jump.</div>
    </div>
    <div class="panel legend">
      <span><i class="swatch" style="border-color: var(--agent)"></i>agents p<sub>i</sub> (triangles)</span>
      <span><i class="swatch" style="border-color: var(--adversary); border-top-style: dashed"></i>adversaries s<sub>j</sub> (circles)</span>
      <div class="muted">Hover over an agent or adversary for its readout. Keys: space play/pause, &larr;/&rarr; step.</div>
    </div>
  </aside>
</main>
<script id="covgame-data" type="application/json">__COVGAME_DATA__</script>
<script>
"use strict";
(function () {
  const D = JSON.parse(document.getElementById("covgame-data").textContent);
  const F = D.t.length, M = D.M, N = D.N;
  const AGENT = "#e66100", ADVERSARY = "#1a9850";
  const $ = (id) => document.getElementById(id);
  const map = $("map"), chart = $("chart"), slider = $("slider"), tooltip = $("tooltip");
  const ui = { cells: $("show-cells"), density: $("show-density"), trails: $("show-trails"), centroids: $("show-centroids"), labels: $("show-labels") };
  let frame = 0, playing = false, hover = null, lastTick = 0, playTime = D.t[0];

  // ---- geometry ----
  let xmin = Infinity, xmax = -Infinity, ymin = Infinity, ymax = -Infinity;
  for (const [x, y] of D.domain) { xmin = Math.min(xmin, x); xmax = Math.max(xmax, x); ymin = Math.min(ymin, y); ymax = Math.max(ymax, y); }
  const span = Math.max(xmax - xmin, ymax - ymin);
  // CSS-pixel margins around the domain: tick labels left and below, the
  // density colour bar on the right.
  const MARGIN = { l: 48, r: 78, t: 24, b: 34 };
  let view = { scale: 1, ox: 0, oy: 0, dpr: 1 };
  function layout() {
    const dpr = window.devicePixelRatio || 1;
    const w = map.clientWidth, h = map.clientHeight;
    map.width = Math.round(w * dpr); map.height = Math.round(h * dpr);
    const aw = Math.max(10, w - MARGIN.l - MARGIN.r), ah = Math.max(10, h - MARGIN.t - MARGIN.b);
    const scale = Math.min(aw / (xmax - xmin), ah / (ymax - ymin));
    view = { scale, dpr, ox: MARGIN.l + (aw - scale * (xmax - xmin)) / 2, oy: MARGIN.b + (ah - scale * (ymax - ymin)) / 2 };
    chart.width = Math.round(chart.clientWidth * dpr); chart.height = Math.round(chart.clientHeight * dpr);
  }
  const X = (x) => view.ox + (x - xmin) * view.scale;            // CSS pixels
  const Y = (y) => map.clientHeight - view.oy - (y - ymin) * view.scale;
  const worldX = (px) => xmin + (px - view.ox) / view.scale;
  const worldY = (py) => ymin + (map.clientHeight - view.oy - py) / view.scale;

  function inDomain(x, y) {  // convex, counter-clockwise vertices
    const v = D.domain;
    for (let k = 0; k < v.length; k++) {
      const a = v[k], b = v[(k + 1) % v.length];
      if ((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) < -1e-9 * span * span) return false;
    }
    return true;
  }

  // ---- risk density (display only, eq. phij): phibar(q) = sum_j exp(-d^T Sigma_j^-1 d / 2) / (2 pi sqrt(det Sigma_j)),
  // d = q - s_j; Sigma_j = [[a, b], [b, c]] from D.covariance, else sigma_j^2 I. Sigma^-1 = [[c, -b], [-b, a]] / det. ----
  const SIGMA = [];
  for (let j = 0; j < N; j++) {
    const [a, b, c] = D.covariance ? D.covariance[j] : [D.sigma[j] * D.sigma[j], 0, D.sigma[j] * D.sigma[j]];
    const det = a * c - b * b;
    SIGMA.push({ a: a / det, b: b / det, c: c / det, norm: 1 / (2 * Math.PI * Math.sqrt(det)) });
  }
  function phibar(f, x, y) {
    let sum = 0;
    for (let j = 0; j < N; j++) {
      const dx = x - D.s[f][2 * j], dy = y - D.s[f][2 * j + 1], w = SIGMA[j];
      sum += Math.exp(-0.5 * (w.c * dx * dx - 2 * w.b * dx * dy + w.a * dy * dy)) * w.norm;
    }
    return sum;
  }
  let densityMax = 0;
  for (let f = 0; f < F; f++) for (let j = 0; j < N; j++) densityMax = Math.max(densityMax, phibar(f, D.s[f][2 * j], D.s[f][2 * j + 1]));
  if (!(densityMax > 0)) densityMax = 1;
  const PALETTE = [[255, 255, 255], [222, 235, 247], [158, 202, 225], [66, 146, 198], [8, 81, 156]];
  function colour(u) {
    u = Math.max(0, Math.min(1, u)) * (PALETTE.length - 1);
    const k = Math.min(PALETTE.length - 2, Math.floor(u)), w = u - k, a = PALETTE[k], b = PALETTE[k + 1];
    return [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])];
  }
  const G = 160, densityCanvas = document.createElement("canvas");
  densityCanvas.width = G; densityCanvas.height = G;
  let densityFrame = -1;
  function renderDensity(f) {
    if (densityFrame === f) return;
    const ctx = densityCanvas.getContext("2d"), image = ctx.createImageData(G, G);
    for (let iy = 0; iy < G; iy++) {
      const y = ymax - (iy + 0.5) * (ymax - ymin) / G;
      for (let ix = 0; ix < G; ix++) {
        const x = xmin + (ix + 0.5) * (xmax - xmin) / G, c = colour(phibar(f, x, y) / densityMax), o = 4 * (iy * G + ix);
        image.data[o] = c[0]; image.data[o + 1] = c[1]; image.data[o + 2] = c[2]; image.data[o + 3] = 255;
      }
    }
    ctx.putImageData(image, 0, 0);
    densityFrame = f;
  }

  // ---- drawing ----
  function polygonPath(ctx, flat) {
    ctx.beginPath();
    for (let k = 0; k < flat.length; k += 2) (k ? ctx.lineTo : ctx.moveTo).call(ctx, X(flat[k]), Y(flat[k + 1]));
    ctx.closePath();
  }
  const domainFlat = D.domain.flat();
  function triangle(ctx, x, y, r) {
    ctx.beginPath(); ctx.moveTo(x, y - r); ctx.lineTo(x + 0.866 * r, y + 0.5 * r); ctx.lineTo(x - 0.866 * r, y + 0.5 * r); ctx.closePath();
  }
  // Tick values on [lo, hi]: steps of 1, 2 or 5 times a power of ten, about
  // `count` of them.
  function ticks(lo, hi, count) {
    const raw = (hi - lo) / Math.max(1, count), power = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((m) => m * power).find((s) => s >= raw) || 10 * power;
    const out = [];
    for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) out.push(Math.abs(v) < 1e-12 * step ? 0 : v);
    return out;
  }
  const tickLabel = (v) => String(Number(v.toPrecision(6)));
  function drawAxes(ctx) {
    ctx.strokeStyle = "#555"; ctx.fillStyle = "#333"; ctx.lineWidth = 1; ctx.font = "12px system-ui, sans-serif";
    const x0 = X(xmin), x1 = X(xmax), y0 = Y(ymin), y1 = Y(ymax);
    ctx.beginPath(); ctx.moveTo(x0, y0 + 4); ctx.lineTo(x1, y0 + 4); ctx.moveTo(x0 - 4, y0); ctx.lineTo(x0 - 4, y1); ctx.stroke();
    ctx.textAlign = "center"; ctx.textBaseline = "top";
    for (const v of ticks(xmin, xmax, 5)) { ctx.beginPath(); ctx.moveTo(X(v), y0 + 4); ctx.lineTo(X(v), y0 + 9); ctx.stroke(); ctx.fillText(tickLabel(v), X(v), y0 + 11); }
    ctx.textAlign = "right"; ctx.textBaseline = "middle";
    for (const v of ticks(ymin, ymax, 5)) { ctx.beginPath(); ctx.moveTo(x0 - 4, Y(v)); ctx.lineTo(x0 - 9, Y(v)); ctx.stroke(); ctx.fillText(tickLabel(v), x0 - 11, Y(v)); }
    ctx.font = "italic 13px system-ui, sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "alphabetic";
    ctx.fillText("x", x1 + 6, y0 + 8); ctx.textAlign = "center"; ctx.fillText("y", x0 - 4, y1 - 9);
  }
  // The density's colour bar, 0 .. densityMax (the largest phibar of the run).
  function drawColourBar(ctx) {
    const bx = X(xmax) + 22, top = Y(ymax), bottom = Y(ymin), width = 12;
    for (let k = 0; k < 64; k++) {
      const c = colour((k + 0.5) / 64), y = bottom - (k + 1) * (bottom - top) / 64;
      ctx.fillStyle = "rgb(" + c.map(Math.round).join(",") + ")"; ctx.fillRect(bx, y, width, (bottom - top) / 64 + 0.5);
    }
    ctx.strokeStyle = "#555"; ctx.lineWidth = 1; ctx.strokeRect(bx, top, width, bottom - top);
    ctx.fillStyle = "#333"; ctx.font = "11px system-ui, sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "middle";
    for (const u of [0, 0.5, 1]) {
      const y = bottom - u * (bottom - top);
      ctx.beginPath(); ctx.moveTo(bx + width, y); ctx.lineTo(bx + width + 4, y); ctx.stroke();
      ctx.fillText(u === 0 ? "0" : (u * densityMax).toPrecision(2), bx + width + 6, y);
    }
    ctx.textBaseline = "alphabetic"; ctx.font = "italic 12px system-ui, sans-serif";
    ctx.fillText("\u03c6\u0304", bx, top - 2 > 10 ? top - 2 : top + 10);
  }
  // A text label with a white halo, readable over cells and density.
  function haloText(ctx, text, x, y, colourName) {
    ctx.font = "bold 12px system-ui, sans-serif"; ctx.textAlign = "left"; ctx.textBaseline = "middle";
    ctx.lineWidth = 3; ctx.strokeStyle = "rgba(255,255,255,0.9)"; ctx.strokeText(text, x, y);
    ctx.fillStyle = colourName; ctx.fillText(text, x, y);
  }
  function drawMap() {
    const ctx = map.getContext("2d");
    ctx.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, map.clientWidth, map.clientHeight);
    ctx.save(); polygonPath(ctx, domainFlat); ctx.clip();
    if (ui.density.checked) {
      renderDensity(frame);
      ctx.imageSmoothingEnabled = true;
      ctx.drawImage(densityCanvas, X(xmin), Y(ymax), (xmax - xmin) * view.scale, (ymax - ymin) * view.scale);
    }
    if (ui.cells.checked && D.cells[frame]) {
      ctx.strokeStyle = "#303030"; ctx.lineWidth = 1;
      for (const cell of D.cells[frame]) { if (cell.length >= 6) { polygonPath(ctx, cell); ctx.stroke(); } }
      if (hover && hover.kind === "cell" && D.cells[frame][hover.index]) {
        ctx.fillStyle = "rgba(230, 97, 0, 0.12)"; polygonPath(ctx, D.cells[frame][hover.index]); ctx.fill();
      }
    }
    ctx.restore();
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1.5; polygonPath(ctx, domainFlat); ctx.stroke();
    drawAxes(ctx);
    if (ui.density.checked) drawColourBar(ctx);
    if (ui.trails.checked) {
      ctx.lineWidth = 1.6;
      for (const [team, count, colourName, dash] of [["p", M, AGENT, []], ["s", N, ADVERSARY, [6, 4]]]) {
        ctx.strokeStyle = colourName; ctx.setLineDash(dash);
        for (let i = 0; i < count; i++) {
          ctx.beginPath();
          for (let f = 0; f <= frame; f++) (f ? ctx.lineTo : ctx.moveTo).call(ctx, X(D[team][f][2 * i]), Y(D[team][f][2 * i + 1]));
          ctx.stroke();
        }
      }
      ctx.setLineDash([]);
      // start markers, hollow
      ctx.lineWidth = 1.5;
      for (let i = 0; i < M; i++) { ctx.strokeStyle = AGENT; triangle(ctx, X(D.p[0][2 * i]), Y(D.p[0][2 * i + 1]), 7); ctx.stroke(); }
      for (let j = 0; j < N; j++) { ctx.strokeStyle = ADVERSARY; ctx.beginPath(); ctx.arc(X(D.s[0][2 * j]), Y(D.s[0][2 * j + 1]), 6, 0, 2 * Math.PI); ctx.stroke(); }
    }
    if (ui.centroids.checked && D.cp[frame]) {
      // Crosses with a white halo, so they show over the density and cells.
      const cross = (x, y, c) => {
        for (const [style, width] of [["#fff", 5], [c, 2.2]]) {
          ctx.strokeStyle = style; ctx.lineWidth = width; ctx.beginPath();
          ctx.moveTo(x - 7, y - 7); ctx.lineTo(x + 7, y + 7); ctx.moveTo(x + 7, y - 7); ctx.lineTo(x - 7, y + 7); ctx.stroke();
        }
      };
      for (let i = 0; i < M; i++) cross(X(D.cp[frame][2 * i]), Y(D.cp[frame][2 * i + 1]), AGENT);
      for (let j = 0; j < N; j++) cross(X(D.cs[frame][2 * j]), Y(D.cs[frame][2 * j + 1]), ADVERSARY);
    }
    ctx.lineWidth = 1.2; ctx.strokeStyle = "#000";
    for (let i = 0; i < M; i++) {
      ctx.fillStyle = AGENT; triangle(ctx, X(D.p[frame][2 * i]), Y(D.p[frame][2 * i + 1]), hover && hover.kind === "p" && hover.index === i ? 11 : 8);
      ctx.fill(); ctx.stroke();
    }
    for (let j = 0; j < N; j++) {
      ctx.fillStyle = ADVERSARY; ctx.beginPath();
      ctx.arc(X(D.s[frame][2 * j]), Y(D.s[frame][2 * j + 1]), hover && hover.kind === "s" && hover.index === j ? 9 : 6.5, 0, 2 * Math.PI);
      ctx.fill(); ctx.stroke();
    }
    if (ui.labels.checked) {
      for (let i = 0; i < M; i++) haloText(ctx, "p" + (i + 1), X(D.p[frame][2 * i]) + 9, Y(D.p[frame][2 * i + 1]) - 9, AGENT);
      for (let j = 0; j < N; j++) haloText(ctx, "s" + (j + 1), X(D.s[frame][2 * j]) + 9, Y(D.s[frame][2 * j + 1]) + 10, "#0b6b32");
    }
  }

  const positiveH = D.H.filter((h) => h > 0 && isFinite(h));
  const logHmin = Math.log10(positiveH.length ? Math.min(...positiveH) : 1), logHmax = Math.log10(positiveH.length ? Math.max(...positiveH) : 10);
  const logSpan = Math.max(1e-9, logHmax - logHmin);
  const chartPad = { l: 46, r: 8, t: 8, b: 22 };
  const chartX = (t) => chartPad.l + (t - D.t[0]) / Math.max(1e-300, D.t[F - 1] - D.t[0]) * (chart.clientWidth - chartPad.l - chartPad.r);
  const chartY = (h) => chart.clientHeight - chartPad.b - (Math.log10(h) - logHmin) / logSpan * (chart.clientHeight - chartPad.t - chartPad.b);
  function fmt(v, digits = 5) { return v === null || v === undefined ? "n/a" : (isFinite(v) ? Number(v).toPrecision(digits) : String(v)); }
  function drawChart() {
    const ctx = chart.getContext("2d"), w = chart.clientWidth, h = chart.clientHeight;
    ctx.setTransform(view.dpr, 0, 0, view.dpr, 0, 0);
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
    ctx.strokeStyle = "#999"; ctx.lineWidth = 1; ctx.strokeRect(chartPad.l, chartPad.t, w - chartPad.l - chartPad.r, h - chartPad.t - chartPad.b);
    ctx.fillStyle = "#444"; ctx.font = "11px system-ui, sans-serif"; ctx.textAlign = "right";
    // Three significant digits without exponent notation, so "7660" fits the margin.
    const axisLabel = (v) => String(Number(v.toPrecision(3)));
    ctx.fillText(axisLabel(Math.pow(10, logHmax)), chartPad.l - 4, chartPad.t + 9);
    ctx.fillText(axisLabel(Math.pow(10, logHmin)), chartPad.l - 4, h - chartPad.b);
    ctx.textAlign = "center";
    ctx.fillText("t = " + fmt(D.t[0], 3), chartPad.l + 24, h - 6); ctx.fillText(fmt(D.t[F - 1], 4), w - chartPad.r - 14, h - 6);
    if (!positiveH.length) return;
    for (const [upTo, style, width] of [[F - 1, "#bbb", 1.5], [frame, "#2c3e91", 2]]) {
      ctx.strokeStyle = style; ctx.lineWidth = width; ctx.beginPath();
      let started = false;
      for (let f = 0; f <= upTo; f++) {
        if (!(D.H[f] > 0)) { started = false; continue; }
        (started ? ctx.lineTo : ctx.moveTo).call(ctx, chartX(D.t[f]), chartY(D.H[f])); started = true;
      }
      ctx.stroke();
    }
    ctx.strokeStyle = "#c00"; ctx.lineWidth = 1; ctx.beginPath(); ctx.moveTo(chartX(D.t[frame]), chartPad.t); ctx.lineTo(chartX(D.t[frame]), h - chartPad.b); ctx.stroke();
  }
  function drawReadout() {
    const lines = [
      "t               " + fmt(D.t[frame], 6) + "   (frame " + (frame + 1) + "/" + F + ")",
      "H               " + fmt(D.H[frame], 8),
      "Lyapunov ratio  " + (D.ratio[frame] === null ? "inf" : fmt(D.ratio[frame], 5)),
      "gamma = k_p/k_s " + fmt(D.k_p / D.k_s, 4),
    ];
    if (hover) lines.push("", hover.text);
    $("readout").textContent = lines.join("\n");
    $("frame-label").textContent = "t = " + fmt(D.t[frame], 4);
  }
  function draw() { drawMap(); drawChart(); drawReadout(); }

  // ---- hover ----
  function describe(kind, i) {
    const f = frame;
    if (kind === "p") {
      return "agent p" + (i + 1) + "\n  position  (" + fmt(D.p[f][2 * i]) + ", " + fmt(D.p[f][2 * i + 1]) + ")" +
        "\n  mass m_i  " + fmt(D.mass[f] ? D.mass[f][i] : null) +
        (D.cp[f] ? "\n  centroid  (" + fmt(D.cp[f][2 * i]) + ", " + fmt(D.cp[f][2 * i + 1]) + ")" : "");
    }
    if (kind === "s") {
      return "adversary s" + (i + 1) + "  (sigma " + fmt(D.sigma[i], 4) + ")\n  position  (" + fmt(D.s[f][2 * i]) + ", " + fmt(D.s[f][2 * i + 1]) + ")" +
        "\n  weighted mass  " + fmt(D.wmass[f] ? D.wmass[f][i] : null) +
        (D.cs[f] ? "\n  centroid  (" + fmt(D.cs[f][2 * i]) + ", " + fmt(D.cs[f][2 * i + 1]) + ")" : "");
    }
    return "";
  }
  function updateHover(event) {
    const rect = map.getBoundingClientRect(), px = event.clientX - rect.left, py = event.clientY - rect.top;
    let best = null, bestDistance = 12;
    for (const [kind, count] of [["p", M], ["s", N]]) {
      for (let i = 0; i < count; i++) {
        const d = Math.hypot(X(D[kind][frame][2 * i]) - px, Y(D[kind][frame][2 * i + 1]) - py);
        if (d < bestDistance) { bestDistance = d; best = { kind, index: i }; }
      }
    }
    const x = worldX(px), y = worldY(py);
    if (best) {
      hover = { ...best, text: describe(best.kind, best.index) };
    } else if (inDomain(x, y)) {
      let nearest = 0, nd = Infinity;
      for (let i = 0; i < M; i++) { const d = Math.hypot(D.p[frame][2 * i] - x, D.p[frame][2 * i + 1] - y); if (d < nd) { nd = d; nearest = i; } }
      hover = { kind: "cell", index: nearest, text: "q = (" + fmt(x, 4) + ", " + fmt(y, 4) + ")  in cell V" + (nearest + 1) + "\n  phibar(q)  " + fmt(phibar(frame, x, y), 4) };
    } else {
      hover = null;
    }
    if (hover) {
      tooltip.textContent = hover.text; tooltip.style.display = "block";
      tooltip.style.left = Math.min(px + 14, map.clientWidth - tooltip.offsetWidth - 4) + "px"; tooltip.style.top = (py + 14) + "px";
    } else {
      tooltip.style.display = "none";
    }
    draw();
  }
  map.addEventListener("mousemove", updateHover);
  map.addEventListener("mouseleave", () => { hover = null; tooltip.style.display = "none"; draw(); });

  // ---- time controls ----
  function setFrame(f) {
    frame = Math.max(0, Math.min(F - 1, Math.round(f)));
    slider.value = String(frame);
    if (hover && hover.kind !== "cell") hover.text = describe(hover.kind, hover.index);
    draw();
  }
  slider.max = String(F - 1);
  slider.addEventListener("input", () => { setFrame(Number(slider.value)); playTime = D.t[frame]; });
  chart.addEventListener("click", (event) => {
    const rect = chart.getBoundingClientRect(), t = D.t[0] + (event.clientX - rect.left - chartPad.l) / (chart.clientWidth - chartPad.l - chartPad.r) * (D.t[F - 1] - D.t[0]);
    let f = 0; while (f + 1 < F && D.t[f + 1] <= t) f++;
    setFrame(f); playTime = D.t[frame];
  });
  function setPlaying(on) {
    playing = on && F > 1; $("play").textContent = playing ? "Pause" : "Play";
    if (playing) { if (frame >= F - 1) setFrame(0); playTime = D.t[frame]; lastTick = performance.now(); requestAnimationFrame(tick); }
  }
  // Playback speed in simulation time units per second of wall time. The
  // default plays the whole run in about 10 s, rounded to 1, 2 or 5 times a
  // power of ten.
  const runSpan = Math.max(1e-300, D.t[F - 1] - D.t[0]);
  const niceCeil = (r) => { const p = Math.pow(10, Math.floor(Math.log10(r))); return [1, 2, 5, 10].map((m) => m * p).find((v) => v >= 0.999 * r); };
  const baseSpeed = niceCeil(runSpan / 10);
  for (const factor of [0.1, 0.2, 0.5, 1, 2, 5, 10]) {
    const option = document.createElement("option"), v = baseSpeed * factor;
    option.value = String(v); option.textContent = tickLabel(v) + " t/s"; option.selected = factor === 1;
    $("speed").appendChild(option);
  }
  // The frame shown is the last sample at or before the playback time.
  function frameAt(t) {
    let lo = 0, hi = F - 1;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (D.t[mid] <= t) lo = mid; else hi = mid - 1; }
    return lo;
  }
  function tick(now) {
    if (!playing) return;
    playTime += (now - lastTick) / 1000 * Number($("speed").value);
    lastTick = now;
    if (playTime >= D.t[F - 1]) { setFrame(F - 1); setPlaying(false); return; }
    const f = frameAt(playTime);
    if (f !== frame) setFrame(f);
    requestAnimationFrame(tick);
  }
  $("play").addEventListener("click", () => setPlaying(!playing));
  for (const box of Object.values(ui)) box.addEventListener("change", draw);
  document.addEventListener("keydown", (event) => {
    if (event.target instanceof HTMLSelectElement) return;
    if (event.key === " ") { event.preventDefault(); setPlaying(!playing); }
    if (event.key === "ArrowRight") { setFrame(frame + 1); playTime = D.t[frame]; }
    if (event.key === "ArrowLeft") { setFrame(frame - 1); playTime = D.t[frame]; }
  });
  window.addEventListener("resize", () => { layout(); draw(); });

  $("status").textContent = "status: " + D.status + (D.reason ? " (" + D.reason + ")" : "") + "  |  M = " + M + " agents, N = " + N +
    " adversaries  |  k_p = " + fmt(D.k_p, 4) + ", k_s = " + fmt(D.k_s, 4) + (D.subsampled ? "  |  " + F + " of " + D.rows + " samples shown" : "");
  layout();
  setFrame(0);
  // For tests and scripting: the frame, and where a point of the domain is
  // drawn, in client (viewport) coordinates.
  window.covgameViewer = {
    frames: F, setFrame, get frame() { return frame; }, get speed() { return Number($("speed").value); },
    toClient(x, y) { const r = map.getBoundingClientRect(); return { x: r.left + X(x), y: r.top + Y(y) }; },
    xTicks: () => ticks(xmin, xmax, 5), yTicks: () => ticks(ymin, ymax, 5), densityMax,
  };
})();
</script>
</body>
</html>
)covgame_html"
