"""Delayed information from Python: the characteristic roots, the delay scan
and the (gamma, tau) chart against the CLI (bit for bit), the roots against
the characteristic equation, the 1-D closed forms against the generator
method, the delayed simulation against the CLI, and Ctrl-C."""
import os
import pathlib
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
PAPER_3V3 = EXAMPLES / "paper_3v3_gamma3.toml"


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run([CLI, *args], capture_output=True, text=True, check=check)


@pytest.fixture(scope="module")
def scan():
    """The 3-vs-3 equilibrium at gamma = 3 and its roots over tau in [0, 2]."""
    return covgame.delay_scan(covgame.load_scenario(PAPER_3V3), tau=(0.0, 2.0), points=9)


def delta(blocks, tau_p, tau_s, lam):
    """Delta(lambda) = lambda I - A0 - Ap e^(-lambda tau_p) - As e^(-lambda tau_s), in numpy."""
    A0, Ap, As = blocks
    return lam * np.eye(A0.shape[0]) - A0 - Ap * np.exp(-lam * tau_p) - As * np.exp(-lam * tau_s)


def test_delay_scan_equals_cli_delay_loci(tmp_path, scan):
    # The CLI's own gamma scan (20 points) differs from the package's; the
    # equilibrium, and so the file, must not depend on it.
    cli("analyze", str(PAPER_3V3), "--out", str(tmp_path), "-q", "--gamma-points", "20",
        "--delay-range", "0:2", "--delay-points", "9")
    assert scan["csv"] == (tmp_path / "delay_loci.csv").read_text()
    T = len(scan["tau"])
    assert T == 9 and scan["roots"].shape == (T, scan["root_count"].max())
    assert scan["roots"].dtype == complex and scan["tau"].dtype == np.float64
    np.testing.assert_array_equal(scan["tau"], np.linspace(0.0, 2.0, 9))
    rows = np.loadtxt(tmp_path / "delay_loci.csv", delimiter=",", skiprows=1)
    first = rows[rows[:, 1] == 0]
    np.testing.assert_array_equal(first[:, 2], scan["roots"][:, 0].real)


def test_delay_boundary_equals_cli_csv(tmp_path):
    # The continued boundary (trace_refine) against `covgame delay-chart
    # --trace-refine`: delay_boundary.csv byte for byte, and the scan's points
    # on it. gamma in [1.5, 3.5] holds the corner near 2.83 (two branches).
    cli("delay-chart", str(PAPER_3V3), "--gamma", "1.5:3.5", "--tau", "0:1.2", "--gamma-points",
        "3", "--tau-points", "7", "--trace-refine", "4", "--out", str(tmp_path), check=False)
    chart = covgame.delay_chart(covgame.load_scenario(PAPER_3V3), gamma=(1.5, 3.5), tau=(0.0, 1.2),
                                gamma_points=3, tau_points=7, trace_refine=4)
    boundary = chart["boundary"]
    assert boundary["csv"] == (tmp_path / "delay_boundary.csv").read_text()
    assert chart["csv"] == (tmp_path / "delay_chart.csv").read_text()
    assert boundary["gamma"].shape == (9,) and boundary["branches"] == 2
    assert set(boundary["branch"].tolist()) == {0, 1}
    # The scan's bisected crossings lie on the continued boundary (1e-10 (1 + tau)
    # bisection over a crossing speed of order 1).
    for g, tau in zip(chart["gamma"], chart["critical_tau"]):
        k = int(np.flatnonzero(boundary["gamma"] == g)[0])
        assert abs(boundary["critical_tau"][k] - tau) < 1e-8
    with pytest.raises(ValueError, match="trace_refine"):
        covgame.delay_chart(covgame.load_scenario(PAPER_3V3), gamma=(1.5, 3.5), tau=(0.0, 1.2),
                            trace_refine=0)
    assert "boundary" not in covgame.delay_chart(covgame.load_scenario(PAPER_3V3),
                                                 gamma=(1.5, 3.5), tau=(0.0, 1.2), gamma_points=2,
                                                 tau_points=2)


@pytest.mark.parametrize("path,gamma,tau", [
    # gamma = 1 < gamma_H ~ 1.146: unstable without delay ("0"); gamma = 1.2:
    # a critical delay ~ 0.05 inside [0, 0.1] (a bisection).
    (PAPER_3V3, (1.0, 1.2), (0.0, 0.1)),
    # The 3-vs-1 local Nash equilibrium: stable over the range ("inf").
    (EXAMPLES / "paper_3v1_sigma60.toml", (1.2, 5.0), (0.0, 2.0)),
], ids=["3v3", "3v1"])
def test_delay_chart_equals_cli_csv(tmp_path, path, gamma, tau):
    # The figure needs gnuplot; delay_chart.csv is written before it either way.
    cli("delay-chart", str(path), "--gamma", f"{gamma[0]}:{gamma[1]}", "--tau",
        f"{tau[0]:g}:{tau[1]}", "--gamma-points", "2", "--tau-points", "2", "--out", str(tmp_path),
        check=False)
    chart = covgame.delay_chart(covgame.load_scenario(path), gamma=gamma, tau=tau, gamma_points=2,
                                tau_points=2)
    assert chart["csv"] == (tmp_path / "delay_chart.csv").read_text()
    for key in ("gamma", "re_without_delay", "critical_tau", "omega"):
        assert chart[key].shape == (2,) and chart[key].dtype == np.float64
    np.testing.assert_array_equal(chart["gamma"], gamma)
    rows = (tmp_path / "delay_chart.csv").read_text().splitlines()[1:]
    np.testing.assert_array_equal([float(r.split(",")[2]) for r in rows], chart["critical_tau"])
    if path == PAPER_3V3:
        assert chart["re_without_delay"][0] > 0 and chart["critical_tau"][0] == 0
        assert 0 < chart["critical_tau"][1] < 0.1 and chart["omega"][1] > 0
        # The critical root is on the imaginary axis (bisection to 1e-10 (1 + tau);
        # 1e-8 allows a slope d Re lambda / d tau of 100).
        x = np.concatenate([chart["P"].ravel(), chart["S"].ravel()])
        blocks = covgame.delay_blocks(covgame.load_scenario(path), x, gamma=1.2)
        root = covgame.characteristic_roots(blocks, chart["critical_tau"][1], 0.0)["roots"][0]
        assert abs(root.real) <= 1e-8 and root.imag == pytest.approx(chart["omega"][1], rel=1e-6)
    else:
        assert np.all(chart["re_without_delay"] < 0) and np.all(np.isinf(chart["critical_tau"]))
        assert np.all(np.isnan(chart["omega"]))


def test_roots_satisfy_the_characteristic_equation(scan):
    blocks = scan["blocks"]
    scale = 1.0 + sum(np.linalg.norm(A, 2) for A in blocks)
    for tau_p, tau_s in ((0.0, 0.0), (0.7, 0.0), (0.3, 0.4), (0.0, 1.5)):
        result = covgame.characteristic_roots(blocks, tau_p, tau_s)
        assert result["roots"].size >= 2 and np.all(result["converged"])
        assert np.all(result["roots"].imag >= 0)
        assert np.all(np.diff(result["roots"].real) <= 0)  # by decreasing real part
        for lam in result["roots"]:
            # Newton stops at a relative step 1e-12 (1 + |lambda|), so the
            # smallest singular value of Delta(lambda), whose derivative in
            # lambda is bounded by 1 + tau ||A||, is below ~1e-12 of the
            # scale; 1e-10 leaves a 100x margin.
            sigma_min = np.linalg.svd(delta(blocks, tau_p, tau_s, lam), compute_uv=False)[-1]
            assert sigma_min <= 1e-10 * scale * (1 + abs(lam)), (tau_p, tau_s, lam)


def test_roots_depend_on_the_total_delay_only_and_start_at_the_eigenvalues(scan):
    blocks = scan["blocks"]
    a = covgame.characteristic_roots(blocks, 0.9, 0.0)["roots"]
    b = covgame.characteristic_roots(blocks, 0.4, 0.5)["roots"]
    n = min(a.size, b.size)
    # Both are Newton-refined roots of the same det Delta (Schur complement,
    # docs/derivations.md): equal to the Newton tolerance, 1e-12 (1 + |lambda|).
    np.testing.assert_allclose(b[:n], a[:n], rtol=0, atol=1e-10 * (1 + np.abs(a[:n]).max()))
    # tau = 0: the eigenvalues of J = A0 + Ap + As = df/dx at the equilibrium.
    sc = covgame.load_scenario(PAPER_3V3)
    x = np.concatenate([scan["P"].ravel(), scan["S"].ravel()])
    J = covgame.jacobian(sc, x)
    np.testing.assert_array_equal(sum(blocks), J)
    for A, B in zip(covgame.delay_blocks(sc, x), blocks):
        np.testing.assert_array_equal(A, B)
    # Which block reads which state late: Ap holds the agents' rows and the
    # adversaries' columns (tau_p), As the converse (tau_s).
    A0, Ap, As = blocks
    a = 2 * sc.M
    np.testing.assert_array_equal(Ap[:a, a:], J[:a, a:])
    np.testing.assert_array_equal(As[a:, :a], J[a:, :a])
    assert not Ap[a:, :].any() and not Ap[:, :a].any()
    assert not As[:a, :].any() and not As[:, a:].any()
    assert not A0[:a, a:].any() and not A0[a:, :a].any()
    eig = np.linalg.eigvals(J)
    eig = eig[eig.imag >= -1e-12]
    roots = covgame.characteristic_roots(blocks, 0.0, 0.0)["roots"]
    for lam in roots:
        assert np.min(np.abs(eig - lam)) <= 1e-10 * (1 + abs(lam))
    assert roots[0].real == pytest.approx(np.max(eig.real), abs=1e-10)


def test_determinant_equals_numpy_and_scan_crossings_are_on_the_axis(scan):
    blocks = scan["blocks"]
    for lam in (0.3 + 0.2j, -0.1 + 1.0j, 0.05j):
        d = covgame.characteristic_determinant(blocks, 0.6, 0.2, lam)
        ref = np.linalg.det(delta(blocks, 0.6, 0.2, lam))
        # LU in both, different pivoting order: a few ulps of the product of
        # the diagonal; 1e-12 relative.
        assert abs(d - ref) <= 1e-12 * abs(ref)
    for crossing in scan["crossings"]:
        # Bisection to 1e-10 (1 + tau): the rightmost root at the crossing
        # has Re ~ |d Re lambda / d tau| 1e-10; 1e-8 allows a slope of 100.
        roots = covgame.characteristic_roots(blocks, crossing["tau"], 0.0)["roots"]
        assert abs(roots[0].real) <= 1e-8
        assert roots[0].imag == pytest.approx(crossing["omega"], rel=1e-6, abs=1e-9)


def test_reduced_delay_closed_form_against_the_generator_method():
    a, b, sigma, k_s = -1.0, 1.0, 0.5, 1.0
    r0 = covgame.reduced(a, b, sigma, 1.0, k_s)
    k_p = 1.5 * r0["gamma_hopf"] * k_s  # stable without delay, with a crossing
    closed = covgame.reduced_delay(a, b, sigma, k_p, k_s, count=3)
    assert closed["stable_without_delay"] and closed["omega"] is not None
    omega, tau0 = closed["omega"], closed["tau"][0]
    assert closed["critical_delay"] == tau0 and np.all(np.diff(closed["tau"]) > 0)
    np.testing.assert_allclose(np.diff(closed["tau"]), 2 * np.pi / omega, rtol=1e-12)
    # Delta(i omega) = 0 at tau_0, to rounding of terms of size k_p k_s D.
    value, _ = covgame.reduced_characteristic(a, b, sigma, k_p, k_s, tau0, 1j * omega)
    assert abs(value) <= 1e-13 * k_p * k_s * closed["coupling"] * 10
    # The generator method on the split 1-D Jacobian (eqs. Jacobian1,
    # Jacobian2) at tau_0: the rightmost pair sits on the axis at i omega
    # (both to the Newton tolerance 1e-12 (1 + |lambda|); 1e-10 margin).
    J = covgame.reduced(a, b, sigma, k_p, k_s)["jacobian"]
    blocks = covgame.split_jacobian(J, 1)
    root = covgame.characteristic_roots(blocks, tau0, 0.0, count=4)["roots"][0]
    assert abs(root.real) <= 1e-10 and root.imag == pytest.approx(omega, abs=1e-10)
    # Just below / above tau_0: stable / unstable (every crossing destabilises).
    assert covgame.characteristic_roots(blocks, 0.99 * tau0, 0.0)["roots"][0].real < 0
    assert covgame.characteristic_roots(blocks, 1.01 * tau0, 0.0)["roots"][0].real > 0
    # The library's det Delta of the split blocks is the closed-form Delta.
    lam = 0.2 + 0.7j
    value, _ = covgame.reduced_characteristic(a, b, sigma, k_p, k_s, 0.8, lam)
    assert covgame.characteristic_determinant(blocks, 0.5, 0.3, lam) == pytest.approx(value, rel=1e-13)


def test_reduced_characteristic_derivative_matches_central_differences():
    a, b, sigma, k_p, k_s, tau = -1.0, 1.0, 0.5, 2.0, 1.0, 0.7
    h = 1e-5
    for lam in (0.1 + 0.3j, -0.4 + 1.2j, 0.8j):
        value, derivative = covgame.reduced_characteristic(a, b, sigma, k_p, k_s, tau, lam)
        f = lambda z: covgame.reduced_characteristic(a, b, sigma, k_p, k_s, tau, z)[0]
        # Delta is analytic: the real-direction difference is Delta'. Central
        # difference error h^2 |Delta'''| / 6 ~ 1e-10 (|Delta'''| = tau^3
        # k_p k_s D |e^(-lambda tau)| < 1), rounding eps |Delta| / h ~ 1e-11;
        # 1e-8 relative is a 100x margin.
        fd = (f(lam + h) - f(lam - h)) / (2 * h)
        assert abs(fd - derivative) <= 1e-8 * max(1.0, abs(derivative))


def test_delayed_simulate_equals_cli(tmp_path):
    sets = ["--set", "simulation.t_end=6", "--set", "agents.delay=0.4", "--set", "adversaries.delay=0.2"]
    cli("simulate", str(PAPER_3V3), "--out", str(tmp_path), "-q", *sets)
    sc = covgame.load_scenario(PAPER_3V3).with_(
        {"simulation.t_end": 6, "agents.delay": 0.4, "adversaries.delay": 0.2})
    assert sc.simulation["tau_p"] == 0.4 and sc.simulation["tau_s"] == 0.2
    run = covgame.simulate(sc)
    assert run["summary_json"].strip() == (tmp_path / "summary.json").read_text().strip()
    rows = np.loadtxt(tmp_path / "trajectory.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(rows[:, 3:9], run["P"].reshape(len(run["t"]), -1))
    # The delays act: the undelayed run leaves the same start differently.
    plain = covgame.simulate(sc.with_({"agents.delay": 0, "adversaries.delay": 0}))
    assert np.max(np.abs(plain["P"][-1] - run["P"][-1])) > 1e-6


def test_delay_errors_are_value_errors_with_the_message(scan):
    sc = covgame.load_scenario(PAPER_3V3)
    blocks = scan["blocks"]
    with pytest.raises(ValueError, match="tau_lo < tau_hi"):
        covgame.delay_scan(sc, tau=(2.0, 1.0))
    with pytest.raises(ValueError, match="tau"):
        covgame.delay_scan(sc, tau=(1.0,))
    with pytest.raises(ValueError, match="Ap"):
        covgame.characteristic_roots((blocks[0], np.zeros((2, 2)), blocks[2]), 0.1, 0.0)
    with pytest.raises(ValueError):
        covgame.characteristic_roots(blocks, -0.1, 0.0)
    with pytest.raises(ValueError, match="chebyshev_degree"):
        covgame.characteristic_roots(blocks, 0.1, 0.0, chebyshev_degree=1)
    with pytest.raises(ValueError, match="gamma"):
        covgame.delay_blocks(sc, gamma=-1.0)
    with pytest.raises(ValueError, match="gamma"):
        covgame.delay_chart(sc, gamma=(-1.0, 2.0), tau=(0.0, 1.0), gamma_points=2, tau_points=2)
    with pytest.raises(ValueError, match="count"):
        covgame.reduced_delay(-1.0, 1.0, 0.5, 1.0, 1.0, count=0)


def test_ctrl_c_interrupts_the_delay_chart_and_the_interpreter_stays_usable():
    sc = covgame.load_scenario(PAPER_3V3)
    # 20 x 6 grid without a crossing (the critical delay exceeds 0.5 for
    # gamma >= 3): ~8 s uninterrupted, so a missed signal fails the time bound
    # below instead of hanging the suite.
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        covgame.delay_chart(sc, gamma=(3.0, 5.0), tau=(0.0, 0.5), gamma_points=20, tau_points=6)
    # Within a second of the signal: a poll before every root computation,
    # each a few ms for 3-vs-3 (plus the equilibrium, found before the poll).
    assert time.monotonic() - started < 1.5
    assert covgame.evaluate(sc)["H"] > 0


@pytest.mark.parametrize("call", [
    lambda sc: covgame.delay_scan(sc, tau=(0.0, 1.0), points=2),
    lambda sc: covgame.delay_chart(sc, gamma=(1.15, 2.0), tau=(0.0, 1.0), gamma_points=2,
                                   tau_points=2),
], ids=["delay_scan", "delay_chart"])
def test_ctrl_c_interrupts_the_equilibrium_phase(call):
    # Just above the Hopf point gamma_H ~ 1.146 the spiral towards the
    # equilibrium is slow: the pre-simulation alone runs for several seconds
    # (~2.5 s to t = 3000 on a loaded 2-core machine; t_end = 6000 here), so
    # a signal that only the scan after it sees fails the time bound.
    sc = covgame.load_scenario(PAPER_3V3).with_({"agents.gain": 1.15, "simulation.t_end": 6000})
    fired = []

    def interrupt():
        fired.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.2, interrupt)
    started = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        call(sc)
    # Within 1.5 s: the pre-simulation polls after every step and Newton
    # before every step and line-search trial (ms each), at most every 0.05 s.
    assert time.monotonic() - started < 1.5
    # The timer thread ran on time: the equilibrium phase does not hold the GIL.
    assert fired and fired[0] - started < 0.2 + 0.3
    assert covgame.evaluate(sc)["H"] > 0


def test_simulate_continues_from_a_history(tmp_path):
    # A delayed run to 6 at once, against a run to 3 continued for 3 more from
    # its samples (every 0.1; the interpolant's bound h^3 M3 / 12 +
    # h^4 M4 / 384 with M3 ~ 3.2, M4 ~ 2.4 is 2.7e-4) and from its run
    # directory through the CLI (path.csv, closer): the same final states,
    # and the library's answer equals the CLI's for the same history file.
    sets = {"agents.delay": 0.5, "adversaries.delay": 0.3, "simulation.rtol": 1e-10,
            "simulation.atol": 1e-10, "simulation.output_dt": 0.1}
    sc = covgame.load_scenario(PAPER_3V3).with_({**sets, "simulation.t_end": 3.0})
    straight = covgame.simulate(
        sc.with_({"simulation.t_end": 6.0}), detect_cycles=False)
    first = covgame.simulate(sc, detect_cycles=False)
    K = first["t"].shape[0]
    states = np.concatenate([first["P"].reshape(K, -1), first["S"].reshape(K, -1)], axis=1)
    continued = covgame.simulate(sc, detect_cycles=False, history=(first["t"], states))
    same = covgame.simulate(sc, detect_cycles=False, history=first)
    assert np.array_equal(continued["P"], same["P"])
    # The run starts at the history's last state, exactly.
    assert np.array_equal(continued["P"][0], first["P"][-1])
    assert np.array_equal(continued["S"][0], first["S"][-1])
    gap = max(np.abs(continued["P"][-1] - straight["P"][-1]).max(),
              np.abs(continued["S"][-1] - straight["S"][-1]).max())
    assert gap < 2.7e-4
    assert gap > 0.0
    # From a run directory: as `covgame simulate --history DIR`.
    run = tmp_path / "first"
    cli("simulate", str(PAPER_3V3), "--out", str(run), "-q", "--no-detect-cycles",
        *[a for k, v in {**sets, "simulation.t_end": 3.0}.items() for a in ("--set", f"{k}={v}")])
    cli("simulate", str(PAPER_3V3), "--out", str(tmp_path / "cont"), "-q", "--no-detect-cycles",
        "--history", str(run),
        *[a for k, v in {**sets, "simulation.t_end": 3.0}.items() for a in ("--set", f"{k}={v}")])
    from_dir = covgame.simulate(sc, detect_cycles=False, history=run)
    assert from_dir["summary_json"].strip() == (tmp_path / "cont" / "summary.json").read_text().strip()
    assert np.abs(from_dir["P"][-1] - straight["P"][-1]).max() < 1e-5
    # --at: start at t = 2 of the first run.
    later = covgame.simulate(sc.with_({"simulation.t_end": 1.0}), detect_cycles=False,
                             history=first, at=2.0)
    assert np.abs(later["P"][-1] - first["P"][-1]).max() < 1e-4


def test_simulate_refuses_bad_histories():
    sc = covgame.load_scenario(PAPER_3V3).with_(
        {"agents.delay": 0.5, "simulation.t_end": 1.0})
    first = covgame.simulate(sc, detect_cycles=False)
    with pytest.raises(ValueError, match="needs"):
        covgame.simulate(sc, history=first, at=0.2)
    K = first["t"].shape[0]
    states = np.concatenate([first["P"].reshape(K, -1), first["S"].reshape(K, -1)], axis=1)
    with pytest.raises(ValueError, match="12 columns"):
        covgame.simulate(sc, history=(first["t"], states[:, :10]))
    bad = states.copy()
    bad[1, 3] = np.nan
    with pytest.raises(ValueError, match="not finite"):
        covgame.simulate(sc, history=(first["t"], bad))
    with pytest.raises(ValueError, match="history and P, S"):
        covgame.simulate(sc, P=first["P"][0], history=first)
    with pytest.raises(ValueError, match="run directory|cannot open"):
        covgame.simulate(sc, history="/nonexistent/run")
