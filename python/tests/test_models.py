"""Per-member gains, speed limits, positions and the importance density from
Python: the keys go through the scenario parser, so the engine sees the same
game as the CLI."""
import json
import os
import pathlib
import subprocess

import numpy as np

import covgame

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
CLI = os.environ.get("COVGAME_CLI", str(ROOT / "build" / "bin" / "covgame"))


def test_gain_lists_from_arrays_and_overrides():
    square = [[0, 0], [150, 0], [150, 150], [0, 150]]
    agents = [[33, 17], [45, 35], [54, 10]]
    adversaries = [[100, 32], [45, 33], [69, 89]]
    sc = covgame.Scenario(domain=square, agents=agents, adversaries=adversaries,
                          sigma=20.0, k_p=[1.0, 2.0, 4.0], k_s=1.0)
    plain = sc.with_({"agents.gain": 1.0})
    u = covgame.evaluate(sc).velocity_p
    v = covgame.evaluate(plain).velocity_p
    # agent i moves with its own gain (rounding of k * b: a few ulps)
    np.testing.assert_allclose(u, v * np.array([[1.0], [2.0], [4.0]]), rtol=1e-14, atol=0)
    same = plain.with_({"agents.gain": [1, 2, 4]})
    np.testing.assert_array_equal(covgame.evaluate(same).velocity_p, u)


def test_new_keys_match_the_cli():
    path = EXAMPLES / "speed_limit_3v3_gamma1.toml"
    overrides = {"agents.positions": [[30.0, 20.0], [50.0, 40.0], [60.0, 15.0]],
                 "importance.uniform": 1e-5}
    sc = covgame.load_scenario(path, overrides)
    args = ["eval", str(path), "--set", "agents.positions=[[30.0, 20.0], [50.0, 40.0], [60.0, 15.0]]",
            "--set", "importance.uniform=1e-05"]
    expected = subprocess.run([CLI, *args], capture_output=True, text=True, check=True).stdout
    got = covgame.evaluate(sc)
    assert got["json"].strip() == expected.strip()
    speeds = np.hypot(got.velocity_p[:, 0], got.velocity_p[:, 1])
    assert np.all(speeds <= 4.0 * (1 + 1e-15))
    assert json.loads(expected)["agents"][0]["position"] == [30.0, 20.0]


def test_eval_json_describes_the_covariances_evaluated():
    path = EXAMPLES / "anisotropic_3v3.toml"
    # One matrix for the second adversary changed by --set: the output must
    # carry the covariances the engine used, not the file's.
    cov = "[[[1600.0, 0.0], [0.0, 100.0]], [[900.0, 0.0], [0.0, 400.0]], [[475.0, -649.5190528383290], [-649.5190528383290, 1225.0]]]"
    expected = subprocess.run([CLI, "eval", str(path), "--set", f"adversaries.covariance={cov}"],
                              capture_output=True, text=True, check=True).stdout
    sc = covgame.load_scenario(path, {"adversaries.covariance": json.loads(cov)})
    assert covgame.evaluate(sc)["json"].strip() == expected.strip()
    adversaries = json.loads(expected)["adversaries"]
    assert sc.covariance.shape == (3, 2, 2)
    np.testing.assert_array_equal([a["covariance"] for a in adversaries], sc.covariance)
    assert adversaries[1]["covariance"] == [[900.0, 0.0], [0.0, 400.0]]
    # The rest of the object is unchanged: the other keys as without covariances.
    assert set(adversaries[0]) == {"position", "centroid", "weighted_mass", "velocity", "covariance"}
    # Isotropic adversaries: no covariance key (sigma_j^2 I is the scenario's sigma).
    plain = json.loads(covgame.evaluate(covgame.load_scenario(EXAMPLES / "paper_3v3_gamma3.toml"))["json"])
    assert all("covariance" not in a for a in plain["adversaries"])
    assert covgame.load_scenario(EXAMPLES / "paper_3v3_gamma3.toml").covariance is None


def test_state_outputs_describe_the_covariances_and_start_only_their_game(tmp_path):
    path = EXAMPLES / "anisotropic_3v3.toml"
    sc = covgame.load_scenario(path, {"simulation.t_end": 5})
    run = covgame.simulate(sc)
    cli_run = tmp_path / "run"
    subprocess.run([CLI, "simulate", str(path), "--out", str(cli_run), "-q", "--set",
                    "simulation.t_end=5"], check=True)
    assert run["summary_json"].strip() == (cli_run / "summary.json").read_text().strip()
    final = json.loads(run["summary_json"])["final"]
    np.testing.assert_array_equal([a["covariance"] for a in final["adversaries"]], sc.covariance)
    # analyze: the equilibrium object is the one analysis.json holds, with
    # each adversary's covariance (Newton from the run's final state).
    cli_analysis = tmp_path / "analysis"
    subprocess.run([CLI, "analyze", str(path), "--out", str(cli_analysis), "-q", "--gamma-points",
                    "4", "--from-state", str(cli_run / "summary.json")], check=True)
    expected = json.loads((cli_analysis / "analysis.json").read_text())["equilibrium"]
    P = np.array([a["position"] for a in final["agents"]])
    S = np.array([a["position"] for a in final["adversaries"]])
    got = covgame.analyze(sc, P=P, S=S, gamma_points=4)
    assert got["newton_status"] == "converged"
    assert json.loads(got["json"])["equilibrium"] == expected
    np.testing.assert_array_equal([a["covariance"] for a in expected["adversaries"]], sc.covariance)
    # The CLI refuses that state in a game with another covariance.
    other = subprocess.run([CLI, "simulate", str(path), "--out", str(tmp_path / "never"), "-q",
                            "--set", "adversaries.covariance=[[400, 0], [0, 400]]", "--from-state",
                            str(cli_analysis / "analysis.json")], capture_output=True, text=True)
    assert other.returncode == 2 and len(other.stderr.splitlines()) == 1
    assert "equilibrium.adversaries[0].covariance" in other.stderr and "adversary 1" in other.stderr
