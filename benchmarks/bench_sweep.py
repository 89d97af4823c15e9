"""Sweep throughput next to the scipy reference, and a million points streamed to Zarr.

1. A 100 × 100 sweep of leg length × spring constant at the running speed of
   ``pogo reproduce`` (the seed's robot and start, ẋ = 5.3 m/s, t_max = 10 s),
   on one thread and on all cores: µs per hop per core. The scipy reference
   (tests/reference.py, DOP853 with events, rtol = atol = 1e-12) runs a random
   sample of the same points, for the ratio.
2. 10^6 points (1000 × 1000, same study) streamed to a Zarr store on all cores:
   wall time, and peak memory next to a 10^5-point run, each in a fresh process,
   to show that memory does not grow with the number of points.

Run:  python benchmarks/bench_sweep.py [--quick]
Writes benchmarks/results/sweep.json and benchmarks/results/sweep.md.
"""

from __future__ import annotations

import argparse
import json
import os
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
from pogo.simulate import default_workers  # noqa: E402
from reference import reference_run  # noqa: E402

SPEED = 5.3
T_MAX = 10.0
ROBOT = pogo.Pogo(200.0, 0.5, 0.3)
STATE = pogo.State(x=0.0, xdot=SPEED, y=0.5, ydot=-0.3, theta=2.0)

STREAM_SCRIPT = """
import resource, sys, time
import numpy as np, pogo
n, store = int(sys.argv[1]), sys.argv[2]
robot = pogo.Pogo(200.0, 0.5, 0.3)
state = pogo.State(x=0.0, xdot={speed}, y=0.5, ydot=-0.3, theta=2.0)
grid = {{"leg_length": np.linspace(0.1, 0.55, n), "stiffness": np.linspace(50, 1000, n)}}
pogo.sweep(robot, state, {{"theta": [2.0]}}, t_max=0.1)  # load the kernels first
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
start = time.perf_counter()
ds = pogo.sweep(robot, state, grid, t_max={t_max}, store=store)
seconds = time.perf_counter() - start
hops = int(ds["hops"].sum().compute())
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(seconds, hops, before, peak)
"""


def grid(n: int) -> dict[str, np.ndarray]:
    return {"leg_length": np.linspace(0.1, 0.55, n), "stiffness": np.linspace(50.0, 1000.0, n)}


def timed_sweeps(worker_counts: tuple[int, ...], n: int, repeats: int):
    """Seconds per sweep for each worker count, interleaved so that noise hits all alike."""
    times: dict[int, list[float]] = {w: [] for w in worker_counts}
    for workers in worker_counts:  # untimed: each thread's first call sets up its dispatch
        result = pogo.sweep(ROBOT, STATE, grid(n), t_max=T_MAX, workers=workers)
    for _ in range(repeats):
        for workers in worker_counts:
            start = time.perf_counter()
            result = pogo.sweep(ROBOT, STATE, grid(n), t_max=T_MAX, workers=workers)
            times[workers].append(time.perf_counter() - start)
    return times, result


def stream(n: int) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        store = Path(folder) / "million.zarr"
        script = STREAM_SCRIPT.format(speed=SPEED, t_max=T_MAX)
        done = subprocess.run([sys.executable, "-c", script, str(n), str(store)],
                              capture_output=True, text=True, check=True)
        seconds, hops, before, peak = done.stdout.split()
        size = sum(f.stat().st_size for f in store.rglob("*") if f.is_file())
    return {"points": n * n, "seconds": float(seconds), "hops": int(hops),
            "rss_before_sweep_mib": int(before) / 1024, "peak_rss_mib": int(peak) / 1024,
            "store_mib": size / 2**20}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller stream, fewer repeats")
    args = parser.parse_args()
    repeats = 3 if args.quick else 9
    started = time.perf_counter()
    pogo.sweep(ROBOT, STATE, {"theta": [2.0]}, t_max=0.1)  # compile or load the kernels

    cores = default_workers()
    times, result = timed_sweeps((1, cores), 100, repeats)
    one_s, all_s = statistics.median(times[1]), statistics.median(times[cores])
    hops = int(result["hops"].where(result["hops"] > 0, 0).sum())
    outcomes = {o.value: int((result["outcome"] == o.code).sum()) for o in pogo.Outcome}

    rng = np.random.default_rng(1)
    valid = np.argwhere(result["outcome"].values != pogo.Outcome.INVALID.code)
    sample = valid[rng.choice(len(valid), size=10 if args.quick else 30, replace=False)]
    ref_seconds = 0.0
    ref_hops = 0
    agree = 0
    for i, j in sample:
        length = float(result["leg_length"][i])
        k = float(result["stiffness"][j])
        start = time.perf_counter()
        ref = reference_run(k, length, 0.3, 9.81, 0.0, SPEED, 0.5, -0.3, 2.0, T_MAX)
        ref_seconds += time.perf_counter() - start
        ref_hops += ref["hops"]
        agree += (ref["outcome"] == pogo.Outcome.from_code(int(result["outcome"][i, j])).value
                  and ref["hops"] == int(result["hops"][i, j]))
    ref_us = ref_seconds / max(ref_hops, 1) * 1e6
    ours_us = one_s / hops * 1e6

    streams = [stream(316), stream(1000 if not args.quick else 500)]
    results = {
        "study": {"speed_m_s": SPEED, "t_max_s": T_MAX, "theta_rad": 2.0, "y0_m": 0.5,
                  "ydot0_m_s": -0.3, "leg_length_m": [0.1, 0.55], "stiffness_N_m": [50, 1000]},
        "grid_100x100": {
            "points": 10_000, "hops": hops, "outcomes": outcomes,
            "seconds_one_thread": one_s, f"seconds_{cores}_threads": all_s,
            "us_per_hop_per_core_one_thread": ours_us,
            f"us_per_hop_per_core_{cores}_threads": all_s * cores / hops * 1e6,
            "best_us_per_hop_per_core_one_thread": min(times[1]) / hops * 1e6,
            f"best_us_per_hop_per_core_{cores}_threads": min(times[cores]) * cores / hops * 1e6,
            "repeats": repeats,
            "seconds_all_runs": {str(w): t for w, t in times.items()},
            "speedup": one_s / all_s,
        },
        "scipy_reference_sample": {
            "points": len(sample), "hops": ref_hops, "us_per_hop": ref_us,
            "same_outcome_and_hops": agree, "ratio_reference_over_pogo": ref_us / ours_us,
        },
        "zarr_stream": streams,
        "cores": cores,
        "date": time.strftime("%Y-%m-%d %H:%M:%S"),
        "benchmark_seconds": time.perf_counter() - started,
    }
    out_dir = HERE / "results"
    out_dir.mkdir(exist_ok=True)
    (out_dir / "sweep.json").write_text(json.dumps(results, indent=2) + "\n")
    text = render(results)
    (out_dir / "sweep.md").write_text(text)
    print(text)


def render(r: dict) -> str:
    g, s = r["grid_100x100"], r["scipy_reference_sample"]
    cores = r["cores"]
    lines = [
        "# Sweep benchmark",
        "",
        f"Leg length 0.1–0.55 m × spring constant 50–1000 N/m, the seed's robot and start at "
        f"ẋ = {r['study']['speed_m_s']} m/s, t_max = {r['study']['t_max_s']} s; {r['date']}, "
        f"{cores} cores; `python benchmarks/bench_sweep.py`. Medians (and best) of "
        f"{g['repeats']} runs, one-thread and all-core runs interleaved. Target: at most "
        "1 µs per hop per core.",
        "",
        "| 100 × 100 sweep | seconds | hops | µs per hop per core | best |",
        "|---|---|---|---|---|",
        f"| 1 thread | {g['seconds_one_thread']:.3f} | {g['hops']} | "
        f"{g['us_per_hop_per_core_one_thread']:.2f} | "
        f"{g['best_us_per_hop_per_core_one_thread']:.2f} |",
        f"| {cores} threads | {g[f'seconds_{cores}_threads']:.3f} | {g['hops']} | "
        f"{g[f'us_per_hop_per_core_{cores}_threads']:.2f} | "
        f"{g[f'best_us_per_hop_per_core_{cores}_threads']:.2f} |",
        "",
        f"Speed-up on {cores} cores: {g['speedup']:.2f}×. Outcomes: "
        + ", ".join(f"{k} {v}" for k, v in g["outcomes"].items() if v) + ".",
        "",
        f"scipy reference on {s['points']} random points of the same grid: "
        f"{s['us_per_hop']:.0f} µs per hop, {s['ratio_reference_over_pogo']:.0f}× pogo's; "
        f"{s['same_outcome_and_hops']} of {s['points']} with the same outcome and hop count.",
        "",
        "| streamed to Zarr | points | seconds | hops | peak memory (MiB) | memory before "
        "the sweep (MiB) | store (MiB) |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in r["zarr_stream"]:
        lines.append(f"| all cores | {row['points']} | {row['seconds']:.1f} | {row['hops']} | "
                     f"{row['peak_rss_mib']:.0f} | {row['rss_before_sweep_mib']:.0f} | "
                     f"{row['store_mib']:.1f} |")
    lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    os.environ.setdefault("MPLBACKEND", "Agg")
    main()
