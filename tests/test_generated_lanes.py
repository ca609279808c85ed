"""The generated lanes kernel (simcore/integrate/generated_lanes.py): each lane of a lockstep
call equals its single run (the generated `peaks`, itself equal to the generic kernels) bit
for bit, on the synthetic study's patterns, whose dispersed runs differ in their gust onsets
(their breakpoints: those steps go lane by lane, the rest in lockstep) and in every vehicle
parameter, the outputs formed for all lanes at once (with an ideal accelerometer in the
control law too: a command rate with a nose-wind term); a lane that leaves a limit or blows
up stops alone; the actuator law written for
the lane loops (min/max) equals `equations.actuator` and `limit_actuator` bit for bit, NaN,
signed zeros and the stops included."""

from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

from builders import scenario_dict, study_dict, write_study
from simcore.integrate import generated, generated_lanes
from simcore.integrate.common import NON_FINITE, OK
from simcore.integrate.peaks import EXCEEDED
from simcore.model.equations import actuator, limit_actuator
from simcore.model.layout import L_NB
from simcore.model.system import system_samples
from simcore.montecarlo import batch, peaks as mc_peaks
from simcore.montecarlo.batch import base_models, run_batch, signal_maps
from simcore.montecarlo.dispersion import dispersed_model, draws
from simcore.montecarlo.peaks import case_peaks, lanes_group, lanes_kernel, lanes_peaks
from simcore.montecarlo.study import load_study
from test_lanes import _assert_same, _refined_wind, stopping_runs

pytestmark = pytest.mark.generated_kernels


@pytest.fixture(autouse=True)
def _generated(monkeypatch):
    monkeypatch.setenv(generated.MODE_ENV, "auto")


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    study = load_study(write_study(tmp_path_factory.mktemp("lanes")))
    models = base_models(study)
    return study, models, signal_maps(study, models)


@pytest.fixture(scope="module")
def ideal_accelerometer(tmp_path_factory):
    """The synthetic study with an ideal accelerometer in the control law (g2 != 0): the
    command, so its rate, has a nose-wind term (the lanes' outputs take its slope per lane)."""
    scenario = scenario_dict()
    scenario["control"]["accelerometer_gain_rad_per_m_s2"] = 0.002
    scenario["sensors"]["accelerometer_frequency_hz"] = 0.0
    study = load_study(write_study(tmp_path_factory.mktemp("accel"), study_dict(), scenario))
    models = {"rigid_slosh": base_models(study)["rigid_slosh"]}
    return study, models, signal_maps(study, models)


def _runs(study, base, ids):
    return [dispersed_model(base, study, v) for v in draws(study, list(ids))]


@pytest.mark.parametrize("which, case", [("synthetic", "rigid_slosh"), ("synthetic", "elastic_slosh"),
                                         ("ideal_accelerometer", "rigid_slosh")])
def test_every_lane_equals_its_single_run_bit_for_bit(which, case, request):
    study, models, maps = request.getfixturevalue(which)
    smap = maps[case]
    runs = _runs(study, models[case], range(6))
    runs.append(_refined_wind(runs[0]))  # another wind-table length
    assert len({tuple(m.kernel_breakpoints) for m in runs[:6]}) == 6  # every gust onset its own breakpoints
    gen = lanes_kernel(runs)
    assert gen and generated_lanes.supports(gen[1])  # the generated lanes kernel, not the generic one
    wind_rate = "* WR[l] if" in generated.kernel_source(gen[1])  # the command rate's nose-wind term
    assert wind_rate == (which == "ideal_accelerometer")
    single = [case_peaks(study.scenario, m, smap) for m in runs]
    before, before_out = mc_peaks.lockstep_steps[0], mc_peaks.laned_outputs[0]
    found, status = lanes_group(study.scenario, runs, smap)
    n_steps = int(round((runs[0].t1 - runs[0].t0) / study.scenario.integrator.step_s))
    lockstep = mc_peaks.lockstep_steps[0] - before
    assert 0.95 * n_steps < lockstep < n_steps  # mostly in lockstep; the breakpoint steps lane by lane
    n_out = n_steps * study.scenario.output_rate_hz * study.scenario.integrator.step_s
    assert 0.95 * n_out < mc_peaks.laned_outputs[0] - before_out <= n_out  # the outputs formed together
    assert status.tolist() == [OK] * len(runs)
    for i, (f, s) in enumerate(zip(found, single)):
        _assert_same(f, s, (case, i))
    assert abs(single[0]["attitude_deg"].value) > 1e-4  # a response, not zeros


def test_a_stopped_lane_stops_alone(synthetic):
    study, models, maps = synthetic
    case = "elastic_slosh"
    smap = maps[case]
    runs = stopping_runs(study, models[case])  # 1 diverges, 3 starts over the blow-up bound
    free = replace(smap, lim=np.full(smap.lim.shape, np.inf))
    nominal = max(abs(case_peaks(study.scenario, runs[i], free)["attitude_deg"].value) for i in (0, 2))
    k = smap.names.index("attitude_deg")  # bounded at 5x the nominal runs' peak: the diverging run leaves it
    bounded = replace(smap, lim=np.where(np.arange(smap.lim.size) == k, 5.0 * nominal, np.inf))
    single = [case_peaks(study.scenario, m, bounded) for m in runs]
    assert single[1] is None and single[3] is None and single[0] is not None
    found, status = lanes_group(study.scenario, runs, bounded)
    assert status.tolist() == [OK, EXCEEDED, OK, NON_FINITE]
    assert found[1] is None and found[3] is None
    for i in (0, 2):
        _assert_same(found[i], single[i], i)
    assert lanes_peaks(study.scenario, runs, bounded)[1] is None  # as case_peaks: the full path reruns it


def test_a_lane_that_blows_up_between_outputs_stops_alone(synthetic):
    """A lane whose first bending mode starts deflected by 0.6e20, under the blow-up bound
    (1e20): its rate passes the bound within a fraction of the mode's period, mid-run (the
    lanes kernel checks every step's states, also between outputs), so the lane stops, as its
    single run does, and the others run on, equal to their single runs."""
    study, models, maps = synthetic
    case = "elastic_slosh"
    smap = replace(maps[case], lim=np.full(maps[case].lim.shape, np.inf))
    runs = _runs(study, models[case], range(3))
    assert int(runs[1].layout[L_NB]) >= 1
    x0 = np.array(runs[1].x0, dtype=float)
    x0[2] = 0.6e20  # the first bending coordinate (after the drift and the attitude)
    runs[1] = runs[1].replace(x0=x0)
    single = [case_peaks(study.scenario, m, smap) for m in runs]
    assert single[1] is None and single[0] is not None and single[2] is not None
    found, status = lanes_group(study.scenario, runs, smap)
    assert status.tolist() == [OK, NON_FINITE, OK]
    assert found[1] is None
    for i in (0, 2):
        _assert_same(found[i], single[i], i)


def test_lane_tables_from_the_samples_equal_those_of_the_system_tables(synthetic):
    """A dispersed run's compact lane tables formed from its exact samples (without its full
    system tables) equal those gathered from its system tables bit for bit; a pattern that
    lacks one of the run's entries, or has other rows, does not cover the samples (nor the
    tables); the lanes then run from the samples and give the same peaks."""
    study, models, maps = synthetic
    for case in ("rigid_slosh", "elastic_slosh"):
        base = models[case]
        p = generated.cached_pattern(base)
        runs = _runs(study, base, range(4))
        samples = [system_samples(m.t_nodes, m.table, m.slope, m.layout, m.params, m.grid_t) for m in runs]
        assert all(generated.covers_samples(p, m, s) for m, s in zip(runs, samples))
        from_samples = generated_lanes.lane_tables(runs, p, samples=samples)
        assert not any("system" in m.__dict__ for m in runs)  # the full tables were not formed
        from_tables = generated_lanes.lane_tables(runs, p)
        for a, b in zip(from_samples, from_tables):
            assert a.shape == b.shape and a.tobytes() == b.tobytes(), case
        for other in (replace(p, entries=p.entries[1:]), replace(p, hentries=p.hentries[:-1]),
                      replace(p, rows=p.rows[:-1] + (-1,))):
            assert not generated.covers_samples(other, runs[0], samples[0]) and not generated.covers(other, runs[0])
    fresh = _runs(study, base, range(4))
    found = lanes_peaks(study.scenario, fresh, maps[case], p)
    assert not any("system" in m.__dict__ for m in fresh)  # the lanes ran from the samples
    for f, want in zip(found, lanes_peaks(study.scenario, runs, maps[case])):
        _assert_same(f, want, case)


def _pattern():
    """Two states, the actuator's (1) driven by a command that is a copy of z_0; no G entries."""
    return generated.Pattern(nx=2, oact=1, order=1, pen=0, nz=3, nd=4, ne=1, rows=(-2, -1), entries=(), hentries=())


def _compiled(expr: str, args: str):
    """An njit function of `args` returning the expression `expr` (text of the generated code)."""
    namespace: dict = {}
    exec(compile(f"from numba import njit\n\n@njit\ndef f({args}):\n    return {expr}\n", "<lane law>", "exec"),
         namespace)
    return namespace["f"]


def test_the_lane_actuator_law_equals_the_actuator_bit_for_bit():
    stage = [line.strip() for line in generated_lanes._stage_loop(_pattern(), {}, 1, "GA", 0)]
    law = [line.split(" = ", 1)[1] for line in stage if line.startswith("k1_1 = ")]
    assert law == ["min(max((min(max(z0_1, -blim), blim) - z1_1) / tau, -rlim), rlim)"]
    update = [line.strip() for line in generated_lanes._update_loop(_pattern()) if line.strip().startswith("xn1 = ")]
    assert len(update) == 1 and update[0].startswith("xn1 = min(max(X[16 + l] + hh * (")
    slope = _compiled(law[0], "z0_1, z1_1, tau, blim, rlim")
    stop = _compiled("min(max(beta, -blim), blim)", "beta, blim")
    values = [np.nan, -np.inf, -3.0, -0.5, -0.1, -0.0, 0.0, 1e-300, 0.1, 0.5, 3.0, np.inf]
    tau, blim, rlim = 0.05, 0.1, 0.5
    for command, beta in itertools.product(values, values):
        want = actuator(1, beta, 0.0, command, tau, 0.0, 0.0, blim, rlim)[0]
        got = slope(command, beta, tau, blim, rlim)
        assert np.array_equal(got, want, equal_nan=True) and (np.isnan(want) or np.signbit(got) == np.signbit(want)), (command, beta)
    for beta in values:
        want = limit_actuator(1, beta, 0.0, blim, rlim)[0]
        got = stop(beta, blim)
        assert np.array_equal(got, want, equal_nan=True) and (np.isnan(want) or np.signbit(got) == np.signbit(want)), beta


def test_which_runs_take_the_lanes_kernel(synthetic, make_scenario, monkeypatch):
    study, models, maps = synthetic
    runs = _runs(study, models["rigid_slosh"], range(3))
    assert lanes_kernel(runs)
    assert lanes_kernel(runs * 6) is False  # more runs than lanes
    pen = make_scenario(edit_scenario=lambda s: s["wind"].update(gust_penetration=True)).compile("rigid_slosh")
    assert not generated_lanes.supports(generated.pattern_of(pen)) and lanes_kernel([pen, pen]) is False
    monkeypatch.setenv(generated.MODE_ENV, "generic")
    assert lanes_kernel(runs) is None  # the generic lockstep kernel (integrate/lanes.py)
    assert batch.lanes_per_group() == batch.GENERIC_LANES


def test_a_batch_in_lanes_equals_the_batch_of_single_runs(synthetic, monkeypatch):
    study, models, _ = synthetic
    ids = range(20, 31)  # no kept run: one lanes call per thread's share
    assert batch.lanes_per_group() == generated_lanes.LANE_STRIDE
    fast = run_batch(study, ids, models, threads=2)
    monkeypatch.setenv(batch.LANES_ENV, "1")
    assert batch.lanes_per_group() == 1
    alone = run_batch(study, ids, models, threads=2)
    assert not fast.failed.any()
    for case in fast.peaks:
        for name, (v, t) in fast.peaks[case].items():
            np.testing.assert_array_equal(v, alone.peaks[case][name][0])
            np.testing.assert_array_equal(t, alone.peaks[case][name][1])
    for bad in ("0", "17", "many"):
        monkeypatch.setenv(batch.LANES_ENV, bad)
        with pytest.raises(ValueError, match="SIMCORE_LANES"):
            batch.lanes_per_group()
