"""An animation of the stick robot hopping, as GIF or (where ffmpeg exists) MP4."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter
from matplotlib.figure import Figure

from pogo.result import Result

__all__ = ["animate", "ffmpeg_available"]


def ffmpeg_available() -> bool:
    """Whether an ``ffmpeg`` executable is on the PATH (needed for MP4)."""
    return shutil.which("ffmpeg") is not None


def animate(result: Result, path: str | Path, fps: int = 30, speed: float = 1.0,
            dpi: int = 80, max_frames: int = 1500) -> Path:
    """Write an animation of the run: the leg, the mass, its trail and the ground.

    Parameters
    ----------
    result : Result
        A run with a trajectory.
    path : str or Path
        Output file, ``.gif`` or ``.mp4`` (MP4 needs ffmpeg).
    fps : int, optional
        Frames per second of the animation.
    speed : float, optional
        Simulated seconds per second of animation (0.25 is slow motion).
    dpi : int, optional
        Resolution.
    max_frames : int, optional
        Upper bound on frames; a longer run is shown faster.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ValueError
        For an unknown suffix, MP4 without ffmpeg, or a run without trajectory.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"animation file must end in .gif or .mp4, not {path.name!r}")
    if suffix == ".mp4" and not ffmpeg_available():
        raise ValueError("MP4 output needs ffmpeg on the PATH; write a .gif instead")
    if fps <= 0 or not math.isfinite(speed) or speed <= 0:
        raise ValueError("fps and speed must be positive")
    traj = result.trajectory
    if traj is None or len(traj) == 0:
        raise ValueError("result has no trajectory: simulate with an output_step")

    t = traj.t
    frame_dt = speed / fps
    n_frames = int(min(max_frames, max(2, math.floor(t[-1] / frame_dt) + 1)))
    frame_times = np.linspace(t[0], t[-1], n_frames)
    index = np.clip(np.searchsorted(t, frame_times), 0, len(t) - 1)

    x, y = traj.x, traj.y
    foot_x = traj.foot_x
    foot_y = y - traj.leg_length * np.sin(traj.theta)
    robot = result.robot
    margin = robot.leg_length
    fig = Figure(figsize=(8, 3.2), layout="constrained")
    ax = fig.subplots()
    ax.set_xlim(min(x.min(), foot_x.min()) - margin, max(x.max(), foot_x.max()) + margin)
    ax.set_ylim(-0.1 * margin, max(y.max(), robot.leg_length) + 0.3 * margin)
    ax.set_aspect("equal")
    ax.axhline(0.0, color="saddlebrown", lw=2)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    (trail,) = ax.plot([], [], color="0.6", lw=0.8)
    (leg,) = ax.plot([], [], color="#1f77b4", lw=2.5)
    (mass,) = ax.plot([], [], "o", color="#d62728", ms=10)
    label = ax.text(0.01, 0.95, "", transform=ax.transAxes, va="top", fontsize=9)

    def draw(frame: int):
        i = index[frame]
        trail.set_data(x[: i + 1], y[: i + 1])
        leg.set_data([foot_x[i], x[i]], [foot_y[i], y[i]])
        mass.set_data([x[i]], [y[i]])
        phase = "stance" if traj.stance[i] > 0 else "flight"
        label.set_text(f"t = {t[i]:.3f} s  {phase}")
        return trail, leg, mass, label

    animation = FuncAnimation(fig, draw, frames=n_frames, blit=False)
    writer = FFMpegWriter(fps=fps) if suffix == ".mp4" else PillowWriter(fps=fps)
    animation.save(str(path), writer=writer, dpi=dpi)
    return path
