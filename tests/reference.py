"""An independent Pogo simulator built on ``scipy.integrate.solve_ivp``.

It shares no code with ``pogo``: flight is integrated numerically (not in
closed form), stance uses the seed's polar equations 7–8 (not the Cartesian
Nyström form), and events are found by solve_ivp's own root finding on its
dense output. The tests compare ``pogo.simulate`` with it; the benchmarks time
it as the reference.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

HALF_PI = 0.5 * math.pi


def _flight_rhs(_t, s, gravity):
    return (s[2], s[3], 0.0, -gravity)


def _stance_rhs(_t, s, k_over_m, leg_length, gravity):
    length, length_rate, theta, thetadot = s
    return (
        length_rate,
        -k_over_m * (length - leg_length) - gravity * math.sin(theta) + length * thetadot**2,
        thetadot,
        -2.0 * length_rate * thetadot / length - gravity / length * math.cos(theta),
    )


def _terminal(direction):
    def mark(function):
        function.terminal = True
        function.direction = direction
        return function
    return mark


def reference_run(stiffness, leg_length, mass, gravity, x, xdot, y, ydot, theta_i,
                  t_max, max_hops=None, rtol=1e-12, atol=1e-12, method="DOP853"):
    """Simulate one run; returns a dict with outcome, time, hops, distance, events, energy_error.

    Conventions are those of MODEL.md, as ``pogo.simulate`` follows them.
    """
    k_over_m = stiffness / mass
    td_height = leg_length * math.sin(theta_i)
    energy0 = 0.5 * mass * (xdot**2 + ydot**2) + mass * gravity * y
    t = 0.0
    x0 = x
    hops = 0
    events = []
    max_error = 0.0
    first = True
    calls = 0

    def energy(y_, xd, yd, length):
        return 0.5 * mass * (xd**2 + yd**2) + mass * gravity * y_ + 0.5 * stiffness * (
            length - leg_length) ** 2

    def finish(outcome, t_end, x_end):
        return {"outcome": outcome, "time": t_end, "hops": hops, "distance": x_end - x0,
                "events": events, "energy_error": max_error, "solver_calls": calls}

    while True:
        # ---- flight ----
        if not (first and y == td_height and ydot < 0):
            top = y + ydot**2 / (2 * gravity) if ydot > 0 else y
            if top <= td_height:
                t_top = t + (ydot / gravity if ydot > 0 else 0.0)
                if t_top > t_max:
                    return finish("survived", t_max, x + xdot * (t_max - t))
                events.append(("tripped", t_top))
                return finish("tripped", t_top, x + xdot * (t_top - t))
        first = False

        @_terminal(-1)
        def touchdown(_t, s, *_args):
            return s[1] - td_height

        @_terminal(-1)
        def apex(_t, s, *_args):
            return s[3]

        limit_reached = max_hops is not None and hops >= max_hops
        if ydot == 0:
            events.append(("apex", t))
        if limit_reached and ydot <= 0:
            return finish("survived", t, x)
        apex.terminal = limit_reached
        sol = solve_ivp(_flight_rhs, (t, t_max), np.array([x, y, xdot, ydot]), method=method,
                        rtol=rtol, atol=atol, events=(touchdown, apex), args=(gravity,))
        calls += 1
        if sol.t_events[1].size:
            events.append(("apex", float(sol.t_events[1][0])))
            if limit_reached:
                return finish("survived", float(sol.t_events[1][0]), sol.y_events[1][0][0])
        if sol.status != 1 or not sol.t_events[0].size:
            return finish("survived", t_max, sol.y[0, -1])
        t = float(sol.t_events[0][0])
        x, _y_td, xdot, ydot = sol.y_events[0][0]
        events.append(("touchdown", t))
        max_error = max(max_error, abs(energy(td_height, xdot, ydot, leg_length) - energy0)
                        / energy0)

        # ---- stance (polar, seed eqs. 7-8) ----
        foot_x = x - leg_length * math.cos(theta_i)
        rel_x, rel_y = x - foot_x, td_height
        length_rate = (rel_x * xdot + rel_y * ydot) / leg_length
        thetadot = (rel_x * ydot - rel_y * xdot) / leg_length**2
        if theta_i > HALF_PI and thetadot >= 0:
            events.append(("fell_back", t))
            return finish("fell_back", t, x)
        if length_rate >= 0:
            events.append(("tripped", t))
            return finish("tripped", t, x)

        @_terminal(1)
        def liftoff(_t, s, *_args):
            return s[0] - leg_length

        @_terminal(1)
        def stall(_t, s, *_args):
            return s[3] if s[2] > HALF_PI else -1.0

        @_terminal(1)
        def backward(_t, s, *_args):
            return s[2] - HALF_PI

        @_terminal(-1)
        def ground(_t, s, *_args):
            return s[0] * math.sin(s[2])

        sol = solve_ivp(_stance_rhs, (t, t_max),
                        np.array([leg_length, length_rate, theta_i, thetadot]),
                        method=method, rtol=rtol, atol=atol,
                        events=(liftoff, stall, backward, ground),
                        args=(k_over_m, leg_length, gravity), dense_output=False)
        calls += 1
        for s in sol.y.T:
            length, length_rate, theta, thetadot = s
            xd = length_rate * math.cos(theta) - length * thetadot * math.sin(theta)
            yd = length_rate * math.sin(theta) + length * thetadot * math.cos(theta)
            max_error = max(max_error, abs(energy(length * math.sin(theta), xd, yd, length)
                                           - energy0) / energy0)
        if sol.status != 1:
            s = sol.y[:, -1]
            return finish("survived", t_max, foot_x + s[0] * math.cos(s[2]))
        hit = min((float(te[0]), i) for i, te in enumerate(sol.t_events) if te.size)
        t, which = hit
        length, length_rate, theta, thetadot = sol.y_events[which][0]
        x = foot_x + length * math.cos(theta)
        if which == 0:
            hops += 1
            y = length * math.sin(theta)
            xdot = length_rate * math.cos(theta) - length * thetadot * math.sin(theta)
            ydot = length_rate * math.sin(theta) + length * thetadot * math.cos(theta)
            events.append(("liftoff", t))
            continue
        outcome = "collapsed" if which == 3 else "fell_back"
        events.append((outcome, t))
        return finish(outcome, t, x)
