"""Stance: a closed form (vertical hopping), energy conservation, symmetric periodic gaits."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.optimize import brentq

import pogo


@pytest.mark.parametrize("integrator", ["rkn1210", "rkn86"])
@pytest.mark.parametrize("stiffness,drop", [(200.0, 0.1), (2000.0, 0.3), (50.0, 0.02)])
def test_vertical_hopping_matches_the_closed_form(integrator, stiffness, drop):
    """θ = π/2, ẋ = 0: stance is a harmonic oscillator about l0 − g/ω², in closed form."""
    mass, length, gravity = 0.3, 0.5, 9.81
    robot = pogo.Pogo(stiffness, length, mass, gravity)
    state = pogo.State(x=0.0, xdot=0.0, y=length + drop, ydot=0.0, theta=math.pi / 2)
    result = pogo.simulate(robot, state, t_max=2.0, integrator=integrator, output_step=None)

    omega = math.sqrt(stiffness / mass)
    t_touchdown = math.sqrt(2 * drop / gravity)
    v_touchdown = -math.sqrt(2 * gravity * drop)
    offset = gravity / omega**2
    phase = math.atan2(-v_touchdown / omega, offset)
    stance_time = 2 * (math.pi - phase) / omega
    period = 2 * (t_touchdown + stance_time / 2) + stance_time - stance_time
    touchdowns = result.events_of("touchdown")
    liftoffs = result.events_of("liftoff")
    assert len(liftoffs) >= 3
    assert abs(touchdowns[0].t - t_touchdown) <= 1e-12
    assert abs(liftoffs[0].t - (t_touchdown + stance_time)) <= 1e-12
    assert liftoffs[0].ydot == pytest.approx(-v_touchdown, rel=1e-12)
    assert liftoffs[0].leg_length == pytest.approx(length, rel=1e-14)
    hop_period = 2 * t_touchdown + stance_time
    assert abs(liftoffs[2].t - liftoffs[0].t - 2 * hop_period) <= 1e-11
    assert period > 0


realistic_gaits = st.fixed_dictionaries({
    "leg_length": st.floats(min_value=0.1, max_value=3.0),
    "mass": st.floats(min_value=0.01, max_value=100.0),
    "gravity": st.floats(min_value=1.6, max_value=25.0),
    "relative_stiffness": st.floats(min_value=30.0, max_value=38.0),
    "theta": st.floats(min_value=1.88, max_value=1.92),
    "froude": st.floats(min_value=2.3, max_value=2.7),
    "relative_height": st.floats(min_value=0.97, max_value=1.03),
})


@given(realistic_gaits)
def test_energy_is_conserved_over_a_hundred_hops(gait):
    """Running gaits of robots from 10 g to 100 kg, on the Moon to Jupiter."""
    length, mass, gravity = gait["leg_length"], gait["mass"], gait["gravity"]
    robot = pogo.Pogo(gait["relative_stiffness"] * mass * gravity / length, length, mass,
                      gravity)
    state = robot.apex_state(height=gait["relative_height"] * length,
                             speed=math.sqrt(gait["froude"] * gravity * length),
                             theta=gait["theta"])
    result = pogo.simulate(robot, state, t_max=1e6, max_hops=120, output_step=None)
    assert result.energy_error < 1e-12
    assume(result.hops >= 100)
    assert result.outcome == pogo.Outcome.SURVIVED


def _apex_return(robot, theta, energy, height):
    state = robot.apex_state_from_energy(energy, height, theta)
    result = pogo.simulate(robot, state, t_max=100.0, max_hops=1, output_step=None)
    return result


def test_a_periodic_gait_has_a_symmetric_stance(running_robot):
    theta = 1.9
    start = pogo.State(x=0, xdot=3.5, y=0.5, ydot=0, theta=theta)
    energy = running_robot.energy(start)

    def gap(height):
        return _apex_return(running_robot, theta, energy, height).apex_heights[-1] - height

    height = brentq(gap, 0.474, 0.49, xtol=1e-15, rtol=1e-15)
    result = _apex_return(running_robot, theta, energy, height)
    touchdown = result.events_of("touchdown")[0]
    liftoff = result.events_of("liftoff")[0]
    assert liftoff.theta == pytest.approx(math.pi - theta, abs=1e-9)
    assert liftoff.ydot == pytest.approx(-touchdown.ydot, abs=1e-9)
    assert liftoff.xdot == pytest.approx(touchdown.xdot, abs=1e-9)
    assert liftoff.y == pytest.approx(touchdown.y, abs=1e-9)

    # and the stable gait it is: 100 hops from it stay on it
    state = running_robot.apex_state_from_energy(energy, height, theta)
    long = pogo.simulate(running_robot, state, t_max=1e3, max_hops=100, output_step=None)
    assert long.outcome == pogo.Outcome.SURVIVED
    assert np.max(np.abs(long.apex_heights - height)) < 1e-9


def test_liftoff_is_at_rest_length_and_extending(running_robot, running_state):
    result = pogo.simulate(running_robot, running_state, t_max=5.0, output_step=None)
    liftoffs = result.events_of("liftoff")
    assert len(liftoffs) > 25
    for event in liftoffs:
        assert abs(event.leg_length - running_robot.leg_length) <= 1e-14
        assert event.leg_rate > 0


def test_sampled_leg_never_exceeds_its_rest_length_in_stance(running_robot, running_state):
    result = pogo.simulate(running_robot, running_state, t_max=5.0, output_step=1e-4)
    traj = result.trajectory
    stance = traj.stance > 0
    assert stance.sum() > 1000
    assert np.all(traj.leg_length[stance] <= running_robot.leg_length * (1 + 1e-14))
    energy = traj.energy
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-12
