"""Benchmark: Monte Carlo runs per second of scenarios/sp106_maxq_montecarlo.toml against targets.

Side by side in this process, the same run ids each time (each run: dispersions drawn, the
coefficient table, system tables and wind rebuilt, 20 s integrated, peaks of every summary
signal), none of them keeping traces:
  * the old path, serial: every run through traces (`run_batch(..., peaks_only=False)`),
    case elastic_slosh;
  * the peaks-only batch (simcore/montecarlo/peaks.py) on all cores' threads, elastic_slosh;
  * the four-case study (each run = rigid, rigid_slosh, elastic, elastic_slosh), peaks-only
    batch on all cores' threads;
  * the peaks-only batch and the four-case study with the generated lanes kernel (the
    default, simcore/integrate/generated_lanes.py), the generated single-run kernel (LANES = 1,
    simcore/integrate/generated.py) and the generic single-run kernel, alternately;
  * a Dask LocalCluster (one worker per core: threads of this process, the default, and
    worker processes, `--processes`; start-up and the results file included) against the
    local peaks-only batch of the same runs measured just before it, elastic_slosh.
Also the first peaks-only run in a fresh process, with an empty Numba cache (the kernel's
compilation) and with the cache (its load): the batch pays it once, before the hot path.
Every figure is printed beside its target with "met" or "NOT met", and with the CPU time
per run of this process (all threads) and the rate that would give on idle cores
(cores / CPU per run): on a shared machine the wall-clock rates fall with the load.

Usage: python tools/bench_montecarlo.py [--runs 2000] [--serial-runs N]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from simcore.integrate import generated  # noqa: E402
from simcore.montecarlo import batch as batch_module  # noqa: E402
from simcore.montecarlo.batch import base_models, prepare_kernels, run_batch  # noqa: E402
from simcore.montecarlo.execute import run_study  # noqa: E402
from simcore.montecarlo.study import load_study  # noqa: E402

TARGET_PEAKS_RATE = 600.0  # runs/s, elastic_slosh, peaks-only batch on 2 threads
TARGET_STUDY_RATE = 150.0  # runs/s of the four-case study
TARGET_DASK_RATIO = 1.3  # Dask LocalCluster wall (start-up included) / local batch wall
AB_RUNS = 300  # runs per round of the generated / generic comparison
ALL_CASES = 'cases = ["rigid", "rigid_slosh", "elastic", "elastic_slosh"]'


def verdict(value: float, target: float, at_least: bool = False) -> str:
    ok = value >= target if at_least else value <= target
    return "met" if ok else "NOT met"


def only(study, cases: tuple[str, ...]):
    """The study restricted to `cases`, no kept traces; its texts too (Dask workers rebuild it)."""
    text = study.text.replace(ALL_CASES, "cases = [" + ", ".join(f'"{c}"' for c in cases) + "]")
    text = text.replace("keep_traces = [0]", "keep_traces = []")
    return replace(study, cases=cases, keep_traces=(), sources=replace(study.sources, study_text=text))


FIRST_SNIPPET = """
import time
from dataclasses import replace
from simcore.montecarlo.batch import base_models, run_batch
from simcore.montecarlo.study import load_study
study = load_study({study!r})
study = replace(study, cases=("elastic_slosh",), keep_traces=())
models = base_models(study)
run_batch(study, [0], models, peaks_only=False)  # the system builder and the full path's kernel
t0 = time.perf_counter(); run_batch(study, [1], models); print(time.perf_counter() - t0)
"""


def first_peaks_run_s(cold: bool) -> float:
    """Seconds of the first peaks-only run in a fresh process (after one full-path run, so the
    figure is the peaks-only kernel's own compilation or cache load); cold: an empty Numba cache."""
    import subprocess

    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        if cold:
            env["NUMBA_CACHE_DIR"] = cache
        snippet = FIRST_SNIPPET.format(study=str(ROOT / "scenarios" / "sp106_maxq_montecarlo.toml"))
        out = subprocess.run([sys.executable, "-c", snippet], env=env, capture_output=True, text=True, check=True)
        return float(out.stdout.split()[-1])


def rate(study, models, runs: int, **kw) -> tuple[float, float]:
    """(runs per second of wall time, CPU ms per run of this process, every thread)."""
    start, cpu = time.perf_counter(), time.process_time()
    out = run_batch(study, range(runs), models, **kw)
    assert out.run_ids.size == runs
    return runs / (time.perf_counter() - start), (time.process_time() - cpu) / runs * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--serial-runs", type=int, default=None, help="runs of the old serial path [--runs]")
    args = ap.parse_args()
    cores = os.cpu_count() or 1
    full = load_study(ROOT / "scenarios" / "sp106_maxq_montecarlo.toml")
    study = only(full, ("elastic_slosh",))
    four = only(full, tuple(full.cases))
    models, models4 = base_models(study), base_models(four)
    compile_s, first_s = first_peaks_run_s(cold=True), first_peaks_run_s(cold=False)
    prepare_kernels(four)  # every case's generated kernels compiled or loaded, as a study does
    run_batch(study, [0], models)
    run_batch(study, [0], models, peaks_only=False)  # the full path's kernel loaded
    run_batch(four, [0], models4)
    serial, serial_cpu = rate(study, models, args.serial_runs or args.runs, peaks_only=False)
    batch, batch_cpu = rate(study, models, args.runs, threads=cores)
    study4, study4_cpu = rate(four, models4, args.runs, threads=cores)
    # side by side, alternately, best of two rounds of AB_RUNS runs each: the default (the
    # generated lanes kernel, integrate/generated_lanes.py), the generated single-run kernel
    # (LANES = 1) and the generic single-run kernel
    ab = {}
    configs = (("lanes", "auto", str(batch_module.LANES)), ("single", "auto", "1"), ("generic", "generic", "1"))
    for label, st, ms in (("elastic_slosh", study, models), ("four-case", four, models4)):
        for name, _, _ in configs:
            ab[label, name] = 0.0
        for _ in range(2):
            for name, mode, lanes in configs:
                kept = os.environ.get(batch_module.LANES_ENV)
                os.environ[batch_module.LANES_ENV] = lanes
                try:
                    with generated.using(mode):
                        ab[label, name] = max(ab[label, name], rate(st, ms, min(AB_RUNS, args.runs), threads=cores)[0])
                finally:
                    os.environ.pop(batch_module.LANES_ENV) if kept is None else os.environ.update({batch_module.LANES_ENV: kept})
    dask = {}
    for processes in (False, True):  # each against a local batch of the same runs just before it
        local = args.runs / rate(study, models, args.runs, threads=cores)[0]
        with tempfile.TemporaryDirectory() as d:
            start = time.perf_counter()
            out = run_study(study, Path(d), runs=args.runs, workers=cores, progress=False, processes=processes)
            dask[processes] = (time.perf_counter() - start, local, out.kernel_cache_misses)
        assert out.runs == args.runs
    print(f"{args.runs} runs of {full.name}, {full.scenario.t_end_s - full.scenario.t_start_s:g} s each "
          f"(RK4 {full.scenario.integrator.step_s * 1e3:g} ms), {cores} cores")
    print(f"{'figure':<52s}{'measured':>12s}   target{'':<26s}CPU/run  (cores/CPU)")
    rows = [("old path, serial, elastic_slosh", serial, None, serial_cpu),
            (f"peaks-only batch, elastic_slosh, {cores} threads", batch, TARGET_PEAKS_RATE, batch_cpu),
            (f"four-case study, peaks-only batch, {cores} threads", study4, TARGET_STUDY_RATE, study4_cpu)]
    for name, r, target, cpu in rows:
        goal = "(reference)" if target is None else f">= {target:g}: {verdict(r, target, True)}"
        print(f"{name:<52s}{r:>8.1f} r/s   {goal:<32s}{cpu:6.1f} ms  ({cores / cpu * 1e3:5.0f} r/s)")
    print(f"{'peaks-only batch against the old serial path':<52s}{batch / serial:>8.2f} x     "
          f"(CPU per run {batch_cpu:.1f} ms against {serial_cpu:.1f} ms)")
    for label in ("elastic_slosh", "four-case"):
        la, g, c = ab[label, "lanes"], ab[label, "single"], ab[label, "generic"]
        print(f"{f'{label}: lanes / single runs (generated)':<52s}{la / g:>8.2f} x     (side by side: {la:.1f} "
              f"against {g:.1f} r/s, best of 2 x {min(AB_RUNS, args.runs)} runs)")
        print(f"{f'{label}: generated / generic (single runs)':<52s}{g / c:>8.2f} x     (side by side: {g:.1f} "
              f"against {c:.1f} r/s)")
    for processes, label in ((False, "threads"), (True, "processes")):
        wall, local, _ = dask[processes]
        ratio = wall / local
        goal = f"<= {TARGET_DASK_RATIO:g}: {verdict(ratio, TARGET_DASK_RATIO)}" if not processes else "(--processes)"
        print(f"{f'Dask LocalCluster ({cores} worker {label}, start-up incl.) / local':<52s}{ratio:>8.2f} x     "
              f"{goal:<32s}({wall:.1f} s against {local:.1f} s)")
    print(f"peaks-only kernel, first run in a fresh process: {compile_s:.1f} s compiling (empty Numba cache), "
          f"{first_s:.2f} s from the cache (warmed up once, never in the hot path); compilations in the Dask "
          f"workers' tasks: {dask[False][2]} (threads), {dask[True][2]} (processes; 0: the cache was reused)")
    print(f"(load average {os.getloadavg()[0]:.1f} on {cores} CPUs)")


if __name__ == "__main__":
    main()
