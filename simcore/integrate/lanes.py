"""Lockstep lanes: the peaks-only RK4 (`peaks.rk4_peaks`) for L dispersed runs of one case at once.

The dispersed runs of a Monte Carlo case share the system grid tg, the layout, the row map
`rows`, the parameters, t0, the step and the output grid (simcore/montecarlo/peaks.py
`lanes_peaks` groups the runs that do); each run (lane) has its own system tables (its
dispersed coefficient table, simcore/model/system.py), wind table, breakpoints and initial
state. The kernel works lanes-last: the states x (nx, L), the stage vectors z = [x, w_n] and
y = G z, and the grid piece being stepped, G's quadratic (3, nz * ng, L) and H's (3, nz *
A_SIZE, L), so that the interpolation of G and H on the piece (docs/implementation.md, the
first-order system) and the product y = G z are loops over the lanes in contiguous memory
(the single run's product has the 12 rows of G in its inner loop). Internally the lane
arrays are 2-D with the lane index last (a flat index i * L + l would carry Numba's
negative-index check into the loops and stop their vectorisation).

The tables come in per lane, stacked on a first axis: gq (L, n_nodes, 3, nz * ng), hq (L,
n_nodes, 3, nz * A_SIZE), eq (L, n_nodes, 2, ne), each lane's `SystemTables.kernel_arrays`
(np.stack on axis 0 is a plain copy); a piece is transposed lanes-last into scratch when the
step reaches it (`load_piece`), about 640 times a 20 s run, so the whole tables are never
rewritten lanes-last (that copy, with lanes-last strides, cost more than the kernel saves).

Every lane computes what its single run computes, in the same order, so the same bits: the
steps of `rk4.rk4_step`, split at the lane's own breakpoints (bps[l]: its grid nodes and
wind kinks), each sub-step on the grid piece and wind interval of its midpoint; the stages
of `rk4._rk4_substep` at ta, ta + hh/2, ta + hh (G at the two new times interpolated in one
pass), the winds per lane (`common.stage_winds`, gust penetration included), the actuator
law per lane (`equations.actuator`) and its stops after each (sub)step
(`equations.limit_actuator`), the outputs of `common.outputs` every out_every steps and the
running peaks of `peaks.observe`. A step that some lane splits is taken in rounds: each
round every lane takes its next sub-step, a lane whose step is complete idling (hh = 0,
x + 0 k = x); the lanes then differ in their stage times and grid pieces, and the
interpolation takes each lane's own s = t - t_node (the common case, every lane in step,
runs one loop over all entries). A single split at the union of the breakpoints instead
changed the engine rate near its rate limit (a kink) by up to 1e-10 relative, more than the
1e-12 the batch's peaks-only tests allow against the full path.

Per-lane status: a lane that blows up (the `common.blown_up` rule) or leaves a signal limit
(`peaks.EXCEEDED`) gets that status and is frozen (state zeroed, no longer observed) while
the others go on; its run is rerun on the single-run path, which words the failure.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from simcore.integrate.common import BLOWUP, NON_FINITE, OK, stage_winds, station_wind_rate
from simcore.integrate.peaks import EXCEEDED, observe
from simcore.integrate.rk4 import RK4_A, RK4_B, rk4_start, substep_end
from simcore.model.equations import LEAF, actuator, find_interval, limit_actuator
from simcore.model.layout import (
    A_ALPHA, A_BETA_DOT, A_COMMAND, A_COMMAND_RATE, A_SIZE, A_WIND, L_ACT, L_NX, L_OACT, P_BLIM, P_RLIM, P_TAU,
    P_WACT, P_ZACT,
)


@njit(**LEAF)
def load_piece(tabs, ig, loaded, out):
    """Grid piece ig[l] of each lane's quadratic table tabs (L, n_nodes, 3, m) into column l of
    out (3, m, L), for the lanes whose column does not hold it already (loaded[l], -1 none;
    updated)."""
    for l in range(tabs.shape[0]):
        if ig[l] == loaded[l]:
            continue
        loaded[l] = ig[l]
        for c in range(3):
            for k in range(tabs.shape[3]):
                out[c, k, l] = tabs[l, ig[l], c, k]


@njit(**LEAF)
def uniform(v):
    """True if every entry of v equals the first (the lanes are in step)."""
    for l in range(1, v.shape[0]):
        if v[l] != v[0]:
            return False
    return True


@njit(**LEAF)
def lanes_system_at(t, t2, ig, iw, tg, gp, gpf, eq, wt, wv, nw, layout, gv, gf, e, gv2, gf2, e2, s, s2):
    """`common.system_at` for every lane: lane l's G at its time t[l] (s) on its grid piece
    ig[l] (column l of gp (3, nz * ng, L), `load_piece`; gpf the same flat) into g (gv: (nz *
    ng, L), gf the same flat); e[l] = [V (m/s), station offsets (m), w_0, station winds (m/s)],
    its winds on its wind interval iw[l] of its table wt[l, :nw[l]], wv[l, :nw[l]]
    (`common.stage_winds`); and at t2[l] into gv2/gf2, e2, in the same pass over the piece (the
    interpolation is bound by reading the coefficients, not by arithmetic). s, s2
    receive t - t_node of each lane. When the lanes are in step (the same s) one loop runs over
    all entries and lanes; else each lane takes its own s."""
    nl = e.shape[0]
    for l in range(nl):
        s[l] = t[l] - tg[ig[l]]
        s2[l] = t2[l] - tg[ig[l]]
    if uniform(s) and uniform(s2):
        a, b = s[0], s2[0]
        for m in range(gf.shape[0]):
            c0, c1, c2 = gpf[0, m], gpf[1, m], gpf[2, m]
            gf[m] = c0 + a * (c1 + a * c2)
            gf2[m] = c0 + b * (c1 + b * c2)
    else:
        for k in range(gv.shape[0]):
            for l in range(nl):
                gv[k, l] = gp[0, k, l] + s[l] * (gp[1, k, l] + s[l] * gp[2, k, l])
                gv2[k, l] = gp[0, k, l] + s2[l] * (gp[1, k, l] + s2[l] * gp[2, k, l])
    ne = eq.shape[3]
    for l in range(nl):
        for k in range(ne):
            e[l, k] = eq[l, ig[l], 0, k] + s[l] * eq[l, ig[l], 1, k]
        stage_winds(t[l], iw[l], wt[l, :nw[l]], wv[l, :nw[l]], layout, e[l], ne)
        for k in range(ne):
            e2[l, k] = eq[l, ig[l], 0, k] + s2[l] * eq[l, ig[l], 1, k]
        stage_winds(t2[l], iw[l], wt[l, :nw[l]], wv[l, :nw[l]], layout, e2[l], ne)


@njit(**LEAF)
def lanes_stage(z, dx, rows, layout, params, g, e, y, w0, beta_c, bdot):
    """`common.stage` for every lane: dx = f(t, x) for the states in z[:nx] (flat, lanes
    last), the system at the stage time in g and e (`lanes_system_at`); the station winds go
    into z[nx:], and w0, beta_c, bdot (L) receive each lane's nose wind (m/s), command (rad)
    and deflection rate (rad/s). y = G z in the single run's order (two columns per pass)."""
    nl = e.shape[0]
    nx = layout[L_NX]
    oact = layout[L_OACT]
    nz = z.shape[0]
    nd = y.shape[0]
    nw0 = e.shape[1] - (nz - nx) - 1  # e[l, nw0] = w_0, then the station winds
    for l in range(nl):
        w0[l] = e[l, nw0]
        for i in range(nz - nx):
            z[nx + i, l] = e[l, nw0 + 1 + i]
    for r in range(nd):
        for l in range(nl):
            y[r, l] = g[r, l] * z[0, l] + g[nd + r, l] * z[1, l]
    j = 2
    while j + 2 <= nz:
        o = j * nd
        for r in range(nd):
            for l in range(nl):
                y[r, l] += g[o + r, l] * z[j, l] + g[o + nd + r, l] * z[j + 1, l]
        j += 2
    if j < nz:
        o = j * nd
        for r in range(nd):
            for l in range(nl):
                y[r, l] += g[o + r, l] * z[j, l]
    for r in range(oact):
        k = rows[r]
        if k >= 0:
            for l in range(nl):
                dx[r, l] = y[k, l]
        else:
            for l in range(nl):
                dx[r, l] = z[-1 - k, l]
    k = rows[oact]
    order = layout[L_ACT]
    for l in range(nl):
        bc = y[k, l] if k >= 0 else z[-1 - k, l]
        bd, bdd = actuator(order, z[oact, l], z[oact + 1, l] if order == 2 else 0.0, bc, params[P_TAU],
                           params[P_WACT], params[P_ZACT], params[P_BLIM], params[P_RLIM])
        dx[oact, l] = bd
        if order == 2:
            dx[oact + 1, l] = bdd
        beta_c[l] = bc
        bdot[l] = bd


@njit(**LEAF)
def lanes_substep(ta, hh, ig, iw, ia, x, xf, k, kf, tg, gp, gpf, eq, rows, wt, wv, nw, layout, params, gs, gv, es,
                  z, zf, y, w0, beta_c, bdot, tt):
    """`rk4._rk4_substep` for every lane: one RK4 step of size hh[l] (s) from ta[l] (s) on grid
    piece ig[l] (in gp), on wind interval iw[l]; hh[l] = 0 leaves lane l as it is (x + 0 k).
    x (nx, L) is advanced in place (xf, kf, zf: flat views of x, the stage slopes k, z's state
    rows). gs (3 buffers, flat; gv the same as (3, nz * ng, L)) and es hold the system: buffer
    ia at ta on entry; ta + hh/2 and ta + hh are interpolated together into the two others at
    the first stage (the values the single run interpolates one stage ahead); tt (4, L):
    scratch. Then each lane's actuator is held in its stops (`equations.limit_actuator`).
    Returns the buffer holding ta + hh."""
    nl = x.shape[1]
    m = xf.shape[0]
    ne = eq.shape[3]
    im = (ia + 1) % 3
    ie = (ia + 2) % 3
    for l in range(nl):  # G at ta is continuous across nodes; its winds on this step's interval
        stage_winds(ta[l], iw[l], wt[l, :nw[l]], wv[l, :nw[l]], layout, es[ia, l], ne)
        tt[0, l] = ta[l] + 0.5 * hh[l]
        tt[1, l] = ta[l] + hh[l]
    lanes_system_at(tt[0], tt[1], ig, iw, tg, gp, gpf, eq, wt, wv, nw, layout, gv[im], gs[im], es[im], gv[ie],
                    gs[ie], es[ie], tt[2], tt[3])
    same = uniform(hh)
    for st in range(4):
        if st == 0:
            for i in range(m):
                zf[i] = xf[i]
        elif same:
            a = RK4_A[st] * hh[0]
            for i in range(m):
                zf[i] = xf[i] + a * kf[st - 1, i]
        else:
            for l in range(nl):
                tt[2, l] = RK4_A[st] * hh[l]
            for i in range(x.shape[0]):
                for l in range(nl):
                    z[i, l] = x[i, l] + tt[2, l] * k[st - 1, i, l]
        b = ia if st == 0 else (im if st < 3 else ie)
        lanes_stage(z, k[st], rows, layout, params, gv[b], es[b], y, w0, beta_c, bdot)
    if same:
        a = hh[0]
        for i in range(m):
            xf[i] += a * (RK4_B[0] * kf[0, i] + RK4_B[1] * kf[1, i] + RK4_B[2] * kf[2, i] + RK4_B[3] * kf[3, i])
    else:
        for i in range(x.shape[0]):
            for l in range(nl):
                x[i, l] += hh[l] * (RK4_B[0] * k[0, i, l] + RK4_B[1] * k[1, i, l] + RK4_B[2] * k[2, i, l]
                                    + RK4_B[3] * k[3, i, l])
    o = layout[L_OACT]
    order = layout[L_ACT]
    for l in range(nl):
        beta, bd = limit_actuator(order, x[o, l], x[o + 1, l] if order == 2 else 0.0, params[P_BLIM], params[P_RLIM])
        x[o, l] = beta
        if order == 2:
            x[o + 1, l] = bd
    return ie


@njit(**LEAF)
def lanes_step(k, t0, h, ib, ig, pg, iw, ia, eps, x, xf, kst, kf, tg, gq, gp, gpf, eq, rows, wt, wv, nw, bps, layout,
               params, gs, gv, es, z, zf, y, w0, beta_c, bdot, ta, hh, te, last, tt):
    """`rk4.rk4_step` for every lane: step k from t0 + k h to tb = t0 + (k + 1) h (s), each lane
    split at its own breakpoints bps[l, ib[l]:] (padded with inf), each of its sub-steps on
    the grid piece ig[l] and wind interval iw[l] of the sub-step's midpoint, as its single run
    steps (so the same bits). The lanes take their sub-steps in rounds, a lane whose step is
    complete idling (hh = 0) until the others' are; pg: the pieces in gp (`load_piece`); ta,
    hh, te (L), last (L, bool), tt (4, L): scratch. Returns (ia, tb), ia the system buffer at tb
    (`lanes_substep`)."""
    nl = x.shape[1]
    tb = t0 + (k + 1) * h
    for l in range(nl):
        ta[l] = t0 + k * h
        last[l] = False
    while True:
        done = True
        for l in range(nl):
            if last[l]:
                hh[l] = 0.0
                continue
            te[l], ib[l], last[l] = substep_end(ib[l], bps[l], tb, eps)
            tm = 0.5 * (ta[l] + te[l])
            ig[l] = find_interval(tg, tm, ig[l])
            iw[l] = find_interval(wt[l, :nw[l]], tm, iw[l])
            hh[l] = te[l] - ta[l]
            done = done and last[l]
        load_piece(gq, ig, pg, gp)
        ia = lanes_substep(ta, hh, ig, iw, ia, x, xf, kst, kf, tg, gp, gpf, eq, rows, wt, wv, nw, layout, params, gs,
                           gv, es, z, zf, y, w0, beta_c, bdot, tt)
        for l in range(nl):
            ta[l] = te[l]
        if done:
            break
    return ia, tb


@njit(**LEAF)
def lanes_outputs(t, ig, iw, x, dx, tg, gp, gpf, hp, eq, rows, wt, wv, nw, layout, params, gv, gf, e, z, y, aux, w0,
                  beta_c, bdot, tt):
    """`common.outputs` for every lane: dx (nx, L) and aux (A_SIZE, L) at time t (s), lane l on
    grid piece ig[l] (in gp, gpf and hp) and wind interval iw[l]: aux = H z plus the special
    entries (A_COMMAND, A_COMMAND_RATE by `common.command_rate`'s formula, docs/model.md
    section 6, A_BETA_DOT, A_WIND, the w_0/V part of A_ALPHA). The system at t goes into gv
    (gf: the same flat) and e; tt (4, L): scratch."""
    nl = e.shape[0]
    for l in range(nl):
        tt[0, l] = t
    # one time: the same G twice into the same buffers (the outputs are every out_every steps)
    lanes_system_at(tt[0], tt[0], ig, iw, tg, gp, gpf, eq, wt, wv, nw, layout, gv, gf, e, gv, gf, e, tt[2], tt[3])
    g = gv
    sl = tt[2]
    nx = layout[L_NX]
    for i in range(nx):
        for l in range(nl):
            z[i, l] = x[i, l]
    lanes_stage(z, dx, rows, layout, params, g, e, y, w0, beta_c, bdot)
    nz = z.shape[0]
    for a in range(A_SIZE):
        for l in range(nl):
            aux[a, l] = 0.0
    for j in range(nz):
        for a in range(A_SIZE):
            m = j * A_SIZE + a
            for l in range(nl):
                aux[a, l] += (hp[0, m, l] + sl[l] * (hp[1, m, l] + sl[l] * hp[2, m, l])) * z[j, l]
    # d(beta_c)/dt = G_c z' + G_c' z (common.command_rate), G_c the command's row of G
    nd = y.shape[0]
    kc = rows[layout[L_OACT]]
    for l in range(nl):
        aux[A_COMMAND_RATE, l] = 0.0
    for j in range(nz):
        for l in range(nl):
            if kc >= 0:
                o = j * nd + kc
                gj = g[o, l]
                gdot = gp[1, o, l] + 2.0 * sl[l] * gp[2, o, l]
            else:  # the command is a copy of z_j
                gj = 1.0 if j == -1 - kc else 0.0
                gdot = 0.0
            if j < nx:
                aux[A_COMMAND_RATE, l] += gj * dx[j, l] + gdot * z[j, l]
                continue
            aux[A_COMMAND_RATE, l] += gdot * z[j, l]
            if gj == 0.0:
                continue
            i = j - nx
            aux[A_COMMAND_RATE, l] += gj * station_wind_rate(t, i, iw[l], wt[l, :nw[l]], wv[l, :nw[l]], layout,
                                                             e[l], eq[l, ig[l], 1, 0], eq[l, ig[l], 1, 1 + i])
    for l in range(nl):
        aux[A_COMMAND, l] = beta_c[l]
        aux[A_BETA_DOT, l] = bdot[l]
        aux[A_WIND, l] = w0[l]
        aux[A_ALPHA, l] += w0[l] / e[l, 0]


@njit(**LEAF)
def lanesobserve(t, x, dx, aux, ptr, index, coef, ref, lim, best, val, tim, status, xl, dxl, auxl, s, hit):
    """`peaks.observe` for every lane still OK (best, val, tim: (L, signals)); a lane whose
    bounded signal left its limit gets status EXCEEDED and is frozen. Returns the lanes still OK."""
    nl = status.shape[0]
    n_ok = 0
    for l in range(nl):
        if status[l] != OK:
            continue
        for i in range(xl.shape[0]):
            xl[i] = x[i, l]
            dxl[i] = dx[i, l]
        for a in range(auxl.shape[0]):
            auxl[a] = aux[a, l]
        if observe(t, xl, dxl, auxl, ptr, index, coef, ref, lim, best[l], val[l], tim[l], s, hit):
            status[l] = EXCEEDED
            freeze(l, x)
        else:
            n_ok += 1
    return n_ok


@njit(**LEAF)
def lanes_guard(x, status, bad):
    """The `common.blown_up` rule per lane (a state entry non-finite or not below 1e20 in
    magnitude), over all lanes at once: a lane still OK that breaks it gets status NON_FINITE;
    every stopped lane is frozen (state zeroed). Returns the lanes still OK."""
    nl = status.shape[0]
    for l in range(nl):
        bad[l] = False
    for i in range(x.shape[0]):
        for l in range(nl):
            bad[l] |= not (abs(x[i, l]) < BLOWUP)
    n_ok = 0
    for l in range(nl):
        if status[l] == OK and bad[l]:
            status[l] = NON_FINITE
        if status[l] != OK:
            freeze(l, x)
        else:
            n_ok += 1
    return n_ok


@njit(**LEAF)
def freeze(l, x):
    """Zero lane l of the states x (nx, L): a stopped lane stays finite and unobserved."""
    for i in range(x.shape[0]):
        x[i, l] = 0.0


@njit(cache=True, nogil=True)
def rk4_peaks_lanes(tg, gq, hq, eq, rows, wt, wv, nw, bps, layout, params, x0, t0, h, n_steps, out_every, first,
                    ptr, index, coef, ref, lim, best, val, tim, x_end, status):
    """`peaks.rk4_peaks` for L lanes: n_steps of size h (s) from t0 (s) and the states x0 (nx, L)
    over the lanes' tables gq, hq, eq (module docstring) on the shared grid tg (s); lane l's
    wind table wt[l, :nw[l]] (s), wv[l, :nw[l]] (m/s), its breakpoints bps[l] (s, grid nodes
    included, padded with inf). Updates best, val, tim (L, signals) at every output (t0 too
    when `first`) and x_end (nx, L), the final states. status (L): OK on entry for the lanes
    to run (the others stay frozen), NON_FINITE or EXCEEDED on return for the lanes that
    stopped. Returns the number of lanes still OK."""
    n, nl = x0.shape
    kg, kh = gq.shape[3], hq.shape[3]
    nz = kh // A_SIZE
    ne = eq.shape[3] + 1 + nz - n
    gp, hp = np.empty((3, kg, nl)), np.empty((3, kh, nl))
    gpf = gp.reshape(3, kg * nl)  # flat views of the lanes-last arrays for the loops over all entries
    kst = np.empty((4, n, nl))
    kf = kst.reshape(4, n * nl)
    dx = np.empty((n, nl))
    gs = np.empty((3, kg * nl))  # the system at three stage times (`lanes_substep`)
    gv = gs.reshape(3, kg, nl)
    es = np.empty((3, nl, ne))
    z, y, aux = np.empty((nz, nl)), np.empty((kg // nz, nl)), np.empty((A_SIZE, nl))
    zf = z[:n].reshape(n * nl)
    w0, beta_c, bdot = np.empty(nl), np.empty(nl), np.empty(nl)
    ta, hh, te, tt = np.empty(nl), np.empty(nl), np.empty(nl), np.empty((4, nl))
    last = np.zeros(nl, dtype=np.bool_)
    xl, dxl, auxl = np.empty(n), np.empty(n), np.empty(A_SIZE)
    s = np.empty(ref.shape[0])
    hit = np.zeros(ref.shape[0], dtype=np.bool_)
    bad = np.zeros(nl, dtype=np.bool_)
    ig, iw, ib = np.empty(nl, dtype=np.int64), np.empty(nl, dtype=np.int64), np.empty(nl, dtype=np.int64)
    jg, jw = np.empty(nl, dtype=np.int64), np.empty(nl, dtype=np.int64)
    pg, ph = np.full(nl, -1, dtype=np.int64), np.full(nl, -1, dtype=np.int64)
    eps = 0.0
    for l in range(nl):
        ig[l], iw[l], ib[l], eps = rk4_start(tg, wt[l, :nw[l]], bps[l], t0, h)
    x = x0.copy()
    xf = x.reshape(n * nl)
    load_piece(gq, ig, pg, gp)
    load_piece(hq, ig, ph, hp)
    n_ok = lanes_guard(x, status, bad)  # lanes stopped before start at zero
    ia = np.int64(0)  # not the literal 0 (a second compiled version of lanes_step)
    lanes_outputs(t0, ig, iw, x, dx, tg, gp, gpf, hp, eq, rows, wt, wv, nw, layout, params,
                  gv[ia], gs[ia], es[ia], z, y, aux, w0, beta_c, bdot, tt)
    if first:
        n_ok = lanesobserve(t0, x, dx, aux, ptr, index, coef, ref, lim, best, val, tim, status, xl, dxl, auxl, s, hit)
    for k in range(n_steps):
        if n_ok == 0:
            break
        ia, tb = lanes_step(k, t0, h, ib, ig, pg, iw, ia, eps, x, xf, kst, kf, tg, gq, gp, gpf, eq, rows, wt, wv, nw,
                            bps, layout, params, gs, gv, es, z, zf, y, w0, beta_c, bdot, ta, hh, te, last, tt)
        n_ok = lanes_guard(x, status, bad)
        if (k + 1) % out_every == 0 and n_ok > 0:
            for l in range(nl):
                jg[l] = find_interval(tg, tb, ig[l])
                jw[l] = find_interval(wt[l, :nw[l]], tb, iw[l])
            load_piece(gq, jg, pg, gp)
            load_piece(hq, jg, ph, hp)
            lanes_outputs(tb, jg, jw, x, dx, tg, gp, gpf, hp, eq, rows, wt, wv, nw, layout, params, gv[ia], gs[ia],
                          es[ia], z, y, aux, w0, beta_c, bdot, tt)
            n_ok = lanesobserve(tb, x, dx, aux, ptr, index, coef, ref, lim, best, val, tim, status, xl, dxl, auxl,
                                 s, hit)
    for i in range(n):
        for l in range(nl):
            x_end[i, l] = x[i, l]
    return n_ok


def lane_breakpoints(per_lane: list[np.ndarray]) -> np.ndarray:
    """The lanes' breakpoints (s) as `rk4_peaks_lanes` takes them: (L, longest), each row padded with inf."""
    out = np.full((len(per_lane), max(b.size for b in per_lane)), np.inf)
    for l, b in enumerate(per_lane):
        out[l, :b.size] = b
    return out
