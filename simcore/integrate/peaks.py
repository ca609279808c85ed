"""RK4 that keeps only the running peaks of linear output signals (Monte Carlo batches).

The same steps as `rk4.rk4_integrate` (`rk4_step`, the stage of common.py) and, at every
output instant (each out_every steps, and t0), the same `common.outputs`; instead of
storing the outputs it forms the signals s = P v, v = [x, dx, aux] (P sparse, by rows:
signal i is sum_k coef[k] v[index[k]] for k in ptr[i]..ptr[i+1]-1) and keeps, per signal,
the value of largest |s| and its time (the first such output, as numpy's argmax), or for a
signal summarised at another's peak (ref[i] != i) its value at the time that one peaks.
A signal with a finite limit lim[i] stops the run (status EXCEEDED) at the first output
where not |s| <= lim (NaN counts as over), as simcore/analysis/divergence.py does.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from simcore.integrate.common import NON_FINITE, OK, blown_up, outputs
from simcore.integrate.rk4 import rk4_scratch, rk4_start, rk4_step
from simcore.model.equations import find_interval
from simcore.model.layout import L_NX

EXCEEDED = 5
"""Status: a bounded signal left its limit (the run's [limits]); the batch reruns it on the full path."""


@njit(cache=True, nogil=True)
def observe(t, x, dx, aux, ptr, index, coef, ref, lim, best, val, tim, s, hit):
    """Update the running peaks with the output at time t; True if a bounded signal left its limit."""
    nx = x.shape[0]
    n = ref.shape[0]
    over = False
    for i in range(n):
        acc = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = index[k]
            v = x[j] if j < nx else (dx[j - nx] if j < 2 * nx else aux[j - 2 * nx])
            acc = coef[k] * v if k == ptr[i] else acc + coef[k] * v  # one term: the trace's own product, bit for bit
        s[i] = acc
        if lim[i] < np.inf and not (abs(acc) <= lim[i]):
            over = True
    for i in range(n):
        hit[i] = False
        if ref[i] == i:
            a = abs(s[i])
            if a > best[i] or (a != a and best[i] == best[i]):  # numpy argmax: first largest, first NaN
                best[i] = a
                hit[i] = True
    for i in range(n):
        if hit[ref[i]]:
            val[i] = s[i]
            tim[i] = t
    return over


@njit(cache=True, nogil=True)
def rk4_peaks(tg, gq, hq, eq, rows, wt, wv, bps, layout, params, x0, t0, h, n_steps, out_every, first,
              ptr, index, coef, ref, lim, best, val, tim, x_end, fail_x):
    """Integrate n_steps of size h (s) from t0 (s) and x0 as `rk4_integrate` does, updating
    the running peaks best (largest |s| so far, start at -1), val, tim (s) at every output
    (t0 too when `first`); x_end receives the final state (a long run continues from it).

    Returns (status, step index, time s): OK, NON_FINITE (fail_x: the last finite state) or
    EXCEEDED."""
    n = layout[L_NX]
    x = x0.copy()
    kst, dx, g, e, gb, eb, z, y, aux = rk4_scratch(gq, hq, eq, layout)
    s = np.empty(ref.shape[0])
    hit = np.zeros(ref.shape[0], dtype=np.bool_)
    ig, iw, ib, eps = rk4_start(tg, wt, bps, t0, h)
    # the output at t0 also leaves the system at t0 in g, e, as the first step needs it
    outputs(t0, ig, iw, x, dx, tg, gq, hq, eq, rows, wt, wv, layout, params, g, e, z, y, aux)
    if first and observe(t0, x, dx, aux, ptr, index, coef, ref, lim, best, val, tim, s, hit):
        return EXCEEDED, 0, t0
    for k in range(n_steps):
        for i in range(n):
            fail_x[i] = x[i]
        ib, ig, iw, tb = rk4_step(k, t0, h, ib, ig, iw, eps, x, kst, tg, gq, eq, rows, wt, wv, bps, layout, params,
                                  g, e, gb, eb, z, y)
        if blown_up(x):
            return NON_FINITE, k + 1, tb
        if (k + 1) % out_every == 0:
            jg = find_interval(tg, tb, ig)
            jw = find_interval(wt, tb, iw)
            outputs(tb, jg, jw, x, dx, tg, gq, hq, eq, rows, wt, wv, layout, params, g, e, z, y, aux)
            if observe(tb, x, dx, aux, ptr, index, coef, ref, lim, best, val, tim, s, hit):
                return EXCEEDED, k + 1, tb
    for i in range(n):
        x_end[i] = x[i]
    return OK, n_steps, t0 + n_steps * h
