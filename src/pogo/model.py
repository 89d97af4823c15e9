"""The robot and its state: validated, immutable parameter records.

Conventions follow ``shared/spec/MODEL.md``: SI units, the leg angle θ measured
at the foot from the +x ground axis, counter-clockwise, to the leg; 0 < θ < π;
θ > π/2 puts the foot ahead of the mass, which is how Pogo hops forward.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

__all__ = [
    "SEED_EXAMPLE",
    "InvalidStateError",
    "ParameterError",
    "Pogo",
    "State",
    "from_seed_tuple",
]

DEFAULT_GRAVITY = 9.81


class ParameterError(ValueError):
    """A parameter is not finite or outside its valid range.

    Attributes
    ----------
    name : str
        The parameter, as named in the API (``leg_length``, ``theta``, ...).
    value : object
        The value given.
    valid : str
        The valid range, in words.
    """

    def __init__(self, name: str, value: object, valid: str, detail: str = ""):
        self.name = name
        self.value = value
        self.valid = valid
        message = f"{name} = {value!r} is invalid: it must be {valid}"
        if detail:
            message += f" ({detail})"
        super().__init__(message)


class InvalidStateError(ParameterError):
    """A start state that is not a run, such as a foot below the ground."""


def _check_real(name: str, value: object, valid: str = "a finite real number") -> float:
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ParameterError(name, value, valid) from None
    if not math.isfinite(number):
        raise ParameterError(name, value, valid)
    return number


def _check_positive(name: str, value: object, unit: str) -> float:
    valid = f"finite and > 0 {unit}".rstrip()
    number = _check_real(name, value, valid)
    if number <= 0.0:
        raise ParameterError(name, value, valid)
    return number


def check_angle(name: str, value: object) -> float:
    """Validate a leg angle in radians: finite and strictly between 0 and π."""
    valid = "strictly between 0 and π rad (0 < θ < 3.14159...)"
    number = _check_real(name, value, valid)
    if not 0.0 < number < math.pi:
        raise ParameterError(name, value, valid)
    return number


@dataclass(frozen=True)
class Pogo:
    """The robot: a point mass on a massless spring leg (a SLIP).

    Parameters
    ----------
    stiffness : float
        Spring constant k, N/m; finite and > 0.
    leg_length : float
        Leg length l0, m: the spring's rest length, the length at touchdown.
    mass : float
        Tip (flywheel) mass m, kg; the spring and foot are massless.
    gravity : float, optional
        Gravitational acceleration g, m/s² (default 9.81).

    Raises
    ------
    ParameterError
        If a value is not finite or not positive.

    Examples
    --------
    >>> robot = Pogo(stiffness=200.0, leg_length=0.5, mass=0.3)
    >>> round(robot.dimensionless_stiffness, 2)
    33.98
    """

    stiffness: float
    leg_length: float
    mass: float
    gravity: float = DEFAULT_GRAVITY

    def __post_init__(self) -> None:
        for name, unit in (
            ("stiffness", "N/m"), ("leg_length", "m"), ("mass", "kg"), ("gravity", "m/s²"),
        ):
            object.__setattr__(self, name, _check_positive(name, getattr(self, name), unit))

    @property
    def natural_frequency(self) -> float:
        """Angular frequency of the spring-mass oscillation sqrt(k/m), rad/s."""
        return math.sqrt(self.stiffness / self.mass)

    @property
    def natural_period(self) -> float:
        """Period 2π sqrt(m/k) of the spring-mass oscillation, s."""
        return 2.0 * math.pi / self.natural_frequency

    @property
    def dimensionless_stiffness(self) -> float:
        """The SLIP literature's relative stiffness k·l0/(m·g), dimensionless."""
        return self.stiffness * self.leg_length / (self.mass * self.gravity)

    def touchdown_height(self, theta: float) -> float:
        """Height of the mass when the foot reaches the ground, l0·sin θ, m."""
        return self.leg_length * math.sin(check_angle("theta", theta))

    def energy(self, state: State) -> float:
        """Mechanical energy of a flight state, ½m(ẋ² + ẏ²) + m g y, J."""
        kinetic = 0.5 * self.mass * (state.xdot**2 + state.ydot**2)
        return kinetic + self.mass * self.gravity * state.y

    def check_start(self, state: State) -> None:
        """Raise :class:`InvalidStateError` unless ``state`` is a valid start for this robot.

        A start is in flight, with the foot (held at the incident angle) at or
        above the ground: y ≥ l0·sin θ.
        """
        height = self.leg_length * math.sin(state.theta)
        if state.y < height:
            raise InvalidStateError(
                "y", state.y,
                f">= l0·sin(theta) = {height:.6g} m so that the foot starts at or above "
                "the ground",
                f"leg_length = {self.leg_length:g} m, theta = {state.theta:g} rad",
            )

    def apex_state(self, height: float, speed: float, theta: float, x: float = 0.0) -> State:
        """The flight state at an apex, as the SLIP literature states runs.

        Parameters
        ----------
        height : float
            Apex height of the mass, m; at least the touchdown height l0·sin θ.
        speed : float
            Forward speed at the apex, m/s.
        theta : float
            Incident (touchdown) angle θ_I, rad.
        x : float, optional
            Horizontal position, m.
        """
        state = State(x=x, xdot=speed, y=height, ydot=0.0, theta=theta)
        self.check_start(state)
        return state

    def apex_state_from_energy(self, energy: float, height: float, theta: float,
                               x: float = 0.0) -> State:
        """The apex state of given total energy (J) and apex height (m); speed follows.

        Raises
        ------
        ParameterError
            If the energy is too small for the height (m g y > E).
        """
        energy = _check_real("energy", energy)
        height = _check_real("height", height)
        kinetic = energy - self.mass * self.gravity * height
        if kinetic < 0.0:
            raise ParameterError(
                "height", height,
                f"<= E/(m g) = {energy / (self.mass * self.gravity):.6g} m at energy {energy:g} J",
            )
        return self.apex_state(height, math.sqrt(2.0 * kinetic / self.mass), theta, x)


@dataclass(frozen=True)
class State:
    """The state of Pogo in flight.

    Parameters
    ----------
    x : float
        Horizontal position of the mass, m.
    xdot : float
        Horizontal velocity, m/s.
    y : float
        Height of the mass above the ground, m.
    ydot : float
        Vertical velocity, m/s.
    theta : float
        Leg angle, rad, strictly between 0 and π: the incident angle θ_I that
        the flywheel holds in every flight. θ > π/2 puts the foot ahead.
    thetadot : float, optional
        Leg angular velocity, rad/s. Part of the seed's state tuple; in flight
        the flywheel holds the leg at θ_I, so it does not affect a run.

    Raises
    ------
    ParameterError
        If a value is not finite or θ is outside (0, π).
    """

    x: float
    xdot: float
    y: float
    ydot: float
    theta: float
    thetadot: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "xdot", "y", "ydot", "thetadot"):
            object.__setattr__(self, name, _check_real(name, getattr(self, name)))
        object.__setattr__(self, "theta", check_angle("theta", self.theta))

    @property
    def attack_angle(self) -> float:
        """The SLIP literature's angle of attack α0 = π − θ_I, rad."""
        return math.pi - self.theta

    @property
    def speed(self) -> float:
        """Speed of the mass, m/s."""
        return math.hypot(self.xdot, self.ydot)


def from_seed_tuple(
    values: Iterable[float], gravity: float = DEFAULT_GRAVITY
) -> tuple[Pogo, State]:
    """Build the robot and start state from the seed's 9-tuple.

    Parameters
    ----------
    values : iterable of 9 floats
        ``(k, l, m, x, ẋ, y, ẏ, θ, θ̇)`` in SI units, the seed's state vector.
    gravity : float, optional
        m/s².

    Returns
    -------
    (Pogo, State)

    Examples
    --------
    >>> robot, state = from_seed_tuple((200, 0.5, 0.3, 0, 0.2, 0.5, -0.3, 2, 0))
    >>> robot.stiffness, state.theta
    (200.0, 2.0)
    """
    items = list(values)
    if len(items) != 9:
        raise ParameterError(
            "state", tuple(items), "nine numbers K,L,M,X,XDOT,Y,YDOT,THETA,THETADOT"
        )
    k, length, mass, x, xdot, y, ydot, theta, thetadot = items
    robot = Pogo(stiffness=k, leg_length=length, mass=mass, gravity=gravity)
    state = State(x=x, xdot=xdot, y=y, ydot=ydot, theta=theta, thetadot=thetadot)
    robot.check_start(state)
    return robot, state


SEED_EXAMPLE = (200.0, 0.5, 0.3, 0.0, 0.2, 0.5, -0.3, 2.0, 0.0)
"""The seed's example run ``(k, l, m, x, ẋ, y, ẏ, θ, θ̇)`` (its figures 2–3)."""
