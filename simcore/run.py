"""Run a scenario and work with the result: the library's front door for simulations.

    run = simcore.simulate(sc)                # the scenario's cases (or cases=[...])
    run.peaks()                               # pandas: signal x case, signed value of largest |.|
    run.to_xarray()                           # xarray.Dataset (case, time_s), units attributes
    run.save("out/maxq")                      # out/maxq.h5, .mcap, .rrd (each written atomically)
    again = simcore.open_run("out/maxq.h5")   # the same Run, nothing recomputed

The pipeline per case: coefficient tables (simcore/model/compile.py) -> Numba kernel
(simcore/integrate) -> traces (simcore/traces.py) -> loads by force summation when the
vehicle has a beam (simcore/analysis/loads.py).
"""

from __future__ import annotations

import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterable

import numpy as np

from simcore.analysis.compare import difference_table
from simcore.analysis.divergence import check_linear_range
from simcore.analysis.loads import Loads, case_loads, load_signals
from simcore.analysis.peaks import LIMIT_ROWS, LIMITS, limit_times, peak_index
from simcore.cases import REFERENCE_CASE
from simcore.description.scenario import check_case_names
from simcore.integrate import generated
from simcore.integrate.run import simulate as integrate
from simcore.integrate.warmup import start_stepper
from simcore.model.compile import CompiledModel
from simcore.provenance import provenance
from simcore.record import RunRecord
from simcore.scenario import Scenario
from simcore.signals import family_rank
from simcore.sinks.hdf5 import read_run
from simcore.sinks.write import FORMATS, write_outputs
from simcore.traces import CaseTrace, build_traces

if TYPE_CHECKING:  # pandas and xarray are imported by the methods that return their objects
    import pandas as pd
    import xarray as xr

Progress = Callable[[str], None]


def _say(progress: bool | Progress | None) -> Progress:
    if callable(progress):
        return progress
    if progress:
        return lambda text: print(text, file=sys.stderr, flush=True)
    return lambda text: None


def warm_up(model: CompiledModel, scenario: Scenario) -> float:
    """Compile (or load from Numba's cache) the kernel on a two-step run of `model`; seconds."""
    start = time.perf_counter()
    integ = scenario.integrator
    tiny = model.replace(t1=model.t0 + 2 * integ.step_s)  # the same system tables
    integrate(tiny, replace(integ, max_steps=100), 1.0 / (2 * integ.step_s))
    return time.perf_counter() - start


def simulate_case(scenario: Scenario, model: CompiledModel, allow_divergence: bool = False,
                  say: Progress | None = None) -> tuple[CaseTrace, Loads | None]:
    """Integrate one compiled case; its traces with the loads signals, and the loads.
    DivergenceError when the response leaves the scenario's [limits] (unless allowed).
    `say` receives a progress line now and then on long integrations."""
    def piece(fraction: float, elapsed_s: float) -> None:
        say(f"  {model.case}: {100 * fraction:3.0f} % after {elapsed_s:.1f} s, "
            f"about {elapsed_s * (1 - fraction) / fraction:.0f} s left")

    raw = integrate(model, scenario.integrator, scenario.output_rate_hz, progress=piece if say else None)
    trace = build_traces(raw)
    if not allow_divergence:
        check_linear_range(trace, scenario.limits)
    loads = case_loads(raw, scenario.vehicle, scenario.modes.structure)
    if loads is not None:
        trace = trace.with_signals(load_signals(loads))
    return trace, loads


def simulate(scenario: Scenario, cases: Iterable[str] | None = None, progress: bool | Progress = False,
             metadata: dict | None = None, allow_divergence: bool = False) -> "Run":
    """Run `cases` (default: the scenario's) of a loaded scenario and return the `Run`.

    progress: False (silent), True (one line per step on stderr) or a callable taking a line.
    metadata: JSON-able facts stored with the run (e.g. Monte Carlo dispersions).
    Raises simcore.SimulationError when an integration fails (blow-up, step failure) and its
    subclass simcore.DivergenceError when the response leaves the scenario's [limits] (the
    range of the linearised equations) unless `allow_divergence`."""
    say = _say(progress)
    cases = list(cases) if cases is not None else list(scenario.cases)
    check_case_names(cases, scenario.spec, "cases")
    # first, before anything that may compile: the system builder (scenario.compile) is a
    # Numba function too, and the first one loaded from the cache pays Numba's start-up
    say("compiling the cases and the kernel (or loading them from the Numba cache) ...")
    start = time.perf_counter()
    helper = start_stepper(scenario.integrator.method)  # cold cache: the stepper compiles beside the builder
    try:
        modes = scenario.modes  # derived once per scenario
        models = [scenario.compile(c) for c in cases]
    except BaseException:
        if helper is not None:
            helper.stop()
        raise
    if helper is not None:
        helper.wait()
    warm_up(models[0], scenario)
    ready = time.perf_counter() - start
    say(f"cases compiled and kernel ready in {ready:.2f} s")
    traces, loads = {}, {}
    for i, model in enumerate(models, 1):
        trace, loads[model.case] = simulate_case(scenario, model, allow_divergence, say)
        traces[model.case] = trace
        raw = trace.raw
        rejected = f" ({raw.rejected} rejected)" if scenario.integrator.method != "rk4" else ""
        say(f"[{i}/{len(models)}] {model.case:<14s} {model.n_states:3d} states  {raw.steps:7d} steps{rejected}  "
            f"{raw.nfev:8d} f evals  {raw.wall_s * 1e3:8.1f} ms")
    if _generic_ran(scenario, models):
        say("the generic RK4 kernel ran: `simcore compile` compiles the generated kernels of these cases once "
            "(5-16 s each), and later runs take them (the same results in about 0.6x the time)")
    record = RunRecord(scenario.spec, modes, traces, loads, provenance(), dict(metadata or {}))
    return Run(record, kernel_ready_s=ready)


def _generic_ran(scenario: Scenario, models: list[CompiledModel]) -> bool:
    """True if some RK4 case ran the generic kernel because its generated one is not compiled
    (`generated.choose`, as the run asked it; not with SIMCORE_KERNELS=generic, which asks for
    the generic kernel)."""
    if scenario.integrator.method != "rk4" or generated.mode() != "auto":
        return False
    return any(generated.choose(m, "integrate") is None for m in models)


def open_run(path: str | Path) -> "Run":
    """The `Run` stored in an HDF5 run file, recomputing nothing (no kernel, no tank or beam
    analysis: the file holds the derived modal tables). DescriptionError if it is not one."""
    return Run(read_run(Path(path)))


class Run:
    """A finished run: every case's signals (units in simcore/signals.py), loads, the
    scenario as run and provenance. Build it with `simulate` or `open_run`."""

    def __init__(self, record: RunRecord, kernel_ready_s: float | None = None):
        self.record = record
        self.kernel_ready_s = kernel_ready_s  # s to compile the cases and compile/load the kernel (None: from a file)

    # -- what it holds ----------------------------------------------------------------
    @property
    def cases(self) -> list[str]:
        return list(self.record.cases)

    @property
    def scenario(self) -> Scenario:
        """The scenario as run (its modes are the stored ones)."""
        return Scenario(self.record.spec, self.record.modes)

    @property
    def name(self) -> str:
        return self.record.spec.name

    @property
    def text(self) -> str:
        """The scenario file's text (the changes are in `scenario.changes`)."""
        return self.record.spec.text

    @property
    def metadata(self) -> dict:
        return dict(self.record.metadata)

    def trace(self, case: str) -> CaseTrace:
        return self.record.cases[case]

    def loads(self, case: str) -> Loads | None:
        """Shear force and bending moment along the vehicle (None without a beam)."""
        return self.record.loads.get(case)

    def signal_names(self) -> list[str]:
        """Every signal of any case, in registry order (simcore/signals.py)."""
        found: dict = {}
        for tr in self.record.cases.values():
            for n, s in tr.signals.items():
                found.setdefault(n, s)
        order = {n: i for i, n in enumerate(found)}
        return sorted(found, key=lambda n: (family_rank(found[n]), order[n]))

    # -- tables -----------------------------------------------------------------------
    def _peak_frame(self, what: str) -> pd.DataFrame:
        import pandas as pd

        names = self.signal_names()
        data = {}
        for case, tr in self.record.cases.items():
            col = []
            for n in names:
                if n not in tr.signals:
                    col.append(np.nan)
                    continue
                i = peak_index(tr.signals, n)
                col.append(float(tr.signals[n].values[i]) if what == "value" else float(tr.time_s[i]))
            held = limit_times(tr)
            col += [np.nan if w not in held else held[w].duration_s if what == "value" else held[w].first_s
                    for w, _ in LIMITS]
            data[case] = col
        frame = pd.DataFrame(data, index=pd.Index(names + list(LIMIT_ROWS.values()), name="signal"))
        frame.columns.name = "case"
        return frame

    def peaks(self) -> pd.DataFrame:
        """Signed value of largest magnitude, one row per signal, one column per case (NaN
        where a case lacks the signal); units in `units()`. The last rows (LIMIT_ROWS) are
        the time (s) the actuator held its deflection and its rate limit (0: never reached;
        simcore/analysis/peaks.py `limit_times`)."""
        return self._peak_frame("value")

    def peak_times(self) -> pd.DataFrame:
        """Flight time (s) of each peak of `peaks()`, same shape; for the limit rows the first
        time at the limit (NaN: never reached)."""
        return self._peak_frame("time")

    def units(self) -> pd.Series:
        """Unit of every signal."""
        import pandas as pd

        out = {}
        for tr in self.record.cases.values():
            for n, s in tr.signals.items():
                out.setdefault(n, s.units)
        return pd.Series({**{n: out[n] for n in self.signal_names()}, **{n: "s" for n in LIMIT_ROWS.values()}},
                         name="units")

    def compare(self) -> pd.DataFrame:
        """Peak magnitude of each headline signal per case minus the rigid case's (NaN where
        either lacks it); the `rigid` column itself holds the rigid peak magnitudes."""
        import pandas as pd

        table = difference_table(self.record)
        return pd.DataFrame(table).reindex(columns=self.cases).rename_axis(index="signal", columns="case") \
            if table else pd.DataFrame()

    def to_pandas(self, case: str) -> pd.DataFrame:
        """One case's signals as columns, indexed by flight time `time_s` (s)."""
        import pandas as pd

        tr = self.record.cases[case]
        frame = pd.DataFrame({n: s.values for n, s in tr.signals.items()},
                             index=pd.Index(tr.time_s, name="time_s"))
        frame.attrs["units"] = {n: s.units for n, s in tr.signals.items()}
        return frame

    def to_xarray(self) -> xr.Dataset:
        """Dataset with coordinates `case` and `time_s` (flight time, s) and one variable per
        signal (NaN for a case without it), attributes `units`, `description`, `label`."""
        import xarray as xr

        cases = self.cases
        grids = [self.record.cases[c].time_s for c in cases]
        time_s = grids[0]
        if any(g.shape != time_s.shape or not np.allclose(g, time_s) for g in grids[1:]):
            raise ValueError("the cases of this run have different output grids")
        variables = {}
        for n in self.signal_names():
            data = np.full((len(cases), time_s.size), np.nan)
            sig = None
            for k, c in enumerate(cases):
                s = self.record.cases[c].signals.get(n)
                if s is not None:
                    data[k] = s.values
                    sig = s
            variables[n] = xr.Variable(("case", "time_s"), data, attrs={"units": sig.units, "description": sig.description,
                                                                        "long_name": sig.label})
        ds = xr.Dataset(variables, coords={"case": cases, "time_s": ("time_s", time_s, {"units": "s",
                                                                                            "long_name": "flight time"})})
        ds.attrs.update({"scenario": self.name, "reference_case": REFERENCE_CASE,
                         **{k: str(v) for k, v in self.record.provenance.items()}})
        return ds

    # -- files ------------------------------------------------------------------------
    def save(self, stem: str | Path, formats: Iterable[str] = FORMATS) -> list[Path]:
        """Write `stem`.h5 / .mcap / .rrd (each under a temporary name, renamed when complete);
        returns the paths written."""
        return list(write_outputs(Path(stem), self.record, list(formats)).values())

    def __repr__(self) -> str:
        return f"<simcore.Run {self.name!r} cases={self.cases}>"
