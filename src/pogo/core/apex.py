"""The apex-to-apex return map and its fixed points, compiled.

At fixed energy E the state at an apex (ẏ = 0) is fixed by its height y: the
forward speed is sqrt(2 (E − m g y)/m). The map P takes an apex height to the
height of the next apex, one stance later; periodic gaits are its fixed
points, and |dP/dy| < 1 makes one stable.

References
----------
.. [1] A. Seyfarth, H. Geyer, M. Günther, R. Blickhan, "A movement criterion for
   running", J. Biomech. 35 (2002) 649–655.
.. [2] H. Geyer, "Simple models of legged locomotion based on compliant limb
   behavior", PhD thesis, Jena (2005).
"""

import math

import numpy as np
from numba import njit

from pogo.core import codes
from pogo.core.adaptive import run_adaptive

NO_APEX = 6
"""Outcome code of a hop whose flight starts descending: its top is no apex."""
T_ONE_HOP = 1e6
MAX_FIXED_POINTS = 8
ROOT_ITERATIONS = 200
EDGE_BISECTIONS = 32


@njit(cache=True)
def apex_return(stiffness, leg_length, mass, gravity, theta, energy, height, rtol, method):
    """Next apex height (m) and outcome code from an apex at ``height`` with energy ``energy``.

    Returns ``(nan, code)`` for a start outside l0·sin θ ≤ y ≤ E/(m g) (code
    ``INVALID``), a hop that fails (its outcome) or one with no apex (``NO_APEX``).
    """
    kinetic = energy - mass * gravity * height
    if not (kinetic >= 0.0 and height >= leg_length * math.sin(theta)):
        return math.nan, codes.INVALID
    speed = math.sqrt(2.0 * kinetic / mass)
    no_samples = np.empty((0, codes.N_SAMPLE_COLUMNS))
    summary, _events, _n = run_adaptive(
        stiffness, leg_length, mass, gravity, 0.0, speed, height, 0.0, theta, T_ONE_HOP, 1,
        rtol, method, 0.0, no_samples, False)
    outcome = int(summary[codes.S_OUTCOME])
    if outcome != codes.SURVIVED:
        return math.nan, outcome
    # the run ends at the top of its second flight: an apex only if ẏ is zero there
    if summary[codes.S_HOPS] < 1 or summary[codes.S_FINAL + 3] != 0.0:
        return math.nan, NO_APEX
    return summary[codes.S_FINAL + 1], codes.SURVIVED


@njit(cache=True, nogil=True)
def apex_map_batch(params, heights, rtol, method, out_height, out_code):
    """Apply the map to every row: ``params[i] = (k, l0, m, g, θ, E)``, ``heights[i]``."""
    for i in range(heights.shape[0]):
        p = params[i]
        out_height[i], out_code[i] = apex_return(p[0], p[1], p[2], p[3], p[4], p[5],
                                                 heights[i], rtol, method)


@njit(cache=True)
def _gap(stiffness, leg_length, mass, gravity, theta, energy, height, rtol, method):
    nxt, _code = apex_return(stiffness, leg_length, mass, gravity, theta, energy, height, rtol,
                             method)
    return nxt - height


@njit(cache=True)
def _multiplier(stiffness, leg_length, mass, gravity, theta, energy, height, step, lo, hi,
                rtol, method):
    """dP/dy by central differences at two steps, Richardson-extrapolated, with its error."""
    if height - step <= lo or height + step >= hi:
        step = 0.5 * min(height - lo, hi - height)
    wide = (apex_return(stiffness, leg_length, mass, gravity, theta, energy, height + step,
                        rtol, method)[0]
            - apex_return(stiffness, leg_length, mass, gravity, theta, energy, height - step,
                          rtol, method)[0]) / (2.0 * step)
    half = 0.5 * step
    narrow = (apex_return(stiffness, leg_length, mass, gravity, theta, energy, height + half,
                          rtol, method)[0]
              - apex_return(stiffness, leg_length, mass, gravity, theta, energy, height - half,
                            rtol, method)[0]) / (2.0 * half)
    return (4.0 * narrow - wide) / 3.0, abs(narrow - wide)


@njit(cache=True)
def fixed_points(stiffness, leg_length, mass, gravity, theta, energy, n_scan, rtol, method,
                 out_heights, out_multipliers, out_errors):
    """Fixed points of the apex map in l0·sin θ < y < E/(m g); returns how many were found.

    The range is scanned at ``n_scan`` heights and just inside its ends; every
    sign change of P(y) − y is refined by the Illinois method to 1e-13 m. Where the hop fails on one
    side of a scan interval, the edge of the valid heights is found by
    bisection first, so a fixed point next to a failure boundary is still
    bracketed. Fixed points where P(y) − y touches zero without changing sign
    are not found. Writes heights (m), multipliers dP/dy and their error
    estimates into the output arrays (at most ``MAX_FIXED_POINTS``).
    Returns ``(count, evaluations)``.
    """
    lo = leg_length * math.sin(theta)
    hi = energy / (mass * gravity)
    if not hi > lo:
        return 0, 0
    count = 0
    evaluations = 0
    span = hi - lo
    prev_h = math.nan
    prev_g = math.nan
    for i in range(n_scan + 2):
        # the grid's midpoints, plus two points just inside the ends of the range
        if i == 0:
            h = lo + 1e-9 * span
        elif i == n_scan + 1:
            h = hi - 1e-9 * span
        else:
            h = lo + span * (i - 0.5) / n_scan
        g = _gap(stiffness, leg_length, mass, gravity, theta, energy, h, rtol, method)
        evaluations += 1
        a, fa, b, fb = prev_h, prev_g, h, g
        if i > 0 and math.isfinite(g) != math.isfinite(prev_g):
            # the hop fails on one side: find the edge of the valid heights, where a
            # fixed point squeezed against the failure boundary would change sign
            good, f_good, bad = (prev_h, prev_g, h) if math.isfinite(prev_g) else (h, g, prev_h)
            for _ in range(EDGE_BISECTIONS):
                middle = 0.5 * (good + bad)
                f_middle = _gap(stiffness, leg_length, mass, gravity, theta, energy, middle,
                                rtol, method)
                evaluations += 1
                if not math.isfinite(f_middle):
                    bad = middle
                elif (f_middle < 0.0) != (f_good < 0.0):
                    a, fa, b, fb = good, f_good, middle, f_middle
                    break
                else:
                    good, f_good = middle, f_middle
        if math.isfinite(fa) and math.isfinite(fb) and (fb == 0.0 or (fb < 0.0) != (fa < 0.0)):
            side = 0
            root = b
            for _ in range(ROOT_ITERATIONS):
                if fb == 0.0:
                    root = b
                    break
                c = b - fb * (b - a) / (fb - fa)
                if not (min(a, b) < c < max(a, b)):
                    c = 0.5 * (a + b)
                fc = _gap(stiffness, leg_length, mass, gravity, theta, energy, c, rtol, method)
                evaluations += 1
                if not math.isfinite(fc):
                    break
                if (fc < 0.0) == (fb < 0.0):
                    b, fb = c, fc
                    if side == -1:
                        fa *= 0.5
                    side = -1
                else:
                    a, fa = b, fb
                    b, fb = c, fc
                    if side == 1:
                        fa *= 0.5
                    side = 1
                root = b
                if abs(b - a) <= 1e-13 * max(1.0, abs(b)):
                    break
            if count < out_heights.shape[0]:
                mult, err = _multiplier(stiffness, leg_length, mass, gravity, theta, energy,
                                        root, 1e-5 * span, lo, hi, rtol, method)
                evaluations += 4
                out_heights[count] = root
                out_multipliers[count] = mult
                out_errors[count] = err
                count += 1
        prev_h = h
        prev_g = g
    return count, evaluations


@njit(cache=True, nogil=True)
def fixed_points_batch(params, n_scan, rtol, method, out_count, out_heights, out_multipliers,
                       out_errors, out_evaluations):
    """:func:`fixed_points` for every row ``(k, l0, m, g, θ, E)`` of ``params``."""
    for i in range(params.shape[0]):
        p = params[i]
        out_count[i], out_evaluations[i] = fixed_points(
            p[0], p[1], p[2], p[3], p[4], p[5], n_scan, rtol, method, out_heights[i],
            out_multipliers[i], out_errors[i])
