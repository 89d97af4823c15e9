"""What a run reports, and its conversions to dict/JSON, DataFrame, xarray and CSV."""

import json

import numpy as np
import pytest

import pogo


@pytest.fixture(scope="module")
def result():
    return pogo.simulate(pogo.Pogo(200, 0.5, 0.3), pogo.State(0, 3.5, 0.5, 0, 1.9), t_max=1.0)


def test_result_fields(result):
    assert result.outcome == pogo.Outcome.SURVIVED
    assert result.time == 1.0
    assert result.hops == len(result.events_of("liftoff"))
    assert result.distance == pytest.approx(result.final_state["x"], rel=1e-15)
    assert 0 <= result.energy_error < 1e-13
    kinds = [e.kind for e in result.events]
    assert kinds[0] == "apex" and kinds[-1] == "survived"
    assert kinds.count("touchdown") in (result.hops, result.hops + 1)
    assert len(result.apex_heights) == kinds.count("apex")


def test_json_has_the_documented_keys_and_round_trips(result):
    data = json.loads(result.to_json())
    for key in ("outcome", "time", "hops", "distance", "energy_error", "events", "params",
                "state"):
        assert key in data
    assert data["outcome"] == "survived"
    for event in data["events"]:
        assert {"kind", "t", "x", "y", "xdot", "ydot"} <= set(event)
    assert data["params"]["stiffness"] == 200
    assert data["state"]["theta"] == 1.9


def test_trajectory_is_sampled_on_the_output_grid(result):
    traj = result.trajectory
    assert np.allclose(np.diff(traj.t), 1e-3, atol=1e-12)
    assert traj.t[0] == 0.0 and traj.t[-1] == result.time
    assert set(np.unique(traj.stance)) == {0.0, 1.0}
    flight = traj.stance == 0
    assert np.all(traj.theta[flight] == 1.9)


def test_dataframe_and_xarray(result):
    frame = result.trajectory.to_dataframe()
    assert list(frame.columns)[:5] == ["t", "x", "y", "xdot", "ydot"]
    assert len(frame) == len(result.trajectory)
    assert frame["stance"].dtype == bool
    dataset = result.trajectory.to_xarray()
    assert dataset["x"].attrs["units"] == "m"
    assert dataset["t"].attrs["units"] == "s"
    assert dataset.attrs["stiffness"] == 200
    assert float(dataset["energy"].std()) / float(dataset["energy"].mean()) < 1e-13


def test_csv(result, tmp_path):
    path = tmp_path / "run.csv"
    result.trajectory.to_csv(path)
    header = path.read_text().splitlines()[0]
    assert header.startswith("t[s],x[m],y[m],xdot[m/s]")
    table = np.loadtxt(path, delimiter=",", skiprows=1)
    assert table.shape[0] == len(result.trajectory)
    assert np.array_equal(table[:, 1], result.trajectory.x)


def test_fixed_step_result_reports_steps():
    result = pogo.simulate(pogo.Pogo(200, 0.5, 0.3), pogo.State(0, 3.5, 0.5, 0, 1.9), t_max=0.2,
                           integrator="euler", dt=1e-3)
    assert result.steps == 200
    assert result.to_dict()["steps"] == 200
    assert result.rtol is None and result.dt == 1e-3


@pytest.mark.parametrize("kwargs,name", [
    ({"t_max": 0}, "t_max"), ({"t_max": float("nan")}, "t_max"), ({"max_hops": -1}, "max_hops"),
    ({"integrator": "verlet"}, "integrator"), ({"rtol": 1.0}, "rtol"), ({"dt": 0}, "dt"),
    ({"output_step": -1.0}, "output_step"), ({"output_step": 1e-12}, "output_step"),
])
def test_bad_settings_raise_parameter_errors_naming_them(kwargs, name):
    with pytest.raises(pogo.ParameterError) as info:
        pogo.simulate(pogo.Pogo(200, 0.5, 0.3), pogo.State(0, 3.5, 0.5, 0, 1.9), **kwargs)
    assert info.value.name == name
