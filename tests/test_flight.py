"""Flight is closed form: touchdown and apex times equal the ballistic solution."""

import itertools
import math
from decimal import Decimal, getcontext

from hypothesis import given
from hypothesis import strategies as st

import pogo

getcontext().prec = 50


def exact_touchdown_time(y, ydot, height, gravity):
    """The later root of y + ẏ t − g t²/2 = h, in 50-digit decimal arithmetic."""
    y, ydot, height, gravity = (Decimal(repr(v)) for v in (y, ydot, height, gravity))
    root = (ydot * ydot + 2 * gravity * (y - height)).sqrt()
    return float((ydot + root) / gravity)


@given(
    height_above=st.floats(min_value=1e-6, max_value=3.0),
    ydot=st.floats(min_value=-5.0, max_value=5.0),
    xdot=st.floats(min_value=-3.0, max_value=3.0),
    theta=st.floats(min_value=0.2, max_value=2.9),
    gravity=st.floats(min_value=1.0, max_value=30.0),
)
def test_first_touchdown_and_apex_times_are_the_closed_form(height_above, ydot, xdot, theta,
                                                            gravity):
    robot = pogo.Pogo(200.0, 0.5, 0.3, gravity)
    td_height = 0.5 * math.sin(theta)
    state = pogo.State(x=0.0, xdot=xdot, y=td_height + height_above, ydot=ydot, theta=theta)
    result = pogo.simulate(robot, state, t_max=100.0, max_hops=1, output_step=None)
    touchdown = result.events_of("touchdown")[0]
    expected = exact_touchdown_time(state.y, ydot, td_height, gravity)
    assert abs(touchdown.t - expected) <= 1e-12 * max(1.0, expected)
    assert touchdown.y == td_height
    assert abs(touchdown.x - xdot * expected) <= 1e-12 * max(1.0, abs(xdot * expected))
    apexes = [e for e in result.events_of("apex") if e.t <= touchdown.t]
    if ydot > 0:
        assert abs(apexes[0].t - ydot / gravity) <= 1e-12 * max(1.0, ydot / gravity)
        assert apexes[0].y == state.y + ydot**2 / (2 * gravity)
    else:
        assert apexes == [] or (ydot == 0 and apexes[0].t == 0.0)


def test_every_flight_of_a_long_run_is_ballistic(running_robot, running_state):
    result = pogo.simulate(running_robot, running_state, t_max=5.0, output_step=None)
    events = result.events
    td_height = running_robot.touchdown_height(running_state.theta)
    checked = 0
    for liftoff, nxt in itertools.pairwise(events):
        if liftoff.kind != "liftoff":
            continue
        assert nxt.kind == "apex"
        assert abs(nxt.t - liftoff.t - liftoff.ydot / 9.81) <= 1e-12
        touchdown = next(e for e in events if e.kind == "touchdown" and e.t > liftoff.t)
        expected = exact_touchdown_time(liftoff.y, liftoff.ydot, td_height, 9.81)
        assert abs(touchdown.t - liftoff.t - expected) <= 1e-12
        checked += 1
    assert checked >= 25
