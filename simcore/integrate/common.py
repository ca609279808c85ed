"""Pieces shared by the steppers: one stage evaluation, outputs, scratch space, the blow-up guard.

The stage steps the first-order system of simcore/model/system.py: at a new stage time it
interpolates G (quadratic in time on the grid piece) and the extras (V, station offsets),
forms the station winds and z = [x, w_n], then y = G z gives the accelerations, sensor and
control-law rows and the command beta_c; the actuator rows follow from beta_c with their
limits (`equations.actuator`). Outputs add aux = H z and the special entries (among them the command's exact rate,
`command_rate`).

Status codes returned by the steppers (see `STATUS_TEXT`).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from simcore.model.equations import LEAF, actuator, find_interval, wind_at, wind_interval
from simcore.model.layout import (
    A_ALPHA, A_BETA_DOT, A_COMMAND, A_COMMAND_RATE, A_SIZE, A_WIND, L_ACT, L_NX, L_OACT, L_PEN, P_BLIM, P_RLIM,
    P_TAU, P_WACT, P_ZACT,
)

OK = 0
NON_FINITE = 1
SINGULAR_MASS = 2
MAX_STEPS = 3
STEP_UNDERFLOW = 4
STATUS_TEXT = {
    OK: "ok",
    NON_FINITE: "the state became non-finite or exceeded 1e20 (numerical blow-up)",
    SINGULAR_MASS: "the reduced mass matrix is not positive definite (check masses, inertias, slosh masses)",
    MAX_STEPS: "the adaptive integrator exceeded its maximum number of steps",
    STEP_UNDERFLOW: "the adaptive step size fell below 1e-12 s",
}
BLOWUP = 1e20


@njit(**LEAF)
def stage_winds(t, iw, wt, wv, layout, e, ne):
    """The winds at time t into e[ne:]: the nose wind w_0 on the wind interval holding t
    (searched from iw, the interval of the step's midpoint, `equations.wind_interval`: at a
    jump the value on the step's side), then the winds the stations see: w_0 (one column
    without gust penetration) or the wind at t - (x_i - x_nose)/V, with V = e[0] and the
    station offsets e[1:] (`system_at`)."""
    w0 = wind_at(wt, wv, wind_interval(wt, t, iw), t)
    e[ne] = w0
    if layout[L_PEN] == 0:
        e[ne + 1] = w0
    else:
        for i in range(e.shape[0] - ne - 1):
            ti = t - e[1 + i] / e[0]
            e[ne + 1 + i] = wind_at(wt, wv, find_interval(wt, ti, iw), ti)


@njit(**LEAF)
def system_at(t, ig, iw, tg, gq, eq, wt, wv, layout, g, e):
    """The system at time t into the buffers g and e: G (flat, nz x nd) on grid piece ig (the
    piece's quadratic); e = [V, x_i - x_nose per station (the piece's line), w_0, station
    winds (`stage_winds`)].

    Depends on t only: the steppers call it one stage ahead of the stage that needs it, so
    that it overlaps the dependent arithmetic of the stage before."""
    s = t - tg[ig]
    for k in range(g.shape[0]):
        g[k] = gq[ig, 0, k] + s * (gq[ig, 1, k] + s * gq[ig, 2, k])
    ne = eq.shape[2]
    for k in range(ne):
        e[k] = eq[ig, 0, k] + s * eq[ig, 1, k]
    stage_winds(t, iw, wt, wv, layout, e, ne)


@njit(**LEAF, inline="always")
def stage(z, dx, rows, layout, params, g, e, y):
    """dx = f(t, x) for the state x in z[:nx], with the system at the stage time in g and e
    (`system_at`); returns (w_0, beta_c, beta_dot). Adds the station winds to z, so
    z = [x, w_n] afterwards (the outputs use it)."""
    nx = layout[L_NX]
    oact = layout[L_OACT]
    nz = z.shape[0]
    nd = y.shape[0]
    nw0 = e.shape[0] - (nz - nx) - 1  # e[nw0] = w_0, then the station winds
    w0 = e[nw0]
    for i in range(nz - nx):
        z[nx + i] = e[nw0 + 1 + i]
    # y = G z, two columns per pass over y (half the dependent additions); nz >= nx + 1 >= 2
    z0 = z[0]
    z1 = z[1]
    for r in range(nd):
        y[r] = g[r] * z0 + g[nd + r] * z1
    j = 2
    while j + 2 <= nz:
        z0 = z[j]
        z1 = z[j + 1]
        o = j * nd
        for r in range(nd):
            y[r] += g[o + r] * z0 + g[o + nd + r] * z1
        j += 2
    if j < nz:
        zj = z[j]
        o = j * nd
        for r in range(nd):
            y[r] += g[o + r] * zj
    # every row of dx but the actuator's: an entry of y, or a copy of z (positions, and rows
    # such as d(rate gyro)/dt = rate gyro rate); the last source is beta_c's
    for r in range(oact):
        k = rows[r]
        dx[r] = y[k] if k >= 0 else z[-1 - k]
    k = rows[oact]
    beta_c = y[k] if k >= 0 else z[-1 - k]
    order = layout[L_ACT]
    bdot, bdd = actuator(order, z[oact], z[oact + 1] if order == 2 else 0.0, beta_c, params[P_TAU], params[P_WACT],
                         params[P_ZACT], params[P_BLIM], params[P_RLIM])
    dx[oact] = bdot
    if order == 2:
        dx[oact + 1] = bdd
    return w0, beta_c, bdot


@njit(**LEAF, inline="always")
def wind_slope(wt, wv, i):
    """d(w_n)/dt (m/s^2) on interval i of the wind table (0 on a jump, a repeated time)."""
    d = wt[i + 1] - wt[i]
    return (wv[i + 1] - wv[i]) / d if d > 0.0 else 0.0


@njit(**LEAF, inline="always")
def command_rate(t, ig, iw, dx, z, rows, tg, gq, eq, wt, wv, layout, g, e):
    """d(beta_c)/dt (rad/s) of the actuator input beta_c = G_c(t) z, z = [x, w_n] (the last
    row of G, docs/model.md section 6), exactly: G_c z' + G_c' z, with z' = [dx, dw_n/dt]
    and G_c' the slope of G's quadratic on grid piece ig; g, e and z hold the stage at t
    (`stage`). The wind rates: the slope of the wind table's interval at t (at the stations'
    delayed times t - tau_i with gust penetration, times 1 - dtau_i/dt, tau_i = (x_i -
    x_nose)/V); a jump in the wind contributes nothing (its rate is a Dirac pulse). Linear in
    dx, x and the winds: the row of the command applied to the state derivative."""
    nx = layout[L_NX]
    nz = z.shape[0]
    nd = gq.shape[2] // nz
    k = rows[layout[L_OACT]]
    s = t - tg[ig]
    rate = 0.0
    for j in range(nz):
        if k >= 0:
            o = j * nd + k
            gj = g[o]
            gdot = gq[ig, 1, o] + 2.0 * s * gq[ig, 2, o]
        else:  # the command is a copy of z_j
            gj = 1.0 if j == -1 - k else 0.0
            gdot = 0.0
        if j < nx:
            rate += gj * dx[j] + gdot * z[j]
            continue
        rate += gdot * z[j]
        if gj == 0.0:
            continue
        i = j - nx
        rate += gj * station_wind_rate(t, i, iw, wt, wv, layout, e, eq[ig, 1, 0], eq[ig, 1, 1 + i])
    return rate


@njit(**LEAF, inline="always")
def station_wind_rate(t, i, iw, wt, wv, layout, e, v_dot, off_dot):
    """d(w_i)/dt (m/s^2) of the wind station i sees at time t (`command_rate`): the slope of the
    wind table's interval at t, or with gust penetration at t - tau_i, tau_i = (x_i - x_nose)/V,
    times 1 - dtau_i/dt; e holds V and the offsets at t (`system_at`), v_dot and off_dot their
    slopes on the grid piece (m/s^2, m/s)."""
    if layout[L_PEN] == 0:
        return wind_slope(wt, wv, wind_interval(wt, t, iw))
    v, off = e[0], e[1 + i]
    ti = t - off / v
    tau_dot = (off_dot * v - off * v_dot) / (v * v)
    return wind_slope(wt, wv, find_interval(wt, ti, iw)) * (1.0 - tau_dot)


@njit(**LEAF)
def outputs(t, ig, iw, x, dx, tg, gq, hq, eq, rows, wt, wv, layout, params, g, e, z, y, aux):
    """dx and the auxiliary outputs aux (layout.A_*) at time t (grid piece ig, wind interval
    iw); g and e hold the system at t afterwards."""
    system_at(t, ig, iw, tg, gq, eq, wt, wv, layout, g, e)
    for i in range(x.shape[0]):
        z[i] = x[i]
    w0, beta_c, bdot = stage(z, dx, rows, layout, params, g, e, y)
    s = t - tg[ig]
    for a in range(A_SIZE):
        aux[a] = 0.0
    for j in range(z.shape[0]):
        zj = z[j]
        for a in range(A_SIZE):
            k = j * A_SIZE + a
            aux[a] += (hq[ig, 0, k] + s * (hq[ig, 1, k] + s * hq[ig, 2, k])) * zj
    aux[A_COMMAND] = beta_c  # the actuator input; A_BETA_C (before any command delay) comes from H
    aux[A_COMMAND_RATE] = command_rate(t, ig, iw, dx, z, rows, tg, gq, eq, wt, wv, layout, g, e)
    aux[A_BETA_DOT] = bdot
    aux[A_WIND] = w0
    aux[A_ALPHA] += w0 / e[0]  # alpha = phi - (ydot - w_0)/V


@njit(**LEAF, inline="always")
def blown_up(x):
    for i in range(x.shape[0]):
        if not (abs(x[i]) < BLOWUP):
            return True
    return False


@njit(**LEAF, inline="always")
def store_output(j, t, x, tg, gq, hq, eq, rows, wt, wv, layout, params, g, e, z, y, aux, dx,
                 out_t, out_x, out_dx, out_aux, ig, iw):
    """Record state, derivative and auxiliary outputs at output index j (time t); g and e
    hold time t afterwards."""
    ig = find_interval(tg, t, ig)
    iw = find_interval(wt, t, iw)
    outputs(t, ig, iw, x, dx, tg, gq, hq, eq, rows, wt, wv, layout, params, g, e, z, y, aux)
    out_t[j] = t
    for i in range(layout[L_NX]):
        out_x[j, i] = x[i]
        out_dx[j, i] = dx[i]
    for i in range(aux.shape[0]):
        out_aux[j, i] = aux[i]


@njit(cache=True)
def evaluate_at(t, x, tg, gq, hq, eq, rows, wt, wv, layout, params):
    """(dx, aux) at time t and state x, the pieces looked up from t: for Python callers
    (analysis/linear.py, tests)."""
    nz = hq.shape[2] // A_SIZE
    g, z, y = np.empty(gq.shape[2]), np.empty(nz), np.empty(gq.shape[2] // nz)
    e = np.empty(eq.shape[2] + 1 + nz - layout[L_NX])
    dx = np.empty(x.shape[0])
    aux = np.empty(A_SIZE)
    i0 = np.int64(0)  # not the literal 0 (a second compiled version of find_interval)
    ig = find_interval(tg, t, i0)
    iw = find_interval(wt, t, i0)
    outputs(t, ig, iw, x, dx, tg, gq, hq, eq, rows, wt, wv, layout, params, g, e, z, y, aux)
    return dx, aux
