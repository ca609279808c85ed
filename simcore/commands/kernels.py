"""`simcore compile [SCENARIO] [--case NAME]... [--study]`: compile the generated kernels once.

`simcore.simulate` and `simcore run` take a case's generated RK4 kernel (straight-line code
over the nonzero entries of its system, integrate/generated.py; 1.7x the generic kernel's
speed for elastic_slosh) only once it is in Numba's cache, since compiling one costs 5-16 s
per case pattern; until then they run the generic kernel, which gives the same numbers bit for
bit. This command compiles them, so that every later run of the scenario's cases (and of any
scenario with the same case patterns) loads them from the cache. `--study` also compiles the
peaks-only kernels a Monte Carlo study of the scenario runs (which `simcore montecarlo` would
otherwise compile before its first run).
"""

from __future__ import annotations

import json
import time

from simcore.bundled import DEFAULT_SCENARIO
from simcore.scenario import load

KERNELS = ("integrate",)
"""What a run needs: the full-output RK4 kernel of each case pattern."""
STUDY_KERNELS = ("peaks", "peaks_lanes")
"""What a Monte Carlo study adds: the peaks-only single-run and lockstep lanes kernels."""


def register(sub) -> None:
    c = sub.add_parser("compile", help="compile the generated kernels of a scenario's cases into Numba's cache",
                       description="Compile the generated RK4 kernels of a scenario's cases (default: the bundled "
                       "SP-106 max-q gust scenario) into Numba's cache, once per case pattern, so that later runs take "
                       "them instead of the generic kernel (the same results, bit for bit, in less time).")
    c.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO, help="scenario TOML file or bundled scenario name")
    c.add_argument("--case", action="append", default=None, metavar="NAME",
                   help="only this case (rigid, rigid_slosh, elastic, elastic_slosh); repeatable")
    c.add_argument("--study", action="store_true", help="also the peaks-only kernels of a Monte Carlo study")
    c.add_argument("--json", action="store_true", help="print one JSON object instead of the lines")
    c.set_defaults(func=run)


def run(args) -> int:
    from simcore.integrate import generated
    from simcore.integrate.generated_lanes import supports
    from simcore.description.scenario import check_case_names

    scenario = load(args.scenario)
    cases = list(args.case) if args.case else list(scenario.cases)
    check_case_names(cases, scenario.spec)
    kernels = KERNELS + (STUDY_KERNELS if args.study else ())
    done = []
    for case in cases:
        model = scenario.compile(case)
        pattern = generated.cached_pattern(model)
        for kernel in kernels:
            if kernel == "peaks_lanes" and not supports(pattern):
                continue
            ready = generated.is_ready(pattern, kernel)
            if not ready and not args.json:
                print(f"compiling the {kernel} kernel of case {case} (once per case pattern) ...", flush=True)
            start = time.perf_counter()
            compiled = generated.prepare(model, kernel)
            done.append({"case": case, "kernel": kernel, "pattern": pattern.name, "compiled": bool(compiled),
                         "seconds": round(time.perf_counter() - start, 3), "was_ready": ready})
    if args.json:
        print(json.dumps({"scenario": scenario.name, "kernels": done}, indent=2))
        return 0
    for d in done:
        how = "compiled" if d["compiled"] else "loaded from the cache"
        print(f"  {d['case']:<14s} {d['kernel']:<12s} {how} in {d['seconds']:.2f} s ({d['pattern']})")
    print(f"later runs of {scenario.name} take the generated kernels")
    return 0
