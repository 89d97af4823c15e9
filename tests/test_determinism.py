"""The same input gives bit-identical results, serial or batched, on any number of threads."""

import numpy as np

import pogo
from pogo.core import codes
from pogo.simulate import run_points


def _grid():
    theta = np.linspace(1.75, 2.1, 9)
    xdot = np.linspace(0.5, 4.5, 7)
    th, xd = np.meshgrid(theta, xdot, indexing="ij")
    return th, xd


def test_repeated_runs_are_bit_identical(running_robot, running_state):
    a = pogo.simulate(running_robot, running_state, t_max=3.0)
    b = pogo.simulate(running_robot, running_state, t_max=3.0)
    assert a.to_dict() == b.to_dict()
    assert np.array_equal(a.trajectory.data, b.trajectory.data)


def test_batch_equals_single_runs_bit_for_bit():
    th, xd = _grid()
    for integrator in ("rkn1210", "rkn86", "euler"):
        batch = pogo.simulate_batch(200.0, 0.5, 0.3, 0.0, xd, 0.5, 0.0, th, t_max=2.0,
                                    integrator=integrator, dt=1e-4)
        for index in np.ndindex(th.shape):
            single = pogo.simulate(pogo.Pogo(200.0, 0.5, 0.3),
                                   pogo.State(0.0, float(xd[index]), 0.5, 0.0, float(th[index])),
                                   t_max=2.0, integrator=integrator, dt=1e-4, output_step=None)
            assert batch.outcome[index] == single.outcome.code
            assert batch.time[index] == single.time
            assert batch.distance[index] == single.distance
            assert batch.hops[index] == single.hops
            assert batch.energy_error[index] == single.energy_error


def test_sampling_does_not_change_the_run(running_robot, running_state):
    plain = pogo.simulate(running_robot, running_state, t_max=3.0, output_step=None)
    sampled = pogo.simulate(running_robot, running_state, t_max=3.0, output_step=1e-4)
    assert plain.time == sampled.time and plain.distance == sampled.distance
    assert plain.energy_error == sampled.energy_error


def test_threads_and_chunks_do_not_change_results():
    th, xd = _grid()
    points = np.stack([np.full(th.size, 200.0), np.full(th.size, 0.5), np.full(th.size, 0.3),
                       np.full(th.size, 9.81), np.zeros(th.size), xd.ravel(),
                       np.full(th.size, 0.5), np.zeros(th.size), th.ravel()], axis=1)
    one = run_points(points, 2.0, None, "rkn1210", 1e-12, 1e-4, workers=1)
    two = run_points(points, 2.0, None, "rkn1210", 1e-12, 1e-4, workers=2, chunk_size=3)
    assert np.array_equal(one, two)


def test_invalid_points_are_recorded_not_raised():
    out = pogo.simulate_batch(200.0, [0.5, -1.0, 0.5, 0.5], 0.3, 0.0, 1.0, [0.5, 0.5, 0.1, 0.5],
                              0.0, [1.9, 1.9, 1.9, 4.0], t_max=1.0)
    assert out.outcome.tolist()[1:] == [codes.INVALID] * 3
    assert out.outcome[0] != codes.INVALID
    assert np.isnan(out.time[1:]).all()
    assert out.outcomes()[1] == pogo.Outcome.INVALID


def test_batch_reports_progress():
    seen = []
    pogo.simulate_batch(200.0, 0.5, 0.3, 0.0, np.linspace(1, 4, 50), 0.5, 0.0, 1.9, t_max=1.0,
                        progress=seen.append)
    assert sum(seen) == 50
