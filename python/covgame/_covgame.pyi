"""Type stubs of the compiled module (python/src/covgame_module.cc).

Equation labels (eq. H, ...) are the paper's LaTeX labels; docs/derivations.md
says where the code departs from the paper.
"""
from typing import Optional, Sequence

import numpy as np

epsilon_critical: float

class Scenario:
    """A validated scenario: Omega, p_i, s_j, k_p (eq. up), k_s (eq. us), sigma_j or Sigma_j (eq. phij), delays."""
    source: str
    domain: np.ndarray
    agents: np.ndarray
    adversaries: np.ndarray
    sigma: np.ndarray
    covariance: Optional[np.ndarray]
    k_p: float
    k_s: float
    M: int
    N: int
    simulation: dict

def load_scenario(path: str, overrides: Sequence[tuple[str, str]] = ...) -> Scenario:
    """Parses and validates a scenario file (TOML); overrides are (KEY, VALUE) pairs as for --set."""
def parse_scenario(text: str, source: str, overrides: Sequence[tuple[str, str]] = ...) -> Scenario:
    """Same as load_scenario, from TOML text; `source` names it in messages."""

class Evaluation:
    """The game at one state: H (eq. H), cells (eq. Voronoi), c^s_j (eq. csj), velocities (eqs. up, us), lyapunov_ratio (eq. gammac, corrected)."""
    H: float
    masses: np.ndarray
    centroids: np.ndarray
    weighted_masses: np.ndarray
    adversary_centroids: np.ndarray
    velocity_p: np.ndarray
    velocity_s: np.ndarray
    grad_H_p: np.ndarray
    grad_H_s: np.ndarray
    dHdt_agents: float
    dHdt_adversaries: float
    lyapunov_ratio: float
    underflow_cells: int
    cells: list
    json: str
    def __getitem__(self, key: str) -> object:
        """The field named `key`; KeyError else."""
    def keys(self) -> list:
        """The field names."""
    def to_dict(self) -> dict:
        """Every field, as a dict."""

def evaluate(scenario: Scenario, P: Optional[np.ndarray] = ..., S: Optional[np.ndarray] = ...) -> Evaluation:
    """The game at a state: H (eq. H), cells (eq. Voronoi), c^s_j (eq. csj), velocities (eqs. up, us)."""
def field(scenario: Scenario, x: np.ndarray) -> np.ndarray:
    """The closed-loop field f(x) = [k_p (C^p - P); k_s (C^s - S)] (eqs. up, us)."""
def jacobian(scenario: Scenario, x: np.ndarray) -> np.ndarray:
    """df/dx, analytic (paper Appendix B, appendixB; 1-D: eqs. Jacobian1, Jacobian2)."""
def hessian(scenario: Scenario, x: np.ndarray) -> np.ndarray:
    """d^2 H / dx^2, analytic (eq. hessian)."""
def simulate(scenario: Scenario, P: Optional[np.ndarray] = ..., S: Optional[np.ndarray] = ...,
             detect_cycles: bool = ..., history_t: Optional[np.ndarray] = ...,
             history_x: Optional[np.ndarray] = ..., history_path: Optional[str] = ...,
             at: Optional[float] = ...) -> dict:
    """Integrates x' = f(x) (eqs. up, us; eq. 2d), or the delayed game when tau_p, tau_s > 0."""
def analyze(scenario: Scenario, P: Optional[np.ndarray] = ..., S: Optional[np.ndarray] = ...,
            gamma_lo: float = ..., gamma_hi: float = ..., gamma_points: int = ...) -> dict:
    """Equilibrium (eq. equilibrium), Nash test (eq. 'Nash condition'), eigenvalue loci (eq. eigenvalues)."""
def reduced(a: float, b: float, sigma: float, k_p: float, k_s: float) -> dict:
    """1-D midpoint closed forms: eqs. muk, mu2, mu4, HessianH2, Jacobian1, Jacobian2, trJ, detJ."""
def reduced_evaluate(a: float, b: float, sigma: float, k_p: float, k_s: float, p: float,
                     s: float) -> dict:
    """The 1-D game at any (p, s): eqs. H2d, 2d, gradH2d1, HessianH."""
def bifurcate(scenario: Scenario, gamma_lo: float, gamma_hi: float, points: int = ...,
              cycle_steps: int = ..., cycle_span: float = ..., cycle_max_period: float = ...,
              seed_gamma: float = ..., seed_points: int = ..., cycle_rtol: float = ...) -> dict:
    """Bifurcation diagram in gamma: eq. equilibrium, eq. eigenvalues, proposition 'imaginary roots'."""
def reduced_bifurcate(a: float, b: float, sigma: float, k_s: float, gamma_lo: float,
                      gamma_hi: float, points: int = ..., cycle_steps: int = ...,
                      cycle_span: float = ..., cycle_max_period: float = ...) -> dict:
    """The 1-D game's bifurcation diagram (eq. 2d; gamma_hopf from eqs. mu2, mu4)."""
def sweep(path: str, directory: str, resume: bool = ...) -> dict:
    """Runs a sweep file into `directory` (results.csv); each run simulates eqs. up, us."""
def set_threads(count: int) -> None:
    """Threads for the Voronoi partition (eq. Voronoi) and sweeps (0: the default)."""
def delay_blocks(scenario: Scenario, x: np.ndarray, gamma: float = ...) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A0, Ap, As): df/dx (Appendix B) split by which state each block reads late."""
def split_jacobian(J: np.ndarray, agent_dims: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A0, Ap, As) of a Jacobian whose first agent_dims coordinates are the agents'."""
def characteristic_determinant(A0: np.ndarray, Ap: np.ndarray, As: np.ndarray, tau_p: float,
                               tau_s: float, lam: complex) -> complex:
    """det(lambda I - A0 - Ap e^(-lambda tau_p) - As e^(-lambda tau_s)) (delayed eq. eigenvalues)."""
def characteristic_roots(A0: np.ndarray, Ap: np.ndarray, As: np.ndarray, tau_p: float, tau_s: float,
                         count: int = ..., chebyshev_degree: int = ...) -> dict:
    """Rightmost roots of det Delta(lambda) = 0: collocation of the generator, then Newton."""
def delay_scan(scenario: Scenario, P: Optional[np.ndarray] = ..., S: Optional[np.ndarray] = ...,
               tau_lo: float = ..., tau_hi: float = ..., points: int = ..., count: int = ...,
               chebyshev_degree: int = ...) -> dict:
    """Equilibrium (eq. equilibrium) and its rightmost characteristic roots over tau_p + tau_s."""
def delay_chart(scenario: Scenario, gammas: Sequence[float], tau_lo: float, tau_hi: float,
                tau_points: int = ..., P: Optional[np.ndarray] = ...,
                S: Optional[np.ndarray] = ...,
                trace_gammas: Optional[Sequence[float]] = ...) -> dict:
    """The (gamma, tau) chart: the critical total delay of the equilibrium per gamma."""
def reduced_delay(a: float, b: float, sigma: float, k_p: float, k_s: float, count: int = ...) -> dict:
    """The 1-D game's delayed midpoint in closed form (eqs. mu, mu2, mu4): omega, tau_n, critical delay."""
def reduced_characteristic(a: float, b: float, sigma: float, k_p: float, k_s: float, tau: float,
                           lam: complex) -> tuple[complex, complex]:
    """(Delta(lambda), Delta'(lambda)) of the 1-D game's quasi-polynomial."""
def _cpp_seconds_per_evaluate(scenario: Scenario, repeats: int, rounds: int) -> float:
    """Benchmark reference: seconds per EvaluateGame call, measured in C++."""
def _cpp_seconds_per_simulate(scenario: Scenario, rounds: int) -> float:
    """Benchmark reference: seconds per Simulate call, measured in C++."""
