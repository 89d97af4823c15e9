"""What a run reports: outcome, events, trajectory, and their conversions."""

from __future__ import annotations

import enum
import functools
import json
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from pogo.core import codes
from pogo.model import Pogo, State

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    import xarray

__all__ = ["BatchResult", "Event", "EventKind", "Outcome", "Result", "Trajectory"]


class Outcome(enum.StrEnum):
    """How a run ended (MODEL.md, "Termination"), plus what a sweep records."""

    SURVIVED = "survived"
    """The time limit ``t_max`` or the hop limit was reached first."""
    FELL_BACK = "fell_back"
    """In stance with θ > π/2 and θ̇ ≥ 0: Pogo lost its forward momentum (seed rule 1)."""
    TRIPPED = "tripped"
    """The foot cannot clear the ground in a flight (seed rule 2, made exact)."""
    COLLAPSED = "collapsed"
    """In stance the mass reached the ground."""
    INVALID = "invalid"
    """The start is not a valid run (batch and sweep results only)."""
    ERROR = "error"
    """The run could not be resolved numerically; see the message."""

    @property
    def code(self) -> int:
        """The small integer used by the kernels and stored in sweeps."""
        return _OUTCOME_CODES[self]

    @classmethod
    def from_code(cls, code: int) -> Outcome:
        """The outcome with a given integer code."""
        return _OUTCOMES_BY_CODE[int(code)]


_OUTCOME_CODES = {
    Outcome.SURVIVED: codes.SURVIVED,
    Outcome.FELL_BACK: codes.FELL_BACK,
    Outcome.TRIPPED: codes.TRIPPED,
    Outcome.COLLAPSED: codes.COLLAPSED,
    Outcome.INVALID: codes.INVALID,
    Outcome.ERROR: codes.ERROR,
}
_OUTCOMES_BY_CODE = {code: outcome for outcome, code in _OUTCOME_CODES.items()}


class EventKind(enum.StrEnum):
    """The kinds of event a run records; the terminal one is named by its outcome."""

    TOUCHDOWN = "touchdown"
    LIFTOFF = "liftoff"
    APEX = "apex"
    SURVIVED = "survived"
    FELL_BACK = "fell_back"
    TRIPPED = "tripped"
    COLLAPSED = "collapsed"
    ERROR = "error"

    @classmethod
    def from_code(cls, code: int) -> EventKind:
        if code >= codes.TERMINAL:
            return cls(Outcome.from_code(code - codes.TERMINAL).value)
        return {codes.TOUCHDOWN: cls.TOUCHDOWN, codes.LIFTOFF: cls.LIFTOFF,
                codes.APEX: cls.APEX}[code]


FAILURE_MESSAGES = {
    codes.STEP_UNDERFLOW: "the stance step size fell below the resolution of time",
    codes.TOO_MANY_STEPS: "a stance phase needed more than 100000 steps",
    codes.ROOT_NOT_CONVERGED: "an event could not be located to rounding precision",
    codes.TOO_MANY_EVENTS: "the run exceeded 10 million hops",
    codes.NON_FINITE_STATE: "the state became non-finite",
}


@dataclass(frozen=True)
class Event:
    """One event of a run, with the state of the mass at that instant.

    Attributes
    ----------
    kind : EventKind
        ``touchdown``, ``liftoff``, ``apex``, or the outcome for the terminal event.
    t : float
        Time, s.
    x, y : float
        Position of the mass, m.
    xdot, ydot : float
        Velocity of the mass, m/s.
    leg_length : float
        Leg length, m (l0 in flight).
    theta : float
        Leg angle, rad (θ_I in flight).
    leg_rate : float
        l̇, m/s (zero in flight).
    thetadot : float
        θ̇ about the foot, rad/s (zero in flight: the flywheel holds the leg).
    """

    kind: EventKind
    t: float
    x: float
    y: float
    xdot: float
    ydot: float
    leg_length: float
    theta: float
    leg_rate: float
    thetadot: float

    @classmethod
    def from_row(cls, row: np.ndarray) -> Event:
        return cls(EventKind.from_code(int(row[0])), *(float(v) for v in row[1:]))

    def to_dict(self) -> dict[str, Any]:
        """The event as a plain dict (``kind`` as a string)."""
        out: dict[str, Any] = {"kind": self.kind.value}
        for name in codes.EVENT_COLUMNS[1:]:
            out[name] = getattr(self, name)
        return out


TRAJECTORY_UNITS = {
    "t": "s", "x": "m", "y": "m", "xdot": "m/s", "ydot": "m/s", "leg_length": "m",
    "theta": "rad", "leg_rate": "m/s", "thetadot": "rad/s", "foot_x": "m", "stance": "1",
    "energy": "J",
}
TRAJECTORY_DESCRIPTIONS = {
    "t": "time",
    "x": "horizontal position of the mass",
    "y": "height of the mass",
    "xdot": "horizontal velocity of the mass",
    "ydot": "vertical velocity of the mass",
    "leg_length": "leg (spring) length",
    "theta": "leg angle from the +x ground axis, counter-clockwise",
    "leg_rate": "rate of change of the leg length",
    "thetadot": "leg angular velocity about the foot",
    "foot_x": "horizontal position of the foot",
    "stance": "1 in stance, 0 in flight",
    "energy": "mechanical energy (kinetic, gravitational, spring)",
}


@dataclass(frozen=True, eq=False)
class Trajectory:
    """The run sampled on a uniform output grid, plus its final instant.

    Every sample is an exact state of the run (closed-form flight, a true
    integrator step in stance), not an interpolation. Columns are available
    as attributes: ``t, x, y, xdot, ydot, leg_length, theta, leg_rate,
    thetadot, foot_x, stance`` and ``energy``.
    """

    data: np.ndarray
    robot: Pogo

    def __len__(self) -> int:
        return int(self.data.shape[0])

    def __getattr__(self, name: str) -> np.ndarray:
        if name in codes.SAMPLE_COLUMNS:
            return self.data[:, codes.SAMPLE_COLUMNS.index(name)]
        raise AttributeError(name)

    @property
    def energy(self) -> np.ndarray:
        """Mechanical energy at each sample, J."""
        robot = self.robot
        stretch = np.where(self.stance > 0, self.leg_length - robot.leg_length, 0.0)
        return (0.5 * robot.mass * (self.xdot**2 + self.ydot**2)
                + robot.mass * robot.gravity * self.y + 0.5 * robot.stiffness * stretch**2)

    @property
    def columns(self) -> tuple[str, ...]:
        return (*codes.SAMPLE_COLUMNS, "energy")

    def as_dict(self) -> dict[str, np.ndarray]:
        """Columns as arrays, ``stance`` as booleans."""
        out = {name: getattr(self, name) for name in self.columns}
        out["stance"] = out["stance"] > 0
        return out

    def to_dataframe(self) -> pandas.DataFrame:
        """The samples as a pandas DataFrame, one column per quantity (SI units)."""
        import pandas as pd

        return pd.DataFrame(self.as_dict())

    def to_xarray(self) -> xarray.Dataset:
        """The samples as an xarray Dataset along ``t``, with units and descriptions."""
        import xarray as xr

        columns = self.as_dict()
        time = columns.pop("t")
        dataset = xr.Dataset(
            {name: ("t", values, {"units": TRAJECTORY_UNITS[name],
                                  "long_name": TRAJECTORY_DESCRIPTIONS[name]})
             for name, values in columns.items()},
            coords={"t": ("t", time, {"units": "s", "long_name": "time"})},
        )
        dataset.attrs.update(
            stiffness=self.robot.stiffness, leg_length=self.robot.leg_length,
            mass=self.robot.mass, gravity=self.robot.gravity,
        )
        return dataset

    def to_csv(self, path) -> None:
        """Write the samples as CSV with a header row of column names (SI units)."""
        columns = self.as_dict()
        table = np.column_stack([np.asarray(v, dtype=float) for v in columns.values()])
        header = ",".join(f"{name}[{TRAJECTORY_UNITS[name]}]" for name in columns)
        np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.17g")


@dataclass(frozen=True, eq=False)
class Result:
    """Everything a run reports (MODEL.md, "What a run reports").

    Attributes
    ----------
    outcome : Outcome
        How the run ended.
    message : str
        One or two sentences on why it ended, with the numbers that decided it.
    time : float
        When the run ended, s.
    hops : int
        Completed stance phases (liftoffs).
    distance : float
        x at the end minus x at the start, m.
    energy_error : float
        Max over the run of |E(t) − E(0)| / |E(0)|: the integrator's error alone.
    events : tuple of Event
        Every touchdown, liftoff and apex, then the terminal event (built on
        first use from ``event_table``, one row per event in ``EVENT_COLUMNS``).
    trajectory : Trajectory or None
        The sampled run, unless sampling was turned off.
    robot : Pogo
    initial_state : State
    integrator : str
    rtol : float or None
        Tolerance of an adaptive integrator.
    dt : float or None
        Step of a fixed-step integrator, s.
    steps : int or None
        Fixed-step integrators: time steps survived (the seed's "timesteps alive").
    stance_steps : int
        Adaptive integrators: accepted stance steps (rejected ones in ``rejected_steps``).
    """

    outcome: Outcome
    message: str
    time: float
    hops: int
    distance: float
    energy_error: float
    event_table: np.ndarray
    trajectory: Trajectory | None
    robot: Pogo
    initial_state: State
    integrator: str
    t_max: float
    max_hops: int | None
    rtol: float | None = None
    dt: float | None = None
    steps: int | None = None
    stance_steps: int = 0
    rejected_steps: int = 0
    final_state: dict[str, float] = field(default_factory=dict)

    @functools.cached_property
    def events(self) -> tuple[Event, ...]:
        """Every touchdown, liftoff and apex, then the terminal event."""
        return tuple(Event.from_row(row) for row in self.event_table)

    @property
    def apex_heights(self) -> np.ndarray:
        """Heights of the mass at each apex, m."""
        table = self.event_table
        return table[table[:, 0] == codes.APEX, codes.EVENT_COLUMNS.index("y")].copy()

    def events_of(self, kind: str) -> tuple[Event, ...]:
        """The events of one kind (``"touchdown"``, ``"liftoff"``, ``"apex"``)."""
        return tuple(e for e in self.events if e.kind == kind)

    @property
    def terminal_event(self) -> Event:
        return self.events[-1]

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary: outcome, numbers, events, parameters and start state."""
        robot, state = self.robot, self.initial_state
        return {
            "outcome": self.outcome.value,
            "message": self.message,
            "time": self.time,
            "hops": self.hops,
            "distance": self.distance,
            "energy_error": self.energy_error,
            "steps": self.steps,
            "apex_heights": [float(v) for v in self.apex_heights],
            "events": [e.to_dict() for e in self.events],
            "final_state": dict(self.final_state),
            "params": {
                "stiffness": robot.stiffness, "leg_length": robot.leg_length,
                "mass": robot.mass, "gravity": robot.gravity,
                "dimensionless_stiffness": robot.dimensionless_stiffness,
            },
            "state": {
                "x": state.x, "xdot": state.xdot, "y": state.y, "ydot": state.ydot,
                "theta": state.theta, "thetadot": state.thetadot,
            },
            "settings": {
                "integrator": self.integrator, "rtol": self.rtol, "dt": self.dt,
                "t_max": self.t_max, "max_hops": self.max_hops,
                "stance_steps": self.stance_steps, "rejected_steps": self.rejected_steps,
            },
        }

    def to_json(self, **kwargs: Any) -> str:
        """:meth:`to_dict` as JSON text (non-finite numbers become ``null``)."""
        return json.dumps(_finite_or_none(self.to_dict()), **kwargs)


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    return value


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Per-point results of :func:`pogo.simulate_batch`, as arrays of the broadcast shape.

    Attributes
    ----------
    outcome : ndarray of int8
        Outcome codes (:meth:`Outcome.from_code`); ``invalid`` for a start
        that is not a run.
    time, distance, energy_error : ndarray of float
        s, m, relative; NaN where invalid.
    hops : ndarray of int64
    steps : ndarray of int64
        Fixed-step integrators: steps survived; adaptive: accepted stance steps.
    """

    outcome: np.ndarray
    time: np.ndarray
    hops: np.ndarray
    distance: np.ndarray
    energy_error: np.ndarray
    steps: np.ndarray

    @property
    def shape(self) -> tuple[int, ...]:
        return self.outcome.shape

    def outcomes(self) -> np.ndarray:
        """The outcomes as an object array of :class:`Outcome`."""
        flat = [Outcome.from_code(c) for c in self.outcome.ravel()]
        return np.array(flat, dtype=object).reshape(self.shape)
