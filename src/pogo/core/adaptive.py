"""Exact runs: closed-form flight, adaptive RKN stance, many runs in lockstep.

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

How the work is scheduled
-------------------------
One RKN step is a chain of dependent square roots and divisions, so a
single run leaves most of the processor idle. A batch therefore keeps a
number of runs (lanes) in flight and advances them in lockstep: each lane is
a small state machine (the record :data:`LANE`) that runs its scalar logic
(flight, step control, event tests) until it needs its next RKN step, and
then all lanes' steps are taken in one vectorised call of
:mod:`~pogo.core.rkn_kernels` (or, once few lanes are left, lane by lane with
the narrow kernel, which gives the same bits). A single run is the same
machine with one lane, so a batch and a single run compute the same numbers.
Only the adaptive (RKN) integrators run this way; the seed's fixed-step
methods run one point after another (:mod:`pogo.core.hybrid`).

References
----------
.. [1] "Pouncing Pogo" (the seed study), section 2 and eqs. 1–9.
"""

import math

import numpy as np
from numba import njit

from pogo.core import codes
from pogo.core.dynamics import (
    polar_from_relative,
    stance_acceleration,
)
from pogo.core.flight import apex_height, time_to_apex, touchdown_speed, touchdown_time
from pogo.core.hybrid import (
    EPS,
    EVENT_ANGULAR_MOMENTUM,
    EVENT_LENGTH,
    EVENT_LENGTH_RATE,
    EVENT_REL_X,
    EVENT_REL_Y,
    event_function,
    interpolated_root,
    point_is_valid,
    push_event,
    sample_flight,
    summary_row,
    taylor_finish,
    write_sample,
)
from pogo.core.integrators import rkn_embedded_order, rkn_is_fsal
from pogo.core.rkn_kernels import (
    LANES,
    ROW_ACCEL_X,
    ROW_ACCEL_Y,
    ROW_ERROR,
    ROW_GRAVITY,
    ROW_INV_POS_SCALE,
    ROW_INV_VEL_SCALE,
    ROW_K_OVER_M,
    ROW_LAST_X,
    ROW_LAST_Y,
    ROW_LEG_LENGTH,
    ROW_NEW_X,
    ROW_NEW_XDOT,
    ROW_NEW_Y,
    ROW_NEW_YDOT,
    ROW_OMEGA,
    ROW_SPECIFIC_ENERGY,
    ROW_STEP,
    ROW_X,
    ROW_XDOT,
    ROW_Y,
    ROW_YDOT,
    ROWS,
    step_all_86,
    step_all_1210,
    step_one_86,
    step_one_1210,
)
from pogo.core.tableaus import TABLEAUS

MAX_HOPS_BOUND = 10_000_000
MAX_STANCE_STEPS = 100_000
MAX_ROOT_ITERATIONS = 100
# A step stays below this many radians of the local oscillation (≈ 1/6 period).
STEP_PHASE_CAP = 1.0
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 5.0
# Newton corrections below this many radians of the oscillation are finished by Taylor.
TAYLOR_REACH = 1e-4
# With this many lanes left or fewer, stepping them one by one beats the full width.
NARROW_LANES = 8



def _full_growth_below(embedded_order):
    """Error estimates below this grow the step by ``MAX_FACTOR`` (with a margin of 2)."""
    return 0.5 * (MAX_FACTOR / SAFETY) ** (-(embedded_order + 1.0))


_FULL_GROWTH_86 = _full_growth_below(TABLEAUS["rkn86"]["embedded_order"])
_FULL_GROWTH_1210 = _full_growth_below(TABLEAUS["rkn1210"]["embedded_order"])

# What ended a stance step: a liftoff, or else the outcome code of a terminal event.
_LIFTOFF_FOUND = 100

# Where a lane resumes (its program counter).
_PC_FLIGHT = 1
_PC_TRIAL = 2
_PC_TRIAL_DONE = 3
_PC_AFTER_INWARD_TURN = 4
_PC_AFTER_PEAK = 5
_PC_LIFT = 6
_PC_AFTER_LIFT = 7
_PC_ANGULAR = 8
_PC_AFTER_ANGULAR = 9
_PC_REL_X = 10
_PC_AFTER_REL_X = 11
_PC_REL_Y = 12
_PC_AFTER_REL_Y = 13
_PC_COMMIT = 14
_PC_END_STANCE = 15
_PC_FINISH = 16
_PC_LOCATE = 17
_PC_DONE = 18

_F8 = "f8"
_I8 = "i8"
_B1 = "b1"
LANE = np.dtype([
    # the point
    ("point", _I8), ("stiffness", _F8), ("leg_length", _F8), ("mass", _F8),
    ("gravity", _F8), ("k_over_m", _F8), ("theta_i", _F8), ("cos_i", _F8),
    ("td_height", _F8), ("x0", _F8),
    # the run
    ("pc", _I8), ("phase", _I8), ("t", _F8), ("x", _F8), ("y", _F8), ("xdot", _F8),
    ("ydot", _F8), ("hops", _I8), ("outcome", _I8), ("detail", _I8), ("failure", _I8),
    ("accepted", _I8), ("rejected", _I8), ("step_proposal", _F8), ("end_length", _F8),
    ("end_theta", _F8), ("end_length_rate", _F8), ("end_thetadot", _F8), ("at_start", _B1),
    ("in_stance", _B1), ("phase_limit_hit", _B1),
    ("max_energy_error", _F8), ("specific_energy0", _F8), ("n_events", _I8),
    ("n_samples", _I8), ("next_sample", _I8),
    # what the last phase has left to record (_RECORD_*), and what it needs
    ("pending", _I8), ("fl_t", _F8), ("fl_x", _F8), ("fl_y", _F8), ("fl_xdot", _F8),
    ("fl_ydot", _F8), ("fl_t_end", _F8), ("fl_apex", _B1), ("fl_touchdown", _B1),
    ("lo_length", _F8), ("lo_theta", _F8), ("lo_length_rate", _F8), ("lo_thetadot", _F8),
    # the stance
    ("foot_x", _F8), ("rel_x", _F8), ("rel_y", _F8), ("rel_xdot", _F8), ("rel_ydot", _F8),
    ("momentum", _F8), ("inv_pos_scale", _F8), ("inv_vel_scale", _F8), ("accel_x", _F8),
    ("accel_y", _F8), ("step", _F8), ("first_in_stance", _B1), ("at_contact", _B1), ("event", _I8),
    ("stance_steps", _I8), ("trial", _F8), ("clamped", _B1),
    ("omega_now", _F8),
    # the accepted step
    ("nx", _F8), ("ny", _F8), ("nvx", _F8), ("nvy", _F8), ("naccel_x", _F8),
    ("naccel_y", _F8), ("factor", _F8), ("new_momentum", _F8), ("best", _F8),
    ("ex", _F8), ("ey", _F8), ("evx", _F8), ("evy", _F8), ("lift_lo", _F8),
    ("lift_hi", _F8), ("f_lo", _F8), ("f_hi", _F8), ("n_omega", _F8),
    ("n_specific_energy", _F8),
    # a root being located
    ("loc_which", _I8), ("loc_lo", _F8), ("loc_hi", _F8), ("loc_sign_lo", _B1),
    ("loc_tau", _F8), ("loc_tol", _F8), ("loc_iterations", _I8), ("loc_resume", _I8),
    ("loc_x", _F8), ("loc_y", _F8), ("loc_vx", _F8), ("loc_vy", _F8),
    # the step this lane asks for: from (x, y, ẋ, ẏ, ẍ, ÿ) about the foot, over rq_step
    ("rq_x", _F8), ("rq_y", _F8), ("rq_xdot", _F8), ("rq_ydot", _F8), ("rq_accel_x", _F8),
    ("rq_accel_y", _F8), ("rq_step", _F8),
    # the step it got: new position and velocity, the last stage's acceleration, the
    # scaled error norm (accept at <= 1), and the local frequency and specific energy
    # at the new point
    ("rs_x", _F8), ("rs_y", _F8), ("rs_xdot", _F8), ("rs_ydot", _F8), ("rs_last_x", _F8),
    ("rs_last_y", _F8), ("rs_error", _F8), ("rs_omega", _F8), ("rs_specific_energy", _F8),
])
"""State of one run in flight: the point, the run so far, and where it resumes.

SI units throughout: lengths m, times s, speeds m/s, accelerations m/s², rates
(``omega_now``, ``n_omega``) rad/s, specific energies J/kg; ``inv_pos_scale``
is 1/m and ``inv_vel_scale`` s/m (the reciprocal local error bounds).
"""


@njit(cache=True)
def _load(lane, point, stiffness, leg_length, mass, gravity, x0, xdot0, y0, ydot0, theta_i):
    """Start a run in ``lane``; the start must pass :func:`point_is_valid`."""
    lane.point = point
    lane.stiffness = stiffness
    lane.leg_length = leg_length
    lane.mass = mass
    lane.gravity = gravity
    lane.k_over_m = stiffness / mass
    lane.theta_i = theta_i
    lane.cos_i = math.cos(theta_i)
    lane.td_height = leg_length * math.sin(theta_i)
    lane.x0 = x0
    lane.pc = _PC_FLIGHT
    lane.phase = 0
    lane.t = 0.0
    lane.x = x0
    lane.y = y0
    lane.xdot = xdot0
    lane.ydot = ydot0
    lane.hops = 0
    lane.outcome = -1
    lane.detail = codes.DETAIL_NONE
    lane.failure = codes.NO_FAILURE
    lane.accepted = 0
    lane.rejected = 0
    lane.step_proposal = -1.0
    lane.end_length = leg_length
    lane.end_theta = theta_i
    lane.end_length_rate = 0.0
    lane.end_thetadot = 0.0
    lane.at_start = True
    lane.in_stance = False
    lane.phase_limit_hit = True
    lane.max_energy_error = 0.0
    lane.specific_energy0 = 0.5 * (xdot0 * xdot0 + ydot0 * ydot0) + gravity * y0
    lane.pending = _RECORD_NONE
    lane.n_events = 0
    lane.n_samples = 0
    lane.next_sample = 0


@njit(cache=True, inline="always")
def _request(lane, step):
    """Ask for an RKN step of ``step`` seconds from the start of the current stance step."""
    lane.rq_x = lane.rel_x
    lane.rq_y = lane.rel_y
    lane.rq_xdot = lane.rel_xdot
    lane.rq_ydot = lane.rel_ydot
    lane.rq_accel_x = lane.accel_x
    lane.rq_accel_y = lane.accel_y
    lane.rq_step = step


@njit(cache=True, inline="always")
def _note_energy(lane, specific_energy):
    """Fold the energy per unit mass (J/kg) at a state into the run's largest relative error."""
    err = abs(specific_energy - lane.specific_energy0) / abs(lane.specific_energy0)
    lane.max_energy_error = max(lane.max_energy_error, err)


@njit(cache=True, inline="always")
def _track_energy(lane, y, xdot, ydot, length):
    """:func:`_note_energy` at a state off the RKN grid (the kernels return theirs)."""
    stretch = length - lane.leg_length
    _note_energy(lane, 0.5 * (xdot * xdot + ydot * ydot) + lane.gravity * y
                 + 0.5 * lane.k_over_m * stretch * stretch)


_RECORD_NONE = 0
_RECORD_FLIGHT = 1
_RECORD_LIFTOFF = 2
_RECORD_END = 3


@njit(cache=True)
def _flight(lane, t_max, max_hops):
    """Fly to the next touchdown and set up its stance, or end the run."""
    if lane.phase >= MAX_HOPS_BOUND:
        lane.pc = _PC_FINISH
        return
    lane.phase += 1
    gravity = lane.gravity
    leg_length = lane.leg_length
    td_height = lane.td_height
    t = lane.t
    x = lane.x
    y = lane.y
    xdot = lane.xdot
    ydot = lane.ydot
    lane.fl_t = t
    lane.fl_x = x
    lane.fl_y = y
    lane.fl_xdot = xdot
    lane.fl_ydot = ydot
    lane.fl_touchdown = False
    lane.pending = _RECORD_FLIGHT
    tau_apex = time_to_apex(ydot, gravity)
    top = apex_height(y, ydot, gravity)
    starts_on_ground = lane.at_start and y == td_height and ydot < 0.0
    lane.at_start = False
    trips = top <= td_height and not starts_on_ground
    at_limit = 0 <= max_hops <= lane.hops
    # The flight ends at its top when the foot cannot clear the ground anywhere in
    # it or the hop limit is reached, else at touchdown; either way at t_max first.
    if trips or at_limit:
        tau_end = tau_apex
    else:
        tau_end = touchdown_time(y, ydot, td_height, gravity)
    lane.fl_apex = ydot >= 0.0 and not trips and t + tau_apex <= t_max
    lane.fl_t_end = min(t + tau_end, t_max)
    if t + tau_end > t_max:
        tau = t_max - t
        lane.x = x + tau * xdot
        lane.y = y + tau * ydot - 0.5 * gravity * tau * tau
        lane.ydot = ydot - gravity * tau
        lane.t = t_max
        lane.outcome = codes.SURVIVED
        lane.phase_limit_hit = False
        lane.pc = _PC_FINISH
        return
    if trips or at_limit:
        lane.x = x + xdot * tau_apex
        lane.y = top
        if tau_apex > 0.0:
            lane.ydot = 0.0
        lane.t = lane.fl_t_end
        lane.outcome = codes.SURVIVED
        if trips:
            lane.outcome = codes.TRIPPED
            if tau_apex == 0.0:
                lane.detail = codes.DETAIL_LIFTOFF_DESCENDING
        lane.phase_limit_hit = False
        lane.pc = _PC_FINISH
        return
    ydot = touchdown_speed(y, ydot, td_height, gravity)
    x = x + xdot * tau_end
    t = t + tau_end
    lane.t = t
    lane.x = x
    lane.y = td_height
    lane.ydot = ydot
    _track_energy(lane, td_height, xdot, ydot, leg_length)

    # the stance that follows
    cos_i = lane.cos_i
    rel_x = leg_length * cos_i
    rel_y = td_height
    momentum = rel_x * ydot - rel_y * xdot
    length_rate0 = (rel_x * xdot + rel_y * ydot) / leg_length
    lane.foot_x = x - leg_length * cos_i
    lane.rel_x = rel_x
    lane.rel_y = rel_y
    lane.rel_xdot = xdot
    lane.rel_ydot = ydot
    lane.momentum = momentum
    lane.end_length = leg_length
    lane.end_theta = lane.theta_i
    lane.end_length_rate = length_rate0
    lane.end_thetadot = momentum / (leg_length * leg_length)
    lane.fl_touchdown = True
    lane.in_stance = True
    lane.phase_limit_hit = False
    if rel_x < 0.0 and momentum >= 0.0:
        lane.outcome = codes.FELL_BACK
        lane.detail = codes.DETAIL_AT_TOUCHDOWN
        lane.pc = _PC_FINISH
        return
    if length_rate0 >= 0.0:
        # The mass moves away from the foot: the spring cannot load.
        lane.outcome = codes.TRIPPED
        lane.detail = codes.DETAIL_LEG_EXTENDING_AT_TOUCHDOWN
        lane.pc = _PC_FINISH


@njit(cache=True)
def _record_flight(lane, sample_dt, samples, events, record):
    """Write the last flight's apex, samples and touchdown."""
    t = lane.fl_t
    x = lane.fl_x
    y = lane.fl_y
    xdot = lane.fl_xdot
    ydot = lane.fl_ydot
    leg_length = lane.leg_length
    gravity = lane.gravity
    if lane.fl_apex:
        tau_apex = time_to_apex(ydot, gravity)
        events, lane.n_events = push_event(
            events, lane.n_events, record, codes.APEX, t + tau_apex, x + xdot * tau_apex,
            apex_height(y, ydot, gravity), xdot, 0.0, leg_length, lane.theta_i, 0.0, 0.0)
    lane.n_samples, lane.next_sample = sample_flight(
        samples, lane.n_samples, lane.next_sample, sample_dt, lane.fl_t_end, t, x, y, xdot,
        ydot, gravity, leg_length, lane.theta_i)
    if lane.fl_touchdown:
        # the first-contact conversion: the rates about the new foot
        events, lane.n_events = push_event(
            events, lane.n_events, record, codes.TOUCHDOWN, lane.t, lane.x, lane.y, lane.xdot,
            lane.ydot, leg_length, lane.theta_i, lane.end_length_rate, lane.end_thetadot)
    return events


@njit(cache=True, inline="always")
def _local_frequency(rel_x, rel_y, momentum, k_over_m, gravity):
    """Rate (rad/s) of the fastest local motion in stance: spring, rotation, gravity.

    The RKN kernels (wide and narrow) compute the same at the end of each step.
    """
    inverse = 1.0 / math.sqrt(rel_x * rel_x + rel_y * rel_y)
    thetadot = momentum * inverse * inverse
    return math.sqrt(k_over_m + 3.0 * thetadot * thetadot + gravity * inverse)


@njit(cache=True)
def _start_stance(lane, rtol):
    rel_xdot = lane.rel_xdot
    rel_ydot = lane.rel_ydot
    gravity = lane.gravity
    leg_length = lane.leg_length
    speed_ref = max(math.sqrt(rel_xdot * rel_xdot + rel_ydot * rel_ydot),
                    math.sqrt(gravity * leg_length))
    # the local error bound, taken as reciprocals by the kernels
    lane.inv_pos_scale = 1.0 / (rtol * leg_length)
    lane.inv_vel_scale = 1.0 / (rtol * speed_ref)
    lane.accel_x, lane.accel_y = stance_acceleration(lane.rel_x, lane.rel_y, lane.k_over_m,
                                                     leg_length, gravity)
    if lane.step_proposal <= 0.0:
        lane.step_proposal = 0.25 / math.sqrt(lane.k_over_m + gravity / leg_length)
    lane.step = lane.step_proposal
    lane.omega_now = _local_frequency(lane.rel_x, lane.rel_y, lane.momentum, lane.k_over_m,
                                      gravity)
    lane.first_in_stance = True
    lane.at_contact = True
    lane.event = -1
    lane.failure = codes.TOO_MANY_STEPS
    lane.stance_steps = 0
    lane.pc = _PC_TRIAL


@njit(cache=True, inline="always")
def _trial(lane, t_max):
    """Choose the next trial step and ask for it; False when the stance must end first."""
    if lane.stance_steps >= MAX_STANCE_STEPS:
        lane.pc = _PC_END_STANCE
        return False
    lane.stance_steps += 1
    t = lane.t
    omega_eff = lane.omega_now
    trial = min(lane.step, STEP_PHASE_CAP / omega_eff)
    clamped = False
    if t + trial >= t_max:
        trial = t_max - t
        clamped = True
    if trial <= 8.0 * EPS * max(t, 1e-3) and not clamped:
        lane.failure = codes.STEP_UNDERFLOW
        lane.pc = _PC_END_STANCE
        return False
    lane.trial = trial
    lane.clamped = clamped
    _request(lane, trial)
    lane.pc = _PC_TRIAL_DONE
    return True


@njit(cache=True)
def _begin_locate(lane, which, lo, hi, f_lo, f_hi, resume):
    """Start locating a sign change of event function ``which`` in (lo, hi] of this step.

    ``lo`` and ``hi`` are seconds into the step.

    ``f_lo`` and ``f_hi`` are its values at ``lo`` and ``hi``.
    A guess from quintic Hermite interpolation is refined by Newton's method on
    true RKN steps of the trial length from the start of the step, kept inside
    the bracket; once the Newton correction is below ``TAYLOR_REACH``/ω it is
    finished by Taylor expansion about the last exact state. Asks for the first
    step; the lane resumes at ``resume`` with the root set, or ends its stance
    with ``ROOT_NOT_CONVERGED``.
    """
    begin = (lane.rel_x, lane.rel_y, lane.rel_xdot, lane.rel_ydot, lane.accel_x, lane.accel_y)
    finish = (lane.nx, lane.ny, lane.nvx, lane.nvy, lane.naccel_x, lane.naccel_y)
    sign_lo = f_lo < 0.0
    tau = interpolated_root(which, lo, hi, f_lo, f_hi, lane.trial, begin, finish,
                            lane.k_over_m, lane.leg_length, lane.gravity)
    lane.loc_which = which
    lane.loc_lo = lo
    lane.loc_hi = hi
    lane.loc_sign_lo = sign_lo
    lane.loc_tol = 4.0 * EPS * (abs(lane.t) + hi)
    lane.loc_iterations = 0
    lane.loc_resume = resume
    lane.loc_tau = tau
    _request(lane, tau)
    lane.pc = _PC_LOCATE


@njit(cache=True, inline="always")
def _locate_step(lane):
    """Take in one Newton evaluation (the step just taken); True when another is wanted."""
    nx = lane.rs_x
    ny = lane.rs_y
    nvx = lane.rs_xdot
    nvy = lane.rs_ydot
    which = lane.loc_which
    k_over_m = lane.k_over_m
    leg_length = lane.leg_length
    gravity = lane.gravity
    tau = lane.loc_tau
    lane.loc_iterations += 1
    value, slope = event_function(which, nx, ny, nvx, nvy, k_over_m, leg_length, gravity)
    done = False
    if value == 0.0:
        done = True
    else:
        if (value < 0.0) == lane.loc_sign_lo:
            lane.loc_lo = tau
        else:
            lane.loc_hi = tau
        lo = lane.loc_lo
        hi = lane.loc_hi
        if slope != 0.0:
            delta = -value / slope
            if abs(delta) * lane.omega_now <= TAYLOR_REACH and lo <= tau + delta <= hi:
                tau_f, fx, fy, fvx, fvy = taylor_finish(
                    which, tau, delta, nx, ny, nvx, nvy, lane.loc_tol, k_over_m, leg_length,
                    gravity)
                lane.loc_tau = tau_f
                nx, ny, nvx, nvy = fx, fy, fvx, fvy
                done = True
            new = tau + delta
        else:
            new = 0.5 * (lo + hi)
        if not done:
            if not (lo < new < hi):
                new = 0.5 * (lo + hi)
            if abs(new - tau) <= lane.loc_tol or hi - lo <= lane.loc_tol:
                done = True
            elif lane.loc_iterations >= MAX_ROOT_ITERATIONS:
                lane.failure = codes.ROOT_NOT_CONVERGED
                lane.pc = _PC_END_STANCE
                return False
            else:
                lane.loc_tau = new
                _request(lane, new)
                return True
    lane.loc_x = nx
    lane.loc_y = ny
    lane.loc_vx = nvx
    lane.loc_vy = nvy
    lane.pc = lane.loc_resume
    return False


@njit(cache=True, inline="always")
def _power(error, exponent):
    """``error ** exponent`` in single precision: ample for choosing a step, and cheaper."""
    return float(np.float32(error) ** np.float32(exponent))


@njit(cache=True, inline="always")
def _trial_done(lane, fsal, exponent, full_growth):
    """Accept or reject the trial step just taken; on acceptance, start testing it for events."""
    nx = lane.rs_x
    ny = lane.rs_y
    nvx = lane.rs_xdot
    nvy = lane.rs_ydot
    last_x = lane.rs_last_x
    last_y = lane.rs_last_y
    error = lane.rs_error
    if not math.isfinite(error):
        error = 1e10
    trial = lane.trial
    if error > 1.0:
        lane.failure = codes.TOO_MANY_STEPS
        lane.rejected += 1
        lane.step = trial * max(MIN_FACTOR, SAFETY * _power(error, exponent))
        lane.pc = _PC_TRIAL
        return
    lane.accepted += 1
    lane.failure = codes.NO_FAILURE
    k_over_m = lane.k_over_m
    leg_length = lane.leg_length
    gravity = lane.gravity
    if fsal:
        naccel_x = last_x
        naccel_y = last_y
    else:
        naccel_x, naccel_y = stance_acceleration(nx, ny, k_over_m, leg_length, gravity)
    if error < full_growth:
        # so small that the controller would grow the step by the most it may
        factor = MAX_FACTOR
    else:
        factor = min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * _power(error, exponent)))
    lane.factor = factor
    lane.new_momentum = nx * nvy - ny * nvx
    if lane.first_in_stance:
        # the next stance starts where this one's controller would have
        lane.step_proposal = trial * factor
        lane.first_in_stance = False
    lane.nx = nx
    lane.ny = ny
    lane.nvx = nvx
    lane.nvy = nvy
    # kept apart: an event search in this step overwrites the rs_* fields
    lane.n_omega = lane.rs_omega
    lane.n_specific_energy = lane.rs_specific_energy
    lane.naccel_x = naccel_x
    lane.naccel_y = naccel_y
    lane.best = trial + 1.0
    lane.event = -1

    rel_x = lane.rel_x
    rel_y = lane.rel_y
    g0, d0 = event_function(EVENT_LENGTH, rel_x, rel_y, lane.rel_xdot, lane.rel_ydot,
                            k_over_m, leg_length, gravity)
    if lane.at_contact:
        # l = l0 at touchdown by construction; rounding must not pick the branch below
        g0 = 0.0
    g1, d1 = event_function(EVENT_LENGTH, nx, ny, nvx, nvy, k_over_m, leg_length, gravity)
    lane.lift_lo = 0.0
    lane.lift_hi = trial
    lane.f_lo = g0
    lane.f_hi = g1
    lane.pc = _PC_ANGULAR
    if g1 >= 0.0:
        if g0 < 0.0:
            # one rising crossing, whether or not l turns inside the step
            lane.pc = _PC_LIFT
        elif d0 < 0.0:
            # the first step leaves l0 going in: the crossing follows the minimum
            _begin_locate_turn(lane, _PC_AFTER_INWARD_TURN)
    elif g0 < 0.0 and d0 > 0.0 and d1 < 0.0:
        # l peaks inside the step: a grazing liftoff if the peak reaches l0
        _begin_locate_turn(lane, _PC_AFTER_PEAK)
    elif not (lane.nx < 0.0 or lane.ny <= 0.0):
        # the usual step: none of the terminal tests below can fire
        lane.pc = _PC_COMMIT


@njit(cache=True, inline="always")
def _begin_locate_turn(lane, resume):
    """Locate where l̇ vanishes inside the step (an extremum of the leg length)."""
    rate0, _slope = event_function(EVENT_LENGTH_RATE, lane.rel_x, lane.rel_y, lane.rel_xdot,
                                   lane.rel_ydot, lane.k_over_m, lane.leg_length,
                                   lane.gravity)
    rate1, _slope = event_function(EVENT_LENGTH_RATE, lane.nx, lane.ny, lane.nvx, lane.nvy,
                                   lane.k_over_m, lane.leg_length, lane.gravity)
    _begin_locate(lane, EVENT_LENGTH_RATE, 0.0, lane.trial, rate0, rate1, resume)


@njit(cache=True, inline="always")
def _located_length(lane):
    value, _slope = event_function(EVENT_LENGTH, lane.loc_x, lane.loc_y, lane.loc_vx,
                                   lane.loc_vy, lane.k_over_m, lane.leg_length, lane.gravity)
    return value


@njit(cache=True, inline="always")
def _take_if_first(lane, event, detail, on_ground):
    if lane.loc_tau < lane.best:
        lane.best = lane.loc_tau
        lane.event = event
        lane.ex = lane.loc_x
        # on the ground exactly, so the reported angle is 0 or π, not −π
        lane.ey = 0.0 if on_ground else lane.loc_y
        lane.evx = lane.loc_vx
        lane.evy = lane.loc_vy
        lane.detail = detail


@njit(cache=True)
def _begin_terminal_test(lane, pc):
    """Test the step for one of the terminal events; True when its root is being located."""
    if pc == _PC_ANGULAR:
        # behind the foot the angular momentum only grows (dh/dt = -g X > 0)
        crossed = (lane.rel_x < 0.0 and lane.nx < 0.0 and lane.momentum < 0.0
                   and lane.new_momentum >= 0.0)
        which, start, end = EVENT_ANGULAR_MOMENTUM, lane.momentum, lane.new_momentum
        resume, after = _PC_AFTER_ANGULAR, _PC_REL_X
    elif pc == _PC_REL_X:
        crossed = lane.rel_x >= 0.0 and lane.nx < 0.0
        which, start, end = EVENT_REL_X, lane.rel_x, lane.nx
        resume, after = _PC_AFTER_REL_X, _PC_REL_Y
    else:
        crossed = lane.rel_y > 0.0 and lane.ny <= 0.0
        which, start, end = EVENT_REL_Y, lane.rel_y, lane.ny
        resume, after = _PC_AFTER_REL_Y, _PC_COMMIT
    if not crossed:
        lane.pc = after
        return False
    _begin_locate(lane, which, 0.0, lane.trial, start, end, resume)
    return True


@njit(cache=True)
def _events(lane):
    """Run the event tests of an accepted step from ``lane.pc`` on; True when a step is wanted."""
    while True:
        pc = lane.pc
        if pc == _PC_AFTER_INWARD_TURN:
            lane.f_lo = _located_length(lane)
            lane.lift_lo = lane.loc_tau
            lane.pc = _PC_LIFT if lane.f_lo < 0.0 else _PC_ANGULAR
        elif pc == _PC_AFTER_PEAK:
            f_peak = _located_length(lane)
            lane.pc = _PC_ANGULAR
            if f_peak >= 0.0:
                lane.lift_hi = lane.loc_tau
                lane.f_hi = f_peak
                lane.pc = _PC_LIFT
        elif pc == _PC_LIFT:
            if lane.f_hi == 0.0 and lane.lift_hi == lane.trial:
                lane.best = lane.trial
                lane.event = _LIFTOFF_FOUND
                lane.ex = lane.nx
                lane.ey = lane.ny
                lane.evx = lane.nvx
                lane.evy = lane.nvy
                lane.pc = _PC_ANGULAR
            else:
                _begin_locate(lane, EVENT_LENGTH, lane.lift_lo, lane.lift_hi, lane.f_lo,
                              lane.f_hi, _PC_AFTER_LIFT)
                return True
        elif pc == _PC_AFTER_LIFT:
            lane.best = lane.loc_tau
            lane.event = _LIFTOFF_FOUND
            lane.ex = lane.loc_x
            lane.ey = lane.loc_y
            lane.evx = lane.loc_vx
            lane.evy = lane.loc_vy
            lane.pc = _PC_ANGULAR
        elif pc == _PC_ANGULAR or pc == _PC_REL_X or pc == _PC_REL_Y:
            if _begin_terminal_test(lane, pc):
                return True
        elif pc == _PC_AFTER_ANGULAR:
            _take_if_first(lane, codes.FELL_BACK, codes.DETAIL_NONE, False)
            lane.pc = _PC_REL_X
        elif pc == _PC_AFTER_REL_X:
            _take_if_first(lane, codes.FELL_BACK, codes.DETAIL_BACKWARD_OVER_FOOT, False)
            lane.pc = _PC_REL_Y
        elif pc == _PC_AFTER_REL_Y:
            _take_if_first(lane, codes.COLLAPSED, codes.DETAIL_NONE, True)
            lane.pc = _PC_COMMIT
        else:
            return False


@njit(cache=True)
def _sample_stance(lane, method, segment, sample_dt, samples, buffer):
    """Write the grid samples inside this step, each an exact RKN step from its start.

    Uses column 0 of ``buffer``, which holds no pending request at this point.
    """
    if sample_dt <= 0.0:
        return
    t = lane.t
    while lane.n_samples < samples.shape[0]:
        ts = lane.next_sample * sample_dt
        if ts > t + segment:
            break
        _request(lane, ts - t)
        _gather(lane, buffer, 0)
        _step(method, buffer, 1)
        sx = buffer[ROW_NEW_X * LANES]
        sy = buffer[ROW_NEW_Y * LANES]
        svx = buffer[ROW_NEW_XDOT * LANES]
        svy = buffer[ROW_NEW_YDOT * LANES]
        sl, sth, slr, sthd = polar_from_relative(sx, sy, svx, svy)
        write_sample(samples, lane.n_samples, ts, lane.foot_x + sx, sy, svx, svy, sl, sth, slr,
                     sthd, lane.foot_x, 1.0)
        lane.n_samples += 1
        lane.next_sample += 1


@njit(cache=True, inline="always")
def _commit(lane):
    """Move to the end of the accepted step, or to its first event."""
    if lane.event >= 0:
        lane.t = lane.t + lane.best
        lane.rel_x = lane.ex
        lane.rel_y = lane.ey
        lane.rel_xdot = lane.evx
        lane.rel_ydot = lane.evy
    else:
        lane.t = lane.t + lane.trial
        lane.rel_x = lane.nx
        lane.rel_y = lane.ny
        lane.rel_xdot = lane.nvx
        lane.rel_ydot = lane.nvy
        lane.accel_x = lane.naccel_x
        lane.accel_y = lane.naccel_y
        lane.momentum = lane.new_momentum
        lane.omega_now = lane.n_omega
        _note_energy(lane, lane.n_specific_energy)
    lane.at_contact = False
    rel_x = lane.rel_x
    rel_y = lane.rel_y
    if lane.event >= 0:
        length = math.sqrt(rel_x * rel_x + rel_y * rel_y)
        _track_energy(lane, rel_y, lane.rel_xdot, lane.rel_ydot, length)
    if not (math.isfinite(rel_x) and math.isfinite(rel_y)):
        lane.failure = codes.NON_FINITE_STATE
        lane.pc = _PC_END_STANCE
        return
    if lane.event >= 0:
        lane.pc = _PC_END_STANCE
        return
    lane.step = lane.trial * lane.factor
    if lane.clamped:
        lane.pc = _PC_END_STANCE
        return
    lane.failure = codes.TOO_MANY_STEPS
    lane.pc = _PC_TRIAL


@njit(cache=True)
def _end_stance(lane):
    """Leave stance: lift off into the next flight, or end the run."""
    rel_x = lane.rel_x
    rel_y = lane.rel_y
    rel_xdot = lane.rel_xdot
    rel_ydot = lane.rel_ydot
    lane.end_length, lane.end_theta, lane.end_length_rate, lane.end_thetadot = (
        polar_from_relative(rel_x, rel_y, rel_xdot, rel_ydot))
    lane.x = lane.foot_x + rel_x
    lane.y = rel_y
    lane.xdot = rel_xdot
    lane.ydot = rel_ydot
    lane.pc = _PC_FINISH
    if lane.failure != codes.NO_FAILURE:
        lane.outcome = codes.ERROR
        return
    if lane.event == _LIFTOFF_FOUND:
        lane.hops += 1
        lane.pending = _RECORD_LIFTOFF
        lane.lo_length = lane.end_length
        lane.lo_theta = lane.end_theta
        lane.lo_length_rate = lane.end_length_rate
        lane.lo_thetadot = lane.end_thetadot
        lane.end_length = lane.leg_length
        lane.end_theta = lane.theta_i
        lane.end_length_rate = 0.0
        lane.end_thetadot = 0.0
        lane.in_stance = False
        lane.phase_limit_hit = True
        lane.pc = _PC_FLIGHT
        return
    if lane.event >= 0:
        lane.outcome = lane.event
        return
    lane.outcome = codes.SURVIVED


@njit(cache=True)
def _finish(lane):
    if lane.phase_limit_hit:
        lane.outcome = codes.ERROR
        lane.failure = codes.TOO_MANY_EVENTS
    lane.pending = _RECORD_END
    lane.pc = _PC_DONE


@njit(cache=True)
def _record(lane, sample_dt, samples, events, record):
    """Write what the last phase left to record: its events and samples."""
    pending = lane.pending
    lane.pending = _RECORD_NONE
    if pending == _RECORD_FLIGHT:
        return _record_flight(lane, sample_dt, samples, events, record)
    if pending == _RECORD_LIFTOFF:
        events, lane.n_events = push_event(
            events, lane.n_events, record, codes.LIFTOFF, lane.t, lane.x, lane.y, lane.xdot,
            lane.ydot, lane.lo_length, lane.lo_theta, lane.lo_length_rate, lane.lo_thetadot)
        return events
    if pending == _RECORD_END:
        events, lane.n_events = push_event(
            events, lane.n_events, record, codes.TERMINAL + lane.outcome, lane.t, lane.x,
            lane.y, lane.xdot, lane.ydot, lane.end_length, lane.end_theta,
            lane.end_length_rate, lane.end_thetadot)
        if sample_dt > 0.0 and lane.n_samples < samples.shape[0]:
            if lane.n_samples == 0 or samples[lane.n_samples - 1, 0] < lane.t:
                foot = lane.x - lane.end_length * math.cos(lane.end_theta)
                write_sample(samples, lane.n_samples, lane.t, lane.x, lane.y, lane.xdot,
                             lane.ydot, lane.end_length, lane.end_theta,
                             lane.end_length_rate, lane.end_thetadot, foot,
                             1.0 if lane.in_stance else 0.0)
                lane.n_samples += 1
    return events


_WANTS_STEP = 0
_WANTS_IO = 1
_ENDED = 2


@njit(cache=True)
def _advance(lane, method, t_max, max_hops, rtol, recording, sampling):
    """Run a lane's logic until it wants an RKN step, has something to record, or ends.

    Touches no array: each array handed to a compiled call costs reference
    counting, which would dominate a step. With ``recording`` the lane stops
    after each phase that leaves events or samples to write (a few per hop),
    and with ``sampling`` also before committing each accepted step, for the
    caller to write them. Returns ``_WANTS_STEP`` (the ``rq_*`` fields say
    which), ``_WANTS_IO`` or ``_ENDED``.
    """
    while True:
        if recording and lane.pending != _RECORD_NONE:
            return _WANTS_IO
        pc = lane.pc
        if pc == _PC_TRIAL:
            if _trial(lane, t_max):
                return _WANTS_STEP
        elif pc == _PC_TRIAL_DONE:
            order = rkn_embedded_order(method)
            _trial_done(lane, rkn_is_fsal(method), -1.0 / (order + 1.0),
                        _FULL_GROWTH_86 if method == codes.METHOD_RKN86 else _FULL_GROWTH_1210)
            if lane.pc == _PC_LOCATE or _events(lane):
                return _WANTS_STEP
        elif pc == _PC_LOCATE:
            if _locate_step(lane) or _events(lane):
                return _WANTS_STEP
        elif pc == _PC_COMMIT:
            if sampling:
                return _WANTS_IO
            _commit(lane)
        elif pc == _PC_FLIGHT:
            _flight(lane, t_max, max_hops)
            if lane.pc == _PC_FLIGHT:
                _start_stance(lane, rtol)
        elif pc == _PC_END_STANCE:
            _end_stance(lane)
        elif pc == _PC_FINISH:
            _finish(lane)
        elif pc == _PC_DONE:
            return _ENDED
        elif _events(lane):
            # one of the event tests resumes here after a located root
            return _WANTS_STEP


@njit(cache=True, inline="always")
def _gather(lane, buffer, column):
    buffer[ROW_X * LANES + column] = lane.rq_x
    buffer[ROW_Y * LANES + column] = lane.rq_y
    buffer[ROW_XDOT * LANES + column] = lane.rq_xdot
    buffer[ROW_YDOT * LANES + column] = lane.rq_ydot
    buffer[ROW_ACCEL_X * LANES + column] = lane.rq_accel_x
    buffer[ROW_ACCEL_Y * LANES + column] = lane.rq_accel_y
    buffer[ROW_STEP * LANES + column] = lane.rq_step
    buffer[ROW_K_OVER_M * LANES + column] = lane.k_over_m
    buffer[ROW_LEG_LENGTH * LANES + column] = lane.leg_length
    buffer[ROW_GRAVITY * LANES + column] = lane.gravity
    buffer[ROW_INV_POS_SCALE * LANES + column] = lane.inv_pos_scale
    buffer[ROW_INV_VEL_SCALE * LANES + column] = lane.inv_vel_scale


@njit(cache=True, inline="always")
def _scatter(lane, buffer, column):
    lane.rs_x = buffer[ROW_NEW_X * LANES + column]
    lane.rs_y = buffer[ROW_NEW_Y * LANES + column]
    lane.rs_xdot = buffer[ROW_NEW_XDOT * LANES + column]
    lane.rs_ydot = buffer[ROW_NEW_YDOT * LANES + column]
    lane.rs_last_x = buffer[ROW_LAST_X * LANES + column]
    lane.rs_last_y = buffer[ROW_LAST_Y * LANES + column]
    lane.rs_error = buffer[ROW_ERROR * LANES + column]
    lane.rs_omega = buffer[ROW_OMEGA * LANES + column]
    lane.rs_specific_energy = buffer[ROW_SPECIFIC_ENERGY * LANES + column]


@njit(cache=True)
def _step(method, buffer, active):
    """Take the steps asked for in the first ``active`` columns of the lane buffer.

    The wide and narrow kernels share one body, so a lane's step does not
    depend on which of them takes it; idle columns of a wide call hold finite
    leftovers and are ignored.
    """
    if active > NARROW_LANES:
        if method == codes.METHOD_RKN86:
            step_all_86(buffer)
        else:
            step_all_1210(buffer)
        return
    for column in range(active):
        if method == codes.METHOD_RKN86:
            step_one_86(buffer, column)
        else:
            step_one_1210(buffer, column)


@njit(cache=True)
def _new_buffer():
    """A lane buffer whose columns all hold a harmless stance (unit leg, at rest)."""
    buffer = np.zeros(ROWS * LANES)
    for column in range(LANES):
        buffer[ROW_Y * LANES + column] = 1.0
        buffer[ROW_LEG_LENGTH * LANES + column] = 1.0
        buffer[ROW_K_OVER_M * LANES + column] = 1.0
        buffer[ROW_INV_POS_SCALE * LANES + column] = 1.0
        buffer[ROW_INV_VEL_SCALE * LANES + column] = 1.0
    return buffer


@njit(cache=True)
def _write_summary(lane, out):
    out[lane.point, :] = _summary_of(lane)


@njit(cache=True)
def _summary_of(lane):
    return summary_row(lane.outcome, lane.detail, lane.failure, lane.t, lane.hops,
                       lane.x - lane.x0, lane.max_energy_error, lane.accepted, lane.rejected,
                       lane.x, lane.y, lane.xdot, lane.ydot, lane.end_length, lane.end_theta,
                       lane.end_length_rate, lane.end_thetadot)


@njit(cache=True)
def run_adaptive(stiffness, leg_length, mass, gravity, x0, xdot0, y0, ydot0, theta_i,
                 t_max, max_hops, rtol, method, sample_dt, samples, record_events):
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
    lanes = np.zeros(1, LANE)
    lane = lanes[0]
    _load(lane, 0, stiffness, leg_length, mass, gravity, x0, xdot0, y0, ydot0, theta_i)
    events = np.empty((64 if record_events else 0, codes.N_EVENT_COLUMNS))
    buffer = _new_buffer()
    sampling = sample_dt > 0.0
    recording = sampling or record_events
    status = _advance(lane, method, t_max, max_hops, rtol, recording, sampling)
    while True:
        if status == _WANTS_STEP:
            _gather(lane, buffer, 0)
            _step(method, buffer, 1)
            _scatter(lane, buffer, 0)
        elif lane.pending != _RECORD_NONE:
            events = _record(lane, sample_dt, samples, events, record_events)
        elif status == _WANTS_IO:
            segment = lane.best if lane.event >= 0 else lane.trial
            _sample_stance(lane, method, segment, sample_dt, samples, buffer)
            _commit(lane)
        else:
            break
        status = _advance(lane, method, t_max, max_hops, rtol, recording, sampling)
    return _summary_of(lane), events[:lane.n_events].copy(), lane.n_samples


@njit(cache=True)
def _refill(lane, points, next_point, out):
    """Load the next valid point into ``lane``, recording invalid ones on the way."""
    n = points.shape[0]
    while next_point < n:
        p = points[next_point]
        if point_is_valid(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]):
            _load(lane, next_point, p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8])
            return True, next_point + 1
        out[next_point, :] = np.nan
        out[next_point, 0] = codes.INVALID
        next_point += 1
    return False, next_point


@njit(cache=True)
def run_adaptive_batch(points, t_max, max_hops, rtol, method, out):
    """Run every row of ``points`` as :func:`run_adaptive` would, ``LANES`` runs in lockstep.

    Each row equals the single run bit for bit.

    Parameters
    ----------
    points : ndarray, shape (n, 9)
        Rows of ``(k, l0, m, g, x, ẋ, y, ẏ, θ_I)`` in SI units (N/m, m, kg,
        m/s², m, m/s, m, m/s, rad).
    t_max : float
        Time limit of every run, s.
    max_hops : int
        Stop at the apex after this many liftoffs; negative for no limit.
    rtol : float
        Local error bound, as for :func:`run_adaptive`.
    method : int
        ``codes.METHOD_RKN86`` or ``codes.METHOD_RKN1210``.
    out : ndarray, shape (n, codes.N_SUMMARY)
        Summaries (see :func:`run_adaptive`); an invalid start gets outcome
        ``codes.INVALID`` and NaN elsewhere.
    """
    lanes = np.zeros(LANES, LANE)
    order = np.empty(LANES, np.int64)
    buffer = _new_buffer()
    for slot in range(LANES):
        order[slot] = slot
        lanes[slot].pc = _PC_DONE
        lanes[slot].point = -1
    next_point = 0
    active = LANES
    first = True
    # Each tick takes one RKN step for every lane in flight, then serves the
    # lanes from the last: a lane whose run ends takes the next point at once;
    # once the points run out, finished lanes leave and the last one takes the
    # freed column (it has been served this tick already).
    while active > 0:
        if not first:
            for k in range(active):
                _gather(lanes[order[k]], buffer, k)
            _step(method, buffer, active)
            for k in range(active):
                _scatter(lanes[order[k]], buffer, k)
        first = False
        for k in range(active - 1, -1, -1):
            lane = lanes[order[k]]
            status = _advance(lane, method, t_max, max_hops, rtol, False, False)
            while status != _WANTS_STEP:
                if lane.point >= 0:
                    _write_summary(lane, out)
                loaded, next_point = _refill(lane, points, next_point, out)
                if not loaded:
                    break
                status = _advance(lane, method, t_max, max_hops, rtol, False, False)
            if status != _WANTS_STEP:
                active -= 1
                order[k] = order[active]
    return out
