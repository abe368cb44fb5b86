// covgame._covgame: the Python door to the library. Every function maps
// numpy arrays and Python values to the library's types, calls one library
// entry point and converts the result; no numerics live here.
//
// Errors: covgame::ScenarioError, SweepResultsError and std::invalid_argument
// / domain_error become ValueError, OutputError OSError, other
// std::runtime_error RuntimeError, each with the library's one-line message. Long calls release the
// GIL; simulate(), analyze(), sweep() and the delay scans (their equilibrium phase too) poll for
// signals every kSignalPollSeconds and raise KeyboardInterrupt.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "covgame/analysis/delay_chart.h"
#include "covgame/analysis/delay_stability.h"
#include "covgame/analysis/pipeline.h"
#include "covgame/common/threads.h"
#include "covgame/dynamics/sampled_history.h"
#include "covgame/experiments/sweep.h"
#include "covgame/game/derivatives.h"
#include "covgame/game/game.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/analysis_directory.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/bifurcation_directory.h"
#include "covgame/io/history_file.h"
#include "covgame/io/run_directory.h"
#include "covgame/io/scenario.h"

namespace py = pybind11;

namespace covgame::python {
namespace {

// Ctrl-C reaches a long simulate() within this time (plus one step).
constexpr double kSignalPollSeconds = 0.05;

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// (n, 2) array from points.
Array ToArray(const Points& points) {
  Array out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto view = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < points.size(); ++k) {
    view(k, 0) = points[k].x();
    view(k, 1) = points[k].y();
  }
  return out;
}

Array ToArray(const std::vector<double>& values) {
  Array out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

// Points from an (n, 2) array; ValueError naming `what` otherwise.
Points ToPoints(const Array& array, const char* what) {
  if (array.ndim() != 2 || array.shape(1) != 2) {
    throw std::invalid_argument(std::string(what) + ": need an array of shape (n, 2), got " +
                                std::to_string(array.ndim()) + " dimensions");
  }
  Points points(static_cast<std::size_t>(array.shape(0)));
  auto view = array.unchecked<2>();
  for (py::ssize_t k = 0; k < array.shape(0); ++k) points[k] = Vec2(view(k, 0), view(k, 1));
  return points;
}

// The state: the scenario's initial one, with P and/or S replaced.
GameState StateOf(const Scenario& scenario,
                  const std::optional<Array>& P,
                  const std::optional<Array>& S) {
  GameState state = scenario.initial;
  if (P) state.p = ToPoints(*P, "P");
  if (S) state.s = ToPoints(*S, "S");
  if (state.N() != scenario.initial.N()) {
    throw std::invalid_argument("S: the scenario has " + std::to_string(scenario.initial.N()) +
                                " adversaries (one sigma each), got " + std::to_string(state.N()));
  }
  return state;
}

GameState FlatState(const Scenario& scenario, const Eigen::VectorXd& x) {
  const int M = scenario.initial.M(), N = scenario.initial.N();
  if (x.size() != 2 * (M + N)) {
    throw std::invalid_argument("x: need 2 (M + N) = " + std::to_string(2 * (M + N)) +
                                " entries [p_1; ...; p_M; s_1; ...; s_N], got " +
                                std::to_string(x.size()));
  }
  return GameState::Unflatten(x, M, N);
}

// The result of evaluate(): the library's GameEvaluation, converted to numpy
// only for the fields that are read (building every array up front cost as
// much as the 3-vs-3 evaluation itself). Indexing by name, keys() and
// to_dict() give the dict view.
struct Evaluation {
  GameState state;
  GameEvaluation e;
  const Scenario* scenario = nullptr;  // kept alive by the binding (keep_alive)
};

using EvaluationField = std::function<py::object(const Evaluation&)>;

const std::vector<std::pair<const char*, EvaluationField>>& EvaluationFields() {
  static const std::vector<std::pair<const char*, EvaluationField>> fields = {
      {"H", [](const Evaluation& v) { return py::cast(v.e.H); }},
      {"masses", [](const Evaluation& v) { return py::object(ToArray(v.e.mass_p)); }},
      {"centroids", [](const Evaluation& v) { return py::object(ToArray(v.e.centroid_p)); }},
      {"weighted_masses",
       [](const Evaluation& v) { return py::object(ToArray(v.e.weighted_mass_s)); }},
      {"adversary_centroids",
       [](const Evaluation& v) { return py::object(ToArray(v.e.centroid_s)); }},
      {"velocity_p", [](const Evaluation& v) { return py::object(ToArray(v.e.velocity_p)); }},
      {"velocity_s", [](const Evaluation& v) { return py::object(ToArray(v.e.velocity_s)); }},
      {"grad_H_p", [](const Evaluation& v) { return py::object(ToArray(v.e.grad_H_p)); }},
      {"grad_H_s", [](const Evaluation& v) { return py::object(ToArray(v.e.grad_H_s)); }},
      {"dHdt_agents", [](const Evaluation& v) { return py::cast(v.e.dHdt_agents); }},
      {"dHdt_adversaries", [](const Evaluation& v) { return py::cast(v.e.dHdt_adversaries); }},
      {"lyapunov_ratio", [](const Evaluation& v) { return py::cast(v.e.lyapunov_ratio); }},
      {"underflow_cells", [](const Evaluation& v) { return py::cast(v.e.underflow_cells); }},
      {"cells",
       [](const Evaluation& v) {
         py::list cells;
         for (const VoronoiCell& cell : v.e.cells) cells.append(ToArray(cell.vertices));
         return py::object(cells);
       }},
      {"json",
       [](const Evaluation& v) { return py::cast(EvalJson(v.scenario->params, v.state, v.e)); }},
  };
  return fields;
}

// The docstring of each Evaluation field (paper equation labels).
const char* EvaluationFieldDoc(const std::string& name) {
  static const std::vector<std::pair<const char*, const char*>> docs = {
      {"H", "H = sum_i int_{V_i} |q - p_i|^2 phibar (eq. H)."},
      {"masses", "(M,) m_i = int_{V_i} phibar over the cells V_i (eq. Voronoi)."},
      {"centroids", "(M, 2) c^p_i = int_{V_i} q phibar / m_i (eq. up's target)."},
      {"weighted_masses", "(N,) sum_i m_hat_ij, m_hat_ij = int_{V_i} |q - p_i|^2 phi_j (eq. csj)."},
      {"adversary_centroids", "(N, 2) c^s_j (eq. csj)."},
      {"velocity_p", "(M, 2) u^p_i = k_p (c^p_i - p_i) (eq. up; saturated with a speed limit)."},
      {"velocity_s", "(N, 2) u^s_j = k_s (c^s_j - s_j) (eq. us; saturated with a speed limit)."},
      {"grad_H_p", "(M, 2) dH/dp_i = -2 m_i (c^p_i - p_i) (eq. gradH)."},
      {"grad_H_s", "(N, 2) dH/ds_j = Sigma_j^-1 sum_i m_hat_ij (c^s_j - s_j) (eq. gradHs3)."},
      {"dHdt_agents", "The agents' part of dH/dt along the field (eq. Hdots1)."},
      {"dHdt_adversaries", "The adversaries' part of dH/dt along the field (eq. Hdots1)."},
      {"lyapunov_ratio",
       "The gamma at which dH/dt = 0: B / (2 A) (eq. gammac without its missing factor 2; "
       "docs/derivations.md section 2); inf when A = 0 < B."},
      {"underflow_cells", "Cells whose mass m_i underflowed to 0 (their velocity is 0)."},
      {"cells", "The clipped Voronoi cells V_i (eq. Voronoi), a list of (k, 2) vertex arrays."},
      {"json",
       "`covgame eval`'s JSON text (with each adversary's covariance when Sigma_j is full)."},
  };
  for (const auto& [key, doc] : docs) {
    if (name == key) return doc;
  }
  return "";
}

py::object EvaluationItem(const Evaluation& v, const std::string& key) {
  for (const auto& [name, field] : EvaluationFields()) {
    if (key == name) return field(v);
  }
  throw py::key_error(key);
}

Evaluation PyEvaluate(const Scenario& scenario,
                      const std::optional<Array>& P,
                      const std::optional<Array>& S) {
  Evaluation result{StateOf(scenario, P, S), {}, &scenario};
  py::gil_scoped_release release;
  result.e = EvaluateGame(scenario.params, result.state);
  return result;
}

// simulate(history=...): the initial history from samples (t, and the
// flat states as rows) or from a run's output (a directory or CSV file), for
// a run that starts at `at` (default the last sample); the run's start
// positions become the history's value there.
void UseHistory(const Scenario& scenario,
                const std::optional<Array>& history_t,
                const std::optional<Eigen::MatrixXd>& history_x,
                const std::optional<std::string>& history_path,
                std::optional<double> at,
                Scenario& run_scenario) {
  const double reach = std::max(scenario.simulation.tau_p, scenario.simulation.tau_s);
  const int M = scenario.initial.M(), N = scenario.initial.N();
  SimulationOptions& options = run_scenario.simulation;
  if (history_path) {
    HistoryFile file;
    try {
      file = LoadHistoryFile(*history_path, at, reach);
    } catch (const RunDirError& error) {
      throw py::value_error(std::string("history: ") + error.what());
    }
    if (file.start.M() != M || file.start.N() != N) {
      throw py::value_error("history: " + file.file.string() + " has " +
                            std::to_string(file.start.M()) + " agents and " +
                            std::to_string(file.start.N()) + " adversaries; the scenario has " +
                            std::to_string(M) + " and " + std::to_string(N));
    }
    run_scenario.initial = file.start;
    options.history = std::move(file.history);
    options.history_file = file.file.string();
    options.history_t0 = file.t0;
    return;
  }
  const Array& t_array = *history_t;
  const Eigen::MatrixXd& rows = *history_x;
  if (t_array.ndim() != 1 || static_cast<Eigen::Index>(t_array.size()) != rows.rows()) {
    throw py::value_error("history: t must be 1-D with one entry per row of the states, got " +
                          std::to_string(t_array.size()) + " times and " +
                          std::to_string(rows.rows()) + " rows");
  }
  if (rows.cols() != 2 * (M + N)) {
    throw py::value_error(
        "history: the states must have 2(M + N) = " + std::to_string(2 * (M + N)) +
        " columns [p_1; ...; p_M; s_1; ...; s_N], got " + std::to_string(rows.cols()));
  }
  std::vector<double> t(t_array.data(), t_array.data() + t_array.size());
  std::vector<Eigen::VectorXd> x;
  for (Eigen::Index k = 0; k < rows.rows(); ++k) x.push_back(rows.row(k).transpose());
  const double t0 = at.value_or(t.empty() ? 0.0 : t.back());
  options.history = SampledDelayHistory(t, x, t0, reach);  // std::invalid_argument: ValueError
  options.history_t0 = t0;
  OdeVector start;
  options.history.value(0.0, start);
  run_scenario.initial = GameState::Unflatten(
      Eigen::Map<const Eigen::VectorXd>(start.data(), static_cast<Eigen::Index>(start.size())),
      M,
      N);
}

py::dict PySimulate(const Scenario& scenario,
                    const std::optional<Array>& P,
                    const std::optional<Array>& S,
                    bool detect_cycles,
                    const std::optional<Array>& history_t,
                    const std::optional<Eigen::MatrixXd>& history_x,
                    const std::optional<std::string>& history_path,
                    std::optional<double> at) {
  Scenario run_scenario = scenario;
  run_scenario.initial = StateOf(scenario, P, S);
  if (history_path || history_t) {
    UseHistory(scenario, history_t, history_x, history_path, at, run_scenario);
    // The game must be defined at the start (as for P, S).
    EvaluateGame(run_scenario.params, run_scenario.initial);
  }
  SimulationOptions options = run_scenario.simulation;
  options.detect_cycles = detect_cycles;
  options.progress = false;
  bool interrupted = false;
  auto last_poll = std::chrono::steady_clock::now();
  const auto cancel = [&]() {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_poll).count() < kSignalPollSeconds) return false;
    last_poll = now;
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) interrupted = true;
    return interrupted;
  };
  SimulationResult result;
  std::optional<GameEvaluation> final_evaluation;
  {
    py::gil_scoped_release release;
    result = covgame::Simulate(run_scenario.params, run_scenario.initial, options, cancel);
    final_evaluation = FinalEvaluation(run_scenario.params, result);
  }
  if (interrupted) throw py::error_already_set();  // the KeyboardInterrupt

  const int M = run_scenario.initial.M(), N = run_scenario.initial.N();
  const auto T = static_cast<py::ssize_t>(result.samples.size());
  Array t(T), H(T), ratio(T);
  Array p_path({T, py::ssize_t{M}, py::ssize_t{2}}), s_path({T, py::ssize_t{N}, py::ssize_t{2}});
  auto pv = p_path.mutable_unchecked<3>();
  auto sv = s_path.mutable_unchecked<3>();
  for (py::ssize_t k = 0; k < T; ++k) {
    const TrajectorySample& sample = result.samples[static_cast<std::size_t>(k)];
    t.mutable_data()[k] = sample.t;
    H.mutable_data()[k] = sample.H;
    ratio.mutable_data()[k] = sample.lyapunov_ratio;
    for (int i = 0; i < M; ++i) {
      pv(k, i, 0) = sample.x[2 * i];
      pv(k, i, 1) = sample.x[2 * i + 1];
    }
    for (int j = 0; j < N; ++j) {
      sv(k, j, 0) = sample.x[2 * (M + j)];
      sv(k, j, 1) = sample.x[2 * (M + j) + 1];
    }
  }
  py::dict d;
  d["t"] = t;
  d["P"] = p_path;
  d["S"] = s_path;
  d["H"] = H;
  d["lyapunov_ratio"] = ratio;
  d["status"] = ToString(result.status);
  d["reason"] = result.reason;
  d["t_final"] = result.t_final;
  d["field_evaluations"] = result.field_evaluations;
  d["steps_accepted"] = result.steps_accepted;
  if (result.cycle) {
    py::dict cycle;
    cycle["period"] = result.cycle->period;
    cycle["multiplicity"] = result.cycle->multiplicity;
    cycle["H_min"] = result.cycle->H_min;
    cycle["H_max"] = result.cycle->H_max;
    cycle["amplitude"] = Eigen::VectorXd(result.cycle->amplitude);
    d["cycle"] = cycle;
  } else {
    d["cycle"] = py::none();
  }
  d["summary_json"] =
      SummaryJson(run_scenario, result, final_evaluation ? &*final_evaluation : nullptr);
  return d;
}

// Polls for Python signals at most every kSignalPollSeconds, from any thread
// (sweep workers too); once a signal handler raised, stays cancelled and
// keeps the exception set for the caller to rethrow.
class SignalPoll {
 public:
  bool operator()() {
    if (cancelled_.load()) return true;
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_).count() < kSignalPollSeconds) return false;
    last_ = now;
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) cancelled_.store(true);
    return cancelled_.load();
  }
  bool cancelled() const { return cancelled_.load(); }

 private:
  std::atomic<bool> cancelled_{false};
  std::mutex mutex_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

py::dict PyAnalyze(const Scenario& scenario,
                   const std::optional<Array>& P,
                   const std::optional<Array>& S,
                   double gamma_lo,
                   double gamma_hi,
                   int gamma_points) {
  std::optional<GameState> start;
  if (P || S) start = StateOf(scenario, P, S);
  AnalysisOptions options;
  options.gamma_lo = gamma_lo;
  options.gamma_hi = gamma_hi;
  options.gamma_points = gamma_points;
  SignalPoll poll;
  options.cancel = [&poll] { return poll(); };
  AnalysisResult result;
  {
    py::gil_scoped_release release;
    result = AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, start, options);
  }
  if (result.cancelled || poll.cancelled()) throw py::error_already_set();  // KeyboardInterrupt
  py::dict d;
  d["start"] = result.start_description;
  d["newton_status"] = ToString(result.newton.status);
  d["newton_reason"] = result.newton.reason;
  d["residual"] = result.newton.residual;
  d["iterations"] = result.newton.iterations;
  d["P"] = ToArray(result.newton.state.p);
  d["S"] = ToArray(result.newton.state.s);
  d["gamma"] = result.gamma;
  d["eigenvalues"] = Eigen::VectorXcd(result.eigenvalues);
  d["stable"] = result.stable;
  if (result.nash) {
    py::dict nash;
    nash["class"] = ToString(result.nash->nash);
    nash["pp_eigenvalues"] = Eigen::VectorXd(result.nash->pp_eigenvalues);
    nash["ss_eigenvalues"] = Eigen::VectorXd(result.nash->ss_eigenvalues);
    d["nash"] = nash;
  } else {
    d["nash"] = py::none();
  }
  const auto G = static_cast<Eigen::Index>(result.scan.loci.size());
  const Eigen::Index n = G > 0 ? result.scan.loci.front().eigenvalues.size() : 0;
  Eigen::VectorXd gammas(G);
  Eigen::MatrixXcd loci(G, n);
  for (Eigen::Index k = 0; k < G; ++k) {
    gammas[k] = result.scan.loci[static_cast<std::size_t>(k)].gamma;
    loci.row(k) = result.scan.loci[static_cast<std::size_t>(k)].eigenvalues.transpose();
  }
  d["loci_gamma"] = gammas;
  d["loci_eigenvalues"] = loci;
  py::list crossings;
  for (const Bifurcation& b : result.scan.bifurcations) {
    py::dict c;
    c["type"] = b.type;
    c["gamma"] = b.gamma;
    c["omega"] = b.omega;
    c["real_part"] = b.real_part;
    c["unstable_below"] = b.unstable_below;
    c["unstable_above"] = b.unstable_above;
    crossings.append(c);
  }
  d["crossings"] = crossings;
  d["json"] = AnalysisJson(scenario.params, result);
  return d;
}

py::dict PyReduced(double a, double b, double sigma, double k_p, double k_s) {
  const ReducedGameMidpoint m = AnalyzeReducedGame(a, b, sigma, k_p, k_s);
  py::dict d;
  d["epsilon"] = m.epsilon;
  d["epsilon_c"] = m.epsilon_c;
  d["mu0"] = m.mu0;
  d["mu2"] = m.mu2;
  d["mu4"] = m.mu4;
  d["gamma"] = m.gamma;
  d["gamma_hopf"] = m.gamma_hopf;
  d["hessian"] = Eigen::Matrix2d(m.hessian);
  d["jacobian"] = Eigen::Matrix2d(m.jacobian);
  d["trace"] = m.trace;
  d["det"] = m.det;
  d["local_nash"] = m.local_nash;
  if (m.hopf_angular_frequency) {
    d["hopf_angular_frequency"] = *m.hopf_angular_frequency;
  } else {
    d["hopf_angular_frequency"] = py::none();
  }
  return d;
}

py::dict PyReducedEvaluate(
    double a, double b, double sigma, double k_p, double k_s, double p, double s) {
  const ReducedGameEvaluation e = EvaluateReducedGame(a, b, sigma, k_p, k_s, p, s);
  py::dict d;
  d["H"] = e.H;
  d["mass"] = e.mass;
  d["centroid_p"] = e.centroid_p;
  d["mass_hat"] = e.mass_hat;
  d["centroid_s"] = e.centroid_s;
  d["field"] = Eigen::Vector2d(e.field);
  d["jacobian"] = Eigen::Matrix2d(e.jacobian);
  d["hessian"] = Eigen::Matrix2d(e.hessian);
  return d;
}

// One continued branch of orbits: arrays along the branch.
py::dict BranchDict(const std::vector<ContinuationPoint>& points,
                    const std::function<double(const Eigen::VectorXd&)>& payoff) {
  const auto K = static_cast<py::ssize_t>(points.size());
  const py::ssize_t n = points.empty() ? 0 : points.front().orbit.x0.size();
  Array gamma(K), period(K), multiplier(K), h_min(K), h_max(K);
  Array amplitude({K, n});
  py::array_t<bool> stable(K), fold(K);
  for (py::ssize_t k = 0; k < K; ++k) {
    const ContinuationPoint& p = points[k];
    gamma.mutable_data()[k] = p.gamma;
    period.mutable_data()[k] = p.orbit.period;
    multiplier.mutable_data()[k] = p.orbit.max_nontrivial_modulus;
    stable.mutable_data()[k] = p.orbit.orbitally_stable;
    fold.mutable_data()[k] = p.fold;
    for (py::ssize_t c = 0; c < n; ++c) amplitude.mutable_data()[k * n + c] = p.orbit.amplitude[c];
    double lo = payoff(p.orbit.x0), hi = lo;
    for (const Eigen::VectorXd& x : p.orbit.orbit) {
      const double H = payoff(x);
      lo = std::min(lo, H);
      hi = std::max(hi, H);
    }
    h_min.mutable_data()[k] = lo;
    h_max.mutable_data()[k] = hi;
  }
  py::dict d;
  d["gamma"] = gamma;
  d["period"] = period;
  d["amplitude"] = amplitude;
  d["max_multiplier"] = multiplier;
  d["stable"] = stable;
  d["fold"] = fold;
  d["H_min"] = h_min;
  d["H_max"] = h_max;
  return d;
}

// The study as Python values, with the four CSV files `covgame bifurcate`
// writes (csv[file name] = text).
py::dict StudyDict(const BifurcationStudy& study) {
  py::dict d;
  d["equilibrium_found"] = study.equilibrium_found;
  if (study.analysis) {
    d["newton_status"] = ToString(study.analysis->newton.status);
    d["newton_reason"] = study.analysis->newton.reason;
  }
  if (!study.equilibrium_found) return d;
  const BifurcationDiagram& diagram = study.diagram;
  d["equilibrium"] = Eigen::VectorXd(diagram.equilibrium);
  const auto G = static_cast<py::ssize_t>(diagram.equilibrium_branch.size());
  const py::ssize_t n = diagram.equilibrium.size();
  Array gamma(G);
  py::array_t<int> unstable(G);
  py::array_t<std::complex<double>> eigenvalues({G, n});
  for (py::ssize_t g = 0; g < G; ++g) {
    const EquilibriumBranchPoint& p = diagram.equilibrium_branch[g];
    gamma.mutable_data()[g] = p.gamma;
    unstable.mutable_data()[g] = p.unstable;
    for (py::ssize_t k = 0; k < n; ++k) eigenvalues.mutable_data()[g * n + k] = p.eigenvalues[k];
  }
  py::dict branch;
  branch["gamma"] = gamma;
  branch["unstable"] = unstable;
  branch["eigenvalues"] = eigenvalues;
  d["equilibrium_branch"] = branch;
  py::list hopf;
  for (const HopfPoint& h : diagram.hopf_points) {
    py::dict point;
    point["gamma"] = h.gamma;
    point["omega"] = h.analysis.omega;
    point["period"] = 2 * M_PI / h.analysis.omega;
    point["l1"] = h.analysis.l1;
    point["criticality"] = CriticalityName(h.analysis);
    hopf.append(point);
  }
  d["hopf_points"] = hopf;
  py::list cycles;
  for (const CycleBranch& b : diagram.cycle_branches) {
    std::vector<ContinuationPoint> points(b.points.begin(), b.points.end());
    py::dict c = BranchDict(points, study.payoff);
    c["hopf_index"] = b.hopf_index;
    c["status"] = ToString(b.status);
    c["stop_reason"] = b.stop_reason;
    cycles.append(c);
  }
  d["cycle_branches"] = cycles;
  std::vector<ContinuationPoint> seed_points;
  if (study.seed_status) {
    py::dict seed;
    seed["simulation_status"] = ToString(*study.seed_status);
    seed["period"] = study.seed_period ? py::cast(*study.seed_period) : py::none();
    if (study.seeded) {
      seed_points = study.seeded->points;
      seed["branch"] = BranchDict(seed_points, study.payoff);
      seed["towards_lower"] = ToString(study.seeded->towards_lower.status);
      seed["towards_higher"] = ToString(study.seeded->towards_higher.status);
    }
    d["seed"] = seed;
  } else {
    d["seed"] = py::none();
  }
  py::dict csv;
  csv[kEquilibriumBranchFileName] = EquilibriumBranchCsv(diagram);
  csv[kHopfPointsFileName] = HopfPointsCsv(diagram);
  csv[kCycleBranchFileName] = CycleBranchCsv(diagram, study.payoff);
  csv[kSeedBranchFileName] = SeedBranchCsv(seed_points, study.payoff);
  d["csv"] = csv;
  return d;
}

BifurcationStudyOptions StudyOptions(double gamma_lo,
                                     double gamma_hi,
                                     int points,
                                     int cycle_steps,
                                     double cycle_span,
                                     double cycle_max_period) {
  BifurcationStudyOptions o;
  o.gamma_lo = gamma_lo;
  o.gamma_hi = gamma_hi;
  o.gamma_points = points;
  o.cycle_steps = cycle_steps;
  o.cycle_span = cycle_span;
  o.cycle_max_period = cycle_max_period;
  return o;
}

py::dict PyBifurcate(const Scenario& scenario,
                     double gamma_lo,
                     double gamma_hi,
                     int points,
                     int cycle_steps,
                     double cycle_span,
                     double cycle_max_period,
                     double seed_gamma,
                     int seed_points,
                     double cycle_rtol) {
  BifurcationStudyOptions o =
      StudyOptions(gamma_lo, gamma_hi, points, cycle_steps, cycle_span, cycle_max_period);
  o.seed_gamma = seed_gamma;
  o.seed_points = seed_points;
  o.cycle_rtol = cycle_rtol;
  BifurcationStudy study;
  {
    py::gil_scoped_release release;
    study = StudyGameBifurcation(scenario.params, scenario.initial, scenario.simulation, o);
  }
  return StudyDict(study);
}

py::dict PyReducedBifurcate(double a,
                            double b,
                            double sigma,
                            double k_s,
                            double gamma_lo,
                            double gamma_hi,
                            int points,
                            int cycle_steps,
                            double cycle_span,
                            double cycle_max_period) {
  const BifurcationStudyOptions o =
      StudyOptions(gamma_lo, gamma_hi, points, cycle_steps, cycle_span, cycle_max_period);
  BifurcationStudy study;
  {
    py::gil_scoped_release release;
    study = StudyReducedGameBifurcation(a, b, sigma, k_s, o);
  }
  py::dict d = StudyDict(study);
  d["epsilon"] = study.midpoint->epsilon;
  d["gamma_hopf_closed_form"] = study.midpoint->gamma_hopf;
  return d;
}

// ---- delayed information (covgame/analysis/delay_stability.h, delay_chart.h) ----

// The library's options for the rightmost roots.
DelayRootOptions RootOptions(int count, int chebyshev_degree) {
  DelayRootOptions options;
  options.count = count;
  options.chebyshev_degree = chebyshev_degree;
  return options;
}

// The blocks A_0, A_p, A_s as given from Python: square, of one size.
DelayBlocks BlocksOf(const Eigen::MatrixXd& A0,
                     const Eigen::MatrixXd& Ap,
                     const Eigen::MatrixXd& As) {
  const Eigen::Index n = A0.rows();
  for (const auto& [name, A] :
       {std::pair<const char*, const Eigen::MatrixXd*>{"A0", &A0}, {"Ap", &Ap}, {"As", &As}}) {
    if (A->rows() != n || A->cols() != n) {
      throw std::invalid_argument(
          std::string(name) + ": A0, Ap and As must be square and of one size, got " +
          std::to_string(A->rows()) + " x " + std::to_string(A->cols()) + " with A0 " +
          std::to_string(n) + " x " + std::to_string(A0.cols()));
    }
  }
  return {A0, Ap, As};
}

py::tuple BlocksTuple(const DelayBlocks& blocks) {
  return py::make_tuple(blocks.A0, blocks.Ap, blocks.As);
}

// The game's parameters at gamma = k_p / k_s (k_s fixed), as GameDelayChart
// sets them; gamma <= 0: the scenario's own gains.
GameParameters ParamsAtGamma(const Scenario& scenario, double gamma) {
  if (!std::isfinite(gamma) || gamma < 0.0) {
    throw std::invalid_argument("gamma: must be positive and finite (or omitted), got " +
                                std::to_string(gamma));
  }
  GameParameters params = scenario.params;
  if (gamma > 0.0) params.k_p = gamma * params.k_s;
  return params;
}

py::dict RootsDict(const std::vector<CharacteristicRoot>& roots) {
  const auto K = static_cast<py::ssize_t>(roots.size());
  py::array_t<std::complex<double>> lambda(K), estimate(K);
  Array step(K);
  py::array_t<bool> converged(K);
  for (py::ssize_t k = 0; k < K; ++k) {
    lambda.mutable_data()[k] = roots[k].lambda;
    estimate.mutable_data()[k] = roots[k].generator_estimate;
    step.mutable_data()[k] = roots[k].newton_step;
    converged.mutable_data()[k] = roots[k].converged;
  }
  py::dict d;
  d["roots"] = lambda;
  d["generator_estimate"] = estimate;
  d["newton_step"] = step;
  d["converged"] = converged;
  return d;
}

py::dict PyCharacteristicRoots(const Eigen::MatrixXd& A0,
                               const Eigen::MatrixXd& Ap,
                               const Eigen::MatrixXd& As,
                               double tau_p,
                               double tau_s,
                               int count,
                               int chebyshev_degree) {
  const DelayBlocks blocks = BlocksOf(A0, Ap, As);
  std::vector<CharacteristicRoot> roots;
  {
    py::gil_scoped_release release;
    roots =
        RightmostCharacteristicRoots(blocks, tau_p, tau_s, RootOptions(count, chebyshev_degree));
  }
  py::dict d = RootsDict(roots);
  d["tau_p"] = tau_p;
  d["tau_s"] = tau_s;
  return d;
}

py::list CrossingsList(const std::vector<DelayCrossing>& crossings) {
  py::list list;
  for (const DelayCrossing& c : crossings) {
    py::dict d;
    d["tau"] = c.tau;
    d["omega"] = c.omega;
    d["destabilising"] = c.destabilising;
    list.append(d);
  }
  return list;
}

// The equilibrium that `covgame analyze` and `covgame delay-chart` find: the
// undelayed dynamics (presimulation) and Newton, from `start` or the
// scenario's state, without the GIL and polling `poll` (the caller's Ctrl-C
// check, shared with the scan that follows). ValueError when Newton does not
// converge; the KeyboardInterrupt when `poll` cancelled it.
GameState DelayEquilibrium(const Scenario& scenario,
                           const std::optional<GameState>& start,
                           SignalPoll& poll) {
  SimulationOptions presolve = scenario.simulation;
  presolve.tau_p = 0.0;
  presolve.tau_s = 0.0;
  AnalysisOptions options;
  options.gamma_points = 2;  // the equilibrium does not depend on the gamma scan
  options.cancel = [&poll] { return poll(); };
  AnalysisResult analysis;
  {
    py::gil_scoped_release release;
    analysis = AnalyzeGame(scenario.params, scenario.initial, presolve, start, options);
  }
  if (analysis.cancelled || poll.cancelled()) throw py::error_already_set();
  if (analysis.newton.status != NewtonStatus::kConverged) {
    throw std::invalid_argument(
        scenario.source + ": no equilibrium found (" + analysis.start_description + ", Newton " +
        ToString(analysis.newton.status) + "); give a scenario or start state that converges");
  }
  return analysis.newton.state;
}

void AddEquilibrium(py::dict& d, const GameState& x) {
  d["P"] = ToArray(x.p);
  d["S"] = ToArray(x.s);
}

py::dict PyDelayScan(const Scenario& scenario,
                     const std::optional<Array>& P,
                     const std::optional<Array>& S,
                     double tau_lo,
                     double tau_hi,
                     int points,
                     int count,
                     int chebyshev_degree) {
  std::optional<GameState> start;
  if (P || S) start = StateOf(scenario, P, S);
  SignalPoll poll;
  const GameState equilibrium = DelayEquilibrium(scenario, start, poll);
  DelayScanOptions options;
  options.roots = RootOptions(count, chebyshev_degree);
  options.cancel = [&poll] { return poll(); };
  DelayBlocks blocks;
  DelayScan scan;
  std::vector<CharacteristicRoot> now;
  const double tau_now = scenario.simulation.tau_p + scenario.simulation.tau_s;
  {
    py::gil_scoped_release release;
    blocks = GameDelayBlocks(scenario.params, equilibrium);
    scan = ScanTotalDelay(blocks, tau_lo, tau_hi, points, options);
    if (!scan.cancelled) now = RightmostCharacteristicRoots(blocks, tau_now, 0.0, options.roots);
  }
  if (poll.cancelled()) throw py::error_already_set();  // the KeyboardInterrupt

  const auto T = static_cast<py::ssize_t>(scan.loci.size());
  py::ssize_t K = 0;
  for (const DelayLocus& locus : scan.loci) {
    K = std::max(K, static_cast<py::ssize_t>(locus.roots.size()));
  }
  Array tau(T);
  py::array_t<std::complex<double>> roots({T, K});
  py::array_t<int> root_count(T);
  const std::complex<double> missing(std::nan(""), std::nan(""));
  for (py::ssize_t k = 0; k < T; ++k) {
    const DelayLocus& locus = scan.loci[static_cast<std::size_t>(k)];
    tau.mutable_data()[k] = locus.tau;
    root_count.mutable_data()[k] = static_cast<int>(locus.roots.size());
    for (py::ssize_t r = 0; r < K; ++r) {
      roots.mutable_data()[k * K + r] =
          r < static_cast<py::ssize_t>(locus.roots.size()) ? locus.roots[r].lambda : missing;
    }
  }
  py::dict d;
  AddEquilibrium(d, equilibrium);
  d["blocks"] = BlocksTuple(blocks);
  d["tau"] = tau;
  d["roots"] = roots;
  d["root_count"] = root_count;
  d["crossings"] = CrossingsList(scan.crossings);
  d["tau_now"] = tau_now;
  d["re_now"] = now.empty() ? std::nan("") : now.front().lambda.real();
  d["stable_now"] = !now.empty() && now.front().lambda.real() < 0.0;
  d["csv"] = DelayLociCsv(scan);
  return d;
}

py::dict PyDelayChart(const Scenario& scenario,
                      const std::vector<double>& gammas,
                      double tau_lo,
                      double tau_hi,
                      int tau_points,
                      const std::optional<Array>& P,
                      const std::optional<Array>& S,
                      const std::optional<std::vector<double>>& trace_gammas) {
  std::optional<GameState> start;
  if (P || S) start = StateOf(scenario, P, S);
  SignalPoll poll;
  const GameState equilibrium = DelayEquilibrium(scenario, start, poll);
  DelayScanOptions options;
  options.cancel = [&poll] { return poll(); };
  std::vector<DelayChartColumn> chart;
  std::optional<DelayBoundary> boundary;
  {
    py::gil_scoped_release release;
    if (trace_gammas) {
      boundary = GameDelayBoundary(scenario.params,
                                   equilibrium,
                                   gammas,
                                   *trace_gammas,
                                   tau_lo,
                                   tau_hi,
                                   tau_points,
                                   chart,
                                   options);
    } else {
      chart =
          GameDelayChart(scenario.params, equilibrium, gammas, tau_lo, tau_hi, tau_points, options);
    }
  }
  if (poll.cancelled()) throw py::error_already_set();

  const auto G = static_cast<py::ssize_t>(chart.size());
  Array gamma(G), re0(G), critical(G), omega(G);
  py::list crossings;
  for (py::ssize_t g = 0; g < G; ++g) {
    const DelayChartColumn& column = chart[static_cast<std::size_t>(g)];
    gamma.mutable_data()[g] = column.gamma;
    re0.mutable_data()[g] = column.re_without_delay;
    // As delay_chart.csv: +inf when stable over the range, 0 when unstable
    // without delay.
    critical.mutable_data()[g] = column.critical ? column.critical->tau
                                 : column.re_without_delay < 0.0
                                     ? std::numeric_limits<double>::infinity()
                                     : 0.0;
    omega.mutable_data()[g] = column.critical ? column.critical->omega : std::nan("");
    crossings.append(CrossingsList(column.crossings));
  }
  py::dict d;
  AddEquilibrium(d, equilibrium);
  d["gamma"] = gamma;
  d["re_without_delay"] = re0;
  d["critical_tau"] = critical;
  d["omega"] = omega;
  d["crossings"] = crossings;
  d["csv"] = DelayChartCsv(chart);
  if (boundary) {
    const auto B = static_cast<py::ssize_t>(boundary->boundary.size());
    Array b_gamma(B), b_tau(B), b_omega(B);
    py::array_t<int> b_branch(B);
    for (py::ssize_t k = 0; k < B; ++k) {
      const DelayBranchPoint& point = boundary->boundary[static_cast<std::size_t>(k)];
      b_gamma.mutable_data()[k] = point.gamma;
      b_tau.mutable_data()[k] = point.tau;
      b_omega.mutable_data()[k] = point.omega;
      b_branch.mutable_data()[k] = boundary->boundary_branch[static_cast<std::size_t>(k)];
    }
    py::dict traced;
    traced["gamma"] = b_gamma;
    traced["critical_tau"] = b_tau;
    traced["omega"] = b_omega;
    traced["branch"] = b_branch;
    traced["branches"] = static_cast<int>(boundary->branches.size());
    traced["csv"] = DelayBoundaryCsv(*boundary);
    d["boundary"] = traced;
  }
  return d;
}

py::dict PyReducedDelay(double a, double b, double sigma, double k_p, double k_s, int count) {
  const ReducedDelayCrossings c = ReducedGameDelayCrossings(a, b, sigma, k_p, k_s, count);
  py::dict d;
  d["gamma"] = c.gamma;
  d["delta"] = c.delta;
  d["coupling"] = c.coupling;
  d["stable_without_delay"] = c.stable_without_delay;
  d["omega"] = c.omega ? py::cast(*c.omega) : py::none();
  d["theta"] = c.theta;
  d["tau"] = ToArray(c.tau);
  d["critical_delay"] = c.critical_delay;
  return d;
}

py::tuple PyReducedCharacteristic(double a,
                                  double b,
                                  double sigma,
                                  double k_p,
                                  double k_s,
                                  double tau,
                                  std::complex<double> lambda) {
  const ReducedGameMidpoint midpoint = AnalyzeReducedGame(a, b, sigma, k_p, k_s);
  std::complex<double> derivative;
  const std::complex<double> value =
      ReducedGameCharacteristic(midpoint, k_p, k_s, tau, lambda, &derivative);
  return py::make_tuple(value, derivative);
}

// Runs the sweep file `path` into `directory` (results.csv and the sweep
// copy, as `covgame sweep` writes them) and returns the summary and the
// table's columns as strings (the package converts numeric ones).
py::dict PySweep(const std::string& path, const std::string& directory, bool resume) {
  const SweepSpec spec = LoadSweep(path);
  SignalPoll poll;
  SweepOptions options;
  options.resume = resume;
  options.cancel = [&poll] { return poll(); };
  SweepSummary summary;
  {
    py::gil_scoped_release release;
    summary = RunSweep(spec, directory, options);
  }
  if (poll.cancelled()) throw py::error_already_set();
  py::dict d;
  d["total"] = summary.total;
  d["skipped"] = summary.skipped;
  d["completed"] = summary.completed;
  d["wall_seconds"] = summary.wall_seconds;
  SweepResultsReader reader(directory);
  std::vector<std::vector<std::string>> columns(reader.header().size());
  std::vector<std::string> fields;
  while (reader.Next(fields)) {
    for (std::size_t c = 0; c < fields.size(); ++c) columns[c].push_back(fields[c]);
  }
  py::dict table;
  for (std::size_t c = 0; c < columns.size(); ++c) table[py::str(reader.header()[c])] = columns[c];
  d["columns"] = table;
  return d;
}

// Seconds per call of `call`, the median over `rounds` rounds of `repeats`
// calls, measured in C++: the side-by-side reference of bench/python_bench.py.
template <typename Call>
double MedianSecondsPerCall(int repeats, int rounds, const Call& call) {
  if (repeats < 1 || rounds < 1) throw std::invalid_argument("repeats and rounds must be >= 1");
  std::vector<double> seconds;
  for (int r = 0; r < rounds; ++r) {
    const auto start = std::chrono::steady_clock::now();
    for (int k = 0; k < repeats; ++k) call();
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / repeats);
  }
  std::sort(seconds.begin(), seconds.end());
  return seconds[seconds.size() / 2];
}

}  // namespace
}  // namespace covgame::python

PYBIND11_MODULE(_covgame, m) {
  using namespace covgame;
  using namespace covgame::python;
  m.doc() =
      "The covgame engine (C++), bound for Python; use the covgame package. Equation labels "
      "(eq. H, ...) are the paper's LaTeX labels; docs/derivations.md says where the code "
      "departs from the paper.";
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const ScenarioError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const SweepResultsError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const OutputError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  py::class_<Scenario>(m,
                       "Scenario",
                       "A validated scenario: the domain Omega, the agents p_i and adversaries "
                       "s_j at t = 0, the gains k_p (eq. up) and k_s (eq. us), the widths sigma_j "
                       "or covariances Sigma_j of the adversaries' Gaussians (eq. phij), the "
                       "delays and the simulation options.")
      .def_readonly("source", &Scenario::source, "The file (or name) it was read from.")
      .def_property_readonly(
          "domain",
          [](const Scenario& s) { return ToArray(s.params.domain.vertices()); },
          "(K, 2) vertices of the convex domain Omega, counter-clockwise.")
      .def_property_readonly(
          "agents",
          [](const Scenario& s) { return ToArray(s.initial.p); },
          "(M, 2) initial agent positions p_i.")
      .def_property_readonly(
          "adversaries",
          [](const Scenario& s) { return ToArray(s.initial.s); },
          "(N, 2) initial adversary positions s_j.")
      .def_property_readonly(
          "sigma",
          [](const Scenario& s) { return ToArray(s.params.sigma); },
          "(N,) widths sigma_j, Sigma_j = sigma_j^2 I (eq. phij); with full covariances the "
          "display scale (det Sigma_j)^(1/4).")
      .def_property_readonly(
          "covariance",
          [](const Scenario& s) -> py::object {
            if (s.params.covariance.empty()) return py::none();
            const auto N = static_cast<py::ssize_t>(s.params.covariance.size());
            Array out({N, py::ssize_t{2}, py::ssize_t{2}});
            auto view = out.mutable_unchecked<3>();
            for (py::ssize_t j = 0; j < N; ++j) {
              for (int r = 0; r < 2; ++r) {
                for (int c = 0; c < 2; ++c) view(j, r, c) = s.params.covariance[j](r, c);
              }
            }
            return out;
          },
          "(N, 2, 2) full covariances Sigma_j (eq. phij), or None when Sigma_j = sigma_j^2 I.")
      .def_property_readonly(
          "k_p", [](const Scenario& s) { return s.params.k_p; }, "Agents' gain k_p (eq. up).")
      .def_property_readonly(
          "k_s", [](const Scenario& s) { return s.params.k_s; }, "Adversaries' gain k_s (eq. us).")
      .def_property_readonly(
          "M", [](const Scenario& s) { return s.initial.M(); }, "Number of agents M.")
      .def_property_readonly(
          "N", [](const Scenario& s) { return s.initial.N(); }, "Number of adversaries N.")
      .def_property_readonly(
          "simulation",
          [](const Scenario& s) {
            py::dict d;
            d["t_end"] = s.simulation.t_end;
            d["output_dt"] = s.simulation.output_dt;
            d["rtol"] = s.simulation.rtol;
            d["atol"] = s.simulation.atol;
            d["converge_tol"] = s.simulation.convergence_tol;
            d["tau_p"] = s.simulation.tau_p;
            d["tau_s"] = s.simulation.tau_s;
            return d;
          },
          "Simulation options: t_end, output_dt, rtol, atol, converge_tol, and the delays "
          "tau_p (agents.delay) and tau_s (adversaries.delay).");

  py::class_<Evaluation> evaluation(
      m,
      "Evaluation",
      "The game at one state (EvaluateGame): H (eq. H), m_i and c^p_i of the cells V_i (eq. "
      "Voronoi), sum_i m_hat_ij and c^s_j (eq. csj), the velocities (eqs. up, us), the "
      "gradients (eqs. gradH, gradHs3), dH/dt split by team (eq. Hdots1) and lyapunov_ratio "
      "(eq. gammac without its missing factor 2). Fields are converted to numpy when read.");
  evaluation
      .def("__getitem__", &EvaluationItem, py::arg("key"), "The field named `key`; KeyError else.")
      .def(
          "keys",
          [](const Evaluation&) {
            py::list keys;
            for (const auto& field : EvaluationFields()) keys.append(field.first);
            return keys;
          },
          "The field names.")
      .def(
          "to_dict",
          [](const Evaluation& v) {
            py::dict d;
            for (const auto& [name, field] : EvaluationFields()) d[name] = field(v);
            return d;
          },
          "Every field, as a dict.");
  for (const auto& [name, field] : EvaluationFields()) {
    evaluation.def_property_readonly(name, field, EvaluationFieldDoc(name));
  }

  m.def("load_scenario",
        &LoadScenario,
        py::arg("path"),
        py::arg("overrides") = ScenarioOverrides{},
        "Parses and validates a scenario file (TOML); overrides are (KEY, VALUE) pairs as "
        "for --set.");
  m.def("parse_scenario",
        &ParseScenario,
        py::arg("text"),
        py::arg("source"),
        py::arg("overrides") = ScenarioOverrides{},
        "Same as load_scenario, from TOML text; `source` names it in messages.");
  m.def("evaluate",
        &PyEvaluate,
        py::arg("scenario"),
        py::arg("P") = py::none(),
        py::arg("S") = py::none(),
        py::keep_alive<0, 1>(),
        "The game at a state (default the scenario's): H (eq. H) over the clipped Voronoi "
        "cells (eq. Voronoi), c^s_j (eq. csj), the velocities (eqs. up, us), lyapunov_ratio "
        "(eq. gammac, corrected); json is `covgame eval`'s output.");
  m.def(
      "field",
      [](const Scenario& s, const Eigen::VectorXd& x) {
        return GameField(s.params, FlatState(s, x));
      },
      py::arg("scenario"),
      py::arg("x"),
      "The closed-loop field f(x) = [k_p (C^p - P); k_s (C^s - S)] (eqs. up, us), x = [p_1; "
      "...; p_M; s_1; ...; s_N].");
  m.def(
      "jacobian",
      [](const Scenario& s, const Eigen::VectorXd& x) {
        return FieldJacobian(s.params, FlatState(s, x));
      },
      py::arg("scenario"),
      py::arg("x"),
      "df/dx of the field (eqs. up, us), analytic (paper Appendix B, appendixB, re-derived in "
      "docs/derivations-jacobian.md; the 1-D case is eqs. Jacobian1, Jacobian2).");
  m.def(
      "hessian",
      [](const Scenario& s, const Eigen::VectorXd& x) {
        return HessianH(s.params, FlatState(s, x));
      },
      py::arg("scenario"),
      py::arg("x"),
      "d^2 H / dx^2 of the payoff (eq. H), analytic (eq. hessian, paper Appendix C, "
      "re-derived in docs/derivations-jacobian.md).");
  m.def("simulate",
        &PySimulate,
        py::arg("scenario"),
        py::arg("P") = py::none(),
        py::arg("S") = py::none(),
        py::arg("detect_cycles") = true,
        py::arg("history_t") = py::none(),
        py::arg("history_x") = py::none(),
        py::arg("history_path") = py::none(),
        py::arg("at") = py::none(),
        "Integrates the dynamics x' = f(x) (eqs. up, us; eq. 2d) by Dormand-Prince 5(4), or, "
        "with the scenario's delays tau_p, tau_s > 0, the delayed game (docs/derivations.md, "
        "'Delayed information') by the method of steps; arrays t, P, S, H, lyapunov_ratio "
        "(eq. gammac, corrected), status, cycle and summary_json (summary.json). Releases the "
        "GIL; Ctrl-C raises KeyboardInterrupt. With history_t, history_x (flat states as rows) "
        "or history_path (a run's output), the delayed run continues from that initial "
        "history at time `at` (dynamics/sampled_history.h).");
  m.def("analyze",
        &PyAnalyze,
        py::arg("scenario"),
        py::arg("P") = py::none(),
        py::arg("S") = py::none(),
        py::arg("gamma_lo") = AnalysisOptions{}.gamma_lo,
        py::arg("gamma_hi") = AnalysisOptions{}.gamma_hi,
        py::arg("gamma_points") = AnalysisOptions{}.gamma_points,
        "The equilibrium f(x) = 0 (eq. equilibrium) by simulation and Newton, the local Nash "
        "test on the Hessian blocks (eq. 'Nash condition'), the Jacobian's eigenvalues (eq. "
        "eigenvalues) along gamma = k_p / k_s and their Hopf and real crossings; json is "
        "analysis.json. Releases the GIL.");
  m.def("reduced",
        &PyReduced,
        py::arg("a"),
        py::arg("b"),
        py::arg("sigma"),
        py::arg("k_p"),
        py::arg("k_s"),
        "Closed forms of the 1-D game at its midpoint (paper Section 4): epsilon, mu_0, mu_2, "
        "mu_4 (eqs. muk, mu2, mu4), the Hessian (eq. HessianH2), the Jacobian (eqs. Jacobian1, "
        "Jacobian2), its trace and determinant (eqs. trJ, detJ) and gamma_hopf = mu4/mu2 - 1 "
        "(corrected; docs/derivations.md section 6).");
  m.def("reduced_evaluate",
        &PyReducedEvaluate,
        py::arg("a"),
        py::arg("b"),
        py::arg("sigma"),
        py::arg("k_p"),
        py::arg("k_s"),
        py::arg("p"),
        py::arg("s"),
        "The 1-D game at any (p, s): H (eq. H2d), the masses and centroids, the field (eq. 2d), "
        "the gradient (eq. gradH2d1), the Jacobian and the Hessian (eq. HessianH).");
  m.def("bifurcate",
        &PyBifurcate,
        py::arg("scenario"),
        py::arg("gamma_lo"),
        py::arg("gamma_hi"),
        py::arg("points") = BifurcationStudyOptions{}.gamma_points,
        py::arg("cycle_steps") = BifurcationStudyOptions{}.cycle_steps,
        py::arg("cycle_span") = BifurcationStudyOptions{}.cycle_span,
        py::arg("cycle_max_period") = BifurcationStudyOptions{}.cycle_max_period,
        py::arg("seed_gamma") = 0.0,
        py::arg("seed_points") = BifurcationStudyOptions{}.seed_points,
        py::arg("cycle_rtol") = BifurcationStudyOptions{}.cycle_rtol,
        "Bifurcation diagram in gamma = k_p / k_s: the equilibrium branch (eq. equilibrium) "
        "and its eigenvalues (eq. eigenvalues), the Hopf points (proposition 'imaginary "
        "roots') with their first Lyapunov coefficient, and the cycle branches; csv holds "
        "the files `covgame bifurcate` writes. Releases the GIL.");
  m.def("reduced_bifurcate",
        &PyReducedBifurcate,
        py::arg("a"),
        py::arg("b"),
        py::arg("sigma"),
        py::arg("k_s"),
        py::arg("gamma_lo"),
        py::arg("gamma_hi"),
        py::arg("points") = BifurcationStudyOptions{}.gamma_points,
        py::arg("cycle_steps") = BifurcationStudyOptions{}.cycle_steps,
        py::arg("cycle_span") = BifurcationStudyOptions{}.cycle_span,
        py::arg("cycle_max_period") = BifurcationStudyOptions{}.cycle_max_period,
        "The 1-D game's bifurcation diagram (eq. 2d), as bifurcate; gamma_hopf_closed_form = "
        "mu4/mu2 - 1 (eqs. mu2, mu4; corrected). Releases the GIL.");
  m.attr("epsilon_critical") = EpsilonCritical();
  m.def("sweep",
        &PySweep,
        py::arg("path"),
        py::arg("directory"),
        py::arg("resume") = false,
        "Runs the sweep file `path` into `directory` (results.csv, as `covgame sweep`); each "
        "run simulates the dynamics (eqs. up, us). Releases the GIL; Ctrl-C raises "
        "KeyboardInterrupt and finished runs stay recorded.");
  m.def("set_threads",
        &SetThreadCount,
        py::arg("count"),
        "Threads for the Voronoi partition (eq. Voronoi) and sweeps (0: the default).");

  // ---- delayed information ----
  m.def(
      "delay_blocks",
      [](const Scenario& s, const Eigen::VectorXd& x, double gamma) {
        return BlocksTuple(GameDelayBlocks(ParamsAtGamma(s, gamma), FlatState(s, x)));
      },
      py::arg("scenario"),
      py::arg("x"),
      py::arg("gamma") = 0.0,
      "(A0, Ap, As): the Jacobian df/dx at x (paper Appendix B) split by which state each "
      "block reads late (docs/derivations.md, 'Delayed information'): A0 = [[J_pp, 0], [0, "
      "J_ss]], Ap = [[0, J_ps], [0, 0]] (read tau_p late), As = [[0, 0], [J_sp, 0]] (tau_s "
      "late). gamma > 0 sets k_p = gamma k_s; 0 keeps the scenario's gains.");
  m.def(
      "split_jacobian",
      [](const Eigen::MatrixXd& J, int agent_dims) {
        return BlocksTuple(SplitJacobianByDelay(J, agent_dims));
      },
      py::arg("J"),
      py::arg("agent_dims"),
      "(A0, Ap, As) of a Jacobian whose first `agent_dims` coordinates are the agents' (2M "
      "for the 2-D game, 1 for the 1-D game's eqs. Jacobian1, Jacobian2).");
  m.def(
      "characteristic_determinant",
      [](const Eigen::MatrixXd& A0,
         const Eigen::MatrixXd& Ap,
         const Eigen::MatrixXd& As,
         double tau_p,
         double tau_s,
         std::complex<double> lambda) {
        return CharacteristicDeterminant(BlocksOf(A0, Ap, As), tau_p, tau_s, lambda);
      },
      py::arg("A0"),
      py::arg("Ap"),
      py::arg("As"),
      py::arg("tau_p"),
      py::arg("tau_s"),
      py::arg("lam"),
      "det Delta(lambda), Delta(lambda) = lambda I - A0 - Ap e^(-lambda tau_p) - As "
      "e^(-lambda tau_s): the characteristic function of the delayed game's linearisation "
      "(delayed form of eq. eigenvalues; docs/derivations.md, 'Delayed information').");
  m.def("characteristic_roots",
        &PyCharacteristicRoots,
        py::arg("A0"),
        py::arg("Ap"),
        py::arg("As"),
        py::arg("tau_p"),
        py::arg("tau_s"),
        py::arg("count") = DelayRootOptions{}.count,
        py::arg("chebyshev_degree") = DelayRootOptions{}.chebyshev_degree,
        "The rightmost roots (Im >= 0, by decreasing real part) of det Delta(lambda) = 0 "
        "(delayed eq. eigenvalues): pseudospectral collocation of the infinitesimal "
        "generator (Breda, Maset, Vermiglio), each root refined by Newton to 1e-12; roots, "
        "generator_estimate, newton_step, converged. Releases the GIL.");
  m.def("delay_scan",
        &PyDelayScan,
        py::arg("scenario"),
        py::arg("P") = py::none(),
        py::arg("S") = py::none(),
        py::arg("tau_lo") = 0.0,
        py::arg("tau_hi") = 5.0,
        py::arg("points") = 101,
        py::arg("count") = DelayRootOptions{}.count,
        py::arg("chebyshev_degree") = DelayRootOptions{}.chebyshev_degree,
        "The equilibrium (eq. equilibrium, found without delay) and the rightmost "
        "characteristic roots of the delayed game over the total delay tau = tau_p + tau_s "
        "(delayed eq. eigenvalues), with every crossing of Re lambda = 0 located by bisection; "
        "csv is `covgame analyze --delay-range`'s delay_loci.csv. Releases the GIL; Ctrl-C "
        "raises KeyboardInterrupt.");
  m.def("delay_chart",
        &PyDelayChart,
        py::arg("scenario"),
        py::arg("gammas"),
        py::arg("tau_lo"),
        py::arg("tau_hi"),
        py::arg("tau_points") = 21,
        py::arg("P") = py::none(),
        py::arg("S") = py::none(),
        py::arg("trace_gammas") = py::none(),
        "The (gamma, tau) stability chart: for each gamma = k_p / k_s (k_s fixed) the "
        "critical total delay tau_p + tau_s at which the equilibrium (eq. equilibrium) first "
        "loses stability, and the crossing frequency omega; csv is `covgame delay-chart`'s "
        "delay_chart.csv. With trace_gammas (a grid containing gammas), also the boundary "
        "continued over it (GameDelayBoundary; boundary.csv is delay_boundary.csv). Releases "
        "the GIL; Ctrl-C raises KeyboardInterrupt during the scan.");
  m.def("reduced_delay",
        &PyReducedDelay,
        py::arg("a"),
        py::arg("b"),
        py::arg("sigma"),
        py::arg("k_p"),
        py::arg("k_s"),
        py::arg("count") = 3,
        "The 1-D game's delayed midpoint in closed form (docs/derivations.md, 'Delayed "
        "information'): Delta(lambda) = (lambda + k_p)(lambda - k_s delta) + k_p k_s D "
        "e^(-lambda tau), delta = gamma_hopf, D = 2 mu2/mu0 (eqs. mu, mu2); the crossing "
        "frequency omega, the phase theta, the crossing delays tau_n = (theta + 2 pi n) / "
        "omega and the critical delay.");
  m.def("reduced_characteristic",
        &PyReducedCharacteristic,
        py::arg("a"),
        py::arg("b"),
        py::arg("sigma"),
        py::arg("k_p"),
        py::arg("k_s"),
        py::arg("tau"),
        py::arg("lam"),
        "(Delta(lambda), Delta'(lambda)) of the 1-D game's quasi-polynomial at total delay "
        "tau (see reduced_delay).");

  m.def(
      "_cpp_seconds_per_evaluate",
      [](const Scenario& s, int repeats, int rounds) {
        py::gil_scoped_release release;
        return MedianSecondsPerCall(repeats, rounds, [&] { EvaluateGame(s.params, s.initial); });
      },
      py::arg("scenario"),
      py::arg("repeats"),
      py::arg("rounds"),
      "Benchmark reference: seconds per EvaluateGame call, measured in C++.");
  m.def(
      "_cpp_seconds_per_simulate",
      [](const Scenario& s, int rounds) {
        py::gil_scoped_release release;
        SimulationOptions options = s.simulation;
        options.detect_cycles = true;
        return MedianSecondsPerCall(
            1, rounds, [&] { covgame::Simulate(s.params, s.initial, options); });
      },
      py::arg("scenario"),
      py::arg("rounds"),
      "Benchmark reference: seconds per Simulate call, measured in C++.");
}
