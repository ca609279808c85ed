"""`simcore montecarlo STUDY [--runs N] [--until-ci FRACTION] [--workers W] [--processes] [--scheduler ADDRESS] [--out DIR]
[--json] [--resume]`, `simcore montecarlo --report RESULTS.h5 [--plot FILE.png] [--json]`, `simcore montecarlo STUDY
--replay RUN`. The study format: docs/study_format.md."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from simcore.bundled import resolve
from simcore.commands import UsageError
from simcore.figures.montecarlo import exceedance_figure
from simcore.montecarlo.execute import StudyError, check_scheduler, run_study
from simcore.montecarlo.lock import StudyLocked
from simcore.montecarlo.replay import replay_run
from simcore.montecarlo.results import PERCENTILES, ci_warnings, read_statistics
from simcore.montecarlo.study import MAX_RUNS, load_study

SUMMARY_KEYS = ("mean", "std", "p50", "p95", "p99", "max")
REPORT_KEYS = SUMMARY_KEYS + ("p99_87", "max_run", "units")
"""Statistics of each case and signal in `--json` after a study (SUMMARY_KEYS) and in
`--report --json` (REPORT_KEYS: all the text report shows)."""


def register(sub) -> None:
    m = sub.add_parser("montecarlo", help="Monte Carlo study over dispersed winds and vehicle parameters (Dask)",
                       description="Run a Monte Carlo study on a Dask LocalCluster sized to the machine (or an "
                       "existing cluster with --scheduler), append results as tasks finish, print statistics.")
    m.add_argument("study", nargs="?", help="study TOML file or bundled study name (e.g. sp106_maxq_montecarlo)")
    m.add_argument("--runs", type=int, default=None, metavar="N",
                   help=f"the total number of runs wanted, run ids 0..N-1 (default: the study's runs; at most "
                   f"{MAX_RUNS}); with --resume the runs already done count towards N, and runs beyond N in the "
                   "parts are kept there but not used")
    m.add_argument("--until-ci", type=float, default=None, metavar="FRACTION",
                   help="stop once the 95 %% confidence interval of the study's until_ci percentile (default: "
                   "p99.87 of |engine_deflection_deg| in the first case) has a half-width at most FRACTION of "
                   "the percentile (e.g. 0.02); --runs (or the study's runs) is then the most runs")
    m.add_argument("--workers", type=int, default=None,
                   help="local Dask workers, threads of this process (default: CPU count)")
    m.add_argument("--processes", action="store_true",
                   help="local workers as processes instead of threads (isolation; slower to start)")
    m.add_argument("--scheduler", default=None, metavar="ADDRESS", help="connect to this Dask scheduler instead")
    m.add_argument("--out", type=Path, default=Path("out"), metavar="DIR", help="output directory (default: out)")
    m.add_argument("--resume", action="store_true",
                   help="continue an interrupted study in --out (only the same study: same study, scenario, "
                   "vehicle and wind profile texts and simcore version)")
    m.add_argument("--json", action="store_true", help="print one JSON object (also with --report)")
    m.add_argument("--report", type=Path, default=None, metavar="RESULTS.h5", help="report on a results file")
    m.add_argument("--plot", type=Path, default=None, metavar="FILE.png",
                   help="with --report: histograms and exceedance curves (PNG)")
    m.add_argument("--replay", type=int, default=None, metavar="RUN", help="re-run one run alone and write its run file")
    m.set_defaults(func=montecarlo)


def montecarlo(args) -> int:
    if args.report:
        return report(args)
    if args.plot is not None:
        raise UsageError(f"--plot: draws the figure of a results file and needs --report RESULTS.h5 "
                         f"(e.g. simcore montecarlo --report out/<study>.h5 --plot {args.plot})")
    if args.study is None:
        raise UsageError("montecarlo: give a STUDY file (or --report RESULTS.h5)")
    for opt in ("runs", "workers"):
        v = getattr(args, opt)
        if v is not None and v < 1:
            raise UsageError(f"--{opt}: {v} must be at least 1")
    until = getattr(args, "until_ci", None)
    if until is not None and not 0.0 < until < 1.0:
        raise UsageError(f"--until-ci: {until:g} is not a fraction in (0, 1) (e.g. 0.02 for 2 %)")
    if args.runs is not None and args.runs > MAX_RUNS:
        raise UsageError(f"--runs: {args.runs} is more than the maximum of {MAX_RUNS} runs of a study")
    if args.scheduler is not None:
        try:
            check_scheduler(args.scheduler)
        except StudyError as exc:
            raise UsageError(f"--scheduler: {exc}") from None
    try:
        study = load_study(resolve(args.study, "study"))
        if args.replay is not None:
            return replay(study, args)
        kw = {"until_ci": until} if until is not None else {}
        if args.processes and args.scheduler is not None:
            raise UsageError("--processes: local workers only; with --scheduler the cluster's workers run the study")
        outcome = run_study(study, args.out, runs=args.runs, workers=args.workers, scheduler=args.scheduler,
                            resume=args.resume, processes=args.processes, **kw)
    except KeyboardInterrupt as exc:  # Ctrl-C: one line, no traceback; the parts are kept for --resume
        where = getattr(exc, "parts_dir", None)
        print(str(exc) if where is not None else "interrupted", file=sys.stderr, flush=True)
        return 130
    except (StudyError, StudyLocked) as exc:
        raise UsageError(f"montecarlo: {exc}") from None
    good = outcome.runs - outcome.failed
    if args.json:
        print(json.dumps({"runs": outcome.runs, "failed": outcome.failed, "status": outcome.status,
                          "runs_requested": outcome.runs_requested, "outputs": {"h5": str(outcome.results_h5)},
                          **statistics_doc(outcome.statistics, good, SUMMARY_KEYS), "stopping": outcome.stopping},
                         indent=2))
    else:
        print(format_statistics(outcome.statistics, f"{study.name}: {outcome.runs} runs, {outcome.failed} failed",
                                good))
        if outcome.stopping is not None:
            print("\n" + stopping_text(outcome.stopping))
        print(f"\nwrote {outcome.results_h5}")
    return 0


def statistics_doc(stats: dict, good: int | None, keys: tuple[str, ...]) -> dict:
    """{"statistics": {case: {signal: {key: value}}} for `keys` (non-finite values as None),
    "ci95": ci_table(stats), "warnings": the ci_warnings lines} (good: the good runs)."""
    def value(x):
        return None if isinstance(x, float) and not np.isfinite(x) else x

    table = {c: {s: {k: value(row[k]) for k in keys if k in row} for s, row in sig.items()} for c, sig in stats.items()}
    return {"statistics": table, "ci95": ci_table(stats), "warnings": ci_warnings(stats, good)}


def ci_table(stats: dict) -> dict:
    """{case: {signal: {p50: [lo, hi], ...}}}: the 95 % intervals, None for an unbounded end."""
    end = lambda x: float(x) if x is not None and abs(x) != float("inf") else None  # noqa: E731
    return {c: {s: {k: [end(row.get(f"{k}_ci_lo")), end(row.get(f"{k}_ci_hi"))] for k in PERCENTILES}
                for s, row in sig.items() if f"{next(iter(PERCENTILES))}_ci_lo" in row}
            for c, sig in stats.items()}


def stopping_text(stop: dict) -> str:
    """One paragraph on the until_ci outcome: met or not, after how many runs, how narrow."""
    rel = stop.get("relative_half_width")
    width = f"{100 * rel:.3g} % of the percentile" if rel is not None else "unbounded"
    ci = (f"[{_end(stop.get('ci_lo'))}, {_end(stop.get('ci_hi'))}]" if stop.get("estimate") is not None else "none")
    head = (f"stopping rule met: {stop['runs']} runs" if stop["met"] else
            f"stopping rule NOT met within the limit of {stop['runs_limit']} runs")
    return (f"{head} ({stop['rule']}, 95 % confidence half-width at most {100 * stop['half_width']:.3g} % of it, "
            f"checked every {stop['check_every']} runs): p{stop['percentile']:g} = "
            f"{_end(stop.get('estimate'))}, 95 % CI {ci}, half-width {width}"
            + (f" after {stop['runs']} runs (limit {stop['runs_limit']})" if stop["met"] else ""))


def _end(x) -> str:
    return "unbounded" if x is None else f"{x:.4g}"


def format_statistics(stats: dict, title: str, runs: int | None = None) -> str:
    """The statistics table of each case, then the 95 % confidence interval of each percentile
    (distribution-free, order statistics) and a warning for each percentile the sample
    cannot bound (runs: the good runs, for the warnings)."""
    keys = ("mean", "std", "p50", "p95", "p99", "p99_87", "max", "max_run")
    lines = [title]
    for case, sig in stats.items():
        lines.append(f"\ncase {case} (statistics of the peak magnitude)")
        lines.append(f"{'signal':<28s}" + "".join(f"{k:>11s}" for k in keys))
        for name, row in sig.items():
            lines.append(f"{name:<28s}" + "".join(f"{row[k]:>11.4g}" if k != "max_run" else f"{row[k]:>11d}" for k in keys))
        with_ci = {n: r for n, r in sig.items() if all(f"{k}_ci_lo" in r for k in PERCENTILES)}
        if with_ci:
            lines.append(f"95 % confidence intervals of the percentiles (distribution-free, order statistics; "
                         f"case {case})")
            lines.append(f"{'signal':<28s}" + "".join(f"{k:>24s}" for k in PERCENTILES))
            for name, row in with_ci.items():
                lines.append(f"{name:<28s}" + "".join(f"{_interval(row[f'{k}_ci_lo'], row[f'{k}_ci_hi']):>24s}"
                                                      for k in PERCENTILES))
    warnings = ci_warnings(stats, runs)
    if warnings:
        lines.append("")
        lines += warnings
    return "\n".join(lines)


def _interval(lo: float, hi: float) -> str:
    a = f"{lo:.4g}" if abs(lo) != float("inf") else "unbounded"
    b = f"{hi:.4g}" if abs(hi) != float("inf") else "unbounded"
    return f"[{a}, {b}]"


def report(args) -> int:
    stats, attrs = read_statistics(args.report)
    good = int(attrs["runs"]) - int(attrs["failed"]) if "runs" in attrs and "failed" in attrs else None
    stopping = json.loads(attrs["stopping"]) if attrs.get("stopping") else None
    if args.plot:
        exceedance_figure(args.report, args.plot)
    if args.json:
        doc = {"results": str(args.report), "study": attrs.get("study_name"), "runs": attrs.get("runs"),
               "failed": attrs.get("failed"), "status": attrs.get("status"),
               "runs_requested": attrs.get("runs_requested"), **statistics_doc(stats, good, REPORT_KEYS),
               "stopping": stopping}
        if args.plot:
            doc["outputs"] = {"png": str(args.plot)}
        print(json.dumps(doc, indent=2))
        return 0
    print(format_statistics(stats, f"{attrs.get('study_name')}: {attrs.get('runs')} runs, {attrs.get('failed')} failed"
                            f"; {status_text(attrs)}", good))
    if stopping is not None:
        print("\n" + stopping_text(stopping))
    if args.plot:
        print(f"\nwrote {args.plot}")
    return 0


def status_text(attrs: dict) -> str:
    """"complete (N of N runs)", "partial (n of N runs; ...)" or "status not recorded" of a results file."""
    status, runs, wanted = attrs.get("status"), attrs.get("runs"), attrs.get("runs_requested")
    if status is None:
        return "status not recorded (written by an older simcore)"
    if status == "complete":
        return f"complete ({runs} of {wanted} runs)"
    return f"{status} ({runs} of {wanted} runs; interrupted or still running: --resume continues it)"


def replay(study, args) -> int:
    if not 0 <= args.replay < study.runs:
        raise UsageError(f"--replay: run {args.replay} outside 0..{study.runs - 1}")
    result = replay_run(study, args.replay)
    (path,) = result.save(args.out / f"{study.name}_run{args.replay}", ["h5"])
    values = result.metadata["dispersed_values"]
    print("replayed run", args.replay, "with", ", ".join(f"{k} = {v:.6g}" for k, v in values.items()))
    print(f"wrote {path}")
    return 0
