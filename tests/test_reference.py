"""Cross-check against an independent solve_ivp (DOP853) implementation in tests/reference.py."""

import math

import pytest

import pogo
from reference import reference_run

CASES = {
    "survived running": ((200, 0.5, 0.3, 9.81, 0, 3.5, 0.5, 0, 1.9), 5.0, None),
    "survived hop limit": ((200, 0.5, 0.3, 9.81, 0, 3.5, 0.5, 0, 1.9), 5.0, 7),
    "fell back at touchdown (seed example)": ((200, 0.5, 0.3, 9.81, 0, 0.2, 0.5, -0.3, 2), 5.0,
                                              None),
    "fell back in stance": ((200, 0.5, 0.3, 9.81, 0, 0.9, 0.55, 0, 1.8), 5.0, None),
    "fell back over the foot": ((3, 0.5, 0.3, 9.81, 0, -1.0, 0.6, 0, 1.3), 5.0, None),
    "tripped at liftoff": ((20, 0.5, 0.3, 9.81, 0, 2.0, 0.5, 0, 1.9), 5.0, None),
    "collapsed": ((3, 0.5, 0.3, 9.81, 0, 1.0, 0.6, 0, 1.9), 5.0, None),
    "heavy robot, survived": ((80 * 9.81 * 10.7, 1.0, 80.0, 9.81, 0, 5.0, 1.0, 0, 2.0), 3.0,
                              None),
}


@pytest.mark.parametrize("name", list(CASES))
def test_same_outcomes_hops_times_and_distances_as_solve_ivp(name):
    (k, length, m, g, x, xdot, y, ydot, theta), t_max, max_hops = CASES[name]
    reference = reference_run(k, length, m, g, x, xdot, y, ydot, theta, t_max, max_hops)
    result = pogo.simulate(pogo.Pogo(k, length, m, g), pogo.State(x, xdot, y, ydot, theta),
                           t_max=t_max, max_hops=max_hops, output_step=None)
    assert result.outcome.value == reference["outcome"]
    assert result.hops == reference["hops"]
    assert result.time == pytest.approx(reference["time"], abs=1e-7)
    assert result.distance == pytest.approx(reference["distance"], abs=1e-7)
    ours = [(e.kind.value, e.t) for e in result.events if e.kind in ("touchdown", "liftoff")]
    theirs = [(kind, t) for kind, t in reference["events"] if kind in ("touchdown", "liftoff")]
    assert [k for k, _ in ours] == [k for k, _ in theirs]
    assert max((abs(a - b) for (_, a), (_, b) in zip(ours, theirs, strict=True)),
               default=0.0) < 1e-7


def test_the_cases_cover_every_outcome():
    outcomes = set()
    for (k, length, m, g, x, xdot, y, ydot, theta), t_max, max_hops in CASES.values():
        result = pogo.simulate(pogo.Pogo(k, length, m, g),
                               pogo.State(x, xdot, y, ydot, theta), t_max=t_max,
                               max_hops=max_hops, output_step=None)
        outcomes.add(result.outcome)
    assert outcomes == {pogo.Outcome.SURVIVED, pogo.Outcome.FELL_BACK, pogo.Outcome.TRIPPED,
                        pogo.Outcome.COLLAPSED}
    assert math.isfinite(result.distance)


def test_a_stance_that_dips_and_returns_within_one_step_lifts_off_after_its_minimum():
    # A short, stiff leg hit while rotating fast (θ̇ ≈ −85 rad/s): l dips below l0 and
    # returns inside the first step. At touchdown l = l0 holds only to rounding, which
    # once sent the liftoff search to the contact instant itself (l̇ < 0 there).
    k, length, m = 1042.0644974066954, 0.05951663114359532, 1.963616101411131
    state = (0.0, 4.754672077905598, 0.14757847669215765, -1.1672549756879147,
             1.2855727403967758)
    result = pogo.simulate(pogo.Pogo(k, length, m), pogo.State(*state), t_max=1.0,
                           output_step=None)
    touchdown = result.events_of("touchdown")[0]
    liftoff = result.events_of("liftoff")[0]
    assert liftoff.t > touchdown.t
    assert liftoff.leg_rate > 0.0
    x, xdot, y, ydot, theta = state
    ref = reference_run(k, length, m, 9.81, x, xdot, y, ydot, theta, 1.0)
    assert result.outcome.value == ref["outcome"]
    assert result.hops == ref["hops"]
    assert result.time == pytest.approx(ref["time"], abs=1e-9)
