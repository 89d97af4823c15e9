"""The seed's fixed-step stepping: its convergence order and what it does to a run."""

import math

import numpy as np
import pytest

import pogo
from pogo.core.integrators import euler_polar_step, rk4_polar_step


def _stance_endpoint(step, dt, n):
    """Integrate seed eqs. 7–8 over n·dt from a fixed stance state."""
    state = (0.5, -0.9, 2.0, -1.5)
    for _ in range(n):
        state = step(*state, dt, 200.0 / 0.3, 0.5, 9.81)
    return np.array(state)


def _reference_endpoint(duration):
    from scipy.integrate import solve_ivp

    def rhs(_t, s):
        length, rate, theta, thetadot = s
        return [rate, -(200 / 0.3) * (length - 0.5) - 9.81 * math.sin(theta) + length * thetadot**2,
                thetadot, -2 * rate * thetadot / length - 9.81 / length * math.cos(theta)]

    sol = solve_ivp(rhs, (0, duration), [0.5, -0.9, 2.0, -1.5], method="DOP853", rtol=1e-13,
                    atol=1e-13)
    return sol.y[:, -1]


@pytest.mark.parametrize("step,order", [(euler_polar_step, 1), (rk4_polar_step, 4)])
def test_convergence_order_of_the_fixed_step_methods(step, order):
    duration = 0.05
    exact = _reference_endpoint(duration)
    counts = np.array([50, 100, 200, 400, 800])
    errors = [np.max(np.abs(_stance_endpoint(step, duration / n, n) - exact)) for n in counts]
    slope = -np.polyfit(np.log(counts), np.log(errors), 1)[0]
    assert slope == pytest.approx(order, abs=0.15)


def test_seed_example_falls_back_at_the_first_touchdown_with_every_method():
    robot, state = pogo.from_seed_tuple(pogo.SEED_EXAMPLE)
    exact = pogo.simulate(robot, state, output_step=None)
    assert exact.outcome == pogo.Outcome.FELL_BACK
    assert exact.hops == 0
    assert exact.events_of("touchdown")[0].thetadot > 0
    for integrator in ("euler", "rk4"):
        result = pogo.simulate(robot, state, integrator=integrator, dt=1e-4, output_step=None)
        assert result.outcome == pogo.Outcome.FELL_BACK
        # contact is taken at the first step past the touchdown
        assert 0 <= result.time - exact.time < 1e-4 + 1e-12
        assert result.steps == round(result.time / 1e-4)


def test_fixed_step_runs_converge_to_the_exact_run(running_robot, running_state):
    exact = pogo.simulate(running_robot, running_state, t_max=1.0, output_step=None)
    errors = []
    for dt in (1e-4, 1e-5):
        result = pogo.simulate(running_robot, running_state, t_max=1.0, integrator="rk4", dt=dt,
                               output_step=None)
        assert result.hops == exact.hops
        errors.append(abs(result.distance - exact.distance))
    assert errors[1] < errors[0] / 5


def test_euler_does_not_conserve_energy_and_its_error_shrinks_with_dt(running_robot,
                                                                       running_state):
    coarse = pogo.simulate(running_robot, running_state, t_max=0.5, integrator="euler",
                           dt=1e-4, output_step=None)
    fine = pogo.simulate(running_robot, running_state, t_max=0.5, integrator="euler", dt=1e-5,
                         output_step=None)
    assert coarse.energy_error > 1e-4
    assert fine.energy_error < coarse.energy_error / 5
    assert coarse.steps == 5000 or coarse.outcome != pogo.Outcome.SURVIVED


def test_steps_count_the_time_steps_survived(running_robot, running_state):
    result = pogo.simulate(running_robot, running_state, t_max=0.3, integrator="euler",
                           dt=1e-3, output_step=None)
    assert result.outcome == pogo.Outcome.SURVIVED
    assert result.steps == 300
    assert result.time == pytest.approx(0.3, abs=1e-12)
