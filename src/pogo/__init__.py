"""Pogo: exact, compiled simulation of a hopping spring-loaded inverted pendulum (SLIP).

The model is the one of the seed study "Pouncing Pogo": a point mass on a
massless spring leg, ballistic in flight, pivoting about a fixed foot in
stance (its eqs. 7–8), with the leg held at the incident angle in flight.
Conventions: ``shared/spec/MODEL.md``.

>>> import pogo
>>> robot, state = pogo.from_seed_tuple(pogo.SEED_EXAMPLE)
>>> pogo.simulate(robot, state).outcome
<Outcome.FELL_BACK: 'fell_back'>
"""

from importlib.metadata import PackageNotFoundError, version

from pogo.model import (
    SEED_EXAMPLE,
    InvalidStateError,
    ParameterError,
    Pogo,
    State,
    from_seed_tuple,
)
from pogo.result import BatchResult, Event, EventKind, Outcome, Result, Trajectory
from pogo.simulate import INTEGRATORS, simulate, simulate_batch
from pogo.sweep import SweepInterrupted, SweepStoreError, sweep

try:
    __version__ = version("pogo")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

__all__ = [
    "INTEGRATORS",
    "SEED_EXAMPLE",
    "BatchResult",
    "Event",
    "EventKind",
    "InvalidStateError",
    "Outcome",
    "ParameterError",
    "Pogo",
    "Result",
    "State",
    "SweepInterrupted",
    "SweepStoreError",
    "Trajectory",
    "__version__",
    "from_seed_tuple",
    "simulate",
    "simulate_batch",
    "sweep",
]
