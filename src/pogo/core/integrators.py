"""The integrators: facts about the embedded Runge–Kutta–Nyström pairs, and the seed's steps.

The RKN steps themselves are unrolled from the tableaus into
:mod:`pogo.core.rkn_kernels` (written by ``tools/kernelgen.py``); the fixed steps
of the seed's method live here, so a method can be swapped or compared
without touching the model or the hybrid loop.
"""

from numba import njit

from pogo.core.codes import METHOD_RKN86
from pogo.core.dynamics import polar_rhs
from pogo.core.tableaus import TABLEAUS

_RKN86 = TABLEAUS["rkn86"]
_RKN1210 = TABLEAUS["rkn1210"]
_ORDER86, _ORDER1210 = _RKN86["embedded_order"], _RKN1210["embedded_order"]
_FSAL86, _FSAL1210 = _RKN86["fsal"], _RKN1210["fsal"]


@njit(cache=True, inline="always")
def rkn_embedded_order(method):
    """Order of the embedded (error-estimating) solution of a pair."""
    if method == METHOD_RKN86:
        return _ORDER86
    return _ORDER1210


@njit(cache=True, inline="always")
def rkn_is_fsal(method):
    """Whether the last stage is the acceleration at the new point (first same as last)."""
    if method == METHOD_RKN86:
        return _FSAL86
    return _FSAL1210


@njit(cache=True)
def euler_polar_step(length, length_rate, theta, thetadot, dt, k_over_m, leg_length, gravity):
    """One explicit (forward) Euler step of seed eqs. 7–8, the seed's own stepping."""
    d_l, d_lr, d_t, d_td = polar_rhs(
        length, length_rate, theta, thetadot, k_over_m, leg_length, gravity
    )
    return (
        length + dt * d_l,
        length_rate + dt * d_lr,
        theta + dt * d_t,
        thetadot + dt * d_td,
    )


@njit(cache=True)
def rk4_polar_step(length, length_rate, theta, thetadot, dt, k_over_m, leg_length, gravity):
    """One classical fourth-order Runge–Kutta step of seed eqs. 7–8."""
    k1 = polar_rhs(length, length_rate, theta, thetadot, k_over_m, leg_length, gravity)
    half = 0.5 * dt
    k2 = polar_rhs(
        length + half * k1[0], length_rate + half * k1[1],
        theta + half * k1[2], thetadot + half * k1[3],
        k_over_m, leg_length, gravity,
    )
    k3 = polar_rhs(
        length + half * k2[0], length_rate + half * k2[1],
        theta + half * k2[2], thetadot + half * k2[3],
        k_over_m, leg_length, gravity,
    )
    k4 = polar_rhs(
        length + dt * k3[0], length_rate + dt * k3[1],
        theta + dt * k3[2], thetadot + dt * k3[3],
        k_over_m, leg_length, gravity,
    )
    sixth = dt / 6.0
    return (
        length + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        length_rate + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        theta + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2]),
        thetadot + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3]),
    )


@njit(cache=True)
def euler_flight_step(x, y, xdot, ydot, dt, gravity):
    """One explicit Euler step of the ballistic equations (seed eqs. 1–2)."""
    return x + dt * xdot, y + dt * ydot, xdot, ydot - dt * gravity


@njit(cache=True)
def exact_flight_step(x, y, xdot, ydot, dt, gravity):
    """Ballistic flight over ``dt``; also what RK4 gives, as it is exact for quadratics."""
    return x + dt * xdot, y + dt * ydot - 0.5 * gravity * dt * dt, xdot, ydot - gravity * dt
