"""The hybrid flight/stance loop, compiled: one run, or many in a batch.

Flight is closed form. Stance is integrated about the fixed foot with an
embedded Runge–Kutta–Nyström pair under local error control; every event is
located by a safeguarded Newton iteration whose function evaluations are
genuine RKN steps from the start of the step, so an event is as accurate as
the integrator, not as an interpolant.

No sign change inside a step is skipped. Within a step the functions that end
stance behave as follows (l ≤ l0 throughout stance):

* angular momentum about the foot, h = X Ẏ − Y Ẋ, has ḣ = −g X, so it is
  monotone while the mass is behind the foot (X < 0);
* X has Ẍ = (k/m)(l0/l − 1) X, the sign of X, so it crosses zero at most once;
* Y has Ÿ ≈ −g near the ground, so it cannot touch zero and turn back;
* l − l0 can turn back. A step is kept shorter than about a sixth of the
  local oscillation period, so l̇ changes sign at most once in it; when it
  does, the extremum is located and tested, so a grazing liftoff is found.

References
----------
.. [1] "Pouncing Pogo" (the seed study), section 2 and eqs. 1–9.
"""

import math

import numpy as np
from numba import njit

from pogo.core import codes
from pogo.core.dynamics import (
    mechanical_energy,
    polar_from_relative,
    relative_from_polar,
    stance_acceleration,
)
from pogo.core.flight import apex_height, time_to_apex, touchdown_speed, touchdown_time
from pogo.core.integrators import (
    MAX_STAGES,
    euler_flight_step,
    euler_polar_step,
    exact_flight_step,
    rk4_polar_step,
    rkn_embedded_order,
    rkn_is_fsal,
    rkn_stages,
    rkn_step,
)

MAX_HOPS_BOUND = 10_000_000
MAX_STANCE_STEPS = 100_000
MAX_ROOT_ITERATIONS = 100
# A step stays below this many radians of the local oscillation (≈ 1/6 period).
STEP_PHASE_CAP = 1.0
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 5.0
EPS = 2.220446049250313e-16

_EVENT_LENGTH = 0
_EVENT_LENGTH_RATE = 1
_EVENT_ANGULAR_MOMENTUM = 2
_EVENT_REL_X = 3
_EVENT_REL_Y = 4
# What ended a stance step: a liftoff, or else the outcome code of a terminal event.
_LIFTOFF_FOUND = 100


@njit(cache=True)
def point_is_valid(stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta):
    """Whether a start is a valid run (MODEL.md): finite, positive, 0 < θ < π, foot above ground."""
    for value in (stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta):
        if not math.isfinite(value):
            return False
    if stiffness <= 0.0 or leg_length <= 0.0 or mass <= 0.0 or gravity <= 0.0:
        return False
    if not (0.0 < theta < math.pi):
        return False
    return y >= leg_length * math.sin(theta)


@njit(cache=True)
def _push_event(events, count, record, kind, t, x, y, xdot, ydot, length, theta,
                length_rate, thetadot):
    if not record:
        return events, count + 1
    if count >= events.shape[0]:
        grown = np.empty((2 * events.shape[0] + 16, events.shape[1]))
        grown[:count] = events[:count]
        events = grown
    row = events[count]
    row[0] = kind
    row[1] = t
    row[2] = x
    row[3] = y
    row[4] = xdot
    row[5] = ydot
    row[6] = length
    row[7] = theta
    row[8] = length_rate
    row[9] = thetadot
    return events, count + 1


@njit(cache=True, inline="always")
def _write_sample(samples, index, t, x, y, xdot, ydot, length, theta, length_rate,
                  thetadot, foot_x, stance):
    row = samples[index]
    row[0] = t
    row[1] = x
    row[2] = y
    row[3] = xdot
    row[4] = ydot
    row[5] = length
    row[6] = theta
    row[7] = length_rate
    row[8] = thetadot
    row[9] = foot_x
    row[10] = stance


@njit(cache=True)
def _sample_flight(samples, count, next_index, sample_dt, t_end, t0, x0, y0, xdot0,
                   ydot0, gravity, leg_length, theta_i):
    """Write the grid samples of a flight segment that starts at ``t0`` and ends at ``t_end``."""
    if sample_dt <= 0.0:
        return count, next_index
    cos_i = math.cos(theta_i)
    while count < samples.shape[0]:
        ts = next_index * sample_dt
        if ts > t_end:
            break
        tau = ts - t0
        x, y, xdot, ydot = exact_flight_step(x0, y0, xdot0, ydot0, tau, gravity)
        _write_sample(samples, count, ts, x, y, xdot, ydot, leg_length, theta_i, 0.0, 0.0,
                      x - leg_length * cos_i, 0.0)
        count += 1
        next_index += 1
    return count, next_index


@njit(cache=True)
def _event_function(which, rel_x, rel_y, rel_xdot, rel_ydot, k_over_m, leg_length, gravity):
    """Value and time derivative of one of the stance event functions."""
    if which == _EVENT_LENGTH:
        return (
            0.5 * (rel_x * rel_x + rel_y * rel_y - leg_length * leg_length),
            rel_x * rel_xdot + rel_y * rel_ydot,
        )
    if which == _EVENT_LENGTH_RATE:
        accel_x, accel_y = stance_acceleration(rel_x, rel_y, k_over_m, leg_length, gravity)
        return (
            rel_x * rel_xdot + rel_y * rel_ydot,
            rel_xdot * rel_xdot + rel_ydot * rel_ydot + rel_x * accel_x + rel_y * accel_y,
        )
    if which == _EVENT_ANGULAR_MOMENTUM:
        return rel_x * rel_ydot - rel_y * rel_xdot, -gravity * rel_x
    if which == _EVENT_REL_X:
        return rel_x, rel_xdot
    return rel_y, rel_ydot


@njit(cache=True, inline="always")
def _quintic_state(s, span, start, end):
    """Position and velocity at fraction ``s`` of a step from quintic Hermite interpolation.

    Uses position, velocity and acceleration at both ends; only a first guess
    for the root finder, never a reported value.
    """
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5
    h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5
    h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5
    h3 = 1.0 - h0
    h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5
    h5 = 0.5 * s3 - s4 + 0.5 * s5
    d0 = -30.0 * s2 + 60.0 * s3 - 30.0 * s4
    d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4
    d2 = s - 4.5 * s2 + 6.0 * s3 - 2.5 * s4
    d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4
    d5 = 1.5 * s2 - 4.0 * s3 + 2.5 * s4
    span_sq = span * span
    px = (h0 * start[0] + h1 * span * start[2] + h2 * span_sq * start[4]
          + h3 * end[0] + h4 * span * end[2] + h5 * span_sq * end[4])
    py = (h0 * start[1] + h1 * span * start[3] + h2 * span_sq * start[5]
          + h3 * end[1] + h4 * span * end[3] + h5 * span_sq * end[5])
    vx = (d0 * (start[0] - end[0]) / span + d1 * start[2] + d2 * span * start[4]
          + d4 * end[2] + d5 * span * end[4])
    vy = (d0 * (start[1] - end[1]) / span + d1 * start[3] + d2 * span * start[5]
          + d4 * end[3] + d5 * span * end[5])
    return px, py, vx, vy


@njit(cache=True)
def _interpolated_root(which, lo, hi, sign_lo, span, start, end, k_over_m, leg_length,
                       gravity):
    """Root in [lo, hi] (seconds into the step) of an event function along the interpolant."""
    a = lo / span
    b = hi / span
    s = 0.5 * (a + b)
    for _ in range(16):
        px, py, vx, vy = _quintic_state(s, span, start, end)
        value, slope = _event_function(which, px, py, vx, vy, k_over_m, leg_length, gravity)
        if (value < 0.0) == sign_lo:
            a = s
        else:
            b = s
        new = s - value / (slope * span) if slope != 0.0 else 0.5 * (a + b)
        if not (a < new < b):
            new = 0.5 * (a + b)
        if abs(new - s) < 1e-10:
            return new * span
        s = new
    return s * span


@njit(cache=True)
def _taylor_finish(which, tau, delta, rel_x, rel_y, rel_xdot, rel_ydot, tol, k_over_m,
                   leg_length, gravity):
    """Finish a root a tiny time ``delta`` away from an exact state by Taylor expansion.

    Called only when ω·|delta| ≤ ``TAYLOR_REACH``, where a fourth-order expansion
    in position (third in velocity) is exact to rounding. The derivatives of the
    acceleration a = κ f(l) r − g ŷ, with f = l0/l − 1, follow from
    ḟ = −l0 (r·v)/l³ and f̈ = −l0 [(v·v + r·a)/l³ − 3 (r·v)²/l⁵].
    """
    accel_x, accel_y = stance_acceleration(rel_x, rel_y, k_over_m, leg_length, gravity)
    length_sq = rel_x * rel_x + rel_y * rel_y
    length = math.sqrt(length_sq)
    length_cubed = length_sq * length
    radial = rel_x * rel_xdot + rel_y * rel_ydot
    f = leg_length / length - 1.0
    f_dot = -leg_length * radial / length_cubed
    f_ddot = -leg_length * (
        (rel_xdot * rel_xdot + rel_ydot * rel_ydot + rel_x * accel_x + rel_y * accel_y)
        / length_cubed
        - 3.0 * radial * radial / (length_cubed * length_sq))
    jerk_x = k_over_m * (f_dot * rel_x + f * rel_xdot)
    jerk_y = k_over_m * (f_dot * rel_y + f * rel_ydot)
    snap_x = k_over_m * (f_ddot * rel_x + 2.0 * f_dot * rel_xdot + f * accel_x)
    snap_y = k_over_m * (f_ddot * rel_y + 2.0 * f_dot * rel_ydot + f * accel_y)
    d = delta
    px = py = vx = vy = 0.0
    for _ in range(6):
        px = rel_x + d * (rel_xdot + d * (0.5 * accel_x + d * (jerk_x / 6.0 + d * snap_x / 24.0)))
        py = rel_y + d * (rel_ydot + d * (0.5 * accel_y + d * (jerk_y / 6.0 + d * snap_y / 24.0)))
        vx = rel_xdot + d * (accel_x + d * (0.5 * jerk_x + d * snap_x / 6.0))
        vy = rel_ydot + d * (accel_y + d * (0.5 * jerk_y + d * snap_y / 6.0))
        value, slope = _event_function(which, px, py, vx, vy, k_over_m, leg_length, gravity)
        if slope == 0.0:
            break
        correction = value / slope
        if abs(correction) <= tol:
            break
        d -= correction
    return tau + d, px, py, vx, vy


TAYLOR_REACH = 1e-4


@njit(cache=True)
def _locate(which, lo, hi, f_lo, t_start, span, omega, start, end, k_over_m, leg_length,
            gravity, method, stage_x, stage_y):
    """Time offset in (lo, hi] where an event function changes sign, and the state there.

    ``start`` and ``end`` are ``(x, y, ẋ, ẏ, ẍ, ÿ)`` about the foot at the two
    ends of an accepted step of length ``span``; ``f_lo`` is the function's
    value at ``lo``. A guess from quintic Hermite interpolation is refined by
    Newton's method on true RKN steps of the trial length from the start of the
    step, kept inside the bracket; once the Newton correction is below
    1e-4/ω it is finished by Taylor expansion about the last exact state.
    Returns ``(ok, tau, x, y, xdot, ydot)``.
    """
    sign_lo = f_lo < 0.0
    tau = _interpolated_root(which, lo, hi, sign_lo, span, start, end, k_over_m, leg_length,
                             gravity)
    tol = 4.0 * EPS * (abs(t_start) + hi)
    for _ in range(MAX_ROOT_ITERATIONS):
        nx, ny, nvx, nvy, _ex, _ey, _evx, _evy = rkn_step(
            method, start[0], start[1], start[2], start[3], start[4], start[5], tau,
            k_over_m, leg_length, gravity, stage_x, stage_y,
        )
        value, slope = _event_function(which, nx, ny, nvx, nvy, k_over_m, leg_length, gravity)
        if value == 0.0:
            return True, tau, nx, ny, nvx, nvy
        if (value < 0.0) == sign_lo:
            lo = tau
        else:
            hi = tau
        if slope != 0.0:
            delta = -value / slope
            if abs(delta) * omega <= TAYLOR_REACH and lo <= tau + delta <= hi:
                tau_f, fx, fy, fvx, fvy = _taylor_finish(
                    which, tau, delta, nx, ny, nvx, nvy, tol, k_over_m, leg_length, gravity)
                return True, tau_f, fx, fy, fvx, fvy
            new = tau + delta
        else:
            new = 0.5 * (lo + hi)
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - tau) <= tol or hi - lo <= tol:
            return True, tau, nx, ny, nvx, nvy
        tau = new
    return False, tau, start[0], start[1], start[2], start[3]


@njit(cache=True)
def _locate_turn(t_start, span, omega, start, end, k_over_m, leg_length, gravity, method,
                 stage_x, stage_y):
    """Where l̇ vanishes inside a step (an extremum of the leg length)."""
    rate0, _slope = _event_function(_EVENT_LENGTH_RATE, start[0], start[1], start[2],
                                    start[3], k_over_m, leg_length, gravity)
    return _locate(_EVENT_LENGTH_RATE, 0.0, span, rate0, t_start, span, omega, start, end,
                   k_over_m, leg_length, gravity, method, stage_x, stage_y)


@njit(cache=True)
def run_adaptive(stiffness, leg_length, mass, gravity, x0, xdot0, y0, ydot0, theta_i,
                 t_max, max_hops, rtol, method,
                 sample_dt, samples, record_events):
    """Simulate one run with closed-form flight and adaptive RKN stance.

    Parameters
    ----------
    stiffness, leg_length, mass, gravity : float
        k (N/m), l0 (m), m (kg), g (m/s²).
    x0, xdot0, y0, ydot0, theta_i : float
        Start state (m, m/s, m, m/s) and incident angle θ_I (rad); the start
        must pass :func:`point_is_valid`.
    t_max : float
        Time limit, s.
    max_hops : int
        Stop at the apex after this many liftoffs; negative for no limit.
    rtol : float
        Bound on the local error estimate per step, relative to l0 for
        positions and to the touchdown speed (at least sqrt(g l0)) for velocities.
    method : int
        The RKN pair, ``codes.METHOD_RKN86`` or ``codes.METHOD_RKN1210``.
    sample_dt : float
        Trajectory output step, s; zero or negative for none.
    samples : ndarray, shape (n, 11)
        Buffer for trajectory samples (columns in ``codes.SAMPLE_COLUMNS``).
    record_events : bool
        Whether to return the event records.

    Returns
    -------
    tuple
        ``(summary, events, n_samples)``: ``summary`` is a float array
        ``[outcome, detail, failure, t, hops, distance, energy_error,
        accepted_steps, rejected_steps, x, y, xdot, ydot, leg_length, theta,
        leg_rate, thetadot]``; ``events`` has one row per event
        (``codes.EVENT_COLUMNS``).
    """
    k_over_m = stiffness / mass
    sin_i = math.sin(theta_i)
    cos_i = math.cos(theta_i)
    td_height = leg_length * sin_i
    stages = rkn_stages(method)
    fsal = rkn_is_fsal(method)
    stage_x = np.empty(MAX_STAGES)
    stage_y = np.empty(MAX_STAGES)
    exponent = -1.0 / (rkn_embedded_order(method) + 1.0)

    events = np.empty((64 if record_events else 0, codes.N_EVENT_COLUMNS))
    n_events = 0
    n_samples = 0
    next_sample = 0

    energy0 = mechanical_energy(mass, stiffness, leg_length, gravity, y0, xdot0, ydot0,
                                leg_length)
    max_energy_error = 0.0

    t = 0.0
    x = x0
    y = y0
    xdot = xdot0
    ydot = ydot0
    hops = 0
    outcome = -1
    detail = codes.DETAIL_NONE
    failure = codes.NO_FAILURE
    accepted = 0
    rejected = 0
    step_proposal = -1.0
    end_length = leg_length
    end_theta = theta_i
    end_length_rate = 0.0
    end_thetadot = 0.0
    at_start = True
    in_stance = False
    phase_limit_hit = True

    for _phase in range(MAX_HOPS_BOUND):
        # ---------------- flight ----------------
        tau_apex = time_to_apex(ydot, gravity)
        top = apex_height(y, ydot, gravity)
        starts_on_ground = at_start and y == td_height and ydot < 0.0
        at_start = False
        trips = top <= td_height and not starts_on_ground
        at_limit = 0 <= max_hops <= hops
        # The flight ends at its top when the foot cannot clear the ground anywhere in
        # it or the hop limit is reached, else at touchdown; either way at t_max first.
        if trips or at_limit:
            tau_end = tau_apex
        else:
            tau_end = touchdown_time(y, ydot, td_height, gravity)
        if ydot >= 0.0 and not trips and t + tau_apex <= t_max:
            events, n_events = _push_event(
                events, n_events, record_events, codes.APEX, t + tau_apex,
                x + xdot * tau_apex, top, xdot, 0.0, leg_length, theta_i, 0.0, 0.0)
        t_end = min(t + tau_end, t_max)
        n_samples, next_sample = _sample_flight(
            samples, n_samples, next_sample, sample_dt, t_end, t, x, y, xdot, ydot,
            gravity, leg_length, theta_i)
        if t + tau_end > t_max:
            x, y, xdot, ydot = exact_flight_step(x, y, xdot, ydot, t_max - t, gravity)
            t = t_max
            outcome = codes.SURVIVED
            phase_limit_hit = False
            break
        if trips or at_limit:
            x = x + xdot * tau_apex
            y = top
            if tau_apex > 0.0:
                ydot = 0.0
            t = t_end
            outcome = codes.SURVIVED
            if trips:
                outcome = codes.TRIPPED
                if tau_apex == 0.0:
                    detail = codes.DETAIL_LIFTOFF_DESCENDING
            phase_limit_hit = False
            break
        tau_td = tau_end
        ydot = touchdown_speed(y, ydot, td_height, gravity)
        x = x + xdot * tau_td
        y = td_height
        t = t + tau_td
        err = abs(mechanical_energy(mass, stiffness, leg_length, gravity, y, xdot, ydot,
                                    leg_length) - energy0) / abs(energy0)
        max_energy_error = max(max_energy_error, err)

        # ---------------- stance ----------------
        foot_x = x - leg_length * cos_i
        rel_x = leg_length * cos_i
        rel_y = td_height
        rel_xdot = xdot
        rel_ydot = ydot
        momentum = rel_x * rel_ydot - rel_y * rel_xdot
        length_rate0 = (rel_x * rel_xdot + rel_y * rel_ydot) / leg_length
        end_length = leg_length
        end_theta = theta_i
        end_length_rate = length_rate0
        end_thetadot = momentum / (leg_length * leg_length)
        # the first-contact conversion: the rates about the new foot
        events, n_events = _push_event(
            events, n_events, record_events, codes.TOUCHDOWN, t, x, y, xdot, ydot,
            leg_length, theta_i, length_rate0, end_thetadot)
        in_stance = True
        phase_limit_hit = False
        if rel_x < 0.0 and momentum >= 0.0:
            outcome = codes.FELL_BACK
            detail = codes.DETAIL_AT_TOUCHDOWN
            break
        if length_rate0 >= 0.0:
            # The mass moves away from the foot: the spring cannot load.
            outcome = codes.TRIPPED
            detail = codes.DETAIL_LEG_EXTENDING_AT_TOUCHDOWN
            break
        speed_ref = max(math.sqrt(rel_xdot * rel_xdot + rel_ydot * rel_ydot),
                        math.sqrt(gravity * leg_length))
        pos_scale = rtol * leg_length
        vel_scale = rtol * speed_ref
        accel_x, accel_y = stance_acceleration(rel_x, rel_y, k_over_m, leg_length, gravity)
        omega = math.sqrt(k_over_m + gravity / leg_length)
        if step_proposal <= 0.0:
            step_proposal = 0.25 / omega
        step = step_proposal
        first_in_stance = True
        event = -1
        failure = codes.TOO_MANY_STEPS
        for _step in range(MAX_STANCE_STEPS):
            length_sq = rel_x * rel_x + rel_y * rel_y
            thetadot = momentum / length_sq
            omega_eff = math.sqrt(k_over_m + 3.0 * thetadot * thetadot
                                  + gravity / math.sqrt(length_sq))
            trial = min(step, STEP_PHASE_CAP / omega_eff)
            clamped = False
            if t + trial >= t_max:
                trial = t_max - t
                clamped = True
            if trial <= 8.0 * EPS * max(t, 1e-3) and not clamped:
                failure = codes.STEP_UNDERFLOW
                break
            nx, ny, nvx, nvy, ex, ey, evx, evy = rkn_step(
                method, rel_x, rel_y, rel_xdot, rel_ydot, accel_x, accel_y, trial,
                k_over_m, leg_length, gravity, stage_x, stage_y)
            error = max(max(abs(ex), abs(ey)) / pos_scale, max(abs(evx), abs(evy)) / vel_scale)
            if not math.isfinite(error):
                error = 1e10
            if error > 1.0:
                failure = codes.TOO_MANY_STEPS
                rejected += 1
                step = trial * max(MIN_FACTOR, SAFETY * error ** exponent)
                continue
            accepted += 1
            failure = codes.NO_FAILURE
            if fsal:
                naccel_x = stage_x[stages - 1]
                naccel_y = stage_y[stages - 1]
            else:
                naccel_x, naccel_y = stance_acceleration(nx, ny, k_over_m, leg_length, gravity)
            if error == 0.0:
                factor = MAX_FACTOR
            else:
                factor = min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * error ** exponent))
            new_momentum = nx * nvy - ny * nvx
            if first_in_stance:
                # the next stance starts where this one's controller would have
                step_proposal = trial * factor
                first_in_stance = False

            # ---- events in (0, trial] ----
            best = trial + 1.0
            event = -1
            ex_ = 0.0
            ey_ = 0.0
            evx_ = 0.0
            evy_ = 0.0
            begin = (rel_x, rel_y, rel_xdot, rel_ydot, accel_x, accel_y)
            finish = (nx, ny, nvx, nvy, naccel_x, naccel_y)
            g0, d0 = _event_function(_EVENT_LENGTH, rel_x, rel_y, rel_xdot, rel_ydot,
                                     k_over_m, leg_length, gravity)
            g1, d1 = _event_function(_EVENT_LENGTH, nx, ny, nvx, nvy, k_over_m, leg_length,
                                     gravity)
            lift_lo = 0.0
            lift_hi = trial
            f_lo = g0
            f_hi = g1
            lift = False
            if g1 >= 0.0:
                if g0 < 0.0:
                    # one rising crossing, whether or not l turns inside the step
                    lift = True
                elif d0 < 0.0:
                    # the first step leaves l0 going in: the crossing follows the minimum
                    ok, tau_m, mx, my, mvx, mvy = _locate_turn(
                        t, trial, omega_eff, begin, finish, k_over_m, leg_length, gravity,
                        method, stage_x, stage_y)
                    if not ok:
                        failure = codes.ROOT_NOT_CONVERGED
                        break
                    f_lo, _slope = _event_function(_EVENT_LENGTH, mx, my, mvx, mvy,
                                                   k_over_m, leg_length, gravity)
                    lift_lo = tau_m
                    lift = f_lo < 0.0
            elif g0 < 0.0 and d0 > 0.0 and d1 < 0.0:
                # l peaks inside the step: a grazing liftoff if the peak reaches l0
                ok, tau_m, mx, my, mvx, mvy = _locate_turn(
                    t, trial, omega_eff, begin, finish, k_over_m, leg_length, gravity,
                    method, stage_x, stage_y)
                if not ok:
                    failure = codes.ROOT_NOT_CONVERGED
                    break
                f_peak, _slope = _event_function(_EVENT_LENGTH, mx, my, mvx, mvy,
                                                 k_over_m, leg_length, gravity)
                if f_peak >= 0.0:
                    lift = True
                    lift_hi = tau_m
                    f_hi = f_peak
            if lift:
                if f_hi == 0.0 and lift_hi == trial:
                    ok, tau_e, mx, my, mvx, mvy = True, trial, nx, ny, nvx, nvy
                else:
                    ok, tau_e, mx, my, mvx, mvy = _locate(
                        _EVENT_LENGTH, lift_lo, lift_hi, f_lo, t, trial, omega_eff, begin,
                        finish, k_over_m, leg_length, gravity, method, stage_x, stage_y)
                if not ok:
                    failure = codes.ROOT_NOT_CONVERGED
                    break
                best, event, ex_, ey_, evx_, evy_ = tau_e, _LIFTOFF_FOUND, mx, my, mvx, mvy
            if rel_x < 0.0 and nx < 0.0 and momentum < 0.0 and new_momentum >= 0.0:
                # behind the foot the angular momentum only grows (dh/dt = -g X > 0)
                ok, tau_e, mx, my, mvx, mvy = _locate(
                    _EVENT_ANGULAR_MOMENTUM, 0.0, trial, momentum, t, trial, omega_eff,
                    begin, finish, k_over_m, leg_length, gravity, method, stage_x, stage_y)
                if not ok:
                    failure = codes.ROOT_NOT_CONVERGED
                    break
                if tau_e < best:
                    best, event, ex_, ey_, evx_, evy_ = tau_e, codes.FELL_BACK, mx, my, mvx, mvy
                    detail = codes.DETAIL_NONE
            if rel_x >= 0.0 and nx < 0.0:
                ok, tau_e, mx, my, mvx, mvy = _locate(
                    _EVENT_REL_X, 0.0, trial, rel_x, t, trial, omega_eff, begin, finish,
                    k_over_m, leg_length, gravity, method, stage_x, stage_y)
                if not ok:
                    failure = codes.ROOT_NOT_CONVERGED
                    break
                if tau_e < best:
                    best, event, ex_, ey_, evx_, evy_ = tau_e, codes.FELL_BACK, mx, my, mvx, mvy
                    detail = codes.DETAIL_BACKWARD_OVER_FOOT
            if rel_y > 0.0 and ny <= 0.0:
                ok, tau_e, mx, my, mvx, mvy = _locate(
                    _EVENT_REL_Y, 0.0, trial, rel_y, t, trial, omega_eff, begin, finish,
                    k_over_m, leg_length, gravity, method, stage_x, stage_y)
                if not ok:
                    failure = codes.ROOT_NOT_CONVERGED
                    break
                if tau_e < best:
                    # on the ground exactly, so the reported angle is 0 or π, not −π
                    best, event, ex_, ey_, evx_, evy_ = tau_e, codes.COLLAPSED, mx, 0.0, mvx, mvy
                    detail = codes.DETAIL_NONE
            segment = best if event >= 0 else trial

            # ---- trajectory samples inside this step ----
            if sample_dt > 0.0:
                while n_samples < samples.shape[0]:
                    ts = next_sample * sample_dt
                    if ts > t + segment:
                        break
                    sx, sy, svx, svy, _a1, _a2, _a3, _a4 = rkn_step(
                        method, rel_x, rel_y, rel_xdot, rel_ydot, accel_x, accel_y, ts - t,
                        k_over_m, leg_length, gravity, stage_x, stage_y)
                    sl, sth, slr, sthd = polar_from_relative(sx, sy, svx, svy)
                    _write_sample(samples, n_samples, ts, foot_x + sx, sy, svx, svy, sl, sth,
                                  slr, sthd, foot_x, 1.0)
                    n_samples += 1
                    next_sample += 1

            if event >= 0:
                t = t + best
                rel_x, rel_y, rel_xdot, rel_ydot = ex_, ey_, evx_, evy_
            else:
                t = t + trial
                rel_x, rel_y, rel_xdot, rel_ydot = nx, ny, nvx, nvy
                accel_x, accel_y = naccel_x, naccel_y
                momentum = new_momentum
            length = math.sqrt(rel_x * rel_x + rel_y * rel_y)
            err = abs(mechanical_energy(mass, stiffness, leg_length, gravity, rel_y,
                                        rel_xdot, rel_ydot, length) - energy0) / abs(energy0)
            max_energy_error = max(max_energy_error, err)
            if not (math.isfinite(rel_x) and math.isfinite(rel_y)):
                failure = codes.NON_FINITE_STATE
                break
            if event >= 0:
                break
            step = trial * factor
            if clamped:
                break
            failure = codes.TOO_MANY_STEPS

        end_length, end_theta, end_length_rate, end_thetadot = polar_from_relative(
            rel_x, rel_y, rel_xdot, rel_ydot)
        x = foot_x + rel_x
        y = rel_y
        xdot = rel_xdot
        ydot = rel_ydot
        if failure != codes.NO_FAILURE:
            outcome = codes.ERROR
            break
        if event == _LIFTOFF_FOUND:
            hops += 1
            events, n_events = _push_event(
                events, n_events, record_events, codes.LIFTOFF, t, x, y, xdot, ydot,
                end_length, end_theta, end_length_rate, end_thetadot)
            end_length = leg_length
            end_theta = theta_i
            end_length_rate = 0.0
            end_thetadot = 0.0
            in_stance = False
            phase_limit_hit = True
            continue
        if event >= 0:
            outcome = event
            break
        outcome = codes.SURVIVED
        break
    if phase_limit_hit:
        outcome = codes.ERROR
        failure = codes.TOO_MANY_EVENTS
    events, n_events = _push_event(
        events, n_events, record_events, codes.TERMINAL + outcome, t, x, y, xdot, ydot,
        end_length, end_theta, end_length_rate, end_thetadot)
    if sample_dt > 0.0 and n_samples < samples.shape[0]:
        if n_samples == 0 or samples[n_samples - 1, 0] < t:
            foot = x - end_length * math.cos(end_theta)
            _write_sample(samples, n_samples, t, x, y, xdot, ydot, end_length, end_theta,
                          end_length_rate, end_thetadot, foot, 1.0 if in_stance else 0.0)
            n_samples += 1

    summary = _summary(outcome, detail, failure, t, hops, x - x0, max_energy_error, accepted,
                       rejected, x, y, xdot, ydot, end_length, end_theta, end_length_rate,
                       end_thetadot)
    return summary, events[:n_events].copy(), n_samples


@njit(cache=True)
def _summary(outcome, detail, failure, t, hops, distance, energy_error, accepted, rejected,
             x, y, xdot, ydot, length, theta, length_rate, thetadot):
    summary = np.empty(codes.N_SUMMARY)
    summary[0] = outcome
    summary[1] = detail
    summary[2] = failure
    summary[3] = t
    summary[4] = hops
    summary[5] = distance
    summary[6] = energy_error
    summary[7] = accepted
    summary[8] = rejected
    summary[9] = x
    summary[10] = y
    summary[11] = xdot
    summary[12] = ydot
    summary[13] = length
    summary[14] = theta
    summary[15] = length_rate
    summary[16] = thetadot
    return summary


@njit(cache=True)
def run_fixed_step(stiffness, leg_length, mass, gravity, x0, xdot0, y0, ydot0, theta_i,
                   t_max, max_hops, dt, use_rk4, sample_dt, samples, record_events):
    """Simulate one run the seed's way: every phase stepped with a fixed ``dt``.

    Flight is stepped with explicit Euler (``use_rk4`` false; the seed's
    method) or RK4 (exact for ballistic motion); stance steps seed eqs. 7–8 in
    polar form with the same method. Touchdown is taken at the first step whose
    foot height is not positive while descending, with the leg at θ_I through
    the mass (so the spring starts slightly compressed); liftoff at the first
    step with l ≥ l0 and l̇ > 0; the termination rules are tested after every
    step. Arguments and the returned tuple are as for :func:`run_adaptive`;
    the summary's ``accepted_steps`` is the number of steps survived.
    """
    k_over_m = stiffness / mass
    sin_i = math.sin(theta_i)
    cos_i = math.cos(theta_i)
    td_height = leg_length * sin_i
    n_total = int(math.floor(t_max / dt * (1.0 + 1e-12)))  # noqa: RUF046 (numba typing)
    stride = 0
    if sample_dt > 0.0:
        stride = max(1, int(round(sample_dt / dt)))  # noqa: RUF046
    events = np.empty((64 if record_events else 0, codes.N_EVENT_COLUMNS))
    n_events = 0
    n_samples = 0
    energy0 = mechanical_energy(mass, stiffness, leg_length, gravity, y0, xdot0, ydot0,
                                leg_length)
    max_energy_error = 0.0

    x = x0
    y = y0
    xdot = xdot0
    ydot = ydot0
    foot_x = x0 - leg_length * cos_i
    length = leg_length
    theta = theta_i
    length_rate = 0.0
    thetadot = 0.0
    in_stance = False
    hops = 0
    steps = 0
    t = 0.0
    outcome = -1
    detail = codes.DETAIL_NONE
    failure = codes.NO_FAILURE

    if stride > 0:
        _write_sample(samples, 0, 0.0, x, y, xdot, ydot, length, theta, 0.0, 0.0, foot_x, 0.0)
        n_samples = 1
    if ydot == 0.0:
        events, n_events = _push_event(events, n_events, record_events, codes.APEX, 0.0, x, y,
                                       xdot, ydot, length, theta, 0.0, 0.0)
        if y <= td_height:
            outcome = codes.TRIPPED
        elif max_hops == 0:
            outcome = codes.SURVIVED

    while outcome < 0 and steps < n_total:
        if not in_stance:
            ydot_before = ydot
            if use_rk4:
                x, y, xdot, ydot = exact_flight_step(x, y, xdot, ydot, dt, gravity)
            else:
                x, y, xdot, ydot = euler_flight_step(x, y, xdot, ydot, dt, gravity)
            steps += 1
            t = steps * dt
            foot_x = x - leg_length * cos_i
            energy = mechanical_energy(mass, stiffness, leg_length, gravity, y, xdot, ydot,
                                       leg_length)
            max_energy_error = max(max_energy_error, abs(energy - energy0) / abs(energy0))
            clearance = y - td_height
            if ydot_before > 0.0 and ydot <= 0.0:
                events, n_events = _push_event(events, n_events, record_events, codes.APEX, t,
                                               x, y, xdot, ydot, length, theta, 0.0, 0.0)
                if clearance <= 0.0:
                    outcome = codes.TRIPPED
                elif 0 <= max_hops <= hops:
                    outcome = codes.SURVIVED
            if outcome < 0 and ydot < 0.0 and clearance <= 0.0:
                # the leg, held at θ_I, meets the ground below the mass
                foot_x = x - y * cos_i / sin_i
                length, theta, length_rate, thetadot = polar_from_relative(
                    x - foot_x, y, xdot, ydot)
                theta = theta_i
                in_stance = True
                events, n_events = _push_event(events, n_events, record_events,
                                               codes.TOUCHDOWN, t, x, y, xdot, ydot,
                                               length, theta, length_rate, thetadot)
                if theta > 0.5 * math.pi and thetadot >= 0.0:
                    outcome = codes.FELL_BACK
                    detail = codes.DETAIL_AT_TOUCHDOWN
                elif length_rate >= 0.0:
                    outcome = codes.TRIPPED
                    detail = codes.DETAIL_LEG_EXTENDING_AT_TOUCHDOWN
        else:
            if use_rk4:
                length, length_rate, theta, thetadot = rk4_polar_step(
                    length, length_rate, theta, thetadot, dt, k_over_m, leg_length, gravity)
            else:
                length, length_rate, theta, thetadot = euler_polar_step(
                    length, length_rate, theta, thetadot, dt, k_over_m, leg_length, gravity)
            steps += 1
            t = steps * dt
            rel_x, y, xdot, ydot = relative_from_polar(length, theta, length_rate, thetadot)
            x = foot_x + rel_x
            energy = mechanical_energy(mass, stiffness, leg_length, gravity, y, xdot, ydot,
                                       length)
            max_energy_error = max(max_energy_error, abs(energy - energy0) / abs(energy0))
            if not (math.isfinite(length) and math.isfinite(theta)):
                outcome = codes.ERROR
                failure = codes.NON_FINITE_STATE
            elif y <= 0.0 or length <= 0.0:
                outcome = codes.COLLAPSED
            elif theta > 0.5 * math.pi and thetadot >= 0.0:
                outcome = codes.FELL_BACK
            elif length >= leg_length and length_rate > 0.0:
                hops += 1
                in_stance = False
                events, n_events = _push_event(events, n_events, record_events,
                                               codes.LIFTOFF, t, x, y, xdot, ydot,
                                               length, theta, length_rate, thetadot)
                length = leg_length
                theta = theta_i
                length_rate = 0.0
                thetadot = 0.0
                foot_x = x - leg_length * cos_i
                if ydot <= 0.0:
                    if y - td_height <= 0.0:
                        outcome = codes.TRIPPED
                        detail = codes.DETAIL_LIFTOFF_DESCENDING
                    elif 0 <= max_hops <= hops:
                        outcome = codes.SURVIVED
        if stride > 0 and steps % stride == 0 and n_samples < samples.shape[0]:
            _write_sample(samples, n_samples, t, x, y, xdot, ydot, length, theta, length_rate,
                          thetadot, foot_x, 1.0 if in_stance else 0.0)
            n_samples += 1
    if outcome < 0:
        outcome = codes.SURVIVED
    events, n_events = _push_event(
        events, n_events, record_events, codes.TERMINAL + outcome, t, x, y, xdot, ydot,
        length, theta, length_rate, thetadot)
    if stride > 0 and n_samples < samples.shape[0] and samples[n_samples - 1, 0] < t:
        _write_sample(samples, n_samples, t, x, y, xdot, ydot, length, theta, length_rate,
                      thetadot, foot_x, 1.0 if in_stance else 0.0)
        n_samples += 1
    summary = _summary(outcome, detail, failure, t, hops, x - x0, max_energy_error, steps, 0,
                       x, y, xdot, ydot, length, theta, length_rate, thetadot)
    return summary, events[:n_events].copy(), n_samples


@njit(cache=True, nogil=True)
def run_batch(points, t_max, max_hops, method, rtol, dt, out):
    """Run every row of ``points`` and write its summary row into ``out``.

    Parameters
    ----------
    points : ndarray, shape (n, 9)
        Rows of ``(k, l0, m, g, x, ẋ, y, ẏ, θ_I)`` in SI units.
    t_max, max_hops, rtol, dt
        As for :func:`run_adaptive` and :func:`run_fixed_step`.
    method : int
        One of the ``codes.METHOD_*`` integrator codes.
    out : ndarray, shape (n, codes.N_SUMMARY)
        Summaries (see :func:`run_adaptive`); an invalid start gets outcome
        ``codes.INVALID`` and NaN elsewhere.

    Releases the GIL, so threads can run disjoint slices side by side; each row
    is computed exactly as a single run would compute it.
    """
    no_samples = np.empty((0, codes.N_SAMPLE_COLUMNS))
    for i in range(points.shape[0]):
        p = points[i]
        if not point_is_valid(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]):
            out[i, :] = np.nan
            out[i, 0] = codes.INVALID
            continue
        if method == codes.METHOD_EULER or method == codes.METHOD_RK4:
            summary, _ev, _ns = run_fixed_step(
                p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], t_max, max_hops, dt,
                method == codes.METHOD_RK4, 0.0, no_samples, False)
        else:
            summary, _ev, _ns = run_adaptive(
                p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], t_max, max_hops, rtol,
                method, 0.0, no_samples, False)
        out[i, :] = summary
