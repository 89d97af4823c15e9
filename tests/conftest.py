import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

sys.path.insert(0, str(Path(__file__).parent))

settings.register_profile(
    "ci", derandomize=True, deadline=None, max_examples=40, print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "dev", deadline=None, max_examples=40, suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile("ci" if os.environ.get("CI") else os.environ.get("HYPOTHESIS_PROFILE", "dev"))


@pytest.fixture
def running_robot():
    import pogo

    return pogo.Pogo(stiffness=200.0, leg_length=0.5, mass=0.3)


@pytest.fixture
def running_state():
    import pogo

    return pogo.State(x=0.0, xdot=3.5, y=0.5, ydot=0.0, theta=1.9)
