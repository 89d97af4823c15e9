"""Parameter records: validation, derived quantities, constructors."""

import math

import pytest

import pogo
from pogo import InvalidStateError, ParameterError, Pogo, State


def test_valid_robot_and_derived_properties():
    robot = Pogo(stiffness=200, leg_length=0.5, mass=0.3)
    assert robot.gravity == 9.81
    assert robot.natural_frequency == pytest.approx(math.sqrt(200 / 0.3), rel=1e-15)
    assert robot.natural_period == pytest.approx(2 * math.pi / math.sqrt(200 / 0.3))
    assert robot.dimensionless_stiffness == pytest.approx(200 * 0.5 / (0.3 * 9.81))
    assert robot.touchdown_height(2.0) == pytest.approx(0.5 * math.sin(2.0))


def test_derived_properties_follow_a_replaced_parameter():
    import dataclasses

    robot = dataclasses.replace(Pogo(200, 0.5, 0.3), stiffness=800)
    assert robot.natural_frequency == pytest.approx(math.sqrt(800 / 0.3))


@pytest.mark.parametrize("field", ["stiffness", "leg_length", "mass", "gravity"])
@pytest.mark.parametrize("value", [0.0, -1.0, math.nan, math.inf, "abc"])
def test_robot_rejects_bad_values_naming_the_field(field, value):
    kwargs = dict(stiffness=200.0, leg_length=0.5, mass=0.3, gravity=9.81)
    kwargs[field] = value
    with pytest.raises(ParameterError) as info:
        Pogo(**kwargs)
    assert info.value.name == field
    assert field in str(info.value)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize("theta", [0.0, math.pi, -0.1, 3.5, math.nan])
def test_state_rejects_angles_outside_zero_pi(theta):
    with pytest.raises(ParameterError, match="theta") as info:
        State(x=0, xdot=1, y=1, ydot=0, theta=theta)
    assert "π" in info.value.valid


@pytest.mark.parametrize("field", ["x", "xdot", "y", "ydot", "thetadot"])
def test_state_rejects_non_finite(field):
    kwargs = dict(x=0.0, xdot=1.0, y=1.0, ydot=0.0, theta=1.9, thetadot=0.0)
    kwargs[field] = math.inf
    with pytest.raises(ParameterError, match=field):
        State(**kwargs)


def test_objects_are_frozen():
    robot = Pogo(200, 0.5, 0.3)
    with pytest.raises(AttributeError):
        robot.stiffness = 1.0  # type: ignore[misc]


def test_foot_below_ground_is_an_error_naming_y():
    robot = Pogo(200, 0.5, 0.3)
    with pytest.raises(InvalidStateError) as info:
        robot.check_start(State(x=0, xdot=0, y=0.3, ydot=0, theta=2.0))
    assert info.value.name == "y"
    assert "0.454649" in str(info.value)


def test_seed_tuple():
    robot, state = pogo.from_seed_tuple(pogo.SEED_EXAMPLE)
    assert (robot.stiffness, robot.leg_length, robot.mass) == (200, 0.5, 0.3)
    assert (state.x, state.xdot, state.y, state.ydot, state.theta, state.thetadot) == (
        0, 0.2, 0.5, -0.3, 2, 0)
    with pytest.raises(ParameterError, match="nine"):
        pogo.from_seed_tuple((1, 2, 3))


def test_apex_states():
    robot = Pogo(80 * 9.81 * 10.7, 1.0, 80.0)
    state = robot.apex_state(height=0.9, speed=5.0, theta=2 * math.pi / 3)
    assert state.ydot == 0 and state.y == 0.9 and state.xdot == 5.0
    assert state.attack_angle == pytest.approx(math.pi / 3)
    energy = 1.61 * 80 * 9.81
    state = robot.apex_state_from_energy(energy, 0.87, 2 * math.pi / 3)
    assert robot.energy(state) == pytest.approx(energy, rel=1e-14)
    with pytest.raises(ParameterError, match="height"):
        robot.apex_state_from_energy(energy, 2.0, 2 * math.pi / 3)
    with pytest.raises(InvalidStateError):
        robot.apex_state(height=0.5, speed=5.0, theta=2 * math.pi / 3)
