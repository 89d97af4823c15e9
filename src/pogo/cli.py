"""The ``pogo`` command: parse, call the library, print. Nothing else lives here."""

from __future__ import annotations

import json
import os
import sys
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from pogo.model import SEED_EXAMPLE, ParameterError, Pogo, State
from pogo.simulate import DEFAULT_DT, DEFAULT_OUTPUT_STEP, DEFAULT_RTOL
from pogo.sweep import SweepStoreError

SEED_TEXT = ",".join(f"{v:g}" for v in SEED_EXAMPLE)

app = typer.Typer(
    name="pogo",
    help=(
        "Simulate Pogo, a hopping spring-loaded inverted pendulum (SLIP) robot, exactly: "
        "closed-form flight, stance integrated to tolerance, every touchdown, liftoff, "
        "fall and trip located precisely. SI units throughout; angles in radians, "
        "measured at the foot from the +x ground axis (θ > π/2: foot ahead of the mass)."
    ),
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


class Integrator(StrEnum):
    rkn1210 = "rkn1210"
    rkn86 = "rkn86"
    euler = "euler"
    rk4 = "rk4"


def _version(value: bool) -> None:
    if value:
        from pogo import __version__

        typer.echo(f"pogo {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[bool, typer.Option(
        "--version", callback=_version, is_eager=True, help="Print the version and exit.",
    )] = False,
) -> None:
    """Pogo: exact, compiled SLIP hopping simulation."""


ROBOT = "Robot (default: the seed's example run)"
START = "Start state"
RUN = "Run"
OUTPUT = "Output"

Stiffness = Annotated[float | None, typer.Option(
    "--stiffness", "-k", help="Spring constant k, N/m (> 0). Default: 200.",
    rich_help_panel=ROBOT, show_default=False)]
LegLength = Annotated[float | None, typer.Option(
    "--leg-length", "-l", help="Leg (spring rest) length l0, m (> 0). Default: 0.5.",
    rich_help_panel=ROBOT, show_default=False)]
Mass = Annotated[float | None, typer.Option(
    "--mass", "-m", help="Tip mass m, kg (> 0). Default: 0.3.", rich_help_panel=ROBOT,
    show_default=False)]
Gravity = Annotated[float, typer.Option(
    "--gravity", help="Gravitational acceleration g, m/s² (> 0).", rich_help_panel=ROBOT)]
X = Annotated[float | None, typer.Option(
    "--x", help="Horizontal position of the mass, m. Default: 0.", rich_help_panel=START,
    show_default=False)]
Xdot = Annotated[float | None, typer.Option(
    "--xdot", help="Horizontal velocity, m/s. Default: 0.2.", rich_help_panel=START,
    show_default=False)]
Y = Annotated[float | None, typer.Option(
    "--y", help="Height of the mass, m; the foot must start at or above the ground, "
    "y ≥ l0·sin θ. Default: 0.5.", rich_help_panel=START, show_default=False)]
Ydot = Annotated[float | None, typer.Option(
    "--ydot", help="Vertical velocity, m/s. Default: -0.3.", rich_help_panel=START,
    show_default=False)]
Theta = Annotated[float | None, typer.Option(
    "--theta", help="Incident leg angle θ_I, rad, 0 < θ < π; held in every flight. "
    "Default: 2.", rich_help_panel=START, show_default=False)]
Thetadot = Annotated[float | None, typer.Option(
    "--thetadot", help="Leg angular velocity, rad/s (the seed's ninth value; the flywheel "
    "holds the leg in flight, so it does not change a run). Default: 0.",
    rich_help_panel=START, show_default=False)]
SeedState = Annotated[str | None, typer.Option(
    "--state", metavar="K,L,M,X,XDOT,Y,YDOT,THETA,THETADOT",
    help="All nine values of the seed's state tuple at once, SI units; the single options "
    f"above override its entries. Default: {SEED_TEXT}.", rich_help_panel=START,
    show_default=False)]
TMax = Annotated[float, typer.Option("--t-max", help="Time limit, s (> 0).",
                                     rich_help_panel=RUN)]
MaxHops = Annotated[int | None, typer.Option(
    "--max-hops", help="Stop at the apex after this many hops (≥ 0). Default: no limit.",
    rich_help_panel=RUN, show_default=False)]
IntegratorOpt = Annotated[Integrator, typer.Option(
    "--integrator", help="Stance integrator: rkn1210 / rkn86 (adaptive, exact events), or "
    "the seed's fixed-step euler, or rk4 (both step every phase with --dt).",
    rich_help_panel=RUN, case_sensitive=False)]
Dt = Annotated[float, typer.Option("--dt", help="Time step of euler/rk4, s (> 0).",
                                   rich_help_panel=RUN)]
Rtol = Annotated[float, typer.Option(
    "--rtol", help="Local error bound per stance step of rkn1210/rkn86, relative to l0 and "
    "the touchdown speed (1e-15 to 1e-3).", rich_help_panel=RUN)]
OutputStep = Annotated[float, typer.Option(
    "--output-step", help="Trajectory sampling step for --csv/--plot/--path/animate, s.",
    rich_help_panel=OUTPUT)]


def _parse_state(text: str) -> list[float]:
    parts = [p.strip() for p in text.split(",")]
    if len(parts) != 9:
        raise ParameterError(
            "--state", text, f"nine comma-separated numbers K,L,M,X,XDOT,Y,YDOT,THETA,THETADOT "
            f"(got {len(parts)})")
    values = []
    for name, part in zip(("K", "L", "M", "X", "XDOT", "Y", "YDOT", "THETA", "THETADOT"),
                          parts, strict=True):
        try:
            values.append(float(part))
        except ValueError:
            raise ParameterError("--state", text, f"numbers only ({name} = {part!r})") from None
    return values


def _build(stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta, thetadot,
           state_text) -> tuple[Pogo, State]:
    values = _parse_state(state_text) if state_text is not None else list(SEED_EXAMPLE)
    given = (stiffness, leg_length, mass, x, xdot, y, ydot, theta, thetadot)
    values = [v if g is None else g for v, g in zip(values, given, strict=True)]
    k, length, m, x0, xdot0, y0, ydot0, theta0, thetadot0 = values
    robot = Pogo(stiffness=k, leg_length=length, mass=m, gravity=gravity)
    start = State(x=x0, xdot=xdot0, y=y0, ydot=ydot0, theta=theta0, thetadot=thetadot0)
    robot.check_start(start)
    return robot, start


def _run(robot, start, t_max, max_hops, integrator, dt, rtol, output_step):
    from pogo.simulate import simulate

    began = time.perf_counter()
    result = simulate(robot, start, t_max=t_max, max_hops=max_hops,
                      integrator=integrator.value, rtol=rtol, dt=dt, output_step=output_step)
    return result, time.perf_counter() - began


def _check_writable(path: Path | None, option: str, image: bool = False) -> None:
    if path is None:
        return
    if image:
        from matplotlib.backend_bases import FigureCanvasBase

        formats = FigureCanvasBase.get_supported_filetypes()
        if path.suffix.lower().lstrip(".") not in formats:
            raise ParameterError(option, str(path), "an image file name ending in "
                                 + ", ".join(f".{f}" for f in sorted(formats)))
    parent = path.expanduser().resolve().parent
    if not parent.is_dir():
        raise ParameterError(option, str(path), "a file in an existing folder",
                             f"no folder {parent}")


def _print_summary(result, wall: float) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    style = {"survived": "bold green"}.get(result.outcome.value, "bold red")
    console.print(f"[{style}]{result.outcome.value}[/]  {result.message}", highlight=False)
    table = Table(show_header=False, box=None, pad_edge=False)
    table.add_column(style="cyan", no_wrap=True)
    table.add_column()
    table.add_row("time", f"{result.time:.10g} s")
    table.add_row("hops", str(result.hops))
    table.add_row("distance", f"{result.distance:.10g} m")
    table.add_row("energy error", f"{result.energy_error:.3e} (max relative |E − E0|/E0)")
    apexes = result.apex_heights
    if len(apexes):
        shown = ", ".join(f"{h:.6g}" for h in apexes[:8])
        more = f" … ({len(apexes)} apexes, min {apexes.min():.6g}, max {apexes.max():.6g})" \
            if len(apexes) > 8 else ""
        table.add_row("apex heights", f"{shown}{more} m")
    else:
        table.add_row("apex heights", "none reached")
    if result.steps is not None:
        table.add_row("steps", f"{result.steps} of dt = {result.dt:g} s (timesteps alive)")
    else:
        table.add_row("stance steps", f"{result.stance_steps} accepted, "
                      f"{result.rejected_steps} rejected (rtol = {result.rtol:g})")
    table.add_row("integrator", result.integrator)
    table.add_row("wall time", f"{wall:.3g} s" if wall >= 1 else f"{wall * 1e3:.3g} ms")
    console.print(table)


@app.command()
def simulate(
    stiffness: Stiffness = None,
    leg_length: LegLength = None,
    mass: Mass = None,
    gravity: Gravity = 9.81,
    x: X = None,
    xdot: Xdot = None,
    y: Y = None,
    ydot: Ydot = None,
    theta: Theta = None,
    thetadot: Thetadot = None,
    state: SeedState = None,
    t_max: TMax = 10.0,
    max_hops: MaxHops = None,
    integrator: IntegratorOpt = Integrator.rkn1210,
    dt: Dt = DEFAULT_DT,
    rtol: Rtol = DEFAULT_RTOL,
    output_step: OutputStep = DEFAULT_OUTPUT_STEP,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print one JSON object (outcome, time, hops, distance, "
        "energy_error, events, params, state, ...) and nothing else.",
        rich_help_panel=OUTPUT)] = False,
    csv: Annotated[Path | None, typer.Option(
        "--csv", metavar="FILE", help="Write the sampled trajectory as CSV (SI units).",
        rich_help_panel=OUTPUT)] = None,
    plot: Annotated[Path | None, typer.Option(
        "--plot", metavar="FILE", help="Write the state over time (the seed's figure 2), "
        "stance shaded; .png, .pdf or .svg.", rich_help_panel=OUTPUT)] = None,
    path: Annotated[Path | None, typer.Option(
        "--path", metavar="FILE", help="Write the path of the mass with the leg at "
        "touchdowns and liftoffs (the seed's figure 3).", rich_help_panel=OUTPUT)] = None,
) -> None:
    """Simulate one run and report how it ended and why.

    With no options it runs the seed's example (k, l, m, x, ẋ, y, ẏ, θ, θ̇) =
    (200, 0.5, 0.3, 0, 0.2, 0.5, -0.3, 2, 0). Try a running gait:
    pogo simulate --xdot 3.5 --ydot 0 --theta 1.9 --t-max 3 --plot hop.png --path path.png
    """
    robot, start = _build(stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta,
                          thetadot, state)
    _check_writable(csv, "--csv")
    _check_writable(plot, "--plot", image=True)
    _check_writable(path, "--path", image=True)
    wants_samples = csv is not None or plot is not None or path is not None
    result, wall = _run(robot, start, t_max, max_hops, integrator, dt, rtol,
                        output_step if wants_samples else None)
    if csv is not None:
        result.trajectory.to_csv(csv)
    if plot is not None or path is not None:
        from pogo.plot import plot_path, plot_state

        if plot is not None:
            plot_state(result, plot)
        if path is not None:
            plot_path(result, path)
    if as_json:
        sys.stdout.write(result.to_json() + "\n")
        return
    _print_summary(result, wall)
    for label, target in (("trajectory", csv), ("state plot", plot), ("path plot", path)):
        if target is not None:
            typer.echo(f"wrote {label}: {target}")


@app.command()
def animate(
    out: Annotated[Path, typer.Option(
        "--out", "-o", metavar="FILE", help="Animation file: .gif, or .mp4 where ffmpeg "
        "exists.", rich_help_panel=OUTPUT)] = Path("pogo.gif"),
    stiffness: Stiffness = None,
    leg_length: LegLength = None,
    mass: Mass = None,
    gravity: Gravity = 9.81,
    x: X = None,
    xdot: Xdot = None,
    y: Y = None,
    ydot: Ydot = None,
    theta: Theta = None,
    thetadot: Thetadot = None,
    state: SeedState = None,
    t_max: TMax = 10.0,
    max_hops: MaxHops = None,
    integrator: IntegratorOpt = Integrator.rkn1210,
    dt: Dt = DEFAULT_DT,
    rtol: Rtol = DEFAULT_RTOL,
    output_step: OutputStep = DEFAULT_OUTPUT_STEP,
    fps: Annotated[int, typer.Option("--fps", help="Frames per second (> 0).",
                                     rich_help_panel=OUTPUT)] = 30,
    speed: Annotated[float, typer.Option(
        "--speed", help="Simulated seconds per second of animation (0.25: slow motion).",
        rich_help_panel=OUTPUT)] = 0.5,
) -> None:
    """Write an animation of the stick robot hopping, from the options of simulate."""
    from pogo.animate import animate as write_animation
    from pogo.animate import ffmpeg_available

    if out.suffix.lower() not in (".gif", ".mp4"):
        raise ParameterError("--out", str(out), "a file name ending in .gif or .mp4")
    if out.suffix.lower() == ".mp4" and not ffmpeg_available():
        raise ParameterError("--out", str(out), "a .gif file (MP4 needs ffmpeg, not found)")
    if fps <= 0:
        raise ParameterError("--fps", fps, "an integer > 0")
    if not speed > 0:
        raise ParameterError("--speed", speed, "a number > 0")
    _check_writable(out, "--out")
    robot, start = _build(stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta,
                          thetadot, state)
    result, _wall = _run(robot, start, t_max, max_hops, integrator, dt, rtol, output_step)
    write_animation(result, out, fps=fps, speed=speed)
    typer.echo(result.message)
    typer.echo(f"wrote animation: {out}")


def _parse_vary(items: list[str]) -> dict:
    from pogo.sweep import VARIABLES, parse_values

    vary = {}
    for item in items:
        name, sep, values = item.partition("=")
        name = name.strip().replace("-", "_")
        if not sep or name not in VARIABLES:
            raise ParameterError("--vary", item, "NAME=START:STOP:NUM or NAME=V1,V2,... with "
                                 "NAME one of " + ", ".join(VARIABLES))
        if name in vary:
            raise ParameterError("--vary", item, f"each quantity once ({name} is repeated)")
        vary[name] = parse_values(values)
    return vary


def _sweep_progress():
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
        TextColumn("{task.fields[rate]:>9} points/s"), TimeElapsedColumn(),
        TextColumn("left"), TimeRemainingColumn(), console=Console(stderr=True),
        transient=False,
    )


def run_sweep_with_progress(robot, start, vary, **kwargs):
    """Run :func:`pogo.sweep` with a progress bar (points per second, time left) on stderr."""
    from pogo.sweep import prepare_store
    from pogo.sweep import sweep as run

    if kwargs.get("store") is not None:
        done, total = prepare_store(robot, start, vary, **kwargs)
        if done:
            state = "already complete" if done == total else "resuming"
            print(f"{kwargs['store']}: {state}, {done} of {total} chunks saved earlier",
                  file=sys.stderr)
    started = time.perf_counter()
    with _sweep_progress() as bar:
        task = bar.add_task("sweep", total=None, rate="-")

        def update(done: int, total: int) -> None:
            elapsed = time.perf_counter() - started
            bar.update(task, completed=done, total=total,
                       rate=f"{done / elapsed:,.0f}" if elapsed > 0 else "-")

        return run(robot, start, vary, progress=update, **kwargs)


def print_sweep_summary(dataset) -> None:
    """Outcome counts and the best points for distance and survival time."""
    import numpy as np
    from rich.console import Console
    from rich.table import Table

    from pogo.result import Outcome

    console = Console()
    outcome = dataset["outcome"].values
    total = outcome.size
    table = Table(title=f"{total} runs", show_lines=False)
    table.add_column("outcome")
    table.add_column("runs", justify="right")
    table.add_column("share", justify="right")
    for item in sorted(Outcome, key=lambda o: o.code):
        count = int(np.count_nonzero(outcome == item.code))
        if count:
            table.add_row(item.value, str(count), f"{100 * count / total:.1f} %")
    console.print(table)
    valid = outcome != Outcome.INVALID.code
    if not valid.any():
        console.print("no valid start in this sweep")
        return
    dims = list(dataset["outcome"].dims)
    for var, label in (("distance", "furthest"), ("time", "longest survival")):
        values = np.where(valid, dataset[var].values, -np.inf)
        index = np.unravel_index(int(np.argmax(values)), values.shape)
        ties = int(np.count_nonzero(values == values[index]))
        where = ", ".join(f"{d} = {dataset[d].values[i]:.6g} {dataset[d].attrs.get('units', '')}"
                          for d, i in zip(dims, index, strict=True))
        unit = dataset[var].attrs.get("units", "")
        extra = f" (and {ties - 1} more points with the same value)" if ties > 1 else ""
        console.print(f"{label}: {var} = {values[index]:.6g} {unit} at {where}, "
                      f"{Outcome.from_code(int(outcome[index])).value}{extra}")


@app.command()
def sweep(
    vary: Annotated[list[str], typer.Option(
        "--vary", metavar="NAME=START:STOP:NUM|NAME=V1,V2,...",
        help="A quantity to vary (stiffness, leg_length, mass, gravity, x, xdot, y, ydot, "
        "theta; SI units) over NUM points from START to STOP, both included, or over a "
        "list. Repeat for more dimensions.", rich_help_panel="Sweep")],
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", metavar="FILE", help="Write the dataset: FILE.zarr (written chunk by "
        "chunk, resumable: run the same command again) or FILE.nc (netCDF).",
        rich_help_panel="Sweep")] = None,
    stiffness: Stiffness = None,
    leg_length: LegLength = None,
    mass: Mass = None,
    gravity: Gravity = 9.81,
    x: X = None,
    xdot: Xdot = None,
    y: Y = None,
    ydot: Ydot = None,
    theta: Theta = None,
    thetadot: Thetadot = None,
    state: SeedState = None,
    t_max: TMax = 10.0,
    max_hops: MaxHops = None,
    integrator: IntegratorOpt = Integrator.rkn1210,
    dt: Dt = DEFAULT_DT,
    rtol: Rtol = DEFAULT_RTOL,
    workers: Annotated[int | None, typer.Option(
        "--workers", help="Local threads, or workers of --dask. Default: all cores.",
        rich_help_panel="Sweep", show_default=False)] = None,
    scheduler: Annotated[str | None, typer.Option(
        "--scheduler", metavar="ADDRESS", help="Run the chunks as tasks on this Dask "
        "scheduler (e.g. tcp://10.0.0.5:8786).", rich_help_panel="Sweep")] = None,
    use_dask: Annotated[bool, typer.Option(
        "--dask", help="Start a local Dask cluster for the sweep.",
        rich_help_panel="Sweep")] = False,
    chunk_points: Annotated[int | None, typer.Option(
        "--chunk-points", help="Points per chunk, the unit of work and of resumption. "
        "[default: 4096]", rich_help_panel="Sweep", show_default=False)] = None,
) -> None:
    """Run a parameter study: a grid of runs, saved as a labelled dataset.

    Every option of simulate sets the fixed values (default: the seed's example).
    Example, the seed's figures 4-5 at a running speed:
    pogo sweep --vary leg_length=0.2:0.6:50 --vary stiffness=50:1000:50 --xdot 3.5 --ydot 0
    --theta 1.9 --t-max 10 --out study.zarr
    """
    robot, start = _build(stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta,
                          thetadot, state)
    grid = _parse_vary(vary)
    if out is not None and out.suffix.lower() not in (".zarr", ".nc"):
        raise ParameterError("--out", str(out), "a file name ending in .zarr or .nc")
    _check_writable(out, "--out")
    try:
        dataset = run_sweep_with_progress(
            robot, start, grid, t_max=t_max, max_hops=max_hops, integrator=integrator.value,
            rtol=rtol, dt=dt, store=out, workers=workers, scheduler=scheduler, dask=use_dask,
            chunk_points=chunk_points)
    except KeyboardInterrupt as stop:
        from pogo.sweep import SweepInterrupted

        if isinstance(stop, SweepInterrupted):
            print(f"pogo: interrupted: {stop.done} of {stop.total} chunks are saved in "
                  f"{stop.store}; run the same command again to resume", file=sys.stderr)
        else:
            print("pogo: interrupted: nothing saved (give --out FILE.zarr to keep finished "
                  "chunks)", file=sys.stderr)
        raise typer.Exit(130) from None
    print_sweep_summary(dataset)
    if out is not None:
        typer.echo(f"wrote sweep: {out}")


@app.command()
def plot(
    file: Annotated[Path, typer.Argument(help="A sweep written by pogo sweep (.nc or .zarr).")],
    var: Annotated[str, typer.Option(
        "--var", help="What to show: distance, time, hops, energy_error, steps or outcome.")]
    = "distance",
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", metavar="FILE", help="Image to write (.png, .pdf, .svg). "
        "[default: FILE with the variable and .png]", show_default=False)] = None,
) -> None:
    """Plot a sweep: a heatmap over two varied quantities or a line over one, outcomes shown."""
    from pogo.plot import plot_sweep

    if not file.exists():
        raise ParameterError("FILE", str(file), "an existing .nc or .zarr sweep")
    dataset = _open_sweep(file)
    target = out or file.with_name(f"{file.stem}_{var}.png")
    _check_writable(target, "--out", image=True)
    try:
        plot_sweep(dataset, var, target)
    except ValueError as error:
        raise ParameterError("--var", var, str(error)) from None
    typer.echo(f"wrote plot: {target}")


def _open_sweep(file: Path):
    import xarray as xr

    try:
        if file.suffix.lower() == ".zarr":
            return xr.open_zarr(file).load()
        return xr.load_dataset(file, engine="h5netcdf")
    except Exception as error:
        raise ParameterError("FILE", str(file), "a sweep file pogo can read",
                             f"{type(error).__name__}: {error}") from None


@app.command()
def reproduce(
    out: Annotated[Path, typer.Option(
        "--out", "-o", metavar="DIR", help="Folder for the figures, their data (.nc) and "
        "report.md / report.html.")] = Path("pogo-study"),
    resolution: Annotated[int, typer.Option(
        "--resolution", help="Points per axis of the leg length × spring constant maps; "
        "the angle and speed scans use four times as many (>= 2).")] = 100,
    workers: Annotated[int | None, typer.Option(
        "--workers", help="Threads to use. Default: all cores.", show_default=False)] = None,
) -> None:
    """Reproduce the seed study in one command: its figures 2-7, the same at a running
    speed, Euler next to the exact simulator, and a report of each claim against the physics.
    """
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from pogo.reproduce import reproduce as run

    if resolution < 2:
        raise ParameterError("--resolution", resolution, "an integer >= 2")
    if out.exists() and not out.is_dir():
        raise ParameterError("--out", str(out), "a folder (this is a file)")
    _check_writable(out / "report.md" if out.exists() else out, "--out")
    with Progress(TextColumn("{task.description:<44}"), BarColumn(), MofNCompleteColumn(),
                  TimeElapsedColumn(), console=Console(stderr=True)) as bar:
        def stage(name: str):
            task = bar.add_task(name, total=None)

            def update(done: int, total: int) -> None:
                bar.update(task, completed=done, total=total)
            bar.update(task, total=1, completed=1)
            return update

        report = run(out, resolution=resolution, workers=workers, stage=stage)
    typer.echo(f"running speed used for the repeated study: {report.running_speed:g} m/s")
    typer.echo(f"wrote {len(report.files)} files in {report.seconds:.0f} s; "
               f"open {out / 'report.html'}")


@app.command()
def gait(
    stiffness: Stiffness = None,
    leg_length: LegLength = None,
    mass: Mass = None,
    gravity: Gravity = 9.81,
    theta: Annotated[float | None, typer.Option(
        "--theta", help="Touchdown (incident) angle θ, rad, 0 < θ < π. Default: 2.",
        show_default=False)] = None,
    attack_angle: Annotated[float | None, typer.Option(
        "--attack-angle", help="The literature's angle of attack α0 = π − θ, degrees "
        "(instead of --theta).")] = None,
    energy: Annotated[float | None, typer.Option(
        "--energy", help="Total energy E, J (instead of --speed and --apex-height).")] = None,
    speed: Annotated[float, typer.Option(
        "--speed", help="Forward speed at the apex, m/s (with --apex-height sets E).")] = 5.3,
    apex_height: Annotated[float, typer.Option(
        "--apex-height", help="Apex height, m (with --speed sets E).")] = 0.5,
    as_json: Annotated[bool, typer.Option(
        "--json", help="Print one JSON object {fixed_points: [...], ...} and nothing else.")]
    = False,
    plot: Annotated[Path | None, typer.Option(
        "--plot", metavar="FILE", help="Write the return map with the diagonal and a cobweb "
        "of hops (.png, .pdf, .svg).")] = None,
    start_height: Annotated[float | None, typer.Option(
        "--start-height", help="Apex height where the cobweb starts, m. Default: between "
        "the fixed points.", show_default=False)] = None,
    use_map: Annotated[bool, typer.Option(
        "--map", help="Compute a stability map over the --vary quantities instead.")] = False,
    vary: Annotated[list[str] | None, typer.Option(
        "--vary", metavar="NAME=START:STOP:NUM", help="With --map: theta, stiffness, "
        "leg_length or mass (SI units); one or two.")] = None,
    out: Annotated[Path | None, typer.Option(
        "--out", "-o", metavar="FILE", help="With --map: the dataset (.nc), and a heatmap "
        "beside it (.png).")] = None,
    n_scan: Annotated[int, typer.Option(
        "--n-scan", help="Apex heights scanned for fixed points (>= 2).")] = 200,
) -> None:
    """Periodic gaits: the apex return map's fixed points, their stability, and maps.

    The robot defaults to the seed's (k = 200 N/m, l0 = 0.5 m, m = 0.3 kg), the
    energy to that of an apex at 0.5 m moving at 5.3 m/s, about the running speed
    that pogo reproduce finds for it.
    """
    import math

    from pogo.gait import energy_from, fixed_points, stability_map

    if theta is not None and attack_angle is not None:
        raise ParameterError("--attack-angle", attack_angle, "not given together with --theta")
    if attack_angle is not None:
        theta = math.pi - math.radians(attack_angle)
    theta = 2.0 if theta is None else theta
    k = SEED_EXAMPLE[0] if stiffness is None else stiffness
    length = SEED_EXAMPLE[1] if leg_length is None else leg_length
    m = SEED_EXAMPLE[2] if mass is None else mass
    robot = Pogo(stiffness=k, leg_length=length, mass=m, gravity=gravity)
    if energy is None:
        energy = energy_from(robot, apex_height, speed)
    if n_scan < 2:
        raise ParameterError("--n-scan", n_scan, "an integer >= 2")
    if use_map:
        if not vary:
            raise ParameterError("--vary", vary, "one or two NAME=START:STOP:NUM with --map")
        grid = _parse_vary(vary)
        if out is not None and out.suffix.lower() != ".nc":
            raise ParameterError("--out", str(out), "a file name ending in .nc")
        _check_writable(out, "--out")
        dataset = stability_map(robot, energy, grid, theta=theta if "theta" not in grid else None,
                                n_scan=min(n_scan, 64))
        counts = dataset["n_fixed_points"].values
        stable = dataset["stable_height"].notnull().values
        typer.echo(f"{counts.size} points: {int(stable.sum())} with a stable gait, "
                   f"{int((counts > 0).sum())} with any; "
                   f"{dataset.attrs['map_evaluations']} apex-map evaluations in "
                   f"{dataset.attrs['compute_seconds']:.2f} s")
        if out is not None:
            from pogo.plot import plot_sweep

            dataset.to_netcdf(out, engine="h5netcdf")
            image = out.with_suffix(".png")
            plot_sweep(dataset, "stable_multiplier", image,
                       title="multiplier dP/dy of the stable gait (grey: no stable gait)")
            typer.echo(f"wrote stability map: {out} and {image}")
        return
    _check_writable(plot, "--plot", image=True)
    gaits = fixed_points(robot, theta, energy, n_scan=n_scan)
    if plot is not None:
        from pogo.plot import plot_return_map

        plot_return_map(robot, theta, energy, plot, start_height=start_height)
    if as_json:
        payload = {
            "fixed_points": [g.to_dict() for g in gaits],
            "theta": theta, "attack_angle_deg": math.degrees(math.pi - theta),
            "energy": energy, "relative_energy": energy / (m * gravity * length),
            "params": {"stiffness": k, "leg_length": length, "mass": m, "gravity": gravity,
                       "dimensionless_stiffness": robot.dimensionless_stiffness},
            "admissible_heights": [length * math.sin(theta), energy / (m * gravity)],
        }
        sys.stdout.write(json.dumps(payload) + "\n")
        return
    from rich.console import Console
    from rich.table import Table

    console = Console()
    console.print(f"θ = {theta:.6g} rad (α0 = {math.degrees(math.pi - theta):.4g}°), E = "
                  f"{energy:.6g} J (E/(m g l0) = {energy / (m * gravity * length):.4g}), "
                  f"k·l0/(m g) = {robot.dimensionless_stiffness:.4g}; apex heights from "
                  f"{length * math.sin(theta):.4g} to {energy / (m * gravity):.4g} m")
    if not gaits:
        console.print("no periodic gait: the apex map has no fixed point here")
    else:
        table = Table(title="periodic gaits (fixed points of the apex map)")
        for column in ("apex height (m)", "apex speed (m/s)", "dP/dy", "stable",
                       "stance time (s)", "liftoff angle (rad)", "peak leg force (N)"):
            table.add_column(column, justify="right")
        for g in gaits:
            table.add_row(f"{g.apex_height:.8g}", f"{g.apex_speed:.6g}",
                          f"{g.multiplier:.5g} ± {g.multiplier_error:.1g}",
                          "yes" if g.stable else "no", f"{g.stance_time:.5g}",
                          f"{g.liftoff_angle:.6g}", f"{g.peak_leg_force:.5g}")
        console.print(table)
    if plot is not None:
        typer.echo(f"wrote return map: {plot}")


def _click_class(name: str) -> type[Exception]:
    """A click exception class, wherever this typer version keeps click."""
    return next(c for c in typer.BadParameter.__mro__ if c.__name__ == name)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``pogo`` console script.

    Usage errors and invalid values print one line on stderr and exit with
    status 2, without a traceback.
    """
    os.environ.setdefault("MPLBACKEND", "Agg")
    command = typer.main.get_command(app)
    usage_error = _click_class("UsageError")
    try:
        code = command.main(args=argv, prog_name="pogo", standalone_mode=False)
    except usage_error as error:
        if type(error).__name__ == "NoArgsIsHelpError":
            # click has printed the help already
            return 0
        where = f" (see '{error.ctx.command_path} --help')" if error.ctx is not None else ""
        message = " ".join(error.format_message().split())
        print(f"pogo: error: {message}{where}", file=sys.stderr)
        return 2
    except (ParameterError, SweepStoreError) as error:
        print(f"pogo: error: {error}", file=sys.stderr)
        return 2
    except (typer.Abort, KeyboardInterrupt):
        print("pogo: interrupted", file=sys.stderr)
        return 130
    except OSError as error:
        print(f"pogo: error: {error.strerror or error}: {error.filename or ''}".rstrip(": "),
              file=sys.stderr)
        return 1
    except Exception as error:
        if os.environ.get("POGO_DEBUG"):
            raise
        print(f"pogo: internal error: {type(error).__name__}: {error} (please report it; "
              "POGO_DEBUG=1 shows the traceback)", file=sys.stderr)
        return 1
    return code if isinstance(code, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
