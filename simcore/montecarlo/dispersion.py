"""Draw a run's dispersed values and apply them to the compiled models.

`draw(study, run_id)` depends only on (study seed, run id): sampling "random" uses a
generator seeded by them, "lhs" / "sobol" the run's row of a scrambled design seeded by the
study seed (run id r is row r whatever the batching), and the turbulence seed comes from
SeedSequence([seed, run id, TURBULENCE_STREAM]). The same run therefore gets the same values
with any number of workers and any runs_per_task. `dispersed_model(base, study, values)`
changes only plain arrays of the compiled model (coefficient columns, wind table; the system
tables follow from the columns on the base model's grid), so the kernel never recompiles.

The run's wind (`run_wind`) by wind mode (docs/study_format.md):
- synthetic: the study's build-up + gust replace the scenario's mean wind (every component
  but turbulence);
- profiles: a measured profile's head-wind component replaces it;
- scenario: the scenario's own components are kept as written;
and in every mode the scenario's turbulence is kept (re-seeded per run with
scenario_turbulence = "per_run", as written with "fixed", dropped with "off") unless the study
gives [wind.turbulence], which replaces it by the study's turbulence with a per-run seed.
"""

from __future__ import annotations

import math
import threading
import warnings
from dataclasses import replace
from functools import lru_cache

import numpy as np

from simcore.description.scenario import Wind, WindComponent
from simcore.model import layout as L
from simcore.model.compile import CompiledModel, kink_breakpoints, normal_wind_tables, interval_slopes
from simcore.model.wind import WindTable
from simcore.model.turbulence import SCALE_M
from simcore.montecarlo.study import LHS_BLOCK_MAX, VEHICLE_KEYS, WIND_KEYS, Distribution, Study

TURBULENCE_STREAM = 0x7475_7262  # "turb": the turbulence seeds' own stream of (seed, run id)
SOBOL_STREAM = 0x736F_626C  # "sobl"
LHS_STREAM = 0x6C68_7363  # "lhsc"
SEED_BITS = 53
"""Turbulence seeds are below 2**53, so the recorded value (a float64 parameter) is exact."""


def parameter_names(study: Study) -> list[str]:
    """Names of the recorded per-run values (the columns of the parameter table)."""
    wind = {"profiles": ["profile_index"], "synthetic": list(WIND_KEYS), "scenario": []}[study.wind_mode]
    return wind + list(VEHICLE_KEYS) + turbulence_names(study)


def turbulence_names(study: Study) -> list[str]:
    """The recorded turbulence values of a run: the study turbulence's sigma (when given in m/s),
    sigma scale and scale length, and the seed (also when only the scenario's turbulence is re-seeded)."""
    t = study.turbulence
    names = []
    if t is not None:
        names += (["turbulence_sigma_m_s"] if t.sigma is not None else []) + ["turbulence_sigma_scale", "turbulence_scale_m"]
    if study.reseeds_turbulence:
        names.append("turbulence_seed")
    return names


def sampled(study: Study) -> list[tuple[str, Distribution]]:
    """The dispersed (not fixed) quantities in their draw order: one dimension each of an
    lhs / sobol design (profile_index: a choice among the profiles)."""
    out: list[tuple[str, Distribution]] = []
    if study.wind_mode == "profiles":
        out.append(("profile_index", Distribution("choice", tuple(float(i) for i in range(len(study.profiles))))))
    elif study.wind_mode == "synthetic":
        out += [(k, study.wind[k]) for k in WIND_KEYS]
    out += [(k, study.vehicle[k]) for k in VEHICLE_KEYS]
    out += _turbulence_distributions(study)
    return [(k, d) for k, d in out if not d.fixed and not (d.kind == "choice" and len(d.params) == 1)]


def _turbulence_distributions(study: Study) -> list[tuple[str, Distribution]]:
    t = study.turbulence
    if t is None:
        return []
    scale = t.scale if t.scale is not None else Distribution("fixed", (SCALE_M[t.model],))
    return ([("turbulence_sigma_m_s", t.sigma)] if t.sigma is not None else []) + \
        [("turbulence_sigma_scale", t.sigma_scale), ("turbulence_scale_m", scale)]


def turbulence_seed(seed: int, run_id: int) -> int:
    """The turbulence seed of run `run_id` (below 2**53): SeedSequence([seed, run id, stream])."""
    a, b = np.random.SeedSequence([int(seed), int(run_id), TURBULENCE_STREAM]).generate_state(2, np.uint32)
    return ((int(a) << 32) | int(b)) & ((1 << SEED_BITS) - 1)


def draw(study: Study, run_id: int) -> dict[str, float]:
    """The dispersed values of run `run_id` (units in the study key names)."""
    return draws(study, [run_id])[0]


def draws(study: Study, run_ids) -> list[dict[str, float]]:
    """The dispersed values of each of `run_ids` (each as `draw` gives it alone)."""
    run_ids = [int(r) for r in run_ids]
    dims = sampled(study)
    if study.sampling == "random" or not dims:
        rows = [_random_draw(study, r) for r in run_ids]
    else:
        u = design_points(study, run_ids, len(dims))
        rows = []
        for r, ur in zip(run_ids, u):
            values = _fixed_values(study)
            values.update({k: d.ppf(x) for (k, d), x in zip(dims, ur)})
            rows.append(values)
    if study.reseeds_turbulence:
        for r, values in zip(run_ids, rows):
            values["turbulence_seed"] = float(turbulence_seed(study.seed, r))
    names = parameter_names(study)
    return [{n: float(v[n]) for n in names} for v in rows]


def _random_draw(study: Study, run_id: int) -> dict[str, float]:
    """sampling = "random": the run's own generator, the values in the order of `sampled` (the
    order of earlier simcore versions for the wind and vehicle values)."""
    rng = np.random.default_rng([study.seed, run_id])
    out: dict[str, float] = {}
    if study.wind_mode == "profiles":
        out["profile_index"] = float(rng.integers(len(study.profiles)))
    elif study.wind_mode == "synthetic":
        for k in WIND_KEYS:
            out[k] = study.wind[k].draw(rng)
    for k in VEHICLE_KEYS:
        out[k] = study.vehicle[k].draw(rng)
    for k, d in _turbulence_distributions(study):
        out[k] = d.draw(rng)
    return out


def _fixed_values(study: Study) -> dict[str, float]:
    """Every value at its fixed value (the dispersed ones are then set from the design)."""
    out = {"profile_index": 0.0} if study.wind_mode == "profiles" else {}
    if study.wind_mode == "synthetic":
        out.update({k: study.wind[k].params[0] for k in WIND_KEYS})
    out.update({k: study.vehicle[k].params[0] for k in VEHICLE_KEYS})
    out.update({k: d.params[0] for k, d in _turbulence_distributions(study)})
    return out


def design_points(study: Study, run_ids: list[int], d: int) -> np.ndarray:
    """Rows of the study's scrambled design in (0, 1)^d, one per run id.

    sobol: point r of the scrambled Sobol' sequence (scipy.stats.qmc.Sobol, scrambled with a
    generator seeded by the study seed); lhs: row r % B of Latin hypercube block r // B,
    B = min(runs, LHS_BLOCK_MAX) (scipy.stats.qmc.LatinHypercube, scrambled, each block seeded
    by (seed, block)): any B consecutive blocks' runs are a Latin hypercube of B points.
    """
    out = np.empty((len(run_ids), d))
    if study.sampling == "sobol":
        ids = np.asarray(run_ids, dtype=np.int64)
        lo, hi = int(ids.min()), int(ids.max())
        if hi - lo + 1 <= 4 * ids.size + 64:  # a contiguous stretch (the usual batch): one call
            pts = _sobol(d, study.seed, lo, hi - lo + 1)
            return pts[ids - lo]
        for i, r in enumerate(run_ids):
            out[i] = _sobol(d, study.seed, r, 1)[0]
        return out
    block = min(study.runs, LHS_BLOCK_MAX)
    for i, r in enumerate(run_ids):
        out[i] = _lhs_block(d, study.seed, r // block, block)[r % block]
    return out


def _qmc_rng(seed: int, *stream: int) -> np.random.Generator:
    return np.random.default_rng([int(seed), *stream])


def _sobol(d: int, seed: int, first: int, count: int) -> np.ndarray:
    from scipy.stats import qmc

    with warnings.catch_warnings():  # balance properties hold for 2^m points from 0; a run is one point
        warnings.simplefilter("ignore")
        try:
            engine = qmc.Sobol(d, scramble=True, rng=_qmc_rng(seed, SOBOL_STREAM))
        except TypeError:  # scipy < 1.15
            engine = qmc.Sobol(d, scramble=True, seed=_qmc_rng(seed, SOBOL_STREAM))
        if first:
            engine.fast_forward(first)
        return engine.random(count)


@lru_cache(maxsize=4)
def _lhs_block(d: int, seed: int, block: int, n: int) -> np.ndarray:
    from scipy.stats import qmc

    try:
        engine = qmc.LatinHypercube(d, scramble=True, rng=_qmc_rng(seed, LHS_STREAM, block))
    except TypeError:  # scipy < 1.15
        engine = qmc.LatinHypercube(d, scramble=True, seed=_qmc_rng(seed, LHS_STREAM, block))
    pts = engine.random(n)
    pts.setflags(write=False)
    return pts


# --- the run's wind ---------------------------------------------------------------------------
def run_wind(study: Study, values: dict[str, float]) -> Wind:
    """The wind of one run (see the module docstring for what each wind mode keeps)."""
    base = study.scenario.spec.wind
    traj = study.scenario.vehicle.trajectory
    seed = int(values["turbulence_seed"]) if "turbulence_seed" in values else None
    turbulence: list[tuple[WindComponent, str]] = []  # (component, the reference of its coordinates)
    if study.turbulence is None and study.scenario_turbulence != "off":
        for k, i in enumerate(study.scenario_turbulence_components):
            c = base.components[i]
            if study.scenario_turbulence == "per_run":
                c = replace(c, seed=seed + k)
            turbulence.append((c, base.reference))
    elif study.turbulence is not None:
        t = study.turbulence
        sigma = values["turbulence_sigma_m_s"] if t.sigma is not None else None
        turbulence.append((WindComponent("turbulence", t.start, t.length, model=t.model, sigma=sigma,
                                         scale=values["turbulence_scale_m"], severity=t.severity, seed=seed),
                           t.reference))
    if study.wind_mode == "synthetic":
        reference = "time"
        mean = [WindComponent("buildup", study.buildup_start_s, study.buildup_duration_s, values["peak_speed_m_s"])]
        kind = "square_gust" if study.gust_shape == "square" else "one_minus_cosine"
        mean.append(WindComponent(kind, values["gust_onset_s"], values["gust_duration_s"], values["gust_speed_m_s"]))
    elif study.wind_mode == "profiles":
        reference = base.reference
        p = study.profiles[int(values["profile_index"])]
        head = p.speed_m_s * np.cos(p.direction_rad - study.launch_azimuth_rad)  # wind from ahead: + (head wind)
        mean = [WindComponent("profile", points=tuple(map(float, p.altitude_m)), speeds=tuple(map(float, head)),
                              file=p.name)]
    else:
        reference = base.reference
        mean = [c for c in base.components if c.kind != "turbulence"]
    comps = mean + [_window_in(c, ref, reference, traj) for c, ref in turbulence]
    if study.wind_mode == "scenario" and study.turbulence is None:  # keep the scenario's order of components
        it = iter(comps[len(mean):])
        comps = [next(it) if c.kind == "turbulence" else c for c in base.components
                 if c.kind != "turbulence" or study.scenario_turbulence != "off"]
    return Wind(reference, base.sign, base.gust_penetration, tuple(comps), base.flight_azimuth_rad)


def _window_in(c: WindComponent, ref: str, to: str, traj) -> WindComponent:
    """Turbulence component c with its window [start, start + length] given in `ref`
    coordinates expressed in `to` coordinates (flight time s / altitude m, through the
    trajectory; infinite ends stay infinite)."""
    if ref == to or (not math.isfinite(c.start) and not math.isfinite(c.length)):
        return c
    end = c.start + c.length if math.isfinite(c.length) else math.inf
    tn, h = np.asarray(traj.time_s, dtype=float), np.asarray(traj.altitude_m, dtype=float)

    def conv(u: float) -> float:
        if not math.isfinite(u):
            return u
        return float(np.interp(u, h, tn) if ref == "altitude" else np.interp(u, tn, h))

    a, b = conv(c.start), conv(end)
    return replace(c, start=a, length=(b - a) if math.isfinite(b) else math.inf)


WIND_TABLES_KEPT = 32
_WIND_TABLES: dict[tuple[int, Wind], tuple[object, WindTable]] = {}
_WIND_LOCK = threading.Lock()


def _wind_tables(spec, wind: Wind) -> WindTable:
    """`normal_wind_tables` of a run's wind, kept for the last WIND_TABLES_KEPT winds: the
    cases of one run share it (the table does not depend on the case)."""
    key = (id(spec), wind)
    with _WIND_LOCK:  # the batch's threads share the store
        hit = _WIND_TABLES.get(key)
    if hit is None or hit[0] is not spec:
        hit = (spec, normal_wind_tables(spec, wind))
        with _WIND_LOCK:
            _WIND_TABLES[key] = hit
            while len(_WIND_TABLES) > WIND_TABLES_KEPT:
                del _WIND_TABLES[next(iter(_WIND_TABLES))]
    return hit[1]


def _x_columns(model: CompiledModel) -> list[int]:
    return _station_columns(int(model.layout[L.L_NS]), int(model.layout[L.L_NA]))


def _station_columns(ns: int, na: int) -> list[int]:
    """The coefficient columns that are body stations (m) with ns slosh modes and na
    aerodynamic stations: the cg shift moves each."""
    cols = [L.C_XE, L.C_XD, L.C_XG, L.C_XR, L.C_XA, L.C_XN]
    cols += [L.slosh_base(s) + 1 for s in range(ns)] + [L.aero_base(ns, i) for i in range(na)]
    return cols


SCALED = ("slosh_damping_scale", "cn_alpha_scale", "thrust_scale", "gain_scale")
"""The dispersed factors of coefficient columns (`_scaled_columns`)."""


@lru_cache(maxsize=64)
def _scaled_columns(ns: int, na: int) -> tuple[np.ndarray, np.ndarray]:
    """(columns, index into SCALED of each one's factor) for ns slosh modes and na aerodynamic
    stations: the slosh damping ratios, the normal-force slopes, the thrust and the control
    gains. Each column once, none a station column (`_x_columns`), so one fancy-indexed
    product equals scaling them one by one, before or after the cg shift."""
    cols = [(L.slosh_base(s) + 3, 0) for s in range(ns)] + [(L.aero_base(ns, i) + 1, 1) for i in range(na)]
    cols += [(L.C_F, 2), (L.C_F2, 2), (L.C_A0, 3), (L.C_A1, 3)]
    c, k = (np.array(v, dtype=np.int64) for v in zip(*cols))
    stations = set(_station_columns(ns, na))
    assert len(set(c.tolist())) == c.size and not stations & set(c.tolist())
    return c, k


def dispersed_table(base: CompiledModel, values: dict[str, float]) -> np.ndarray:
    """The base model's coefficient table with the run's vehicle dispersions: the scaled
    columns (`_scaled_columns`) times their factors, every station cg_shift_m (m) further aft
    (the cg forward by that much)."""
    ns, na = int(base.layout[L.L_NS]), int(base.layout[L.L_NA])
    cols, which = _scaled_columns(ns, na)
    tab = base.table.copy()
    tab[:, cols] *= np.array([values[k] for k in SCALED])[which]
    tab[:, _station_columns(ns, na)] += values["cg_shift_m"]
    return tab


def _run_wind_parts(study: Study, values: dict[str, float], shared: dict | None):
    """(wind table, wind values m/s, turbulence part m/s, whether it has turbulence) of the
    run's wind, or None for the scenario's own wind; kept in `shared` (one run's cases share
    it) when given."""
    if shared is not None and "wind" in shared:
        return shared["wind"]
    spec = study.scenario.spec
    wind = run_wind(study, values)
    parts = None
    if wind != spec.wind:
        w = _wind_tables(spec, wind)
        wv, turb = w.values, w.turbulence
        k = values.get("turbulence_sigma_scale", 1.0)
        if study.turbulence is not None and k != 1.0:  # every turbulence in the table is the study's: linear in sigma
            wv, turb = w.values + (k - 1.0) * turb, k * turb
        parts = (w, wv, turb, any(c.kind == "turbulence" for c in wind.components))
    if shared is not None:
        shared["wind"] = parts
    return parts


def dispersed_model(base: CompiledModel, study: Study, values: dict[str, float],
                    shared: dict | None = None) -> CompiledModel:
    """`base` with the run's wind and vehicle dispersions applied (a new model; base unchanged).

    Its wind table holds the run's wind; `wind_turbulence` its turbulence part (for the
    wind_turbulence_m_s trace), times turbulence_sigma_scale for the study's turbulence.
    `shared`: a dict kept for one run's cases (the same `values`), which then share the run's
    wind and its breakpoints instead of forming them per case."""
    tab = dispersed_table(base, values)
    # the system tables are rebuilt from the dispersed table on the base model's grid when the
    # run is integrated (CompiledModel.system: no refinement search per run); an unchanged
    # table (only the wind dispersed) keeps the base model's tables
    if np.array_equal(tab.view(np.int64), base.table.view(np.int64)):  # bit for bit (NaN columns included)
        base.system  # noqa: B018 - built once on the base model, then shared by CompiledModel.replace
        table = {}
    else:
        table = dict(table=tab, slope=interval_slopes(base.t_nodes, tab), grid_t=base.grid)
    parts = _run_wind_parts(study, values, shared)
    if parts is None:  # the scenario's own wind, as compiled
        return base.replace(**table)
    w, wv, turb, has_turbulence = parts
    key = ("breakpoints", base.t_nodes.tobytes())
    bps = None if shared is None else shared.get(key)
    if bps is None:
        bps = kink_breakpoints(base.t_nodes, study.scenario.spec, w.kinks)
        if shared is not None:
            shared[key] = bps
    return base.replace(**table, wind_t=w.times, wind_v=wv, breakpoints=bps,
                        wind_turbulence=(wv, turb) if has_turbulence else None)
