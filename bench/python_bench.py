"""Python door against the C++ call, side by side in one process.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py

Prints the median seconds per call of covgame.evaluate / covgame.simulate on
the paper's 3-vs-3 state and of the same library call timed in C++ inside the
module, and their ratio (targets: evaluate <= 2x, simulate <= 1.1x).
"""
import pathlib
import statistics
import time

import covgame
from covgame import _covgame

ROOT = pathlib.Path(__file__).resolve().parents[1]
ROUNDS = 7


def median_seconds(call, repeats):
    samples = []
    for _ in range(ROUNDS):
        start = time.perf_counter()
        for _ in range(repeats):
            call()
        samples.append((time.perf_counter() - start) / repeats)
    return statistics.median(samples)


def main():
    sc = covgame.load_scenario(ROOT / "examples" / "paper_3v3_gamma3.toml")
    repeats = 2000
    rows = []
    py_samples, cpp_samples = [], []
    for _ in range(ROUNDS):  # alternating rounds: load changes hit both sides
        py_samples.append(median_seconds(lambda: covgame.evaluate(sc), repeats))
        cpp_samples.append(_covgame._cpp_seconds_per_evaluate(sc._core, repeats, 1))
    py_eval, cpp_eval = statistics.median(py_samples), statistics.median(cpp_samples)
    rows.append(("evaluate 3v3", py_eval, cpp_eval))
    # Alternating pairs: a load change on the shared machine hits both sides.
    run_sc = sc.with_({"simulation.t_end": 300})
    py_times, cpp_times = [], []
    for _ in range(3 * ROUNDS):
        start = time.perf_counter()
        covgame.simulate(run_sc)
        py_times.append(time.perf_counter() - start)
        cpp_times.append(_covgame._cpp_seconds_per_simulate(run_sc._core, 1))
    py_sim, cpp_sim = statistics.median(py_times), statistics.median(cpp_times)
    rows.append(("simulate 3v3 gamma=3, t_end 300", py_sim, cpp_sim))
    print(f"{'case':34s} {'Python':>12s} {'C++':>12s} {'ratio':>7s}")
    for name, py, cpp in rows:
        print(f"{name:34s} {py * 1e6:10.1f}us {cpp * 1e6:10.1f}us {py / cpp:7.2f}")


if __name__ == "__main__":
    main()
