"""The equations as a first-order system on a time grid: what the integrators evaluate.

Apart from the actuator (deflection and rate limits), the equations of
`equations.derivatives` are linear and homogeneous in the state x and the station winds
w_n. For the rows nq..oact-1 of dx (accelerations, sensor and control-law lag states;
nq = 2 + nb + ns; the positions have dx[i] = x[nq + i]) and one extra row for the
commanded deflection beta_c (the input of the actuator, `equations.actuator`),

    y = G(t) z,   z = [x, w_n]   (nz = nx + na columns, ng = oact - nq + 1 rows),

and the auxiliary outputs (layout.A_*) are ``aux = H(t) z`` plus the special entries the
stage sets (the nose wind w_0, the w_0/V part of the angle of attack, the actuator rate).
`system_nodes` evaluates G and H at given times exactly, by calling `derivatives` with unit
vectors (it is linear and homogeneous, so column j of G is the derivative at e_j): the
equations keep their single definition. The per-node extras are the speed V and the
station offsets x_i - x_nose of the gust-penetration delays tau_i = (x_i - x_nose)/V: both
are coefficient columns, linear between coefficient nodes, so their linear interpolation on
the grid is exact; the stage forms 1/V and tau_i from them.

The grid (`refine_grid`): the coefficient nodes, each coefficient interval cut uniformly
into 1, 2, 4, ... pieces until, at the quarter points of every piece, the exactly evaluated
G and H differ from their interpolation by at most `tol` relative, per row in the inf norm
over the row's entries (|dG_r| <= tol max_j |G_rj|). Between grid nodes G and H are
interpolated by the quadratic through the values at the piece's ends and midpoint (exact
there); linear interpolation would need about 30 times as many nodes for the same
tolerance (measured when the grid was designed). Interpolating the system matrices instead of the
coefficients (docs/model.md section 6) is the model difference, stated in
docs/implementation.md and bounded by tests/test_reference.py: zero at the grid nodes and
the piece midpoints, within the tolerance between them. The grid nodes are integrator
breakpoints, so the kinks of the piecewise quadratic sit on step boundaries (RK4 keeps
its order 4).

Tables (C order: the stage's interpolation and matrix-vector product run over contiguous
memory; the matrix-vector product's inner loop is over the rows of G, so it vectorises
without fastmath). On piece i, s = t - t[i]:
    gq[i, 0] + s (gq[i, 1] + s gq[i, 2])   G transposed (nz x ng): [j, r] = dy_r / dz_j
    hq[i, 0] + s (hq[i, 1] + s hq[i, 2])   H transposed (nz x A_SIZE)
    eq[i, 0] + s eq[i, 1]                   [V (m/s), x_i - x_nose (m) per station]
The last node's entries hold its values with zero slopes.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np
from numba import njit

from simcore.model.equations import DERIVATIVES_EXTRA, derivatives, find_interval, interp_row, mass_factor
from simcore.model.layout import (
    A_ACCEL, A_ACCEL_IN, A_ALPHA, A_BETA_C, A_COMMAND, A_PHI_I, A_RATE, A_SIZE, AERO_COLS, C_V, C_XN, L_NA, L_NB, L_NS,
    L_NX, L_OACT, L_PEN, N_FIXED_POINTS, N_SCALAR, SLOSH_COLS,
)

GRID_TOL = 1e-11
"""Relative difference allowed at the pieces' quarter points between the exact system
matrices and their interpolation (row-wise inf norm)."""
MAX_LEVEL = 8
"""At most 2**MAX_LEVEL pieces per coefficient interval."""
LANES = 4
"""The rows of G are padded with zero rows to a multiple of LANES (doubles per AVX2 vector)."""


@njit(cache=True, nogil=True)
def _system_kernel(times, tn, tab, slope, layout, params, g, h, e, c, mr, br, work, x, wn, dx, aux):
    """G^T into g[k] (nz x ng), H^T into h[k] (nz x A_SIZE) and the extras into e[k] (1 + na)
    exactly at every time times[k]: the coefficients interpolated there (`interp_row`), then
    `derivatives` at the unit vectors of z = [x, w_n], all columns in one call; c, mr, br,
    work, x, wn, dx, aux are scratch (x, wn, dx, aux, br, work: a column per entry of z).
    Returns the index of the earliest time whose reduced mass matrix is not positive
    definite, or -1."""
    ns = layout[L_NS]
    na = layout[L_NA]
    nx = layout[L_NX]
    nq = 2 + layout[L_NB] + ns
    ng = layout[L_OACT] - nq + 1
    nw = g.shape[1] - nx  # station-wind columns: na, or 1 (the nose wind) without gust penetration
    ab = N_SCALAR + SLOSH_COLS * ns
    ncol = nx + nw
    for i in range(x.shape[0]):
        for j in range(ncol):
            x[i, j] = 0.0
    for i in range(wn.shape[0]):
        for j in range(ncol):
            wn[i, j] = 0.0
    for j in range(nx):  # column j of z = [x, w_n]: the unit vector e_j
        x[j, j] = 1.0
    for j in range(nx, ncol):
        if nw == na:
            wn[j - nx, j] = 1.0
        else:
            for i in range(na):
                wn[i, j] = 1.0  # every station sees the nose wind
    bad = -1
    ic = np.int64(0)  # not the literal 0: typing the loop tries it and compiles a second find_interval
    for k in range(times.shape[0]):
        t = times[k]
        ic = find_interval(tn, t, ic)
        interp_row(tn, tab, slope, ic, t, c)
        e[k, 0] = c[C_V]
        for i in range(na):
            e[k, 1 + i] = c[ab + AERO_COLS * i] - c[C_XN]
        if not mass_factor(c, layout, mr):
            if bad < 0 or t < times[bad]:
                bad = k
            continue
        derivatives(x, c, wn, 0.0, layout, params, dx, aux, mr, br, work)  # every column at once
        for j in range(ncol):
            for r in range(ng - 1):
                g[k, j, r] = dx[nq + r, j]
            g[k, j, ng - 1] = aux[A_COMMAND, j]  # the actuator input (delayed with a command delay)
            # H: the linear outputs (A_BETA_DOT and A_WIND are set by the stage; w_0 = 0 here,
            # so A_ALPHA holds phi - ydot/V)
            for a in (A_BETA_C, A_ALPHA, A_PHI_I, A_RATE, A_ACCEL, A_ACCEL_IN):
                h[k, j, a] = aux[a, j]
    return bad


def system_nodes(times, tn, tab, slope, layout, params):
    """(g, h, e, bad) exactly at every time of `times` (`_system_kernel`): g (n, nz, ng),
    h (n, nz, A_SIZE), e (n, 1 + na); nz = nx + na, or nx + 1 without gust penetration (every
    station sees the nose wind: one column); bad: index of the earliest time whose reduced mass
    matrix is not positive definite, or -1."""
    nb, ns, na, nx = (int(layout[k]) for k in (L_NB, L_NS, L_NA, L_NX))
    nz = nx + (na if layout[L_PEN] else 1)
    ng, n = int(layout[L_OACT]) - (2 + nb + ns) + 1, len(times)
    g, h, e = np.zeros((n, nz, ng)), np.zeros((n, nz, A_SIZE)), np.zeros((n, 1 + na))
    nr, npt = 2 + nb, N_FIXED_POINTS + ns + na
    scratch = (np.empty(tab.shape[1]), np.empty((nr, nr)), np.empty((nr, nz)),
               np.empty((2 * npt + na + ns + DERIVATIVES_EXTRA, nz)), np.empty((nx, nz)), np.empty((max(na, 1), nz)),
               np.empty((nx, nz)), np.empty((A_SIZE, nz)))
    bad = _system_kernel(np.ascontiguousarray(times, dtype=float), tn, tab, slope, layout, params, g, h, e, *scratch)
    return g, h, e, int(bad)


def _fails(samples: np.ndarray, m: int, tol: float) -> np.ndarray:
    """For each interval (axis 0 of samples: intervals x (4m + 1) x nz x nrow, the values at
    fractions k/(4m) of the interval) whether any of its m pieces fails the test: at a quarter
    point, some row r of the exact values differs from the quadratic through the piece's
    ends and midpoint by more than tol max_j |exact_jr| (row-wise inf norm)."""
    v0, vm, v1 = samples[:, 0:-1:4], samples[:, 2::4], samples[:, 4::4]
    bad = np.zeros(samples.shape[0], dtype=bool)
    for q, s in ((1, 0.25), (3, 0.75)):
        exact = samples[:, q::4]
        approx = (2 * s - 1) * (s - 1) * v0 + 4 * s * (1 - s) * vm + s * (2 * s - 1) * v1
        err = np.abs(exact - approx).max(axis=-2)  # over the columns j: (intervals, m, nrow)
        scale = np.abs(exact).max(axis=-2)
        bad |= np.any(err > tol * scale, axis=(1, 2))
    return bad


def refine_grid(tn, tab, slope, layout, params, tol, max_level):
    """The refined grid: every coefficient node, each interval cut into 2**k equal pieces, k
    the smallest level (<= max_level) at which G and H at both quarter points of every piece
    pass the tolerance test against the piece's quadratic (`_fails`). All intervals are
    refined together, level by level: one `system_nodes` call per level, for the new samples.

    Returns (times, values, bad): values = (g, h, e at the grid nodes; g, h at the midpoints
    between them), the exact samples of the search, or None if a sample's reduced mass matrix
    is not positive definite: then bad is its time (s) and times the coefficient nodes and
    it; else bad is NaN."""
    a, b = tn[:-1], tn[1:]
    keep = b > a  # a repeated node: nothing between
    a, b = a[keep], b[keep]
    active = np.arange(a.size)
    final: dict[int, tuple] = {}
    prev = None
    m = 1
    while active.size:
        frac = np.arange(4 * m + 1) / (4.0 * m)
        times = (a[active, None] + (b - a)[active, None] * frac).ravel()
        if prev is None:
            new = times
        else:  # the previous samples are the even ones of this level: evaluate the odd ones only
            new = times.reshape(active.size, 4 * m + 1)[:, 1::2].ravel()
        g, h, e, bad = system_nodes(new, tn, tab, slope, layout, params)
        if bad >= 0:
            return np.unique(np.concatenate([tn, [new[bad]]])), None, float(new[bad])
        samples = []
        for v, old in zip((g, h, e), prev or (None, None, None)):
            v = v.reshape(active.size, -1, *v.shape[1:])
            if old is None:
                samples.append(v)
            else:
                both = np.empty((active.size, 4 * m + 1) + v.shape[2:])
                both[:, 0::2], both[:, 1::2] = old, v
                samples.append(both)
        fail = _fails(samples[0], m, tol) | _fails(samples[1], m, tol)
        if m == 1 << max_level:
            fail[:] = False  # the finest level allowed: accept
        for k in np.flatnonzero(~fail):
            final[int(active[k])] = (m,) + tuple(v[k] for v in samples)
        active, prev = active[fail], [v[fail] for v in samples]
        m *= 2
    times, parts = [], [[], [], [], [], []]
    for i in range(a.size):
        mi, sg, sh, se = final[i]
        times.append(a[i] + (b[i] - a[i]) * np.arange(mi) / mi)
        for dest, v in zip(parts, (sg[0:-1:4], sh[0:-1:4], se[0:-1:4], sg[2::4], sh[2::4])):
            dest.append(v)
    last = final[a.size - 1]
    times.append(tn[-1:])
    for dest, v in zip(parts[:3], last[1:]):
        dest.append(v[-1:])
    return np.concatenate(times), tuple(np.concatenate(p) for p in parts), np.nan


def quadratic_pieces(t: np.ndarray, nodes: np.ndarray, mids: np.ndarray) -> np.ndarray:
    """(n, 3, ...) coefficients [v, v', v''/2] per piece of the quadratic through the node
    values (n, ...) and the midpoint values (n - 1, ...); the last entry: the end value, zero
    slopes."""
    n = t.size
    q = np.empty((n, 3) + nodes.shape[1:])
    flat = lambda a, rows: np.ascontiguousarray(a, dtype=float).reshape(rows, 1, -1)  # noqa: E731  (one compiled layout)
    nodes = flat(nodes, n)
    _quadratic_fill(np.asarray(t, dtype=float), nodes, flat(mids, max(n - 1, 0)), np.arange(nodes.shape[2]),
                    q.reshape(n, 3, 1, -1))
    return q


@njit(cache=True, nogil=True, inline="always")
def quadratic_terms(v0, vm, v1, d, d2):
    """(v', v''/2) of the quadratic through v0, vm, v1 at the start, midpoint and end of a
    piece of length d (s; d2 = d ** 2)."""
    return (4.0 * vm - 3.0 * v0 - v1) / d, 2.0 * (v0 - 2.0 * vm + v1) / d2


@njit(cache=True, nogil=True)
def _quadratic_fill(t, nodes, mids, cols, q):
    """q[i, :, j, c] = [v0, v', v''/2] (`quadratic_terms`) of entry (j, cols[c]) on piece i
    (d = t[i+1] - t[i]; v0, vm, v1 its values at the piece's start, midpoint and end in nodes
    (n, a, b) and mids (n - 1, a, b)); the last piece [v, 0, 0]; q (n, 3, a, >= cols.size),
    its entries c >= cols.size zero (the padding). The columns are gathered first, so that
    the loops over c are contiguous and free of indirection: the divisions, most of the
    time, then run as vector instructions."""
    n, na = nodes.shape[0], nodes.shape[1]
    nb = cols.shape[0]
    v = np.empty((n, na, nb))
    vm = np.empty((max(n - 1, 0), na, nb))
    for i in range(n):
        for j in range(na):
            for c in range(nb):
                v[i, j, c] = nodes[i, j, cols[c]]
                if i < n - 1:
                    vm[i, j, c] = mids[i, j, cols[c]]
    for i in range(n):
        d = t[i + 1] - t[i] if i < n - 1 else 1.0
        d2 = d ** 2
        for j in range(na):
            for c in range(nb):
                q[i, 0, j, c] = v[i, j, c]
            if i < n - 1:
                for c in range(nb):
                    q[i, 1, j, c], q[i, 2, j, c] = quadratic_terms(v[i, j, c], vm[i, j, c], v[i + 1, j, c], d, d2)
            else:
                for c in range(nb):
                    q[i, 1, j, c] = 0.0
                    q[i, 2, j, c] = 0.0
            for k in range(3):
                for c in range(nb, q.shape[3]):
                    q[i, k, j, c] = 0.0


@njit(cache=True, nogil=True)
def quadratic_entries(t, nodes, mids, js, cols, l, out):
    """out[l, i, :, k] = [v0, v', v''/2] of entry (js[k], cols[k]) of nodes (n, a, b) and
    mids (n - 1, a, b) on piece i, as `_quadratic_fill` forms it (the same bits): a compact
    table (lanes, pieces, 3, entries) filled from the samples, without the full one."""
    n = nodes.shape[0]
    for i in range(n):
        if i < n - 1:
            d = t[i + 1] - t[i]
            d2 = d ** 2
            for k in range(js.shape[0]):
                j, c = js[k], cols[k]
                out[l, i, 0, k] = nodes[i, j, c]
                out[l, i, 1, k], out[l, i, 2, k] = quadratic_terms(nodes[i, j, c], mids[i, j, c], nodes[i + 1, j, c],
                                                                    d, d2)
        else:
            for k in range(js.shape[0]):
                out[l, i, 0, k] = nodes[i, js[k], cols[k]]
                out[l, i, 1, k] = 0.0
                out[l, i, 2, k] = 0.0


def linear_pieces(t: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """(n, 2, ...) coefficients [v, v'] per interval of the linear interpolation of node values."""
    q = np.zeros((t.size, 2) + nodes.shape[1:])
    q[:, 0] = nodes
    if t.size > 1:
        q[:-1, 1] = np.diff(nodes, axis=0) / np.diff(t).reshape((-1,) + (1,) * (nodes.ndim - 1))
    return np.ascontiguousarray(q)


def row_sources(*values: np.ndarray) -> np.ndarray:
    """For each row r of G (values: arrays of samples x nz x ng) the source of y_r in the
    stage: k >= 0, entry k of the dense product; -1 - j, a copy of z_j (a row that is the
    unit vector e_j at every sample, such as d(rate gyro)/dt = rate gyro rate), which the
    product skips."""
    src = np.empty(values[0].shape[-1], dtype=np.int64)
    seen = np.zeros((2,) + values[0].shape[1:], dtype=np.bool_)
    _row_sources(tuple(np.ascontiguousarray(v, dtype=float) for v in values), seen, src)  # one compiled layout
    return src


@njit(cache=True, nogil=True)
def _row_sources(values, seen, src):
    """`row_sources` into src; seen (2 x nz x ng, False on entry) is scratch: entry (j, r)
    nonzero at some sample, and not 1 at some sample (one pass over the samples, the rows
    innermost: contiguous)."""
    for v in values:
        for i in range(v.shape[0]):
            for j in range(v.shape[1]):
                for r in range(v.shape[2]):
                    x = v[i, j, r]
                    seen[0, j, r] |= x != 0.0
                    seen[1, j, r] |= x != 1.0
    k = 0
    for r in range(src.shape[0]):
        nonzero = 0
        only = -1
        for j in range(seen.shape[1]):
            if seen[0, j, r]:
                nonzero += 1
                only = j
        if nonzero == 1 and not seen[1, only, r]:
            src[r] = -1 - only
        else:
            src[r] = k
            k += 1


@dataclass(frozen=True, eq=False)
class SystemTables:
    """The first-order system on its grid (module docstring): t (s), gq (the rows of G that
    are not copies, `row_sources`), hq, eq, rows (`row_sources`); singular_at: a grid time
    (s) whose reduced mass matrix is not positive definite (NaN if none). Without gust
    penetration the station winds are one column, the nose wind (`system_nodes`)."""

    t: np.ndarray
    gq: np.ndarray
    hq: np.ndarray
    eq: np.ndarray
    rows: np.ndarray
    singular_at: float = np.nan

    @property
    def n_nodes(self) -> int:
        return int(self.t.size)

    def kernel_arrays(self) -> tuple[np.ndarray, ...]:
        """(t, gq, hq, eq, rows) as the kernels take them: gq and hq with each node's matrix
        flattened ((n, 3, nz * rows)), so the interpolation is one contiguous loop."""
        n = self.t.size
        return (self.t, self.gq.reshape(n, 3, -1), self.hq.reshape(n, 3, -1), self.eq, self.rows)


@dataclass(frozen=True, eq=False)
class SystemSamples:
    """The exact system at the nodes of a grid and at the midpoints between them, what its
    tables are formed from (`system_tables`): t (s, n nodes); g_nodes (n, nz, ng) and g_mids
    (n - 1, nz, ng), G transposed; h_nodes, h_mids (nz x A_SIZE), H transposed; e_nodes
    (n, 1 + na), the extras; rows (`SystemTables.rows`); singular_at (s, `SystemTables`)."""

    t: np.ndarray
    g_nodes: np.ndarray
    g_mids: np.ndarray
    h_nodes: np.ndarray
    h_mids: np.ndarray
    e_nodes: np.ndarray
    rows: np.ndarray
    singular_at: float = np.nan

    @cached_property
    def dense(self) -> np.ndarray:
        """The rows of G formed by the product (entry k of the dense product: row dense[k])."""
        return np.flatnonzero(self.rows[self.rows.size - self.g_nodes.shape[2]:] >= 0)


def _samples(t, g_nodes, g_mids, h_nodes, h_mids, e_nodes, layout, singular_at) -> SystemSamples:
    # contiguous: a strided view would compile the Numba helpers a second time, for that layout
    g_nodes, g_mids = np.ascontiguousarray(g_nodes), np.ascontiguousarray(g_mids)
    h_nodes, h_mids = np.ascontiguousarray(h_nodes), np.ascontiguousarray(h_mids)
    nq = 2 + int(layout[L_NB]) + int(layout[L_NS])
    rows = np.concatenate([-1 - np.arange(nq, 2 * nq), row_sources(g_nodes, g_mids)])  # the positions: dx[i] = x[nq + i]
    return SystemSamples(t, g_nodes, g_mids, h_nodes, h_mids, np.ascontiguousarray(e_nodes), rows, float(singular_at))


def system_tables(s: SystemSamples) -> SystemTables:
    """The tables of the module docstring from the exact samples: G's dense rows and H as
    quadratic pieces, the extras as linear ones."""
    dense = s.dense
    n, nz = s.t.size, s.g_nodes.shape[1]
    pad = -dense.size % LANES  # zero rows: the product's inner loop is whole vectors
    gq = np.empty((n, 3, nz, dense.size + pad))
    _quadratic_fill(s.t, s.g_nodes, s.g_mids, dense, gq)
    return SystemTables(s.t, gq, quadratic_pieces(s.t, s.h_nodes, s.h_mids), linear_pieces(s.t, s.e_nodes), s.rows,
                        s.singular_at)


def _tables(t, g_nodes, g_mids, h_nodes, h_mids, e_nodes, layout, singular_at) -> SystemTables:
    return system_tables(_samples(t, g_nodes, g_mids, h_nodes, h_mids, e_nodes, layout, singular_at))


def _kernel_inputs(t_nodes, table, slope, layout, params):
    from simcore import jit_cache

    jit_cache.ensure_consistent_once()  # before the first kernel call loads Numba's cache
    return (np.ascontiguousarray(t_nodes, dtype=float), np.ascontiguousarray(table, dtype=float),
            np.ascontiguousarray(slope, dtype=float), np.ascontiguousarray(layout, dtype=np.int64),
            np.ascontiguousarray(params, dtype=float))


def refined_system(t_nodes, table, slope, layout, params, tol: float = GRID_TOL,
                   max_level: int = MAX_LEVEL) -> SystemTables:
    """The system tables of a coefficient table on its refined grid (`refine_grid`), from the
    search's own samples. If the reduced mass matrix is not positive definite somewhere, the
    tables on the coefficient nodes and that time, with singular_at set."""
    args = _kernel_inputs(t_nodes, table, slope, layout, params)
    times, values, bad = refine_grid(*args, float(tol), int(max_level))
    if values is None:
        return replace(build_system(t_nodes, table, slope, layout, params, times), singular_at=bad)
    gn, hn, en, gm, hm = values
    return _tables(times, gn, gm, hn, hm, en, args[3], np.nan)


def build_system(t_nodes, table, slope, layout, params, grid: np.ndarray) -> SystemTables:
    """The system tables of a coefficient table on the grid `grid` (s, increasing, inside the
    table's nodes): exact at the grid nodes and the midpoints between them."""
    return system_tables(system_samples(t_nodes, table, slope, layout, params, grid))


def system_samples(t_nodes, table, slope, layout, params, grid: np.ndarray) -> SystemSamples:
    """The exact system of a coefficient table at the nodes of `grid` (s, increasing, inside
    the table's nodes) and the midpoints between them (`build_system`'s samples)."""
    tn, tab, sl, lay, par = _kernel_inputs(t_nodes, table, slope, layout, params)
    t = np.ascontiguousarray(grid, dtype=float)
    n = t.size
    both = np.concatenate([t, 0.5 * (t[:-1] + t[1:])])  # the nodes, then the midpoints: contiguous halves
    g, h, e, bad = system_nodes(both, tn, tab, sl, lay, par)
    return _samples(t, g[:n], g[n:], h[:n], h[n:], e[:n], lay, both[bad] if bad >= 0 else np.nan)


def frozen_system(t_nodes, table, slope, layout, params, t: float) -> SystemTables:
    """Tables holding the exact system at time t (s) on a one-piece grid [t, t + 1] with zero
    slopes: the stage evaluated at t then gives the coefficient-interpolated equations."""
    tn, tab, sl, lay, par = _kernel_inputs(t_nodes, table, slope, layout, params)
    g, h, e, bad = system_nodes(np.array([float(t)]), tn, tab, sl, lay, par)
    two = lambda a: np.concatenate([a, a])  # noqa: E731  (the same values at both ends: constant)
    return _tables(np.array([float(t), float(t) + 1.0]), two(g), g, two(h), h, two(e), lay,
                   float(t) if bad >= 0 else np.nan)
