"""Lockstep lanes (simcore/integrate/lanes.py, montecarlo.peaks.lanes_peaks) against single runs.

Each lane steps as its single run does (its own breakpoints, grid piece and wind interval per
sub-step; the lanes take their sub-steps in rounds), so its peaks equal the single run's
(`case_peaks`) bit for bit; the tests assert the 1e-9 relative bound of the design and the
equality. The dispersed runs of the bundled Monte Carlo study differ in gust onset (their
breakpoints) and in every vehicle parameter; a lane with a refined wind table has another
table length. A lane that leaves a limit or blows up stops alone, the other lanes unchanged.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from simcore.bundled import resolve
from simcore.cases import CASES
from simcore.integrate.common import NON_FINITE, OK
from simcore.integrate.peaks import EXCEEDED
from simcore.montecarlo import batch
from simcore.montecarlo.batch import base_models, run_batch, signal_maps
from simcore.montecarlo.dispersion import dispersed_model, draws
from simcore.montecarlo.peaks import case_peaks, lanes_group, lanes_peaks
from simcore.montecarlo.study import load_study
from test_montecarlo_peaks import _same_batches, _study

RTOL = 1e-9


@pytest.fixture(scope="module")
def bundled():
    study = load_study(resolve("sp106_maxq_montecarlo", "study"))
    models = base_models(study)
    return study, models, signal_maps(study, models)


def _refined_wind(model):
    """The model with each wind-table interval of positive length split at its midpoint: the
    same piecewise-linear wind (to rounding) in a longer table, the same breakpoints."""
    t, v = model.wind_t, model.wind_v
    d = np.flatnonzero(np.diff(t) > 0)
    tm = 0.5 * (t[d] + t[d + 1])
    order = np.argsort(np.concatenate([t, tm]), kind="stable")
    return model.replace(wind_t=np.concatenate([t, tm])[order], wind_v=np.concatenate([v, 0.5 * (v[d] + v[d + 1])])[order])


def _assert_same(fast, slow, where):
    assert slow is not None and fast is not None, where
    assert list(fast) == list(slow), where
    for name, p in slow.items():
        q = fast[name]
        assert abs(q.value - p.value) <= RTOL * abs(p.value), (where, name, q.value, p.value)
        assert q.value == p.value, (where, name, "not bit for bit")  # the design: each lane is its single run
        assert q.time_s == p.time_s and q.units == p.units, (where, name)


@pytest.mark.parametrize("case", CASES)
def test_every_lane_equals_its_single_run(bundled, case):
    study, models, maps = bundled
    smap = maps[case]
    runs = [dispersed_model(models[case], study, v) for v in draws(study, range(5))]
    runs.append(_refined_wind(runs[0]))
    assert len({m.wind_t.size for m in runs}) == 2  # two table lengths
    assert len({tuple(m.kernel_breakpoints) for m in runs[:5]}) == 5  # every gust onset its own breakpoints
    single = [case_peaks(study.scenario, m, smap) for m in runs]
    found, status = lanes_group(study.scenario, runs, smap)
    assert status.tolist() == [OK] * len(runs)
    for i, (f, s) in enumerate(zip(found, single)):
        _assert_same(f, s, (case, i))
    assert abs(single[0]["attitude_deg"].value) > 1e-3  # a response, not zeros
    # lanes_peaks: a run that cannot share the others' parameters takes the single path
    odd = runs[1].replace(params=runs[1].params * np.where(np.arange(runs[1].params.size) == 10, 1.5, 1.0))
    mixed = lanes_peaks(study.scenario, [runs[0], odd, runs[2]], smap)
    for f, m in zip(mixed, [runs[0], odd, runs[2]]):
        _assert_same(f, case_peaks(study.scenario, m, smap), case)


def stopping_runs(study, base):
    """Four dispersed runs of `base`: two nominal (0, 2), one whose attitude loop has its sign
    reversed (1: diverges), one over the blow-up bound from the start (3)."""
    values = draws(study, range(4))
    unstable = dict(values[1], gain_scale=-2.0)
    runs = [dispersed_model(base, study, v) for v in (values[0], unstable, values[2], values[3])]
    runs[3] = runs[3].replace(x0=np.full(runs[3].x0.shape, 1e21))
    return runs


def test_a_stopped_lane_stops_alone(bundled):
    study, models, maps = bundled
    case = "elastic_slosh"
    smap = maps[case]
    runs = stopping_runs(study, models[case])
    single = [case_peaks(study.scenario, m, smap) for m in runs]
    assert single[1] is None and single[3] is None  # the single runs stop too (the full path words it)
    found, status = lanes_group(study.scenario, runs, smap)
    assert status.tolist() == [OK, EXCEEDED, OK, NON_FINITE]  # the scenario's [limits] stop the diverging run
    assert found[1] is None and found[3] is None
    for i in (0, 2):
        _assert_same(found[i], single[i], i)
    # without the limits the diverging lane runs to the end (the actuator's stops bound it), as
    # its single run does; the lane over the blow-up bound still stops alone
    free = replace(smap, lim=np.full(smap.lim.shape, np.inf))
    found, status = lanes_group(study.scenario, runs, free)
    assert status.tolist() == [OK, OK, OK, NON_FINITE]
    for i in (0, 1, 2):
        _assert_same(found[i], case_peaks(study.scenario, runs[i], free), i)
    assert lanes_peaks(study.scenario, runs, free)[3] is None  # as case_peaks: the full path reruns it

def test_run_batch_in_lanes_equals_the_full_path(tmp_path, monkeypatch):
    monkeypatch.setattr(batch, "GENERIC_LANES", 4)  # the generic lockstep kernel (SIMCORE_KERNELS=generic)
    study = _study(tmp_path, runs=6)
    models = base_models(study)
    fast = run_batch(study, range(6), models, threads=2)
    _same_batches(fast, run_batch(study, range(6), models, peaks_only=False))
    monkeypatch.setattr(batch, "GENERIC_LANES", 1)
    _same_batches(fast, run_batch(study, range(6), models))
