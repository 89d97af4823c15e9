"""Running Pogo: one run with events and a trajectory, or many at once."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from pogo.core import codes, run_adaptive, run_batch, run_fixed_step
from pogo.core.tableaus import ADAPTIVE_METHODS, FIXED_STEP_METHODS, METHOD_IDS
from pogo.model import ParameterError, Pogo, State
from pogo.result import (
    FAILURE_MESSAGES,
    BatchResult,
    Event,
    Outcome,
    Result,
    Trajectory,
)

__all__ = ["DEFAULT_DT", "DEFAULT_RTOL", "INTEGRATORS", "simulate", "simulate_batch"]

INTEGRATORS = (*ADAPTIVE_METHODS, *FIXED_STEP_METHODS)
DEFAULT_INTEGRATOR = "rkn1210"
DEFAULT_RTOL = 1e-12
DEFAULT_DT = 1e-4
DEFAULT_OUTPUT_STEP = 1e-3
MAX_SAMPLES = 10_000_000
RTOL_RANGE = (1e-15, 1e-3)


def check_settings(t_max, max_hops, integrator, rtol, dt, output_step):
    try:
        t_max = float(t_max)
    except (TypeError, ValueError):
        raise ParameterError("t_max", t_max, "a finite number of seconds > 0") from None
    if not math.isfinite(t_max) or t_max <= 0.0:
        raise ParameterError("t_max", t_max, "a finite number of seconds > 0")
    if max_hops is not None:
        if isinstance(max_hops, bool) or not isinstance(max_hops, (int, np.integer)):
            raise ParameterError("max_hops", max_hops, "an integer >= 0 (or no hop limit)")
        if max_hops < 0:
            raise ParameterError("max_hops", max_hops, "an integer >= 0 (or no hop limit)")
        max_hops = int(max_hops)
    if integrator not in INTEGRATORS:
        raise ParameterError("integrator", integrator, "one of " + ", ".join(INTEGRATORS))
    rtol = float(rtol)
    if not (RTOL_RANGE[0] <= rtol <= RTOL_RANGE[1]):
        raise ParameterError("rtol", rtol, f"between {RTOL_RANGE[0]:g} and {RTOL_RANGE[1]:g}")
    dt = float(dt)
    if not math.isfinite(dt) or dt <= 0.0 or dt > t_max:
        raise ParameterError("dt", dt, f"a finite step > 0 s and <= t_max = {t_max:g} s")
    if output_step is not None:
        output_step = float(output_step)
        if not math.isfinite(output_step) or output_step <= 0.0:
            raise ParameterError("output_step", output_step, "None or a finite step > 0 s")
        if t_max / output_step > MAX_SAMPLES:
            raise ParameterError(
                "output_step", output_step,
                f">= t_max / {MAX_SAMPLES:.0e} = {t_max / MAX_SAMPLES:.3g} s "
                "(or None for no trajectory)",
            )
    return t_max, max_hops, rtol, dt, output_step


def simulate(
    robot: Pogo,
    state: State,
    t_max: float = 10.0,
    max_hops: int | None = None,
    *,
    integrator: str = DEFAULT_INTEGRATOR,
    rtol: float = DEFAULT_RTOL,
    dt: float = DEFAULT_DT,
    output_step: float | None = DEFAULT_OUTPUT_STEP,
) -> Result:
    """Simulate Pogo hopping from a flight state until it falls or a limit is reached.

    Flight is solved in closed form (seed eqs. 1–2). Stance (eqs. 7–8) is
    integrated about the fixed foot by an adaptive embedded Runge–Kutta–
    Nyström pair, and every touchdown, liftoff, fall and trip is located to
    rounding precision. The fixed-step integrators reproduce the seed's own
    stepping for comparison.

    Parameters
    ----------
    robot : Pogo
        Spring constant, leg length, mass and gravity.
    state : State
        Start state, in flight with the foot at or above the ground. Its
        ``theta`` is the incident angle θ_I that every flight returns to.
    t_max : float, optional
        Time limit, s (default 10).
    max_hops : int, optional
        End the run at the apex after this many liftoffs (0: at the first
        apex). ``None`` (default) for no hop limit.
    integrator : {"rkn1210", "rkn86", "euler", "rk4"}, optional
        ``"rkn1210"`` (default) and ``"rkn86"`` are the Dormand–El-Mikkawy–
        Prince RKN12(10) and RKN8(6) pairs; ``"euler"`` is the seed's fixed-step
        forward Euler, ``"rk4"`` classical RK4 with the same fixed step.
    rtol : float, optional
        Adaptive integrators: bound on each step's local error estimate,
        relative to l0 (positions) and the touchdown speed (velocities).
        The default 1e-12 conserves energy to ~1e-13 over a hundred hops.
    dt : float, optional
        Fixed-step integrators: the time step, s (default 1e-4).
    output_step : float or None, optional
        Trajectory sampling step, s (default 1 ms); ``None`` for no trajectory.

    Returns
    -------
    Result
        Outcome and why, time, hops, distance, energy error, events and trajectory.

    Raises
    ------
    ParameterError
        For an out-of-range setting; :class:`~pogo.InvalidStateError` for a
        start with the foot below the ground.

    References
    ----------
    .. [1] "Pouncing Pogo" (the seed study), eqs. 1–9.
    .. [2] J. R. Dormand, M. E. A. El-Mikkawy, P. J. Prince, IMA J. Numer.
       Anal. 7 (1987) 423–430.

    Examples
    --------
    >>> import pogo
    >>> robot = pogo.Pogo(stiffness=200, leg_length=0.5, mass=0.3)
    >>> state = pogo.State(x=0, xdot=3.5, y=0.5, ydot=0, theta=1.9)
    >>> result = pogo.simulate(robot, state, t_max=2.0)
    >>> result.outcome, result.hops
    (<Outcome.SURVIVED: 'survived'>, 12)
    """
    if not isinstance(robot, Pogo):
        raise TypeError(f"robot must be a pogo.Pogo, not {type(robot).__name__}")
    if not isinstance(state, State):
        raise TypeError(f"state must be a pogo.State, not {type(state).__name__}")
    t_max, max_hops, rtol, dt, output_step = check_settings(
        t_max, max_hops, integrator, rtol, dt, output_step)
    robot.check_start(state)

    fixed = integrator in FIXED_STEP_METHODS
    if output_step is None:
        samples = np.empty((0, codes.N_SAMPLE_COLUMNS))
        sample_dt = 0.0
    else:
        if fixed:
            output_step = max(1, round(output_step / dt)) * dt
        samples = np.empty((int(t_max / output_step) + 3, codes.N_SAMPLE_COLUMNS))
        sample_dt = output_step
    hop_limit = -1 if max_hops is None else max_hops
    args = (robot.stiffness, robot.leg_length, robot.mass, robot.gravity,
            state.x, state.xdot, state.y, state.ydot, state.theta, t_max, hop_limit)
    if fixed:
        summary, event_rows, n_samples = run_fixed_step(
            *args, dt, integrator == "rk4", sample_dt, samples, True)
    else:
        summary, event_rows, n_samples = run_adaptive(
            *args, rtol, METHOD_IDS[integrator], sample_dt, samples, True)

    outcome = Outcome.from_code(int(summary[codes.S_OUTCOME]))
    trajectory = None
    if output_step is not None:
        trajectory = Trajectory(samples[:n_samples].copy(), robot)
    final = dict(zip(codes.SUMMARY_COLUMNS[codes.S_FINAL:],
                     (float(v) for v in summary[codes.S_FINAL:]), strict=True))
    result_fields = dict(
        outcome=outcome, time=float(summary[codes.S_TIME]),
        hops=int(summary[codes.S_HOPS]), distance=float(summary[codes.S_DISTANCE]),
        energy_error=float(summary[codes.S_ENERGY_ERROR]), event_table=event_rows,
        trajectory=trajectory, robot=robot, initial_state=state, integrator=integrator,
        t_max=t_max, max_hops=max_hops, final_state=final,
    )
    if fixed:
        result_fields.update(dt=dt, steps=int(summary[codes.S_STEPS]))
    else:
        result_fields.update(rtol=rtol, stance_steps=int(summary[codes.S_STEPS]),
                             rejected_steps=int(summary[codes.S_REJECTED]))
    message = explain(outcome, int(summary[codes.S_DETAIL]), int(summary[codes.S_FAILURE]),
                      event_rows, robot, state, t_max, max_hops)
    return Result(message=message, **result_fields)


def explain(outcome: Outcome, detail: int, failure: int, event_table: np.ndarray, robot: Pogo,
            state: State, t_max: float, max_hops: int | None) -> str:
    """A sentence on why a run ended, with the numbers that decided it."""
    end = Event.from_row(event_table[-1])
    theta_i = state.theta
    td_height = robot.leg_length * math.sin(theta_i)
    kinds = event_table[:, 0]
    hop = int(np.count_nonzero(kinds == codes.TOUCHDOWN))
    at = f"t = {end.t:.6g} s"
    if outcome == Outcome.SURVIVED:
        hops = int(np.count_nonzero(kinds == codes.LIFTOFF))
        if max_hops is not None and hops >= max_hops and end.t < t_max:
            return f"Survived: reached the apex after the hop limit of {max_hops} hops at {at}."
        return f"Survived: reached the time limit t_max = {t_max:g} s after {hops} hops."
    if outcome == Outcome.FELL_BACK:
        if detail == codes.DETAIL_AT_TOUCHDOWN:
            needed = end.ydot * math.cos(theta_i) / math.sin(theta_i)
            return (
                f"Fell back at touchdown {hop} ({at}): there the leg's angular velocity is "
                f"θ̇ = {end.thetadot:+.4g} rad/s ≥ 0 with the leg at θ = {end.theta:.4g} rad "
                f"> π/2, so the mass cannot pivot forward over the foot. Vaulting needs "
                f"ẋ > ẏ·cot θ = {needed:.4g} m/s at this touchdown; Pogo has ẋ = "
                f"{end.xdot:.4g} m/s."
            )
        if detail == codes.DETAIL_BACKWARD_OVER_FOOT:
            return (
                f"Fell back in stance {hop} ({at}): the mass moved backwards across the "
                f"vertical above the foot (θ rose through π/2 with θ̇ = {end.thetadot:+.4g} "
                "rad/s), pivoting away from the direction of travel."
            )
        return (
            f"Fell back in stance {hop} ({at}): pivoting about the foot, the leg's angular "
            f"velocity rose to θ̇ = 0 while the leg still leaned back at θ = {end.theta:.4g} "
            "rad > π/2, so Pogo lacked the forward momentum to vault over the foot."
        )
    if outcome == Outcome.TRIPPED:
        if detail == codes.DETAIL_LEG_EXTENDING_AT_TOUCHDOWN:
            return (
                f"Tripped at touchdown {hop} ({at}): the mass was moving away from the foot "
                f"(l̇ = {end.leg_rate:+.4g} m/s ≥ 0), so the spring could not load and the "
                "foot drags on the ground."
            )
        if detail == codes.DETAIL_LIFTOFF_DESCENDING:
            return (
                f"Tripped at liftoff ({at}): Pogo left the ground descending (ẏ = "
                f"{end.ydot:.4g} m/s) at y = {end.y:.4g} m, at or below the touchdown height "
                f"l0·sin θ_I = {td_height:.4g} m, so with the leg at θ_I the foot cannot "
                "clear the ground."
            )
        return (
            f"Tripped at {at}: the highest point of this flight, y = {end.y:.4g} m, is at "
            f"or below the touchdown height l0·sin θ_I = {td_height:.4g} m, so with the "
            "leg at θ_I the foot cannot clear the ground."
        )
    if outcome == Outcome.COLLAPSED:
        return (
            f"Collapsed in stance {hop} ({at}): the mass reached the ground (leg at θ = "
            f"{end.theta:.4g} rad, l = {end.leg_length:.4g} m)."
        )
    reason = FAILURE_MESSAGES.get(failure, "unknown failure")
    return f"Could not be resolved at {at}: {reason}."


def _broadcast_points(stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta):
    arrays = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (
        stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta)))
    shape = arrays[0].shape
    points = np.ascontiguousarray(np.stack([a.ravel() for a in arrays], axis=1))
    return points, shape


def default_workers() -> int:
    """Cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def run_points(points: np.ndarray, t_max: float, max_hops: int | None, integrator: str,
               rtol: float, dt: float, workers: int | None = None,
               chunk_size: int | None = None,
               progress: Callable[[int], None] | None = None) -> np.ndarray:
    """Run rows ``(k, l0, m, g, x, ẋ, y, ẏ, θ)`` in compiled code on ``workers`` threads.

    Returns the kernel summaries, shape (n, ``codes.N_SUMMARY``). Each row is computed exactly
    as a single run computes it, so the result does not depend on ``workers``
    or ``chunk_size``. Without ``chunk_size`` the rows are split interleaved,
    one part per thread (see :func:`in_parallel`). ``progress`` is called with
    the number of rows finished in each part or chunk.
    """
    t_max, max_hops, rtol, dt, _ = check_settings(t_max, max_hops, integrator, rtol, dt, None)
    n = points.shape[0]
    out = np.empty((n, codes.N_SUMMARY))
    hop_limit = -1 if max_hops is None else max_hops
    method = METHOD_IDS[integrator]

    def work(rows: slice) -> None:
        if rows.step in (None, 1):
            run_batch(points[rows], t_max, hop_limit, method, rtol, dt, out[rows])
            return
        part = np.ascontiguousarray(points[rows])
        summary = np.empty((part.shape[0], codes.N_SUMMARY))
        run_batch(part, t_max, hop_limit, method, rtol, dt, summary)
        out[rows] = summary

    in_parallel(n, work, workers, chunk_size, progress, interleaved=chunk_size is None)
    return out


def in_parallel(n: int, job: Callable[[slice], None], workers: int | None = None,
                chunk_size: int | None = None,
                progress: Callable[[int], None] | None = None,
                interleaved: bool = False) -> None:
    """Call ``job`` on slices of ``range(n)`` on ``workers`` threads.

    The jobs are compiled kernels that release the GIL and write disjoint rows,
    so the result does not depend on the threads or the slicing. Slices are
    consecutive runs of ``chunk_size``, or with ``interleaved`` one per thread,
    each taking every ``workers``-th row: the parts then cost alike even when
    neighbouring rows do, and each is as long as it can be, which the
    lockstep batch kernels want (with fewer rows than threads, one row each).
    ``progress`` is called with the size of each finished slice, in order.
    """
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ParameterError("workers", workers, "an integer >= 1")
    if n == 0:
        return
    if interleaved:
        parts = max(1, min(n, workers))
        slices = [slice(k, n, parts) for k in range(parts)] if parts > 1 else [slice(0, n)]
    else:
        if chunk_size is None:
            chunk_size = max(1, min(4096, -(-n // (8 * workers))))
        slices = [slice(start, min(n, start + chunk_size))
                  for start in range(0, n, chunk_size)]

    def run(rows: slice) -> int:
        job(rows)
        return len(range(n)[rows])

    if workers == 1 or len(slices) <= 1:
        finished = map(run, slices)
        for done in finished:
            if progress is not None:
                progress(done)
        return
    with ThreadPoolExecutor(max_workers=workers) as pool:
        for done in pool.map(run, slices):
            if progress is not None:
                progress(done)


def simulate_batch(
    stiffness, leg_length, mass, x, xdot, y, ydot, theta, gravity=9.81, *,
    t_max: float = 10.0, max_hops: int | None = None, integrator: str = DEFAULT_INTEGRATOR,
    rtol: float = DEFAULT_RTOL, dt: float = DEFAULT_DT, workers: int | None = None,
    progress: Callable[[int], None] | None = None,
) -> BatchResult:
    """Simulate many robots and starts at once, inside compiled code, on all cores.

    Every argument broadcasts (numpy rules) to one shape; each point is a
    run of :func:`simulate` with the same settings, bit for bit, without
    events or trajectory. A point whose start is not a valid run is recorded
    as ``invalid`` rather than raised, so one bad corner does not stop a batch.

    Parameters
    ----------
    stiffness, leg_length, mass : array_like
        N/m, m, kg.
    x, xdot, y, ydot : array_like
        Start position (m) and velocity (m/s).
    theta : array_like
        Incident angle θ_I, rad.
    gravity : array_like, optional
        m/s².
    t_max, max_hops, integrator, rtol, dt
        As for :func:`simulate`.
    workers : int, optional
        Threads to use (default: all cores available to the process).
    progress : callable, optional
        Called with the number of points finished, part by part (one part per
        thread).

    Returns
    -------
    BatchResult

    Examples
    --------
    >>> import numpy as np, pogo
    >>> out = pogo.simulate_batch(200, 0.5, 0.3, 0, 3.5, 0.5, 0, np.linspace(1.7, 2.1, 5),
    ...                           t_max=2.0)
    >>> out.hops.tolist()
    [1, 1, 12, 3, 2]
    """
    points, shape = _broadcast_points(stiffness, leg_length, mass, gravity, x, xdot, y,
                                      ydot, theta)
    out = run_points(points, t_max, max_hops, integrator, rtol, dt, workers, progress=progress)
    return BatchResult(**summary_outputs(out, shape, missing=0))


def summary_outputs(summary: np.ndarray, shape: tuple[int, ...],
                    missing: int = -1) -> dict[str, np.ndarray]:
    """Per-point outputs from kernel summaries, reshaped; counts are ``missing`` where invalid."""
    valid = summary[:, codes.S_OUTCOME] != codes.INVALID

    def count(column: int) -> np.ndarray:
        return np.where(valid, summary[:, column], missing).astype(np.int64).reshape(shape)

    return {
        "outcome": summary[:, codes.S_OUTCOME].astype(np.int8).reshape(shape),
        "time": summary[:, codes.S_TIME].reshape(shape),
        "hops": count(codes.S_HOPS),
        "distance": summary[:, codes.S_DISTANCE].reshape(shape),
        "energy_error": summary[:, codes.S_ENERGY_ERROR].reshape(shape),
        "steps": count(codes.S_STEPS),
    }
