"""Type stubs of the compiled module (python/src/covgame_module.cc)."""
from typing import Optional, Sequence

import numpy as np

epsilon_critical: float

class Scenario:
    source: str
    domain: np.ndarray
    agents: np.ndarray
    adversaries: np.ndarray
    sigma: np.ndarray
    k_p: float
    k_s: float
    M: int
    N: int
    simulation: dict

def load_scenario(path: str, overrides: Sequence[tuple[str, str]] = ...) -> Scenario: ...
def parse_scenario(text: str, source: str, overrides: Sequence[tuple[str, str]] = ...) -> Scenario: ...
class Evaluation:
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
    def __getitem__(self, key: str) -> object: ...
    def keys(self) -> list: ...
    def to_dict(self) -> dict: ...

def evaluate(scenario: Scenario, P: Optional[np.ndarray] = ..., S: Optional[np.ndarray] = ...) -> Evaluation: ...
def field(scenario: Scenario, x: np.ndarray) -> np.ndarray: ...
def jacobian(scenario: Scenario, x: np.ndarray) -> np.ndarray: ...
def hessian(scenario: Scenario, x: np.ndarray) -> np.ndarray: ...
def simulate(scenario: Scenario, P: Optional[np.ndarray] = ..., S: Optional[np.ndarray] = ...,
             detect_cycles: bool = ...) -> dict: ...
def analyze(scenario: Scenario, P: Optional[np.ndarray] = ..., S: Optional[np.ndarray] = ...,
            gamma_lo: float = ..., gamma_hi: float = ..., gamma_points: int = ...) -> dict: ...
def reduced(a: float, b: float, sigma: float, k_p: float, k_s: float) -> dict: ...
def reduced_evaluate(a: float, b: float, sigma: float, k_p: float, k_s: float, p: float,
                     s: float) -> dict: ...
def bifurcate(scenario: Scenario, gamma_lo: float, gamma_hi: float, points: int = ...,
              cycle_steps: int = ..., cycle_span: float = ..., cycle_max_period: float = ...,
              seed_gamma: float = ..., seed_points: int = ..., cycle_rtol: float = ...) -> dict: ...
def reduced_bifurcate(a: float, b: float, sigma: float, k_s: float, gamma_lo: float,
                      gamma_hi: float, points: int = ..., cycle_steps: int = ...,
                      cycle_span: float = ..., cycle_max_period: float = ...) -> dict: ...
