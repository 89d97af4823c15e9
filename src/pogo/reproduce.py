"""The seed study reproduced: its figures 2–7, the same at a running speed, and a report.

:func:`reproduce` runs the seed's example and its parameter studies at the
seed's fixed values, repeats them at a forward speed where the seed's robot
really runs, compares the seed's fixed-step Euler method with the exact
simulator, and writes each figure with its data and a report (Markdown and
HTML) that sets each of the seed's claims next to what the physics gives.
"""

from __future__ import annotations

import html
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pogo.model import SEED_EXAMPLE, ParameterError, State, from_seed_tuple
from pogo.result import Outcome
from pogo.simulate import simulate
from pogo.sweep import sweep

__all__ = ["STUDY", "Report", "reproduce"]

STUDY = {
    "t_max": 10.0,
    "leg_length": (0.1, 1.0),
    "stiffness": (50.0, 1000.0),
    "theta": (1.6, 3.0),
    "speed_scan": (0.2, 8.0),
    "euler_dt": 1e-4,
}
"""The study's ranges: leg length (m), spring constant (N/m), incident angle (rad),
forward speeds scanned (m/s), the time limit (s) and the Euler step (s)."""

SUFFIX_SEED = "seed"
SUFFIX_RUNNING = "running"


@dataclass
class Section:
    title: str
    text: list[str]
    images: list[str] = field(default_factory=list)
    data: list[str] = field(default_factory=list)


@dataclass
class Report:
    """What :func:`reproduce` wrote: the sections of the report and every file."""

    out_dir: Path
    sections: list[Section]
    running_speed: float
    seconds: float

    @property
    def files(self) -> list[Path]:
        names = {"report.md", "report.html"}
        for section in self.sections:
            names.update(section.images)
            names.update(section.data)
        return sorted(self.out_dir / name for name in names)


def _count(dataset, outcome: Outcome) -> int:
    return int(np.count_nonzero(dataset["outcome"].values == outcome.code))


def _best(dataset, var: str):
    valid = dataset["outcome"].values != Outcome.INVALID.code
    values = np.where(valid, dataset[var].values, -np.inf)
    index = np.unravel_index(int(np.argmax(values)), values.shape)
    coords = {d: float(dataset[d].values[i]) for d, i in zip(dataset[var].dims, index,
                                                              strict=True)}
    ties = int(np.count_nonzero(values == values[index]))
    return float(values[index]), coords, ties


def _fmt_coords(coords: dict[str, float]) -> str:
    units = {"leg_length": "m", "stiffness": "N/m", "theta": "rad", "xdot": "m/s"}
    return ", ".join(f"{k} = {v:.3g} {units.get(k, '')}".rstrip() for k, v in coords.items())


def reproduce(out_dir: str | Path, resolution: int = 100, workers: int | None = None,
              stage: Callable[[str], Callable[[int, int], None] | None] | None = None
              ) -> Report:
    """Reproduce the seed study into ``out_dir``: figures, data and a report.

    Parameters
    ----------
    out_dir : str or Path
        Folder to write into (created if missing).
    resolution : int, optional
        Points per axis of the leg length × spring constant maps; the angle
        and speed scans use four times as many. The default, 100, takes under
        a minute on two cores.
    workers : int, optional
        Threads for the sweeps (default: all cores).
    stage : callable, optional
        Called with the name of each stage; may return a progress callback
        ``(done, total)`` for that stage's sweep.

    Returns
    -------
    Report
    """
    if not isinstance(resolution, int) or resolution < 2:
        raise ParameterError("resolution", resolution, "an integer >= 2")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    from pogo.plot import plot_path, plot_state, plot_sweep

    def progress_for(name):
        return stage(name) if stage is not None else None

    robot, seed_state = from_seed_tuple(SEED_EXAMPLE)
    t_max = STUDY["t_max"]
    n2 = resolution
    n1 = 4 * resolution
    lengths = np.linspace(*STUDY["leg_length"], n2)
    stiffnesses = np.linspace(*STUDY["stiffness"], n2)
    angles = np.linspace(*STUDY["theta"], n1)
    sections: list[Section] = []

    # -- figures 2-3: the example run --------------------------------------------------
    progress_for("example run (figures 2-3)")
    example = simulate(robot, seed_state, t_max=t_max, output_step=1e-4)
    plot_state(example, out / "fig2_state_seed.png")
    plot_path(example, out / "fig3_path_seed.png")
    example.trajectory.to_xarray().to_netcdf(out / "fig2_example_seed.nc", engine="h5netcdf")
    euler_example = simulate(robot, seed_state, t_max=t_max, integrator="euler",
                             dt=STUDY["euler_dt"], output_step=None)
    touchdown = example.events_of("touchdown")[0]
    needed = touchdown.ydot * math.cos(seed_state.theta) / math.sin(seed_state.theta)

    # -- the forward speed where the seed's robot runs ---------------------------------
    speeds = np.round(np.linspace(*STUDY["speed_scan"], n1), 6)
    scan = sweep(robot, seed_state, {"xdot": speeds}, t_max=t_max, workers=workers,
                 progress=progress_for("forward speed scan"))
    scan.to_netcdf(out / "speed_scan.nc", engine="h5netcdf")
    plot_sweep(scan, "time", out / "speed_scan.png",
               title="survival time over forward speed, other values the seed's")
    running_speed, band = _running_speed(scan, t_max)
    running_state = State(x=seed_state.x, xdot=running_speed, y=seed_state.y,
                          ydot=seed_state.ydot, theta=seed_state.theta)
    running = simulate(robot, running_state, t_max=3.0, output_step=1e-3)
    plot_state(running, out / "fig2_state_running.png")
    plot_path(running, out / "fig3_path_running.png")
    running.trajectory.to_xarray().to_netcdf(out / "fig2_example_running.nc",
                                             engine="h5netcdf")

    # -- figures 4-7 at both speeds ----------------------------------------------------
    maps = {}
    lines = {}
    for label, state in ((SUFFIX_SEED, seed_state), (SUFFIX_RUNNING, running_state)):
        grid = sweep(robot, state, {"leg_length": lengths, "stiffness": stiffnesses},
                     t_max=t_max, workers=workers,
                     progress=progress_for(f"leg length × spring constant ({label})"))
        grid.to_netcdf(out / f"fig45_{label}.nc", engine="h5netcdf")
        plot_sweep(grid, "time", out / f"fig4_survival_{label}.png")
        plot_sweep(grid, "distance", out / f"fig5_distance_{label}.png")
        line = sweep(robot, state, {"theta": angles}, t_max=t_max, workers=workers,
                     progress=progress_for(f"incident angle ({label})"))
        line.to_netcdf(out / f"fig67_{label}.nc", engine="h5netcdf")
        plot_sweep(line, "time", out / f"fig6_survival_{label}.png")
        plot_sweep(line, "distance", out / f"fig7_distance_{label}.png")
        maps[label] = grid
        lines[label] = line

    # -- the seed's own unit: timesteps alive with its Euler method, at its values -----
    seed_steps = {}
    for name, vary in (("fig45", {"leg_length": lengths, "stiffness": stiffnesses}),
                       ("fig67", {"theta": angles})):
        steps = sweep(robot, seed_state, vary, t_max=t_max, integrator="euler",
                      dt=STUDY["euler_dt"], workers=workers,
                      progress=progress_for(f"Euler timesteps alive ({name}, seed)"))
        steps.to_netcdf(out / f"{name}_euler_seed.nc", engine="h5netcdf")
        figure = "fig4_timesteps" if name == "fig45" else "fig6_timesteps"
        plot_sweep(steps, "steps", out / f"{figure}_euler_seed.png",
                   title=f"Euler (dt = {STUDY['euler_dt']:g} s): timesteps alive, the seed's "
                         "values")
        seed_steps[name] = steps

    # -- the seed's Euler method next to the exact simulator ---------------------------
    euler = sweep(robot, running_state, {"leg_length": lengths, "stiffness": stiffnesses},
                  t_max=t_max, integrator="euler", dt=STUDY["euler_dt"], workers=workers,
                  progress=progress_for("Euler method (running speed)"))
    euler.to_netcdf(out / "euler_running.nc", engine="h5netcdf")
    plot_sweep(euler, "steps", out / "euler_steps_running.png",
               title=f"Euler (dt = {STUDY['euler_dt']:g} s): timesteps alive, running speed")
    comparison = _compare_methods(maps[SUFFIX_RUNNING], euler, out / "euler_vs_exact.png")

    sections = _write_sections(robot, seed_state, example, euler_example, needed, scan,
                               running_speed, band, running, maps, lines, comparison,
                               seed_steps)
    progress_for("gait analysis")
    sections.append(_gait_section(robot, running_state, out, n2))
    report = Report(out, sections, running_speed, time.perf_counter() - started)
    _write_report(report, resolution)
    return report


def _running_speed(scan, t_max: float) -> tuple[float, tuple[float, float]]:
    """The middle of the widest band of forward speeds that survive the whole run."""
    survived = scan["outcome"].values == Outcome.SURVIVED.code
    speeds = scan["xdot"].values
    best = (0, 0)
    start = None
    for i, ok in enumerate([*survived, False]):
        if ok and start is None:
            start = i
        elif not ok and start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    if best == (0, 0):
        return float(speeds[-1]), (float(speeds[-1]), float(speeds[-1]))
    low, high = speeds[best[0]], speeds[best[1] - 1]
    middle = speeds[(best[0] + best[1] - 1) // 2]
    return float(np.round(middle, 2)), (float(low), float(high))


def _compare_methods(exact, euler, path: Path) -> dict:
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    valid = exact["outcome"].values != Outcome.INVALID.code
    same = (exact["outcome"].values == euler["outcome"].values) & valid
    survived_exact = (exact["outcome"].values == Outcome.SURVIVED.code)
    survived_euler = (euler["outcome"].values == Outcome.SURVIVED.code)
    time_diff = np.abs(exact["time"].values - euler["time"].values)[valid]
    fig = Figure(figsize=(15, 4.6), layout="constrained")
    axes = fig.subplots(1, 3)
    xs, ys = exact["stiffness"].values, exact["leg_length"].values
    for ax, data, title in ((axes[0], exact["time"].values, "exact: survival time (s)"),
                            (axes[1], euler["time"].values, "Euler: survival time (s)")):
        mesh = ax.pcolormesh(xs, ys, np.where(valid, data, np.nan), shading="nearest",
                             vmin=0, vmax=float(exact.attrs.get("t_max", 10.0)))
        fig.colorbar(mesh, ax=ax)
        ax.set_title(title, fontsize=9)
    agreement = np.where(valid, np.where(same, 1.0, 0.0), np.nan)
    axes[2].pcolormesh(xs, ys, agreement, shading="nearest",
                       cmap=ListedColormap(["#d62728", "#2ca02c"]), vmin=0, vmax=1)
    axes[2].set_title("outcome: green same, red different", fontsize=9)
    for ax in axes:
        ax.set_xlabel("spring constant k (N/m)")
        ax.set_ylabel("leg length l0 (m)")
        ax.set_facecolor("#e0e0e0")
    fig.savefig(path, dpi=110)
    return {
        "valid": int(valid.sum()),
        "same_outcome": int(same.sum()),
        "survived_exact": int((survived_exact & valid).sum()),
        "survived_euler": int((survived_euler & valid).sum()),
        "median_time_difference": float(np.median(time_diff)) if time_diff.size else 0.0,
        "euler_energy_error_median": float(np.nanmedian(euler["energy_error"].values[valid])),
        "exact_energy_error_max": float(np.nanmax(exact["energy_error"].values[valid])),
    }


def _study_files(survival: str, distance: str, steps: str,
                 data: str) -> tuple[list[str], list[str]]:
    """Images and data of one study at both speeds, named as :func:`reproduce` writes them."""
    images = [f"{survival}_{SUFFIX_SEED}.png", f"{distance}_{SUFFIX_SEED}.png",
              f"{steps}_euler_seed.png",
              f"{survival}_{SUFFIX_RUNNING}.png", f"{distance}_{SUFFIX_RUNNING}.png"]
    return images, [f"{data}_{SUFFIX_SEED}.nc", f"{data}_euler_seed.nc",
                    f"{data}_{SUFFIX_RUNNING}.nc"]


def _steps_sentence(exact, euler) -> str:
    """The seed's metric (Euler's timesteps alive) next to the exact outcomes."""
    valid = exact["outcome"].values != Outcome.INVALID.code
    same = int(np.count_nonzero((exact["outcome"].values == euler["outcome"].values) & valid))
    steps, at, _ties = _best(euler, "steps")
    return (f"In the seed's own unit, timesteps alive with its Euler method (dt = "
            f"{STUDY['euler_dt']:g} s), the most is {steps:.0f} steps at {_fmt_coords(at)}; "
            f"Euler ends {same} of the {int(valid.sum())} valid runs the way the exact "
            "simulator does.")


def _write_sections(robot, seed_state, example, euler_example, needed, scan, running_speed,
                    band, running, maps, lines, comparison, seed_steps) -> list[Section]:
    seed_map, run_map = maps[SUFFIX_SEED], maps[SUFFIX_RUNNING]
    seed_line, run_line = lines[SUFFIX_SEED], lines[SUFFIX_RUNNING]
    touchdown = example.events_of("touchdown")[0]
    valid_seed = seed_map["outcome"].size - _count(seed_map, Outcome.INVALID)
    fell_seed = _count(seed_map, Outcome.FELL_BACK)
    first_touchdown = int(np.count_nonzero(
        (seed_map["outcome"].values == Outcome.FELL_BACK.code) & (seed_map["hops"].values == 0)))
    longest_leg = seed_state.y / math.sin(seed_state.theta)
    t_seed, at_seed, ties_seed = _best(seed_map, "time")
    d_run, at_run, _ = _best(run_map, "distance")
    survivors = run_map["outcome"].values == Outcome.SURVIVED.code
    relative = (run_map["stiffness"].values[None, :] * run_map["leg_length"].values[:, None]
                / (robot.mass * robot.gravity))
    rel_low, rel_high = (float(relative[survivors].min()), float(relative[survivors].max())) \
        if survivors.any() else (math.nan, math.nan)
    spread = seed_map["time"].where(seed_map["outcome"] != Outcome.INVALID.code)
    across_k = float(np.nanmax(spread.max("stiffness") - spread.min("stiffness")))
    def mean_relative(outcome: Outcome) -> float:
        mask = run_map["outcome"].values == outcome.code
        return float(relative[mask].mean()) if mask.any() else math.nan

    banded = (mean_relative(Outcome.TRIPPED) < mean_relative(Outcome.SURVIVED)
              < mean_relative(Outcome.FELL_BACK))
    angle_survivors = int(np.count_nonzero(
        seed_line["outcome"].values == Outcome.SURVIVED.code))
    spring_matters = across_k > 1e-3  # a millisecond, against falls of 0.01-0.3 s
    short_best = at_seed["leg_length"] == float(seed_map["leg_length"].values.min())
    short_stiff = (at_run["leg_length"] <= float(np.median(run_map["leg_length"].values))
                   and at_run["stiffness"] >= float(np.median(run_map["stiffness"].values)))
    angle_falls = int(np.count_nonzero(
        (seed_line["outcome"].values == Outcome.FELL_BACK.code)
        & (seed_line["hops"].values <= 1)))
    t_line_seed, at_line_seed, _ = _best(seed_line, "time")
    d_line_seed, at_dline_seed, _ = _best(seed_line, "distance")
    run_line_ok = run_line["theta"].values[run_line["outcome"].values == Outcome.SURVIVED.code]
    d_line_run, at_dline_run, _ = _best(run_line, "distance")

    sections = [
        Section("The example run (figures 2 and 3)", [
            "**Seed's claim:** the example run (k, l, m, x, ẋ, y, ẏ, θ, θ̇) = "
            "(200, 0.5, 0.3, 0, 0.2, 0.5, −0.3, 2, 0) oscillates over several contacts.",
            f"**What we find:** it falls back at its first touchdown, at t = {example.time:.4f} s, "
            f"without completing a hop. {example.message}"
            if example.hops == 0 and example.outcome == Outcome.FELL_BACK else
            f"**What we find:** {example.message} ({example.hops} hops).",
            (f"**Why:** at touchdown the mass moves at ẋ = {touchdown.xdot:.3g} m/s and ẏ = "
            f"{touchdown.ydot:.3g} m/s. About a foot planted at θ = 2 rad, the leg's angular "
            f"velocity θ̇ = (r_x ẏ − r_y ẋ)/l² = {touchdown.thetadot:+.3f} rad/s is already ≥ 0, "
            "so the mass cannot pivot forward over the foot: the seed's own rule 1 applies at the "
            f"touchdown instant. Vaulting would need ẋ > ẏ·cot θ = {needed:.3f} m/s. The seed's "
            f"fixed-step Euler method (dt = {STUDY['euler_dt']:g} s) agrees: it falls back after "
            f"{euler_example.steps} steps (t = {euler_example.time:.4f} s). An oscillation over "
            "several contacts cannot come from this model at 0.2 m/s; it would need the fall-back "
            "rule to be skipped at the touchdown instant.")
            if touchdown.thetadot >= 0 else
            f"**Why:** at touchdown θ̇ = {touchdown.thetadot:+.3f} rad/s < 0, so the mass "
            "pivots forward over the foot; the run then ends as the message says.",
        ], ["fig2_state_seed.png", "fig3_path_seed.png"], ["fig2_example_seed.nc"]),
        Section("A forward speed where the seed's robot really runs", [
            f"Keeping every other value of the seed's example, we scanned the forward speed ẋ "
            f"from {STUDY['speed_scan'][0]:g} to {STUDY['speed_scan'][1]:g} m/s. The robot "
            f"survives the full {STUDY['t_max']:g} s for ẋ from {band[0]:.3g} to {band[1]:.3g} "
            f"m/s: there the flywheel's fixed θ = 2 rad gives a self-stable running gait. We use "
            f"the middle of that band, **ẋ = {running_speed:g} m/s**, for the repeated study.",
            f"At that speed the example runs {running.hops} hops in {running.t_max:g} s (a "
            f"shorter run than the studies' {STUDY['t_max']:g} s, so that its figures stay "
            "readable) and settles on apex "
            f"height {running.apex_heights[-1]:.4f} m (figures 2–3, running).",
        ], ["speed_scan.png", "fig2_state_running.png", "fig3_path_running.png"],
            ["speed_scan.nc", "fig2_example_running.nc"]),
        Section("Leg length and spring constant (figures 4 and 5)", [
            "**Seed's claim:** a short leg length and a strong spring gave the best performance, "
            "in both survival time and distance.",
            f"**What we find at the seed's 0.2 m/s:** legs longer than y0/sin θ = "
            f"{longest_leg:.3f} m start with the foot below the ground (grey: not a valid run). "
            f"Of the {valid_seed} valid runs, {fell_seed} fall back, {first_touchdown} of them in "
            f"their first stance. The longest survival is {t_seed:.4g} s at "
            f"{_fmt_coords(at_seed)}"
            + (f" (tied with {ties_seed - 1} more points)" if ties_seed > 1 else "") + ". "
            + (("Survival time is then the time of the fall to the ground, longer the shorter "
                "the leg, because a short leg reaches the ground later from y0 = 0.5 m. ")
               if short_best and first_touchdown == fell_seed else "")
            + (("The spring constant does not change survival time at any leg length"
                if across_k == 0 else
                f"The spring constant changes survival time by at most {across_k:.2g} s at "
                "any leg length")
               + ": the runs end at or just after the first touchdown, before the spring has "
               "done anything. " if not spring_matters else
               f"The spring constant changes survival time by up to {across_k:.3g} s at a "
               "given leg length. ")
            + ("So 'short legs do best' is reproduced, because short legs fall for longer "
               "before the first touchdown; 'stiff springs do best' is not, at this speed."
               if short_best and not spring_matters else
               "The seed's ranking is " + ("partly " if short_best else "not ")
               + "reproduced at this speed."),
            f"**At ẋ = {running_speed:g} m/s:** {int(survivors.sum())} runs survive the full "
            f"{STUDY['t_max']:g} s"
            + ((", along a band where the spring is neither too soft (softer legs trip: the "
                "stance returns too little height) nor too stiff (stiffer ones fall back)"
                if banded else "")
               + (f"; the survivors' relative stiffness k·l0/(m g) lies between {rel_low:.3g} "
                  f"and {rel_high:.3g}" if survivors.any() else "")) + ". "
            f"The furthest run goes {d_run:.4g} m at {_fmt_coords(at_run)}"
            + (": a short, stiff leg, as the seed found, but only once the robot is fast enough "
               "to run at all." if short_stiff else
               ", not at a short, stiff leg: the seed's claim does not hold at this speed."),
            _steps_sentence(seed_map, seed_steps["fig45"]),
        ], *_study_files("fig4_survival", "fig5_distance", "fig4_timesteps", "fig45")),
        Section("Incident angle (figures 6 and 7)", [
            "**Seed's claim:** a slight incidence angle, around 2 rad, maximises survival time "
            "and distance.",
            f"**At the seed's 0.2 m/s:** the longest survival is {t_line_seed:.4g} s at "
            f"{_fmt_coords(at_line_seed)} and the furthest run {d_line_seed:.4g} m at "
            f"{_fmt_coords(at_dline_seed)}"
            + (", not near 2 rad. " if abs(at_line_seed["theta"] - 2.0) > 0.1 else ". ")
            + f"{angle_falls} of {seed_line['theta'].size} angles "
            "fall back at the first or second touchdown, and "
            + ("none survives the full time limit: at 0.2 m/s no incident angle lets the mass "
               "vault over the foot for long, so the differences between angles are the times "
               "and distances of a fall, not of running."
               if angle_survivors == 0 else
               f"{angle_survivors} survive the full time limit."),
            f"**At ẋ = {running_speed:g} m/s:** the robot survives for θ from "
            + (f"{run_line_ok.min():.3g} to {run_line_ok.max():.3g} rad"
               if run_line_ok.size else "no angle in the scan")
            + f"; the furthest run is {d_line_run:.4g} m at {_fmt_coords(at_dline_run)}. "
            + ("An angle near 2 rad is indeed where this robot runs, once its speed lets it "
               "vault." if run_line_ok.size and run_line_ok.min() <= 2.0 <= run_line_ok.max()
               else "The seed's 2 rad is not among the angles at which it runs."),
            _steps_sentence(seed_line, seed_steps["fig67"]),
        ], *_study_files("fig6_survival", "fig7_distance", "fig6_timesteps", "fig67")),
        Section("The seed's Euler method next to the exact simulator", [
            f"The leg length × spring constant study at ẋ = {running_speed:g} m/s, once with the "
            f"exact simulator and once with the seed's fixed-step forward Euler (dt = "
            f"{STUDY['euler_dt']:g} s, contact taken at the first step below the ground).",
            f"Of {comparison['valid']} valid runs, {comparison['same_outcome']} end the same way. "
            f"{comparison['survived_exact']} survive exactly, {comparison['survived_euler']} with "
            f"Euler; the median difference in survival time is "
            f"{comparison['median_time_difference']:.3g} s. Euler's median energy error is "
            f"{comparison['euler_energy_error_median']:.2g} of the total; the exact runs' largest "
            f"is {comparison['exact_energy_error_max']:.1g}. Forward Euler adds energy at every "
            "step (½ m g² dt² per flight step; a factor 1 + (ω dt)² on the spring's energy per "
            "stance step), so its runs drift away from the conserved energy of the model and the "
            f"outcome changes at {comparison['valid'] - comparison['same_outcome']} points.",
        ], ["euler_vs_exact.png", "euler_steps_running.png"], ["euler_running.nc"]),
    ]
    return sections


def _gait_section(robot, running_state, out: Path, n: int) -> Section:
    """The return map and the stability region of the seed's robot at the running energy."""
    from pogo.gait import fixed_points, stability_map
    from pogo.plot import plot_return_map, plot_sweep

    theta = running_state.theta
    energy = robot.energy(running_state)
    gaits = fixed_points(robot, theta, energy)
    plot_return_map(robot, theta, energy, out / "gait_return_map.png")
    angles = np.linspace(1.75, 2.35, n)
    stiffnesses = np.linspace(*STUDY["stiffness"], n)
    region = stability_map(robot, energy, {"theta": angles, "stiffness": stiffnesses},
                           n_scan=64)
    region.to_netcdf(out / "gait_stability_map.nc", engine="h5netcdf")
    plot_sweep(region, "stable_multiplier", out / "gait_stability_map.png",
               title=f"multiplier of the stable gait at E = {energy:.4g} J "
                     "(grey: no stable gait)")
    has_stable = region["stable_height"].notnull()
    at_k = has_stable.sel(stiffness=robot.stiffness, method="nearest").values
    at_theta = has_stable.sel(theta=theta, method="nearest").values
    stable = [g for g in gaits if g.stable]
    text = [
        f"At the energy of the running study (E = {energy:.4g} J, that of the start y = "
        f"{running_state.y:g} m, ẋ = {running_state.xdot:g} m/s, ẏ = {running_state.ydot:g} "
        "m/s), the apex return map of the seed's robot at θ = 2 rad has "
        f"{len(gaits)} fixed point{'s' if len(gaits) != 1 else ''}: "
        + "; ".join(f"apex height {g.apex_height:.4f} m, dP/dy = {g.multiplier:.3g} "
                    f"({'stable' if g.stable else 'unstable'})" for g in gaits)
        + "." if gaits else "At the running energy the map has no fixed point.",
        (f"The stable gait is why the running study survives: Pogo returns to an apex height "
         f"of {stable[0].apex_height:.4f} m by itself, with no control but the flywheel's fixed "
         "angle (a self-stable SLIP)." if stable else
         "With no stable gait, no run at this energy can last."),
        f"Over incident angle × spring constant at this energy, {int(has_stable.sum())} of "
        f"{has_stable.size} points have a stable gait. At k = {robot.stiffness:g} N/m they lie "
        + (f"between θ = {angles[at_k].min():.3g} and {angles[at_k].max():.3g} rad"
           if at_k.any() else "nowhere in the scanned angles")
        + "; at θ = 2 rad between k = "
        + (f"{stiffnesses[at_theta].min():.4g} and {stiffnesses[at_theta].max():.4g} N/m"
           if at_theta.any() else "none of the scanned stiffnesses")
        + ". "
        + ("The seed's 'near 2 rad' is where this band of self-stable running lies for its "
           "spring" if at_k.any() and angles[at_k].min() <= 2.0 <= angles[at_k].max()
           else "The seed's 2 rad lies outside this band for its spring")
        + "; along the band a different angle needs a different stiffness, so at a given "
          "angle neither a softer nor a stiffer spring is better beyond the band's edges.",
    ]
    return Section("Gait analysis: where the seed's robot runs by itself", text,
                   ["gait_return_map.png", "gait_stability_map.png"], ["gait_stability_map.nc"])


def _write_report(report: Report, resolution: int) -> None:
    from pogo import __version__

    header = (f"Made by pogo {__version__} with `pogo reproduce --out {report.out_dir.name} "
              f"--resolution {resolution}` in "
              f"{report.seconds:.0f} s. Survival times and distances come from the exact "
              f"simulator unless marked Euler; every map's data is in the .nc file named "
              f"beside it. Time limit {STUDY['t_max']:g} s.")
    md = ["# Pouncing Pogo, reproduced", "", header, ""]
    body = []
    for section in report.sections:
        md += [f"## {section.title}", ""]
        body.append(f"<h2>{html.escape(section.title)}</h2>")
        for paragraph in section.text:
            md += [paragraph, ""]
            body.append("<p>" + _md_inline_to_html(paragraph) + "</p>")
        for image in section.images:
            md += [f"![{image}]({image})", ""]
            body.append(f'<figure><img src="{image}" alt="{image}" style="max-width:100%">'
                        f"<figcaption>{image}</figcaption></figure>")
        if section.data:
            md += ["Data: " + ", ".join(f"`{d}`" for d in section.data), ""]
            body.append("<p>Data: " + ", ".join(f"<code>{d}</code>" for d in section.data)
                        + "</p>")
    (report.out_dir / "report.md").write_text("\n".join(md))
    page = ("<!DOCTYPE html><html><head><meta charset='utf-8'><title>Pouncing Pogo, "
            "reproduced</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto;"
            "padding:1em;line-height:1.45}figure{margin:1em 0}code{background:#f3f3f3}</style>"
            "</head><body><h1>Pouncing Pogo, reproduced</h1><p>"
            + _md_inline_to_html(header) + "</p>" + "".join(body) + "</body></html>")
    (report.out_dir / "report.html").write_text(page)


def _md_inline_to_html(text: str) -> str:
    import re

    escaped = html.escape(text)
    escaped = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", escaped)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", escaped)
