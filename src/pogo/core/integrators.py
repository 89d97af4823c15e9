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


# Rows of a lockstep step request, one column per lane.
REQUEST_ROWS = 10
RQ_X, RQ_Y, RQ_XDOT, RQ_YDOT, RQ_ACCEL_X, RQ_ACCEL_Y, RQ_STEP, RQ_K_OVER_M, RQ_LENGTH, \
    RQ_GRAVITY = range(REQUEST_ROWS)
RESULT_ROWS = 8


@njit(cache=True, inline="always", error_model="numpy")
def _rkn_tableau_lanes(a, b, bp, bt, bpt, c, request, lanes, stage_x, stage_y, sum_x, sum_y,
                       out):
    stages = c.shape[0]
    for lane in range(lanes):
        stage_x[0, lane] = request[RQ_ACCEL_X, lane]
        stage_y[0, lane] = request[RQ_ACCEL_Y, lane]
    for i in range(1, stages):
        for lane in range(lanes):
            sum_x[lane] = 0.0
            sum_y[lane] = 0.0
        for j in range(i):
            weight = a[i, j]
            if weight == 0.0:
                continue
            for lane in range(lanes):
                sum_x[lane] += weight * stage_x[j, lane]
                sum_y[lane] += weight * stage_y[j, lane]
        node = c[i]
        for lane in range(lanes):
            step = request[RQ_STEP, lane]
            step_sq = step * step
            stage_x[i, lane], stage_y[i, lane] = stance_acceleration(
                request[RQ_X, lane] + node * step * request[RQ_XDOT, lane]
                + step_sq * sum_x[lane],
                request[RQ_Y, lane] + node * step * request[RQ_YDOT, lane]
                + step_sq * sum_y[lane],
                request[RQ_K_OVER_M, lane], request[RQ_LENGTH, lane],
                request[RQ_GRAVITY, lane],
            )
    for lane in range(lanes):
        pos_x = 0.0
        pos_y = 0.0
        vel_x = 0.0
        vel_y = 0.0
        err_x = 0.0
        err_y = 0.0
        err_vx = 0.0
        err_vy = 0.0
        for i in range(stages):
            accel_x = stage_x[i, lane]
            accel_y = stage_y[i, lane]
            if b[i] != 0.0:
                pos_x += b[i] * accel_x
                pos_y += b[i] * accel_y
            if bp[i] != 0.0:
                vel_x += bp[i] * accel_x
                vel_y += bp[i] * accel_y
            if bt[i] != 0.0:
                err_x += bt[i] * accel_x
                err_y += bt[i] * accel_y
            if bpt[i] != 0.0:
                err_vx += bpt[i] * accel_x
                err_vy += bpt[i] * accel_y
        step = request[RQ_STEP, lane]
        step_sq = step * step
        out[0, lane] = request[RQ_X, lane] + step * request[RQ_XDOT, lane] + step_sq * pos_x
        out[1, lane] = request[RQ_Y, lane] + step * request[RQ_YDOT, lane] + step_sq * pos_y
        out[2, lane] = request[RQ_XDOT, lane] + step * vel_x
        out[3, lane] = request[RQ_YDOT, lane] + step * vel_y
        out[4, lane] = step_sq * err_x
        out[5, lane] = step_sq * err_y
        out[6, lane] = step * err_vx
        out[7, lane] = step * err_vy


# With numpy's error model a division cannot raise, so the lane loops have no
# branch and can be vectorised; a zero length gives inf, which step control rejects.
@njit(cache=True, error_model="numpy")
def rkn_step_lanes(method, request, lanes, stage_x, stage_y, sum_x, sum_y, out):
    """One step of an embedded RKN pair for each of ``lanes`` independent stances at once.

    Lane ``j`` is column ``j`` of every array. Each lane is computed with the
    same operations in the same order as every other, so a run's numbers do
    not depend on its lane or on how many lanes share the call; the loops run
    across lanes innermost, which lets the compiler use vector instructions
    and keeps many square roots and divisions in flight at once.

    Parameters
    ----------
    method : int
        ``codes.METHOD_RKN86`` or ``codes.METHOD_RKN1210``.
    request : ndarray, shape (REQUEST_ROWS, n)
        Per lane: position of the mass about the foot (m), its velocity (m/s),
        its acceleration at the start (m/s², the first stage, reused), the
        step (s), k/m (1/s²), rest length (m) and gravity (m/s²); rows
        ``RQ_*``.
    lanes : int
        How many leading columns to step.
    stage_x, stage_y : ndarray, shape (MAX_STAGES, n)
        Work space for the stage accelerations; on return row ``stages - 1``
        holds the last stage (the new acceleration for a first-same-as-last pair).
    sum_x, sum_y : ndarray, shape (n,)
        Work space.
    out : ndarray, shape (RESULT_ROWS, n)
        New position and velocity, then the local error estimates of the four
        components (m, m, m/s, m/s).
    """
    if method == METHOD_RKN86:
        _rkn_tableau_lanes(_A86, _B86, _BP86, _BT86, _BPT86, _C86, request, lanes, stage_x,
                           stage_y, sum_x, sum_y, out)
    else:
        _rkn_tableau_lanes(_A1210, _B1210, _BP1210, _BT1210, _BPT1210, _C1210, request,
                           lanes, stage_x, stage_y, sum_x, sum_y, out)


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
