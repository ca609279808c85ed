"""RK4 kernels generated per model pattern: the stage as straight-line code over the nonzeros of G.

The first-order system y = G(t) z, z = [x, w_n], of a compiled case (simcore/model/system.py)
is sparse (131 of 240 entries of G for elastic_slosh, 22 of 80 for rigid; 26 of 200 of the
outputs' H), and its *pattern* is fixed by the case: which entries of G and H are nonzero,
which row of y or entry of z each row of dx copies, the actuator order, gust penetration,
the sizes. For a pattern, `kernel_source` writes a Python module whose RK4 steps
(`advance`, as `rk4.rk4_step` / `rk4._rk4_substep`) keep the states, stage slopes and rows
of y in local variables and form y = G z as sums over the nonzero entries only, and whose
`output` forms the outputs (as `common.outputs`: the stage at the state, aux = H z, the
command's exact rate) the same way. The sums keep the generic order (common.py `stage`:
pairs of columns, left to right; `outputs`: H's columns in order), and a dropped term is an
exact zero, so the generated kernels equal the generic ones bit for bit
(tests/test_generated.py); only the work changes: the interpolation runs over the nonzero
entries (the compact tables of `compact_tables`) and no loop over the states is entered
per stage.

The module holds `integrate` (as `rk4.rk4_integrate`, plus the compact tables) and `peaks`
(as `peaks.rk4_peaks`, plus the compact tables). It is written once per pattern into the
kernel directory (`kernel_dir`), named by a hash of the pattern and of the kernel sources
(`jit_cache`), and imported from there, so Numba's cache, keyed by that file, keeps the
compiled code across processes. Compiling one costs 5-16 s (Numba's typing of the
straight-line code), so a single run takes the generated kernel only once it is compiled
(`is_ready`, `prepare`); a Monte Carlo study compiles its cases' peaks kernels before its
runs (montecarlo/batch.py `prepare_kernels`).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import os
import sys
import tempfile
import threading
import warnings
import weakref
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path
from types import ModuleType

import numpy as np

from simcore import jit_cache
from simcore.integrate.generated_lanes import lanes_source, nonzero_outside
from simcore.integrate.rk4 import RK4_B
from simcore.model.layout import L_ACT, L_NX, L_OACT, L_PEN
from simcore.model.system import LANES as ROW_LANES

DIR_ENV = "SIMCORE_KERNEL_DIR"
"""Environment variable naming the directory of the generated modules (default: `kernel_dir`)."""
READY_SUFFIX = ".ready"
"""A file beside a generated module whose kernels have been compiled into Numba's cache."""


@dataclass(frozen=True)
class Pattern:
    """What a generated kernel is specialised to: nx states, the actuator's offset oact and
    order (1, 2), gust penetration pen (0, 1), nz = len(z), nd = rows of G (padded), ne =
    extras per piece (V and the station offsets), rows (the source of each row of dx and of
    beta_c: an index of y, or -1 - an index of z, `system.row_sources`), entries: the nonzero
    (column j of z, row r of y) of G, hentries: the nonzero (column j of z, output a) of H,
    each in its compact table's order."""

    nx: int
    oact: int
    order: int
    pen: int
    nz: int
    nd: int
    ne: int
    rows: tuple[int, ...]
    entries: tuple[tuple[int, int], ...]
    hentries: tuple[tuple[int, int], ...]

    @cached_property
    def name(self) -> str:
        """The generated module's name: a hash of the pattern and the kernel sources."""
        h = hashlib.sha256(repr(self).encode())
        h.update(jit_cache.sources_digest().encode())
        return "simcore_kernel_" + h.hexdigest()[:20]


def nonzero_mask(q: np.ndarray) -> np.ndarray:
    """(nz, rows) bool: the entries of G or H nonzero on some piece (q: (pieces, 3, nz, rows))."""
    return np.any(q != 0.0, axis=(0, 1))


def _pairs(mask: np.ndarray) -> tuple[tuple[int, int], ...]:
    js, rs = np.nonzero(mask)
    return tuple((int(j), int(r)) for j, r in zip(js, rs))


def _shape(model) -> tuple:
    """The pattern's layout part of a model: (nx, oact, order, pen, nz, nd, ne, rows)."""
    system, lay = model.system, model.layout
    return (int(lay[L_NX]), int(lay[L_OACT]), int(lay[L_ACT]), int(lay[L_PEN]), int(system.gq.shape[2]),
            int(system.gq.shape[3]), int(system.eq.shape[2]), tuple(int(r) for r in system.rows))


def pattern_of(model) -> Pattern:
    """The pattern of a compiled case (simcore/model/compile.py CompiledModel)."""
    system = model.system
    return Pattern(*_shape(model), _pairs(nonzero_mask(system.gq)), _pairs(nonzero_mask(system.hq)))


@lru_cache(maxsize=64)
def _outside(pairs, shape) -> np.ndarray:
    """(shape) bool: True off the entries `pairs` (remembered: a study's runs share a pattern)."""
    mask = np.ones(shape, dtype=bool)
    if pairs:
        js, rs = np.array(pairs).T
        mask[js, rs] = False
    return mask


def covers(pattern: Pattern, model) -> bool:
    """True if `pattern` can run `model`: the same layout, rows and sizes, and every nonzero
    entry of the model's G and H among the pattern's entries (a dispersed run of a case has
    its case's pattern; an entry of the pattern that is zero in the model only adds zeros)."""
    if _shape(model) != (pattern.nx, pattern.oact, pattern.order, pattern.pen, pattern.nz, pattern.nd, pattern.ne,
                         pattern.rows):
        return False
    system = model.system
    gq, hq = np.ascontiguousarray(system.gq), np.ascontiguousarray(system.hq)
    return not (nonzero_outside(gq, _outside(pattern.entries, gq.shape[2:]))
                or nonzero_outside(hq, _outside(pattern.hentries, hq.shape[2:])))


@lru_cache(maxsize=64)
def _sample_outside(pattern: Pattern, ng: int) -> np.ndarray:
    """(nz, ng) bool: True where a sample of G transposed (system.SystemSamples) must be zero
    for `pattern` to cover it: off the pattern's entries (entry (j, r) is sample row dense[r])
    and off its copy rows (those the equal rows of `covers_samples` decide)."""
    src = np.array(pattern.rows[len(pattern.rows) - ng:], dtype=np.int64)
    dense = np.flatnonzero(src >= 0)
    mask = np.ones((pattern.nz, ng), dtype=bool)
    js, rs = entry_index(pattern.entries)
    mask[js, dense[rs]] = False
    mask[:, src < 0] = False
    return mask


def covers_samples(pattern: Pattern, model, samples) -> bool:
    """`covers(pattern, model)` for a model whose system tables would come from `samples`
    (system.SystemSamples of its table: `system_tables(samples)` is its system), decided on
    the samples without forming the tables: the same layout and rows, and every sample of G
    and H zero off the pattern's entries (zero samples give zero pieces). A sample whose
    pieces all round to zero would be refused here and accepted by `covers`: that run then
    takes the single-run path, with the same result."""
    lay = model.layout
    s = samples
    nd = s.dense.size
    if ((int(lay[L_NX]), int(lay[L_OACT]), int(lay[L_ACT]), int(lay[L_PEN]), s.g_nodes.shape[1], nd + (-nd % ROW_LANES),
         s.e_nodes.shape[1]) != (pattern.nx, pattern.oact, pattern.order, pattern.pen, pattern.nz, pattern.nd, pattern.ne)
            or not np.array_equal(s.rows, pattern.rows)):
        return False
    g_out = _sample_outside(pattern, s.g_nodes.shape[2])
    h_out = _outside(pattern.hentries, s.h_nodes.shape[1:])
    return not any(nonzero_outside(v[:, None], out) for v, out in ((s.g_nodes, g_out), (s.g_mids, g_out),
                                                                    (s.h_nodes, h_out), (s.h_mids, h_out)))


def entry_index(pairs) -> tuple[np.ndarray, np.ndarray]:
    """(columns j, rows r) of a pattern's entries, as index arrays."""
    if not pairs:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    js, rs = np.array(pairs, dtype=np.int64).T
    return js, rs


def _compact(q: np.ndarray, pairs) -> np.ndarray:
    js, rs = entry_index(pairs)
    return np.ascontiguousarray(q[:, :, js, rs])


def compact_tables(system, pattern: Pattern) -> tuple[np.ndarray, np.ndarray]:
    """(gc, hc), each (pieces, 3, entries): the quadratic pieces of the nonzero entries of G
    and of H, in the pattern's order (the generated kernels' last two arguments)."""
    return _compact(system.gq, pattern.entries), _compact(system.hq, pattern.hentries)


# ---- the module text ------------------------------------------------------------------

_HEAD = """\"\"\"RK4 kernels of one model pattern, written by simcore.integrate.generated (do not edit:
the file is written anew, under a new name, when the pattern or the kernel sources change).\"\"\"

import numpy as np
from numba import njit

from simcore.integrate.common import BLOWUP, NON_FINITE, OK, station_wind_rate
from simcore.integrate.peaks import EXCEEDED, observe
from simcore.integrate.rk4 import rk4_start, step_bounds, substep_end, whole_step
from simcore.model.equations import LEAF, actuator, find_interval, limit_actuator, wind_at, wind_interval, wind_on
from simcore.model.layout import A_SIZE, P_BLIM, P_RLIM, P_TAU, P_WACT, P_ZACT


@njit(**LEAF, inline="always")
def interp(g, gc, ig, s):
    \"\"\"G's nonzero entries at s (s) into the piece ig of the compact table (common.system_at).\"\"\"
    for k in range(g.shape[0]):
        g[k] = gc[ig, 0, k] + s * (gc[ig, 1, k] + s * gc[ig, 2, k])


@njit(cache=True, nogil=True)
def integrate(tg, gq, hq, eq, rows, wt, wv, bps, layout, params, x0, t0, h, n_steps, out_every,
              out_t, out_x, out_dx, out_aux, fail_x, gc, hc):
    \"\"\"rk4.rk4_integrate (same arguments, then the compact tables gc, hc), bit for bit.\"\"\"
    x = x0.copy()
    dx, aux, e = np.empty(x.shape[0]), np.empty(A_SIZE), np.empty(eq.shape[2])
    ga, gb = np.empty(gc.shape[2]), np.empty(gc.shape[2])
    ig, iw, ib, eps = rk4_start(tg, wt, bps, t0, h)
    k = np.int64(0)  # not the literal 0: one compiled advance
    tb = t0
    while True:
        # the output at tb (common.store_output): G and the extras at tb left in ga, e
        jg = find_interval(tg, tb, ig)
        jw = find_interval(wt, tb, iw)
        output(tb, jg, jw, x, dx, aux, tg, gc, hc, eq, wt, wv, layout, params, ga, e)
        j = k // out_every
        out_t[j] = tb
        for i in range(x.shape[0]):
            out_x[j, i] = x[i]
            out_dx[j, i] = dx[i]
        for i in range(A_SIZE):
            out_aux[j, i] = aux[i]
        if k >= n_steps:
            return OK, n_steps, t0 + n_steps * h
        status, k, tb, ib, ig, iw = advance(k, min(n_steps, k + out_every), t0, h, ib, ig, iw, eps, x, fail_x, tg,
                                            gc, eq, wt, wv, bps, params, ga, e, gb)
        if status != OK:
            return status, k, tb
        if k % out_every != 0:  # a last piece shorter than an output interval: no output at its end
            return OK, n_steps, t0 + n_steps * h


@njit(cache=True, nogil=True)
def peaks(tg, gq, hq, eq, rows, wt, wv, bps, layout, params, x0, t0, h, n_steps, out_every, first,
          ptr, index, coef, ref, lim, best, val, tim, x_end, fail_x, gc, hc):
    \"\"\"peaks.rk4_peaks (same arguments, then the compact tables gc, hc), bit for bit.\"\"\"
    x = x0.copy()
    dx, aux, e = np.empty(x.shape[0]), np.empty(A_SIZE), np.empty(eq.shape[2])
    ga, gb = np.empty(gc.shape[2]), np.empty(gc.shape[2])
    s = np.empty(ref.shape[0])
    hit = np.zeros(ref.shape[0], dtype=np.bool_)
    ig, iw, ib, eps = rk4_start(tg, wt, bps, t0, h)
    output(t0, ig, iw, x, dx, aux, tg, gc, hc, eq, wt, wv, layout, params, ga, e)
    if first and observe(t0, x, dx, aux, ptr, index, coef, ref, lim, best, val, tim, s, hit):
        return EXCEEDED, 0, t0
    k = np.int64(0)  # not the literal 0: one compiled advance
    while k < n_steps:
        status, k, tb, ib, ig, iw = advance(k, min(n_steps, k + out_every), t0, h, ib, ig, iw, eps, x, fail_x, tg,
                                            gc, eq, wt, wv, bps, params, ga, e, gb)
        if status != OK:
            return status, k, tb
        if k % out_every == 0:
            output(tb, find_interval(tg, tb, ig), find_interval(wt, tb, iw), x, dx, aux, tg, gc, hc, eq, wt, wv,
                   layout, params, ga, e)
            if observe(tb, x, dx, aux, ptr, index, coef, ref, lim, best, val, tim, s, hit):
                return EXCEEDED, k, tb
    for i in range(x.shape[0]):
        x_end[i] = x[i]
    return OK, n_steps, t0 + n_steps * h
"""


def _winds(p: Pattern, t: str, ext: str, tag: int) -> list[str]:
    """The lines of the station winds w{i}_{tag} at time `t` (common.stage_winds; the extras V
    and offsets in the locals `ext`v, `ext`o{i}). Every stage names its own locals (`tag`):
    a name assigned once is cheap for Numba's typing, one reassigned per stage is not."""
    if not p.pen:
        return [f"w0_{tag} = wind_at(wt, wv, wind_interval(wt, {t}, iw), {t})"]
    lines = []
    for i in range(p.nz - p.nx):
        lines += [f"ti{i}_{tag} = {t} - {ext}o{i} / {ext}v",
                  f"w{i}_{tag} = wind_at(wt, wv, find_interval(wt, ti{i}_{tag}, iw), ti{i}_{tag})"]
    return lines


def _extras(p: Pattern, t: str, g: str, ext: str, tag: int) -> list[str]:
    """The lines of common.system_at at time `t` on piece ig: G's nonzero entries into `g`, the
    extras into locals (`ext`v, `ext`o{i}; only read with gust penetration)."""
    lines = [f"s_{tag} = {t} - tg[ig]", f"interp({g}, gc, ig, s_{tag})"]
    if p.pen:
        lines.append(f"{ext}v = eq[ig, 0, 0] + s_{tag} * eq[ig, 1, 0]")
        lines += [f"{ext}o{i} = eq[ig, 0, {1 + i}] + s_{tag} * eq[ig, 1, {1 + i}]" for i in range(p.ne - 1)]
    return lines


def _stage(p: Pattern, idx: dict[tuple[int, int], int], state: str, tag: int, g: str) -> list[str]:
    """The lines of stage `tag` (1..4, common.stage) from the winds w{i}_{tag}: y = G z over the
    nonzero entries in the generic product's order, the rows of dx and the actuator law; the
    stage state is `state`.format(i), the slopes go to k{tag}_{i}."""

    def zname(j: int) -> str:
        return state.format(j) if j < p.nx else f"w{j - p.nx}_{tag}"

    lines = []
    pairs = [(j, j + 1) for j in range(0, p.nz - 1, 2)] + ([(p.nz - 1,)] if p.nz % 2 else [])
    for r in sorted({k for k in p.rows if k >= 0}):
        acc = ""
        for pair in pairs:
            terms = [f"{g}[{idx[(j, r)]}] * {zname(j)}" for j in pair if (j, r) in idx]
            if terms:
                term = " + ".join(terms)
                acc = term if not acc else f"{acc} + ({term})"
        lines.append(f"y{r}_{tag} = {acc or '0.0'}")

    def source(k: int) -> str:
        return f"y{k}_{tag}" if k >= 0 else zname(-1 - k)

    slope = f"k{tag}_"
    lines += [f"{slope}{r} = {source(p.rows[r])}" for r in range(p.oact)]
    beta, rate = zname(p.oact), (zname(p.oact + 1) if p.order == 2 else "0.0")
    second = f"{slope}{p.oact + 1}" if p.order == 2 else f"unused_{tag}"
    lines.append(f"{slope}{p.oact}, {second} = actuator(order, {beta}, {rate}, {source(p.rows[p.oact])}, "
                 "tau, wact, zact, blim, rlim)")
    return lines


_STAGE_TIMES = ((1, "ta"), (2, "ta + 0.5 * hh"), (4, "ta + 1.0 * hh"))
"""The stage times of a step from ta over hh with their own winds (stage 3 shares stage 2's)."""


def _substep(p: Pattern, idx: dict[tuple[int, int], int]) -> list[str]:
    """The lines of rk4._rk4_substep from ta over hh on piece ig, wind interval iw; ga and the
    extras `a` hold the system at ta on entry, at ta + hh after."""
    n = p.nx
    if p.pen:  # each stage's station winds before it; stage 1's on this step's wind interval
        lines = _winds(p, "ta", "a", 1)
    else:  # the nose wind only: stage 1's, stages 2 and 3's (one time) and stage 4's, together
        lines = ["if quick:  # on the wind interval held in locals (rk4.whole_step): wind_at's arithmetic"]
        lines += [f"    w0_{st} = wind_on({t}, wlo, whi, wva, wvb)" for st, t in _STAGE_TIMES]
        lines += ["else:"] + ["    " + line for st, t in _STAGE_TIMES for line in _winds(p, t, "a", st)]
        lines.append("w0_3 = w0_2")
    lines += _extras(p, "ta + 0.5 * hh", "gb", "b", 2)
    lines += _stage(p, idx, "x{}", 1, "ga")
    lines += _extras(p, "ta + 1.0 * hh", "ga", "a", 4)
    for st, (frac, g, ext) in enumerate((("0.5", "gb", "b"), ("0.5", "gb", "b"), ("1.0", "ga", "a")), start=2):
        lines += [f"z{i}_{st} = x{i} + {frac} * hh * k{st - 1}_{i}" for i in range(n)]
        if p.pen:
            lines += _winds(p, f"ta + {frac} * hh", ext, st)
        lines += _stage(p, idx, "z{}_" + str(st), st, g)
    b = [repr(float(v)) for v in RK4_B]
    o = p.oact
    lines += [f"{'xs' if i in (o, o + 1) and (i == o or p.order == 2) else 'x'}{i} = x{i} + hh * ({b[0]} * k1_{i} + "
              f"{b[1]} * k2_{i} + {b[2]} * k3_{i} + {b[3]} * k4_{i})" for i in range(n)]
    # rk4 project_limits on the locals
    if p.order == 2:
        lines.append(f"x{o}, x{o + 1} = limit_actuator(order, xs{o}, xs{o + 1}, blim, rlim)")
    else:
        lines.append(f"x{o}, unused_0 = limit_actuator(order, xs{o}, 0.0, blim, rlim)")
    return lines


def _output(p: Pattern, idx: dict[tuple[int, int], int]) -> list[str]:
    """The lines of common.outputs at time t on piece ig, wind interval iw: the stage at the
    state x (dx), aux = H z over H's nonzero entries in the generic order, the special entries
    (the command, its exact rate `common.command_rate`, the deflection rate, the nose wind,
    alpha's w_0/V), with ga and the extras e left holding the system at t."""
    from simcore.model.layout import A_ALPHA, A_BETA_DOT, A_COMMAND, A_COMMAND_RATE, A_SIZE, A_WIND

    n, o = p.nx, p.oact
    lines = [f"x{i} = x[{i}]" for i in range(n)]
    lines += _extras(p, "t", "ga", "a", "o")
    lines += ["vo = eq[ig, 0, 0] + s_o * eq[ig, 1, 0]"]
    lines += [f"e[{k}] = eq[ig, 0, {k}] + s_o * eq[ig, 1, {k}]" for k in range(p.ne)]
    lines += _winds(p, "t", "a", "o")
    lines.append("wn = wind_at(wt, wv, wind_interval(wt, t, iw), t)  # the nose wind (common.stage_winds)")
    lines += _stage(p, idx, "x{}", "o", "ga")
    lines += [f"dx[{i}] = ko_{i}" for i in range(n)]

    def zname(j: int) -> str:
        return f"x{j}" if j < n else f"w{j - n}_o"

    hidx = {e: k for k, e in enumerate(p.hentries)}
    for a in range(A_SIZE):
        terms = [f"(hc[ig, 0, {hidx[(j, a)]}] + s_o * (hc[ig, 1, {hidx[(j, a)]}] + s_o * hc[ig, 2, {hidx[(j, a)]}]))"
                 f" * {zname(j)}" for j in range(p.nz) if (j, a) in hidx]
        lines.append(f"aux[{a}] = " + " + ".join(["0.0"] + terms))
    # the command's exact rate, term by term as common.command_rate (zero terms dropped)
    k = p.rows[o]
    lines.append("rate = 0.0")
    for j in range(p.nz):
        if k >= 0:
            if (j, k) not in idx:
                continue
            m = idx[(j, k)]
            gj, gdot = f"ga[{m}]", f"(gc[ig, 1, {m}] + 2.0 * s_o * gc[ig, 2, {m}])"
        elif j == -1 - k:
            gj, gdot = "1.0", "0.0"
        else:
            continue
        if j < n:
            lines.append(f"rate = rate + ({gj} * ko_{j} + {gdot} * x{j})")
            continue
        i = j - n
        lines.append(f"rate = rate + {gdot} * w{i}_o")
        lines.append(f"if {gj} != 0.0:")
        lines.append(f"    rate = rate + {gj} * station_wind_rate(t, {i}, iw, wt, wv, layout, e, eq[ig, 1, 0], "
                     f"eq[ig, 1, {1 + i}])")
    src = f"y{k}_o" if k >= 0 else zname(-1 - k)
    lines += [f"aux[{A_COMMAND}] = {src}", f"aux[{A_COMMAND_RATE}] = rate", f"aux[{A_BETA_DOT}] = ko_{o}",
              f"aux[{A_WIND}] = wn", f"aux[{A_ALPHA}] += wn / vo"]
    return lines


def kernel_source(p: Pattern) -> str:
    """The text of the generated module of pattern p (see the module docstring)."""
    idx = {e: k for k, e in enumerate(p.entries)}
    n = p.nx
    states = ", ".join(f"x{i}" for i in range(n))
    ext = ["av"] + [f"ao{i}" for i in range(p.ne - 1)] if p.pen else []
    body = ["tau, wact, zact = params[P_TAU], params[P_WACT], params[P_ZACT]",
            "blim, rlim = params[P_BLIM], params[P_RLIM]",
            f"order = np.int64({p.order})  # not a literal: one compiled actuator for every kernel"]
    body += [f"x{i} = x[{i}]" for i in range(n)]
    body += [f"{name} = ea[{k}]" for k, name in enumerate(ext)]
    bounds = "nb, glo, ghi, wlo, whi, wva, wvb = step_bounds(ib, ig, iw, bps, tg, wt, wv)"
    body += [bounds] if not p.pen else []
    body += ["for k in range(k0, k1):"]
    body += [f"    fail_x[{i}] = x{i}" for i in range(n)]
    body += ["    ta = t0 + k * h", "    tb = t0 + (k + 1) * h"]
    # without gust penetration, a step inside its grid piece and wind interval skips the searches
    # (rk4.whole_step: they would return the pieces held)
    body += ["    quick = whole_step(ta, tb, eps, nb, glo, ghi, wlo, whi)" if not p.pen else "    quick = False"]
    body += ["    while True:  # rk4.rk4_step: one sub-step per breakpoint inside the step, then the last",
             "        if quick:",
             "            te, last = tb, True",
             "        else:",
             "            te, ib, last = substep_end(ib, bps, tb, eps)",
             "            tm = 0.5 * (ta + te)",
             "            ig = find_interval(tg, tm, ig)",
             "            iw = find_interval(wt, tm, iw)",
             "        hh = te - ta"]
    body += ["        " + line for line in _substep(p, idx)]
    body += ["        if last:", "            break", "        ta = te"]
    body += ["    if not quick:", "        " + bounds] if not p.pen else []
    body += ["    if not (" + " and ".join(f"abs(x{i}) < BLOWUP" for i in range(n)) + "):"]
    body += ["        return NON_FINITE, k + 1, tb, ib, ig, iw"]
    body += [f"x[{i}] = x{i}" for i in range(n)]
    body += [f"ea[{k}] = {name}" for k, name in enumerate(ext)]
    body.append("return OK, k1, t0 + k1 * h, ib, ig, iw")
    sub = ["", "", "@njit(**LEAF)",
           "def advance(k0, k1, t0, h, ib, ig, iw, eps, x, fail_x, tg, gc, eq, wt, wv, bps, params, ga, ea, gb):",
           '    """Steps k0..k1-1 of size h (s) from t0 + k0 h (rk4.rk4_step for each), x advanced in place,',
           "    the states in locals; ga and the extras ea[:ne] hold the system at the first step's start on",
           "    entry and at the last step's end on return. Returns (status, steps done, time s, breakpoint",
           '    index, grid piece, wind interval); on a blow-up fail_x holds the last finite state."""']
    sub += ["    " + line for line in body]
    sub += ["", "", "@njit(**LEAF)",
            "def output(t, ig, iw, x, dx, aux, tg, gc, hc, eq, wt, wv, layout, params, ga, e):",
            '    """common.outputs at time t (grid piece ig, wind interval iw) from the state x: dx and aux;',
            '    ga and the extras e hold the system at t afterwards."""',
            "    tau, wact, zact = params[P_TAU], params[P_WACT], params[P_ZACT]",
            "    blim, rlim = params[P_BLIM], params[P_RLIM]",
            f"    order = np.int64({p.order})"]
    sub += ["    " + line for line in _output(p, idx)]
    return _HEAD + "\n".join(sub) + "\n" + lanes_source(p, idx)


# ---- files and imports ----------------------------------------------------------------

def kernel_dir() -> Path:
    """Where the generated modules live: $SIMCORE_KERNEL_DIR, else beside Numba's cache
    ($NUMBA_CACHE_DIR/simcore_kernels when set, so an empty Numba cache has no compiled
    kernels), else the package's integrate/__pycache__/kernels, else the user's cache."""
    if os.environ.get(DIR_ENV):
        return Path(os.environ[DIR_ENV])
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"]) / "simcore_kernels"
    here = Path(__file__).resolve().parent / "__pycache__" / "kernels"
    try:
        here.mkdir(parents=True, exist_ok=True)
        if os.access(here, os.W_OK):
            return here
    except OSError:
        pass
    return Path.home() / ".cache" / "simcore" / "kernels"


_lock = threading.Lock()
_modules: dict[str, ModuleType] = {}


def _write(path: Path, text: str) -> None:
    """Write `text` to path through a temporary file renamed into place (never half-written);
    an existing file is left alone (its time stamp keys Numba's cache)."""
    if path.exists():
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _remove_stale(folder: Path, digest_tag: str) -> None:
    """Delete generated modules (and their marks) made from other kernel sources."""
    for f in folder.glob("simcore_kernel_*"):
        if f.is_file() and f".{digest_tag}" not in f.name:
            try:
                f.unlink()
            except OSError:
                pass


def module_path(p: Pattern) -> Path:
    """The generated module file of pattern p (its name ends with the kernel sources' tag)."""
    return kernel_dir() / f"{p.name}.{jit_cache.sources_digest()[:8]}.py"


def kernels(p: Pattern) -> ModuleType:
    """The generated module of pattern p, written if missing and imported once per process;
    its functions compile on their first call (or load from Numba's cache)."""
    with _lock:
        mod = _modules.get(p.name)
        if mod is not None:
            return mod
        jit_cache.ensure_consistent_once()
        path = module_path(p)
        if not path.exists():
            _remove_stale(path.parent, jit_cache.sources_digest()[:8])
            _write(path, kernel_source(p))
        spec = importlib.util.spec_from_file_location(p.name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[p.name] = mod
        spec.loader.exec_module(mod)
        _modules[p.name] = mod
        return mod


def is_ready(p: Pattern, kernel: str) -> bool:
    """True if pattern p's `kernel` ("integrate" or "peaks") has been compiled into Numba's
    cache (`mark_ready`), so calling it costs a cache load, not a compilation."""
    if (p.name, kernel) in _ready:
        return True
    if _mark(p, kernel).exists():
        _ready.add((p.name, kernel))
        return True
    return False


_ready: set[tuple[str, str]] = set()


def _mark(p: Pattern, kernel: str) -> Path:
    path = module_path(p)
    return path.with_name(f"{path.stem}.{kernel}{READY_SUFFIX}")


def mark_ready(p: Pattern, kernel: str) -> None:
    """Note that pattern p's `kernel` is compiled (after a successful call in this process)."""
    if (p.name, kernel) in _ready:
        return
    _ready.add((p.name, kernel))
    try:
        _mark(p, kernel).touch()
    except OSError:
        pass


MODE_ENV = "SIMCORE_KERNELS"
"""Which RK4 kernels run: "auto" (default: the generated peaks kernel always, the generated
full kernel once compiled), "generated" (both always, compiling when needed) or "generic"."""
MODES = ("auto", "generated", "generic")


def mode() -> str:
    """The kernel choice of $SIMCORE_KERNELS (`MODE_ENV`); ValueError naming it if invalid."""
    m = os.environ.get(MODE_ENV, "auto").strip().lower() or "auto"
    if m not in MODES:
        raise ValueError(f"environment variable {MODE_ENV}={m!r}: expected one of {', '.join(MODES)}")
    return m


@contextlib.contextmanager
def using(kernels: str):
    """Run the block with $SIMCORE_KERNELS = kernels ("auto", "generated" or "generic", `mode`)
    and restore it after (benchmarks and notebooks comparing the two)."""
    if kernels not in MODES:
        raise ValueError(f"kernels {kernels!r}: expected one of {', '.join(MODES)}")
    before = os.environ.get(MODE_ENV)
    os.environ[MODE_ENV] = kernels
    try:
        yield
    finally:
        if before is None:
            os.environ.pop(MODE_ENV, None)
        else:
            os.environ[MODE_ENV] = before


_patterns: dict[bytes, Pattern] = {}


def cached_pattern(model) -> Pattern:
    """`pattern_of(model)`, remembered by the model's layout, rows, sizes and nonzero entries
    (a dispersed run finds its case's pattern without rebuilding it)."""
    system = model.system
    key = b"|".join((model.layout.tobytes(), system.rows.tobytes(), repr(system.gq.shape[1:]).encode(),
                     repr(system.eq.shape[1:]).encode(), np.packbits(nonzero_mask(system.gq)).tobytes(),
                     np.packbits(nonzero_mask(system.hq)).tobytes()))
    p = _patterns.get(key)
    if p is None:
        p = _patterns[key] = pattern_of(model)
        if len(_patterns) > 256:
            del _patterns[next(iter(_patterns))]
    return p


def choose(model, kernel: str):
    """(generated module, compact tables (`compact_tables`), pattern) to run `kernel` ("integrate" or "peaks") of
    `model` with, or None for the generic kernel (`mode`; "auto" takes the generated
    "integrate" only when `is_ready`)."""
    m = mode()
    if m == "generic":
        return None
    p, tables = _pattern_tables(model)
    if m == "auto" and kernel == "integrate" and not is_ready(p, kernel):
        return None
    try:
        mod = kernels(p)
    except (OSError, ImportError) as exc:  # no writable kernel directory, say: the generic kernel runs
        if m == "generated":
            raise
        unusable(exc)
        return None
    return mod, tables, p


_by_system: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _pattern_tables(model) -> tuple[Pattern, tuple[np.ndarray, np.ndarray]]:
    """(`cached_pattern`, `compact_tables`) of a model, kept while its system tables live (a
    model simulated again finds them without reading its tables; keyed by the layout too)."""
    system, key = model.system, model.layout.tobytes()
    with _lock:
        held = _by_system.get(system)
        if held is not None and key in held:
            return held[key]
    p = cached_pattern(model)
    found = (p, compact_tables(system, p))
    with _lock:
        _by_system.setdefault(system, {})[key] = found
    return found


_warned: list[str] = []


def unusable(exc: BaseException) -> None:
    """Warn once per process that the generated kernels cannot be written or imported."""
    if not _warned:
        _warned.append(str(exc))
        warnings.warn(f"simcore: the generated kernels are not available ({exc}); the generic kernels run "
                      f"(set {DIR_ENV} to a writable directory)", RuntimeWarning, stacklevel=3)


def prepare(model, kernel: str = "integrate") -> bool:
    """Compile (or load) pattern's `kernel` ("integrate", "peaks" or "peaks_lanes") of `model`
    now, by running it over the first step; True if it compiled here (it was not in Numba's
    cache). For notebooks and studies: afterwards runs of the pattern take the generated kernel."""
    from simcore.model.layout import A_SIZE

    p = cached_pattern(model)
    mod = kernels(p)
    fn = getattr(mod, kernel)
    before = sum(fn.stats.cache_misses.values())
    tables = compact_tables(model.system, p)
    system = model.system
    fixed = (*system.kernel_arrays(), model.wind_t, model.wind_v, model.kernel_breakpoints, model.layout,
             model.params, np.array(model.x0, dtype=float), model.t0, 1e-3, 1, 1)
    nx = model.n_states
    fail = np.zeros(nx)
    if kernel == "integrate":
        fn(*fixed, np.zeros(2), np.zeros((2, nx)), np.zeros((2, nx)), np.zeros((2, A_SIZE)), fail, *tables)
    elif kernel == "peaks_lanes":
        from simcore.integrate.generated_lanes import lane_tables

        gcs, hcs, gcl, hcl, eqs = lane_tables([model], p)
        one = np.zeros(1, dtype=np.int64)
        x = np.array(model.x0, dtype=float)[:, None]
        fn(system.kernel_arrays()[0], eqs, model.wind_t[None], model.wind_v[None], np.array([model.wind_t.size]),
           model.kernel_breakpoints[None], model.layout, model.params, x, model.t0, 1e-3, 1, 1, True,
           np.zeros(2, dtype=np.int64), one, np.zeros(1), one, np.full(1, np.inf), np.full((1, 1), -1.0),
           np.zeros((1, 1)), np.zeros((1, 1)), np.zeros_like(x), one.copy(), gcs, hcs, gcl, hcl)  # (lanes OK, steps)
    else:
        one = np.zeros(1, dtype=np.int64)
        fn(*fixed, True, np.zeros(2, dtype=np.int64), one, np.zeros(1), one, np.full(1, np.inf), np.full(1, -1.0),
           np.zeros(1), np.zeros(1), np.zeros(nx), fail, *tables)
    mark_ready(p, kernel)
    return sum(fn.stats.cache_misses.values()) > before


def dispatcher_stats() -> list:
    """The Numba cache statistics of the generated kernels imported in this process."""
    with _lock:
        mods = list(_modules.values())
    return [getattr(m, k).stats for m in mods for k in ("integrate", "peaks", "peaks_lanes") if hasattr(m, k)]
