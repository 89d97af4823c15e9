"""Pieces of the hybrid flight/stance loop, and the seed's fixed-step loop.

The exact (adaptive) loop lives in :mod:`pogo.core.adaptive`; what it shares
with the fixed-step loop here, and the helpers it locates events with, are
kept in this module: validity of a start, event and sample records, the
stance event functions, and the interpolation and Taylor expansion that seed
and finish a root.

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
from pogo.core.integrators import (
    euler_flight_step,
    euler_polar_step,
    exact_flight_step,
    rk4_polar_step,
)

EPS = 2.220446049250313e-16

EVENT_LENGTH = 0
EVENT_LENGTH_RATE = 1
EVENT_ANGULAR_MOMENTUM = 2
EVENT_REL_X = 3
EVENT_REL_Y = 4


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
def push_event(events, count, record, kind, t, x, y, xdot, ydot, length, theta,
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
def write_sample(samples, index, t, x, y, xdot, ydot, length, theta, length_rate,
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
def sample_flight(samples, count, next_index, sample_dt, t_end, t0, x0, y0, xdot0,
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
        write_sample(samples, count, ts, x, y, xdot, ydot, leg_length, theta_i, 0.0, 0.0,
                      x - leg_length * cos_i, 0.0)
        count += 1
        next_index += 1
    return count, next_index


@njit(cache=True)
def event_function(which, rel_x, rel_y, rel_xdot, rel_ydot, k_over_m, leg_length, gravity):
    """Value and time derivative of one of the stance event functions."""
    if which == EVENT_LENGTH:
        return (
            0.5 * (rel_x * rel_x + rel_y * rel_y - leg_length * leg_length),
            rel_x * rel_xdot + rel_y * rel_ydot,
        )
    if which == EVENT_LENGTH_RATE:
        accel_x, accel_y = stance_acceleration(rel_x, rel_y, k_over_m, leg_length, gravity)
        return (
            rel_x * rel_xdot + rel_y * rel_ydot,
            rel_xdot * rel_xdot + rel_ydot * rel_ydot + rel_x * accel_x + rel_y * accel_y,
        )
    if which == EVENT_ANGULAR_MOMENTUM:
        return rel_x * rel_ydot - rel_y * rel_xdot, -gravity * rel_x
    if which == EVENT_REL_X:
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
def interpolated_root(which, lo, hi, f_lo, f_hi, span, start, end, k_over_m, leg_length,
                      gravity):
    """Root in [lo, hi] (seconds into the step) of an event function along the interpolant.

    ``f_lo`` and ``f_hi`` are the function's values at the ends, of opposite
    signs; Newton's method on the interpolant starts from their secant root.
    """
    sign_lo = f_lo < 0.0
    a = lo / span
    b = hi / span
    s = 0.5 * (a + b)
    if f_lo != f_hi:
        secant = a + (b - a) * (f_lo / (f_lo - f_hi))
        if a < secant < b:
            s = secant
    for _ in range(16):
        px, py, vx, vy = _quintic_state(s, span, start, end)
        value, slope = event_function(which, px, py, vx, vy, k_over_m, leg_length, gravity)
        if value == 0.0:
            return s * span
        if (value < 0.0) == sign_lo:
            a = s
        else:
            b = s
        new = s - value / (slope * span) if slope != 0.0 else 0.5 * (a + b)
        if not (a < new < b):
            new = 0.5 * (a + b)
        # ample: the root is refined on true steps; converging, this step's error is squared
        if abs(new - s) < 1e-6:
            return new * span
        s = new
    return s * span


@njit(cache=True)
def taylor_finish(which, tau, delta, rel_x, rel_y, rel_xdot, rel_ydot, tol, k_over_m,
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
        value, slope = event_function(which, px, py, vx, vy, k_over_m, leg_length, gravity)
        if slope == 0.0:
            break
        correction = value / slope
        if abs(correction) <= tol:
            break
        d -= correction
    return tau + d, px, py, vx, vy


@njit(cache=True)
def summary_row(outcome, detail, failure, t, hops, distance, energy_error, accepted, rejected,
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
    step. Arguments and the returned tuple are as for
    :func:`~pogo.core.adaptive.run_adaptive`;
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
        write_sample(samples, 0, 0.0, x, y, xdot, ydot, length, theta, 0.0, 0.0, foot_x, 0.0)
        n_samples = 1
    if ydot == 0.0:
        events, n_events = push_event(events, n_events, record_events, codes.APEX, 0.0, x, y,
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
                events, n_events = push_event(events, n_events, record_events, codes.APEX, t,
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
                events, n_events = push_event(events, n_events, record_events,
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
                events, n_events = push_event(events, n_events, record_events,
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
            write_sample(samples, n_samples, t, x, y, xdot, ydot, length, theta, length_rate,
                          thetadot, foot_x, 1.0 if in_stance else 0.0)
            n_samples += 1
    if outcome < 0:
        outcome = codes.SURVIVED
    events, n_events = push_event(
        events, n_events, record_events, codes.TERMINAL + outcome, t, x, y, xdot, ydot,
        length, theta, length_rate, thetadot)
    if stride > 0 and n_samples < samples.shape[0] and samples[n_samples - 1, 0] < t:
        write_sample(samples, n_samples, t, x, y, xdot, ydot, length, theta, length_rate,
                      thetadot, foot_x, 1.0 if in_stance else 0.0)
        n_samples += 1
    summary = summary_row(outcome, detail, failure, t, hops, x - x0, max_energy_error, steps, 0,
                       x, y, xdot, ydot, length, theta, length_rate, thetadot)
    return summary, events[:n_events].copy(), n_samples
