"""Ballistic flight in closed form (seed eqs. 1–2): apex and touchdown times."""

import math

from numba import njit


@njit(cache=True, inline="always")
def time_to_apex(ydot, gravity):
    """Time from now to the top of the flight, s; zero when already descending."""
    if ydot > 0.0:
        return ydot / gravity
    return 0.0


@njit(cache=True, inline="always")
def apex_height(y, ydot, gravity):
    """Highest height of the mass in the rest of the flight, m."""
    if ydot > 0.0:
        return y + ydot * ydot / (2.0 * gravity)
    return y


@njit(cache=True, inline="always")
def touchdown_time(y, ydot, touchdown_height, gravity):
    """Time from now until the mass descends through ``touchdown_height``, s.

    The later root of y + ẏ τ − g τ²/2 = h, written without cancellation for
    either sign of ẏ. The caller guarantees that the apex is above ``h``.
    """
    drop = y - touchdown_height
    root = math.sqrt(max(ydot * ydot + 2.0 * gravity * drop, 0.0))
    if ydot >= 0.0:
        return (ydot + root) / gravity
    return 2.0 * drop / (root - ydot)


@njit(cache=True, inline="always")
def touchdown_speed(y, ydot, touchdown_height, gravity):
    """Vertical velocity at touchdown, m/s (negative), from energy conservation."""
    return -math.sqrt(max(ydot * ydot + 2.0 * gravity * (y - touchdown_height), 0.0))
