"""Equations of motion of the Pogo SLIP model, as plain compiled functions.

Stance is integrated in Cartesian coordinates relative to the foot, where the
acceleration depends on position only (a Nyström form). This is the same
physics as the seed's polar equations 7–8, which :func:`polar_rhs` states and
the fixed-step integrators use.

References
----------
.. [1] "Pouncing Pogo" (the seed study), eqs. 1–2 (flight) and 7–8 (stance).
"""

import math

from numba import njit


@njit(cache=True, inline="always")
def stance_acceleration(rel_x, rel_y, k_over_m, leg_length, gravity):
    """Acceleration of the mass in stance, m/s², from its position about the foot.

    The spring pushes along the leg with force k (l0 - l); gravity pulls down.
    """
    length = math.sqrt(rel_x * rel_x + rel_y * rel_y)
    factor = k_over_m * (leg_length / length - 1.0)
    return factor * rel_x, factor * rel_y - gravity


@njit(cache=True, inline="always")
def polar_rhs(length, length_rate, theta, thetadot, k_over_m, leg_length, gravity):
    """Time derivative of ``(l, l̇, θ, θ̇)`` in stance (seed eqs. 7–8)."""
    length_accel = (
        -k_over_m * (length - leg_length)
        - gravity * math.sin(theta)
        + length * thetadot * thetadot
    )
    theta_accel = (
        -2.0 * length_rate * thetadot / length - gravity / length * math.cos(theta)
    )
    return length_rate, length_accel, thetadot, theta_accel


@njit(cache=True, inline="always")
def mechanical_energy(mass, stiffness, leg_length, gravity, y, xdot, ydot, length):
    """Total energy, J. ``length`` is the leg length in stance, ``leg_length`` in flight."""
    stretch = length - leg_length
    return (
        0.5 * mass * (xdot * xdot + ydot * ydot)
        + mass * gravity * y
        + 0.5 * stiffness * stretch * stretch
    )


@njit(cache=True, inline="always")
def polar_from_relative(rel_x, rel_y, rel_xdot, rel_ydot):
    """``(l, θ, l̇, θ̇)`` of the mass about the foot from Cartesian position and velocity."""
    length_sq = rel_x * rel_x + rel_y * rel_y
    length = math.sqrt(length_sq)
    theta = math.atan2(rel_y, rel_x)
    length_rate = (rel_x * rel_xdot + rel_y * rel_ydot) / length
    thetadot = (rel_x * rel_ydot - rel_y * rel_xdot) / length_sq
    return length, theta, length_rate, thetadot


@njit(cache=True, inline="always")
def relative_from_polar(length, theta, length_rate, thetadot):
    """Cartesian position and velocity about the foot from ``(l, θ, l̇, θ̇)``."""
    cos_t = math.cos(theta)
    sin_t = math.sin(theta)
    return (
        length * cos_t,
        length * sin_t,
        length_rate * cos_t - length * thetadot * sin_t,
        length_rate * sin_t + length * thetadot * cos_t,
    )
