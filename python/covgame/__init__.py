"""covgame: the adversarial area-coverage game, exact, from Python.

The engine is the covgame C++ library (module ``covgame._covgame``); this
package maps Python values and numpy arrays to it. Every number comes from
the library, the same code the ``covgame`` CLI runs.

    import covgame
    sc = covgame.load_scenario("examples/paper_3v3_gamma3.toml")
    game = covgame.evaluate(sc)                 # H, masses, centroids, cells ...
    run = covgame.simulate(sc.with_({"agents.gain": 1.0}))
    eq = covgame.analyze(sc)                    # equilibrium, Nash class, loci

Errors: bad input raises ValueError (or TypeError) with the library's
one-line message; nothing crashes the interpreter. Ctrl-C during simulate()
raises KeyboardInterrupt.
"""
from __future__ import annotations

import tempfile
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from . import _covgame

__all__ = [
    "Scenario",
    "load_scenario",
    "evaluate",
    "field",
    "jacobian",
    "hessian",
    "simulate",
    "analyze",
    "reduced",
    "reduced_evaluate",
    "bifurcate",
    "reduced_bifurcate",
    "sweep",
    "set_threads",
    "EPSILON_CRITICAL",
]
__version__ = "0.1.0"

#: epsilon_c ~ 1.37 of the 1-D game (root of mu_4 - mu_2).
EPSILON_CRITICAL: float = _covgame.epsilon_critical


def _value_text(value: Any) -> str:
    """A --set value: shortest round-trip floats, lowercase booleans."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_value_text(v) for v in np.asarray(value).tolist()) + "]"
    return str(value)


def _gain_text(gain: Any) -> str:
    """A gain: one number, or one per member (a list of numbers)."""
    if np.ndim(gain) == 0:
        return _value_text(float(gain))
    return _value_text([float(g) for g in np.asarray(gain, dtype=float).tolist()])


def _points_toml(points: Any, name: str) -> str:
    array = np.asarray(points, dtype=float)
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"{name}: need an array of shape (n, 2), got shape {array.shape}")
    return "[" + ", ".join(f"[{x!r}, {y!r}]" for x, y in array.tolist()) + "]"


class Scenario:
    """A validated scenario: domain, teams, gains, sigma, simulation options.

    Build one from arrays, ``Scenario(domain=..., agents=..., adversaries=...,
    sigma=..., k_p=..., k_s=...)``, or from a file with :func:`load_scenario`.
    ``with_(overrides)`` returns a copy with ``--set`` style overrides, e.g.
    ``sc.with_({"agents.gain": 2.0})`` or ``sc.with_(agents__gain=2.0)``.
    ``k_p`` and ``k_s`` take one gain per member as well; the other keys
    (``agents.max_speed``, ``agents.positions``, ``agents.count``,
    ``importance.uniform``, ...) go through ``with_`` or a scenario file.
    """

    def __init__(
        self,
        domain: Any = None,
        agents: Any = None,
        adversaries: Any = None,
        sigma: Any = 20.0,
        k_p: float = 1.0,
        k_s: float = 1.0,
        *,
        _text: Optional[str] = None,
        _path: Optional[str] = None,
        _overrides: Sequence[tuple[str, str]] = (),
    ) -> None:
        if _text is None and _path is None:
            if domain is None or agents is None or adversaries is None:
                raise TypeError("Scenario needs domain, agents and adversaries")
            _text = (
                f"[domain]\nvertices = {_points_toml(domain, 'domain')}\n"
                f"[agents]\npositions = {_points_toml(agents, 'agents')}\n"
                f"gain = {_gain_text(k_p)}\n"
                f"[adversaries]\npositions = {_points_toml(adversaries, 'adversaries')}\n"
                f"gain = {_gain_text(k_s)}\nsigma = {_value_text(sigma)}\n"
            )
        self._text = _text
        self._path = _path
        self._overrides = list(_overrides)
        if _path is not None:
            self._core = _covgame.load_scenario(_path, self._overrides)
        else:
            self._core = _covgame.parse_scenario(_text, "Scenario", self._overrides)

    def with_(self, overrides: Optional[Mapping[str, Any]] = None, **keys: Any) -> "Scenario":
        """A copy with overrides (the keys of ``--set``; ``__`` stands for ``.``)."""
        pairs = list(self._overrides)
        for key, value in dict(overrides or {}, **{k.replace("__", "."): v for k, v in keys.items()}).items():
            pairs.append((key, _value_text(value)))
        return Scenario(_text=self._text, _path=self._path, _overrides=pairs)

    domain = property(lambda self: self._core.domain, doc="(K, 2) vertices, counter-clockwise")
    agents = property(lambda self: self._core.agents, doc="(M, 2) initial agent positions")
    adversaries = property(lambda self: self._core.adversaries, doc="(N, 2) initial adversaries")
    sigma = property(lambda self: self._core.sigma, doc="(N,) Gaussian widths sigma_j")
    k_p = property(lambda self: self._core.k_p, doc="agents' gain")
    k_s = property(lambda self: self._core.k_s, doc="adversaries' gain")
    M = property(lambda self: self._core.M)
    N = property(lambda self: self._core.N)
    simulation = property(lambda self: self._core.simulation, doc="simulation options")

    def __repr__(self) -> str:
        source = self._path or "arrays"
        return f"Scenario({source}, M={self.M}, N={self.N}, k_p={self.k_p}, k_s={self.k_s})"


def load_scenario(path: str, overrides: Optional[Mapping[str, Any]] = None) -> Scenario:
    """Parses and validates a scenario file (TOML), with optional overrides."""
    pairs = [(k, _value_text(v)) for k, v in (overrides or {}).items()]
    return Scenario(_path=str(path), _overrides=pairs)


def evaluate(scenario: Scenario, P: Any = None, S: Any = None) -> "_covgame.Evaluation":
    """The game at a state (default: the scenario's initial one).

    Returns H (eq. H), masses m_i, centroids c^p_i, weighted_masses
    sum_i m_hat_ij, adversary_centroids c^s_j, velocity_p/velocity_s
    (eqs. up, us), grad_H_p/grad_H_s, lyapunov_ratio (eq. gammac, corrected),
    cells (a list of (k, 2) vertex arrays) and json (the text ``covgame eval``
    prints). Read them as ``game["H"]`` or ``game.H``; ``game.to_dict()``
    gives a dict. Arrays are made when a field is read, so an evaluation
    costs little more than the library call.
    """
    return _covgame.evaluate(scenario._core, P, S)


def field(scenario: Scenario, x: Any) -> np.ndarray:
    """f(x) for x = [p_1; ...; p_M; s_1; ...; s_N] (shape (2M + 2N,))."""
    return _covgame.field(scenario._core, np.asarray(x, dtype=float))


def jacobian(scenario: Scenario, x: Any) -> np.ndarray:
    """df/dx (analytic), shape (2M + 2N, 2M + 2N)."""
    return _covgame.jacobian(scenario._core, np.asarray(x, dtype=float))


def hessian(scenario: Scenario, x: Any) -> np.ndarray:
    """d^2 H / dx^2 (analytic), shape (2M + 2N, 2M + 2N)."""
    return _covgame.hessian(scenario._core, np.asarray(x, dtype=float))


def simulate(scenario: Scenario, P: Any = None, S: Any = None, detect_cycles: bool = True) -> dict:
    """Integrates the dynamics (Dormand-Prince 5(4), the scenario's tolerances).

    Returns t (T,), P (T, M, 2), S (T, N, 2), H (T,), lyapunov_ratio (T,),
    status ("converged", "periodic", "t_end", "failed"), reason, cycle
    (period, multiplicity, H_min, H_max, amplitude; or None) and summary_json
    (what ``covgame simulate`` writes as summary.json).
    """
    return _covgame.simulate(scenario._core, P, S, detect_cycles)


def analyze(
    scenario: Scenario,
    P: Any = None,
    S: Any = None,
    gamma_lo: float = 0.1,
    gamma_hi: float = 10.0,
    gamma_points: int = 400,
) -> dict:
    """Equilibrium (simulation + Newton), Nash class, eigenvalue loci in gamma.

    Returns newton_status, P/S at the equilibrium, nash (class and the
    eigenvalues of H_pp and H_ss), eigenvalues at the scenario's gamma,
    stable, loci_gamma (G,), loci_eigenvalues (G, 2M + 2N) complex, crossings
    (Hopf and real, with gamma and omega) and json (``covgame analyze``'s
    analysis.json).
    """
    return _covgame.analyze(scenario._core, P, S, gamma_lo, gamma_hi, gamma_points)


def reduced(a: float, b: float, sigma: float, k_p: float = 1.0, k_s: float = 1.0) -> dict:
    """Closed forms of the 1-D game at its midpoint (paper Section 4)."""
    return _covgame.reduced(a, b, sigma, k_p, k_s)


def reduced_evaluate(
    a: float, b: float, sigma: float, k_p: float, k_s: float, p: float, s: float
) -> dict:
    """The 1-D game's quantities at any (p, s): H, centroids, field, Jacobian, Hessian."""
    return _covgame.reduced_evaluate(a, b, sigma, k_p, k_s, p, s)


def _gamma_range(gamma: Sequence[float]) -> tuple[float, float]:
    if len(gamma) != 2:
        raise ValueError(f"gamma: need (lo, hi), got {len(gamma)} values")
    return float(gamma[0]), float(gamma[1])


def bifurcate(
    scenario: Scenario,
    gamma: Sequence[float],
    points: int = 200,
    cycle_steps: int = 60,
    cycle_span: float = 0.5,
    cycle_max_period: float = 3.0,
    seed_gamma: float = 0.0,
    seed_points: int = 30,
    cycle_rtol: float = 1e-9,
) -> dict:
    """Bifurcation diagram in gamma = k_p / k_s (as ``covgame bifurcate SCENARIO``).

    The equilibrium (simulation + Newton), its eigenvalues along a log-spaced
    gamma grid, the Hopf points (gamma_H, omega, first Lyapunov coefficient
    l1 and criticality), and the cycle branch continued from each Hopf point
    by pseudo-arclength continuation of the periodic-orbit shooting problem
    (period, amplitude, Floquet multipliers, folds). With ``seed_gamma`` a
    branch is also continued from the cycle a simulation at that gamma
    settles on.

    Returns equilibrium_found (and newton_status / newton_reason), equilibrium
    (2M + 2N,), equilibrium_branch (gamma (G,), unstable (G,), eigenvalues
    (G, 2M + 2N) complex), hopf_points (list of dicts), cycle_branches (list
    of dicts of arrays: gamma, period, amplitude (K, 2M + 2N), max_multiplier,
    stable, fold, H_min, H_max; status, stop_reason), seed, and csv: the four
    files the CLI writes, by name, byte for byte.
    """
    lo, hi = _gamma_range(gamma)
    return _covgame.bifurcate(
        scenario._core, lo, hi, points, cycle_steps, cycle_span, cycle_max_period,
        seed_gamma, seed_points, cycle_rtol,
    )


def reduced_bifurcate(
    interval: Sequence[float],
    sigma: float,
    gamma: Sequence[float],
    k_s: float = 1.0,
    points: int = 200,
    cycle_steps: int = 60,
    cycle_span: float = 0.5,
    cycle_max_period: float = 3.0,
) -> dict:
    """The 1-D game's bifurcation diagram (as ``covgame bifurcate --reduced``).

    Same result as :func:`bifurcate`, plus epsilon = (b - a) / (2 sigma) and
    gamma_hopf_closed_form = mu4/mu2 - 1 (paper Section 4, corrected; see
    docs/derivations.md), which the located Hopf point matches to ~1e-15.
    """
    if len(interval) != 2:
        raise ValueError(f"interval: need (a, b), got {len(interval)} values")
    lo, hi = _gamma_range(gamma)
    return _covgame.reduced_bifurcate(
        float(interval[0]), float(interval[1]), sigma, k_s, lo, hi, points, cycle_steps,
        cycle_span, cycle_max_period,
    )


def _column(values: list) -> Any:
    """A numeric column as a float array (empty cells NaN), else the strings."""
    try:
        return np.array([float(v) if v != "" else np.nan for v in values])
    except ValueError:
        return list(values)


def sweep(path: str, out: Optional[str] = None, resume: bool = False) -> dict:
    """Runs a sweep file (as ``covgame sweep PATH --out OUT``) on the thread pool.

    Writes OUT/results.csv (a temporary directory when ``out`` is None) and
    returns total/skipped/completed, wall_seconds, directory, and columns:
    the results table by column name, numeric columns as float arrays.
    Ctrl-C raises KeyboardInterrupt; finished runs stay in results.csv and
    ``resume=True`` continues.
    """
    directory = str(out) if out is not None else tempfile.mkdtemp(prefix="covgame-sweep-")
    result = _covgame.sweep(str(path), directory, resume)
    result["columns"] = {k: _column(v) for k, v in result["columns"].items()}
    result["directory"] = directory
    return result


def set_threads(count: int) -> None:
    """Threads for the Voronoi partition and sweeps (0: the default, COVGAME_THREADS)."""
    _covgame.set_threads(count)
