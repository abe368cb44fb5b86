// covgame._covgame: the Python door to the library. Every function maps
// numpy arrays and Python values to the library's types, calls one library
// entry point and converts the result; no numerics live here.
//
// Errors: covgame::ScenarioError, SweepResultsError and std::invalid_argument
// / domain_error become ValueError, OutputError OSError, other
// std::runtime_error RuntimeError, each with the library's one-line message. Long calls release the
// GIL; simulate() polls for signals every kSignalPollSeconds and raises KeyboardInterrupt.
#include <pybind11/complex.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "covgame/analysis/pipeline.h"
#include "covgame/common/threads.h"
#include "covgame/experiments/sweep.h"
#include "covgame/game/derivatives.h"
#include "covgame/game/game.h"
#include "covgame/game/reduced_game.h"
#include "covgame/io/analysis_directory.h"
#include "covgame/io/atomic_write.h"
#include "covgame/io/bifurcation_directory.h"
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
      {"json", [](const Evaluation& v) { return py::cast(EvalJson(v.state, v.e)); }},
  };
  return fields;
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
  Evaluation result{StateOf(scenario, P, S), {}};
  py::gil_scoped_release release;
  result.e = EvaluateGame(scenario.params, result.state);
  return result;
}

py::dict PySimulate(const Scenario& scenario,
                    const std::optional<Array>& P,
                    const std::optional<Array>& S,
                    bool detect_cycles) {
  Scenario run_scenario = scenario;
  run_scenario.initial = StateOf(scenario, P, S);
  SimulationOptions options = scenario.simulation;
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
  AnalysisResult result;
  {
    py::gil_scoped_release release;
    result = AnalyzeGame(scenario.params, scenario.initial, scenario.simulation, start, options);
  }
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
  d["json"] = AnalysisJson(result);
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
  m.doc() = "The covgame engine (C++), bound for Python; use the covgame package.";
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

  py::class_<Scenario>(m, "Scenario")
      .def_readonly("source", &Scenario::source)
      .def_property_readonly("domain",
                             [](const Scenario& s) { return ToArray(s.params.domain.vertices()); })
      .def_property_readonly("agents", [](const Scenario& s) { return ToArray(s.initial.p); })
      .def_property_readonly("adversaries", [](const Scenario& s) { return ToArray(s.initial.s); })
      .def_property_readonly("sigma", [](const Scenario& s) { return ToArray(s.params.sigma); })
      .def_property_readonly("k_p", [](const Scenario& s) { return s.params.k_p; })
      .def_property_readonly("k_s", [](const Scenario& s) { return s.params.k_s; })
      .def_property_readonly("M", [](const Scenario& s) { return s.initial.M(); })
      .def_property_readonly("N", [](const Scenario& s) { return s.initial.N(); })
      .def_property_readonly("simulation", [](const Scenario& s) {
        py::dict d;
        d["t_end"] = s.simulation.t_end;
        d["output_dt"] = s.simulation.output_dt;
        d["rtol"] = s.simulation.rtol;
        d["atol"] = s.simulation.atol;
        d["converge_tol"] = s.simulation.convergence_tol;
        return d;
      });

  py::class_<Evaluation> evaluation(m, "Evaluation");
  evaluation.def("__getitem__", &EvaluationItem)
      .def("keys",
           [](const Evaluation&) {
             py::list keys;
             for (const auto& field : EvaluationFields()) keys.append(field.first);
             return keys;
           })
      .def("to_dict", [](const Evaluation& v) {
        py::dict d;
        for (const auto& [name, field] : EvaluationFields()) d[name] = field(v);
        return d;
      });
  for (const auto& [name, field] : EvaluationFields()) {
    evaluation.def_property_readonly(name, field);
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
        "The game at a state (paper eqs. H, csj, up, us, gammac).");
  m.def(
      "field",
      [](const Scenario& s, const Eigen::VectorXd& x) {
        return GameField(s.params, FlatState(s, x));
      },
      py::arg("scenario"),
      py::arg("x"),
      "The closed-loop field f(x) = [k_p (C^p - P); k_s (C^s - S)] (eqs. up, us).");
  m.def(
      "jacobian",
      [](const Scenario& s, const Eigen::VectorXd& x) {
        return FieldJacobian(s.params, FlatState(s, x));
      },
      py::arg("scenario"),
      py::arg("x"),
      "df/dx, analytic (eq. Jacobian).");
  m.def(
      "hessian",
      [](const Scenario& s, const Eigen::VectorXd& x) {
        return HessianH(s.params, FlatState(s, x));
      },
      py::arg("scenario"),
      py::arg("x"),
      "d^2 H / dx^2, analytic (eq. Hessian).");
  m.def("simulate",
        &PySimulate,
        py::arg("scenario"),
        py::arg("P") = py::none(),
        py::arg("S") = py::none(),
        py::arg("detect_cycles") = true);
  m.def("analyze",
        &PyAnalyze,
        py::arg("scenario"),
        py::arg("P") = py::none(),
        py::arg("S") = py::none(),
        py::arg("gamma_lo") = AnalysisOptions{}.gamma_lo,
        py::arg("gamma_hi") = AnalysisOptions{}.gamma_hi,
        py::arg("gamma_points") = AnalysisOptions{}.gamma_points);
  m.def("reduced",
        &PyReduced,
        py::arg("a"),
        py::arg("b"),
        py::arg("sigma"),
        py::arg("k_p"),
        py::arg("k_s"));
  m.def("reduced_evaluate",
        &PyReducedEvaluate,
        py::arg("a"),
        py::arg("b"),
        py::arg("sigma"),
        py::arg("k_p"),
        py::arg("k_s"),
        py::arg("p"),
        py::arg("s"));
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
        py::arg("cycle_rtol") = BifurcationStudyOptions{}.cycle_rtol);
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
        py::arg("cycle_max_period") = BifurcationStudyOptions{}.cycle_max_period);
  m.attr("epsilon_critical") = EpsilonCritical();
  m.def("sweep", &PySweep, py::arg("path"), py::arg("directory"), py::arg("resume") = false);
  m.def("set_threads", &SetThreadCount, py::arg("count"), "Threads for the Voronoi and sweeps.");
  m.def(
      "_cpp_seconds_per_evaluate",
      [](const Scenario& s, int repeats, int rounds) {
        py::gil_scoped_release release;
        return MedianSecondsPerCall(repeats, rounds, [&] { EvaluateGame(s.params, s.initial); });
      },
      py::arg("scenario"),
      py::arg("repeats"),
      py::arg("rounds"));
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
      py::arg("rounds"));
}
