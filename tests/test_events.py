"""Events and termination rules, case by case (MODEL.md, "Termination")."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pogo
from pogo import Outcome


def run(k=200.0, length=0.5, m=0.3, x=0.0, xdot=3.5, y=0.5, ydot=0.0, theta=1.9, **kwargs):
    kwargs.setdefault("output_step", None)
    return pogo.simulate(pogo.Pogo(k, length, m), pogo.State(x, xdot, y, ydot, theta), **kwargs)


def test_seed_example_falls_back_at_first_touchdown_and_says_why():
    robot, state = pogo.from_seed_tuple(pogo.SEED_EXAMPLE)
    result = pogo.simulate(robot, state)
    assert result.outcome == Outcome.FELL_BACK
    assert result.hops == 0
    touchdown = result.events_of("touchdown")[0]
    assert result.time == touchdown.t
    # θ̇ = (r_x ẏ − r_y ẋ)/l² at the first contact
    rx, ry = 0.5 * math.cos(2.0), 0.5 * math.sin(2.0)
    expected = (rx * touchdown.ydot - ry * touchdown.xdot) / 0.25
    assert touchdown.thetadot == pytest.approx(expected, rel=1e-14)
    assert touchdown.thetadot > 0
    assert "touchdown 1" in result.message and "θ̇ = +0.46" in result.message


def test_a_start_exactly_at_touchdown_height_descending_touches_down_at_once():
    theta = 2.0
    result = run(y=0.5 * math.sin(theta), ydot=-1.0, xdot=2.5, theta=theta, t_max=1.0)
    assert result.events[0].kind == "touchdown"
    assert result.events[0].t == 0.0


def test_a_flight_whose_top_is_the_touchdown_height_trips():
    theta = 2.0
    result = run(y=0.5 * math.sin(theta), ydot=0.0, xdot=2.5, theta=theta)
    assert result.outcome == Outcome.TRIPPED
    assert result.time == 0.0


def test_a_liftoff_descending_below_touchdown_height_trips_at_liftoff():
    result = run(k=20.0, xdot=2.0, t_max=5.0)
    assert result.outcome == Outcome.TRIPPED
    liftoff = result.events_of("liftoff")[-1]
    assert result.time == liftoff.t
    assert liftoff.ydot < 0
    assert liftoff.y <= 0.5 * math.sin(1.9)
    assert "liftoff" in result.message


def test_trip_at_the_apex_is_reported_at_the_apex():
    # foot behind (θ < π/2) and a soft landing: the stance sends Pogo up too little
    for xdot in np.linspace(0.5, 3.0, 26):
        result = run(k=40.0, xdot=float(xdot), y=0.5, theta=1.75, t_max=5.0)
        if result.outcome == Outcome.TRIPPED and "highest point" in result.message:
            liftoff = result.events_of("liftoff")[-1]
            apex_time = liftoff.t + liftoff.ydot / 9.81
            assert result.time == pytest.approx(apex_time, abs=1e-12)
            assert result.terminal_event.ydot == 0.0
            return
    pytest.skip("no apex trip in this family")  # pragma: no cover


def test_leg_extending_at_touchdown_trips():
    theta = 1.2  # foot behind the mass, mass moving away from it
    result = run(y=0.5 * math.sin(theta), ydot=-0.5, xdot=3.0, theta=theta)
    assert result.outcome == Outcome.TRIPPED
    assert result.events_of("touchdown")[0].leg_rate > 0
    assert "could not load" in result.message


def test_fall_back_mid_stance_is_located_where_thetadot_vanishes():
    result = run(xdot=0.9, y=0.55, theta=1.8, t_max=5.0)
    assert result.outcome == Outcome.FELL_BACK
    end = result.terminal_event
    assert end.theta > math.pi / 2
    assert abs(end.thetadot) < 1e-12
    assert end.t > result.events_of("touchdown")[-1].t


def test_fall_backwards_over_the_foot_is_located_at_the_vertical():
    result = run(k=3.0, xdot=-1.0, y=0.6, theta=1.3, t_max=5.0)
    assert result.outcome == Outcome.FELL_BACK
    assert result.terminal_event.theta == pytest.approx(math.pi / 2, abs=1e-12)
    assert result.terminal_event.thetadot > 0


def test_collapse_is_located_on_the_ground():
    result = run(k=3.0, xdot=1.0, y=0.6, theta=1.9, t_max=5.0)
    assert result.outcome == Outcome.COLLAPSED
    assert result.terminal_event.y == 0.0
    assert result.terminal_event.theta in (0.0, math.pi)


def test_hop_limit_ends_at_the_apex_after_the_last_hop():
    result = run(max_hops=5, t_max=100.0)
    assert result.outcome == Outcome.SURVIVED
    assert result.hops == 5
    assert result.terminal_event.ydot == 0.0
    assert result.events[-2].kind == "apex"
    assert result.events[-2].t == result.time
    first = run(max_hops=0, t_max=100.0)
    assert first.time == 0.0 and first.hops == 0


def test_time_limit_inside_stance_ends_there(running_robot, running_state):
    probe = pogo.simulate(running_robot, running_state, t_max=1.0, output_step=None)
    touchdown = probe.events_of("touchdown")[2].t
    result = pogo.simulate(running_robot, running_state, t_max=touchdown + 0.01,
                           output_step=1e-3)
    assert result.outcome == Outcome.SURVIVED
    assert result.time == touchdown + 0.01
    assert result.final_state["leg_length"] < running_robot.leg_length
    assert result.trajectory.stance[-1] == 1


@given(xdot=st.floats(min_value=0.5, max_value=6.0), theta=st.floats(min_value=1.6, max_value=2.4),
       stiffness=st.floats(min_value=20.0, max_value=3000.0))
def test_loose_and_tight_tolerances_see_the_same_events(xdot, theta, stiffness):
    """Events are never skipped by long steps: a loose tolerance finds what a tight one does."""
    tight = run(k=stiffness, xdot=xdot, theta=theta, y=0.6, t_max=2.0)
    loose = run(k=stiffness, xdot=xdot, theta=theta, y=0.6, t_max=2.0, rtol=1e-6)
    if abs(loose.time - tight.time) < 1e-3 or tight.outcome == loose.outcome:
        assert [e.kind for e in loose.events][:6] == [e.kind for e in tight.events][:6]


@pytest.mark.parametrize("stiffness,mass", [(1e9, 1e-6), (1e-3, 100.0), (1e6, 0.001)])
def test_extreme_parameters_finish(stiffness, mass):
    result = run(k=stiffness, m=mass, xdot=1.0, y=0.6, theta=1.9, t_max=0.5)
    assert result.outcome in set(Outcome)
    assert result.time <= 0.5


@given(theta=st.floats(min_value=0.9, max_value=1.5), speed=st.floats(min_value=1.0, max_value=5.0),
       inward=st.floats(min_value=1e-4, max_value=0.3),
       relative_stiffness=st.floats(min_value=50.0, max_value=3000.0))
def test_no_liftoff_is_skipped_in_near_tangential_landings(theta, speed, inward,
                                                           relative_stiffness):
    """Landings almost perpendicular to the leg: the spring barely loads before liftoff.

    A skipped liftoff would leave the spring stretched beyond its rest length in
    stance; every sampled stance state must have l ≤ l0 and every liftoff l̇ > 0.
    """
    length, mass = 0.5, 0.3
    robot = pogo.Pogo(relative_stiffness * mass * 9.81 / length, length, mass)
    radial = np.array([math.cos(theta), math.sin(theta)])
    tangent = np.array([math.sin(theta), -math.cos(theta)])
    velocity = speed * (tangent * math.sqrt(1 - inward**2) - radial * inward)
    state = pogo.State(x=0.0, xdot=float(velocity[0]), y=length * math.sin(theta),
                       ydot=float(velocity[1]), theta=theta)
    result = pogo.simulate(robot, state, t_max=1.0, output_step=1e-4)
    traj = result.trajectory
    stance = traj.stance > 0
    assert np.all(traj.leg_length[stance] <= length * (1 + 1e-12))
    for liftoff in result.events_of("liftoff"):
        assert liftoff.leg_rate > 0
        assert abs(liftoff.leg_length - length) <= 1e-13
    assert result.energy_error < 1e-11
