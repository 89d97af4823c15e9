"""Gait analysis: the apex return map, periodic gaits, their stability, basins and maps.

A passive SLIP with a fixed touchdown angle runs for ever when its apex-to-apex
map P has a stable fixed point. At fixed energy E the map is one-dimensional in
the apex height y and is defined for l0·sin θ < y < E/(m g) (MODEL.md).

References
----------
.. [1] A. Seyfarth, H. Geyer, M. Günther, R. Blickhan, "A movement criterion for
   running", J. Biomech. 35 (2002) 649–655.
.. [2] H. Geyer, "Simple models of legged locomotion based on compliant limb
   behavior", PhD thesis, Jena (2005); its parameters in R. Tedrake,
   "Underactuated Robotics", the SLIP example.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq

from pogo.core import apex as apex_core
from pogo.core.tableaus import ADAPTIVE_METHODS, METHOD_IDS
from pogo.model import ParameterError, Pogo, check_angle
from pogo.result import Outcome
from pogo.simulate import DEFAULT_INTEGRATOR, DEFAULT_RTOL, default_workers, in_parallel, simulate

__all__ = [
    "ApexMap",
    "Basin",
    "FixedPoint",
    "apex_map",
    "basin",
    "energy_from",
    "fixed_points",
    "periodic_angle",
    "periodic_stiffness",
    "stability_map",
]

NO_APEX = "no_apex"


def _outcome_name(code: int) -> str:
    return NO_APEX if code == apex_core.NO_APEX else Outcome.from_code(code).value


def _check_method(integrator: str, rtol: float) -> int:
    if integrator not in ADAPTIVE_METHODS:
        raise ParameterError("integrator", integrator,
                             "an adaptive integrator: " + ", ".join(ADAPTIVE_METHODS))
    if not 1e-15 <= float(rtol) <= 1e-3:
        raise ParameterError("rtol", rtol, "between 1e-15 and 0.001")
    return METHOD_IDS[integrator]


def _check_energy(robot: Pogo, theta: float, energy: float) -> tuple[float, float]:
    energy = float(energy)
    lo = robot.leg_length * math.sin(theta)
    hi = energy / (robot.mass * robot.gravity)
    if not math.isfinite(energy) or hi <= lo:
        raise ParameterError(
            "energy", energy,
            f"finite and > m g l0 sin θ = {robot.mass * robot.gravity * lo:.6g} J, so that an "
            "apex above the touchdown height exists")
    return lo, hi


def energy_from(robot: Pogo, apex_height: float, apex_speed: float) -> float:
    """Total energy (J) of an apex at ``apex_height`` (m) moving at ``apex_speed`` (m/s)."""
    return 0.5 * robot.mass * apex_speed**2 + robot.mass * robot.gravity * apex_height


@dataclass(frozen=True)
class ApexMap:
    """The return map sampled at some heights.

    Attributes
    ----------
    heights, next_heights : ndarray
        Apex heights (m) and the next apex heights (NaN where the hop fails).
    outcomes : ndarray of str
        ``survived`` where the map is defined, else how the hop ended (or
        ``invalid`` outside the admissible range, ``no_apex`` for a flight that
        starts descending).
    """

    heights: np.ndarray
    next_heights: np.ndarray
    outcomes: np.ndarray


def apex_map(robot: Pogo, theta: float, energy: float, heights: Iterable[float], *,
             integrator: str = DEFAULT_INTEGRATOR, rtol: float = DEFAULT_RTOL,
             workers: int | None = None) -> ApexMap:
    """The apex return map at fixed energy, evaluated in compiled code on all cores.

    Parameters
    ----------
    robot : Pogo
    theta : float
        Touchdown (incident) angle θ, rad; the angle of attack is π − θ.
    energy : float
        Total energy, J.
    heights : array_like
        Apex heights, m.
    """
    theta = check_angle("theta", theta)
    _check_energy(robot, theta, energy)
    method = _check_method(integrator, rtol)
    heights = np.ascontiguousarray(np.atleast_1d(np.asarray(heights, dtype=float)))
    n = heights.size
    params = np.tile([robot.stiffness, robot.leg_length, robot.mass, robot.gravity, theta,
                      float(energy)], (n, 1))
    nxt = np.empty(n)
    code = np.empty(n, dtype=np.int64)
    in_parallel(n, lambda s: apex_core.apex_map_batch(
        params[s], heights[s], float(rtol), method, nxt[s], code[s]), workers,
        max(1, -(-n // (4 * default_workers()))))
    return ApexMap(heights, nxt, np.array([_outcome_name(c) for c in code]))


@dataclass(frozen=True)
class FixedPoint:
    """A periodic gait: a fixed point of the apex map.

    Attributes
    ----------
    apex_height : float
        m.
    apex_speed : float
        Forward speed at the apex, m/s.
    multiplier : float
        dP/dy at the fixed point (central differences, Richardson-extrapolated).
    multiplier_error : float
        An estimate of the multiplier's error (difference of the two difference quotients).
    stable : bool
        |dP/dy| < 1: nearby apex heights return to it.
    stance_time, flight_time : float
        s.
    touchdown_angle, liftoff_angle : float
        Leg angles at touchdown and liftoff, rad (liftoff = π − touchdown for a
        symmetric stance).
    peak_leg_force : float
        k (l0 − l_min), N.
    stride_length : float
        Distance from apex to apex, m.
    """

    apex_height: float
    apex_speed: float
    multiplier: float
    multiplier_error: float
    stable: bool
    stance_time: float
    flight_time: float
    touchdown_angle: float
    liftoff_angle: float
    peak_leg_force: float
    stride_length: float

    def to_dict(self) -> dict:
        return asdict(self)


def _describe(robot: Pogo, theta: float, energy: float, height: float, multiplier: float,
              error: float, integrator: str, rtol: float) -> FixedPoint:
    state = robot.apex_state_from_energy(energy, height, theta)
    period_guess = 4.0 * math.sqrt(2.0 * height / robot.gravity) + robot.natural_period
    result = simulate(robot, state, t_max=10 * period_guess, max_hops=1, integrator=integrator,
                      rtol=rtol, output_step=max(1e-6, robot.natural_period / 20000))
    touchdown = result.events_of("touchdown")[0]
    liftoff = result.events_of("liftoff")[0]
    traj = result.trajectory
    stance = traj.stance > 0
    shortest = float(traj.leg_length[stance].min()) if stance.any() else robot.leg_length
    return FixedPoint(
        apex_height=float(height), apex_speed=state.xdot, multiplier=float(multiplier),
        multiplier_error=float(error), stable=bool(abs(multiplier) < 1.0),
        stance_time=liftoff.t - touchdown.t, flight_time=result.time - (liftoff.t - touchdown.t),
        touchdown_angle=touchdown.theta, liftoff_angle=liftoff.theta,
        peak_leg_force=robot.stiffness * (robot.leg_length - shortest),
        stride_length=result.distance,
    )


def fixed_points(robot: Pogo, theta: float, energy: float, *, n_scan: int = 200,
                 integrator: str = DEFAULT_INTEGRATOR, rtol: float = DEFAULT_RTOL
                 ) -> list[FixedPoint]:
    """Every periodic gait of the apex map at this touchdown angle and energy.

    The admissible range l0·sin θ < y < E/(m g) is scanned at ``n_scan``
    heights and each sign change of P(y) − y is refined to 1e-13 m (a fixed
    point where P(y) − y touches zero without crossing it is not found).

    Examples
    --------
    Geyer's thesis parameters (Tedrake's notes): a stable gait near 0.87 m and
    an unstable one near 0.92 m.

    >>> import math, pogo
    >>> from pogo.gait import fixed_points
    >>> robot = pogo.Pogo(stiffness=10.7 * 80 * 9.81, leg_length=1.0, mass=80.0)
    >>> gaits = fixed_points(robot, 2 * math.pi / 3, energy=1.61 * 80 * 9.81)
    >>> [(round(g.apex_height, 2), g.stable) for g in gaits]
    [(0.88, True), (0.92, False)]
    """
    theta = check_angle("theta", theta)
    _check_energy(robot, theta, energy)
    method = _check_method(integrator, rtol)
    if int(n_scan) < 2:
        raise ParameterError("n_scan", n_scan, "an integer >= 2")
    k = apex_core.MAX_FIXED_POINTS
    heights, mults, errors = np.empty(k), np.empty(k), np.empty(k)
    count, _evaluations = apex_core.fixed_points(
        robot.stiffness, robot.leg_length, robot.mass, robot.gravity, theta, float(energy),
        int(n_scan), float(rtol), method, heights, mults, errors)
    return [_describe(robot, theta, energy, heights[i], mults[i], errors[i], integrator, rtol)
            for i in range(count)]


def _roots(function: Callable[[float], float], lo: float, hi: float, n_scan: int) -> list[float]:
    """Roots of a function that fails (NaN) on parts of [lo, hi]: scan, then Brent's method.

    Where a grid interval runs from a failing point to a valid one, the edge of
    the valid region is found by bisection first, so a root squeezed against
    it is still bracketed.
    """
    grid = np.linspace(lo, hi, n_scan)
    values = np.array([function(v) for v in grid])
    found = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True):
        if np.isfinite(fa) != np.isfinite(fb):
            good, bad, f_good = (a, b, fa) if np.isfinite(fa) else (b, a, fb)
            for _ in range(60):
                middle = 0.5 * (good + bad)
                f_middle = function(middle)
                if np.isfinite(f_middle):
                    if f_middle * f_good < 0:
                        a, b, fa, fb = ((good, middle, f_good, f_middle) if good < middle
                                        else (middle, good, f_middle, f_good))
                        break
                    good = middle
                else:
                    bad = middle
        if np.isfinite(fa) and np.isfinite(fb) and (fa == 0 or fa * fb < 0):
            found.append(float(brentq(function, a, b, xtol=1e-14, rtol=1e-15)))
    return found


def periodic_angle(robot: Pogo, apex_height: float, apex_speed: float, *,
                   bounds: tuple[float, float] = (math.pi / 2 + 1e-3, math.pi - 1e-3),
                   n_scan: int = 120, integrator: str = DEFAULT_INTEGRATOR,
                   rtol: float = DEFAULT_RTOL) -> list[float]:
    """Touchdown angles θ (rad) that make this apex height and speed a periodic gait.

    Solves P_θ(y) = y for θ within ``bounds`` (scan, then Brent's method).
    """
    energy = energy_from(robot, apex_height, apex_speed)
    method = _check_method(integrator, rtol)

    def gap(theta: float) -> float:
        nxt, _code = apex_core.apex_return(robot.stiffness, robot.leg_length, robot.mass,
                                           robot.gravity, theta, energy, apex_height,
                                           float(rtol), method)
        return nxt - apex_height

    lo, hi = (check_angle("bounds", b) for b in bounds)
    return _roots(gap, lo, hi, n_scan)


def periodic_stiffness(robot: Pogo, theta: float, apex_height: float, apex_speed: float, *,
                       bounds: tuple[float, float] | None = None, n_scan: int = 120,
                       integrator: str = DEFAULT_INTEGRATOR, rtol: float = DEFAULT_RTOL
                       ) -> list[float]:
    """Spring constants (N/m) that make this apex height and speed periodic at angle θ.

    ``bounds`` default to relative stiffness k·l0/(m g) from 2 to 200.
    """
    theta = check_angle("theta", theta)
    energy = energy_from(robot, apex_height, apex_speed)
    method = _check_method(integrator, rtol)
    scale = robot.mass * robot.gravity / robot.leg_length
    lo, hi = bounds if bounds is not None else (2.0 * scale, 200.0 * scale)

    def gap(k: float) -> float:
        nxt, _code = apex_core.apex_return(k, robot.leg_length, robot.mass, robot.gravity,
                                           theta, energy, apex_height, float(rtol), method)
        return nxt - apex_height

    return _roots(gap, float(lo), float(hi), n_scan)


@dataclass(frozen=True)
class Basin:
    """Which apex heights converge to a stable gait, and how fast.

    Attributes
    ----------
    fixed_point : FixedPoint
    heights : ndarray
        Start apex heights, m.
    hops : ndarray of int
        Hops until the apex height is within ``tol`` of the gait (−1: never).
    tol : float
        m.
    """

    fixed_point: FixedPoint
    heights: np.ndarray
    hops: np.ndarray
    tol: float

    @property
    def converging(self) -> np.ndarray:
        return self.hops >= 0

    @property
    def range(self) -> tuple[float, float]:
        """The contiguous range of start heights around the gait that converge, m."""
        ok = self.converging
        if not ok.any():
            return (math.nan, math.nan)
        centre = int(np.argmin(np.abs(self.heights - self.fixed_point.apex_height)))
        lo = hi = centre
        while lo > 0 and ok[lo - 1]:
            lo -= 1
        while hi < len(ok) - 1 and ok[hi + 1]:
            hi += 1
        return float(self.heights[lo]), float(self.heights[hi])


def basin(robot: Pogo, theta: float, energy: float, *, heights: Iterable[float] | None = None,
          n: int = 100, tol: float = 1e-6, max_hops: int = 200,
          integrator: str = DEFAULT_INTEGRATOR, rtol: float = DEFAULT_RTOL) -> Basin:
    """The basin of the (first) stable gait: hops from each start height to within ``tol``."""
    gaits = [g for g in fixed_points(robot, theta, energy, integrator=integrator, rtol=rtol)
             if g.stable]
    if not gaits:
        raise ParameterError("theta", theta, "an angle with a stable gait at this energy",
                             "the apex map has no stable fixed point")
    gait = gaits[0]
    lo, hi = _check_energy(robot, theta, energy)
    grid = (np.linspace(lo, hi, n + 2)[1:-1] if heights is None
            else np.asarray(list(heights), dtype=float))
    hops = np.full(grid.size, -1, dtype=np.int64)
    for i, height in enumerate(grid):
        state = robot.apex_state_from_energy(energy, float(height), theta)
        run = simulate(robot, state, t_max=1e6, max_hops=max_hops, integrator=integrator,
                       rtol=rtol, output_step=None)
        close = np.flatnonzero(np.abs(run.apex_heights - gait.apex_height) <= tol)
        if close.size and (run.outcome == Outcome.SURVIVED):
            hops[i] = int(close[0])
    return Basin(gait, grid, hops, float(tol))


def stability_map(robot: Pogo, energy: float, vary: Mapping[str, Iterable[float]], *,
                  theta: float | None = None, n_scan: int = 64,
                  integrator: str = DEFAULT_INTEGRATOR, rtol: float = DEFAULT_RTOL,
                  workers: int | None = None):
    """Where the robot runs by itself: fixed points over two quantities at fixed energy.

    Parameters
    ----------
    robot : Pogo
        Base robot; ``vary`` may replace its ``stiffness``, ``leg_length`` or ``mass``.
    energy : float
        Total energy, J.
    vary : mapping
        One or two of ``theta`` (rad), ``stiffness``, ``leg_length``, ``mass``.
    theta : float, optional
        Touchdown angle when it is not varied, rad.
    n_scan : int
        Heights scanned per point for sign changes of P(y) − y.

    Returns
    -------
    xarray.Dataset
        ``n_fixed_points``; ``stable_height`` (m), ``stable_multiplier`` and
        ``unstable_height`` (m) of the lowest stable and unstable gait (NaN
        where none); attribute ``map_evaluations`` (apex-map evaluations) and
        ``compute_seconds``. Seyfarth et al. (2002) plot this over angle of
        attack × stiffness.
    """
    import xarray as xr

    allowed = ("theta", "stiffness", "leg_length", "mass")
    if not vary or len(vary) > 2 or any(name not in allowed for name in vary):
        raise ParameterError("vary", list(vary), "one or two of " + ", ".join(allowed))
    if "theta" not in vary:
        if theta is None:
            raise ParameterError("theta", theta, "given when theta is not varied")
        theta = check_angle("theta", theta)
    method = _check_method(integrator, rtol)
    names = list(vary)
    axes = [np.asarray(list(vary[name]), dtype=float) for name in names]
    grids = np.meshgrid(*axes, indexing="ij")
    shape = grids[0].shape
    n = grids[0].size
    base = {"stiffness": robot.stiffness, "leg_length": robot.leg_length, "mass": robot.mass,
            "theta": theta}
    columns = []
    for name in ("stiffness", "leg_length", "mass"):
        columns.append(grids[names.index(name)].ravel() if name in names
                       else np.full(n, base[name]))
    columns.insert(3, np.full(n, robot.gravity))
    columns.append(grids[names.index("theta")].ravel() if "theta" in names
                   else np.full(n, base["theta"]))
    columns.append(np.full(n, float(energy)))
    params = np.ascontiguousarray(np.stack(columns, axis=1))
    k = apex_core.MAX_FIXED_POINTS
    count = np.zeros(n, dtype=np.int64)
    evaluations = np.zeros(n, dtype=np.int64)
    heights = np.full((n, k), np.nan)
    mults = np.full((n, k), np.nan)
    errors = np.full((n, k), np.nan)
    started = time.perf_counter()
    in_parallel(n, lambda s: apex_core.fixed_points_batch(
        params[s], int(n_scan), float(rtol), method, count[s], heights[s], mults[s], errors[s],
        evaluations[s]), workers, max(1, n // (16 * default_workers())))
    seconds = time.perf_counter() - started
    valid = np.arange(k)[None, :] < count[:, None]
    stable = valid & (np.abs(mults) < 1.0)
    unstable = valid & ~(np.abs(mults) < 1.0)
    first_stable = np.where(stable.any(1), stable.argmax(1), -1)
    first_unstable = np.where(unstable.any(1), unstable.argmax(1), -1)
    rows = np.arange(n)

    def pick(values, index):
        return np.where(index >= 0, values[rows, np.maximum(index, 0)], np.nan).reshape(shape)

    units = {"theta": "rad", "stiffness": "N/m", "leg_length": "m", "mass": "kg"}
    coords = {name: (name, values, {"units": units[name]}) for name, values in
              zip(names, axes, strict=True)}
    dataset = xr.Dataset(
        {
            "n_fixed_points": (names, count.reshape(shape),
                               {"long_name": "fixed points of the apex map"}),
            "stable_height": (names, pick(heights, first_stable),
                              {"units": "m", "long_name": "apex height of the stable gait"}),
            "stable_multiplier": (names, pick(mults, first_stable),
                                  {"long_name": "dP/dy at the stable gait"}),
            "unstable_height": (names, pick(heights, first_unstable),
                                {"units": "m", "long_name": "apex height of an unstable gait"}),
        },
        coords=coords,
    )
    dataset.attrs.update(energy=float(energy), gravity=robot.gravity, integrator=integrator,
                         rtol=float(rtol), n_scan=int(n_scan),
                         map_evaluations=int(evaluations.sum()), compute_seconds=seconds)
    for name in ("stiffness", "leg_length", "mass", "theta"):
        if name not in names and base[name] is not None:
            dataset.attrs[f"fixed_{name}"] = float(base[name])
    return dataset
