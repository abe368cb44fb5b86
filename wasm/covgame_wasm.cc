// JavaScript bindings (embind) of the playground module, docs/playground/covgame.js:
// a scenario held in memory, evaluated, integrated by time slices and
// analysed by the library. This file only maps JavaScript values to the
// library's types and back; every number comes from the library.
//
// Errors: no C++ exception reaches JavaScript. A method that fails returns
// {error: "one-line message"}; the page (docs/playground/worker.js) turns
// that into a JavaScript Error.
#include <emscripten/bind.h>
#include <emscripten/val.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "covgame/analysis/equilibrium.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/analysis/stability.h"
#include "covgame/common/threads.h"
#include "covgame/dynamics/autonomous_system.h"
#include "covgame/dynamics/ode_integrator.h"
#include "covgame/game/game.h"
#include "covgame/game/reduced_game.h"
#include "covgame/integrals/anisotropic_gaussian.h"
#include "covgame/io/scenario.h"
#include "covgame/io/scenario_writer.h"

namespace covgame::wasm {
namespace {

using emscripten::val;

val Array() { return val::array(); }

val Point(const Vec2& q) {
  val out = Array();
  out.call<void>("push", q.x(), q.y());
  return out;
}

val PointArray(const Points& points) {
  val out = Array();
  for (const Vec2& q : points) out.call<void>("push", Point(q));
  return out;
}

val NumberArray(const std::vector<double>& values) {
  val out = Array();
  for (double v : values) out.call<void>("push", v);
  return out;
}

val NumberArray(const Eigen::VectorXd& values) {
  val out = Array();
  for (Eigen::Index k = 0; k < values.size(); ++k) out.call<void>("push", values[k]);
  return out;
}

// [[re, im], ...]
val ComplexArray(const Eigen::VectorXcd& values) {
  val out = Array();
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    out.call<void>("push", Point(Vec2(values[k].real(), values[k].imag())));
  }
  return out;
}

val Matrix2(const Eigen::Matrix2d& m) {
  val out = Array();
  out.call<void>("push", Point(Vec2(m(0, 0), m(0, 1))));
  out.call<void>("push", Point(Vec2(m(1, 0), m(1, 1))));
  return out;
}

// Sigma_j of adversary j: GameParameters::covariance, or sigma_j^2 I.
Eigen::Matrix2d Covariance(const GameParameters& params, int j) {
  if (!params.covariance.empty()) return params.covariance[static_cast<size_t>(j)];
  const double sigma = params.sigma[static_cast<size_t>(j)];
  return sigma * sigma * Eigen::Matrix2d::Identity();
}

val Error(const std::string& message) {
  val out = val::object();
  out.set("error", message);
  return out;
}

// Runs `body`, returning its value, or {error} for any exception.
template <class Body>
val Guard(Body&& body) {
  try {
    return body();
  } catch (const std::exception& error) {
    return Error(error.what());
  } catch (...) {
    return Error("unknown error");
  }
}

// [x, y] from JavaScript: two finite numbers, else std::invalid_argument
// naming `what`.
Vec2 ReadPoint(const val& value, const std::string& what) {
  const bool is_array = value.isArray();
  if (!is_array || value["length"].as<int>() != 2) {
    throw std::invalid_argument(what + ": expected a point [x, y]");
  }
  const val x = value[0];
  const val y = value[1];
  if (!x.isNumber() || !y.isNumber()) {
    throw std::invalid_argument(what + ": expected a point [x, y] of two numbers");
  }
  return Vec2(x.as<double>(), y.as<double>());
}

Points ReadPoints(const val& value, const std::string& what) {
  if (!value.isArray()) throw std::invalid_argument(what + ": expected a list of points");
  Points points;
  const int n = value["length"].as<int>();
  for (int k = 0; k < n; ++k) {
    points.push_back(ReadPoint(value[k], what + "[" + std::to_string(k) + "]"));
  }
  return points;
}

val EvaluationObject(const GameState& state, const GameEvaluation& evaluation) {
  val out = val::object();
  out.set("H", evaluation.H);
  // +inf stays +inf (JavaScript has Infinity; the CLI's JSON writes null).
  out.set("lyapunov_ratio", evaluation.lyapunov_ratio);
  out.set("dHdt_agents", evaluation.dHdt_agents);
  out.set("dHdt_adversaries", evaluation.dHdt_adversaries);
  out.set("underflow_cells", evaluation.underflow_cells);
  val agents = Array();
  for (int i = 0; i < state.M(); ++i) {
    val agent = val::object();
    agent.set("position", Point(state.p[i]));
    agent.set("mass", evaluation.mass_p[i]);
    agent.set("centroid", Point(evaluation.centroid_p[i]));
    agent.set("velocity", Point(evaluation.velocity_p[i]));
    agent.set("cell", PointArray(evaluation.cells[i].vertices));
    agents.call<void>("push", agent);
  }
  out.set("agents", agents);
  val adversaries = Array();
  for (int j = 0; j < state.N(); ++j) {
    val adversary = val::object();
    adversary.set("position", Point(state.s[j]));
    adversary.set("weighted_mass", evaluation.weighted_mass_s[j]);
    adversary.set("centroid", Point(evaluation.centroid_s[j]));
    adversary.set("velocity", Point(evaluation.velocity_s[j]));
    adversaries.call<void>("push", adversary);
  }
  out.set("adversaries", adversaries);
  return out;
}

val BifurcationObject(const Bifurcation& b) {
  val out = val::object();
  out.set("type", b.type);
  out.set("gamma", b.gamma);
  out.set("omega", b.omega);
  out.set("real_part", b.real_part);
  out.set("unstable_below", b.unstable_below);
  out.set("unstable_above", b.unstable_above);
  out.set("direction", b.direction);
  return out;
}

// One scenario in memory: its parameters, the current state x(t) and the
// integrator (OdeSliceIntegrator), carried from one time slice to the next
// until an edit.
class Playground {
 public:
  Playground() { SetThreadCount(1); }  // a Web Worker has one thread

  // Replaces the scenario by the TOML text (read as a scenario file named
  // `source`); the clock restarts at t = 0.
  val Load(const std::string& text, const std::string& source) {
    return Guard([&] {
      scenario_ = ParseScenario(text, source);
      source_ = source;
      t_ = 0.0;
      integrator_.reset();
      step_chunk_ms_ = 0.0;
      return Ok();
    });
  }

  bool loaded() const { return scenario_.has_value(); }

  // {t, source, domain, p, s, k_p, k_s, sigma, anisotropic, covariance,
  // simulation: {...}}. covariance: each adversary's Sigma_j as
  // [[a, b], [b, c]], sigma_j^2 I for an isotropic scenario (anisotropic
  // false); sigma: sigma_j, or with full covariances their display scale
  // (det Sigma_j)^{1/4} (GameParameters::covariance).
  val State() const {
    return Guard([&] {
      RequireLoaded();
      val out = val::object();
      out.set("t", t_);
      out.set("source", source_);
      out.set("domain", PointArray(scenario_->params.domain.vertices()));
      out.set("p", PointArray(scenario_->initial.p));
      out.set("s", PointArray(scenario_->initial.s));
      out.set("k_p", scenario_->params.k_p);
      out.set("k_s", scenario_->params.k_s);
      out.set("sigma", NumberArray(scenario_->params.sigma));
      out.set("anisotropic", !scenario_->params.covariance.empty());
      val covariance = Array();
      for (int j = 0; j < scenario_->initial.N(); ++j) {
        covariance.call<void>("push", Matrix2(Covariance(scenario_->params, j)));
      }
      out.set("covariance", covariance);
      val simulation = val::object();
      simulation.set("t_end", scenario_->simulation.t_end);
      simulation.set("output_dt", scenario_->simulation.output_dt);
      simulation.set("rtol", scenario_->simulation.rtol);
      simulation.set("atol", scenario_->simulation.atol);
      simulation.set("converge_tol", scenario_->simulation.convergence_tol);
      out.set("simulation", simulation);
      return out;
    });
  }

  // EvaluateGame at the current state: the fields of `covgame eval` plus
  // each agent's clipped Voronoi cell.
  val Evaluate() const {
    return Guard([&] {
      RequireLoaded();
      return EvaluationObject(scenario_->initial,
                              EvaluateGame(scenario_->params, scenario_->initial));
    });
  }

  // Edits of the game. Each builds the new parameters and state and accepts
  // them only if they pass the scenario reader's checks (the same as a
  // file's: inside the domain, distinct agents, sigma and gain ranges), so
  // the state can always be exported. On error nothing changes.
  val MoveAgent(int i, double x, double y) {
    return Guard([&] {
      GameState state = scenario_->initial;
      CheckIndex(i, state.M(), "agent");
      state.p[i] = Vec2(x, y);
      return Commit(scenario_->params, std::move(state));
    });
  }
  val MoveAdversary(int j, double x, double y) {
    return Guard([&] {
      GameState state = scenario_->initial;
      CheckIndex(j, state.N(), "adversary");
      state.s[j] = Vec2(x, y);
      return Commit(scenario_->params, std::move(state));
    });
  }
  val AddAgent(double x, double y) {
    return Guard([&] {
      RequireLoaded();
      GameState state = scenario_->initial;
      state.p.push_back(Vec2(x, y));
      return Commit(scenario_->params, std::move(state));
    });
  }
  val RemoveAgent(int i) {
    return Guard([&] {
      GameState state = scenario_->initial;
      CheckIndex(i, state.M(), "agent");
      if (state.M() == 1) throw std::invalid_argument("the game needs at least one agent");
      state.p.erase(state.p.begin() + i);
      return Commit(scenario_->params, std::move(state));
    });
  }
  // The new adversary gets the last adversary's sigma (and covariance).
  val AddAdversary(double x, double y) {
    return Guard([&] {
      RequireLoaded();
      GameState state = scenario_->initial;
      GameParameters params = scenario_->params;
      state.s.push_back(Vec2(x, y));
      params.sigma.push_back(params.sigma.back());
      if (!params.covariance.empty()) params.covariance.push_back(params.covariance.back());
      return Commit(std::move(params), std::move(state));
    });
  }
  val RemoveAdversary(int j) {
    return Guard([&] {
      GameState state = scenario_->initial;
      GameParameters params = scenario_->params;
      CheckIndex(j, state.N(), "adversary");
      if (state.N() == 1) throw std::invalid_argument("the game needs at least one adversary");
      state.s.erase(state.s.begin() + j);
      params.sigma.erase(params.sigma.begin() + j);
      if (!params.covariance.empty()) params.covariance.erase(params.covariance.begin() + j);
      return Commit(std::move(params), std::move(state));
    });
  }
  // Replaces both teams at once: p and s are lists of [x, y]; sigma keeps
  // its per-adversary values when N is unchanged, else every adversary gets
  // the first adversary's sigma (and covariance).
  val SetPositions(const val& p, const val& s) {
    return Guard([&] {
      RequireLoaded();
      GameState state;
      state.p = ReadPoints(p, "agents");
      state.s = ReadPoints(s, "adversaries");
      GameParameters params = scenario_->params;
      if (state.N() != scenario_->initial.N()) {
        params.sigma.assign(state.s.size(), params.sigma.front());
        if (!params.covariance.empty()) {
          params.covariance.assign(state.s.size(), params.covariance.front());
        }
      }
      return Commit(std::move(params), std::move(state));
    });
  }
  val SetGains(double k_p, double k_s) {
    return Guard([&] {
      RequireLoaded();
      GameParameters params = scenario_->params;
      params.k_p = k_p;
      params.k_s = k_s;
      return Commit(std::move(params), scenario_->initial);
    });
  }
  // One sigma for every adversary. With full covariances, each Sigma_j is
  // scaled to sqrt(det Sigma_j) = sigma^2, keeping its shape and
  // orientation: the display scale (det Sigma_j)^{1/4} becomes sigma, the
  // 1-sigma ellipse has the area of the disc of radius sigma, and an
  // isotropic Sigma_j becomes sigma^2 I.
  val SetSigma(double sigma) {
    return Guard([&] {
      RequireLoaded();
      if (!(sigma > 0.0) || !std::isfinite(sigma)) {
        throw std::invalid_argument("setSigma: sigma must be a positive number");
      }
      GameParameters params = scenario_->params;
      params.sigma.assign(scenario_->initial.N(), sigma);
      for (Eigen::Matrix2d& matrix : params.covariance) {
        matrix *= sigma * sigma / GaussianCovariance::FromMatrix(matrix).det_chol;
      }
      return Commit(std::move(params), scenario_->initial);
    });
  }

  // Integrates the dynamics (eqs. up, us) from the current (t, x) to t + dt
  // with the library's Dormand-Prince integrator by slices
  // (OdeSliceIntegrator) under the scenario's rtol, atol and converge_tol.
  // The integrator persists between slices (step size, FSAL derivative,
  // stability cap), so consecutive slices take the steps of one
  // uninterrupted run; an edit (Commit, Load) starts a new one.
  //
  // budget_ms > 0 bounds the slice's wall time: the slice advances in
  // chunks of the last step's size (cut at the sample times) and ends after
  // the chunk past which one more, at the cost of the last chunk that took a
  // step, would exceed budget_ms; it always takes at least one chunk. When
  // a step costs more than budget_ms, the chunks are half the last step, so
  // that about every other chunk takes a step and the others are dense
  // output of the step taken (no field evaluation): two states shown per
  // step. A chunk's end is a slice end of the same run (dense output), so
  // the steps are those of one run whatever the budget. budget_ms = 0: no
  // bound, the slice reaches t + dt.
  //
  // Returns {status, reason, t, steps, field_evaluations, samples}; status
  // "converged" (||f||_inf < converge_tol; the state stays), "t_end" (the
  // slice reached t + dt), "budget" (the budget ended it at t < t + dt) or
  // "failed" (the state is the last valid one, e.g. before an agent left the
  // domain). samples: the states at t + k min(dt, output_dt), k = 1, 2, ...,
  // before the slice's end, each {t, H, lyapunov_ratio, p, s} (EvaluateGame
  // there), so that H(t) and the trails do not depend on the slice length.
  val Step(double dt, double budget_ms) {
    return Guard([&] {
      RequireLoaded();
      if (!(dt > 0.0) || !std::isfinite(dt)) {
        throw std::invalid_argument("step: the time slice must be a positive number");
      }
      if (!(budget_ms >= 0.0) || std::isnan(budget_ms)) {
        throw std::invalid_argument(
            "step: the time budget must be 0 (none) or a positive number of ms");
      }
      const auto started = std::chrono::steady_clock::now();
      const auto elapsed_ms = [&] {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started)
            .count();
      };
      const int M = scenario_->initial.M();
      const int N = scenario_->initial.N();
      if (!integrator_) {
        const auto system =
            std::make_shared<const AutonomousSystem>(MakeGameSystem(scenario_->params, M, N));
        const OdeField field = [system](double, const OdeVector& x, OdeVector& dxdt) {
          const Eigen::VectorXd f =
              system->field(Eigen::Map<const Eigen::VectorXd>(x.data(), x.size()));
          std::copy(f.data(), f.data() + f.size(), dxdt.begin());
        };
        OdeOptions options;
        options.rtol = scenario_->simulation.rtol;
        options.atol = scenario_->simulation.atol;
        options.convergence_tol = scenario_->simulation.convergence_tol;
        const Eigen::VectorXd x0 = scenario_->initial.Flatten();
        integrator_ = std::make_unique<OdeSliceIntegrator>(
            field, t_, OdeVector(x0.data(), x0.data() + x0.size()), options);
      }
      const double t_start = t_;
      const double t_target = t_start + dt;
      const double output_dt = std::min(dt, scenario_->simulation.output_dt);
      // The sample times t_start + k output_dt below the slice's end.
      std::vector<std::pair<double, OdeVector>> dense;
      OdeSummary summary;
      if (budget_ms == 0.0) {
        const OdeSampleObserver on_sample = [&](double t, const OdeVector& x) {
          dense.emplace_back(t, x);
        };
        summary = integrator_->Advance(t_target, output_dt, on_sample);
      } else {
        summary.status = OdeStatus::kTEnd;
        summary.t_final = t_start;
        long k = 1;  // the next sample time is t_start + k output_dt
        while (true) {
          const double t_now = integrator_->t();
          const double t_sample = t_start + static_cast<double>(k) * output_dt;
          const double h = integrator_->step_size();
          double t_next = std::min(t_target, t_sample);
          // Before the first step, chunks of output_dt.
          const double t_chunk = t_now + (step_chunk_ms_ > budget_ms ? 0.5 : 1.0) * h;
          if (h > 0.0 && t_chunk < t_next && t_chunk > t_now) t_next = t_chunk;
          const double chunk_started = elapsed_ms();
          const OdeSummary chunk =
              integrator_->Advance(t_next, t_next - t_now, OdeSampleObserver());
          summary.status = chunk.status;
          summary.reason = chunk.reason;
          summary.t_final = chunk.t_final;
          summary.x_final = chunk.x_final;
          summary.field_evaluations += chunk.field_evaluations;
          summary.steps_accepted += chunk.steps_accepted;
          if (chunk.status != OdeStatus::kTEnd || t_next >= t_target) break;
          if (t_next == t_sample) {
            dense.emplace_back(t_next, chunk.x_final);
            ++k;
          }
          const double now = elapsed_ms();
          if (chunk.steps_accepted > 0) step_chunk_ms_ = now - chunk_started;
          if (now + step_chunk_ms_ > budget_ms) {
            summary.status = OdeStatus::kInterrupted;
            break;
          }
        }
      }
      // The slice's end is evaluated by the caller's next evaluate(), so the
      // samples stop before it. A dense-output state where the game is not
      // defined (between two valid steps, an agent just outside the domain)
      // ends the samples.
      val samples = Array();
      for (const auto& [t, x] : dense) {
        if (t >= summary.t_final) break;
        const GameState state =
            GameState::Unflatten(Eigen::Map<const Eigen::VectorXd>(x.data(), x.size()), M, N);
        GameEvaluation evaluation;
        try {
          evaluation = EvaluateGame(scenario_->params, state);
        } catch (const std::invalid_argument&) {
          break;
        }
        val sample = val::object();
        sample.set("t", t);
        sample.set("H", evaluation.H);
        sample.set("lyapunov_ratio", evaluation.lyapunov_ratio);
        sample.set("p", PointArray(state.p));
        sample.set("s", PointArray(state.s));
        samples.call<void>("push", sample);
      }
      t_ = summary.t_final;
      scenario_->initial = GameState::Unflatten(
          Eigen::Map<const Eigen::VectorXd>(summary.x_final.data(), summary.x_final.size()), M, N);
      val out = val::object();
      out.set("status",
              summary.status == OdeStatus::kInterrupted ? std::string("budget")
                                                        : std::string(ToString(summary.status)));
      out.set("reason", summary.reason);
      out.set("t", t_);
      out.set("steps", static_cast<double>(summary.steps_accepted));
      out.set("field_evaluations", static_cast<double>(summary.field_evaluations));
      out.set("samples", samples);
      return out;
    });
  }

  // The `covgame analyze` pipeline (AnalyzeGame) from the current state:
  // simulation towards the equilibrium, Newton, the Nash test, the
  // eigenvalues at the current gains and the gamma scan over
  // [gamma_lo, gamma_hi] (`points` log-spaced). The state is not changed.
  val Analyze(double gamma_lo, double gamma_hi, int points) {
    return Guard([&] {
      RequireLoaded();
      AnalysisOptions options;
      options.gamma_lo = gamma_lo;
      options.gamma_hi = gamma_hi;
      options.gamma_points = points;
      const AnalysisResult result = AnalyzeGame(
          scenario_->params, scenario_->initial, scenario_->simulation, std::nullopt, options);
      val out = val::object();
      out.set("start", result.start_description);
      val newton = val::object();
      newton.set("status", std::string(ToString(result.newton.status)));
      newton.set("reason", result.newton.reason);
      newton.set("iterations", result.newton.iterations);
      newton.set("residual", result.newton.residual);
      out.set("newton", newton);
      out.set("gamma", result.gamma);
      out.set("converged", result.newton.status == NewtonStatus::kConverged);
      if (result.newton.status != NewtonStatus::kConverged) return out;
      val equilibrium = val::object();
      equilibrium.set("p", PointArray(result.newton.state.p));
      equilibrium.set("s", PointArray(result.newton.state.s));
      equilibrium.set("H", result.evaluation->H);
      out.set("equilibrium", equilibrium);
      val nash = val::object();
      nash.set("class", std::string(ToString(result.nash->nash)));
      nash.set("pp_eigenvalues", NumberArray(result.nash->pp_eigenvalues));
      nash.set("ss_eigenvalues", NumberArray(result.nash->ss_eigenvalues));
      out.set("nash", nash);
      out.set("eigenvalues", ComplexArray(result.eigenvalues));
      out.set("stable", result.stable);
      val crossings = Array();
      for (const Bifurcation& b : result.scan.bifurcations) {
        crossings.call<void>("push", BifurcationObject(b));
      }
      out.set("crossings", crossings);  // increasing gamma
      return out;
    });
  }

  // The current state and parameters as a scenario file (ScenarioToToml).
  val ExportToml(const std::string& comment) const {
    return Guard([&] {
      RequireLoaded();
      val out = val::object();
      out.set("toml", ScenarioToToml(*scenario_, comment));
      return out;
    });
  }

  // Wall time of one GameField call at the current state, averaged over
  // `calls` calls (the speed comparison with the native build).
  val TimeField(int calls) const {
    return Guard([&] {
      RequireLoaded();
      if (calls < 1) throw std::invalid_argument("timeField: calls must be >= 1");
      double checksum = 0.0;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < calls; ++k) {
        checksum += GameField(scenario_->params, scenario_->initial)[0];
      }
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      val out = val::object();
      out.set("seconds_per_call", seconds / calls);
      out.set("checksum", checksum);
      return out;
    });
  }

 private:
  static val Ok() {
    val out = val::object();
    out.set("ok", true);
    return out;
  }

  void RequireLoaded() const {
    if (!loaded()) throw std::invalid_argument("no scenario loaded; call load(text, name) first");
  }

  void CheckIndex(int k, int size, const char* what) const {
    RequireLoaded();
    if (k < 0 || k >= size) {
      throw std::invalid_argument(std::string("no ") + what + " number " + std::to_string(k) +
                                  " (there are " + std::to_string(size) + ")");
    }
  }

  // Accepts (params, state) when the scenario reader accepts them, so the
  // edited game is exactly one that a scenario file can hold.
  val Commit(GameParameters params, GameState state) {
    const std::string text = ScenarioToToml(params, state, scenario_->simulation);
    Scenario checked = ParseScenario(text, source_);
    scenario_->params = std::move(checked.params);
    scenario_->initial = std::move(checked.initial);
    integrator_.reset();  // a new field or state: the next slice starts afresh
    return Ok();
  }

  std::optional<Scenario> scenario_;  // empty until the first Load
  std::string source_;
  double t_ = 0.0;
  std::unique_ptr<OdeSliceIntegrator> integrator_;  // empty until a slice, and after an edit
  double step_chunk_ms_ = 0.0;  // wall time of the last budgeted chunk that took a step
};

// The reduced 1-D game's closed forms at the midpoint (AnalyzeReducedGame).
val ReducedMidpoint(double a, double b, double sigma, double k_p, double k_s) {
  return Guard([&] {
    const ReducedGameMidpoint r = AnalyzeReducedGame(a, b, sigma, k_p, k_s);
    val out = val::object();
    out.set("epsilon", r.epsilon);
    out.set("mu0", r.mu0);
    out.set("mu2", r.mu2);
    out.set("mu4", r.mu4);
    out.set("epsilon_c", r.epsilon_c);
    out.set("gamma", r.gamma);
    out.set("gamma_hopf", r.gamma_hopf);
    out.set("hessian", Matrix2(r.hessian));
    out.set("det_hessian", r.det_hessian);
    out.set("jacobian", Matrix2(r.jacobian));
    out.set("trace", r.trace);
    out.set("det_factor", r.det_factor);
    out.set("det", r.det);
    out.set("local_nash", r.local_nash);
    out.set("hopf_angular_frequency",
            r.hopf_angular_frequency ? val(*r.hopf_angular_frequency) : val::null());
    return out;
  });
}

// The reduced game at an arbitrary (p, s) (EvaluateReducedGame).
val ReducedEvaluate(double a, double b, double sigma, double k_p, double k_s, double p, double s) {
  return Guard([&] {
    const ReducedGameEvaluation r = EvaluateReducedGame(a, b, sigma, k_p, k_s, p, s);
    val out = val::object();
    out.set("H", r.H);
    out.set("mass", r.mass);
    out.set("centroid_p", r.centroid_p);
    out.set("mass_hat", r.mass_hat);
    out.set("centroid_s", r.centroid_s);
    out.set("gradient", Point(r.gradient));
    out.set("field", Point(r.field));
    out.set("jacobian", Matrix2(r.jacobian));
    out.set("hessian", Matrix2(r.hessian));
    return out;
  });
}

val EpsilonCriticalValue() {
  return Guard([] { return val(EpsilonCritical()); });
}

}  // namespace
}  // namespace covgame::wasm

EMSCRIPTEN_BINDINGS(covgame) {
  using covgame::wasm::Playground;
  emscripten::class_<Playground>("Playground")
      .constructor<>()
      .function("load", &Playground::Load)
      .function("loaded", &Playground::loaded)
      .function("state", &Playground::State)
      .function("evaluate", &Playground::Evaluate)
      .function("moveAgent", &Playground::MoveAgent)
      .function("moveAdversary", &Playground::MoveAdversary)
      .function("addAgent", &Playground::AddAgent)
      .function("removeAgent", &Playground::RemoveAgent)
      .function("addAdversary", &Playground::AddAdversary)
      .function("removeAdversary", &Playground::RemoveAdversary)
      .function("setPositions", &Playground::SetPositions)
      .function("setGains", &Playground::SetGains)
      .function("setSigma", &Playground::SetSigma)
      .function("step", &Playground::Step)
      .function("analyze", &Playground::Analyze)
      .function("exportToml", &Playground::ExportToml)
      .function("timeField", &Playground::TimeField);
  emscripten::function("reducedMidpoint", &covgame::wasm::ReducedMidpoint);
  emscripten::function("reducedEvaluate", &covgame::wasm::ReducedEvaluate);
  emscripten::function("epsilonCritical", &covgame::wasm::EpsilonCriticalValue);
}
