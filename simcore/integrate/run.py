"""Run one compiled case through a stepper and collect the raw trace (states, derivatives, aux).

`simulate` is the single Python entry to the kernels; a failed integration raises
`SimulationError` naming the time, the step and the largest state components. A window
or output interval that the fixed step cannot tile exactly raises `StepGridError` before
anything runs (RK4 never changes its step to fit).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from simcore import jit_cache
from simcore.integrate import generated
from simcore.integrate.common import OK, SINGULAR_MASS, STATUS_TEXT
from simcore.integrate.dopri5 import dopri5_integrate
from simcore.integrate.rk4 import rk4_integrate
from simcore.model.compile import CompiledModel
from simcore.model.layout import A_SIZE


class Integrator(Protocol):
    """What the steppers need to know (the scenario's [integrator] table provides it):
    method "rk4" or "dopri5", step_s (s; DOPRI5's first step), rtol, atol, max_steps."""

    method: str
    step_s: float
    rtol: float
    atol: float
    max_steps: int


CHUNK_STEPS = 1_000_000  # RK4 steps per kernel call on long runs (progress between calls)


class SimulationError(RuntimeError):
    """The integration stopped: blow-up, singular mass matrix or step-size failure."""


class StepGridError(ValueError):
    """The window is not a whole number of output intervals, or (RK4) the output interval
    or the window is not a whole number of steps."""


GRID_RTOL = 1e-9  # relative tolerance of "a whole number of steps / intervals"


@dataclass(frozen=True)
class RawTrace:
    """Kernel output on the output grid: t (s), x / dx (states and derivatives, SI), aux (layout.A_*)."""

    model: CompiledModel
    t: np.ndarray
    x: np.ndarray
    dx: np.ndarray
    aux: np.ndarray
    steps: int
    wall_s: float
    rejected: int = 0  # DOPRI5: rejected trial steps (steps counts the accepted ones); RK4: 0
    nfev: int = 0  # right-hand-side evaluations, as scipy's nfev (0: not known, e.g. an old run file)


def _whole(ratio: float) -> int | None:
    """round(ratio) if ratio is a whole number >= 1 within GRID_RTOL relative, else None."""
    n = round(ratio)
    return n if n >= 1 and abs(ratio - n) <= GRID_RTOL * abs(ratio) else None


def check_grid(model: CompiledModel, integ: Integrator, rate_hz: float) -> None:
    """Raise StepGridError unless the output interval 1/rate_hz tiles the window exactly and,
    for RK4, the step tiles the output interval (hence the window) exactly."""
    t0, t1 = model.t0, model.t1
    window = t1 - t0
    dt_out = 1.0 / rate_hz
    where = f"case {model.case}: "
    if integ.method == "rk4":
        h = integ.step_s
        ratio = dt_out / h
        if _whole(ratio) is None:
            lo, hi = max(1, int(np.floor(ratio))), int(np.floor(ratio)) + 1
            raise StepGridError(
                f"{where}the output interval {dt_out:.10g} s ({rate_hz:.10g} Hz) is not a whole number of RK4 steps "
                f"of {h:.10g} s ({ratio:.10g} steps); nearest valid output rates: {1.0 / (hi * h):.10g} Hz or "
                f"{1.0 / (lo * h):.10g} Hz")
        steps = window / h
        if _whole(steps) is None:
            what = f"is not a whole number of RK4 steps of {h:.10g} s ({steps:.10g} steps)"
        else:
            what = (f"is {round(steps)} RK4 steps of {h:.10g} s but not a whole number of output intervals "
                    f"of {dt_out:.10g} s ({window / dt_out:.10g} intervals)")
    else:
        what = f"is not a whole number of output intervals of {dt_out:.10g} s ({window / dt_out:.10g} intervals)"
    n = window / dt_out
    if _whole(n) is None:
        k = int(np.floor(n))
        ends = " or ".join(f"{t0 + j * dt_out:.10g} s" for j in (k, k + 1) if j >= 1)
        raise StepGridError(f"{where}the window {t0:.10g}..{t1:.10g} s ({window:.10g} s) {what}; "
                            f"nearest valid end times: {ends}")


def output_grid(model: CompiledModel, integ: Integrator, rate_hz: float) -> tuple[int, int, float]:
    """(number of outputs, steps per output for rk4, output interval s)."""
    dt_out = 1.0 / rate_hz
    n_out = int(round((model.t1 - model.t0) / dt_out)) + 1
    every = max(1, int(round(dt_out / integ.step_s)))
    return n_out, every, dt_out


def simulate(model: CompiledModel, integ: Integrator, rate_hz: float, x0: np.ndarray | None = None,
             progress: Callable[[float, float], None] | None = None) -> RawTrace:
    """Integrate `model` over its window with `integ`, sampling at `rate_hz` (Hz).

    RK4 runs at exactly integ.step_s: StepGridError if the window or the output interval
    is not a whole number of steps (or the window not a whole number of output intervals).
    A long RK4 run is integrated in pieces of about CHUNK_STEPS steps, each ending on an
    output, and `progress(fraction done, seconds so far)` is called after each piece.
    """
    check_grid(model, integ, rate_hz)
    jit_cache.ensure_consistent_once()  # before the first kernel call loads Numba's cache
    n_out, every, dt_out = output_grid(model, integ, rate_hz)
    nx = model.n_states
    out_t = np.zeros(n_out)
    out_x = np.zeros((n_out, nx))
    out_dx = np.zeros((n_out, nx))
    out_aux = np.zeros((n_out, A_SIZE))
    fail_x = np.zeros(nx)
    x0 = model.x0 if x0 is None else np.asarray(x0, dtype=float)
    system = model.system
    if not np.isnan(system.singular_at):
        raise SimulationError(f"case {model.case}: at t = {system.singular_at:.6g} s {STATUS_TEXT[SINGULAR_MASS]}")
    # RK4 steps on the system grid's nodes too (its kinks on step boundaries: order 4);
    # DOPRI5 only on the coefficient nodes and the wind's kinks (it looks the grid up per stage)
    bps = model.kernel_breakpoints if integ.method == "rk4" else model.breakpoints
    args = (*system.kernel_arrays(), model.wind_t, model.wind_v, bps, model.layout, model.params, x0)
    start = time.perf_counter()
    rejected = 0
    if integ.method == "rk4":
        status, step, t_fail, calls = _rk4_in_pieces(args, model.t0, integ.step_s, n_out, every, out_t, out_x, out_dx,
                                                     out_aux, fail_x, progress, start, generated.choose(model, "integrate"))
        nfev = rk4_evaluations(bps, model.t0, model.t1, integ.step_s, n_out, calls)
    else:
        status, step, rejected, t_fail, nfev = dopri5_integrate(*args, model.t0, dt_out, n_out, integ.step_s,
                                                                integ.rtol, integ.atol, integ.max_steps, out_t, out_x,
                                                                out_dx, out_aux, fail_x)
    wall = time.perf_counter() - start
    if status != OK:
        biggest = np.argsort(-np.abs(np.nan_to_num(fail_x, nan=np.inf)))[:3]
        state = ", ".join(f"{model.state_names[i]} = {fail_x[i]:.4g}" for i in biggest)
        raise SimulationError(
            f"case {model.case}: integration stopped at t = {t_fail:.6g} s (step {step}, {integ.method}, "
            f"step size {integ.step_s:g} s): {STATUS_TEXT[status]}; last finite state: {state}")
    return RawTrace(model, out_t, out_x, out_dx, out_aux, int(step), wall, int(rejected), int(nfev))


def rk4_evaluations(bps: np.ndarray, t0: float, t1: float, h: float, n_out: int, calls: int = 1) -> int:
    """Right-hand-side evaluations of a complete RK4 run from t0 to t1 (s) at step h (s): 4 per
    step and 4 more per breakpoint strictly inside a step (it splits the step in two), 1 per
    output, and 1 more per extra kernel call (each starts by storing its first output again)."""
    inside = bps[(bps > t0 + 1e-9 * h) & (bps < t1 - 1e-9 * h)]
    off_grid = np.abs((inside - t0) / h - np.round((inside - t0) / h)) > 1e-9
    return 4 * (round((t1 - t0) / h) + int(off_grid.sum())) + n_out + calls - 1


def _rk4_in_pieces(args, t0, h, n_out, every, out_t, out_x, out_dx, out_aux, fail_x, progress, start, gen=None):
    """RK4 over outputs 0..n_out-1 in kernel calls of about CHUNK_STEPS steps (one call for a
    short run). A piece starts from the state at its first output, which the previous piece
    stored, so the steps and outputs are those of a single call. gen: (module, compact tables,
    pattern) of the generated kernel (integrate/generated.py, equal to the generic one bit
    for bit) or None. Returns (status, steps, time s, kernel calls)."""
    per_piece = max(1, CHUNK_STEPS // every)  # output intervals per call
    *fixed, x0 = args
    if gen is None:
        kernel = rk4_integrate
    else:
        def kernel(*a):
            return gen[0].integrate(*a, *gen[1])
    a, done, calls = 0, 0, 0
    while a < n_out - 1:
        calls += 1
        b = min(n_out - 1, a + per_piece)
        x_start = x0 if a == 0 else out_x[a].copy()
        status, step, t_fail = kernel(*fixed, x_start, t0 + a * every * h, h, (b - a) * every, every,
                                             out_t[a:b + 1], out_x[a:b + 1], out_dx[a:b + 1], out_aux[a:b + 1], fail_x)
        if status != OK:
            return status, done + step, t_fail, calls
        if gen is not None:
            generated.mark_ready(gen[2], "integrate")
        done += step
        a = b
        if progress is not None and b < n_out - 1:
            progress(b / (n_out - 1), time.perf_counter() - start)
    return OK, done, t0 + done * h, calls
