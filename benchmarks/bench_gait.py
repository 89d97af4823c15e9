"""A 100 × 100 stability map (touchdown angle × stiffness) at fixed energy, timed.

Geyer's thesis parameters (m = 80 kg, l0 = 1 m, E = 1.61 m g l0, as in Tedrake's
notes), touchdown angle 1.9–2.4 rad (angle of attack 31°–71°) × relative
stiffness k·l0/(m g) 5–40, 64 apex heights scanned per point. Records the time
on one thread and on all cores and the count of apex-map evaluations, and times
one apex-map evaluation of the scipy reference (tests/reference.py) for the ratio.

Run:  python benchmarks/bench_gait.py
Writes benchmarks/results/gait.json and benchmarks/results/gait.md.
"""

from __future__ import annotations

import json
import math
import statistics
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

import pogo  # noqa: E402
from pogo.gait import stability_map  # noqa: E402
from pogo.simulate import default_workers  # noqa: E402
from reference import reference_run  # noqa: E402

MASS, LENGTH, G = 80.0, 1.0, 9.81
ROBOT = pogo.Pogo(10.7 * MASS * G / LENGTH, LENGTH, MASS, G)
ENERGY = 1.61 * MASS * G * LENGTH
ANGLES = np.linspace(1.9, 2.4, 100)
STIFFNESS = np.linspace(5.0, 40.0, 100) * MASS * G / LENGTH


def main() -> None:
    started = time.perf_counter()
    stability_map(ROBOT, ENERGY, {"theta": ANGLES[:3], "stiffness": STIFFNESS[:3]})  # compile
    cores = default_workers()
    runs = {}
    for workers in (1, cores):
        times = []
        for _ in range(3):
            begin = time.perf_counter()
            ds = stability_map(ROBOT, ENERGY, {"theta": ANGLES, "stiffness": STIFFNESS},
                               workers=workers)
            times.append(time.perf_counter() - begin)
        runs[workers] = (statistics.median(times), ds)
    seconds_all, ds = runs[cores]
    evaluations = int(ds.attrs["map_evaluations"])

    heights = np.linspace(0.88, 1.2, 10)
    begin = time.perf_counter()
    for h in heights:
        speed = math.sqrt(2 * (ENERGY - MASS * G * h) / MASS)
        reference_run(ROBOT.stiffness, LENGTH, MASS, G, 0.0, speed, float(h), 0.0,
                      2 * math.pi / 3, 100.0, max_hops=1)
    reference_us = (time.perf_counter() - begin) / heights.size * 1e6
    pogo_us = runs[1][0] / evaluations * 1e6

    results = {
        "grid": "theta 1.9-2.4 rad x k l0/(m g) 5-40, 100 x 100",
        "energy_J": ENERGY, "n_scan": 64, "cores": cores,
        "map_evaluations": evaluations,
        "seconds_one_thread": runs[1][0],
        f"seconds_{cores}_threads": seconds_all,
        "us_per_evaluation_one_thread": pogo_us,
        "reference_us_per_evaluation": reference_us,
        "ratio_reference_over_pogo": reference_us / pogo_us,
        "points_with_stable_gait": int(ds["stable_height"].notnull().sum()),
        "points_with_any_fixed_point": int((ds["n_fixed_points"] > 0).sum()),
        "date": time.strftime("%Y-%m-%d %H:%M:%S"),
        "benchmark_seconds": time.perf_counter() - started,
    }
    out = HERE / "results"
    out.mkdir(exist_ok=True)
    (out / "gait.json").write_text(json.dumps(results, indent=2) + "\n")
    text = "\n".join([
        "# Gait benchmark: a 100 × 100 stability map",
        "",
        f"Geyer's parameters, E = 1.61 m g l0, {results['grid']}, 64 heights scanned per "
        f"point; {results['date']}, {cores} cores; `python benchmarks/bench_gait.py`; "
        "medians of 3 runs.",
        "",
        "| threads | seconds | apex-map evaluations | µs per evaluation per core |",
        "|---|---|---|---|",
        f"| 1 | {runs[1][0]:.2f} | {evaluations} | {pogo_us:.2f} |",
        f"| {cores} | {seconds_all:.2f} | {evaluations} | "
        f"{seconds_all * cores / evaluations * 1e6:.2f} |",
        "",
        f"scipy reference: {reference_us:.0f} µs per apex-map evaluation, "
        f"{results['ratio_reference_over_pogo']:.0f}× pogo's. "
        f"{results['points_with_stable_gait']} of 10000 points have a stable gait, "
        f"{results['points_with_any_fixed_point']} any fixed point.",
        "",
    ])
    (out / "gait.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
