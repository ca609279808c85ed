"""Benchmark: the Numba kernels against their targets and against scipy solve_ivp.

Default scenario, full model (elastic + slosh), same output grid, all in this process
except the start-up times:
  * kernel time of one run (Numba RK4 at the scenario step, preallocated outputs; best of
    20 runs, what the code costs on a quiet core, with the median beside it: on the shared
    machine the median carries the neighbours' load) and per step: the kernel generated for
    the case's pattern (integrate/generated.py, compiled first if not cached), which
    simcore.simulate runs once compiled, alternately with the generic kernel;
  * scipy solve_ivp DOP853 and RK45 at rtol 1e-8 on the plain-NumPy right-hand side
    (simcore.model.reference, restarted at every breakpoint like the kernel) and the kernel's
    RK4 (scenario step and finer) and DOPRI5 (rtol 1e-6 .. 1e-11): wall time and the error of
    the mechanical states (positions, velocities, engine deflection) against the truth, DOP853
    at rtol 1e-11 on the same NumPy right-hand side (which interpolates the coefficients,
    docs/model.md section 6); the ratio of each scipy run to the fastest kernel run with equal
    or better accuracy;
  * the kernel's DOPRI5 at the loosest tolerance as accurate as RK4: accepted and rejected
    steps and right-hand-side evaluations (RawTrace.nfev) beside RK4's;
  * simcore.simulate of the scenario's four cases, warm (best of 10, the median beside it);
  * cold compile (empty Numba cache) and cached start, each in a fresh process: the first
    `compile` of a case (the system builder) plus the first `simulate`.

Every figure is printed beside its target with "met" or "NOT met".

Usage: python tools/bench_integrator.py [SCENARIO] [--quick]   (--quick: skip RK45)
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import simcore  # noqa: E402
from simcore.integrate import generated  # noqa: E402
from simcore.integrate.run import output_grid, simulate  # noqa: E402
from simcore.model.reference import reference_solve  # noqa: E402

TARGET_RUN_MS = 8.0  # one 20 s elastic_slosh run, kernel time
TARGET_RATIO = 1000.0  # kernel RK4 against solve_ivp at rtol 1e-8, with equal or better accuracy
TARGET_SIMULATE_MS = 60.0  # simcore.simulate of the four cases, warm
TARGET_COLD_S = 10.0  # first compile + simulate with an empty Numba cache
TARGET_CACHED_S = 0.5  # the same with the cache warm

START_SNIPPET = """
import time
import simcore
sc = simcore.load({scenario!r})
t0 = time.perf_counter(); run = simcore.simulate(sc, ["elastic_slosh"]); t2 = time.perf_counter()
print(t2 - t0, run.kernel_ready_s, t2 - t0 - run.kernel_ready_s)
"""
# simcore.simulate as users call it: with an empty cache the stepper compiles in a helper
# process beside the builder (simcore/integrate/warmup.py)


def rel_error(x: np.ndarray, ref: np.ndarray, cols=slice(None)) -> float:
    """Largest difference over the run, each state scaled by its peak in the reference."""
    x, ref = x[:, cols], ref[:, cols]
    return float(np.max(np.abs(x - ref) / np.maximum(np.abs(ref).max(axis=0), 1e-300)))


def mechanical_columns(model) -> list[int]:
    """Positions, velocities and the engine deflection: what users read (not sensor internals)."""
    nq = 2 * (2 + len(model.bending_modes) + len(model.slosh_names))
    return list(range(nq)) + [model.state_names.index("beta")]


def start_times(scenario: str) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """((total, kernels ready, the run after) with an empty cache, the same with the cache warm)
    in fresh processes (s)."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=str(ROOT))
        run = lambda: tuple(float(v) for v in subprocess.run(  # noqa: E731
            [sys.executable, "-c", START_SNIPPET.format(scenario=scenario)], env=env, capture_output=True, text=True,
            check=True).stdout.split())
        cold = run()
        warm = run()
    return cold, warm


def verdict(value: float, target: float, at_least: bool = False) -> str:
    ok = value >= target if at_least else value <= target
    return "met" if ok else "NOT met"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="sp106_maxq_gust", help="scenario file or bundled name")
    ap.add_argument("--quick", action="store_true", help="skip the slow RK45 run")
    args = ap.parse_args()
    sc = simcore.load(args.scenario)
    model = sc.compile("elastic_slosh")
    integ = sc.integrator
    n_out, every, _ = output_grid(model, integ, sc.output_rate_hz)
    n_steps = (n_out - 1) * every
    print(f"scenario {sc.name}: elastic_slosh, {model.n_states} states, {model.t1 - model.t0:g} s, "
          f"RK4 step {integ.step_s * 1e3:g} ms, output {sc.output_rate_hz:g} Hz; system grid {model.grid.size} "
          f"nodes, G {model.system.gq.shape[2]} x {model.system.gq.shape[3]}")

    cold, warm = start_times(args.scenario)
    # the generated kernels of the four cases' patterns (integrate/generated.py), compiled once
    # and cached: simcore.simulate takes them from then on
    start = time.perf_counter()
    compiled = sum(generated.prepare(sc.compile(c), "integrate") for c in simcore.CASES)
    t_prepare = time.perf_counter() - start
    simulate(model, integ, sc.output_rate_hz)  # load the kernel in this process
    times, generic_times = [], []
    for _ in range(20):  # alternately: the generated kernel (as simulate runs it) and the generic one
        tr = simulate(model, integ, sc.output_rate_hz)
        times.append(tr.wall_s)
        with generated.using("generic"):
            generic_times.append(simulate(model, integ, sc.output_rate_hz).wall_s)
    t_kernel, t_kernel_median = float(np.min(times)), float(np.median(times))
    t_generic, t_generic_median = float(np.min(generic_times)), float(np.median(generic_times))

    start = time.perf_counter()
    truth = reference_solve(model, 1e-11, 1e-13, tr.t)
    t_truth = time.perf_counter() - start
    mech = mechanical_columns(model)
    rows = [("numba RK4 (scenario step)", t_kernel, rel_error(tr.x, truth), rel_error(tr.x, truth, mech))]
    for method in ["DOP853"] + ([] if args.quick else ["RK45"]):
        start = time.perf_counter()
        x = reference_solve(model, 1e-8, 1e-11, tr.t, method=method)
        rows.append((f"scipy {method} rtol 1e-8 (NumPy RHS)", time.perf_counter() - start,
                     rel_error(x, truth), rel_error(x, truth, mech)))

    print(f"\ntruth: scipy DOP853 rtol 1e-11 on the NumPy right-hand side ({t_truth:.1f} s). Error: largest difference")
    print("over the run, each state scaled by its peak; 'all' over every state, 'mech.' over positions,")
    print("velocities and engine deflection (not sensor internals)")

    # the kernel's configurations, cheapest first within each method: RK4 at the scenario step and
    # finer, DOPRI5 from loose to tight tolerance (median kernel time of 5 runs after a warm-up)
    configs = [(f"numba RK4 h = {integ.step_s * 1e3 / k:g} ms", replace(integ, step_s=integ.step_s / k)) for k in (1, 2, 4)]
    configs += [(f"numba DOPRI5 rtol {r:g}", replace(integ, method="dopri5", rtol=r, atol=r * 1e-3))
                for r in (1e-6, 1e-7, 1e-8, 5e-9, 2e-9, 1e-9, 5e-10, 1e-10, 1e-11)]
    kernel_rows = []
    for name, cfg in configs:
        run = simulate(model, cfg, sc.output_rate_hz)
        wall = float(np.median([simulate(model, cfg, sc.output_rate_hz).wall_s for _ in range(5)]))
        kernel_rows.append((name, cfg, run, wall, rel_error(run.x, truth), rel_error(run.x, truth, mech)))
    print(f"{'integrator':<40s}{'wall (s)':>10s}{'err all':>10s}{'err mech.':>11s}")
    for name, _, _, wall, err, err_m in kernel_rows:
        print(f"{name:<40s}{wall:>10.4f}{err:>10.1e}{err_m:>11.1e}")
    for name, wall, err, err_m in rows[1:]:
        print(f"{name:<40s}{wall:>10.4f}{err:>10.1e}{err_m:>11.1e}")
    err_rk4 = rows[0][3]
    ratios = []
    for name, wall, _, err_m in rows[1:]:
        ok = [k for k in kernel_rows if k[5] <= err_m]
        best = min(ok, key=lambda k: k[3]) if ok else None
        ratios.append((name, wall, best))

    # DOPRI5 at RK4's accuracy (mechanical states): the loosest tolerance that is as accurate
    dop = next((k for k in kernel_rows if k[1].method == "dopri5" and k[5] <= err_rk4), kernel_rows[-1])
    _, d_integ, d, d_wall, _, d_err = dop
    print(f"\n{'at equal accuracy':<22s}{'rtol':>8s}{'steps':>8s}{'rejected':>10s}{'f evals':>9s}{'err mech.':>11s}"
          f"{'kernel ms':>11s}")
    print(f"{'RK4 (' + format(integ.step_s * 1e3, 'g') + ' ms)':<22s}{'-':>8s}{n_steps:>8d}{0:>10d}"
          f"{tr.nfev:>9d}{err_rk4:>11.1e}{t_kernel * 1e3:>11.2f}")
    print(f"{'DOPRI5':<22s}{d_integ.rtol:>8.0e}{d.steps:>8d}{d.rejected:>10d}{d.nfev:>9d}"
          f"{d_err:>11.1e}{d_wall * 1e3:>11.2f}")

    simcore.simulate(sc)  # warm
    sim = []
    for _ in range(10):
        start = time.perf_counter()
        simcore.simulate(sc)
        sim.append(time.perf_counter() - start)
    t_sim, t_sim_median = float(np.min(sim)), float(np.median(sim))

    print("\nfigure                                        measured       target")
    print(f"kernel, one 20 s elastic_slosh run (RK4)     {t_kernel * 1e3:8.2f} ms   <= {TARGET_RUN_MS:g} ms: "
          f"{verdict(t_kernel * 1e3, TARGET_RUN_MS)}   (best of 20, {t_kernel / n_steps * 1e9:.0f} ns per step; "
          f"median {t_kernel_median * 1e3:.2f} ms)")
    print(f"  generic kernel (loops over arrays)         {t_generic * 1e3:8.2f} ms   (best of 20, median "
          f"{t_generic_median * 1e3:.2f} ms; generated / generic {t_kernel / t_generic:.2f}; the four patterns "
          f"{'compiled' if compiled else 'loaded'} in {t_prepare:.1f} s)")
    for name, wall, best in ratios:
        label = f"ratio to {name.split(' (')[0]}"
        if best is None:
            print(f"{label:<45s}{'-':>8s}      >= {TARGET_RATIO:.0f} x: NOT met (no kernel run as accurate)")
        else:
            print(f"{label:<45s}{wall / best[3]:8.0f} x    >= {TARGET_RATIO:.0f} x: {verdict(wall / best[3], TARGET_RATIO, True)}"
                  f"   (kernel {best[0]}, err mech. {best[5]:.1e} <= {dict((r[0], r[3]) for r in rows)[name]:.1e})")
    print(f"simcore.simulate, four cases, warm           {t_sim * 1e3:8.1f} ms   <= {TARGET_SIMULATE_MS:g} ms: "
          f"{verdict(t_sim * 1e3, TARGET_SIMULATE_MS)}   (best of 10; median {t_sim_median * 1e3:.1f} ms)")
    print(f"cold compile (kernels ready {cold[1]:.1f} s, run {cold[2]:.2f} s)   {cold[0]:8.2f} s    <= {TARGET_COLD_S:g} s: "
          f"{verdict(cold[0], TARGET_COLD_S)}")
    print(f"cached start                                 {warm[0]:8.3f} s    <= {TARGET_CACHED_S:g} s: "
          f"{verdict(warm[0], TARGET_CACHED_S)}")
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main()
