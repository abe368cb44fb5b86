// The playground's WebAssembly engine (docs/playground/covgame.js, built by
// scripts/build-wasm.sh) against the native CLI, under node.
//
// Usage: node playground_engine_test.mjs --covgame PATH/TO/covgame --source-dir REPO [--module covgame.js]
// (ctest runs it as playground_engine_test). Exits 0 when every check
// passes, 1 with one line per failed check otherwise.
//
// Checks:
//   - evaluate() at the initial state of the paper's scenarios (3v3 at
//     gamma = 1 and 3, and with sigma = 60; 3v1 at sigma = 20 and 60) equals
//     `covgame eval` to 1e-13 relative: every number of the CLI's JSON (H,
//     lyapunov_ratio, each mass, centroid, weighted mass, velocity);
//   - exportToml() after edits (a moved agent, a moved adversary, new gains
//     and sigma, an added agent) reads back in the CLI: `covgame eval` on the
//     exported file reproduces the engine's evaluation to 1e-13;
//   - time slices take the steps of one run: ten step(1) from t = 0 give
//     the state and the accepted steps of one step(10) to rounding, and the
//     row t = 10 of `covgame simulate --set simulation.t_end=20` (the same
//     steps, dense output there) to 1e-10; a slice costs no restart: ten
//     slices evaluate the field as often as one;
//   - a wall-time budget (step(dt, budget_ms)) ends slices early on the same
//     run: budgeted slices to t = 10 take the accepted steps and field
//     evaluations of one step(10) and reach its state to rounding, with
//     samples on each slice's output_dt grid;
//   - anisotropic_3v3.toml: state() carries each Sigma_j (sigma^2 I for an
//     isotropic scenario), setSigma scales every Sigma_j to
//     (det Sigma_j)^(1/4) = sigma, and `covgame eval` of the export
//     reproduces the engine's H;
//   - the 1-D closed forms equal `covgame reduced`;
//   - bad input (TOML syntax, an agent moved outside the domain, a zero
//     gain) gives {error} with a message naming the key, and leaves the
//     state unchanged.
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { createRequire } from "node:module";
import { tmpdir } from "node:os";
import path from "node:path";

const failures = [];
let checks = 0;
function check(condition, message) {
  checks++;
  if (!condition) failures.push(message);
  return condition;
}
function die(message) {
  console.error(`playground_engine_test: FAIL: ${message}`);
  process.exit(1);
}
function argument(name) {
  const at = process.argv.indexOf(name);
  return at >= 0 && at + 1 < process.argv.length ? process.argv[at + 1] : undefined;
}

const covgame = argument("--covgame");
const sourceDir = argument("--source-dir");
if (!covgame || !sourceDir) die("usage: node playground_engine_test.mjs --covgame PATH --source-dir REPO [--module covgame.js]");
const modulePath = path.resolve(argument("--module") || path.join(sourceDir, "docs", "playground", "covgame.js"));
if (!existsSync(modulePath)) die(`${modulePath} not found: build it with \`bash scripts/build-wasm.sh\``);
if (!existsSync(covgame)) die(`covgame executable not found at ${covgame}; build the covgame_cli target first`);

const createCovgame = createRequire(import.meta.url)(modulePath);
const engine = await createCovgame();

function ok(value, what) {
  if (value && typeof value === "object" && typeof value.error === "string") {
    die(`${what}: unexpected error: ${value.error}`);
  }
  return value;
}
const example = (name) => path.join(sourceDir, "examples", name);
const cli = (args) => execFileSync(covgame, args, { encoding: "utf8", stdio: ["ignore", "pipe", "inherit"] });

// Relative comparison: |a - b| <= tol * max(|b|, 1). The engine and the CLI
// run the same C++ through different compilers (clang for wasm32, g++ for
// x86-64) and different libm (musl, glibc), so results may differ in the
// last bits of each elementary operation; 1e-13 allows ~500 ulps of
// accumulated rounding and nothing more. The max(., 1) guard keeps quantities
// that are exactly 0 in one build (a velocity component at a symmetric
// state) from demanding a relative match of rounding noise; every quantity
// compared here is O(1) or larger in its units.
let worst = { error: 0, where: "" };
function close(a, b, tol, where) {
  if (b === null) return check(a === Infinity, `${where}: engine ${a}, CLI null (+inf)`);
  const error = Math.abs(a - b) / Math.max(Math.abs(b), 1);
  if (error > worst.error) worst = { error, where };
  return check(Number.isFinite(a) && error <= tol, `${where}: engine ${a}, CLI ${b} (relative difference ${error.toExponential(2)} > ${tol})`);
}
function closePoints(a, b, tol, where) {
  close(a[0], b[0], tol, `${where}[0]`);
  close(a[1], b[1], tol, `${where}[1]`);
}
function compareEval(mine, native, tol, label) {
  close(mine.H, native.H, tol, `${label}: H`);
  close(mine.lyapunov_ratio, native.lyapunov_ratio, tol, `${label}: lyapunov_ratio`);
  check(mine.agents.length === native.agents.length, `${label}: ${mine.agents.length} agents, CLI ${native.agents.length}`);
  check(mine.adversaries.length === native.adversaries.length, `${label}: ${mine.adversaries.length} adversaries, CLI ${native.adversaries.length}`);
  native.agents.forEach((n, i) => {
    const m = mine.agents[i];
    if (!m) return;
    closePoints(m.position, n.position, tol, `${label}: agent ${i} position`);
    close(m.mass, n.mass, tol, `${label}: agent ${i} mass`);
    closePoints(m.centroid, n.centroid, tol, `${label}: agent ${i} centroid`);
    closePoints(m.velocity, n.velocity, tol, `${label}: agent ${i} velocity`);
  });
  native.adversaries.forEach((n, j) => {
    const m = mine.adversaries[j];
    if (!m) return;
    closePoints(m.position, n.position, tol, `${label}: adversary ${j} position`);
    close(m.weighted_mass, n.weighted_mass, tol, `${label}: adversary ${j} weighted_mass`);
    closePoints(m.centroid, n.centroid, tol, `${label}: adversary ${j} centroid`);
    closePoints(m.velocity, n.velocity, tol, `${label}: adversary ${j} velocity`);
  });
}

const kEvalTolerance = 1e-13;
const scratch = mkdtempSync(path.join(tmpdir(), "covgame-playground-engine-"));
try {
  // ---- evaluation at the scenarios' initial states ----
  const cases = [
    ["paper_3v3_gamma1.toml", []],
    ["paper_3v3_gamma3.toml", []],
    ["paper_3v3_gamma3.toml", ["adversaries.sigma=60"]],
    ["paper_3v1_sigma20.toml", []],
    ["paper_3v1_sigma60.toml", []],
  ];
  for (const [name, sets] of cases) {
    const game = new engine.Playground();
    let text = readFileSync(example(name), "utf8");
    for (const set of sets) text = text.replace(/^sigma = .*$/m, `sigma = ${set.split("=")[1]}`);
    ok(game.load(text, name), `load ${name}`);
    const mine = ok(game.evaluate(), `evaluate ${name}`);
    const native = JSON.parse(cli(["eval", example(name), ...sets.flatMap((s) => ["--set", s])]));
    compareEval(mine, native, kEvalTolerance, `${name}${sets.length ? " " + sets.join(" ") : ""}`);
    check(mine.agents.every((a) => a.cell.length >= 3), `${name}: an agent's cell has fewer than 3 vertices`);
    game.delete();
  }

  // ---- edits, export, and the CLI on the exported file ----
  {
    const game = new engine.Playground();
    ok(game.load(readFileSync(example("paper_3v3_gamma1.toml"), "utf8"), "paper_3v3_gamma1.toml"), "load");
    ok(game.moveAgent(1, 70.25, 60.5), "moveAgent");
    ok(game.moveAdversary(2, 20.0, 120.0), "moveAdversary");
    ok(game.setGains(1.7, 0.9), "setGains");
    ok(game.setSigma(33.3), "setSigma");
    ok(game.addAgent(120.0, 120.0), "addAgent");
    ok(game.step(3.0, 0), "step");
    const mine = ok(game.evaluate(), "evaluate after edits");
    const toml = ok(game.exportToml("exported by the engine test"), "exportToml").toml;
    const file = path.join(scratch, "exported.toml");
    writeFileSync(file, toml);
    const native = JSON.parse(cli(["eval", file]));
    compareEval(mine, native, kEvalTolerance, "exported after edits");
    check(mine.agents.length === 4, `after addAgent: ${mine.agents.length} agents, expected 4`);

    // ---- bad input: an error naming the key, state unchanged ----
    const before = JSON.stringify(ok(game.state(), "state"));
    const outside = game.moveAgent(0, 200.0, 10.0);
    check(outside && typeof outside.error === "string" && outside.error.includes("agents.positions[0]") &&
          outside.error.includes("outside the domain"),
          `moving an agent outside the domain: expected an error naming agents.positions[0], got ${JSON.stringify(outside)}`);
    const zeroGain = game.setGains(0.0, 1.0);
    check(zeroGain && typeof zeroGain.error === "string" && zeroGain.error.includes("agents.gain"),
          `a zero gain: expected an error naming agents.gain, got ${JSON.stringify(zeroGain)}`);
    const coincident = game.moveAgent(0, ...ok(game.state(), "state").p[1]);
    check(coincident && typeof coincident.error === "string" && coincident.error.includes("coincides"),
          `an agent moved onto another: expected an error, got ${JSON.stringify(coincident)}`);
    const badSlice = game.step(-1, 0);
    check(badSlice && typeof badSlice.error === "string", `step(-1): expected an error, got ${JSON.stringify(badSlice)}`);
    check(JSON.stringify(ok(game.state(), "state")) === before, "a rejected edit changed the state");
    const syntax = game.load("[domain\nvertices = 1", "broken.toml");
    check(syntax && typeof syntax.error === "string" && syntax.error.startsWith("broken.toml: line"),
          `TOML syntax error: expected "broken.toml: line ...", got ${JSON.stringify(syntax)}`);
    check(JSON.stringify(ok(game.state(), "state")) === before, "a rejected load changed the state");
    game.delete();
  }

  // ---- one slice of the dynamics against `covgame simulate` ----
  // All start at t = 0 with the integrator's own first step and take the
  // same accepted steps; the slices' ends and the CLI's rows are dense
  // output inside the same steps. So ten slices and one agree to rounding
  // (1e-13 relative, as one evaluation), and the CLI to the rounding of the
  // two builds amplified by ten time units of dynamics: 1e-10 relative to
  // the positions (~100) leaves three digits over the 1e-13 of one
  // evaluation.
  {
    const text = readFileSync(example("paper_3v3_gamma1.toml"), "utf8");
    const sliced = new engine.Playground(), whole = new engine.Playground();
    ok(sliced.load(text, "paper_3v3_gamma1.toml"), "load");
    ok(whole.load(text, "paper_3v3_gamma1.toml"), "load");
    let steps = 0, evaluations = 0;
    for (let k = 1; k <= 10; k++) {
      const slice = ok(sliced.step(1.0, 0), "step");
      check(slice.status === "t_end" && slice.t === k, `step(1) number ${k}: status ${slice.status}, t ${slice.t}`);
      steps += slice.steps;
      evaluations += slice.field_evaluations;
    }
    const one = ok(whole.step(10.0, 0), "step");
    check(one.status === "t_end" && one.t === 10, `step(10): status ${one.status}, t ${one.t}`);
    check(steps === one.steps && evaluations === one.field_evaluations,
          `ten step(1): ${steps} accepted steps and ${evaluations} field evaluations, one step(10): ${one.steps} and ${one.field_evaluations}`);
    const state = ok(sliced.state(), "state"), stateOne = ok(whole.state(), "state");
    state.p.forEach((q, i) => closePoints(q, stateOne.p[i], kEvalTolerance, `ten step(1) vs step(10): agent ${i}`));
    state.s.forEach((q, j) => closePoints(q, stateOne.s[j], kEvalTolerance, `ten step(1) vs step(10): adversary ${j}`));
    const run = path.join(scratch, "run");
    cli(["simulate", example("paper_3v3_gamma1.toml"), "--out", run, "--set", "simulation.t_end=20", "--quiet"]);
    const lines = readFileSync(path.join(run, "trajectory.csv"), "utf8").trim().split("\n");
    const header = lines[0].split(",");
    const row = lines.slice(1).map((line) => line.split(",").map(Number)).find((r) => r[0] === 10);
    if (check(row !== undefined, "covgame simulate wrote no row at t = 10")) {
      const at = (name) => row[header.indexOf(name)];
      state.p.forEach((q, i) => closePoints(q, [at(`p${i + 1}x`), at(`p${i + 1}y`)], 1e-10, `step(1) x 10 vs covgame simulate: agent ${i}`));
      state.s.forEach((q, j) => closePoints(q, [at(`s${j + 1}x`), at(`s${j + 1}y`)], 1e-10, `step(1) x 10 vs covgame simulate: adversary ${j}`));
    }
    sliced.delete();
    whole.delete();
  }

  // ---- a wall-time budget ends a slice early, on the same run ----
  // Budgeted slices (budget_ms > 0; a budget of 1 ns ends every slice after
  // its first chunk, half a step) from t = 0 until t = 10 against one
  // step(10): the same accepted steps and field evaluations, the same state
  // to rounding, every slice but the last "budget", and the samples on each
  // slice's grid t0 + k output_dt (none here: a one-chunk slice ends at or
  // before its first sample time); then a budget never reached gives the
  // samples of an unbudgeted slice.
  {
    const text = readFileSync(example("paper_3v3_gamma1.toml"), "utf8");
    const budgeted = new engine.Playground(), whole = new engine.Playground();
    ok(budgeted.load(text, "paper_3v3_gamma1.toml"), "load");
    ok(whole.load(text, "paper_3v3_gamma1.toml"), "load");
    const outputDt = ok(whole.state(), "state").simulation.output_dt;
    let t = 0, steps = 0, evaluations = 0, slices = 0, free = 0, offGrid = [], statuses = [];
    while (t < 10 && slices < 10000) {
      const slice = ok(budgeted.step(10 - t, 1e-6), "step");
      statuses.push(slice.status);
      for (const q of slice.samples) {
        const k = (q.t - t) / outputDt;
        if (!(q.t > t && q.t < slice.t) || Math.abs(k - Math.round(k)) > 1e-9) offGrid.push([t, q.t, slice.t]);
      }
      t = slice.t;
      steps += slice.steps;
      evaluations += slice.field_evaluations;
      if (slice.field_evaluations === 0) free++;
      slices++;
    }
    const one = ok(whole.step(10.0, 0), "step");
    check(t === 10 && statuses.slice(0, -1).every((st) => st === "budget") && statuses[statuses.length - 1] === "t_end",
          `budgeted slices: ended at t = ${t} after ${slices} slices, statuses ${[...new Set(statuses)]}`);
    // Half-step chunks: more slices than steps, some served by the dense
    // output of the step before (no field evaluation).
    check(slices > one.steps && free > 0, `budgeted slices: ${slices} slices (${free} without a field evaluation) for ${one.steps} steps`);
    check(steps === one.steps && evaluations === one.field_evaluations,
          `budgeted slices: ${steps} accepted steps and ${evaluations} field evaluations, one step(10): ${one.steps} and ${one.field_evaluations}`);
    check(offGrid.length === 0, `budgeted slices: samples off the slice's output_dt grid: ${JSON.stringify(offGrid.slice(0, 3))}`);
    const state = ok(budgeted.state(), "state"), stateOne = ok(whole.state(), "state");
    state.p.forEach((q, i) => closePoints(q, stateOne.p[i], kEvalTolerance, `budgeted slices vs step(10): agent ${i}`));
    state.s.forEach((q, j) => closePoints(q, stateOne.s[j], kEvalTolerance, `budgeted slices vs step(10): adversary ${j}`));
    // A budget never reached: the chunked slice to t = 10 gives the samples
    // of the one Advance to t = 10 (same times, same H to rounding).
    const chunked = new engine.Playground(), plain = new engine.Playground();
    ok(chunked.load(text, "paper_3v3_gamma1.toml"), "load");
    ok(plain.load(text, "paper_3v3_gamma1.toml"), "load");
    const long = ok(chunked.step(10.0, 1e9), "step"), short = ok(plain.step(10.0, 0), "step");
    if (check(long.status === "t_end" && long.samples.length === short.samples.length && short.samples.length === 10 / outputDt - 1,
              `step(10, 1e9): status ${long.status}, ${long.samples.length} samples; step(10, 0): ${short.samples.length}`)) {
      long.samples.forEach((q, k) => {
        check(Math.abs(q.t - short.samples[k].t) <= 1e-12, `step(10, 1e9) sample ${k} at t = ${q.t}, step(10, 0) at ${short.samples[k].t}`);
        close(q.H, short.samples[k].H, kEvalTolerance, `step(10, 1e9) vs step(10, 0): H of sample ${k}`);
      });
    }
    check(long.field_evaluations === short.field_evaluations, `step(10, 1e9): ${long.field_evaluations} field evaluations, step(10, 0): ${short.field_evaluations}`);
    chunked.delete();
    plain.delete();
    const badBudget = budgeted.step(1, -1);
    check(badBudget && typeof badBudget.error === "string" && badBudget.error.includes("budget"),
          `step(1, -1): expected an error naming the budget, got ${JSON.stringify(badBudget)}`);
    budgeted.delete();
    whole.delete();
  }

  // ---- anisotropic adversaries: the state's covariances, sigma scales them ----
  {
    const text = readFileSync(example("anisotropic_3v3.toml"), "utf8");
    const game = new engine.Playground();
    ok(game.load(text, "anisotropic_3v3.toml"), "load");
    const before = ok(game.state(), "state");
    check(before.anisotropic === true && before.covariance.length === 3 &&
          JSON.stringify(before.covariance[1]) === JSON.stringify([[475.0, 649.5190528383290], [649.5190528383290, 1225.0]]),
          `anisotropic_3v3.toml: state covariance ${JSON.stringify(before.covariance)}`);
    ok(game.setSigma(10), "setSigma");
    const after = ok(game.state(), "state");
    // Each Sigma_j (sqrt(det) = 400) scaled by 10^2 / 400.
    after.covariance.forEach((m, j) => {
      [[0, 0], [0, 1], [1, 1]].forEach(([r, c]) => close(m[r][c], before.covariance[j][r][c] / 4, 1e-14, `setSigma(10) on anisotropic_3v3.toml: Sigma_${j + 1}[${r}][${c}]`));
      close(after.sigma[j], 10, 1e-14, `setSigma(10) on anisotropic_3v3.toml: the display sigma_${j + 1}`);
    });
    const file = path.join(scratch, "anisotropic_sigma10.toml");
    writeFileSync(file, ok(game.exportToml(""), "exportToml").toml);
    close(ok(game.evaluate(), "evaluate").H, JSON.parse(cli(["eval", file])).H, kEvalTolerance, "setSigma(10) on anisotropic_3v3.toml: H against covgame eval of the export");
    const iso = ok(new engine.Playground(), "Playground");
    ok(iso.load(readFileSync(example("paper_3v3_gamma1.toml"), "utf8"), "paper_3v3_gamma1.toml"), "load");
    const isoState = ok(iso.state(), "state");
    check(isoState.anisotropic === false && JSON.stringify(isoState.covariance[0]) === JSON.stringify([[400, 0], [0, 400]]),
          `paper_3v3_gamma1.toml: state covariance ${JSON.stringify(isoState.covariance)}, expected sigma^2 I`);
    game.delete();
    iso.delete();
  }

  // ---- the 1-D closed forms ----
  for (const [a, b, sigma, gamma] of [[0, 1, 0.25, 1], [0, 100, 10, 0.5], [-2, 3, 2, 3]]) {
    const mine = ok(engine.reducedMidpoint(a, b, sigma, gamma, 1), "reducedMidpoint");
    const native = JSON.parse(cli(["reduced", "--interval", String(a), String(b), "--sigma", String(sigma), "--gamma", String(gamma)]));
    const label = `reduced [${a}, ${b}] sigma ${sigma} gamma ${gamma}`;
    for (const key of ["epsilon", "epsilon_c", "gamma_hopf", "trace", "det", "det_hessian"]) {
      close(mine[key], native[key], kEvalTolerance, `${label}: ${key}`);
    }
    close(mine.mu4, native.mu["4"], kEvalTolerance, `${label}: mu4`);
    check(mine.local_nash === native.local_nash, `${label}: local_nash ${mine.local_nash}, CLI ${native.local_nash}`);
    check((mine.hopf_angular_frequency === null) === (native.hopf_omega === null), `${label}: hopf omega presence differs`);
  }
} finally {
  rmSync(scratch, { recursive: true, force: true });
}

if (failures.length > 0) {
  for (const failure of failures) console.error(`playground_engine_test: FAIL: ${failure}`);
  process.exit(1);
}
console.log(`playground_engine_test: ${checks} checks passed; largest relative difference ${worst.error.toExponential(2)} (${worst.where})`);
