"""The equations of motion as Numba kernels on plain arrays (docs/model.md sections 2-4).

`interp_row` evaluates the coefficient table at a flight time (linear between nodes);
`wind_at` the normal wind; `derivatives` the state derivative, the single definition of the
equations: simcore/model/system.py evaluates it on a time grid to form the first-order
system the integrators step (`actuator`, the limited actuator, is shared with their stage). The mechanical part
eliminates the slosh accelerations analytically: the slosh equation gives
``yddot_s = -a_s . rddot + f_s`` with ``a_s = [1, -x_s, Y_v(x_s)]`` and
``f_s = -2 zeta_s w_s ydot_s - w_s^2 y_s + g theta(x_s)``, so the rigid + bending
accelerations solve the reduced symmetric positive-definite system
``(diag(m, I, M_v) - sum_s m_s a_s a_s^T) rddot = Q - sum_s m_s a_s f_s``
(the Schur complement of the full mass matrix M of docs/model.md section 2) by Cholesky.
Frozen slosh and bending off are selections made by the compiler (fewer active modes),
not branches here.

State vector: [y, phi, q_1..q_nb, y_1..y_ns, their rates, rate gyro (r, r'),
accelerometer (A, A'), control-law lag (beta_c[, beta_c']), actuator (beta[, beta'])].
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.core.options import DefaultOptions

LEAF = dict(cache=True, _nrt=False) if hasattr(DefaultOptions, "_nrt") else dict(cache=True)
"""Options of the kernels that allocate nothing (every function here, the stage and the
steps of the integrators): compiled without Numba's reference counting (its `_nrt` option,
used only where Numba has it). Every array a function receives costs two atomic
reference-count updates per call, which Numba's pruning does not remove across the branches
and loops of these functions: with them the RK4 step took about twice as long (measured
when the kernel was written; the kernel figures are in docs/performance.md)."""

from simcore.model.layout import (
    A_ACCEL, A_ACCEL_IN, A_ALPHA, A_BETA_C, A_BETA_DOT, A_COMMAND, A_PHI_I, A_RATE, A_WIND,
    AERO_COLS, BEND_HEAD, C_A0, C_A1, C_D, C_F, C_F2, C_G2, C_I, C_M, C_V, C_XA,
    C_XD, C_XE, C_XN, L_ACC, L_ACT, L_CF, L_GYRO, L_NA, L_NB, L_NS,
    L_DLY, L_OAC, L_OACT, L_OCF, L_ODL, L_OGY, L_PEN, N_FIXED_POINTS, N_SCALAR, P_A, P_BLIM, P_D,
    P_DLY_C, P_DLY_D, P_DLY_FEED, P_E,
    P_G, P_P1, P_P2, P_R, P_RLIM, P_TAU, P_WAC, P_WACT, P_WR, P_ZAC, P_ZACT, P_ZR,
    SLOSH_COLS,
)


@njit(**LEAF)
def find_interval(tn, t, hint):
    """Index i with tn[i] <= t <= tn[i+1] and tn[i] < tn[i+1], searching from `hint`.

    Duplicate nodes (a step in a table) are skipped; t outside the table clamps to the
    first/last interval (linear extrapolation, only at round-off distances in practice).
    """
    n = tn.shape[0]
    i = min(max(hint, 0), n - 2)
    while i < n - 2 and t > tn[i + 1]:
        i += 1
    while i > 0 and t < tn[i]:
        i -= 1
    while i < n - 2 and tn[i + 1] <= tn[i]:
        i += 1
    return i


@njit(**LEAF, inline="always")
def interp_row(tn, tab, slope, i, t, out):
    """Coefficients at time t on interval i: out = tab[i] + (t - tn[i]) slope[i]."""
    dt = t - tn[i]
    for j in range(out.shape[0]):
        out[j] = tab[i, j] + dt * slope[i, j]


@njit(**LEAF)
def wind_interval(wt, t, hint):
    """Index of the wind-table interval holding t, searched from `hint`, the interval of the
    step's midpoint. A t within round-off (1e-12 (1 + |t|) s) of the ends of the interval
    it reaches stays on it: a stage at a step end that is a wind jump (a breakpoint) takes
    the value on the step's side, as the midpoint does. A step spans any number of the
    smooth wind's samples (they are not breakpoints), the search crossing them.
    """
    n = wt.shape[0]
    i = min(max(hint, 0), n - 2)
    tol = 1e-12 * (1.0 + abs(t))
    while i < n - 2 and t > wt[i + 1] + tol:
        i += 1
    while i > 0 and t < wt[i] - tol:
        i -= 1
    return i


@njit(**LEAF)
def wind_at(wt, wv, i, t):
    """Normal wind w_n (m/s) at time t on interval i of the wind table (linear)."""
    return wind_on(t, wt[i], wt[i + 1], wv[i], wv[i + 1])


@njit(**LEAF, inline="always")
def wind_on(t, lo, hi, va, vb):
    """Normal wind w_n (m/s) at time t (s) on the wind-table interval [lo, hi] (s) whose ends
    hold va, vb (m/s): linear, vb on an interval of zero length (a jump)."""
    d = hi - lo
    if d <= 0.0:
        return vb
    return va + (t - lo) * (vb - va) / d


@njit(**LEAF, inline="always")
def cholesky_factor(a, n):
    """Lower Cholesky factor of the leading n x n block of SPD `a`, in place; the diagonal
    holds the reciprocal of the factor's diagonal. False if not positive definite."""
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= a[j, k] * a[j, k]
        if s <= 0.0:
            return False
        r = 1.0 / np.sqrt(s)
        a[j, j] = r
        for i in range(j + 1, n):
            s = a[i, j]
            for k in range(j):
                s -= a[i, k] * a[j, k]
            a[i, j] = s * r
    return True


@njit(**LEAF, inline="always")
def _solve_row(a, b, i, k0, k1):
    """Row i of a triangular solve over every column of b: b[i] -= f_k b[k] for k0 <= k < k1
    (f_k = a[i, k] below the diagonal, k1 <= i; a[k, i], the transpose, above it), then
    b[i] *= a[i, i] (the reciprocal diagonal)."""
    for k in range(k0, k1):
        f = a[k, i] if k > i else a[i, k]
        for j in range(b.shape[1]):
            b[i, j] -= f * b[k, j]
    aii = a[i, i]
    for j in range(b.shape[1]):
        b[i, j] = b[i, j] * aii


@njit(**LEAF, inline="always")
def cholesky_solve(a, b, n):
    """Solve with the factor of `cholesky_factor` in place for every column of b (n x m):
    b <- a^-1 b, each column's operations in the order of one right-hand side."""
    for i in range(n):
        _solve_row(a, b, i, np.int64(0), i)  # not the literal 0: one compiled helper
    for i in range(n - 1, -1, -1):
        _solve_row(a, b, i, i + 1, n)


@njit(**LEAF, inline="always")
def mass_factor(c, layout, mr):
    """Factor the reduced mass matrix diag(m, I, M_v) - sum_s m_s a_s a_s^T at coefficients c.

    Depends on time only, so the steppers refresh it once per distinct stage time.
    Returns False if it is not positive definite (bad data).
    """
    nb = layout[L_NB]
    ns = layout[L_NS]
    na = layout[L_NA]
    nr = 2 + nb
    npt = N_FIXED_POINTS + ns + na
    bcols = BEND_HEAD + 2 * npt
    b0 = N_SCALAR + SLOSH_COLS * ns + AERO_COLS * na
    for i in range(nr):
        for j in range(nr):
            mr[i, j] = 0.0
    mr[0, 0] = c[C_M]
    mr[1, 1] = c[C_I]
    for v in range(nb):
        mr[2 + v, 2 + v] = c[b0 + bcols * v + 2]
    for s in range(ns):
        ms = c[N_SCALAR + SLOSH_COLS * s]
        xs = c[N_SCALAR + SLOSH_COLS * s + 1]
        k = N_FIXED_POINTS + s
        for i in range(nr):
            ai = 1.0 if i == 0 else (-xs if i == 1 else c[b0 + bcols * (i - 2) + BEND_HEAD + k])
            for j in range(i + 1):
                aj = 1.0 if j == 0 else (-xs if j == 1 else c[b0 + bcols * (j - 2) + BEND_HEAD + k])
                mr[i, j] -= ms * ai * aj
    return cholesky_factor(mr, nr)


@njit(**LEAF)
def clamp(v, lim):
    if v > lim:
        return lim
    if v < -lim:
        return -lim
    return v


@njit(**LEAF)
def actuator(order, beta, beta_dot, beta_c, tau, wact, zact, blim, rlim):
    """The actuator with deflection and rate limits (docs/model.md section 4), on scalars:
    (d beta/dt, d beta_dot/dt) for order 1 (state beta; the second entry unused) or 2
    (states beta, beta_dot) from the command beta_c. The one definition of the actuator,
    used by `derivatives` and by the integrators' stage (integrate/common.py)."""
    target = clamp(beta_c, blim)
    if order == 1:
        return clamp((target - beta) / tau, rlim), 0.0
    bdd = wact * wact * (target - beta) - 2.0 * zact * wact * beta_dot
    if (beta_dot >= rlim and bdd > 0.0) or (beta_dot <= -rlim and bdd < 0.0):
        bdd = 0.0
    if (beta >= blim and beta_dot >= 0.0 and bdd > 0.0) or (beta <= -blim and beta_dot <= 0.0 and bdd < 0.0):
        bdd = 0.0
    return beta_dot, bdd


@njit(**LEAF, inline="always")
def actuator_rows(x, beta_c, layout, params, dx, j):
    """The actuator rows of column j of dx (`actuator` at column j of the states x and the
    command beta_c); returns the deflection rate."""
    oact = layout[L_OACT]
    order = layout[L_ACT]
    bdot, bdd = actuator(order, x[oact, j], x[oact + 1, j] if order == 2 else 0.0, beta_c, params[P_TAU],
                         params[P_WACT], params[P_ZACT], params[P_BLIM], params[P_RLIM])
    dx[oact, j] = bdot
    if order == 2:
        dx[oact + 1, j] = bdd
    return bdot


DERIVATIVES_EXTRA = 5
"""Rows of `derivatives`' scratch beyond 2 npt + na + ns (per-column sums and sensor inputs)."""


@njit(**LEAF, inline="always")
def sensor_rows(x, dx, o, j, w, zeta, u):
    """A second-order sensor s'' + 2 zeta w s' + w^2 s = w^2 u (w rad/s; states x[o], x[o+1] of
    column j): its rows of dx; returns its output s."""
    s = x[o, j]
    dx[o, j] = x[o + 1, j]
    dx[o + 1, j] = w * w * (u - s) - 2.0 * zeta * w * x[o + 1, j]
    return s


@njit(**LEAF)
def derivatives(x, c, wn, w0, layout, params, dx, aux, mr, br, work):
    """dx = f(x) at one instant with coefficients `c` and station winds `wn` (m/s), for every
    column of x (nx x m states), wn (na x m) and dx (nx x m) at once: each column's
    operations are those of one state in the same order (the same bits), the columns the
    innermost loops.

    mr holds the factored reduced mass matrix of `mass_factor` at the same coefficients;
    br (>= nr x m) and work (>= 2 npt + na + ns + DERIVATIVES_EXTRA x m) are scratch. aux
    (A_SIZE x m) receives the auxiliary outputs (layout.A_*); w0 (m/s) is the nose wind of
    every column.
    """
    nb = layout[L_NB]
    ns = layout[L_NS]
    na = layout[L_NA]
    nr = 2 + nb
    nq = nr + ns
    npt = N_FIXED_POINTS + ns + na
    bcols = BEND_HEAD + 2 * npt
    b0 = N_SCALAR + SLOSH_COLS * ns + AERO_COLS * na
    mc = x.shape[1]
    oact = layout[L_OACT]

    m = c[C_M]
    thrust = c[C_F]
    f2 = c[C_F2]
    drag = c[C_D]
    g = (thrust - drag) / m  # Bauer's g, consistent with F and D at every instant
    vel = c[C_V]
    xe = c[C_XE]
    xd = c[C_XD]
    # per-column scratch rows beyond the tabulated points
    fb = 2 * npt + na
    ex = fb + ns
    r_spe, r_spd, r_phi_i, r_rate_in, r_acc_in = ex, ex + 1, ex + 2, ex + 3, ex + 4

    # theta(x_k) at every tabulated point: work[0:npt]; bending part of udot at the aero
    # points: work[npt + k]
    for k in range(npt):
        for j in range(mc):
            work[k, j] = x[1, j]
            work[npt + k, j] = 0.0
    for v in range(nb):
        bb = b0 + bcols * v + BEND_HEAD
        for k in range(npt):
            ck = c[bb + npt + k]
            for j in range(mc):
                work[k, j] -= ck * x[2 + v, j]
        for k in range(N_FIXED_POINTS + ns, npt):
            ck = c[bb + k]
            for j in range(mc):
                work[npt + k, j] += ck * x[nq + 2 + v, j]
    # aero normal forces N_i (N) at each station: work[2npt + i]
    ab = N_SCALAR + SLOSH_COLS * ns
    for i in range(na):
        xi = c[ab + AERO_COLS * i]
        cn = c[ab + AERO_COLS * i + 1]
        k = N_FIXED_POINTS + ns + i
        for j in range(mc):
            udot = x[nq, j] - xi * x[nq + 1, j] + work[npt + k, j]
            alpha = work[k, j] - (udot - wn[i, j]) / vel
            work[2 * npt + i, j] = cn * alpha

    # generalised forces Q (the mass matrix is factored already: mass_factor)
    for i in range(nr):
        for j in range(mc):
            br[i, j] = 0.0
    for j in range(mc):
        beta = x[oact, j]
        br[0, j] = thrust * work[P_E, j] - drag * work[P_D, j] + f2 * beta
        br[1, j] = -xe * f2 * beta
    for i in range(na):
        xa = c[ab + AERO_COLS * i]
        for j in range(mc):
            n_i = work[2 * npt + i, j]
            br[0, j] += n_i
            br[1, j] -= xa * n_i
    # sums of Y'_mu at E and D over the modes (follower thrust and drag)
    for j in range(mc):
        work[r_spe, j] = 0.0
        work[r_spd, j] = 0.0
    for v in range(nb):
        bb = b0 + bcols * v + BEND_HEAD
        ce = c[bb + npt + P_E]
        cd = c[bb + npt + P_D]
        for j in range(mc):
            work[r_spe, j] += ce * x[2 + v, j]
            work[r_spd, j] += cd * x[2 + v, j]
    for v in range(nb):
        hb = b0 + bcols * v
        bb = hb + BEND_HEAD
        wv = c[hb]
        zv = c[hb + 1]
        mv = c[hb + 2]
        ye = c[bb + P_E]
        yde = c[bb + npt + P_E]
        ydr = c[bb + P_D]
        ydd = c[bb + npt + P_D]
        for j in range(mc):
            qv = x[2 + v, j]
            br[1, j] += thrust * (xe * yde - ye) * qv - drag * (xd * ydd - ydr) * qv
            f = -mv * (2.0 * zv * wv * x[nq + 2 + v, j] + wv * wv * qv)
            f += ye * f2 * x[oact, j] - thrust * ye * work[r_spe, j] + drag * ydr * work[r_spd, j]
            for i in range(na):
                f += c[bb + N_FIXED_POINTS + ns + i] * work[2 * npt + i, j]
            br[2 + v, j] = f
    # slosh: pitch term g m_s y_s, bending term -g m_s Y'_v(x_s) y_s; Q -= sum_s m_s a_s f_s;
    # the slosh forcing f_s is kept in work[2npt + na + s] for the slosh accelerations below
    for s in range(ns):
        sb = N_SCALAR + SLOSH_COLS * s
        ms = c[sb]
        xs = c[sb + 1]
        ws = c[sb + 2]
        zs = c[sb + 3]
        k = N_FIXED_POINTS + s
        for j in range(mc):
            ys = x[nr + s, j]
            ysd = x[nq + nr + s, j]
            fs = -2.0 * zs * ws * ysd - ws * ws * ys + g * work[k, j]
            work[fb + s, j] = fs
            br[1, j] += g * ms * ys
            # a_s = [1, -x_s, Y_v(x_s)]
            br[0, j] -= ms * fs
            br[1, j] += ms * xs * fs
            for v in range(nb):
                bb = b0 + bcols * v + BEND_HEAD
                br[2 + v, j] -= ms * (c[bb + k] * fs + g * c[bb + npt + k] * ys)
    cholesky_solve(mr, br, nr)
    # positions' derivatives and accelerations
    for i in range(nq):
        for j in range(mc):
            dx[i, j] = x[nq + i, j]
    for i in range(nr):
        for j in range(mc):
            dx[nq + i, j] = br[i, j]
    for s in range(ns):
        xs = c[N_SCALAR + SLOSH_COLS * s + 1]
        k = N_FIXED_POINTS + s
        for j in range(mc):
            ud2 = br[0, j] - xs * br[1, j]
            for v in range(nb):
                ud2 += c[b0 + bcols * v + BEND_HEAD + k] * br[2 + v, j]
            dx[nq + nr + s, j] = -ud2 + work[fb + s, j]  # yddot_s = -a_s . rddot + f_s

    # sensors: attitude gyro, rate gyro, accelerometer (docs/model.md section 4)
    for j in range(mc):
        work[r_phi_i, j] = work[P_G, j]
        work[r_rate_in, j] = x[nq + 1, j]
        work[r_acc_in, j] = br[0, j] - c[C_XA] * br[1, j] - g * work[P_A, j]
    for v in range(nb):
        bb = b0 + bcols * v + BEND_HEAD
        cr = c[bb + npt + P_R]
        ca = c[bb + P_A]
        for j in range(mc):
            work[r_rate_in, j] -= cr * x[nq + 2 + v, j]
            work[r_acc_in, j] += ca * br[2 + v, j]
    og = layout[L_OGY]
    oa = layout[L_OAC]
    oc = layout[L_OCF]
    nd = layout[L_DLY]
    od = layout[L_ODL]
    for j in range(mc):
        rate_in = work[r_rate_in, j]
        acc_in = work[r_acc_in, j]
        rate = sensor_rows(x, dx, og, j, params[P_WR], params[P_ZR], rate_in) if layout[L_GYRO] == 2 else rate_in
        acc = sensor_rows(x, dx, oa, j, params[P_WAC], params[P_ZAC], acc_in) if layout[L_ACC] == 2 else acc_in
        # control law with lags: p2 bc'' + p1 bc' + bc = a0 phi_i + a1 r + g2 A
        u = c[C_A0] * work[r_phi_i, j] + c[C_A1] * rate + c[C_G2] * acc
        if layout[L_CF] == 0:
            beta_c = u
        elif layout[L_CF] == 1:
            beta_c = x[oc, j]
            dx[oc, j] = (u - beta_c) / params[P_P1]
        else:
            beta_c = x[oc, j]
            dx[oc, j] = x[oc + 1, j]
            dx[oc + 1, j] = (u - beta_c - params[P_P1] * x[oc + 1, j]) / params[P_P2]
        # optional pure delay of the command (Pade form, simcore/model/delay.py): companion states z_k
        command = beta_c
        if nd > 0:
            last = beta_c
            command = params[P_DLY_FEED] * beta_c
            for k in range(nd):
                last -= params[P_DLY_D + k] * x[od + k, j]
                command += params[P_DLY_C + k] * x[od + k, j]
                if k < nd - 1:
                    dx[od + k, j] = x[od + k + 1, j]
            dx[od + nd - 1, j] = last
        # actuator with deflection and rate limits
        bdot = actuator_rows(x, command, layout, params, dx, j)

        aux[A_BETA_C, j] = beta_c
        aux[A_COMMAND, j] = command
        aux[A_BETA_DOT, j] = bdot
        aux[A_WIND, j] = w0
        aux[A_ALPHA, j] = x[1, j] - (x[nq, j] - w0) / vel
        aux[A_PHI_I, j] = work[r_phi_i, j]
        aux[A_RATE, j] = rate
        aux[A_ACCEL, j] = acc
        aux[A_ACCEL_IN, j] = acc_in


@njit(**LEAF)
def limit_actuator(order, beta, beta_dot, blim, rlim):
    """(beta, beta_dot) held inside the actuator's stops (rad, rad/s; docs/model.md section 4):
    the rate clamped to rlim and zeroed when it pushes into a deflection stop (order 2), the
    deflection clamped to blim. On scalars: `project_limits` applies it to a state vector,
    the lockstep kernel (integrate/lanes.py) to each lane's."""
    if order == 2:
        beta_dot = clamp(beta_dot, rlim)
        if (beta >= blim and beta_dot > 0.0) or (beta <= -blim and beta_dot < 0.0):
            beta_dot = 0.0
    return clamp(beta, blim), beta_dot


@njit(**LEAF)
def project_limits(x, layout, params):
    """Hold the actuator inside its stops after a step (removes round-off overshoot; `limit_actuator`)."""
    o = layout[L_OACT]
    order = layout[L_ACT]
    beta, bdot = limit_actuator(order, x[o], x[o + 1] if order == 2 else 0.0, params[P_BLIM], params[P_RLIM])
    x[o] = beta
    if order == 2:
        x[o + 1] = bdot
