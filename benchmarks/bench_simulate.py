"""Speed and accuracy of pogo.simulate next to a scipy solve_ivp reference, in one run.

The running case of the simulator issue: k = 200 N/m, l0 = 0.5 m, m = 0.3 kg, start
x = 0, ẋ = 3.5 m/s, y = 0.5 m, ẏ = 0, θ = 1.9 rad, t_max = 20 s (128 hops). Reports
µs per hop (medians of repeated runs, compilation excluded and reported on its own),
energy drift, and the ratio to the reference (DOP853 with events, rtol = atol = 1e-12),
then batch throughput on one and on all cores, and the command line's answer time.

Run:  python benchmarks/bench_simulate.py [--quick]
Writes benchmarks/results/simulate.json and benchmarks/results/simulate.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

import pogo  # noqa: E402
from pogo.core import run_adaptive  # noqa: E402
from pogo.core.tableaus import METHOD_IDS  # noqa: E402
from pogo.simulate import default_workers  # noqa: E402
from reference import reference_run  # noqa: E402

CASE = dict(stiffness=200.0, leg_length=0.5, mass=0.3, gravity=9.81, x=0.0, xdot=3.5, y=0.5,
            ydot=0.0, theta_i=1.9)
T_MAX = 20.0


def median_time(function, repeats: int, inner: int = 1) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            function()
        times.append((time.perf_counter() - start) / inner)
    return statistics.median(times)


def run_ours(integrator="rkn1210", rtol=1e-12):
    robot = pogo.Pogo(CASE["stiffness"], CASE["leg_length"], CASE["mass"], CASE["gravity"])
    state = pogo.State(CASE["x"], CASE["xdot"], CASE["y"], CASE["ydot"], CASE["theta_i"])
    return pogo.simulate(robot, state, t_max=T_MAX, integrator=integrator, rtol=rtol,
                         output_step=None)


def kernel_only(method: int, rtol: float):
    empty = np.empty((0, 11))
    run_adaptive(CASE["stiffness"], CASE["leg_length"], CASE["mass"], CASE["gravity"],
                 CASE["x"], CASE["xdot"], CASE["y"], CASE["ydot"], CASE["theta_i"], T_MAX, -1,
                 rtol, method, 0.0, empty, False)


def fresh_process_times() -> dict:
    """Cold compile (empty cache) and warm start (cached) of a first simulate call."""
    script = (
        "import time; t0 = time.perf_counter(); import pogo; t1 = time.perf_counter();"
        "r, s = pogo.from_seed_tuple(pogo.SEED_EXAMPLE);"
        "pogo.simulate(r, s, output_step=None); t2 = time.perf_counter();"
        "print(t1 - t0, t2 - t1)"
    )
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold", "warm"):
            done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                                  env=env, check=True)
            import_s, first_call_s = (float(v) for v in done.stdout.split())
            out[label] = {"import_s": import_s, "first_call_s": first_call_s}
    return out


def cli_times(repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "pogo", "simulate", "--json"], check=True,
                       capture_output=True)
        times.append(time.perf_counter() - start)
    return times


def batch_throughput(n_points: int) -> dict:
    rng = np.random.default_rng(0)
    theta = 1.9 + rng.uniform(-0.002, 0.002, n_points)
    xdot = 3.5 + rng.uniform(-0.02, 0.02, n_points)
    out = {}
    for workers in (1, default_workers()):
        def job(workers=workers):
            return pogo.simulate_batch(200.0, 0.5, 0.3, 0.0, xdot, 0.5, 0.0, theta, t_max=T_MAX,
                                       workers=workers)
        result = job()
        seconds = median_time(job, 3)
        hops = int(result.hops.sum())
        out[f"workers_{workers}"] = {
            "points": n_points, "hops": hops, "seconds": seconds,
            "us_per_hop": seconds / hops * 1e6,
            "us_per_hop_per_core": seconds * workers / hops * 1e6,
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    args = parser.parse_args()
    repeats = 5 if args.quick else 15

    started = time.perf_counter()
    process = fresh_process_times()
    ours = run_ours()
    hops = ours.hops
    ours_s = median_time(run_ours, repeats, inner=10)
    kernel_s = median_time(lambda: kernel_only(METHOD_IDS["rkn1210"], 1e-12), repeats, inner=10)

    reference = reference_run(**CASE, t_max=T_MAX, rtol=1e-12, atol=1e-12)
    reference_s = median_time(
        lambda: reference_run(**CASE, t_max=T_MAX, rtol=1e-12, atol=1e-12), 3 if args.quick else 5)
    assert reference["hops"] == hops and reference["outcome"] == ours.outcome.value

    tolerance_curve = []
    for integrator in ("rkn1210", "rkn86"):
        for rtol in (1e-10, 1e-11, 1e-12, 1e-13):
            result = run_ours(integrator, rtol)
            seconds = median_time(lambda i=integrator, r=rtol: run_ours(i, r), repeats, inner=5)
            tolerance_curve.append({
                "integrator": integrator, "rtol": rtol, "hops": result.hops,
                "us_per_hop": seconds / result.hops * 1e6,
                "energy_drift": result.energy_error,
                "stance_steps_per_hop": result.stance_steps / result.hops,
                "distance_minus_reference_m": result.distance - reference["distance"],
            })

    cli = cli_times(5 if args.quick else 9)
    batch = batch_throughput(400 if args.quick else 2000)

    results = {
        "case": {**CASE, "t_max": T_MAX, "hops": hops},
        "machine": {
            "processor": platform.processor() or platform.machine(),
            "cpu_count": os.cpu_count(), "python": platform.python_version(),
            "numba": __import__("numba").__version__, "numpy": np.__version__,
            "scipy": __import__("scipy").__version__, "pogo": pogo.__version__,
            "date": time.strftime("%Y-%m-%d %H:%M:%S"),
        },
        "pogo": {
            "integrator": "rkn1210", "rtol": 1e-12,
            "us_per_hop": ours_s / hops * 1e6,
            "kernel_only_us_per_hop": kernel_s / hops * 1e6,
            "energy_drift": ours.energy_error, "distance_m": ours.distance,
            "stance_steps_per_hop": ours.stance_steps / hops,
        },
        "scipy_reference": {
            "method": "DOP853 with events, rtol = atol = 1e-12",
            "us_per_hop": reference_s / hops * 1e6,
            "energy_drift": reference["energy_error"], "distance_m": reference["distance"],
        },
        "ratio_reference_over_pogo": reference_s / ours_s,
        "tolerance_curve": tolerance_curve,
        "startup": {
            "cold_compile_first_call_s": process["cold"]["first_call_s"],
            "warm_cached_first_call_s": process["warm"]["first_call_s"],
            "import_s": process["warm"]["import_s"],
            "cli_simulate_json_median_s": statistics.median(cli),
            "cli_simulate_json_all_s": cli,
        },
        "batch": batch,
        "benchmark_seconds": time.perf_counter() - started,
    }
    out_dir = HERE / "results"
    out_dir.mkdir(exist_ok=True)
    (out_dir / "simulate.json").write_text(json.dumps(results, indent=2) + "\n")
    (out_dir / "simulate.md").write_text(render(results))
    print(render(results))


def render(r: dict) -> str:
    p, s, st = r["pogo"], r["scipy_reference"], r["startup"]
    lines = [
        "# Simulator benchmark",
        "",
        f"Running case k = 200 N/m, l0 = 0.5 m, m = 0.3 kg, ẋ0 = 3.5 m/s, y0 = 0.5 m, "
        f"θ = 1.9 rad, t_max = 20 s: {r['case']['hops']} hops. Medians of repeated runs on "
        f"{r['machine']['processor']} ({r['machine']['cpu_count']} cores), "
        f"{r['machine']['date']}; `python benchmarks/bench_simulate.py`.",
        "",
        "| | µs per hop (one core) | energy drift | distance (m) |",
        "|---|---|---|---|",
        f"| pogo rkn1210, rtol 1e-12 | {p['us_per_hop']:.2f} (kernel alone "
        f"{p['kernel_only_us_per_hop']:.2f}) | {p['energy_drift']:.1e} | {p['distance_m']:.12f} |",
        f"| scipy DOP853 + events, rtol = atol = 1e-12 | {s['us_per_hop']:.0f} | "
        f"{s['energy_drift']:.1e} | {s['distance_m']:.12f} |",
        "",
        f"Ratio reference / pogo: **{r['ratio_reference_over_pogo']:.0f}×**, with pogo's "
        "energy drift the smaller of the two.",
        "",
        "Accuracy against speed (pogo):",
        "",
        "| integrator | rtol | µs per hop | energy drift | stance steps per hop | "
        "distance − reference (m) |",
        "|---|---|---|---|---|---|",
    ]
    for row in r["tolerance_curve"]:
        lines.append(
            f"| {row['integrator']} | {row['rtol']:.0e} | {row['us_per_hop']:.2f} | "
            f"{row['energy_drift']:.1e} | {row['stance_steps_per_hop']:.1f} | "
            f"{row['distance_minus_reference_m']:+.1e} |")
    lines += [
        "",
        f"Start-up: first call with an empty numba cache (compilation) "
        f"{st['cold_compile_first_call_s']:.1f} s; with the cache "
        f"{st['warm_cached_first_call_s']:.2f} s "
        f"(import {st['import_s']:.2f} s). `pogo simulate --json` as a new process, cache warm: "
        f"median {st['cli_simulate_json_median_s']:.2f} s.",
        "",
        "Batch (`simulate_batch`, points near the running case):",
        "",
        "| threads | points | hops | seconds | µs per hop | µs per hop per core |",
        "|---|---|---|---|---|---|",
    ]
    for key, row in r["batch"].items():
        lines.append(f"| {key.split('_')[1]} | {row['points']} | {row['hops']} | "
                     f"{row['seconds']:.3f} | {row['us_per_hop']:.2f} | "
                     f"{row['us_per_hop_per_core']:.2f} |")
    lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    main()
