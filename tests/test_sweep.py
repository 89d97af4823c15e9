"""Sweeps: values equal single runs, invalid points recorded, storage that loses nothing, Dask."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
from hypothesis import given
from hypothesis import strategies as st

import pogo
from pogo.result import Outcome
from pogo.sweep import SweepSpec

ROBOT = pogo.Pogo(200.0, 0.5, 0.3)
STATE = pogo.State(x=0.0, xdot=3.5, y=0.5, ydot=0.0, theta=1.9)
GRID = {"leg_length": np.linspace(0.2, 0.6, 7), "stiffness": np.linspace(100.0, 900.0, 6)}


@pytest.fixture(scope="module")
def reference():
    return pogo.sweep(ROBOT, STATE, GRID, t_max=3.0)


def assert_same(a, b):
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        assert a[name].dtype == b[name].dtype, name
        assert np.array_equal(a[name].values, b[name].values, equal_nan=True), name
    for name in a.coords:
        assert np.array_equal(a[name].values, b[name].values)


def test_values_equal_single_runs_point_by_point(reference):
    assert reference["outcome"].dims == ("leg_length", "stiffness")
    for i, length in enumerate(GRID["leg_length"]):
        for j, k in enumerate(GRID["stiffness"]):
            robot = pogo.Pogo(float(k), float(length), 0.3)
            try:
                robot.check_start(STATE)
            except pogo.InvalidStateError:
                assert reference["outcome"][i, j] == Outcome.INVALID.code
                assert np.isnan(reference["time"][i, j])
                continue
            single = pogo.simulate(robot, STATE, t_max=3.0, output_step=None)
            assert reference["outcome"][i, j] == single.outcome.code
            assert reference["time"][i, j] == single.time
            assert reference["distance"][i, j] == single.distance
            assert reference["hops"][i, j] == single.hops
            assert reference["energy_error"][i, j] == single.energy_error


def test_invalid_points_are_recorded_and_labelled(reference):
    outcome = reference["outcome"]
    assert (outcome == Outcome.INVALID.code).sum() > 0
    assert (outcome != Outcome.INVALID.code).sum() > 0
    assert outcome.attrs["flag_meanings"].split() == [
        "survived", "fell_back", "tripped", "collapsed", "invalid", "error"]
    assert list(outcome.attrs["flag_values"]) == [0, 1, 2, 3, 4, 5]
    assert reference["hops"].values[outcome.values == Outcome.INVALID.code].tolist()[0] == -1


def test_attributes_record_how_to_redo_the_sweep(reference):
    attrs = reference.attrs
    settings = json.loads(attrs["pogo_settings"])
    assert settings["fixed"]["mass"] == 0.3 and settings["fixed"]["theta"] == 1.9
    assert settings["integrator"] == "rkn1210" and settings["rtol"] == 1e-12
    assert settings["t_max"] == 3.0 and settings["pogo_version"] == pogo.__version__
    assert attrs["fixed_xdot"] == 3.5
    assert reference["stiffness"].attrs["units"] == "N/m"
    assert reference["time"].attrs["units"] == "s"
    assert "steps" not in reference


def test_fixed_step_sweeps_report_steps():
    ds = pogo.sweep(ROBOT, STATE, {"theta": [1.8, 1.9, 2.0]}, t_max=0.5, integrator="euler",
                    dt=1e-3)
    assert ds["steps"].values.tolist()[1] == 500
    assert json.loads(ds.attrs["pogo_settings"])["dt"] == 1e-3


def test_threads_and_chunks_do_not_change_results(reference):
    for workers, chunk in ((1, 5), (2, 3), (2, 1000)):
        assert_same(reference, pogo.sweep(ROBOT, STATE, GRID, t_max=3.0, workers=workers,
                                          chunk_points=chunk))


def test_zarr_store_resumes_after_an_interruption(reference, tmp_path):
    store = tmp_path / "study.zarr"
    calls = []

    def stop_after_two_chunks(done, total):
        calls.append(done)
        if len(calls) == 3:
            raise KeyboardInterrupt

    with pytest.raises(pogo.SweepInterrupted) as info:
        pogo.sweep(ROBOT, STATE, GRID, t_max=3.0, store=store, chunk_points=6, workers=1,
                   progress=stop_after_two_chunks)
    assert info.value.done == 2 and info.value.total == 7
    resumed = []
    result = pogo.sweep(ROBOT, STATE, GRID, t_max=3.0, store=store, chunk_points=6, workers=2,
                        progress=lambda done, total: resumed.append(done))
    assert resumed[0] == 12  # the two saved chunks are not recomputed
    assert_same(reference, result.load())
    assert_same(reference, xr.open_zarr(store).load())


def test_a_store_with_other_settings_is_refused(tmp_path):
    store = tmp_path / "study.zarr"
    pogo.sweep(ROBOT, STATE, GRID, t_max=3.0, store=store)
    with pytest.raises(pogo.SweepStoreError, match="t_max"):
        pogo.sweep(ROBOT, STATE, GRID, t_max=4.0, store=store)
    with pytest.raises(pogo.SweepStoreError, match="vary"):
        pogo.sweep(ROBOT, STATE, {"theta": [1.8, 1.9]}, t_max=3.0, store=store)


def test_netcdf_output(reference, tmp_path):
    path = tmp_path / "study.nc"
    pogo.sweep(ROBOT, STATE, GRID, t_max=3.0, store=path)
    assert not (tmp_path / "study.nc.partial.zarr").exists()
    assert_same(reference, xr.load_dataset(path, engine="h5netcdf"))


@pytest.mark.parametrize("vary,name", [
    ({}, "vary"), ({"spin": [1.0]}, "vary"), ({"theta": []}, "theta"),
    ({"theta": [1.0, 1.0]}, "theta"), ({"theta": [1.0, np.nan]}, "theta"),
])
def test_bad_grids_raise(vary, name):
    with pytest.raises(pogo.ParameterError) as info:
        pogo.sweep(ROBOT, STATE, vary)
    assert info.value.name == name


def test_parse_values():
    from pogo.sweep import parse_values

    assert parse_values("0:1:3").tolist() == [0.0, 0.5, 1.0]
    assert parse_values("1,2.5,4").tolist() == [1.0, 2.5, 4.0]
    for bad in ("1:2", "a:b:3", "0:1:0", "x,y"):
        with pytest.raises(pogo.ParameterError):
            parse_values(bad)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as local:
        yield local


def test_dask_cluster_gives_the_local_result(reference, cluster):
    assert_same(reference, pogo.sweep(ROBOT, STATE, GRID, t_max=3.0,
                                      scheduler=cluster.scheduler_address, chunk_points=4))


def test_a_worker_killed_mid_sweep_costs_only_its_chunks(cluster):
    from distributed import Client

    grid = {"theta": np.linspace(1.88, 1.92, 40), "xdot": np.linspace(3.4, 3.6, 20)}
    local = pogo.sweep(ROBOT, STATE, grid, t_max=30.0, chunk_points=20)
    with Client(cluster) as client:
        pids = client.run(os.getpid)
        killed = []

        def kill_one_worker(done, total):
            if done > 0 and not killed:
                victim = sorted(pids.values())[0]
                os.kill(victim, signal.SIGKILL)
                killed.append(victim)

        result = pogo.sweep(ROBOT, STATE, grid, t_max=30.0, chunk_points=20,
                            scheduler=cluster.scheduler_address, progress=kill_one_worker)
        assert killed
        client.wait_for_workers(2, timeout=60)
        assert killed[0] not in client.run(os.getpid).values()
    assert_same(local, result)


def pogo_cli(*args, **kwargs):
    return subprocess.run([sys.executable, "-m", "pogo", *args], capture_output=True, text=True,
                          timeout=300, **kwargs)


def test_cli_sweep_and_plot(tmp_path):
    out = tmp_path / "s.nc"
    done = pogo_cli("sweep", "--vary", "leg_length=0.2:0.6:5", "--vary", "stiffness=100,500,900",
                    "--xdot", "3.5", "--ydot", "0", "--theta", "1.9", "--t-max", "2",
                    "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert "furthest" in done.stdout and "longest survival" in done.stdout
    assert "invalid" in done.stdout
    ds = xr.load_dataset(out, engine="h5netcdf")
    assert ds["distance"].dims == ("leg_length", "stiffness")
    image = tmp_path / "d.png"
    assert pogo_cli("plot", str(out), "--var", "distance", "--out", str(image)).returncode == 0
    assert image.stat().st_size > 10_000
    line = pogo_cli("sweep", "--vary", "theta=1.7:2.1:9", "--t-max", "1", "--out",
                    str(tmp_path / "t.zarr"))
    assert line.returncode == 0
    assert pogo_cli("plot", str(tmp_path / "t.zarr"), "--var", "time").returncode == 0
    again = pogo_cli("sweep", "--vary", "theta=1.7:2.1:9", "--t-max", "1", "--out",
                     str(tmp_path / "t.zarr"))
    assert again.returncode == 0 and "already complete" in again.stderr
    other = pogo_cli("sweep", "--vary", "theta=1.7:2.1:9", "--t-max", "2", "--out",
                     str(tmp_path / "t.zarr"))
    assert other.returncode == 2
    assert other.stderr.strip().splitlines() == [other.stderr.strip()]
    assert "different settings (t_max)" in other.stderr
    bad = pogo_cli("plot", str(out), "--var", "speed")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    bad = pogo_cli("sweep", "--vary", "spin=1:2:3")
    assert bad.returncode == 2 and "NAME" in bad.stderr


def test_cli_ctrl_c_keeps_finished_chunks_and_resumes(tmp_path):
    store = tmp_path / "big.zarr"
    args = ["sweep", "--vary", "theta=1.85:1.95:60", "--vary", "xdot=3.3:3.7:40", "--t-max", "60",
            "--xdot", "3.5", "--ydot", "0", "--chunk-points", "40", "--workers", "1",
            "--out", str(store)]
    process = subprocess.Popen([sys.executable, "-m", "pogo", *args], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    import zarr

    deadline = time.time() + 120
    while time.time() < deadline:
        time.sleep(0.2)
        try:
            mask = zarr.open_group(str(store), mode="r").attrs.get("pogo_done_chunks", "")
        except Exception:
            continue
        if mask and int(mask[:2], 16) != 0:
            break
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=120)
    if process.returncode == 0:
        pytest.skip("the sweep finished before it could be interrupted")
    assert process.returncode == 130
    assert "run the same command again to resume" in stderr
    assert "Traceback" not in stderr
    again = pogo_cli(*args)
    assert again.returncode == 0, again.stderr
    direct = pogo.sweep(ROBOT, pogo.State(0.0, 3.5, 0.5, 0.0, 2.0),
                        {"theta": np.linspace(1.85, 1.95, 60), "xdot": np.linspace(3.3, 3.7, 40)},
                        t_max=60.0)
    assert_same(direct, xr.open_zarr(store).load())




@given(shape=st.lists(st.integers(min_value=1, max_value=9), min_size=1, max_size=4),
       target=st.integers(min_value=1, max_value=200))
def test_chunks_tile_the_grid_exactly_once(shape, target):
    names = ["stiffness", "leg_length", "xdot", "theta"][:len(shape)]
    vary = {name: np.linspace(1.0, 2.0, n) + (0 if name != "stiffness" else 100)
            for name, n in zip(names, shape, strict=True)}
    spec = SweepSpec.build(ROBOT, STATE, vary, 1.0, None, "rkn1210", 1e-12, 1e-4, target)
    covered = np.zeros(spec.shape, dtype=int)
    for block in spec.blocks():
        covered[block] += 1
        assert covered[block].size <= target
    assert np.all(covered == 1)
    assert all(c <= n for c, n in zip(spec.chunks, spec.shape, strict=True))


def test_three_varied_quantities(tmp_path):
    vary = {"theta": [1.8, 1.9, 2.0], "xdot": [3.0, 3.5], "stiffness": [150.0, 200.0, 250.0]}
    ds = pogo.sweep(ROBOT, STATE, vary, t_max=1.0, store=tmp_path / "cube.zarr", chunk_points=4)
    assert ds["outcome"].dims == ("theta", "xdot", "stiffness")
    single = pogo.simulate(pogo.Pogo(250.0, 0.5, 0.3), pogo.State(0.0, 3.0, 0.5, 0.0, 1.9),
                           t_max=1.0, output_step=None)
    point = ds.sel(theta=1.9, xdot=3.0, stiffness=250.0)
    assert float(point["distance"]) == single.distance
    assert int(point["hops"]) == single.hops
