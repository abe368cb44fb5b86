"""Matplotlib views of covgame results, drawn from the arrays the engine returns.

    import covgame, covgame.plot
    run = covgame.simulate(sc)
    covgame.plot.trajectories(run, sc)
    covgame.plot.payoff(run)
    covgame.plot.loci(covgame.analyze(sc))

Each function draws into ``ax`` (a new figure when None) and returns the axes.
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np


def _axes(ax: Any) -> Any:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.figure().add_subplot()


def trajectories(run: dict, scenario: Any = None, ax: Optional[Any] = None) -> Any:
    """Agent (blue) and adversary (red) paths; circles mark the start, dots the end."""
    ax = _axes(ax)
    if scenario is not None:
        domain = np.vstack([scenario.domain, scenario.domain[:1]])
        ax.plot(domain[:, 0], domain[:, 1], color="0.3", lw=1)
    for team, colour, label in ((run["P"], "tab:blue", "agent"), (run["S"], "tab:red", "adversary")):
        for k in range(team.shape[1]):
            ax.plot(team[:, k, 0], team[:, k, 1], color=colour, lw=1.2,
                    label=f"{label}s" if k == 0 else None)
            ax.plot(team[0, k, 0], team[0, k, 1], "o", mfc="none", color=colour)
            ax.plot(team[-1, k, 0], team[-1, k, 1], "o", color=colour)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="best")
    ax.set_title(f"status: {run['status']}, t = {run['t_final']:g}")
    return ax


def payoff(run: dict, ax: Optional[Any] = None) -> Any:
    """H(t) along the run."""
    ax = _axes(ax)
    ax.plot(run["t"], run["H"], color="tab:purple")
    ax.set_xlabel("t")
    ax.set_ylabel("H")
    return ax


def loci(analysis: dict, ax: Optional[Any] = None) -> Any:
    """Eigenvalue loci of J(gamma) in the complex plane, coloured by log gamma,
    with the crossings of the imaginary axis marked."""
    ax = _axes(ax)
    gamma = analysis["loci_gamma"]
    values = analysis["loci_eigenvalues"]
    colour = np.repeat(np.log10(gamma)[:, None], values.shape[1], axis=1)
    points = ax.scatter(values.real.ravel(), values.imag.ravel(), c=colour.ravel(), s=4,
                        cmap="viridis")
    ax.axvline(0.0, color="0.5", lw=0.8)
    for crossing in analysis["crossings"]:
        ax.plot([0, 0], [crossing["omega"], -crossing["omega"]], "kx")
    ax.figure.colorbar(points, ax=ax, label="log10 gamma")
    ax.set_xlabel("Re lambda")
    ax.set_ylabel("Im lambda")
    return ax
