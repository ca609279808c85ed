"""Study description (`scenarios/*_montecarlo.toml`): what is dispersed and how.

The whole format, with every key, its units and default: docs/study_format.md. In short:

```toml
[study]
name = "sp106_maxq_montecarlo"
scenario = "sp106_maxq_gust.toml"      # relative to this file
runs = 1000                            # the runs (the most runs with until_ci)
seed = 20261212
cases = ["elastic_slosh"]              # [the scenario's cases]
runs_per_task = 50                     # [50]
keep_traces = [0, 1]                   # run ids whose full traces are stored [none]
sampling = "random"                    # "random" | "lhs" | "sobol" ["random"]
until_ci = { case = "elastic_slosh", signal = "engine_deflection_deg", percentile = 99.87, half_width = 0.02 }

[wind]
mode = "synthetic"                     # "synthetic" | "profiles" | "scenario" [profiles with profiles_dir, else synthetic]
shape = "square"                       # synthetic: gust shape "square" or "one_minus_cosine" ["square"]
buildup_start_s = 58.5
buildup_duration_s = 11.5
peak_speed_m_s = { dist = "normal", mean = 75.0, std = 7.5, min = 0.0 }
gust_speed_m_s = { dist = "uniform", low = 6.0, high = 12.0 }
gust_duration_s = { dist = "uniform", low = 0.6, high = 1.6 }
gust_onset_s = { dist = "uniform", low = 67.0, high = 73.0 }
# mode = "profiles": profiles_dir = "winds", profiles_glob = "*.csv", launch_azimuth_deg = 72.0
# mode = "scenario": the scenario's own wind components
scenario_turbulence = "per_run"        # the scenario's turbulence: "per_run" seeds | "fixed" | "off"

[wind.turbulence]                      # optional, in every mode: replaces the scenario's turbulence
model = "dryden"                       # "dryden" | "von_karman"
severity = "moderate"                  # or sigma_m_s = <number or distribution>
sigma_scale = { dist = "lognormal", median = 1.0, sigma = 0.2 }
scale_m = 533.4                        # [MIL-F-8785C: 1750 ft Dryden, 2500 ft von Karman]

[vehicle]                              # each optional; scale factors are dimensionless
slosh_damping_scale = { dist = "uniform", low = 0.6, high = 1.4 }
cn_alpha_scale = { dist = "normal", mean = 1.0, std = 0.1 }
cg_shift_m = { dist = "normal", mean = 0.0, std = 0.5 }   # + moves the cg forward (m)
thrust_scale = { dist = "normal", mean = 1.0, std = 0.01 }
gain_scale = { dist = "normal", mean = 1.0, std = 0.05 }
```
A value may also be a plain number (fixed). Distributions: normal (mean, std), uniform
(low, high), lognormal (median, sigma), choice (values); `min` / `max` truncate any of
them (the distribution restricted to [min, max] and renormalised: scipy.stats.truncnorm for
a normal; not clipping). A scale factor drawn below 0 is set to 0. Every run's values
depend only on (seed, run id): its own generator (sampling "random"), or its row of the
scrambled Latin hypercube / Sobol' design (scipy.stats.qmc, seeded by the study seed), so
they do not depend on batching and any run can be replayed alone. Turbulence seeds are
drawn from numpy SeedSequence([seed, run id, TURBULENCE_STREAM]).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simcore.description.errors import DescriptionError
from simcore.description.fields import Fields, parse_toml, read_toml
from simcore.cases import CASES, CASE_FLAGS
from simcore.description.names import stem_problem
from simcore.description.scenario import load_scenario, turbulence_window
from simcore.model.turbulence import HIGH_ALTITUDE_FROM_M, MODELS, POE_ALTITUDE_M, SEVERITIES
from simcore.scenario import Scenario

DISTRIBUTIONS = ("normal", "uniform", "lognormal", "choice")
WIND_KEYS = ("peak_speed_m_s", "gust_speed_m_s", "gust_duration_s", "gust_onset_s")
VEHICLE_KEYS = ("slosh_damping_scale", "cn_alpha_scale", "cg_shift_m", "thrust_scale", "gain_scale")
TURBULENCE_KEYS = ("turbulence_sigma_m_s", "turbulence_sigma_scale", "turbulence_scale_m")
"""The dispersed values of the study's [wind.turbulence] (recorded per run; the seed as `turbulence_seed`)."""
WIND_MODES = ("synthetic", "profiles", "scenario")
SCENARIO_TURBULENCE = ("per_run", "fixed", "off")
SAMPLINGS = ("random", "lhs", "sobol")
MODE_KEYS = {"synthetic": ("shape", "buildup_start_s", "buildup_duration_s") + WIND_KEYS,
             "profiles": ("profiles_dir", "profiles_glob", "launch_azimuth_deg"), "scenario": ()}
"""The [wind] keys that belong to one wind mode only."""
MAX_RUNS = 10_000_000
"""The largest number of runs of a study (study.runs, and `--runs` of the command)."""
STUDY_GRID_TOL = 3e-9
"""The system grid tolerance of a study's runs ([study] grid_tolerance): an eighth of the run
path's grid nodes; the summary peaks stay within 1e-6 relative of the run path's
(docs/implementation.md, tests/test_study_grid.py)."""
MIN_GRID_TOL, MAX_GRID_TOL = 1e-12, 1e-8
LHS_BLOCK_MAX = 100_000
"""sampling = "lhs": the design is made of blocks of min(runs, LHS_BLOCK_MAX) runs, each a Latin hypercube."""
DEFAULT_STOP_SIGNAL = "engine_deflection_deg"
DEFAULT_STOP_PERCENTILE = 99.87
DEFAULT_CHECK_EVERY = 100


def truncated_normal_ppf(u: float, a: float, b: float) -> float:
    """The inverse CDF at u in (0, 1) of the standard normal truncated to [a, b] (what
    scipy.stats.truncnorm.ppf(u, a, b) gives, about a thousand times faster):
    z = Phi^-1(Phi(a) + u (Phi(b) - Phi(a))), taken on the side of the median where the
    probabilities are small (z > 0: mirrored, -Phi^-1(Phi(-b) + (1 - u)(Phi(-a) - Phi(-b))))
    so that no digits are lost near 1; intervals beyond about 37 standard deviations, whose
    probability underflows, go to scipy's log-space implementation."""
    from scipy.special import ndtr, ndtri

    pa, pb = float(ndtr(a)), float(ndtr(b))
    z = float(ndtri(pa + u * (pb - pa))) if pb > pa else math.nan
    if not z <= 0.0:  # the upper half (or NaN): mirrored
        qa, qb = float(ndtr(-b)), float(ndtr(-a))
        z = -float(ndtri(qa + (1.0 - u) * (qb - qa))) if qb > qa else math.nan
    if not (a <= z <= b):  # an underflowed tail interval
        from scipy.stats import truncnorm

        z = float(truncnorm.ppf(u, a, b))
    return z


@dataclass(frozen=True)
class Distribution:
    """A scalar distribution; `fixed` when kind == "fixed" (value in params[0]).

    lo / hi: truncation (the study's min / max): the distribution restricted to [lo, hi] and
    renormalised. floor: draws below it are set to it (0 for scale factors, a safety net).
    """

    kind: str
    params: tuple[float, ...]
    lo: float = -np.inf
    hi: float = np.inf
    floor: float = -np.inf

    @property
    def fixed(self) -> bool:
        return self.kind == "fixed"

    @property
    def truncated(self) -> bool:
        return self.kind in ("normal", "uniform", "lognormal") and (self.lo > -np.inf or self.hi < np.inf)

    def draw(self, rng: np.random.Generator) -> float:
        """A draw from `rng` (sampling "random"); an untruncated distribution uses numpy's own
        sampler, a truncated one the inverse CDF of one uniform draw."""
        k, p = self.kind, self.params
        if self.truncated:
            return self.ppf(float(rng.random()))
        if k == "fixed":
            v = p[0]
        elif k == "normal":
            v = rng.normal(p[0], p[1])
        elif k == "uniform":
            v = rng.uniform(p[0], p[1])
        elif k == "lognormal":
            v = p[0] * np.exp(rng.normal(0.0, p[1]))
        else:
            v = p[int(rng.integers(len(p)))]
        return float(max(v, self.floor))

    def ppf(self, u: float) -> float:
        """The value at cumulative probability u in (0, 1) (sampling "lhs" / "sobol", and
        truncated distributions): the inverse CDF of the (truncated) distribution."""
        from scipy.stats import norm

        k, p = self.kind, self.params
        u = min(max(float(u), 2.0**-53), 1.0 - 2.0**-53)
        if k == "fixed":
            v = p[0]
        elif k == "choice":
            v = p[min(int(u * len(p)), len(p) - 1)]
        elif k == "uniform":
            a, b = max(p[0], self.lo), min(p[1], self.hi)
            v = a + u * (b - a)
        else:
            if k == "normal":
                m, s = p
                za, zb = (self.lo - m), (self.hi - m)
            else:  # lognormal: median exp(sigma z), z standard normal
                m, s = p[0], p[1]
                za = math.log(self.lo / m) if self.lo > 0 else -np.inf
                zb = math.log(self.hi / m) if self.hi < np.inf else np.inf
            if s == 0.0:
                z = 0.0
            elif np.isfinite(za) or np.isfinite(zb):
                z = truncated_normal_ppf(u, za / s, zb / s)
            else:
                z = float(norm.ppf(u))
            v = m + s * z if k == "normal" else m * math.exp(s * z)
        return float(max(v, self.floor))


@dataclass(frozen=True)
class StudySources:
    """The texts a worker needs to rebuild the study (no shared file system required)."""

    study_file: str
    study_text: str
    scenario_file: str
    scenario_text: str
    vehicle_text: str
    profiles: tuple[tuple[str, str], ...]  # (file name, CSV text)
    scenario_winds: tuple[tuple[str, str], ...] = ()  # the scenario's profile files: (file as written, text)

    @property
    def digest(self) -> str:
        h = hashlib.sha256()
        for part in (self.study_text, self.scenario_text, self.vehicle_text, *(t for _, t in self.profiles),
                     *(x for nt in self.scenario_winds for x in nt)):
            h.update(part.encode())
        return h.hexdigest()[:16]

    def identity_components(self) -> dict[str, str]:
        """What the study's identity is made of: the simcore version and a hash of each text
        (the scenario's own wind profile files count with the scenario)."""
        from simcore import __version__

        def h(*texts: str) -> str:
            d = hashlib.sha256()
            for t in texts:  # length-prefixed: ("ab", "c") and ("a", "bc") differ
                b = t.encode()
                d.update(len(b).to_bytes(8, "little") + b)
            return d.hexdigest()[:16]

        return {"simcore_version": __version__, "study": h(self.study_text),
                "scenario": h(self.scenario_text, *(x for nt in self.scenario_winds for x in nt)),
                "vehicle": h(self.vehicle_text), "profiles": h(*(x for nt in self.profiles for x in nt))}

    @property
    def identity(self) -> str:
        """Hash of the study, scenario, vehicle and wind profile texts and the simcore version:
        runs of two studies are mixed (resumed) only when their identities are equal."""
        text = json.dumps(self.identity_components(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:32]


@dataclass(frozen=True)
class WindProfile:
    """A measured (or tabulated) profile: altitude (m), speed (m/s), direction the wind comes from (rad)."""

    name: str
    altitude_m: np.ndarray
    speed_m_s: np.ndarray
    direction_rad: np.ndarray


@dataclass(frozen=True)
class TurbulenceSpec:
    """The study's [wind.turbulence]: a turbulence component added to every run's wind with a
    per-run seed. sigma (m/s) None: MIL-F-8785C fig. 7 for `severity` at the flown altitude;
    sigma_scale multiplies the turbulence (either way); scale (m) None: MIL-F-8785C's L.
    start / length: its window in `reference` coordinates (s or m; -inf / inf: the whole window)."""

    model: str
    sigma: Distribution | None
    severity: str
    sigma_scale: Distribution
    scale: Distribution | None
    reference: str = "time"
    start: float = -math.inf
    length: float = math.inf


@dataclass(frozen=True)
class StopRule:
    """until_ci: stop when the 95 % confidence interval of the `percentile` of |peak| of
    `signal` in `case` has a half-width (hi - lo) / 2 at most `half_width` times the
    percentile, checked on the runs 0..n-1 for n = check_every, 2 check_every, ..."""

    case: str
    signal: str
    percentile: float
    half_width: float
    check_every: int = DEFAULT_CHECK_EVERY

    def describe(self) -> str:
        return f"p{self.percentile:g} of |{self.signal}| in case {self.case}"


@dataclass(frozen=True)
class Study:
    file: str
    text: str
    name: str
    scenario: Scenario
    runs: int
    seed: int
    cases: tuple[str, ...]
    runs_per_task: int
    keep_traces: tuple[int, ...]
    gust_shape: str
    buildup_start_s: float
    buildup_duration_s: float
    wind: dict[str, Distribution]
    vehicle: dict[str, Distribution]
    profiles: tuple[WindProfile, ...]
    launch_azimuth_rad: float
    sources: StudySources
    wind_mode: str = "synthetic"
    sampling: str = "random"
    scenario_turbulence: str = "per_run"
    turbulence: TurbulenceSpec | None = None
    until_ci: StopRule | None = None
    grid_tolerance: float = STUDY_GRID_TOL

    @property
    def scenario_turbulence_components(self) -> tuple[int, ...]:
        """Indices of the scenario's turbulence components."""
        return tuple(i for i, c in enumerate(self.scenario.spec.wind.components) if c.kind == "turbulence")

    @property
    def reseeds_turbulence(self) -> bool:
        """Whether runs draw turbulence seeds (the study's turbulence or the scenario's re-seeded)."""
        return self.turbulence is not None or (self.scenario_turbulence == "per_run"
                                               and bool(self.scenario_turbulence_components))


def stop_rule(study: Study, half_width: float | None = None) -> StopRule | None:
    """The study's until_ci rule, with `half_width` (the command's --until-ci) instead of its own;
    without the study key and with a half_width: p99.87 of |engine_deflection_deg| in the
    study's first case, checked every 100 runs."""
    rule = study.until_ci
    if half_width is None:
        return rule
    if not 0.0 < half_width < 1.0:
        raise ValueError(f"{half_width:g} is not a fraction in (0, 1)")
    if rule is None:
        return StopRule(study.cases[0], DEFAULT_STOP_SIGNAL, DEFAULT_STOP_PERCENTILE, float(half_width))
    return StopRule(rule.case, rule.signal, rule.percentile, float(half_width), rule.check_every)


def _distribution(f: Fields, name: str, default=None, unit: str = "", floor: float = -np.inf) -> Distribution | None:
    if not f.has(name):
        return default
    raw = f.table[name]
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        return Distribution("fixed", (f.number(name, unit=unit),), floor=floor)
    d = f.sub(name)
    kind = d.string("dist", choices=DISTRIBUTIONS)
    if kind == "normal":
        params = (d.number("mean", unit=unit), d.number("std", unit=unit, lo=0.0))
    elif kind == "uniform":
        params = (d.number("low", unit=unit), d.number("high", unit=unit))
        if params[1] < params[0]:
            raise d.error("high", f"{params[1]:g} is below low = {params[0]:g}")
    elif kind == "lognormal":
        params = (d.number("median", unit=unit, lo=0.0, lo_open=True), d.number("sigma", lo=0.0))
    else:
        params = tuple(d.array("values", unit=unit))
    lo = d.number("min", -np.inf, unit=unit) if d.has("min") else -np.inf
    hi = d.number("max", np.inf, unit=unit) if d.has("max") else np.inf
    if lo > hi or (lo == hi and kind != "choice"):
        raise d.error("max", f"{hi:g} is not above min = {lo:g}")
    if kind == "choice":  # a discrete set truncated: the values inside [min, max]
        params = tuple(v for v in params if lo <= v <= hi)
        if not params:
            raise d.error("values", f"none inside [min, max] = [{lo:g}, {hi:g}]")
        lo, hi = -np.inf, np.inf
    elif kind == "uniform" and (max(params[0], lo) > min(params[1], hi) or
                                (max(params[0], lo) == min(params[1], hi) and params[0] < params[1])):
        raise d.error("min", f"[min, max] = [{lo:g}, {hi:g}] does not overlap [low, high] = [{params[0]:g}, {params[1]:g}]")
    elif kind == "lognormal" and hi <= 0:
        raise d.error("max", f"{hi:g} leaves nothing of a lognormal (positive) distribution")
    elif kind == "normal" and params[1] == 0.0 and not lo <= params[0] <= hi:
        raise d.error("mean", f"{params[0]:g} is outside [min, max] with std = 0")
    d.done()
    return Distribution(kind, params, lo, hi, floor)


def read_sources(path: str | Path) -> StudySources:
    """Read the study file and every file it refers to (scenario, vehicle, wind profiles)."""
    path = Path(path)
    data = read_toml(path)
    study_text = path.read_text()
    s = Fields(path, data, "").sub("study")
    scen = (path.parent / s.string("scenario")).resolve()
    if not scen.is_file():
        raise s.error("scenario", f"scenario file {scen} not found (relative to the study file)")
    scen_data = read_toml(scen)
    vehicle = (scen.parent / Fields(scen, scen_data, "").sub("scenario").string("vehicle")).resolve()
    if not vehicle.is_file():
        raise DescriptionError(scen, "scenario.vehicle", f"vehicle file {vehicle} not found")
    profiles: list[tuple[str, str]] = []
    wind = data.get("wind", {})
    if isinstance(wind, dict) and "profiles_dir" in wind:
        d = (path.parent / str(wind["profiles_dir"])).resolve()
        pattern = str(wind.get("profiles_glob", "*.csv"))
        files = sorted(f for f in d.glob(pattern) if f.is_file()) if d.is_dir() and pattern else []
        if not files:
            raise DescriptionError(path, "wind.profiles_dir", f"no wind profiles {pattern} in {d}")
        profiles = [(f.name, f.read_text()) for f in files]
    return StudySources(str(path), study_text, str(scen), scen.read_text(), vehicle.read_text(), tuple(profiles),
                        _scenario_wind_files(scen, scen_data))


def _scenario_wind_files(scen: Path, data: dict) -> tuple[tuple[str, str], ...]:
    """(file as written, text) of the scenario's type = "profile" wind components (missing or
    unreadable ones are left to the scenario loader to report)."""
    wind = data.get("wind", {})
    comps = wind.get("components", []) if isinstance(wind, dict) else []
    out = []
    for c in comps if isinstance(comps, list) else []:
        if isinstance(c, dict) and c.get("type") == "profile" and isinstance(c.get("file"), str):
            try:
                out.append((c["file"], (scen.parent / c["file"]).read_text(encoding="utf-8-sig")))
            except (OSError, UnicodeDecodeError, ValueError):
                pass
    return tuple(dict(out).items())


def load_study(path: str | Path) -> Study:
    """Read and validate a study and everything it refers to."""
    return study_from_sources(read_sources(path))


def study_from_sources(src: StudySources) -> Study:
    path = Path(src.study_file)
    root = Fields(path, parse_toml(path, src.study_text), "")
    s = root.sub("study")
    name = s.string("name")
    if (problem := stem_problem(name)) is not None:
        raise s.error("name", problem.replace("<out>/<name>.h5, .mcap, .rrd", "<out>/<name>.h5 and <name>.parts"))
    s.string("scenario")
    scenario = Scenario(load_scenario(src.scenario_file, src.scenario_text, src.vehicle_text,
                                      wind_files=dict(src.scenario_winds)))
    runs = s.integer("runs", lo=1, hi=MAX_RUNS)
    seed = s.integer("seed", lo=0)
    cases = s.strings("cases", scenario.cases)
    for c in cases:
        if c not in CASES:
            raise s.error("cases", f"unknown case {c!r}; expected some of {', '.join(CASES)}")
    per_task = s.integer("runs_per_task", 50, lo=1)
    keep = s.integers("keep_traces", (), lo=0)
    sampling = s.string("sampling", "random", choices=SAMPLINGS)
    until = _stop_rule(s.sub("until_ci"), scenario, cases) if s.has("until_ci") else None
    grid_tol = s.number("grid_tolerance", STUDY_GRID_TOL, lo=MIN_GRID_TOL, hi=MAX_GRID_TOL)
    s.done()

    w = root.sub("wind", {})
    mode = w.string("mode", "profiles" if w.has("profiles_dir") else "synthetic", choices=WIND_MODES)
    for other, keys in MODE_KEYS.items():
        for k in keys:
            if other != mode and w.has(k):
                raise w.error(k, f"only used with mode = \"{other}\" (this study's wind mode is \"{mode}\")")
    shape = w.string("shape", "square", choices=("square", "one_minus_cosine")) if mode == "synthetic" else "square"
    b0 = w.number("buildup_start_s", 58.5, unit="s") if mode == "synthetic" else 58.5
    b1 = w.number("buildup_duration_s", 11.5, unit="s", lo=0.0, lo_open=True) if mode == "synthetic" else 11.5
    wind = {k: _distribution(w, k, unit=k.rsplit("_", 1)[-1]) for k in WIND_KEYS} if mode == "synthetic" else {}
    if mode == "synthetic":
        missing = [k for k in WIND_KEYS if wind[k] is None]
        if missing:
            raise w.error(missing[0], "required for the synthetic wind (mode = \"synthetic\"; or give "
                                      "wind.profiles_dir, or mode = \"scenario\" for the scenario's own wind)")
    profiles: tuple[WindProfile, ...] = ()
    azimuth = scenario.spec.wind.flight_azimuth_rad
    azimuth = float(np.radians(90.0)) if azimuth is None else float(azimuth) % (2 * np.pi)
    if mode == "profiles":
        w.string("profiles_dir")
        w.string("profiles_glob", "*.csv")
        profiles = tuple(_parse_profile(path, n, t) for n, t in src.profiles)
        if w.has("launch_azimuth_deg"):
            azimuth = float(np.radians(w.number("launch_azimuth_deg", unit="deg", lo=0.0, hi=360.0)))
    scen_turb = w.string("scenario_turbulence", "per_run", choices=SCENARIO_TURBULENCE)
    turbulence = _turbulence(w.sub("turbulence"), scenario) if w.has("turbulence") else None
    if turbulence is not None and w.has("scenario_turbulence"):
        raise w.error("scenario_turbulence", "not with [wind.turbulence], which replaces the scenario's turbulence")
    w.done()

    v = root.sub("vehicle", {})
    vehicle = {k: _distribution(v, k, Distribution("fixed", (0.0 if k == "cg_shift_m" else 1.0,)),
                                floor=0.0 if k.endswith("_scale") else -np.inf) for k in VEHICLE_KEYS}
    for k, dist in vehicle.items():  # scale factors are physical only when >= 0: draws below 0 are set to 0
        if k.endswith("_scale") and dist.fixed and dist.params[0] < 0:
            raise v.error(k, f"{dist.params[0]:g} is negative; a scale factor must be >= 0")
    cg = vehicle["cg_shift_m"]
    if scenario.vehicle.beam is not None and not (cg.fixed and cg.params[0] == 0.0):
        raise v.error("cg_shift_m", "cannot be dispersed for a vehicle with a [beam]: the loads' mass distribution "
                      "would not move with the centre of mass (remove it or use a vehicle without a beam)")
    v.done()
    root.done()
    return Study(src.study_file, src.study_text, name, scenario, runs, seed, tuple(cases), per_task, keep, shape,
                 b0, b1, wind, vehicle, profiles, azimuth, src, mode, sampling, scen_turb, turbulence, until,
                 grid_tol)


def _turbulence(t: Fields, scenario: Scenario) -> TurbulenceSpec:
    """[wind.turbulence] (docs/study_format.md)."""
    model = t.string("model", choices=MODELS)
    if t.has("sigma_m_s") and t.has("severity"):
        raise t.error("severity", "give either sigma_m_s or severity (MIL-F-8785C fig. 7 at the flown altitude), not both")
    sigma = _distribution(t, "sigma_m_s", unit="m/s", floor=0.0)
    if sigma is not None and sigma.fixed and not 0.0 < sigma.params[0] <= 50.0:
        raise t.error("sigma_m_s", f"{sigma.params[0]:g} m/s is outside (0, 50] m/s")
    severity = t.string("severity", choices=SEVERITIES) if sigma is None else ""
    sigma_scale = _distribution(t, "sigma_scale", Distribution("fixed", (1.0,)), floor=0.0)
    if sigma_scale.fixed and sigma_scale.params[0] < 0:
        raise t.error("sigma_scale", f"{sigma_scale.params[0]:g} is negative; a scale factor must be >= 0")
    scale = _distribution(t, "scale_m", unit="m", floor=1.0)
    if scale is not None and scale.fixed and not 1.0 <= scale.params[0] <= 1.0e5:
        raise t.error("scale_m", f"{scale.params[0]:g} m is outside [1, 1e5] m")
    if (t.has("start_s") or t.has("duration_s")) and (t.has("start_m") or t.has("length_m")):
        raise t.error("start_m", "give the window in flight time (start_s, duration_s) or in altitude "
                                 "(start_m, length_m), not both")
    reference, coord, length_key = ("altitude", "m", "length_m") if t.has("start_m") or t.has("length_m") \
        else ("time", "s", "duration_s")
    start, length = turbulence_window(t, coord, coord, length_key)
    t.done()
    spec = TurbulenceSpec(model, sigma, severity, sigma_scale, scale, reference, start, length)
    _check_turbulence_window(t, spec, scenario)
    return spec


def _check_turbulence_window(t: Fields, spec: TurbulenceSpec, scenario: Scenario) -> None:
    """Refuse a turbulence window outside the flight window and MIL-F-8785C defaults (severity,
    scale) where they do not hold (as the scenario loader does for its own turbulence)."""
    traj = scenario.vehicle.trajectory
    t0, t1 = scenario.t_start_s, scenario.t_end_s
    tg = np.linspace(t0, t1, 2001)
    alt = np.interp(tg, traj.time_s, traj.altitude_m)
    if spec.reference == "altitude" and np.any(np.diff(traj.altitude_m) <= 0):
        raise t.error("start_m", "an altitude window needs a strictly increasing trajectory.altitude_m")
    here = tg if spec.reference == "time" else alt
    end = spec.start + spec.length if math.isfinite(spec.length) else math.inf
    inside = (here >= spec.start) & (here <= end)
    unit = "s" if spec.reference == "time" else "m"
    if not inside.any():
        raise t.error(f"start_{unit}", f"the turbulence acts over [{spec.start:g}, {end:g}] {unit}, outside the "
                                       f"{here.min():g}..{here.max():g} {unit} flown in the window [{t0:g}, {t1:g}] s")
    if spec.sigma is None or spec.scale is None:
        active = alt[inside]
        top = float(POE_ALTITUDE_M[-1])
        if active.min() < HIGH_ALTITUDE_FROM_M or (spec.sigma is None and active.max() > top):
            what = "severity" if spec.sigma is None else "model"
            raise t.error(what, f"the MIL-F-8785C medium/high-altitude values hold from {HIGH_ALTITUDE_FROM_M:.1f} m "
                                f"(2000 ft){f' to {top:.0f} m (80000 ft, fig. 7)' if spec.sigma is None else ''}; "
                                f"the turbulence is flown at {active.min():.0f}..{active.max():.0f} m: give sigma_m_s and scale_m")


def _stop_rule(u: Fields, scenario: Scenario, cases) -> StopRule:
    """[study] until_ci = {case, signal, percentile, half_width, check_every}."""
    case = u.string("case", cases[0])
    if case not in cases:
        raise u.error("case", f"{case!r} is not one of the study's cases ({', '.join(cases)})")
    signal = u.string("signal", DEFAULT_STOP_SIGNAL)
    known = peak_signal_names(scenario, case)
    if signal not in known:
        raise u.error("signal", f"{signal!r} is not a peak signal of case {case}; expected one of {', '.join(known)}")
    q = u.number("percentile", DEFAULT_STOP_PERCENTILE, lo=0.0, lo_open=True, hi=100.0)
    if q >= 100.0:
        raise u.error("percentile", "must be below 100 (the largest value has no confidence interval)")
    half = u.number("half_width", lo=0.0, lo_open=True, hi=1.0)
    every = u.integer("check_every", DEFAULT_CHECK_EVERY, lo=1)
    u.done()
    return StopRule(case, signal, q, half, every)


def peak_signal_names(scenario: Scenario, case: str) -> list[str]:
    """The summary (peak) signals a case of the scenario records (signals.py KINDS: slosh signals
    only with slosh, bending ones only elastic, loads only with a [beam])."""
    from simcore.signals import KINDS

    bending, slosh = CASE_FLAGS[case]
    v = scenario.vehicle
    out = []
    for k in KINDS:
        if not k.summary:
            continue
        if k.group == "loads" and v.beam is None:
            continue
        if "{tank}" in k.name:
            out += [k.name.format(tank=n) for n in v.slosh_names] if slosh else []
        elif "{mode}" in k.name:
            out += [k.name.format(mode=m) for m in range(1, int(v.n_bending_modes) + 1)] if bending else []
        elif "{" not in k.name:
            out.append(k.name)
    return out


def _parse_profile(study_file: Path, name: str, text: str) -> WindProfile:
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    header = [h.strip() for h in lines[0].split(",")] if lines else []
    need = ["altitude_m", "speed_m_s", "direction_deg"]
    where = f"{study_file.parent}/{name}"
    if header[:3] != need:
        raise DescriptionError(where, "header", f"expected the columns {', '.join(need)}, got {', '.join(header) or 'nothing'}")
    try:
        rows = np.array([[float(v) for v in ln.split(",")[:3]] for ln in lines[1:]])
    except ValueError as exc:
        raise DescriptionError(where, "rows", f"not numbers ({exc})") from None
    if rows.ndim != 2 or rows.shape[0] < 2:
        raise DescriptionError(where, "rows", "needs at least two rows")
    if np.any(np.diff(rows[:, 0]) <= 0):
        raise DescriptionError(where, "altitude_m", "must be strictly increasing")
    if np.any(rows[:, 1] < 0):
        raise DescriptionError(where, "speed_m_s", "must not be negative")
    return WindProfile(name, rows[:, 0], rows[:, 1], np.radians(rows[:, 2]))
