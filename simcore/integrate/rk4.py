"""Classical fixed-step Runge-Kutta 4 over the compiled model's first-order system.

Steps of size h from t0; a step that contains a breakpoint (a node of the system grid,
simcore/model/system.py, which includes the coefficient nodes; a wind kink or jump) is
split there, so the kinks of the interpolated system matrices and the steps in the wind
sit on step boundaries and the method keeps its fourth order. The smooth wind's samples
are not breakpoints: they lie on the step grid (compile.py samples it every whole number
of steps). Within a (sub)step every stage uses the grid piece of the step's midpoint and
the wind interval found from it (equations.py `wind_interval`), which makes a
discontinuous table (a square gust) exact: the sub-step that ends at the jump sees the
value before it, the next one the value after it. Outputs every `out_every` steps.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from simcore.integrate.common import NON_FINITE, OK, blown_up, stage, stage_winds, store_output, system_at
from simcore.model.equations import LEAF, find_interval, project_limits
from simcore.model.layout import A_SIZE, L_NX


RK4_A = np.array([0.0, 0.5, 0.5, 1.0])  # stage state = x + A[i] h k[i-1]
RK4_B = np.array([1.0, 2.0, 2.0, 1.0]) / 6.0


@njit(**LEAF, inline="always")
def _rk4_substep(ta, hh, ig, iw, x, k, tg, gq, eq, rows, wt, wv, layout, params, ga, ea, gb, eb, z, y):
    """One classical RK4 step of size hh from ta; k (4 x n) is scratch, z receives the stage
    states.

    ga, ea must hold the system at ta on entry (the previous stage or output was at ta);
    they hold ta + hh on return; gb, eb take ta + hh/2 (stages 2 and 3 share it). Each new
    time is interpolated one stage ahead of its use, so that the interpolation (which
    depends on the time only) overlaps the dependent arithmetic of the stage before. The
    stage and the interpolation are inlined here once each, in the loop over the stages."""
    n = x.shape[0]
    for st in range(4):
        if st == 0:
            # ga holds G at ta (continuous across grid nodes); its winds were looked up on the
            # previous step's wind interval: take them on this step's (its side of a jump)
            stage_winds(ta, iw, wt, wv, layout, ea, eq.shape[2])
        if st < 2:  # at stage 0, ta + hh/2 into gb (stages 1, 2); at stage 1, ta + hh into ga (stage 3)
            system_at(ta + (0.5 * (st + 1)) * hh, ig, iw, tg, gq, eq, wt, wv, layout, gb if st == 0 else ga,
                      eb if st == 0 else ea)
        for i in range(n):
            z[i] = x[i] if st == 0 else x[i] + RK4_A[st] * hh * k[st - 1, i]
        g = ga if st == 0 or st == 3 else gb
        e = ea if st == 0 or st == 3 else eb
        stage(z, k[st], rows, layout, params, g, e, y)
    for i in range(n):
        x[i] += hh * (RK4_B[0] * k[0, i] + RK4_B[1] * k[1, i] + RK4_B[2] * k[2, i] + RK4_B[3] * k[3, i])
    project_limits(x, layout, params)


@njit(**LEAF, inline="always")
def rk4_start(tg, wt, bps, t0, h):
    """(grid piece, wind interval, first breakpoint after t0, breakpoint tolerance s) to start
    stepping at t0 (s) with steps of h (s)."""
    ib = 0
    nbp = bps.shape[0]
    eps = 1e-9 * h
    while ib < nbp and bps[ib] <= t0 + eps:
        ib += 1
    i0 = np.int64(0)  # not the literal 0: a literal argument compiles a second version of the callee
    return find_interval(tg, t0, i0), find_interval(wt, t0, i0), ib, eps


@njit(**LEAF)
def rk4_step(k, t0, h, ib, ig, iw, eps, x, kst, tg, gq, eq, rows, wt, wv, bps, layout, params, g, e, gb, eb, z, y):
    """Step k of size h from t0 + k h to tb = t0 + (k + 1) h, split at the breakpoints
    bps[ib:] inside it; x is advanced in place. Returns (ib, ig, iw, tb) for the next step."""
    ta = t0 + k * h
    tb = t0 + (k + 1) * h
    while True:  # one sub-step per breakpoint inside the step, then the last: one call site
        te, ib, last = substep_end(ib, bps, tb, eps)
        tm = 0.5 * (ta + te)
        ig = find_interval(tg, tm, ig)
        iw = find_interval(wt, tm, iw)
        _rk4_substep(ta, te - ta, ig, iw, x, kst, tg, gq, eq, rows, wt, wv, layout, params, g, e, gb, eb, z, y)
        if last:
            break
        ta = te
    return ib, ig, iw, tb


@njit(**LEAF, inline="always")
def substep_end(ib, bps, tb, eps):
    """(end te of the next sub-step (s), next breakpoint index, whether it is the step's last)
    of a step ending at tb: the next breakpoint bps[ib] if it lies inside the step by more
    than eps, else tb (the breakpoints within eps of tb are passed)."""
    nbp = bps.shape[0]
    if ib < nbp and bps[ib] < tb - eps:
        return bps[ib], ib + 1, False
    while ib < nbp and bps[ib] <= tb + eps:
        ib += 1
    return tb, ib, True


@njit(**LEAF, inline="always")
def step_bounds(ib, ig, iw, bps, tg, wt, wv):
    """What decides a whole step without a search (`whole_step`): the next breakpoint bps[ib]
    (s; inf past the last), the ends of grid piece ig (s), the ends (s) and values (m/s) of
    wind interval iw."""
    nb = bps[ib] if ib < bps.shape[0] else np.inf
    return nb, tg[ig], tg[ig + 1], wt[iw], wt[iw + 1], wv[iw], wv[iw + 1]


@njit(**LEAF, inline="always")
def whole_step(ta, tb, eps, nb, glo, ghi, wlo, whi):
    """True if the step [ta, tb] (s) is taken whole on the grid piece [glo, ghi] and the wind
    interval [wlo, whi] it is on (`step_bounds`): no breakpoint before tb + eps (then
    `substep_end` returns tb and the same index), the midpoint inside a grid piece of nonzero
    length (then `find_interval` returns that piece), ta and the last stage time inside a
    wind interval of nonzero length (then `find_interval` and `wind_interval` return that
    interval for the midpoint and every stage time)."""
    tm = 0.5 * (ta + tb)
    te = ta + 1.0 * (tb - ta)
    return ((nb > tb + eps) & (glo <= tm) & (tm <= ghi) & (ghi > glo) & (wlo <= ta) & (tm <= whi)
            & (te <= whi) & (whi > wlo))


@njit(cache=True, nogil=True)
def rk4_integrate(tg, gq, hq, eq, rows, wt, wv, bps, layout, params, x0, t0, h, n_steps, out_every,
                  out_t, out_x, out_dx, out_aux, fail_x):
    """Integrate n_steps of size h (s) from t0 (s) and state x0 over the system tables
    tg, gq, hq, eq (simcore/model/system.py); bps: breakpoints (s), including the grid nodes.

    Writes output j (every out_every steps, j = 0 at t0) to out_t, out_x, out_dx, out_aux.
    Returns (status, step index, time s); on failure fail_x holds the last finite state.
    """
    n = layout[L_NX]
    x = x0.copy()
    kst, dx, g, e, gb, eb, z, y, aux = rk4_scratch(gq, hq, eq, layout)
    ig, iw, ib, eps = rk4_start(tg, wt, bps, t0, h)
    store_output(np.int64(0), t0, x, tg, gq, hq, eq, rows, wt, wv, layout, params, g, e, z, y, aux, dx, out_t, out_x, out_dx, out_aux,
                 ig, iw)
    for k in range(n_steps):
        for i in range(n):
            fail_x[i] = x[i]
        ib, ig, iw, tb = rk4_step(k, t0, h, ib, ig, iw, eps, x, kst, tg, gq, eq, rows, wt, wv, bps, layout, params,
                                  g, e, gb, eb, z, y)
        if blown_up(x):
            return NON_FINITE, k + 1, tb
        if (k + 1) % out_every == 0:
            store_output((k + 1) // out_every, tb, x, tg, gq, hq, eq, rows, wt, wv, layout, params, g, e, z, y, aux, dx,
                         out_t, out_x, out_dx, out_aux, ig, iw)
    return OK, n_steps, t0 + n_steps * h


@njit(cache=True, inline="always")
def rk4_scratch(gq, hq, eq, layout):
    """Scratch arrays of the RK4 kernels: (stage slopes 4 x nx, dx, G and extras at two stage
    times (`common.system_at`), z = [x, w_n], y = G z, aux)."""
    n = layout[L_NX]
    nz = hq.shape[2] // A_SIZE
    ne = eq.shape[2] + 1 + nz - n  # extras and winds (common.system_at)
    return (np.empty((4, n)), np.empty(n), np.empty(gq.shape[2]), np.empty(ne), np.empty(gq.shape[2]), np.empty(ne),
            np.empty(nz), np.empty(gq.shape[2] // nz), np.empty(A_SIZE))
