"""Monte Carlo wind studies: wind modes that keep the scenario's winds, study turbulence with
per-run seeds (the same with 1 or 2 workers and any batching), the until_ci stopping rule,
lhs / sobol sampling and truncated distributions, confidence intervals in the report, the
study format document and the bundled design-winds study.

Studies run in this process (run_batch, run_study(..., inline=True)) except one small
comparison with two Dask workers.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import h5py
import numpy as np
import pytest
from scipy import stats as sps

import simcore.commands.montecarlo as mc_command
from builders import scenario_dict, study_dict, write_study
from simcore.bundled import resolve
from simcore.cli import main
from simcore.description import DescriptionError
from simcore.montecarlo.batch import BatchResult, base_models, run_batch
from simcore.montecarlo.dispersion import dispersed_model, draw, draws, run_wind
from simcore.montecarlo.execute import StudyInterrupted, run_study
from simcore.montecarlo.replay import replay_run
from simcore.montecarlo.results import PartStore, order_statistic_ranks, percentile_ci, statistics
from simcore.montecarlo.study import load_study, study_from_sources, truncated_normal_ppf

ROOT = Path(__file__).resolve().parent.parent
T = np.linspace(5.5, 14.5, 91)  # inside the synthetic scenario's window (5-15 s)


def _scenario_with_turbulence() -> dict:
    """The synthetic scenario with a design profile (against altitude) and frozen turbulence."""
    sc = scenario_dict()
    sc["wind"]["components"] = [
        {"type": "design_profile", "percentile": 95, "peak_altitude_m": 12000.0, "gust_speed_m_s": 5.0,
         "gust_thickness_m": 300.0},
        {"type": "turbulence", "model": "dryden", "sigma_m_s": 2.0, "scale_m": 500.0, "seed": 3}]
    return sc


def _study(tmp: Path, wind: dict, runs: int = 6, scenario: dict | None = None, **study_keys):
    s = study_dict(runs=runs)
    s["study"].update({"cases": ["rigid"], "keep_traces": [], **study_keys})
    s["wind"] = wind
    tmp.mkdir(parents=True, exist_ok=True)
    return load_study(write_study(tmp, s, scenario))


def _synthetic_wind(**extra) -> dict:
    return {**study_dict()["wind"], **extra}


def _parts(wt, wv, model):
    """(deterministic part, turbulence part) of a model's normal wind at T."""
    turb = model.turbulence_at(T)
    return np.interp(T, wt, wv) - turb, turb


# -- 1. wind modes: the scenario's winds the study does not replace are kept -------------------

def test_scenario_mode_keeps_the_scenario_wind_and_reseeds_its_turbulence_per_run(tmp_path):
    study = _study(tmp_path, {"mode": "scenario"}, scenario=_scenario_with_turbulence())
    base = base_models(study)["rigid"]
    base_det, base_turb = _parts(base.wind_t, base.wind_v, base)
    assert np.std(base_turb) > 0.3 and np.ptp(base_det) > 10  # the scenario has both
    turbs = []
    for run in range(3):
        m = dispersed_model(base, study, draw(study, run))
        det, turb = _parts(m.wind_t, m.wind_v, m)
        np.testing.assert_allclose(det, base_det, atol=1e-9)  # the design profile is kept as written
        assert 0.3 < np.std(turb) < 6.0  # sigma = 2 m/s turbulence ...
        assert not np.allclose(turb, base_turb)  # ... with a new field per run
        turbs.append(turb)
    assert not np.allclose(turbs[0], turbs[1]) and not np.allclose(turbs[1], turbs[2])
    kinds = [c.kind for c in run_wind(study, draw(study, 0)).components]
    assert kinds == ["design_profile", "turbulence"]

    fixed = _study(tmp_path / "fixed", {"mode": "scenario", "scenario_turbulence": "fixed"},
                   scenario=_scenario_with_turbulence())
    m = dispersed_model(base, fixed, draw(fixed, 1))
    np.testing.assert_array_equal(m.wind_v, base.wind_v)  # exactly the scenario's wind
    off = _study(tmp_path / "off", {"mode": "scenario", "scenario_turbulence": "off"},
                 scenario=_scenario_with_turbulence())
    m = dispersed_model(base, off, draw(off, 1))
    assert m.wind_turbulence is None
    np.testing.assert_allclose(np.interp(T, m.wind_t, m.wind_v), base_det, atol=1e-9)


def test_scenario_mode_carries_the_scenarios_own_profile_files_to_the_workers(tmp_path):
    sc = scenario_dict()
    sc["wind"]["flight_azimuth_deg"] = 90.0
    sc["wind"]["components"] = [{"type": "profile", "file": "jet.csv"}]
    (tmp_path / "jet.csv").write_text("altitude_m,speed_m_s,direction_deg\n0,0,90\n10000,50,90\n20000,10,90\n")
    study = _study(tmp_path, {"mode": "scenario"}, scenario=sc)
    assert dict(study.sources.scenario_winds) == {"jet.csv": (tmp_path / "jet.csv").read_text()}
    (tmp_path / "jet.csv").unlink()  # a worker rebuilds the study from the texts alone
    again = study_from_sources(study.sources)
    assert run_wind(again, draw(again, 0)) == again.scenario.spec.wind
    base = base_models(again)["rigid"]
    np.testing.assert_array_equal(dispersed_model(base, again, draw(again, 0)).wind_v, base.wind_v)


def test_synthetic_and_profile_modes_replace_the_mean_wind_but_keep_the_scenario_turbulence(tmp_path):
    study = _study(tmp_path, _synthetic_wind(), scenario=_scenario_with_turbulence())
    assert study.wind_mode == "synthetic"
    base = base_models(study)["rigid"]
    values = draw(study, 2)
    wind = run_wind(study, values)
    assert [c.kind for c in wind.components] == ["buildup", "square_gust", "turbulence"]
    assert wind.components[2].seed == int(values["turbulence_seed"])
    m = dispersed_model(base, study, values)
    assert np.std(m.turbulence_at(T)) > 0.3  # not lost (it was before: the whole wind was replaced)

    (tmp_path / "p" / "winds").mkdir(parents=True)
    rows = "altitude_m,speed_m_s,direction_deg\n0,0,90\n8000,40,90\n12000,60,90\n20000,20,90\n"
    (tmp_path / "p" / "winds" / "a.csv").write_text(rows)
    prof = _study(tmp_path / "p", {"profiles_dir": "winds", "launch_azimuth_deg": 90.0},
                  scenario=_scenario_with_turbulence())
    assert prof.wind_mode == "profiles"
    wind = run_wind(prof, draw(prof, 0))
    assert [c.kind for c in wind.components] == ["profile", "turbulence"]
    m = dispersed_model(base, prof, draw(prof, 0))
    traj = prof.scenario.vehicle.trajectory
    head = np.interp(np.interp(T, traj.time_s, traj.altitude_m), [0, 8000, 12000, 20000], [0, 40, 60, 20])
    det, turb = _parts(m.wind_t, m.wind_v, m)
    np.testing.assert_allclose(det, head * np.sin(np.interp(T, traj.time_s, traj.flight_path_angle_rad)),
                               rtol=1e-6, atol=1e-6)
    assert np.std(turb) > 0.3


def test_study_turbulence_replaces_the_scenarios_and_disperses_sigma(tmp_path):
    turb = {"model": "von_karman", "sigma_m_s": {"dist": "uniform", "low": 1.0, "high": 3.0}, "scale_m": 700.0,
            "start_s": 8.0, "duration_s": 4.0}
    study = _study(tmp_path, _synthetic_wind(turbulence=turb), runs=40, scenario=_scenario_with_turbulence())
    sig = np.array([draw(study, r)["turbulence_sigma_m_s"] for r in range(40)])
    assert np.all((sig >= 1.0) & (sig <= 3.0)) and np.ptp(sig) > 1.0
    values = draw(study, 3)
    (c,) = [c for c in run_wind(study, values).components if c.kind == "turbulence"]  # one: the study's
    assert (c.model, c.sigma, c.scale, c.seed) == ("von_karman", values["turbulence_sigma_m_s"], 700.0,
                                                   int(values["turbulence_seed"]))
    m = dispersed_model(base_models(study)["rigid"], study, values)
    tu = m.turbulence_at(T)
    assert np.all(tu[(T < 7.99) | (T > 12.01)] == 0) and np.std(tu[(T > 8.2) & (T < 11.8)]) > 0.2  # its window

    # severity with a dispersed scale factor: the turbulence part scales with it, nothing else does
    sev = {"model": "dryden", "severity": "moderate", "start_m": 8000.0, "length_m": 4000.0}
    one = _study(tmp_path / "one", _synthetic_wind(turbulence=sev))
    two = _study(tmp_path / "two", _synthetic_wind(turbulence={**sev, "sigma_scale": 2.0}))
    base = base_models(one)["rigid"]
    v1, v2 = draw(one, 1), draw(two, 1)
    assert v1["turbulence_seed"] == v2["turbulence_seed"] and v2["turbulence_sigma_scale"] == 2.0
    m1, m2 = dispersed_model(base, one, v1), dispersed_model(base, two, v2)
    d1, t1 = _parts(m1.wind_t, m1.wind_v, m1)
    d2, t2 = _parts(m2.wind_t, m2.wind_v, m2)
    np.testing.assert_allclose(t2, 2.0 * t1, atol=1e-12)
    np.testing.assert_allclose(d2, d1, atol=1e-9)
    traj = one.scenario.vehicle.trajectory
    h = np.interp(T, traj.time_s, traj.altitude_m)
    assert np.all(t1[(h < 7990) | (h > 12010)] == 0) and np.std(t1[(h > 8100) & (h < 11900)]) > 0.2  # altitude window


def test_a_runs_cases_sharing_its_wind_equal_the_cases_dispersed_alone(tmp_path):
    from simcore.model import layout as L

    study = _study(tmp_path, _synthetic_wind(), runs=4, scenario=_scenario_with_turbulence(),
                   cases=["rigid", "rigid_slosh", "elastic_slosh"])
    models = base_models(study)
    for run in range(4):
        values = draw(study, run)
        shared = {}
        for case, base in models.items():
            alone, together = dispersed_model(base, study, values), dispersed_model(base, study, values, shared)
            for field in ("table", "slope", "wind_t", "wind_v", "breakpoints"):
                np.testing.assert_array_equal(getattr(alone, field), getattr(together, field))
            # the dispersed table, column by column: factors on their columns, the cg shift on the stations
            ns, na = int(base.layout[L.L_NS]), int(base.layout[L.L_NA])
            ref = base.table.copy()
            for s in range(ns):
                ref[:, L.slosh_base(s) + 3] *= values["slosh_damping_scale"]
            for i in range(na):
                ref[:, L.aero_base(ns, i) + 1] *= values["cn_alpha_scale"]
                ref[:, L.aero_base(ns, i)] += values["cg_shift_m"]
            for s in range(ns):
                ref[:, L.slosh_base(s) + 1] += values["cg_shift_m"]
            ref[:, [L.C_XE, L.C_XD, L.C_XG, L.C_XR, L.C_XA, L.C_XN]] += values["cg_shift_m"]
            ref[:, [L.C_F, L.C_F2]] *= values["thrust_scale"]
            ref[:, [L.C_A0, L.C_A1]] *= values["gain_scale"]
            np.testing.assert_array_equal(together.table, ref)
            assert not np.array_equal(together.table, base.table)  # the run is dispersed
        assert shared["wind"] is not None and len(shared) == 2  # one wind, one set of breakpoints for the cases


def test_wind_keys_of_another_mode_and_doubled_turbulence_are_refused(tmp_path):
    with pytest.raises(DescriptionError, match="only used with mode = \"synthetic\""):
        _study(tmp_path / "a", {"mode": "scenario", "peak_speed_m_s": 30.0})
    with pytest.raises(DescriptionError, match="only used with mode = \"profiles\""):
        _study(tmp_path / "b", _synthetic_wind(launch_azimuth_deg=90.0))
    with pytest.raises(DescriptionError, match="replaces the scenario's turbulence"):
        _study(tmp_path / "c", {"mode": "scenario", "scenario_turbulence": "fixed",
                                "turbulence": {"model": "dryden", "sigma_m_s": 1.0}})
    with pytest.raises(DescriptionError, match="outside"):
        _study(tmp_path / "d", _synthetic_wind(turbulence={"model": "dryden", "sigma_m_s": 1.0, "start_s": 30.0}))
    with pytest.raises(DescriptionError, match="not a peak signal of case rigid"):
        _study(tmp_path / "e", _synthetic_wind(), until_ci={"case": "rigid", "signal": "slosh_lox_m", "half_width": 0.1})


# -- 2. turbulence seeds from (seed, run id): the same with 1 or 2 workers, any batching ----------

def test_turbulence_is_bit_identical_with_one_or_two_workers_and_differs_between_runs(tmp_path):
    turb = {"model": "dryden", "sigma_m_s": {"dist": "normal", "mean": 2.0, "std": 0.5, "min": 0.5}, "scale_m": 500.0}

    def study(where, per_task):
        return _study(tmp_path / where, _synthetic_wind(turbulence=turb), runs=6, runs_per_task=per_task,
                      keep_traces=[0, 1, 5])

    inline = run_study(study("inline", 4), tmp_path / "inline" / "out", inline=True, progress=False)
    dask = run_study(study("dask", 1), tmp_path / "dask" / "out", workers=2, progress=False)
    assert inline.runs == dask.runs == 6 and inline.failed == dask.failed == 0
    a = PartStore(tmp_path / "inline" / "out" / "synthetic_mc.parts").merged()
    b = PartStore(tmp_path / "dask" / "out" / "synthetic_mc.parts").merged()
    np.testing.assert_array_equal(a.params, b.params)
    for name, (v, t) in a.peaks["rigid"].items():
        np.testing.assert_array_equal(v, b.peaks["rigid"][name][0], err_msg=name)
        np.testing.assert_array_equal(t, b.peaks["rigid"][name][1], err_msg=name)
    seeds = a.params[:, a.param_names.index("turbulence_seed")]
    for r, s in enumerate(seeds):  # SeedSequence([study seed, run id, stream]): nothing of the batching
        assert s == float(draw(study("inline", 4), r)["turbulence_seed"])
    assert np.unique(seeds).size == 6
    tu = {r: a.traces[r]["rigid"][1]["wind_turbulence_m_s"] for r in (0, 1, 5)}
    np.testing.assert_array_equal(tu[1], b.traces[1]["rigid"][1]["wind_turbulence_m_s"])
    assert np.std(tu[0]) > 0.2 and not np.allclose(tu[0], tu[1]) and not np.allclose(tu[1], tu[5])
    replayed = replay_run(study("inline", 4), 5).trace("rigid")["wind_turbulence_m_s"]  # a run alone: the same field
    np.testing.assert_array_equal(replayed, tu[5])


# -- 3. the until_ci stopping rule ---------------------------------------------------------------

def _ci_by_hand(x: np.ndarray, q: float) -> tuple[float, float]:
    """The equal-tailed binomial order-statistic interval, written out for the test."""
    n, p = x.size, q / 100.0
    x = np.sort(x)
    j = max((j for j in range(1, n + 1) if sps.binom.cdf(j - 1, n, p) <= 0.025), default=0)
    k = min((k for k in range(1, n + 1) if sps.binom.sf(k - 1, n, p) <= 0.025), default=n + 1)
    return (x[j - 1] if j else -np.inf), (x[k - 1] if k <= n else np.inf)


def test_until_ci_stops_at_the_first_checkpoint_with_a_narrow_enough_interval(tmp_path, capsys, monkeypatch):
    rule = {"case": "rigid", "signal": "engine_deflection_deg", "percentile": 90.0, "half_width": 0.05,
            "check_every": 10}
    limit = 150
    first = _study(tmp_path / "a", _synthetic_wind(), runs=limit, runs_per_task=7, until_ci=rule)
    all_runs = run_batch(first, range(limit))
    peak = np.abs(all_runs.peaks["rigid"]["engine_deflection_deg"][0])
    expected = None
    for n in range(10, limit + 1, 10):
        lo, hi = _ci_by_hand(peak[:n], 90.0)
        if np.isfinite(hi) and 0.5 * (hi - lo) <= 0.05 * np.percentile(peak[:n], 90.0):
            expected = n
            break
    assert expected is not None and 20 <= expected < limit  # the rule has something to do

    out = run_study(first, tmp_path / "a" / "out", inline=True, progress=False)
    assert out.stopping["met"] and out.stopping["runs"] == expected and out.runs == expected
    assert out.runs_requested == expected and out.status == "complete"
    assert out.stopping["relative_half_width"] <= 0.05
    with h5py.File(out.results_h5) as f:
        assert f.attrs["runs"] == expected and json.loads(f.attrs["stopping"])["runs"] == expected
        np.testing.assert_array_equal(np.abs(f["peaks/rigid/engine_deflection_deg/value"][()]), peak[:expected])
    # other batching, the same stop; a wider --until-ci stops earlier, a tiny one runs to the limit
    other = _study(tmp_path / "b", _synthetic_wind(), runs=limit, runs_per_task=3, until_ci=rule)
    assert run_study(other, tmp_path / "b" / "out", inline=True, progress=False).runs == expected
    wide = run_study(other, tmp_path / "b" / "wide", inline=True, progress=False, until_ci=0.2)
    assert wide.runs < expected and wide.stopping["half_width"] == 0.2
    never = run_study(other, tmp_path / "b" / "never", inline=True, progress=False, until_ci=1e-6, runs=30)
    def stop_after_three(n):
        if n == 3:
            raise KeyboardInterrupt

    with pytest.raises(StudyInterrupted):  # interrupted before the stop, then resumed: the same stop
        run_study(other, tmp_path / "b" / "resumed", inline=True, progress=False, on_task_done=stop_after_three)
    assert run_study(other, tmp_path / "b" / "resumed", inline=True, progress=False, resume=True).runs == expected
    assert never.runs == 30 and never.stopping["met"] is False and never.status == "complete"

    def inline_run(*args, **kw):
        kw.pop("workers", None)
        kw.pop("scheduler", None)
        return run_study(*args, inline=True, progress=False, **kw)

    monkeypatch.setattr(mc_command, "run_study", inline_run)
    capsys.readouterr()
    path = tmp_path / "b" / "study.toml"
    assert main(["montecarlo", str(path), "--until-ci", "0.05", "--out", str(tmp_path / "cli")]) == 0
    text = capsys.readouterr().out
    assert f"stopping rule met: {expected} runs" in text and "p90 of |engine_deflection_deg| in case rigid" in text
    assert main(["montecarlo", str(path), "--until-ci", "1.5"]) == 2
    with capsys.disabled():  # the measured behaviour, for the record (pytest -s)
        print(f"\nuntil_ci: p90 of |engine_deflection_deg| within +-5 % after {expected} runs (limit {limit}); "
              f"+-20 % after {wide.runs} runs")


# -- 4. sampling: lhs / sobol and truncated distributions ----------------------------------------

def _strata(study, runs: int) -> dict[str, np.ndarray]:
    """Stratum (of `runs` equal-probability strata) of every uniform value of runs 0..runs-1."""
    rows = draws(study, range(runs))
    out = {}
    for k, d in [*study.wind.items(), *study.vehicle.items()]:
        if d.kind == "uniform":
            u = (np.array([r[k] for r in rows]) - d.params[0]) / (d.params[1] - d.params[0])
            out[k] = np.floor(u * runs).astype(int)
    return out


@pytest.mark.parametrize("sampling", ["lhs", "sobol"])
def test_lhs_and_sobol_stratify_every_dimension_and_a_run_is_the_same_point_in_any_batch(tmp_path, sampling):
    n = 16
    study = _study(tmp_path, _synthetic_wind(), runs=n, sampling=sampling)
    strata = _strata(study, n)
    assert len(strata) == 4  # gust speed, duration, onset, slosh damping
    for k, s in strata.items():  # one run in each 1/16 of every dimension
        assert sorted(s) == list(range(n)), (sampling, k)
    full = run_batch(study, range(6))
    part = run_batch(study, [5, 2])
    np.testing.assert_array_equal(full.params[[5, 2]], part.params)
    assert [draw(study, 4)[k] for k in full.param_names] == list(full.params[4])
    plain = _study(tmp_path / "random", _synthetic_wind(), runs=n)
    assert any(sorted(s) != list(range(n)) for s in _strata(plain, n).values())  # random draws are not stratified
    reseeded = _study(tmp_path / "seed", _synthetic_wind(), runs=n, sampling=sampling, seed=8)
    assert draw(reseeded, 0) != draw(study, 0)


@pytest.mark.parametrize("sampling", ["random", "lhs"])
def test_a_normal_with_min_max_is_truncated_not_clipped(tmp_path, sampling):
    wind = _synthetic_wind(peak_speed_m_s={"dist": "normal", "mean": 30.0, "std": 3.0, "min": 28.5, "max": 33.0})
    n = 1000
    study = _study(tmp_path, wind, runs=n, sampling=sampling)
    v = np.array([r["peak_speed_m_s"] for r in draws(study, range(n))])
    assert v.min() > 28.5 and v.max() < 33.0
    assert np.count_nonzero(np.isin(v, [28.5, 33.0])) == 0  # clipping would put about 30 % of the runs there
    dist = sps.truncnorm((28.5 - 30.0) / 3.0, (33.0 - 30.0) / 3.0, loc=30.0, scale=3.0)
    assert sps.kstest(v, dist.cdf).pvalue > 0.01
    assert v.mean() == pytest.approx(dist.mean(), abs=0.1)


def test_the_truncated_normal_inverse_cdf_is_scipys_and_keeps_its_digits_in_the_tails():
    """`truncated_normal_ppf` against scipy.stats.truncnorm where scipy is accurate, against the
    normal's survival function at u next to 1 (where the CDF form loses its digits), and in
    the far tails (intervals beyond 37 sigma, computed in log space)."""
    intervals = [(-np.inf, 0.5), (-0.5, np.inf), (-10.0, np.inf), (-np.inf, 10.0), (-1.0, 1.0), (0.1, 0.2),
                 (3.0, 8.0), (-8.0, -3.0), (5.0, np.inf), (-np.inf, -6.0), (-2.0, 30.0)]
    for a, b in intervals:
        z = [truncated_normal_ppf(u, a, b) for u in (1e-6, 0.01, 0.3, 0.5, 0.7, 0.99, 1 - 1e-6)]
        np.testing.assert_allclose(z, sps.truncnorm.ppf([1e-6, 0.01, 0.3, 0.5, 0.7, 0.99, 1 - 1e-6], a, b),
                                   rtol=1e-10, atol=1e-12)
        assert np.all(np.diff(z) > 0) and a <= z[0] and z[-1] <= b
    u = 1.0 - 2.0**-53  # the largest draw below 1: P(Z > z | Z > -0.5) = 1 - u
    assert truncated_normal_ppf(u, -0.5, np.inf) == pytest.approx(sps.norm.isf((1 - u) * sps.norm.sf(-0.5)), rel=1e-12)
    assert truncated_normal_ppf(1 - u, -np.inf, 0.5) == pytest.approx(-sps.norm.isf((1 - u) * sps.norm.cdf(0.5)),
                                                                       rel=1e-12)
    for a, b in ((38.0, 40.0), (-40.0, -38.0)):
        z = truncated_normal_ppf(0.5, a, b)
        assert a <= z <= b and z == pytest.approx(float(sps.truncnorm.ppf(0.5, a, b)), rel=1e-12)


# -- 5. confidence intervals in the report --------------------------------------------------------

def test_order_statistic_interval_matches_the_table_and_covers_the_percentile():
    assert order_statistic_ranks(50, 50.0) == (18, 33)  # the textbook ranks of the median's 95 % interval, n = 50
    assert order_statistic_ranks(50, 99.87)[1] == 51  # p99.87 from 50 runs: unbounded above
    assert order_statistic_ranks(2836, 99.87)[1] == 2836 and order_statistic_ranks(2835, 99.87)[1] == 2836
    rng = np.random.default_rng(4)
    x = rng.standard_normal((3000, 60))
    hits = [lo <= sps.norm.ppf(0.9) <= hi for lo, hi in (percentile_ci(row, 90.0) for row in x)]
    assert np.mean(hits) >= 0.94  # at least 95 % by construction (binomial, discrete: a little more)
    for row in x[:20]:
        assert percentile_ci(row, 90.0) == _ci_by_hand(row, 90.0)


def test_report_prints_each_percentiles_interval_and_warns_when_the_sample_is_too_small(tmp_path, capsys):
    rng = np.random.default_rng(1)
    n = 50
    v = rng.lognormal(0.0, 0.3, n)
    m = BatchResult(np.arange(n), ["x"], np.zeros((n, 1)), np.zeros(n, dtype=bool), [""] * n,
                    {"rigid": {"engine_deflection_deg": (v, np.zeros(n))}}, {"engine_deflection_deg": "deg"})
    row = statistics(m)["rigid"]["engine_deflection_deg"]
    x = np.sort(v)
    assert (row["p50_ci_lo"], row["p50_ci_hi"]) == (x[17], x[32])
    assert np.isfinite(row["p99_87_ci_lo"]) and row["p99_87_ci_hi"] == np.inf
    text = mc_command.format_statistics(statistics(m), "t", n)
    assert f"[{x[17]:.4g}, {x[32]:.4g}]" in text
    assert re.search(r"p99_87 from 50 runs: .*unbounded above .*at least 2836 runs", text)
    assert re.search(r"p99 from 50 runs: .*unbounded above .*at least 368 runs", text)
    assert "p50 from 50 runs" not in text  # bounded: no warning

    study = _study(tmp_path, _synthetic_wind(), runs=8)
    out = run_study(study, tmp_path / "out", inline=True, progress=False)
    capsys.readouterr()
    assert main(["montecarlo", "--report", str(out.results_h5)]) == 0
    text = capsys.readouterr().out
    assert "95 % confidence intervals of the percentiles" in text
    peaks = np.sort(np.abs(PartStore(tmp_path / "out" / "synthetic_mc.parts").merged()
                           .peaks["rigid"]["engine_deflection_deg"][0]))
    lo, hi = _ci_by_hand(peaks, 50.0)
    line = next(ln for ln in text.splitlines() if ln.startswith("engine_deflection_deg") and "[" in ln)
    assert line.split()[1:3] == [f"[{lo:.4g},", f"{hi:.4g}]"]
    assert re.search(r"p95 from 8 runs: .*unbounded above .*at least 72 runs", text)


# -- 6. the study format document and the bundled design-winds study ------------------------------

def test_the_study_format_document_covers_every_key():
    doc = (ROOT / "docs" / "study_format.md").read_text()
    keys = ["name", "scenario", "runs", "seed", "cases", "runs_per_task", "keep_traces", "sampling", "until_ci",
            "case", "signal", "percentile", "half_width", "check_every", "mode", "shape", "buildup_start_s",
            "buildup_duration_s", "peak_speed_m_s", "gust_speed_m_s", "gust_duration_s", "gust_onset_s",
            "profiles_dir", "profiles_glob", "launch_azimuth_deg", "scenario_turbulence", "model", "sigma_m_s",
            "severity", "sigma_scale", "scale_m", "start_s", "duration_s", "start_m", "length_m",
            "slosh_damping_scale", "cn_alpha_scale", "cg_shift_m", "thrust_scale", "gain_scale", "dist", "mean",
            "std", "low", "high", "median", "values", "min", "max", "turbulence_seed", "profile_index"]
    missing = [k for k in keys if f"`{k}`" not in doc]
    assert not missing, missing
    for word in ("truncnorm", "SeedSequence", "scipy.stats.qmc", "--until-ci", "unbounded", "[wind.turbulence]"):
        assert word in doc, word


def test_the_bundled_design_winds_study_flies_design_profiles_with_dispersed_turbulence():
    path = resolve("sp106_maxq_design_winds", "study")
    assert path.is_file()
    study = load_study(path)
    assert study.wind_mode == "profiles" and study.sampling == "lhs" and study.until_ci is not None
    assert len(study.profiles) >= 3 and all(p.name.startswith("design_") for p in study.profiles)
    assert study.turbulence.severity == "moderate" and not study.turbulence.sigma_scale.fixed
    r = run_batch(study, [0, 1])
    assert not r.failed.any()
    scales = r.params[:, r.param_names.index("turbulence_sigma_scale")]
    assert scales[0] != scales[1]
    w = np.abs(r.peaks["elastic_slosh"]["wind_normal_m_s"][0])
    assert np.all((w > 20) & (w < 150))
    assert "sp106_maxq_design_winds" in (ROOT / "README.md").read_text()
