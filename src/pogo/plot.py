"""Figures of a run: the seed's figure 2 (state over time) and figure 3 (path).

Figures are built with :class:`matplotlib.figure.Figure` directly, so they
need no GUI backend and display in notebooks as they are.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from pogo.result import Result

__all__ = ["plot_path", "plot_state", "stance_intervals"]

STANCE_COLOR = "#f2d7a6"
LEG_TOUCHDOWN_COLOR = "#1f77b4"
LEG_LIFTOFF_COLOR = "#d62728"


def _require_trajectory(result: Result):
    if result.trajectory is None or len(result.trajectory) == 0:
        raise ValueError("result has no trajectory: simulate with an output_step to plot it")
    return result.trajectory


def stance_intervals(result: Result) -> list[tuple[float, float]]:
    """The (start, end) times of each stance phase, s, from the run's events."""
    intervals = []
    start = None
    for event in result.events:
        if event.kind == "touchdown":
            start = event.t
        elif event.kind == "liftoff" and start is not None:
            intervals.append((start, event.t))
            start = None
    if start is not None:
        intervals.append((start, result.time))
    return intervals


def _title(result: Result) -> str:
    robot, state = result.robot, result.initial_state
    return (
        f"k = {robot.stiffness:g} N/m, l0 = {robot.leg_length:g} m, m = {robot.mass:g} kg; "
        f"start ẋ = {state.xdot:g} m/s, y = {state.y:g} m, ẏ = {state.ydot:g} m/s, "
        f"θ_I = {state.theta:g} rad\n{result.outcome.value} at t = {result.time:.4g} s "
        f"after {result.hops} hops ({result.integrator})"
    )


def plot_state(result: Result, path: str | Path | None = None, dpi: int = 120) -> Figure:
    """The run's state over time (the seed's figure 2), stance phases shaded.

    Panels: leg length, leg angle, position, velocity, and the relative energy
    change, which is the integrator's error alone.

    Parameters
    ----------
    result : Result
        A run with a trajectory.
    path : str or Path, optional
        Where to save the figure (format from the suffix: .png, .pdf, .svg).
    dpi : int, optional
        Resolution of a saved raster image.
    """
    traj = _require_trajectory(result)
    t = traj.t
    fig = Figure(figsize=(9, 10), layout="constrained")
    axes = fig.subplots(5, 1, sharex=True)
    energy = traj.energy
    e0 = energy[0] if energy[0] != 0 else 1.0
    panels = [
        ([("leg_length", traj.leg_length)], "leg length l (m)"),
        ([("theta", traj.theta)], "leg angle θ (rad)"),
        ([("x", traj.x), ("y", traj.y)], "position (m)"),
        ([("ẋ", traj.xdot), ("ẏ", traj.ydot)], "velocity (m/s)"),
        ([("(E − E0)/E0", (energy - energy[0]) / e0)], "relative energy change"),
    ]
    intervals = stance_intervals(result)
    for ax, (series, label) in zip(axes, panels, strict=True):
        for start, end in intervals:
            ax.axvspan(start, end, color=STANCE_COLOR, lw=0)
        for name, values in series:
            ax.plot(t, values, lw=1.2, label=name)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if len(series) > 1:
            ax.legend(loc="upper right", fontsize=8)
    axes[1].axhline(math.pi / 2, color="0.5", lw=0.8, ls="--", label="θ = π/2")
    axes[1].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time t (s)")
    axes[-1].ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
    axes[0].set_title(_title(result), fontsize=9)
    if any(end > start for start, end in intervals):
        from matplotlib.patches import Patch

        axes[0].legend(handles=[Patch(color=STANCE_COLOR, label="stance")],
                       loc="upper right", fontsize=8)
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


def plot_path(result: Result, path: str | Path | None = None, dpi: int = 120) -> Figure:
    """The path of the mass (the seed's figure 3), legs drawn at touchdowns and liftoffs.

    Parameters
    ----------
    result : Result
        A run with a trajectory.
    path : str or Path, optional
        Where to save the figure.
    dpi : int, optional
        Resolution of a saved raster image.
    """
    traj = _require_trajectory(result)
    fig = Figure(figsize=(10, 4), layout="constrained")
    ax = fig.subplots()
    stance = traj.stance > 0
    ax.plot(traj.x, traj.y, color="0.2", lw=1.2, label="mass")
    ax.plot(np.where(stance, traj.x, np.nan), np.where(stance, traj.y, np.nan),
            color="#ff7f0e", lw=2.0, label="mass in stance")
    drawn = set()
    for event in result.events:
        if event.kind not in ("touchdown", "liftoff"):
            continue
        foot_x = event.x - event.leg_length * math.cos(event.theta)
        foot_y = event.y - event.leg_length * math.sin(event.theta)
        color = LEG_TOUCHDOWN_COLOR if event.kind == "touchdown" else LEG_LIFTOFF_COLOR
        label = f"leg at {event.kind}" if event.kind not in drawn else None
        drawn.add(event.kind)
        ax.plot([foot_x, event.x], [foot_y, event.y], color=color, lw=1.0, label=label)
    end = result.terminal_event
    ax.plot([end.x], [end.y], marker="x", color="k", ms=8, ls="none",
            label=f"end: {result.outcome.value}")
    ax.axhline(0.0, color="saddlebrown", lw=2)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    x_span = float(np.ptp(np.concatenate([traj.x, traj.foot_x])))
    y_top = max(float(np.max(traj.y)), result.robot.leg_length)
    if x_span <= 12.0 * y_top:
        # true proportions while the run is short enough to show them
        ax.set_aspect("equal", adjustable="box")
    ax.set_ylim(-0.05 * y_top, 1.15 * y_top)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(_title(result), fontsize=9)
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


OUTCOME_COLORS = {
    "survived": "#2ca02c", "fell_back": "#d62728", "tripped": "#ff7f0e",
    "collapsed": "#9467bd", "invalid": "#c7c7c7", "error": "#000000",
}


def _axis_label(dataset, name: str) -> str:
    attrs = dataset[name].attrs
    label = attrs.get("long_name", name)
    units = attrs.get("units")
    return f"{label} ({units})" if units and units != "1" else label


def plot_sweep(dataset, var: str = "distance", path: str | Path | None = None,
               dpi: int = 120, title: str | None = None) -> Figure:
    """A sweep as a heatmap (two varied quantities) or a line (one), outcomes shown.

    Parameters
    ----------
    dataset : xarray.Dataset
        A result of :func:`pogo.sweep` (or a file of one, opened with xarray).
    var : str
        The variable to show: ``distance``, ``time``, ``hops``, ``energy_error``,
        ``steps`` or ``outcome``.
    path : str or Path, optional
        Where to save the figure.
    title : str, optional
        Figure title (default: from the dataset's attributes).
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.patches import Patch

    if var not in dataset.data_vars:
        raise ValueError(f"{var!r} is not in this sweep: choose one of "
                         f"{', '.join(map(str, dataset.data_vars))}")
    dims = list(dataset[var].dims)
    if len(dims) not in (1, 2):
        raise ValueError(f"plot needs one or two varied quantities, this sweep has {len(dims)}: "
                         "select a slice first (dataset.sel(...))")
    if "outcome" not in dataset:
        return _plot_plain(dataset, var, dims, path, dpi, title)
    meanings = dataset["outcome"].attrs.get("flag_meanings", "").split()
    codes_ = list(np.asarray(dataset["outcome"].attrs.get("flag_values", range(len(meanings)))))
    colors = [OUTCOME_COLORS.get(m, "#000000") for m in meanings]
    outcome = dataset["outcome"].values
    present = sorted({int(v) for v in np.unique(outcome)})
    legend = [Patch(color=colors[codes_.index(c)], label=meanings[codes_.index(c)])
              for c in present if c in codes_]
    heading = title or (
        f"{var} over {' × '.join(dims)} ({dataset.attrs.get('integrator', '')}, "
        f"t_max = {dataset.attrs.get('t_max', '?')} s)")

    if len(dims) == 1:
        fig = Figure(figsize=(8, 4.5), layout="constrained")
        ax = fig.subplots()
        x = dataset[dims[0]].values
        y = dataset[var].values
        ax.plot(x, y, color="0.4", lw=1)
        for code in present:
            mask = outcome == code
            ax.plot(x[mask], y[mask], "o", ms=4, ls="none",
                    color=colors[codes_.index(code)] if code in codes_ else "k")
        ax.set_xlabel(_axis_label(dataset, dims[0]))
        ax.set_ylabel(_axis_label(dataset, var))
        ax.grid(alpha=0.3)
        ax.legend(handles=legend, title="outcome", fontsize=8)
        ax.set_title(heading, fontsize=9)
    else:
        fig = Figure(figsize=(12, 4.8), layout="constrained")
        ax_value, ax_outcome = fig.subplots(1, 2)
        ydim, xdim = dims
        xs, ys = dataset[xdim].values, dataset[ydim].values
        values = np.where(outcome == codes_[meanings.index("invalid")], np.nan,
                          dataset[var].values.astype(float)) if "invalid" in meanings \
            else dataset[var].values.astype(float)
        mesh = ax_value.pcolormesh(xs, ys, values, shading="nearest", cmap="viridis")
        fig.colorbar(mesh, ax=ax_value, label=_axis_label(dataset, var))
        ax_value.set_title(heading + "\n(grey: start not valid)", fontsize=9)
        ax_value.set_facecolor("#e0e0e0")
        cmap = ListedColormap(colors)
        norm = BoundaryNorm(np.arange(len(colors) + 1) - 0.5, len(colors))
        ax_outcome.pcolormesh(xs, ys, outcome, shading="nearest", cmap=cmap, norm=norm)
        ax_outcome.legend(handles=legend, title="outcome", fontsize=8, loc="upper right")
        ax_outcome.set_title("outcome of each run", fontsize=9)
        for ax in (ax_value, ax_outcome):
            ax.set_xlabel(_axis_label(dataset, xdim))
            ax.set_ylabel(_axis_label(dataset, ydim))
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


def _plot_plain(dataset, var, dims, path, dpi, title) -> Figure:
    """A variable over one or two dimensions, for datasets without outcomes (gait maps)."""
    fig = Figure(figsize=(8, 5.5), layout="constrained")
    ax = fig.subplots()
    heading = title or f"{var} over {' × '.join(dims)}"
    if len(dims) == 1:
        ax.plot(dataset[dims[0]].values, dataset[var].values, "o-", ms=3)
        ax.set_xlabel(_axis_label(dataset, dims[0]))
        ax.set_ylabel(_axis_label(dataset, var))
        ax.grid(alpha=0.3)
    else:
        ydim, xdim = dims
        mesh = ax.pcolormesh(dataset[xdim].values, dataset[ydim].values,
                             dataset[var].values.astype(float), shading="nearest",
                             cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=_axis_label(dataset, var))
        ax.set_xlabel(_axis_label(dataset, xdim))
        ax.set_ylabel(_axis_label(dataset, ydim))
        ax.set_facecolor("#e0e0e0")
    ax.set_title(heading + ("\n(grey: none)" if len(dims) == 2 and title is None else ""),
                 fontsize=9)
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig


def plot_return_map(robot, theta: float, energy: float, path: str | Path | None = None,
                    start_height: float | None = None, n_hops: int = 20, n: int = 400,
                    dpi: int = 120) -> Figure:
    """The apex return map with the diagonal, its fixed points, and a cobweb of hops.

    Parameters
    ----------
    robot : Pogo
    theta : float
        Touchdown angle, rad.
    energy : float
        Total energy, J.
    start_height : float, optional
        Apex height (m) where the cobweb starts; default: between the fixed points.
    n_hops : int
        Hops drawn in the cobweb.
    """
    from pogo.gait import apex_map, fixed_points

    lo = robot.leg_length * math.sin(theta)
    hi = energy / (robot.mass * robot.gravity)
    heights = np.linspace(lo, hi, n + 2)[1:-1]
    sampled = apex_map(robot, theta, energy, heights)
    gaits = fixed_points(robot, theta, energy)
    fig = Figure(figsize=(6.5, 6), layout="constrained")
    ax = fig.subplots()
    ax.plot(heights, sampled.next_heights, color="#1f77b4", lw=1.5, label="apex map P(y)")
    ax.plot([lo, hi], [lo, hi], color="0.5", ls="--", lw=1, label="P(y) = y")
    for gait in gaits:
        ax.plot(gait.apex_height, gait.apex_height, "o", ms=8,
                color="#2ca02c" if gait.stable else "#d62728",
                mfc="#2ca02c" if gait.stable else "none",
                label=f"{'stable' if gait.stable else 'unstable'} gait y = "
                      f"{gait.apex_height:.4g} m, dP/dy = {gait.multiplier:.3g}")
    if start_height is None and gaits:
        start_height = gaits[0].apex_height + 0.5 * (
            (gaits[1].apex_height if len(gaits) > 1 else hi) - gaits[0].apex_height)
    if start_height is not None:
        y = float(start_height)
        xs, ys = [y], [lo]
        for _ in range(n_hops):
            nxt = apex_map(robot, theta, energy, [y]).next_heights[0]
            if not np.isfinite(nxt):
                break
            xs += [y, nxt]
            ys += [nxt, nxt]
            y = nxt
        ax.plot(xs, ys, color="#ff7f0e", lw=0.9, label=f"hops from y = {start_height:.4g} m")
    failed = ~np.isfinite(sampled.next_heights)
    if failed.any():
        ax.plot(heights[failed], np.full(failed.sum(), lo), "|", color="#d62728", ms=6,
                label="hop fails")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("apex height $y_n$ (m)")
    ax.set_ylabel("next apex height $y_{n+1}$ (m)")
    ax.set_title(f"k = {robot.stiffness:.4g} N/m, l0 = {robot.leg_length:g} m, "
                 f"m = {robot.mass:g} kg, θ = {theta:.4g} rad (α0 = "
                 f"{math.degrees(math.pi - theta):.3g}°), E = {energy:.4g} J", fontsize=8)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    if path is not None:
        fig.savefig(path, dpi=dpi)
    return fig
