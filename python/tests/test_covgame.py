"""The Python package against the CLI (bit for bit), finite differences,
its error and interrupt contracts, array shapes, and reference leaks."""
import json
import os
import pathlib
import resource
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import covgame

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
CLI = os.environ.get("COVGAME_CLI", str(ROOT / "build" / "bin" / "covgame"))
PAPER = sorted(EXAMPLES.glob("paper_*.toml"))


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([CLI, *args], capture_output=True, text=True, check=True)


@pytest.mark.parametrize("path", PAPER, ids=lambda p: p.stem)
def test_evaluate_equals_cli_eval_json(path):
    expected = cli("eval", str(path)).stdout.strip()
    assert covgame.evaluate(covgame.load_scenario(path))["json"].strip() == expected


def test_simulate_equals_cli_summary_and_trajectory(tmp_path):
    path = EXAMPLES / "paper_3v3_gamma3.toml"
    cli("simulate", str(path), "--out", str(tmp_path), "-q", "--set", "simulation.t_end=20")
    run = covgame.simulate(covgame.load_scenario(path).with_({"simulation.t_end": 20}))
    assert run["summary_json"].strip() == (tmp_path / "summary.json").read_text().strip()
    rows = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    assert rows.shape[0] == run["t"].shape[0]
    # Columns t, H, lyapunov_ratio, p1x, p1y, ..., s3y in shortest round-trip
    # text, so the values must be equal exactly.
    np.testing.assert_array_equal(rows[:, 0], run["t"])
    np.testing.assert_array_equal(rows[:, 1], run["H"])
    np.testing.assert_array_equal(rows[:, 2], run["lyapunov_ratio"])
    np.testing.assert_array_equal(rows[:, 3:9], run["P"].reshape(len(run["t"]), -1))
    np.testing.assert_array_equal(rows[:, 9:15], run["S"].reshape(len(run["t"]), -1))


def test_analyze_equals_cli_analysis_json(tmp_path):
    path = EXAMPLES / "paper_3v3_gamma3.toml"
    cli("analyze", str(path), "--out", str(tmp_path), "-q")
    result = covgame.analyze(covgame.load_scenario(path))
    assert result["json"].strip() == (tmp_path / "analysis.json").read_text().strip()
    assert result["newton_status"] == "converged"
    assert result["nash"]["class"] in ("local_nash", "not_nash", "degenerate")


def test_scenario_from_arrays_equals_the_file():
    from_file = covgame.load_scenario(EXAMPLES / "paper_3v3_gamma3.toml")
    from_arrays = covgame.Scenario(
        domain=from_file.domain, agents=from_file.agents, adversaries=from_file.adversaries,
        sigma=from_file.sigma.tolist(), k_p=from_file.k_p, k_s=from_file.k_s)
    assert covgame.evaluate(from_arrays)["json"] == covgame.evaluate(from_file)["json"]
    assert from_file.with_(agents__gain=1.5).k_p == 1.5
    assert from_file.k_p == 3.0  # with_ copies


def _flat(scenario):
    return np.concatenate([scenario.agents.ravel(), scenario.adversaries.ravel()])


def test_jacobian_and_hessian_match_central_differences():
    sc = covgame.load_scenario(EXAMPLES / "paper_3v3_gamma3.toml")
    x = _flat(sc)
    n = x.size
    # Step 1e-4 sigma: truncation (h/sigma)^2 ~ 1e-8 and rounding
    # eps |f| / h ~ 1e-10 of the entries' scale; 1e-6 relative to the largest
    # entry leaves a 100x margin and still catches a wrong entry.
    h = 1e-4 * sc.sigma.min()
    J = covgame.jacobian(sc, x)
    fd = np.empty((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        fd[:, k] = (covgame.field(sc, x + e) - covgame.field(sc, x - e)) / (2 * h)
    assert np.max(np.abs(J - fd)) <= 1e-6 * np.max(np.abs(J))

    def gradient(y):
        g = covgame.evaluate(sc, y[: 2 * sc.M].reshape(-1, 2), y[2 * sc.M:].reshape(-1, 2))
        return np.concatenate([g["grad_H_p"].ravel(), g["grad_H_s"].ravel()])

    Hx = covgame.hessian(sc, x)
    fd = np.empty((n, n))
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        fd[:, k] = (gradient(x + e) - gradient(x - e)) / (2 * h)
    assert np.max(np.abs(Hx - fd)) <= 1e-6 * np.max(np.abs(Hx))
    np.testing.assert_allclose(Hx, Hx.T, rtol=0, atol=1e-12 * np.max(np.abs(Hx)))


def test_errors_are_python_exceptions_with_the_message(tmp_path):
    with pytest.raises(ValueError, match="no_such_file.toml"):
        covgame.load_scenario(tmp_path / "no_such_file.toml")
    sc = covgame.load_scenario(EXAMPLES / "paper_3v3_gamma3.toml")
    with pytest.raises(ValueError, match="agents.gain"):
        sc.with_({"agents.gain": -1})
    with pytest.raises(ValueError, match="shape"):
        covgame.evaluate(sc, P=np.zeros((3, 3)))
    with pytest.raises(ValueError, match="entries"):
        covgame.field(sc, np.zeros(5))
    with pytest.raises(ValueError):  # two coincident agents: no partition
        covgame.evaluate(sc, P=np.array([[10.0, 10.0], [10.0, 10.0], [50.0, 50.0]]))
    with pytest.raises(ValueError, match="adversaries"):
        covgame.evaluate(sc, S=np.zeros((2, 2)))
    with pytest.raises(TypeError):
        covgame.Scenario()
    with pytest.raises(ValueError):
        covgame.reduced(1.0, -1.0, 0.5)


def test_ctrl_c_interrupts_simulate_and_the_interpreter_stays_usable():
    # t_end 2e4 runs ~20 s uninterrupted, so a missed signal fails the time
    # bound below instead of hanging the suite.
    sc = covgame.load_scenario(EXAMPLES / "paper_3v3_gamma1.toml").with_(
        {"simulation.t_end": 2e4, "simulation.converge_tol": 0})
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        covgame.simulate(sc, detect_cycles=False)
    # Within a second of the signal (poll every 0.05 s plus one step).
    assert time.monotonic() - started < 1.5
    assert covgame.evaluate(sc)["H"] > 0


def test_array_shapes_and_dtypes():
    sc = covgame.load_scenario(EXAMPLES / "paper_3v3_gamma3.toml").with_({"simulation.t_end": 5})
    run = covgame.simulate(sc)
    T = run["t"].shape[0]
    assert run["P"].shape == (T, 3, 2) and run["S"].shape == (T, 3, 2)
    assert run["H"].shape == (T,) and run["lyapunov_ratio"].shape == (T,)
    for key in ("t", "P", "S", "H"):
        assert run[key].dtype == np.float64 and run[key].flags.c_contiguous
    game = covgame.evaluate(sc)
    assert game["masses"].shape == (3,) and game["centroids"].shape == (3, 2)
    assert game.H == game["H"] and set(game.to_dict()) == set(game.keys())
    with pytest.raises(KeyError):
        game["no_such_field"]
    assert len(game["cells"]) == 3 and all(c.shape[1] == 2 for c in game["cells"])
    assert covgame.jacobian(sc, _flat(sc)).shape == (12, 12)


def test_reduced_game_closed_forms():
    r = covgame.reduced(-1.0, 1.0, 0.5, 1.0, 1.0)
    assert r["epsilon"] == 2.0
    assert r["gamma_hopf"] == pytest.approx(r["mu4"] / r["mu2"] - 1, rel=1e-15)
    assert 1.36 < covgame.EPSILON_CRITICAL < 1.38
    e = covgame.reduced_evaluate(-1.0, 1.0, 0.5, 1.0, 1.0, 0.0, 0.0)
    np.testing.assert_allclose(e["jacobian"], r["jacobian"], rtol=1e-12, atol=1e-15)


def test_reduced_bifurcate_equals_cli_csvs(tmp_path):
    cli("bifurcate", "--reduced", "--interval", "-1", "1", "--sigma", "0.5", "--gamma", "0.3:2",
        "--points", "40", "--cycle-steps", "6", "--no-plots", "--out", str(tmp_path))
    d = covgame.reduced_bifurcate((-1.0, 1.0), 0.5, (0.3, 2.0), points=40, cycle_steps=6)
    assert set(d["csv"]) == {p.name for p in tmp_path.glob("*.csv")}
    for name, text in d["csv"].items():
        assert text == (tmp_path / name).read_text(), name
    # One Hopf point, at the closed form mu4/mu2 - 1 (TOMS 748 to ~1e-16).
    assert len(d["hopf_points"]) == 1
    assert d["hopf_points"][0]["gamma"] == pytest.approx(d["gamma_hopf_closed_form"], rel=1e-12)
    branch = d["equilibrium_branch"]
    assert branch["eigenvalues"].shape == (40, 2) and branch["eigenvalues"].dtype == complex
    # Unstable below gamma_H (the adversaries dominate), stable above it.
    gamma_h = d["hopf_points"][0]["gamma"]
    assert np.all(branch["unstable"][branch["gamma"] < gamma_h * 0.999] == 2)
    assert np.all(branch["unstable"][branch["gamma"] > gamma_h * 1.001] == 0)
    cycle = d["cycle_branches"][0]
    assert cycle["amplitude"].shape == (len(cycle["gamma"]), 2)
    assert np.all(cycle["H_min"] <= cycle["H_max"])
    with pytest.raises(ValueError, match="sigma"):
        covgame.reduced_bifurcate((-1.0, 1.0), -0.5, (0.3, 2.0))
    with pytest.raises(ValueError, match="gamma"):
        covgame.reduced_bifurcate((-1.0, 1.0), 0.5, (2.0, 0.3))


def test_no_reference_leak_over_many_evaluations():
    sc = covgame.load_scenario(EXAMPLES / "paper_3v3_gamma3.toml")
    for _ in range(2000):  # warm-up: allocator pools, caches
        covgame.evaluate(sc)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB
    for _ in range(100_000):
        covgame.evaluate(sc)
    grown = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    # One result dict is ~10 KiB; a leak of any part of it per call would
    # grow by > 100 MB over 1e5 calls. 16 MiB bounds allocator noise.
    assert grown < 16 * 1024, f"RSS grew by {grown} KiB"


def test_sweep_equals_cli_results(tmp_path):
    path = ROOT / "tests" / "data" / "sweep_small.toml"
    cli("sweep", str(path), "--out", str(tmp_path / "cli"), "--quiet")
    result = covgame.sweep(path, tmp_path / "py")
    assert (tmp_path / "py" / "results.csv").read_text() == (tmp_path / "cli" / "results.csv").read_text()
    assert result["completed"] == result["total"] == len(result["columns"]["index"])
    assert result["columns"]["t_final"].dtype == np.float64
