"""Run many dispersed runs: the core kernel on per-run arrays, peaks per run and case.

The kernel (simcore.integrate) is the same compiled function for every run (different
tables and winds are just different arrays) and releases the GIL, so `threads > 1` runs
several runs at once in one process. A run whose traces are not kept runs peaks-only
(simcore/montecarlo/peaks.py: no output arrays, no traces) in every case that allows it,
with LANES > 1 that many runs of a thread's share at a time in lockstep (`lanes_peaks`:
the generated lanes kernel, simcore/integrate/generated_lanes.py, vectorised over the runs);
kept runs, and runs that fail there, take the full path (traces, then peaks), which also
words the failure. A run whose integration fails is recorded with its reason; it does not
stop the batch.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from simcore.analysis.loads import Loads
from simcore.analysis.peaks import peaks
from simcore.integrate import generated
from simcore.integrate.generated_lanes import LANE_STRIDE, supports
from simcore.integrate.lanes import rk4_peaks_lanes
from simcore.integrate.peaks import rk4_peaks
from simcore.integrate.rk4 import rk4_integrate
from simcore.integrate.run import SimulationError
from simcore.model.compile import CompiledModel
from simcore.montecarlo.dispersion import dispersed_model, draw, draws, parameter_names
from simcore.montecarlo.peaks import SignalMap, case_peaks, lanes_peaks, signal_map
from simcore.montecarlo.study import Study
from simcore.run import simulate_case
from simcore.traces import CaseTrace


@dataclass
class BatchResult:
    """Per-run results of a batch, arrays indexed like `run_ids`.

    params: (runs, parameters) drawn values (names: parameter_names); failed: bool;
    reasons: '' or the failure message; peaks[case][signal] = (values, times s);
    traces[run_id][case] = (time s, {signal: values}) for the study's keep_traces runs;
    kernel_cache: the Numba cache hits and misses (compilations) of the RK4 kernels while the
    batch ran (`kernel_cache_stats`).
    """

    run_ids: np.ndarray
    param_names: list[str]
    params: np.ndarray
    failed: np.ndarray
    reasons: list[str]
    peaks: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]
    units: dict[str, str]
    traces: dict[int, dict[str, tuple[np.ndarray, dict[str, np.ndarray]]]] = field(default_factory=dict)
    wall_s: float = 0.0
    kernel_cache: dict[str, int] = field(default_factory=dict)


def base_models(study: Study) -> dict[str, CompiledModel]:
    """The undispersed compiled model of each case of the study, its system grid refined to the
    study's grid_tolerance (the dispersed runs' tables are built on that grid)."""
    return {c: study.scenario.compile(c, study.grid_tolerance) for c in study.cases}


def run_case(study: Study, base: CompiledModel, values: dict[str, float]) -> tuple[CaseTrace, Loads | None]:
    """The traces (with the loads signals when the vehicle has a [beam]) and loads of one case of one run."""
    return simulate_case(study.scenario, dispersed_model(base, study, values))


def signal_maps(study: Study, models: dict[str, CompiledModel]) -> dict[str, SignalMap]:
    """The peaks-only plan of each case (`peaks.signal_map`), kept for the last MAPS_KEPT base models."""
    out = {}
    for case, base in models.items():
        hit = _MAPS.pop(id(base), None)
        if hit is None or hit[0] is not base:
            hit = (base, signal_map(study.scenario, base))
        _MAPS[id(base)] = hit  # the most recent last
        while len(_MAPS) > MAPS_KEPT:
            del _MAPS[next(iter(_MAPS))]
        out[case] = hit[1]
    return out


MAPS_KEPT = 16
LANES = LANE_STRIDE
"""Peaks-only runs of a thread's share integrated together per kernel call (`lanes_peaks`):
16 lanes of the generated lanes kernel (integrate/generated_lanes.py), which
tools/bench_montecarlo.py measures against single runs (docs/performance.md)."""
GENERIC_LANES = 1
"""The same with SIMCORE_KERNELS=generic: 1, each run alone (the generic lockstep kernel,
integrate/lanes.py, ran slower per run than single runs: docs/performance.md)."""
LANES_ENV = "SIMCORE_LANES"
"""Environment variable: the runs per lanes call (1 .. LANE_STRIDE; default LANES), e.g. 1 to
run every peaks-only run alone (inherited by Dask workers started after it is set)."""


def lanes_per_group() -> int:
    """Peaks-only runs per lanes call: GENERIC_LANES with SIMCORE_KERNELS=generic, else
    $SIMCORE_LANES or LANES; ValueError naming the variable if it is not 1 .. LANE_STRIDE."""
    if generated.mode() == "generic":
        return GENERIC_LANES
    text = os.environ.get(LANES_ENV, "").strip()
    if not text:
        return LANES
    try:
        n = int(text)
    except ValueError:
        n = 0
    if not 1 <= n <= LANE_STRIDE:
        raise ValueError(f"environment variable {LANES_ENV}={text!r}: expected a whole number from 1 to {LANE_STRIDE}")
    return n


_MAPS: dict[int, tuple[CompiledModel, SignalMap]] = {}


def run_one(study: Study, models: dict[str, CompiledModel], run_id: int, keep: bool = False,
            values: dict[str, float] | None = None, maps: dict[str, SignalMap] | None = None,
            known: dict | None = None):
    """(values, {case: peaks}, traces or None, failure reason or '') of one run (`values`: its
    dispersed values when already drawn, else drawn here; `maps`: the cases' peaks-only plans,
    None for the full path everywhere; `known`: {case: peaks-only result} found already, None
    there sending that case to the full path)."""
    values = draw(study, run_id) if values is None else values
    out, traces, shared = {}, {}, {}  # shared: the run's wind, formed once for its cases
    try:
        for case, base in models.items():
            if known is not None and case in known:
                model, found = None, known[case]
            else:
                model = dispersed_model(base, study, values, shared)
                found = None if keep or maps is None else case_peaks(study.scenario, model, maps[case])
            if found is None:
                model = model or dispersed_model(base, study, values, shared)
                tr, _ = simulate_case(study.scenario, model)
                found = peaks(tr)
                if keep:
                    traces[case] = (tr.time_s, {n: s.values for n, s in tr.signals.items()})
            out[case] = found
    except SimulationError as exc:
        return values, {}, None, str(exc)
    return values, out, (traces if keep else None), ""


def run_group(study: Study, models: dict[str, CompiledModel], run_ids: list[int], values: list[dict[str, float]],
              maps: dict[str, SignalMap]) -> list:
    """`run_one` of each of a group of peaks-only runs (not kept), every case's peaks found for
    the whole group at once by `lanes_peaks` first."""
    known: list[dict] = [{} for _ in run_ids]
    shared: list[dict] = [{} for _ in run_ids]  # each run's wind, formed once for its cases
    for case, base in models.items():
        pattern = None if generated.mode() == "generic" else generated.cached_pattern(base)  # the case's
        found = lanes_peaks(study.scenario, [dispersed_model(base, study, v, sh) for v, sh in zip(values, shared)],
                            maps[case], pattern)
        for k, f in zip(known, found):
            k[case] = f
    return [run_one(study, models, r, False, v, maps, k) for r, v, k in zip(run_ids, values, known)]


def run_batch(study: Study, run_ids, models: dict[str, CompiledModel] | None = None, threads: int = 1,
              peaks_only: bool = True) -> BatchResult:
    """Run `run_ids` of the study (threads: runs integrated at once in this process;
    peaks_only False: every run on the full path, traces then peaks)."""
    start = time.perf_counter()
    cache_before = kernel_cache_stats()
    models = models or base_models(study)
    maps = signal_maps(study, models) if peaks_only else None
    run_ids = np.asarray(list(run_ids), dtype=np.int64)
    keep = set(study.keep_traces)
    drawn = draws(study, run_ids.tolist()) if run_ids.size else []
    # peaks-only runs in groups of `lanes_per_group` (a group's runs in lockstep), the others one by one
    lanes = lanes_per_group()
    free = [i for i in range(run_ids.size) if maps is not None and int(run_ids[i]) not in keep] if lanes > 1 else []
    tasks = [free[a:a + lanes] for a in range(0, len(free), lanes)]
    tasks += [[i] for i in sorted(set(range(run_ids.size)) - set(free))]
    job = lambda g: (run_group(study, models, [int(run_ids[i]) for i in g], [drawn[i] for i in g], maps)  # noqa: E731
                     if len(g) > 1 else [run_one(study, models, int(run_ids[g[0]]), int(run_ids[g[0]]) in keep,
                                                 drawn[g[0]], maps)])
    if threads > 1:
        with ThreadPoolExecutor(max_workers=threads) as pool:
            done = list(pool.map(job, tasks))
    else:
        done = [job(g) for g in tasks]
    results = [None] * run_ids.size
    for g, res in zip(tasks, done):
        for i, r in zip(g, res):
            results[i] = r
    names = parameter_names(study)
    params = np.array([[vals[n] for n in names] for vals, _, _, _ in results]).reshape(len(results), len(names))
    failed = np.array([bool(reason) for *_, reason in results])
    signals = _signal_names(results, models)
    pk: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    units: dict[str, str] = {}
    for case, names_c in signals.items():
        pk[case] = {}
        for s in names_c:
            v = np.full(len(results), np.nan)
            t = np.full(len(results), np.nan)
            for i, (_, per_case, _, reason) in enumerate(results):
                if not reason:
                    p = per_case[case][s]
                    v[i], t[i] = p.value, p.time_s
                    units[s] = p.units
            pk[case][s] = (v, t)
    traces = {int(r): tr for r, (_, _, tr, _) in zip(run_ids, results) if tr is not None}
    return BatchResult(run_ids, names, params, failed, [r for *_, r in results], pk, units, traces,
                       time.perf_counter() - start,
                       {k: v - cache_before[k] for k, v in kernel_cache_stats().items()})


def _signal_names(results, models) -> dict[str, list[str]]:
    for _, per_case, _, reason in results:
        if not reason:
            return {case: list(per_case[case]) for case in models}
    return {case: [] for case in models}


def kernel_cache_stats() -> dict[str, int]:
    """Numba cache hits/misses of the RK4 kernels (full and peaks-only, generic and generated) in
    this process so far (misses > 0: one was compiled here); a batch records those of its own
    time (BatchResult.kernel_cache: loads and compilations while it ran, in any thread)."""
    stats = [k.stats for k in (rk4_integrate, rk4_peaks, rk4_peaks_lanes)] + generated.dispatcher_stats()
    return {"cache_hits": int(sum(sum(st.cache_hits.values()) for st in stats)),
            "cache_misses": int(sum(sum(st.cache_misses.values()) for st in stats))}


def prepare_kernels(study: Study, say=None) -> int:
    """Compile (or load) the generated peaks-only kernels of each case pattern of the study in
    this process before its runs (integrate/generated.py: the single-run kernel, and with
    lanes (`lanes_per_group` > 1) the lanes kernel where the pattern has one), so that workers and threads load
    them from Numba's cache; `say(text)` is told before each compilation. Returns how many
    compiled."""
    if generated.mode() == "generic":
        return 0
    compiled = 0
    for case, model in base_models(study).items():
        p = generated.cached_pattern(model)
        for kernel, what in (("peaks", "peaks-only kernel"), ("peaks_lanes", "lanes kernel")):
            if kernel == "peaks_lanes" and (lanes_per_group() < 2 or not supports(p)):
                continue
            if generated.is_ready(p, kernel):
                continue
            if say is not None:
                say(f"compiling the {what} of case {case} (once per case pattern) ...")
            try:
                compiled += generated.prepare(model, kernel)
            except (OSError, ImportError) as exc:  # the runs take the generic kernel (`generated.choose`)
                if say is not None:
                    say(f"the generated kernels are not available ({exc}): the generic kernels run")
                return compiled
    return compiled
