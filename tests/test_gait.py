"""Gait analysis: the public case, symmetry, stability by simulation, inverse problems, maps."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import pogo
from pogo.gait import (
    apex_map,
    basin,
    energy_from,
    fixed_points,
    periodic_angle,
    periodic_stiffness,
    stability_map,
)

# Geyer (2005) thesis parameters, as used in Tedrake's Underactuated Robotics notes
MASS, LENGTH, G = 80.0, 1.0, 9.81
GEYER = pogo.Pogo(stiffness=10.7 * MASS * G / LENGTH, leg_length=LENGTH, mass=MASS, gravity=G)
ENERGY = 1.61 * MASS * G * LENGTH
THETA = 2 * math.pi / 3  # angle of attack 60°


@pytest.fixture(scope="module")
def gaits():
    return fixed_points(GEYER, THETA, ENERGY)


def test_public_case_has_a_stable_and_an_unstable_gait(gaits):
    assert len(gaits) == 2
    stable, unstable = gaits
    assert stable.stable and not unstable.stable
    assert stable.apex_height == pytest.approx(0.87, abs=0.01)
    assert unstable.apex_height == pytest.approx(0.92, abs=0.01)
    assert 0 < stable.multiplier < 1 < unstable.multiplier


def test_fixed_points_are_periodic_with_a_symmetric_stance(gaits):
    for gait in gaits:
        assert gait.liftoff_angle == pytest.approx(math.pi - THETA, abs=1e-9)
        state = GEYER.apex_state_from_energy(ENERGY, gait.apex_height, THETA)
        hop = pogo.simulate(GEYER, state, t_max=100, max_hops=1, output_step=None)
        touchdown, liftoff = hop.events_of("touchdown")[0], hop.events_of("liftoff")[0]
        assert liftoff.ydot == pytest.approx(-touchdown.ydot, abs=1e-9)
        assert liftoff.xdot == pytest.approx(touchdown.xdot, abs=1e-9)
        assert hop.apex_heights[-1] == pytest.approx(gait.apex_height, abs=1e-11)


def test_stable_gait_holds_for_100_hops_and_unstable_one_is_left(gaits):
    stable, unstable = gaits
    state = GEYER.apex_state_from_energy(ENERGY, stable.apex_height, THETA)
    run = pogo.simulate(GEYER, state, t_max=1e4, max_hops=100, output_step=None)
    assert run.outcome == pogo.Outcome.SURVIVED and run.hops == 100
    assert np.max(np.abs(run.apex_heights - stable.apex_height)) < 1e-9
    near = GEYER.apex_state_from_energy(ENERGY, unstable.apex_height + 1e-6, THETA)
    run = pogo.simulate(GEYER, near, t_max=1e4, max_hops=100, output_step=None)
    assert np.max(np.abs(run.apex_heights - unstable.apex_height)) > 1e-3


def test_multiplier_agrees_with_independent_finite_differences(gaits):
    for gait in gaits:
        step = 1e-5

        def next_height(y):
            state = GEYER.apex_state_from_energy(ENERGY, y, THETA)
            return pogo.simulate(GEYER, state, t_max=100, max_hops=1,
                                 output_step=None).apex_heights[-1]

        estimate = (next_height(gait.apex_height + step)
                    - next_height(gait.apex_height - step)) / (2 * step)
        assert gait.multiplier == pytest.approx(estimate, abs=1e-5)
        assert gait.multiplier_error < 1e-5


def test_apex_map_equals_single_runs():
    heights = np.linspace(0.87, 1.3, 9)
    sampled = apex_map(GEYER, THETA, ENERGY, heights)
    for y, nxt, outcome in zip(heights, sampled.next_heights, sampled.outcomes, strict=True):
        state = GEYER.apex_state_from_energy(ENERGY, float(y), THETA)
        run = pogo.simulate(GEYER, state, t_max=1e6, max_hops=1, output_step=None)
        assert outcome == run.outcome.value
        if outcome == "survived":
            assert nxt == run.apex_heights[-1]
        else:
            assert np.isnan(nxt)


def test_inverse_problems_recover_the_angle_and_the_stiffness(gaits):
    stable = gaits[0]
    angles = periodic_angle(GEYER, stable.apex_height, stable.apex_speed)
    assert any(abs(a - THETA) < 1e-9 for a in angles)
    stiffnesses = periodic_stiffness(GEYER, THETA, stable.apex_height, stable.apex_speed)
    assert any(abs(k - GEYER.stiffness) < 1e-6 * GEYER.stiffness for k in stiffnesses)
    assert energy_from(GEYER, stable.apex_height, stable.apex_speed) == pytest.approx(ENERGY)


def test_basin_lies_below_the_unstable_gait(gaits):
    stable, unstable = gaits
    result = basin(GEYER, THETA, ENERGY, heights=np.linspace(0.867, 0.95, 84), tol=1e-6)
    low, high = result.range
    assert low < stable.apex_height < high < unstable.apex_height
    above = result.heights > unstable.apex_height + 1e-3
    assert np.all(result.hops[above] == -1)
    assert np.all(result.hops[result.converging] >= 0)


def test_stability_map_matches_fixed_points(gaits):
    angles = np.array([THETA - 0.05, THETA, THETA + 0.05])
    k = GEYER.stiffness
    ds = stability_map(GEYER, ENERGY, {"theta": angles, "stiffness": [0.8 * k, k, 1.2 * k]},
                       n_scan=200)
    assert ds["n_fixed_points"].dims == ("theta", "stiffness")
    assert int(ds["n_fixed_points"].sel(theta=THETA, stiffness=k)) == 2
    assert float(ds["stable_height"].sel(theta=THETA, stiffness=k)) == pytest.approx(
        gaits[0].apex_height, abs=1e-12)
    assert ds.attrs["map_evaluations"] > 9 * 200


@pytest.mark.parametrize("energy", [0.0, -1.0, math.nan, 0.5 * MASS * G])
def test_energy_below_touchdown_height_is_an_error(energy):
    with pytest.raises(pogo.ParameterError, match="energy"):
        fixed_points(GEYER, THETA, energy)


def pogo_cli(*args):
    return subprocess.run([sys.executable, "-m", "pogo", "gait", *args], capture_output=True,
                          text=True, timeout=300)


def test_cli_gait(tmp_path):
    out = pogo_cli("-k", str(GEYER.stiffness), "-l", "1", "-m", "80", "--attack-angle", "60",
                   "--energy", str(ENERGY), "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    heights = [g["apex_height"] for g in data["fixed_points"]]
    assert heights[0] == pytest.approx(0.8768, abs=1e-3)
    assert [g["stable"] for g in data["fixed_points"]] == [True, False]
    assert {"apex_height", "apex_speed", "multiplier", "stable"} <= set(data["fixed_points"][0])
    image = tmp_path / "map.png"
    assert pogo_cli("--plot", str(image)).returncode == 0 and image.stat().st_size > 10_000
    nc = tmp_path / "region.nc"
    made = pogo_cli("--map", "--vary", "theta=1.9:2.1:4", "--vary", "stiffness=150:300:3",
                    "--out", str(nc))
    assert made.returncode == 0, made.stderr
    assert nc.exists() and nc.with_suffix(".png").exists()
    plotted = subprocess.run([sys.executable, "-m", "pogo", "plot", str(nc), "--var",
                              "n_fixed_points", "--out", str(tmp_path / "n.png")],
                             capture_output=True, text=True, timeout=120)
    assert plotted.returncode == 0, plotted.stderr
    bad = pogo_cli("--theta", "2", "--attack-angle", "60")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1


def test_coarse_scans_still_find_gaits_next_to_the_range_ends(gaits):
    """The stable gait lies 0.011 m above l0·sin θ, below the first midpoint of an 8-point scan."""
    coarse = fixed_points(GEYER, THETA, ENERGY, n_scan=8)
    assert [g.stable for g in coarse] == [True, False]
    for found, fine in zip(coarse, gaits, strict=True):
        assert found.apex_height == pytest.approx(fine.apex_height, abs=1e-11)
