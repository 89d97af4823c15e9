"""Many runs in one compiled call, for sweeps and batch entry points."""

import numpy as np
from numba import njit

from pogo.core import codes
from pogo.core.adaptive import run_adaptive_batch
from pogo.core.hybrid import point_is_valid, run_fixed_step


@njit(cache=True, nogil=True)
def run_batch(points, t_max, max_hops, method, rtol, dt, out):
    """Run every row of ``points`` and write its summary row into ``out``.

    Parameters
    ----------
    points : ndarray, shape (n, 9)
        Rows of ``(k, l0, m, g, x, ẋ, y, ẏ, θ_I)`` in SI units.
    t_max, max_hops, rtol, dt
        As for :func:`~pogo.core.adaptive.run_adaptive` and
        :func:`~pogo.core.hybrid.run_fixed_step`.
    method : int
        One of the ``codes.METHOD_*`` integrator codes.
    out : ndarray, shape (n, codes.N_SUMMARY)
        Summaries (see :func:`~pogo.core.adaptive.run_adaptive`); an invalid
        start gets outcome ``codes.INVALID`` and NaN elsewhere.

    Releases the GIL, so threads can run disjoint slices side by side; each row
    is computed exactly as a single run would compute it.
    """
    if method != codes.METHOD_EULER and method != codes.METHOD_RK4:
        run_adaptive_batch(points, t_max, max_hops, rtol, method, out)
        return
    no_samples = np.empty((0, codes.N_SAMPLE_COLUMNS))
    for i in range(points.shape[0]):
        p = points[i]
        if not point_is_valid(p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8]):
            out[i, :] = np.nan
            out[i, 0] = codes.INVALID
            continue
        summary, _ev, _ns = run_fixed_step(
            p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], t_max, max_hops, dt,
            method == codes.METHOD_RK4, 0.0, no_samples, False)
        out[i, :] = summary
