"""Lockstep lanes of the generated kernels: `peaks_lanes`, the generated `peaks` for up to
LANE_STRIDE dispersed runs of one case pattern in one call, vectorised over the runs.

The lanes' states, stage slopes, winds and G live lanes-last in flat scratch arrays (entry
i of lane l at i * LANE_STRIDE + l, the offsets literal in the text), and each RK4 stage
is one loop over the lanes whose body is the stage's straight-line code of the single run
(`generated._stage`: y = G z over G's nonzero entries, the rows of dx, the actuator). The
loop is what LLVM's loop vectoriser turns into SIMD code over the lanes; it does so only
when (measured on Numba 0.68 / LLVM 22, docs/performance.md): the trip count is not a
small compile-time constant (the lane count is an argument), the body holds no call or
branch that it cannot turn into selects (the actuator's order-1 law and stops are written
with min/max, which Numba lowers as selects and which equal `equations.clamp` bit for
bit), and the body has at most about 200 memory accesses (so one loop per stage, not one
per step: the whole step in one loop, over 700 accesses, stays scalar).

Each lane computes what its single run computes, in the same order, so the same bits: a
step in which no lane has a breakpoint inside it (the common case) is taken by the lane
loops, with every lane on the same grid piece (the shared grid) and its own wind interval
and wind values; a step that some lane splits at a breakpoint is taken lane by lane by the
single run's `advance`. The common step is recognised without a search: each lane's next
breakpoint and the ends and values of its wind interval are kept in lane arrays
(`lanes_bounds`), `lanes_inside` tells whether every lane takes the step whole on them
(then `substep_end`, `find_interval` and `wind_interval` return what the lanes hold) and
`lanes_winds` forms the stage winds with `wind_at`'s arithmetic; any other step goes
through the searches, lane by lane, as `generated.advance` does them. The outputs
(every out_every steps) are formed for all lanes by lane loops too (`out_stage`, `out_aux`:
the lines of the single run's `output`, G interpolated at the output time as it does) when
every lane is on one grid piece there, and the peaks updated by `lanes_observe` (observe's
sums, lanes-last); else by each lane's `output` and `observe`. A lane that blows up (the
`common.blown_up` rule, at any step: `update` clears the lane's flag, `lanes_guard` reads it
before every output and at the end) or leaves a signal limit gets that status and is frozen (state
zeroed, no longer observed), as in integrate/lanes.py; the batch reruns its run on the
single-run path, which words the failure.

Generated for patterns with a first-order actuator and without gust penetration (every
bundled case); the runs of other patterns go one by one (montecarlo/peaks.py `lanes_kernel`).
"""

from __future__ import annotations

import re

import numpy as np
from numba import njit

from simcore.integrate.rk4 import RK4_B

LANE_STRIDE = 16
"""Lanes per call at most (the stride of the lanes-last scratch: the runs of a Monte Carlo
group, montecarlo/batch.py)."""

INLINE_MAX_ENTRIES = 64
"""Patterns with at most this many G entries get their stage, update and interpolation loops
inlined into `peaks_lanes` (Numba's inline="always"): for small patterns the calls are much of
a step (16 lanes, ms a run: rigid, 22 entries, 1.08 -> 0.90; elastic, 56, 1.78 -> 1.64;
rigid_slosh, 73, 2.23 -> 2.19; elastic_slosh, 131, 4.22 -> 4.39, slower, docs/performance.md)."""


def _decorator(p) -> str:
    """The decorator of pattern p's stage-like loops (INLINE_MAX_ENTRIES)."""
    return '@njit(**LEAF, inline="always")' if len(p.entries) <= INLINE_MAX_ENTRIES else "@njit(**LEAF)"


def supports(p) -> bool:
    """True if pattern p gets the lanes kernel: a first-order actuator, no gust penetration."""
    return p.order == 1 and p.pen == 0


def _laned(line: str, stride: int) -> str:
    """A stage line with G's entries read lane l's column: g[m] -> g[m * stride + l]."""
    return re.sub(r"\b(G[ABC])\[(\d+)\]", lambda m: f"{m.group(1)}[{int(m.group(2)) * stride} + l]", line)


def _select_actuator(line: str) -> str:
    """A stage line with the order-1 `actuator` call written as min/max (equations.actuator,
    order 1: clamp((clamp(beta_c, blim) - beta) / tau, rlim), the same bits); others unchanged."""
    m = re.match(r"(k\w+), unused_\w+ = actuator\(order, (\w+), 0\.0, (\w+), tau", line)
    if not m:
        return line
    slope, beta, command = m.groups()
    return f"{slope} = min(max((min(max({command}, -blim), blim) - {beta}) / tau, -rlim), rlim)"


def _lanes_last(line: str, stride: int) -> str:
    """An output line with every array read lane l's column: ga[m], x[i], dx[i], aux[a] ->
    name[m * stride + l] (capitalised), gc/hc[ig, c, m] -> gcl/hcl[ig, c, m * stride + l]."""
    line = re.sub(r"\bga\[(\d+)\]", lambda m: f"GA[{int(m.group(1)) * stride} + l]", line)
    line = re.sub(r"\b(gc|hc)\[ig, (\d), (\d+)\]",
                  lambda m: f"{m.group(1)}l[ig, {m.group(2)}, {int(m.group(3)) * stride} + l]", line)
    return re.sub(r"\b(x|dx|aux)\[(\d+)\]", lambda m: f"{m.group(1).upper()}[{int(m.group(2)) * stride} + l]", line)


def _output_loops(p, idx) -> list[str]:
    """The lines of `out_stage` and `out_aux`: `generated.output` of lanes 0..nl-1 at one time
    on one grid piece (s_o, ig; G already interpolated into GA by `lanes_interp1`, the winds
    in WO and the speeds in VO per lane), split in two loops (the stage and dx; aux = H z, the
    command rate and the special entries) so that each stays under the vectoriser's size; the
    command rate's nose-wind term takes the wind's slope per lane from WR."""
    from simcore.integrate.generated import _output
    from simcore.model.layout import A_BETA_DOT, A_COMMAND

    lines = _output(p, idx)
    L = LANE_STRIDE
    loads, stage, aux = [], [], []
    command = beta_dot = None
    for k, line in enumerate(lines):
        head = line.split(" ")[0]
        if head == "if":  # the nose wind's rate term (common.command_rate): its slope per lane in WR
            gj = _lanes_last(re.fullmatch(r"if (.+) != 0\.0:", line).group(1), L)
            aux.append(f"rate = rate + {gj} * WR[l] if {gj} != 0.0 else rate")
            continue
        if line.startswith("    rate = rate + ") and lines[k - 1].startswith("if "):
            continue
        if re.fullmatch(r"x\d+", head):
            loads.append(_lanes_last(line, L))
        elif head in ("s_o", "e", "wn") or head.startswith(("interp(", "e[")):
            continue  # s_o and G are the arguments; the extras are not read without gust penetration
        elif head == "vo":
            aux.append("vo = VO[l]")
        elif head.startswith("w0_o"):
            stage.append("w0_o = WO[l]")
            aux.append("w0_o = WO[l]")
        elif head == f"aux[{A_COMMAND}]" and not line.startswith(f"{head} = 0.0"):
            command = line.split(" = ", 1)[1]  # the special entries (after H z, which they overwrite)
        elif head == f"aux[{A_BETA_DOT}]" and not line.startswith(f"{head} = 0.0"):
            beta_dot = line.split(" = ", 1)[1]
        elif head.startswith(("aux[", "rate")):
            aux.append(_lanes_last(re.sub(r"\bwn\b", "WO[l]", line), L))
        else:  # the stage: y = G z, the rows of dx, the actuator, dx
            stage.append(_lanes_last(_select_actuator(line), L))
    stage.append(f"YC[l] = {command}")
    aux.append(f"AUX[{A_COMMAND * L} + l] = YC[l]")
    aux.append(f"AUX[{A_BETA_DOT * L} + l] = {beta_dot}")
    slopes = sorted({int(k) for k in re.findall(r"\bko_(\d+)", "\n".join(aux))})
    aux = [f"ko_{i} = DX[{i * L} + l]" for i in slopes] + aux
    used = "\n".join(aux)
    aux = [x for x in loads if re.search(rf"\b{x.split(' ')[0]}\b", used)] + aux
    head = ["", "", "@njit(**LEAF)"]
    return (head + ["def out_stage(nl, X, DX, GA, WO, YC, tau, blim, rlim):",
                    '    """`output`\'s stage of lanes 0..nl-1: dx into DX, the command into YC."""',
                    "    for l in range(nl):"] + ["        " + x for x in loads + stage]
            + head + ["def out_aux(nl, s_o, ig, X, DX, AUX, GA, gcl, hcl, WO, VO, YC, WR):",
                      '    """`output`\'s aux of lanes 0..nl-1 on piece ig at s_o (s) into AUX."""',
                      "    for l in range(nl):"] + ["        " + x for x in aux])


def _stage_loop(p, idx, st: int, g: str, wind: int) -> list[str]:
    """The lines of lane-loop function stage{st}: stage st of every lane (slopes into K)."""
    from simcore.integrate.generated import _stage

    n, L = p.nx, LANE_STRIDE
    frac = {2: "0.5", 3: "0.5", 4: "1.0"}
    body = []
    for i in range(n):
        if st == 1:
            body.append(f"z{i}_{st} = X[{i * L} + l]")
        else:
            body.append(f"z{i}_{st} = X[{i * L} + l] + {frac[st]} * hh * K[{((st - 2) * n + i) * L} + l]")
    body.append(f"w0_{st} = W[{wind * L} + l]")
    for line in _stage(p, idx, "z{}_" + str(st), st, g):
        body.append(_laned(_select_actuator(line), L))
    body += [f"K[{((st - 1) * n + i) * L} + l] = k{st}_{i}" for i in range(n)]
    return ["", "", _decorator(p), f"def stage{st}(nl, hh, X, K, W, {g}, tau, blim, rlim):",
            f'    """RK4 stage {st} (common.stage) of lanes 0..nl-1: states X, slopes K, winds W, G {g}."""',
            "    for l in range(nl):"] + ["        " + b for b in body]


def _update_loop(p) -> list[str]:
    """The lines of `update`: x += hh (b1 k1 + ... + b4 k4), the actuator's stops, per lane."""
    n, L, o = p.nx, LANE_STRIDE, p.oact
    b = [repr(float(v)) for v in RK4_B]
    body = []
    for i in range(n):
        k = [f"K[{(s * n + i) * L} + l]" for s in range(4)]
        new = f"X[{i * L} + l] + hh * ({b[0]} * {k[0]} + {b[1]} * {k[1]} + {b[2]} * {k[2]} + {b[3]} * {k[3]})"
        # equations.limit_actuator, order 1: clamp(beta, blim)
        body.append(f"xn{i} = " + (f"min(max({new}, -blim), blim)" if i == o else new))
        body.append(f"X[{i * L} + l] = xn{i}")
    body.append("GOOD[l] = GOOD[l] & " + " & ".join(f"(abs(xn{i}) < BLOWUP)" for i in range(n)))
    return ["", "", _decorator(p), "def update(nl, hh, X, K, blim, GOOD):",
            '    """The RK4 combination and the actuator stops (rk4._rk4_substep) of lanes 0..nl-1; GOOD[l]',
            '    cleared if lane l breaks the `common.blown_up` rule (for `lanes_guard`)."""',
            "    for l in range(nl):"] + ["        " + x for x in body]


_DRIVER = '''

LANES = {stride}


@njit(**LEAF)
def lane_in(l, X, G, xl, gl):
    """Lane l of the states X and of G (lanes-last) into xl, gl."""
    for i in range(xl.shape[0]):
        xl[i] = X[i * LANES + l]
    for k in range(gl.shape[0]):
        gl[k] = G[k * LANES + l]


@njit(**LEAF)
def lane_out(l, X, G, xl, gl):
    """xl, gl into lane l of the states X and of G."""
    for i in range(xl.shape[0]):
        X[i * LANES + l] = xl[i]
    for k in range(gl.shape[0]):
        G[k * LANES + l] = gl[k]


@njit(**LEAF)
def lane_freeze(l, X, n):
    for i in range(n):
        X[i * LANES + l] = 0.0


@njit(**LEAF)
def lanes_guard(nl, n, X, status, GOOD):
    """The `common.blown_up` rule per lane still OK, over its states now and at every step since
    the last call (GOOD[l] False: `update` saw lane l break it; set again here): NON_FINITE and
    frozen if it broke it. Returns the lanes still OK."""
    for i in range(n):
        for l in range(nl):
            GOOD[l] = GOOD[l] & (abs(X[i * LANES + l]) < BLOWUP)
    n_ok = 0
    for l in range(nl):
        if status[l] != OK:
            pass
        elif GOOD[l]:
            n_ok += 1
        else:
            status[l] = NON_FINITE
            lane_freeze(l, X, n)
        GOOD[l] = True
    return n_ok


@njit(**LEAF)
def lanes_bounds(nl, status, ib, ig, iw, bps, wt, wv, NB, WLO, WHI, WVA, WVB):
    """For each running lane: its next breakpoint NB (s; inf past the last), the ends WLO,
    WHI (s) and values WVA, WVB (m/s) of its wind interval iw (what `rk4.step_bounds` gives
    a single run, read here from the lane's rows directly: through `step_bounds` and row
    views the rigid pattern's kernel ran 6-8 % slower). Returns the grid piece that every
    running lane is on, or -1 if they are on different ones."""
    g = np.int64(-1)
    same = True
    for l in range(nl):
        if status[l] != OK:
            continue
        NB[l] = bps[l, ib[l]] if ib[l] < bps.shape[1] else np.inf
        j = iw[l]
        WLO[l], WHI[l], WVA[l], WVB[l] = wt[l, j], wt[l, j + 1], wv[l, j], wv[l, j + 1]
        same = same and (g < 0 or ig[l] == g)
        g = ig[l]
    return g if same else np.int64(-1)


@njit(**LEAF)
def lanes_inside(nl, status, ta, tm, te, tb_eps, NB, WLO, WHI):
    """True if every running lane takes the step [ta, te] (s; tm its midpoint) whole on its
    wind interval: no breakpoint before tb + eps (tb_eps, s; then `substep_end` gives the
    step's end and the same breakpoint index) and ta, tm, te inside a wind interval of
    nonzero length (then `find_interval` and `wind_interval` return that interval): the wind
    part of `rk4.whole_step` per lane, the grid piece tested once by the caller (with
    `whole_step` per lane and `step_bounds` in `lanes_bounds`, the rigid pattern's kernel
    ran 4-6 % slower)."""
    inside = True
    for l in range(nl):
        inside = inside & ((status[l] != OK) | ((NB[l] > tb_eps) & (WLO[l] <= ta) & (tm <= WHI[l])
                                                & (te <= WHI[l]) & (WHI[l] > WLO[l])))
    return inside


@njit(**LEAF)
def lanes_winds(nl, ta, hh, W, WLO, WHI, WVA, WVB):
    """Every lane's nose wind (m/s) at ta, ta + hh/2 and ta + hh (s) on its wind interval into
    W (stages 1, 2-3 and 4): `equations.wind_at`'s arithmetic, so the same bits."""
    L = LANES
    t2, t3 = ta + 0.5 * hh, ta + 1.0 * hh
    for l in range(nl):
        d, va, vb, lo = WHI[l] - WLO[l], WVA[l], WVB[l], WLO[l]
        W[l] = va + (ta - lo) * (vb - va) / d if d > 0.0 else vb
        W[L + l] = va + (t2 - lo) * (vb - va) / d if d > 0.0 else vb
        W[2 * L + l] = va + (t3 - lo) * (vb - va) / d if d > 0.0 else vb


{interp_decorator}
def lanes_interp(gcl, ig, s2, s4, gb, gc):
    """G of every lane at s2 and s4 (s) into the piece ig, into gb and gc (lanes-last)."""
    for m in range(gb.shape[0]):
        c0, c1, c2 = gcl[ig, 0, m], gcl[ig, 1, m], gcl[ig, 2, m]
        gb[m] = c0 + s2 * (c1 + s2 * c2)
        gc[m] = c0 + s4 * (c1 + s4 * c2)


@njit(**LEAF)
def lanes_interp1(gcl, ig, s, ga):
    """G of every lane at s (s) into the piece ig, into ga (lanes-last), as `interp` does."""
    for m in range(ga.shape[0]):
        ga[m] = gcl[ig, 0, m] + s * (gcl[ig, 1, m] + s * gcl[ig, 2, m])


@njit(**LEAF)
def lanes_observe(t, nl, status, X, DX, AUX, nx, ptr, index, coef, ref, lim, BEST, VAL, TIM, S, HIT, OVER):
    """`peaks.observe` of every lane still OK at time t (s), from its states X, slopes DX and
    outputs AUX, into its running peaks BEST, VAL, TIM (all lanes-last), term by term in
    observe's order and with its comparisons (the same bits; the updates written as selects,
    so the loops over the lanes vectorise); OVER[l]: lane l has a bounded signal outside its
    limit. S and HIT (signals * LANES) are scratch."""
    n = ref.shape[0]
    for l in range(nl):
        OVER[l] = False
    for i in range(n):
        if ptr[i] == ptr[i + 1]:  # no terms: observe's sum is 0.0
            for l in range(nl):
                S[i * LANES + l] = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            j = index[k]
            src, col = (X, j) if j < nx else ((DX, j - nx) if j < 2 * nx else (AUX, j - 2 * nx))
            c = coef[k]
            if k == ptr[i]:  # one term: the trace's own product, bit for bit
                for l in range(nl):
                    S[i * LANES + l] = c * src[col * LANES + l]
            else:
                for l in range(nl):
                    S[i * LANES + l] = S[i * LANES + l] + c * src[col * LANES + l]
        if lim[i] < np.inf:
            for l in range(nl):
                OVER[l] = OVER[l] or not (abs(S[i * LANES + l]) <= lim[i])
    for i in range(n):
        if ref[i] == i:
            for l in range(nl):
                a, b = abs(S[i * LANES + l]), BEST[i * LANES + l]
                hit = (status[l] == OK) & ((a > b) | ((a != a) & (b == b)))  # numpy argmax: first largest, first NaN
                BEST[i * LANES + l] = a if hit else b
                HIT[i * LANES + l] = hit
        else:
            for l in range(nl):
                HIT[i * LANES + l] = False
    for i in range(n):
        r = ref[i]
        for l in range(nl):
            hit = HIT[r * LANES + l]
            VAL[i * LANES + l] = S[i * LANES + l] if hit else VAL[i * LANES + l]
            TIM[i * LANES + l] = t if hit else TIM[i * LANES + l]


@njit(**LEAF)
def peaks_lanes_last(nl, best, val, tim, BEST, VAL, TIM, into):
    """The running peaks best, val, tim (lanes, signals) into the lanes-last BEST, VAL, TIM
    (signals * LANES) if `into`, else back."""
    for i in range(best.shape[1]):
        for l in range(nl):
            if into:
                BEST[i * LANES + l], VAL[i * LANES + l], TIM[i * LANES + l] = best[l, i], val[l, i], tim[l, i]
            else:
                best[l, i], val[l, i], tim[l, i] = BEST[i * LANES + l], VAL[i * LANES + l], TIM[i * LANES + l]


{outputs}


@njit(**LEAF)
def lanes_output(t, l, ig, iw, X, G, xl, dxl, auxl, gl, el, tg, gcs, hcs, eq, wt, wv, nw, layout, params, look, ptr,
                 index, coef, ref, lim, BEST, VAL, TIM, pk, s, hit):
    """Lane l's `output` at t (s) on grid piece ig, wind interval iw, then its `observe` if
    `look` (its running peaks taken from the lanes-last BEST, VAL, TIM through pk (3 x
    signals) and put back); G's lane l left holding the system at t, as the single run's.
    True if a bounded signal left its limit."""
    lane_in(l, X, G, xl, gl)
    output(t, ig, iw, xl, dxl, auxl, tg, gcs[l], hcs[l], eq[l], wt[l, :nw[l]], wv[l, :nw[l]], layout, params, gl,
           el)
    lane_out(l, X, G, xl, gl)
    if not look:
        return False
    for i in range(pk.shape[1]):
        pk[0, i], pk[1, i], pk[2, i] = BEST[i * LANES + l], VAL[i * LANES + l], TIM[i * LANES + l]
    over = observe(t, xl, dxl, auxl, ptr, index, coef, ref, lim, pk[0], pk[1], pk[2], s, hit)
    for i in range(pk.shape[1]):
        BEST[i * LANES + l], VAL[i * LANES + l], TIM[i * LANES + l] = pk[0, i], pk[1, i], pk[2, i]
    return over


@njit(cache=True, nogil=True)
def peaks_lanes(tg, eq, wt, wv, nw, bps, layout, params, x0, t0, h, n_steps, out_every, first, ptr, index, coef,
                ref, lim, best, val, tim, x_end, status, gcs, hcs, gcl, hcl):
    """`peaks` for nl <= LANES lanes (generated_lanes module docstring), as integrate.lanes.rk4_peaks_lanes
    takes them: states x0 (nx, nl), lane l's extras eq[l], wind table wt[l, :nw[l]] (s),
    wv[l, :nw[l]] (m/s), breakpoints bps[l] (s, padded with inf), its compact tables gcs[l],
    hcs[l] (`generated.compact_tables`) and all lanes' G and H tables lanes-last gcl, hcl
    (pieces, 3, entries * LANES); best, val, tim (nl, signals), x_end (nx, nl), status (nl: OK on entry
    for the lanes to run). Returns (the number of lanes still OK, the steps taken by the lane
    loops (the others were taken lane by lane), the outputs formed by `lanes_outputs`)."""
    n, nl = x0.shape
    L = LANES
    nk = gcl.shape[2]
    X, K, W = np.zeros(n * L), np.zeros(4 * n * L), np.zeros(3 * L)
    DX, AUX = np.zeros(n * L), np.zeros(A_SIZE * L)
    WO, VO, YC, WR = np.zeros(L), np.ones(L), np.zeros(L), np.zeros(L)
    S, HIT = np.zeros(ref.shape[0] * L), np.zeros(ref.shape[0] * L, dtype=np.bool_)
    OVER, GOOD = np.zeros(L, dtype=np.bool_), np.ones(L, dtype=np.bool_)
    G3 = np.zeros((3, nk))
    xl, dxl, fail = np.empty(n), np.empty(n), np.empty(n)
    auxl, el = np.empty(A_SIZE), np.empty(eq.shape[3])
    gl, gl2 = np.empty(nk // L), np.empty(nk // L)
    s = np.empty(ref.shape[0])
    hit = np.zeros(ref.shape[0], dtype=np.bool_)
    BEST, VAL, TIM = np.empty(ref.shape[0] * L), np.empty(ref.shape[0] * L), np.empty(ref.shape[0] * L)
    pk = np.empty((3, ref.shape[0]))
    peaks_lanes_last(nl, best, val, tim, BEST, VAL, TIM, True)
    ig, iw, ib = np.empty(nl, dtype=np.int64), np.empty(nl, dtype=np.int64), np.empty(nl, dtype=np.int64)
    ig2, iw2, ib2 = np.empty(nl, dtype=np.int64), np.empty(nl, dtype=np.int64), np.empty(nl, dtype=np.int64)
    j4 = np.full(nl, -1, dtype=np.int64)  # the wind interval of each lane's last stage 4 (at t4)
    t4 = np.nan
    tau, blim, rlim = params[P_TAU], params[P_BLIM], params[P_RLIM]
    eps = 0.0
    for l in range(nl):
        ig[l], iw[l], ib[l], eps = rk4_start(tg, wt[l, :nw[l]], bps[l], t0, h)
        for i in range(n):
            X[i * L + l] = x0[i, l]
    nbp = bps.shape[1]
    n_ok = lanes_guard(nl, n, X, status, GOOD)
    ia = np.int64(0)
    n_fast = n_laned = 0
    for l in range(nl):
        if status[l] == OK and lanes_output(t0, l, ig[l], iw[l], X, G3[ia], xl, dxl, auxl, gl, el, tg, gcs, hcs,
                                            eq, wt, wv, nw, layout, params, first, ptr, index, coef, ref, lim, BEST,
                                            VAL, TIM, pk, s, hit):
            status[l] = EXCEEDED
            lane_freeze(l, X, n)
            n_ok -= 1
    NB, WLO, WHI = np.zeros(L), np.zeros(L), np.ones(L)
    WVA, WVB = np.zeros(L), np.zeros(L)
    gq = lanes_bounds(nl, status, ib, ig, iw, bps, wt, wv, NB, WLO, WHI, WVA, WVB)
    g4, t4g = np.int64(-1), np.nan  # G3[ia] holds every lane's G at t4g on piece g4 (-1: not known)
    for k in range(n_steps):
        if n_ok == 0:
            break
        ta = t0 + k * h
        tb = t0 + (k + 1) * h
        tm = 0.5 * (ta + tb)
        hh = tb - ta
        # the common step, decided without a search: every running lane on grid piece gq for
        # the whole step, no breakpoint in it, one wind interval (the searches would return
        # what each lane holds, so the same pieces, intervals and winds)
        quick = (gq >= 0 and tg[gq] <= tm and tm <= tg[gq + 1] and tg[gq + 1] > tg[gq]
                 and lanes_inside(nl, status, ta, tm, ta + 1.0 * hh, tb + eps, NB, WLO, WHI))
        fast = True
        g0 = gq
        if quick:
            lanes_winds(nl, ta, hh, W, WLO, WHI, WVA, WVB)
            t4 = np.nan
        else:
            g0 = np.int64(-1)
            for l in range(nl):  # every running lane takes the step whole, on one grid piece
                if status[l] != OK:
                    continue
                te, ib2[l], last = substep_end(ib[l], bps[l], tb, eps)
                ig2[l] = find_interval(tg, tm, ig[l])
                iw2[l] = find_interval(wt[l, :nw[l]], tm, iw[l])
                fast = fast and last and (g0 < 0 or ig2[l] == g0)
                g0 = ig2[l]
        if fast and not quick:
            for l in range(nl):
                if status[l] != OK:
                    continue
                ib[l], ig[l], iw[l] = ib2[l], ig2[l], iw2[l]
                wtl, wvl, j = wt[l, :nw[l]], wv[l, :nw[l]], iw[l]
                j1 = wind_interval(wtl, ta, j)
                # stage 1's wind is the last lockstep step's stage 4 wind when looked up at the
                # same time on the same interval (the same arguments of wind_at: the same bits)
                if not (ta == t4 and j1 == j4[l]):
                    W[l] = wind_at(wtl, wvl, j1, ta)
                W[L + l] = wind_at(wtl, wvl, wind_interval(wtl, ta + 0.5 * hh, j), ta + 0.5 * hh)
                j4[l] = wind_interval(wtl, ta + 1.0 * hh, j)
                W[2 * L + l] = wind_at(wtl, wvl, j4[l], ta + 1.0 * hh)
            t4 = ta + 1.0 * hh
        if fast:
            ga, gb, gc = G3[ia], G3[(ia + 1) % 3], G3[(ia + 2) % 3]
            lanes_interp(gcl, g0, ta + 0.5 * hh - tg[g0], ta + 1.0 * hh - tg[g0], gb, gc)
            stage1(nl, hh, X, K, W, ga, tau, blim, rlim)
            stage2(nl, hh, X, K, W, gb, tau, blim, rlim)
            stage3(nl, hh, X, K, W, gb, tau, blim, rlim)
            stage4(nl, hh, X, K, W, gc, tau, blim, rlim)
            update(nl, hh, X, K, blim, GOOD)
            for l in range(nl):  # stage 4's winds become the next step's stage 1 winds
                W[l] = W[2 * L + l]
            ia = (ia + 2) % 3
            g4, t4g = g0, ta + 1.0 * hh
            n_fast += 1
        else:  # a lane splits this step at a breakpoint: each lane by the single run's advance
            g4 = np.int64(-1)
            for l in range(nl):
                if status[l] != OK:
                    continue
                lane_in(l, X, G3[ia], xl, gl)
                st, _, _, ib[l], ig[l], iw[l] = advance(k, k + 1, t0, h, ib[l], ig[l], iw[l], eps, xl, fail, tg,
                                                        gcs[l], eq[l], wt[l, :nw[l]], wv[l, :nw[l]], bps[l],
                                                        params, gl, el, gl2)
                lane_out(l, X, G3[ia], xl, gl)
                if st != OK:
                    status[l] = NON_FINITE
                    lane_freeze(l, X, n)
                    n_ok -= 1
        if not quick:
            gq = lanes_bounds(nl, status, ib, ig, iw, bps, wt, wv, NB, WLO, WHI, WVA, WVB)
        out_now = (k + 1) % out_every == 0
        if out_now or k == n_steps - 1:  # every step since the last guard, before the outputs
            n_ok = lanes_guard(nl, n, X, status, GOOD)
        if out_now and lanes_outputs(tb, nl, status, ig, iw, X, DX, AUX, G3[ia], g4, t4g, WO, VO, YC, WR, tg, gcl,
                                     hcl, eq, wt, wv, nw, layout, tau, blim, rlim):
            n_laned += 1
            lanes_observe(tb, nl, status, X, DX, AUX, n, ptr, index, coef, ref, lim, BEST, VAL, TIM, S, HIT, OVER)
            for l in range(nl):
                if status[l] == OK and OVER[l]:
                    status[l] = EXCEEDED
                    lane_freeze(l, X, n)
                    n_ok -= 1
        elif out_now:
            for l in range(nl):
                if status[l] != OK:
                    continue
                if lanes_output(tb, l, find_interval(tg, tb, ig[l]), find_interval(wt[l, :nw[l]], tb, iw[l]), X,
                                G3[ia], xl, dxl, auxl, gl, el, tg, gcs, hcs, eq, wt, wv, nw, layout, params, True,
                                ptr, index, coef, ref, lim, BEST, VAL, TIM, pk, s, hit):
                    status[l] = EXCEEDED
                    lane_freeze(l, X, n)
                    n_ok -= 1
    peaks_lanes_last(nl, best, val, tim, BEST, VAL, TIM, False)
    for i in range(n):
        for l in range(nl):
            x_end[i, l] = X[i * L + l]
    return n_ok, n_fast, n_laned
'''

_OUTPUTS = """
@njit(**LEAF)
def lanes_outputs(t, nl, status, ig, iw, X, DX, AUX, GA, g4, t4, WO, VO, YC, WR, tg, gcl, hcl, eq, wt, wv, nw, layout,
                  tau, blim, rlim):
    \"\"\"`output` at t (s) of the running lanes together (`out_stage`, `out_aux`) when every one is
    on one grid piece there: slopes into DX, outputs into AUX (lanes-last), GA left holding G at
    t as each single run's ga. GA holds every lane's G at t4 (s) on piece g4 already (the last
    step's stage 4): when t4 is t and g4 the piece, `lanes_interp1` would compute the same
    numbers from the same arguments (the same bits), so it is skipped. False, nothing done,
    when the lanes are not on one piece (then lane by lane).\"\"\"
    jg = np.int64(-1)
    for l in range(nl):
        if status[l] != OK:
            continue
        j = find_interval(tg, t, ig[l])
        if jg >= 0 and j != jg:
            return False
        jg = j
    if jg < 0:
        return False
    s_o = t - tg[jg]
    for l in range(nl):  # each lane's nose wind and speed, as `output`
        if status[l] != OK:
            continue
        wtl = wt[l, :nw[l]]
        jw = find_interval(wtl, t, iw[l])
        WO[l] = wind_at(wtl, wv[l, :nw[l]], wind_interval(wtl, t, jw), t)
        VO[l] = eq[l, jg, 0, 0] + s_o * eq[l, jg, 1, 0]
        # the nose wind's slope (no gust penetration: station_wind_rate reads neither e nor the slopes)
        WR[l] = station_wind_rate(t, 0, jw, wtl, wv[l, :nw[l]], layout, VO, 0.0, 0.0)
    if not (jg == g4 and t == t4):
        lanes_interp1(gcl, jg, s_o, GA)
    out_stage(nl, X, DX, GA, WO, YC, tau, blim, rlim)
    out_aux(nl, s_o, jg, X, DX, AUX, GA, gcl, hcl, WO, VO, YC, WR)
    return True
"""



def lanes_source(p, idx) -> str:
    """The lanes part of pattern p's generated module ('' if `supports` is False)."""
    if not supports(p):
        return ""
    lines = []
    for st, g, wind in ((1, "GA", 0), (2, "GB", 1), (3, "GB", 1), (4, "GC", 2)):
        lines += _stage_loop(p, idx, st, g, wind)
    lines += _update_loop(p)
    lines += _output_loops(p, idx)
    return ("\n".join(lines) + "\n"
            + _DRIVER.replace("{outputs}", _OUTPUTS.strip()).replace("{stride}", str(LANE_STRIDE))
            .replace("{interp_decorator}", _decorator(p)))


def lane_tables(models, p, stacked=None, samples=None) -> tuple[np.ndarray, ...]:
    """(gcs, hcs, gcl, hcl, eqs) of `peaks_lanes` for the lanes' compiled models (one pattern
    p): each lane's compact tables stacked lane-major, G's and H's lanes-last (pieces, 3,
    entries * LANE_STRIDE; lanes beyond len(models) zero) and the lanes' extras tables
    stacked. samples: per lane, None (the tables gathered from the model's system tables) or
    the system.SystemSamples of its system (the compact tables formed from them directly,
    `system.quadratic_entries`: the same bits, without the full tables; the pattern must
    cover them, `generated.covers_samples`). stacked(name, shape) -> an array to fill, a
    different one for each name (default np.empty; montecarlo/peaks.py passes buffers it
    keeps per thread: a fresh array of some MB costs more in page faults than the copy)."""
    from simcore.integrate.generated import entry_index
    from simcore.model.system import linear_pieces, quadratic_entries

    stacked = stacked or (lambda name, shape: np.empty(shape))
    nl = len(models)
    samples = samples or [None] * nl
    s0 = samples[0]
    t, ne = (s0.t, s0.e_nodes.shape[1]) if s0 is not None else (models[0].system.t, models[0].system.eq.shape[2])
    pieces = t.size
    gj, gr, hj, hr = (np.ascontiguousarray(a) for a in (*entry_index(p.entries), *entry_index(p.hentries)))
    gcs = stacked("gcs", (nl, pieces, 3, gj.size))
    hcs = stacked("hcs", (nl, pieces, 3, hj.size))
    eqs = stacked("eqs", (nl, pieces, 2, ne))
    gcl = stacked("gcl", (pieces, 3, gj.size, LANE_STRIDE))
    hcl = stacked("hcl", (pieces, 3, hj.size, LANE_STRIDE))
    for l, (m, s) in enumerate(zip(models, samples)):
        if s is None:
            system = m.system
            gather_entries(system.gq, gj, gr, l, gcs)
            gather_entries(system.hq, hj, hr, l, hcs)
            eqs[l] = system.eq
        else:
            quadratic_entries(s.t, s.g_nodes, s.g_mids, gj, s.dense[gr], l, gcs)
            quadratic_entries(s.t, s.h_nodes, s.h_mids, hj, hr, l, hcs)
            eqs[l] = linear_pieces(s.t, s.e_nodes)
    to_lanes_last(gcs, nl, gcl)
    to_lanes_last(hcs, nl, hcl)
    return (gcs, hcs, gcl.reshape(pieces, 3, gj.size * LANE_STRIDE), hcl.reshape(pieces, 3, hj.size * LANE_STRIDE),
            eqs)


@njit(cache=True, nogil=True)
def gather_entries(q, js, rs, l, stacked):
    """The entries (js[k], rs[k]) of a table q (pieces, 3, nz, rows) into lane l of a compact
    table stacked lane-major (lanes, pieces, 3, entries): stacked[l, p, c, k] = q[p, c, js[k], rs[k]]."""
    for p in range(q.shape[0]):
        for c in range(q.shape[1]):
            for k in range(js.shape[0]):
                stacked[l, p, c, k] = q[p, c, js[k], rs[k]]


@njit(cache=True, nogil=True)
def to_lanes_last(stacked, nl, lanes):
    """The first nl lanes of a lane-major table stacked (lanes, pieces, 3, entries) lanes-last
    into lanes (pieces, 3, entries, LANE_STRIDE), the lanes beyond nl zero: one pass that
    writes `lanes` in order (a lane at a time would touch each of its cache lines 16 times)."""
    for p in range(lanes.shape[0]):
        for c in range(lanes.shape[1]):
            for k in range(lanes.shape[2]):
                for l in range(nl):
                    lanes[p, c, k, l] = stacked[l, p, c, k]
                for l in range(nl, lanes.shape[3]):
                    lanes[p, c, k, l] = 0.0


@njit(cache=True, nogil=True)
def nonzero_outside(q, outside):
    """True if a table q (pieces, 3, nz, rows) has a nonzero (or NaN) entry where `outside`
    (nz, rows) is True on some piece (`generated.covers`; no early exit, so the loop over the
    entries vectorises)."""
    m = outside.size
    flat, off = q.reshape(q.shape[0] * q.shape[1], m), outside.reshape(m)
    found = False
    for p in range(flat.shape[0]):
        for k in range(m):
            found = found | ((flat[p, k] != 0.0) & off[k])
    return found
