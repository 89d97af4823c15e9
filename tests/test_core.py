"""The compiled core: its import boundary, its codes, its validity rule."""

import ast
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import pogo
import pogo.core
from pogo.core import codes, point_is_valid
from pogo.core import rkn_kernels as kernels
from pogo.result import EventKind, Outcome

ALLOWED_CORE_IMPORTS = {"math", "json", "importlib", "numpy", "numba", "pogo.core"}


def test_core_imports_nothing_from_the_rest_of_the_package():
    """The core is unit-free and class-free: plain kernels, no plotting, files or models."""
    core = Path(pogo.core.__file__).parent
    found = set()
    for source in core.glob("*.py"):
        for node in ast.walk(ast.parse(source.read_text())):
            if isinstance(node, ast.Import):
                found.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                found.add(node.module)
    outside = {name for name in found
               if not any(name == ok or name.startswith(ok + ".") for ok in ALLOWED_CORE_IMPORTS)}
    assert outside == set()
    assert "pogo.core.codes" in found


def test_outcome_codes_match_the_kernel():
    assert Outcome.SURVIVED.code == codes.SURVIVED
    assert Outcome.FELL_BACK.code == codes.FELL_BACK
    assert Outcome.TRIPPED.code == codes.TRIPPED
    assert Outcome.COLLAPSED.code == codes.COLLAPSED
    assert Outcome.INVALID.code == codes.INVALID
    assert Outcome.ERROR.code == codes.ERROR
    assert {Outcome.from_code(o.code) for o in Outcome} == set(Outcome)
    assert EventKind.from_code(codes.TERMINAL + codes.TRIPPED) == EventKind.TRIPPED
    assert EventKind.from_code(codes.LIFTOFF) == EventKind.LIFTOFF


values = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-2.0, max_value=5.0),
)


@given(k=values, length=values, mass=values, gravity=values, x=values, xdot=values,
       y=values, ydot=values, theta=values)
def test_kernel_validity_agrees_with_the_python_checks(k, length, mass, gravity, x, xdot, y,
                                                       ydot, theta):
    try:
        robot = pogo.Pogo(k, length, mass, gravity)
        state = pogo.State(x, xdot, y, ydot, theta)
        robot.check_start(state)
        python_ok = True
    except pogo.ParameterError:
        python_ok = False
    assert point_is_valid(k, length, mass, gravity, x, xdot, y, ydot, theta) == python_ok


def test_start_exactly_on_the_ground_is_valid():
    theta = 2.0
    assert point_is_valid(200.0, 0.5, 0.3, 9.81, 0.0, 1.0, 0.5 * math.sin(theta), -1.0, theta)


def test_generated_rkn_kernels_are_up_to_date():
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tools"))
    try:
        import kernelgen
    finally:
        sys.path.pop(0)
    assert kernelgen.target().read_text(encoding="utf-8") == kernelgen.source(), (
        "run `python tools/kernelgen.py` to rewrite src/pogo/core/rkn_kernels.py")


@pytest.mark.parametrize("suffix", ["86", "1210"])
def test_wide_and_narrow_rkn_kernels_give_the_same_bits(suffix):
    rng = np.random.default_rng(7)
    lanes = kernels.LANES
    theta = rng.uniform(0.3, 2.8, lanes)
    leg_length = rng.uniform(0.05, 1.0, lanes)
    squeeze = rng.uniform(0.3, 1.0, lanes)
    rows = {
        kernels.ROW_X: leg_length * squeeze * np.cos(theta),
        kernels.ROW_Y: leg_length * squeeze * np.sin(theta),
        kernels.ROW_XDOT: rng.uniform(-6, 6, lanes),
        kernels.ROW_YDOT: rng.uniform(-4, 4, lanes),
        kernels.ROW_ACCEL_X: rng.uniform(-500, 500, lanes),
        kernels.ROW_ACCEL_Y: rng.uniform(-500, 500, lanes),
        kernels.ROW_STEP: rng.uniform(1e-6, 0.05, lanes),
        kernels.ROW_K_OVER_M: rng.uniform(10, 5000, lanes),
        kernels.ROW_LEG_LENGTH: leg_length,
        kernels.ROW_GRAVITY: np.full(lanes, 9.81),
    }
    wide = np.zeros(kernels.ROWS * lanes)
    for row, values in rows.items():
        wide[row * lanes:(row + 1) * lanes] = values
    narrow = wide.copy()
    getattr(kernels, f"step_all_{suffix}")(wide)
    step_one = getattr(kernels, f"step_one_{suffix}")
    for column in range(lanes):
        step_one(narrow, column)
    assert np.array_equal(wide, narrow)
    assert np.all(np.isfinite(wide))
