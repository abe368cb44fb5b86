// The playground's Web Worker: it owns the WebAssembly engine (covgame.js,
// built by scripts/build-wasm.sh) and runs every evaluation, time slice and
// analysis off the page's thread.
//
// The page loads this file and covgame.js as ordinary scripts and starts the
// worker from a Blob made of their source (index.html, startWorker), because
// a page opened from file:// may not start a worker from a file URL. So
// this file only defines covgameWorkerMain; it runs inside the worker.
//
// Protocol: the page posts {id, op, args}; the worker answers
// {id, result} or {id, error: "one-line message"}, in order.
"use strict";

function covgameWorkerMain(scope, createCovgame) {
  let engine = null;
  let game = null;
  const ready = createCovgame().then((module) => {
    engine = module;
    game = new module.Playground();
  });

  // The bindings return {error} instead of throwing (wasm/covgame_wasm.cc).
  function unwrap(value) {
    if (value !== null && typeof value === "object" && typeof value.error === "string") {
      throw new Error(value.error);
    }
    return value;
  }

  function snapshot() {
    return { state: unwrap(game.state()), evaluation: unwrap(game.evaluate()) };
  }

  function edit(result) {
    unwrap(result);
    return snapshot();
  }

  const ops = {
    load: (a) => edit(game.load(a.text, a.name)),
    snapshot: () => snapshot(),
    moveAgent: (a) => edit(game.moveAgent(a.index, a.x, a.y)),
    moveAdversary: (a) => edit(game.moveAdversary(a.index, a.x, a.y)),
    addAgent: (a) => edit(game.addAgent(a.x, a.y)),
    addAdversary: (a) => edit(game.addAdversary(a.x, a.y)),
    removeAgent: (a) => edit(game.removeAgent(a.index)),
    removeAdversary: (a) => edit(game.removeAdversary(a.index)),
    setGains: (a) => edit(game.setGains(a.k_p, a.k_s)),
    setSigma: (a) => edit(game.setSigma(a.sigma)),
    // One time slice of the dynamics (within budget_ms of compute when
    // given), then the game at the new state.
    step: (a) => {
      const started = performance.now();
      const step = unwrap(game.step(a.dt, a.budget_ms || 0));
      const stepped = performance.now();
      const result = snapshot();
      result.step = step;
      result.compute_ms = performance.now() - started;
      result.step_ms = stepped - started;
      return result;
    },
    analyze: (a) => {
      const started = performance.now();
      const result = unwrap(game.analyze(a.gamma_lo, a.gamma_hi, a.points));
      result.compute_ms = performance.now() - started;
      return result;
    },
    exportToml: (a) => unwrap(game.exportToml(a.comment || "")).toml,
    timeField: (a) => unwrap(game.timeField(a.calls)),
    reduced: (a) => unwrap(engine.reducedMidpoint(a.a, a.b, a.sigma, a.k_p, a.k_s)),
  };

  // Wall clock shared with the page: the worker's and the page's
  // performance.now() start at different origins.
  const clock = () => performance.timeOrigin + performance.now();
  scope.onmessage = async (event) => {
    const { id, op, args } = event.data;
    const received = clock();
    try {
      await ready;
      if (!Object.prototype.hasOwnProperty.call(ops, op)) throw new Error(`unknown operation ${op}`);
      const result = ops[op](args || {});
      scope.postMessage({ id, result, received, posted: clock() });
    } catch (error) {
      scope.postMessage({ id, error: String(error && error.message ? error.message : error) });
    }
  };
}
