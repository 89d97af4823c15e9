"""The compiled core: its import boundary, its codes, its validity rule."""

import ast
import math
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

import pogo
import pogo.core
from pogo.core import codes, point_is_valid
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
