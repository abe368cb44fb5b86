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

import os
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
    "delay_blocks",
    "split_jacobian",
    "characteristic_determinant",
    "characteristic_roots",
    "delay_scan",
    "delay_chart",
    "reduced_delay",
    "reduced_characteristic",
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
    sigma = property(lambda self: self._core.sigma, doc="(N,) Gaussian widths sigma_j (eq. phij)")
    k_p = property(lambda self: self._core.k_p, doc="agents' gain k_p (eq. up)")
    k_s = property(lambda self: self._core.k_s, doc="adversaries' gain k_s (eq. us)")
    covariance = property(
        lambda self: self._core.covariance,
        doc="(N, 2, 2) full covariances Sigma_j (eq. phij), or None when Sigma_j = sigma_j^2 I",
    )
    M = property(lambda self: self._core.M, doc="number of agents M")
    N = property(lambda self: self._core.N, doc="number of adversaries N")
    simulation = property(
        lambda self: self._core.simulation,
        doc="simulation options (t_end, output_dt, rtol, atol, converge_tol, tau_p, tau_s)",
    )

    def __repr__(self) -> str:
        source = self._path or "arrays"
        return f"Scenario({source}, M={self.M}, N={self.N}, k_p={self.k_p}, k_s={self.k_s})"


def load_scenario(path: str, overrides: Optional[Mapping[str, Any]] = None) -> Scenario:
    """Parses and validates a scenario file (TOML), with optional overrides.

    The scenario fixes the game of the paper: the domain Omega, the agents p_i
    and adversaries s_j, the Gaussians phi_j of width sigma_j or covariance
    Sigma_j (eq. phij), the gains k_p, k_s (eqs. up, us) and the optional
    delays ``agents.delay`` (tau_p) and ``adversaries.delay`` (tau_s).
    """
    pairs = [(k, _value_text(v)) for k, v in (overrides or {}).items()]
    return Scenario(_path=str(path), _overrides=pairs)


def evaluate(scenario: Scenario, P: Any = None, S: Any = None) -> "_covgame.Evaluation":
    """The game at a state (default: the scenario's initial one).

    Returns H (eq. H) over the clipped Voronoi cells (eq. Voronoi), masses m_i, centroids c^p_i, weighted_masses
    sum_i m_hat_ij, adversary_centroids c^s_j, velocity_p/velocity_s
    (eqs. up, us), grad_H_p/grad_H_s, lyapunov_ratio (eq. gammac, corrected),
    cells (a list of (k, 2) vertex arrays) and json (the text ``covgame eval``
    prints; with full covariances Sigma_j each adversary also has its
    "covariance"). Read them as ``game["H"]`` or ``game.H``; ``game.to_dict()``
    gives a dict. Arrays are made when a field is read, so an evaluation
    costs little more than the library call.
    """
    return _covgame.evaluate(scenario._core, P, S)


def field(scenario: Scenario, x: Any) -> np.ndarray:
    """The closed-loop field f(x) = [k_p (C^p - P); k_s (C^s - S)] (eqs. up, us).

    x = [p_1; ...; p_M; s_1; ...; s_N], shape (2M + 2N,); so is the result.
    """
    return _covgame.field(scenario._core, np.asarray(x, dtype=float))


def jacobian(scenario: Scenario, x: Any) -> np.ndarray:
    """df/dx of the field (eqs. up, us), analytic, shape (2M + 2N, 2M + 2N).

    The paper's Appendix B (appendixB), re-derived in
    docs/derivations-jacobian.md; for the 1-D game it reduces to eqs.
    Jacobian1, Jacobian2.
    """
    return _covgame.jacobian(scenario._core, np.asarray(x, dtype=float))


def hessian(scenario: Scenario, x: Any) -> np.ndarray:
    """d^2 H / dx^2 of the payoff (eq. H), analytic, shape (2M + 2N, 2M + 2N).

    The paper's eq. hessian (Appendix C), re-derived in
    docs/derivations-jacobian.md.
    """
    return _covgame.hessian(scenario._core, np.asarray(x, dtype=float))


def simulate(
    scenario: Scenario,
    P: Any = None,
    S: Any = None,
    detect_cycles: bool = True,
    history: Any = None,
    at: Optional[float] = None,
) -> dict:
    """Integrates the dynamics x' = f(x) (eqs. up, us; eq. 2d).

    Dormand-Prince 5(4) at the scenario's tolerances. With the scenario's
    delays tau_p, tau_s > 0 (``agents.delay``, ``adversaries.delay``) it
    integrates the delayed game p_i' = k_p (c^p_i(P(t), S(t - tau_p)) - p_i),
    s_j' = k_s (c^s_j(P(t - tau_s), S(t)) - s_j) by the method of steps with
    dense output, from the constant initial history (docs/derivations.md,
    "Delayed information"); e.g. ``simulate(sc.with_({"agents.delay": 0.5}))``.
    lyapunov_ratio is eq. gammac without its missing factor 2.

    Returns t (T,), P (T, M, 2), S (T, N, 2), H (T,), lyapunov_ratio (T,),
    status ("converged", "periodic", "t_end", "failed"), reason, cycle
    (period, multiplicity, H_min, H_max, amplitude; or None) and summary_json
    (what ``covgame simulate`` writes as summary.json).

    ``history`` continues an earlier run, delayed or not: the run starts at
    the history's time ``at`` (default its last) from its state there, with
    its past as the initial history x(t), t <= 0, of the delays (the new
    run's t = 0 is that time). It is ``(t, states)``, t of shape (K,) strictly
    increasing and states (K, 2M + 2N) flat rows [p_1; ...; p_M; s_1; ...;
    s_N] (x, y pairs); or a dict returned by ``simulate`` (its t, P, S); or
    a run directory or its trajectory.csv / path.csv (as ``covgame simulate
    --history``). The samples must reach back max(tau_p, tau_s) from ``at``;
    between them the history is a C1 cubic Hermite interpolant with
    three-point slopes, error O(h^3) for samples h apart
    (docs/derivations.md, "A sampled initial history"). Without delays only
    the state at ``at`` is used. Not together with P, S.
    """
    if history is None:
        if at is not None:
            raise ValueError("at: selects the start time of a history; give history too")
        return _covgame.simulate(scenario._core, P, S, detect_cycles)
    if P is not None or S is not None:
        raise ValueError("history and P, S: give one of them (history starts from its state)")
    if isinstance(history, (str, os.PathLike)):
        return _covgame.simulate(
            scenario._core, None, None, detect_cycles, None, None, os.fspath(history), at
        )
    if isinstance(history, Mapping):
        t = np.asarray(history["t"], dtype=float)
        K = t.shape[0]
        states = np.concatenate(
            [np.asarray(history["P"], dtype=float).reshape(K, -1),
             np.asarray(history["S"], dtype=float).reshape(K, -1)],
            axis=1,
        )
    else:
        try:
            t, states = history
        except (TypeError, ValueError):
            raise TypeError(
                "history: give (t, states), a dict from simulate(), or a run directory path"
            ) from None
        t = np.asarray(t, dtype=float)
        states = np.asarray(states, dtype=float)
    if states.ndim != 2:
        raise ValueError(f"history: states must be a (K, 2M + 2N) array, got shape {states.shape}")
    return _covgame.simulate(scenario._core, None, None, detect_cycles, t, states, None, at)


def analyze(
    scenario: Scenario,
    P: Any = None,
    S: Any = None,
    gamma_lo: float = 0.1,
    gamma_hi: float = 10.0,
    gamma_points: int = 400,
) -> dict:
    """Equilibrium (simulation + Newton), Nash class, eigenvalue loci in gamma.

    The equilibrium f(x) = 0 (eq. equilibrium), the local Nash test on the
    Hessian blocks H_pp, H_ss (eq. "Nash condition"), and the Jacobian's
    eigenvalues (eq. eigenvalues) along gamma = k_p / k_s with their Hopf
    crossings (proposition "imaginary roots").

    Returns newton_status, P/S at the equilibrium, nash (class and the
    eigenvalues of H_pp and H_ss), eigenvalues at the scenario's gamma,
    stable, loci_gamma (G,), loci_eigenvalues (G, 2M + 2N) complex, crossings
    (Hopf and real, with gamma and omega) and json (``covgame analyze``'s
    analysis.json). Releases the GIL; Ctrl-C raises KeyboardInterrupt.
    """
    return _covgame.analyze(scenario._core, P, S, gamma_lo, gamma_hi, gamma_points)


def reduced(a: float, b: float, sigma: float, k_p: float = 1.0, k_s: float = 1.0) -> dict:
    """Closed forms of the 1-D game at its midpoint (paper Section 4).

    epsilon = (b - a) / (2 sigma), mu_0, mu_2, mu_4 (eqs. muk, mu2, mu4), the
    Hessian (eq. HessianH2), the Jacobian (eqs. Jacobian1, Jacobian2), its
    trace and determinant (eqs. trJ, detJ), gamma_hopf = mu4/mu2 - 1
    (corrected; docs/derivations.md section 6) and the local Nash flag.
    """
    return _covgame.reduced(a, b, sigma, k_p, k_s)


def reduced_evaluate(
    a: float, b: float, sigma: float, k_p: float, k_s: float, p: float, s: float
) -> dict:
    """The 1-D game's quantities at any (p, s).

    H (eq. H2d), the masses and centroids, the field (eq. 2d), the gradient
    (eq. gradH2d1), the Jacobian and the Hessian (eq. HessianH).
    """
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

    Equilibria are eq. equilibrium, eigenvalues eq. eigenvalues, Hopf points
    proposition "imaginary roots".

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

    Each run simulates the dynamics (eqs. up, us) of one scenario of the grid.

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
    """Threads for the Voronoi partition (eq. Voronoi) and sweeps (0: the default, COVGAME_THREADS)."""
    _covgame.set_threads(count)


# ---- delayed information (docs/delay.md; docs/derivations.md, "Delayed information") ----


def _flat_state(scenario: Scenario, x: Any) -> np.ndarray:
    """x as a flat float array; None: the scenario's initial state."""
    if x is None:
        return np.concatenate([scenario.agents.ravel(), scenario.adversaries.ravel()])
    return np.asarray(x, dtype=float)


def _range(name: str, values: Sequence[float]) -> tuple[float, float]:
    if len(values) != 2:
        raise ValueError(f"{name}: need (lo, hi), got {len(values)} values")
    return float(values[0]), float(values[1])


def delay_blocks(scenario: Scenario, x: Any = None, gamma: Optional[float] = None) -> tuple:
    """(A0, Ap, As): the Jacobian at x split by which state each block reads late.

    With J = df/dx = [[J_pp, J_ps], [J_sp, J_ss]] (eqs. up, us; Appendix B):
    A0 = [[J_pp, 0], [0, J_ss]], Ap = [[0, J_ps], [0, 0]] (the agents read
    the adversaries tau_p late), As = [[0, 0], [J_sp, 0]] (the adversaries
    read the agents tau_s late), so A0 + Ap + As = J. x defaults to the
    scenario's initial state (use an equilibrium, e.g. from
    :func:`delay_scan`); ``gamma`` sets k_p = gamma k_s.
    """
    return _covgame.delay_blocks(
        scenario._core, _flat_state(scenario, x), 0.0 if gamma is None else float(gamma)
    )


def split_jacobian(J: Any, agent_dims: int) -> tuple:
    """(A0, Ap, As) of a Jacobian whose first ``agent_dims`` coordinates are the agents'.

    agent_dims is 2M for the 2-D game and 1 for the 1-D game (whose Jacobian,
    eqs. Jacobian1, Jacobian2, is ``reduced(...)["jacobian"]``).
    """
    return _covgame.split_jacobian(np.asarray(J, dtype=float), int(agent_dims))


def characteristic_determinant(
    blocks: Sequence[Any], tau_p: float, tau_s: float, lam: complex
) -> complex:
    """det Delta(lambda), Delta(lambda) = lambda I - A0 - Ap e^(-lambda tau_p) - As e^(-lambda tau_s).

    The characteristic function of the delayed linearisation (the delayed
    form of eq. eigenvalues); ``blocks`` is (A0, Ap, As).
    """
    A0, Ap, As = (np.asarray(b, dtype=float) for b in blocks)
    return _covgame.characteristic_determinant(A0, Ap, As, float(tau_p), float(tau_s), complex(lam))


def characteristic_roots(
    blocks: Sequence[Any],
    tau_p: float = 0.0,
    tau_s: float = 0.0,
    count: int = 6,
    chebyshev_degree: int = 20,
) -> dict:
    """The rightmost roots of det Delta(lambda) = 0 at delays (tau_p, tau_s).

    ``blocks`` is (A0, Ap, As) from :func:`delay_blocks` or
    :func:`split_jacobian`. Method: pseudospectral collocation of the
    infinitesimal generator (Breda, Maset and Vermiglio) at Chebyshev degree
    ``chebyshev_degree``, then Newton on det Delta to a relative step of
    1e-12. Returns roots (K,) complex (Im >= 0, by decreasing real part, only
    those where Newton converged), generator_estimate (K,), newton_step (K,),
    converged (K,) bool, tau_p and tau_s. The roots depend on tau_p + tau_s
    alone (docs/derivations.md, "Delayed information"). The equilibrium is
    stable iff roots[0].real < 0.
    """
    A0, Ap, As = (np.asarray(b, dtype=float) for b in blocks)
    return _covgame.characteristic_roots(
        A0, Ap, As, float(tau_p), float(tau_s), int(count), int(chebyshev_degree)
    )


def delay_scan(
    scenario: Scenario,
    tau: Sequence[float] = (0.0, 5.0),
    points: int = 101,
    P: Any = None,
    S: Any = None,
    count: int = 6,
    chebyshev_degree: int = 20,
) -> dict:
    """Stability of the equilibrium versus the total delay tau = tau_p + tau_s.

    As ``covgame analyze SCENARIO --delay-range LO:HI --delay-points N``: the
    equilibrium f(x) = 0 (eq. equilibrium), found by the undelayed dynamics
    and Newton from the scenario's state (or P, S), then the rightmost
    characteristic roots (see :func:`characteristic_roots`) at ``points``
    delays evenly spaced over ``tau`` = (lo, hi), and every sign change of
    the rightmost real part, located by bisection to 1e-10 (1 + tau).

    Returns P, S (the equilibrium), blocks (A0, Ap, As there), tau (T,),
    roots (T, K) complex (NaN where fewer than K roots converged),
    root_count (T,), crossings (list of dicts: tau, omega, destabilising),
    tau_now / re_now / stable_now (at the scenario's own total delay), and
    csv: the text of the CLI's delay_loci.csv, byte for byte. ValueError
    when no equilibrium is found. Releases the GIL throughout; Ctrl-C raises
    KeyboardInterrupt, also while the equilibrium is being found.
    """
    lo, hi = _range("tau", tau)
    return _covgame.delay_scan(
        scenario._core, P, S, lo, hi, int(points), int(count), int(chebyshev_degree)
    )


def delay_chart(
    scenario: Scenario,
    gamma: Sequence[float],
    tau: Sequence[float],
    gamma_points: int = 16,
    tau_points: int = 21,
    P: Any = None,
    S: Any = None,
    trace_refine: Optional[int] = None,
) -> dict:
    """The (gamma, tau) stability chart (as ``covgame delay-chart SCENARIO``).

    For each of ``gamma_points`` gains gamma = k_p / k_s evenly spaced over
    ``gamma`` = (lo, hi) (k_s fixed; the equilibrium, eq. equilibrium, does
    not depend on the gains), the critical total delay tau_p + tau_s at which
    the equilibrium first loses stability: the first destabilising crossing
    of the rightmost characteristic root over ``tau_points`` delays in
    ``tau`` = (lo, hi), refined by bisection. At tau = 0 the boundary meets
    the Hopf point gamma_H of :func:`analyze`.

    Returns P, S, gamma (G,), re_without_delay (G,) (max Re lambda at tau =
    0), critical_tau (G,) (inf: stable over the range; 0: unstable without
    delay), omega (G,) (the crossing frequency; NaN without a crossing),
    crossings (per gamma, a list of dicts) and csv: the CLI's
    delay_chart.csv, byte for byte. Releases the GIL throughout; Ctrl-C
    raises KeyboardInterrupt, also while the equilibrium is being found.

    With ``trace_refine`` = r (``--trace-refine``), also ``boundary``: the
    Hopf boundary continued in (gamma, tau) over the gamma grid refined r
    times (gamma, critical_tau, omega, branch arrays; branches, the count of
    branches traced; csv, the CLI's delay_boundary.csv byte for byte).
    """
    g_lo, g_hi = _range("gamma", gamma)
    t_lo, t_hi = _range("tau", tau)
    if int(gamma_points) < 2:
        raise ValueError("gamma_points: give a count >= 2")
    n = int(gamma_points)

    # The CLI's grids: lo + (hi - lo) k / (n - 1), in that order of operations,
    # ending exactly at hi; the continuation's grid holds the scan's points.
    def grid(points: int) -> list:
        return [g_hi if k == points - 1 else g_lo + (g_hi - g_lo) * k / (points - 1)
                for k in range(points)]

    gammas = grid(n)
    trace = None
    if trace_refine is not None:
        r = int(trace_refine)
        if r < 1 or r > 1000:
            raise ValueError("trace_refine: give a factor in [1, 1000]")
        trace = grid((n - 1) * r + 1)
        for k, g in enumerate(gammas):
            trace[k * r] = g
    return _covgame.delay_chart(scenario._core, gammas, t_lo, t_hi, int(tau_points), P, S, trace)


def reduced_delay(
    a: float, b: float, sigma: float, k_p: float = 1.0, k_s: float = 1.0, count: int = 3
) -> dict:
    """The 1-D game's delayed midpoint in closed form.

    Delta(lambda) = (lambda + k_p)(lambda - k_s delta) + k_p k_s D e^(-lambda tau),
    delta = gamma_hopf = mu4/mu2 - 1, D = 2 mu2/mu0 (eqs. mu, mu2, mu4;
    docs/derivations.md, "Delayed information"). Returns gamma, delta,
    coupling (D), stable_without_delay, omega (the crossing frequency, from
    (omega^2 + k_p^2)(omega^2 + k_s^2 delta^2) = (k_p k_s D)^2; None when
    |delta| >= D), theta, tau (the crossing delays tau_n = (theta + 2 pi n) /
    omega, n < count) and critical_delay (inf: stable for every delay; 0:
    unstable without delay).
    """
    return _covgame.reduced_delay(a, b, sigma, k_p, k_s, int(count))


def reduced_characteristic(
    a: float, b: float, sigma: float, k_p: float, k_s: float, tau: float, lam: complex
) -> tuple:
    """(Delta(lambda), dDelta/dlambda) of the 1-D game's quasi-polynomial (see :func:`reduced_delay`)."""
    return _covgame.reduced_characteristic(a, b, sigma, k_p, k_s, float(tau), complex(lam))
