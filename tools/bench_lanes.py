"""Benchmark: lockstep lanes against single runs, side by side in one process.

N dispersed runs of scenarios/sp106_maxq_montecarlo.toml, one case (elastic_slosh unless
--case), their tables prebuilt: the kernel only, every run alone through the generic
`integrate.peaks.rk4_peaks` and the generated `peaks` of the case's pattern, against groups
of L lanes through the generic `rk4_peaks_lanes` (simcore/integrate/lanes.py; the stacking
of the tables timed apart) for each lane count of --lanes, and groups of 16 through the
generated `peaks_lanes` (simcore/integrate/generated_lanes.py), alternated `--repeat` times,
best of each; then the peaks-only `run_batch` rate (each run's coefficient and system tables
built, then its kernel) with batch.LANES set to each of --batch-lanes (1: every run alone),
same runs, same threads, alternated, best of each.
The machine may be shared: compare the ratios, not the absolute figures.

Usage: python tools/bench_lanes.py [--runs 32] [--lanes 8,16,32] [--batch-lanes 1,8,16] [--batch-runs 64]
                                  [--case elastic_slosh] [--repeat 3] [--threads 2]
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from simcore.integrate import generated, generated_lanes  # noqa: E402
from simcore.integrate.lanes import lane_breakpoints, rk4_peaks_lanes  # noqa: E402
from simcore.integrate.peaks import rk4_peaks  # noqa: E402
from simcore.integrate.run import output_grid  # noqa: E402
from simcore.montecarlo import batch  # noqa: E402
from simcore.montecarlo.batch import base_models, run_batch, signal_maps  # noqa: E402
from simcore.montecarlo.dispersion import dispersed_model, draws  # noqa: E402
from simcore.montecarlo.peaks import _stacked  # noqa: E402
from simcore.montecarlo.study import load_study  # noqa: E402

STUDY = ROOT / "simcore" / "bundled" / "scenarios" / "sp106_maxq_montecarlo.toml"


def single_args(scenario, m, smap):
    n_out, every, _ = output_grid(m, scenario.integrator, scenario.output_rate_hz)
    n = len(smap.names)
    x = np.array(m.x0, dtype=float)
    return (*m.system.kernel_arrays(), m.wind_t, m.wind_v, m.kernel_breakpoints, m.layout, m.params, x, m.t0,
            scenario.integrator.step_s, (n_out - 1) * every, every, True, smap.ptr, smap.index, smap.coef, smap.ref,
            smap.lim, np.full(n, -1.0), np.full(n, np.nan), np.full(n, np.nan), np.empty_like(x), np.empty_like(x))


def lanes_args(scenario, ms, smap):
    n_out, every, _ = output_grid(ms[0], scenario.integrator, scenario.output_rate_hz)
    arrays = [m.system.kernel_arrays() for m in ms]
    gq, hq, eq = (np.stack([a[k] for a in arrays]) for k in (1, 2, 3))
    nl, n = len(ms), len(smap.names)
    nw = np.array([m.wind_t.size for m in ms], dtype=np.int64)
    wt, wv = np.zeros((nl, nw.max())), np.zeros((nl, nw.max()))
    for l, m in enumerate(ms):
        wt[l, :nw[l]], wv[l, :nw[l]] = m.wind_t, m.wind_v
    bps = lane_breakpoints([m.kernel_breakpoints for m in ms])
    x = np.ascontiguousarray(np.stack([m.x0 for m in ms], axis=-1), dtype=float)
    return (arrays[0][0], gq, hq, eq, arrays[0][4], wt, wv, nw, bps, ms[0].layout, ms[0].params, x, ms[0].t0,
            scenario.integrator.step_s, (n_out - 1) * every, every, True, smap.ptr, smap.index, smap.coef, smap.ref,
            smap.lim, np.full((nl, n), -1.0), np.full((nl, n), np.nan), np.full((nl, n), np.nan), np.empty_like(x),
            np.zeros(nl, dtype=np.int64))


def generated_lanes_args(scenario, ms, smap, p):
    """The arguments of the generated `peaks_lanes` for the runs ms (as montecarlo.peaks.lanes_group)."""
    g = lanes_args(scenario, ms, smap)
    gcs, hcs, gcl, hcl, eqs = generated_lanes.lane_tables(ms, p)
    tg, wt, wv, nw, bps, layout, params = g[0], g[5], g[6], g[7], g[8], g[9], g[10]
    return (tg, eqs, wt, wv, nw, bps, layout, params, *g[11:], gcs, hcs, gcl, hcl)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=32)
    ap.add_argument("--lanes", default="8,16,32")
    ap.add_argument("--batch-lanes", default="1,8,16")  # the generated lanes kernel takes at most 16
    ap.add_argument("--case", default="elastic_slosh")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--batch-runs", type=int, default=64)
    args = ap.parse_args()
    lane_counts = [int(v) for v in args.lanes.split(",")]
    study = load_study(STUDY)
    study = replace(study, cases=(args.case,), keep_traces=())
    models = base_models(study)
    base = models[args.case]
    smap = signal_maps(study, models)[args.case]
    ms = [dispersed_model(base, study, v) for v in draws(study, range(args.runs))]
    for m in ms:
        m.system  # noqa: B018 - tables prebuilt: the kernel alone is timed
    singles = [single_args(study.scenario, m, smap) for m in ms]
    stacked, stack_s = {}, {}
    for nl in lane_counts:
        stacked[nl] = [lanes_args(study.scenario, ms[i:i + nl], smap) for i in range(0, len(ms) - nl + 1, nl)]
        tables = [m.system.kernel_arrays() for m in ms[:nl]]
        t = time.perf_counter()
        for _ in range(2):  # the second into the first's buffers, as the batch does (montecarlo.peaks._stacked)
            for k in (1, 2, 3):
                _stacked([a[k] for a in tables])
        t1 = time.perf_counter()
        for k in (1, 2, 3):
            _stacked([a[k] for a in tables])
        stack_s[nl] = (time.perf_counter() - t1) / nl
    p = generated.cached_pattern(ms[0])
    mod = generated.kernels(p)
    gen_singles = [(*a, *generated.compact_tables(m.system, p)) for a, m in zip(singles, ms)]
    stride = generated_lanes.LANE_STRIDE
    gen_groups = [generated_lanes_args(study.scenario, ms[i:i + stride], smap, p)
                  for i in range(0, len(ms) - stride + 1, stride)]
    rk4_peaks(*singles[0])
    mod.peaks(*gen_singles[0])
    for groups in stacked.values():
        rk4_peaks_lanes(*groups[0])  # compiled / loaded from the cache before timing
    for a in gen_groups:
        mod.peaks_lanes(*a)
    best_single, best = np.inf, {nl: np.inf for nl in lane_counts}
    best_gen_single, best_gen = np.inf, np.inf
    for _ in range(args.repeat):
        t = time.perf_counter()
        for a in singles:
            rk4_peaks(*a)
        best_single = min(best_single, (time.perf_counter() - t) / len(ms))
        t = time.perf_counter()
        for a in gen_singles:
            mod.peaks(*a)
        best_gen_single = min(best_gen_single, (time.perf_counter() - t) / len(ms))
        t = time.perf_counter()
        for a in gen_groups:
            a[-5][:] = 0  # every lane OK again
            mod.peaks_lanes(*a)
        best_gen = min(best_gen, (time.perf_counter() - t) / (stride * max(1, len(gen_groups))))
        for nl, groups in stacked.items():
            t = time.perf_counter()
            for a in groups:
                a[-1][:] = 0  # every lane OK again
                rk4_peaks_lanes(*a)
            best[nl] = min(best[nl], (time.perf_counter() - t) / (nl * len(groups)))
    print(f"kernel, {args.case}, {args.runs} runs, tables prebuilt (best of {args.repeat}):")
    print(f"  generic single run      {best_single * 1e3:7.3f} ms/run")
    for nl in lane_counts:
        print(f"  generic, {nl:2d} lanes       {best[nl] * 1e3:7.3f} ms/run   single/lanes {best_single / best[nl]:.2f}   "
              f"(stacking the tables, buffers reused: {stack_s[nl] * 1e3:.2f} ms/run, not included)")
    print(f"  generated single run    {best_gen_single * 1e3:7.3f} ms/run   generic/generated {best_single / best_gen_single:.2f}")
    print(f"  generated, {stride} lanes     {best_gen * 1e3:7.3f} ms/run   generated single/lanes "
          f"{best_gen_single / best_gen:.2f}   ({len(gen_groups)} calls of {stride} runs; lane tables not included)")

    ids = range(args.batch_runs)
    lanes_default = batch.LANES
    rates = {}
    counts = [int(v) for v in args.batch_lanes.split(",")]
    run_batch(study, range(2), models, threads=args.threads)
    for _ in range(args.repeat):
        for nl in counts:
            batch.LANES = nl
            t = time.perf_counter()
            run_batch(study, ids, models, threads=args.threads)
            rates[nl] = max(rates.get(nl, 0.0), args.batch_runs / (time.perf_counter() - t))
    batch.LANES = lanes_default
    print(f"run_batch peaks-only, {args.case}, {args.batch_runs} runs, {args.threads} threads, tables built per run "
          f"(best of {args.repeat}; batch.LANES = {lanes_default}):")
    for nl in counts:
        print(f"  LANES = {nl:2d}   {rates[nl]:7.1f} runs/s   ratio to LANES = 1: {rates[nl] / rates[counts[0]]:.2f}")


if __name__ == "__main__":
    main()
