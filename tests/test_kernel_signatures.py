"""Cold compile time: the system builder and the RK4 stepper compile each helper once.

A helper called with the literal 0 as an index, or with a strided (non-contiguous) array,
gets a second compiled version beside the int64 / contiguous one, which costs cold compile
time (docs/implementation.md, Numba). After compiling and running a case, no helper on that
path may hold a signature with a literal argument or a non-contiguous array.
"""

from __future__ import annotations

from numba.core import ir
from numba.core.compiler import run_frontend
from numba.core.registry import cpu_target
from numba.core.typed_passes import type_inference_stage
import simcore
from simcore.integrate import rk4
from simcore.integrate.run import simulate
from simcore.model import system


def _type_calls(top, sig, seen):
    """Type `top` for `sig` from its source (no lowering, not from the cache), and so every
    compiled function it calls, recursively: each callee's signatures as the run path
    types them end up in the callee's dispatcher."""
    func_ir = run_frontend(top.py_func)
    typemap, _, calltypes, _ = type_inference_stage(cpu_target.typing_context, cpu_target.target_context, func_ir,
                                                    tuple(sig), None)
    for call, csig in calltypes.items():
        fn = typemap.get(call.func.name) if isinstance(call, ir.Expr) and call.op == "call" else None
        callee = getattr(fn, "dispatcher", None)
        if callee is not None and (callee, csig.args) not in seen:
            seen.add((callee, csig.args))
            _type_calls(callee, csig.args, seen)
    return seen


def _one_version_each(tops) -> set[str]:
    """Type every kernel of `tops` as compiled, and assert that each helper it reaches holds one
    signature without a literal or a non-contiguous array; the names of the helpers reached.
    Every version the typing asks for counts (compiled, or loaded from the cache), including
    those tried on the way, such as a literal first value of a loop variable."""
    seen = set()
    for top in tops:
        _type_calls(top, top.signatures[0], seen)
    for callee in {c for c, _ in seen}:
        name = callee.py_func.__qualname__
        assert len(callee.signatures) == 1, f"{name} is compiled for {[str(s) for s in callee.signatures]}"
        assert "Literal" not in str(callee.signatures[0]) and "'A'" not in str(callee.signatures[0]), name
    return {c.py_func.__qualname__ for c, _ in seen}


def test_run_path_compiles_one_version_per_helper():
    sc = simcore.load("sp106_maxq_gust")
    model = sc.compile("elastic_slosh")
    simulate(model.replace(t1=model.t0 + 0.02), sc.integrator, sc.output_rate_hz)
    names = _one_version_each((system._system_kernel, rk4.rk4_integrate))
    for name in ("find_interval", "wind_interval", "system_at", "stage_winds", "outputs", "rk4_step", "derivatives"):
        assert name in names, f"{name} is not on the run path"
    # the builder's helpers called from Python (build_system on the step grid passes every
    # other sample of the refinement: a strided view unless made contiguous)
    for f in (system._row_sources, system._quadratic_fill):
        assert len(f.signatures) == 1 and "'A'" not in str(f.signatures[0]), (f.py_func.__name__, f.signatures)


def test_lanes_path_compiles_one_version_per_helper():
    """The lockstep kernel (integrate/lanes.py) shares the single run's helpers (stage_winds,
    find_interval, rk4_start, substep_end, observe, actuator, limit_actuator): with the run
    path above, still one version each."""
    from simcore.integrate.lanes import rk4_peaks_lanes
    from simcore.montecarlo.peaks import lanes_peaks, signal_map

    sc = simcore.load("sp106_maxq_gust")
    model = sc.compile("elastic_slosh").replace(t1=sc.t_start_s + 0.02)
    simulate(model, sc.integrator, sc.output_rate_hz)
    other = model.replace(x0=model.x0 + 1e-3)
    found = lanes_peaks(sc, [model, other], signal_map(sc, model))
    assert all(f is not None for f in found)
    names = _one_version_each((system._system_kernel, rk4.rk4_integrate, rk4_peaks_lanes))
    for name in ("load_piece", "lanes_system_at", "lanes_stage", "lanes_substep", "lanes_step", "lanes_outputs",
                 "stage_winds", "substep_end", "observe", "actuator", "limit_actuator", "station_wind_rate"):
        assert name in names, f"{name} is not on the lanes path"
