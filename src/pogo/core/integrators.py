"""The integrators: one embedded Runge–Kutta–Nyström step and the seed's fixed steps.

Everything that advances a state by one step lives here, so a method can be
swapped or compared without touching the model or the hybrid loop.
"""

from numba import njit

from pogo.core.codes import METHOD_RKN86
from pogo.core.dynamics import polar_rhs, stance_acceleration
from pogo.core.tableaus import TABLEAUS

_RKN86 = TABLEAUS["rkn86"]
_A86, _B86, _BP86 = _RKN86["a"], _RKN86["b"], _RKN86["bp"]
_BT86, _BPT86, _C86 = _RKN86["bt"], _RKN86["bpt"], _RKN86["c"]
_RKN1210 = TABLEAUS["rkn1210"]
_A1210, _B1210, _BP1210 = _RKN1210["a"], _RKN1210["b"], _RKN1210["bp"]
_BT1210, _BPT1210, _C1210 = _RKN1210["bt"], _RKN1210["bpt"], _RKN1210["c"]
MAX_STAGES = max(_C86.shape[0], _C1210.shape[0])


@njit(cache=True, inline="always")
def _rkn_tableau_step(a, b, bp, bt, bpt, c, rel_x, rel_y, rel_xdot, rel_ydot, accel_x0,
                      accel_y0, step, k_over_m, leg_length, gravity, stage_x, stage_y):
    stages = c.shape[0]
    stage_x[0] = accel_x0
    stage_y[0] = accel_y0
    step_sq = step * step
    for i in range(1, stages):
        sum_x = 0.0
        sum_y = 0.0
        for j in range(i):
            sum_x += a[i, j] * stage_x[j]
            sum_y += a[i, j] * stage_y[j]
        stage_x[i], stage_y[i] = stance_acceleration(
            rel_x + c[i] * step * rel_xdot + step_sq * sum_x,
            rel_y + c[i] * step * rel_ydot + step_sq * sum_y,
            k_over_m, leg_length, gravity,
        )
    pos_x = 0.0
    pos_y = 0.0
    vel_x = 0.0
    vel_y = 0.0
    err_x = 0.0
    err_y = 0.0
    err_vx = 0.0
    err_vy = 0.0
    for i in range(stages):
        pos_x += b[i] * stage_x[i]
        pos_y += b[i] * stage_y[i]
        vel_x += bp[i] * stage_x[i]
        vel_y += bp[i] * stage_y[i]
        err_x += bt[i] * stage_x[i]
        err_y += bt[i] * stage_y[i]
        err_vx += bpt[i] * stage_x[i]
        err_vy += bpt[i] * stage_y[i]
    return (
        rel_x + step * rel_xdot + step_sq * pos_x,
        rel_y + step * rel_ydot + step_sq * pos_y,
        rel_xdot + step * vel_x,
        rel_ydot + step * vel_y,
        step_sq * err_x,
        step_sq * err_y,
        step * err_vx,
        step * err_vy,
    )


@njit(cache=True)
def rkn_step(method, rel_x, rel_y, rel_xdot, rel_ydot, accel_x0, accel_y0, step,
             k_over_m, leg_length, gravity, stage_x, stage_y):
    """One step of an embedded RKN pair for the stance equations about the foot.

    The tableaus are compile-time constants, so each pair's stage loops are
    unrolled and its zero coefficients drop out.

    Parameters
    ----------
    method : int
        ``codes.METHOD_RKN86`` or ``codes.METHOD_RKN1210``.
    rel_x, rel_y : float
        Position of the mass relative to the foot, m.
    rel_xdot, rel_ydot : float
        Its velocity, m/s.
    accel_x0, accel_y0 : float
        Acceleration at the start of the step, m/s² (the first stage, reused).
    step : float
        Step size, s.
    k_over_m, leg_length, gravity : float
        k/m in 1/s², rest length in m, gravity in m/s².
    stage_x, stage_y : ndarray
        Work space for the stage accelerations, at least ``MAX_STAGES`` long;
        on return the last entries hold the final stage.

    Returns
    -------
    tuple of float
        New position and velocity, then the local error estimates of the four
        components (m, m, m/s, m/s).
    """
    if method == METHOD_RKN86:
        return _rkn_tableau_step(_A86, _B86, _BP86, _BT86, _BPT86, _C86, rel_x, rel_y,
                                 rel_xdot, rel_ydot, accel_x0, accel_y0, step, k_over_m,
                                 leg_length, gravity, stage_x, stage_y)
    return _rkn_tableau_step(_A1210, _B1210, _BP1210, _BT1210, _BPT1210, _C1210, rel_x,
                             rel_y, rel_xdot, rel_ydot, accel_x0, accel_y0, step, k_over_m,
                             leg_length, gravity, stage_x, stage_y)


@njit(cache=True, inline="always")
def rkn_stages(method):
    """Number of stages of a pair."""
    if method == METHOD_RKN86:
        return _C86.shape[0]
    return _C1210.shape[0]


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
