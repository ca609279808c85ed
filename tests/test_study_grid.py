"""A study's coarser system grid ([study] grid_tolerance): the model difference it makes.

The study's runs interpolate the first-order system's matrices on a grid refined to the
study's tolerance (3e-9 by default) instead of the run path's 1e-11. The difference is a
model difference of the interpolation (docs/implementation.md): bounded here by comparing the
summary peaks of dispersed runs of the bundled study on both grids, and shown to shrink with
the tolerance (the interpolation converges to the exact system).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from builders import study_dict, write_study
from simcore.cases import CASES
from simcore.description.errors import DescriptionError
from simcore.model.system import GRID_TOL
from simcore.montecarlo.batch import base_models, signal_maps
from simcore.montecarlo.dispersion import dispersed_model, draws
from simcore.montecarlo.peaks import case_peaks
from simcore.montecarlo.study import STUDY_GRID_TOL, load_study

ROOT = Path(__file__).resolve().parent.parent
PEAK_RTOL = 1e-6
"""The bound on the model difference of the study grid (relative to the signal's largest |peak|)."""


def _peaks(study, runs):
    """(summary names, {case: array runs x signals}) of `runs` of the study on its grid."""
    models = base_models(study)
    maps = signal_maps(study, models)
    values = draws(study, runs)
    out = {}
    for case, base in models.items():
        rows = [case_peaks(study.scenario, dispersed_model(base, study, v), maps[case]) for v in values]
        out[case] = np.array([[p.value for p in r.values()] for r in rows])
    return models, out


@pytest.fixture(scope="module")
def bundled():
    study = load_study(ROOT / "scenarios" / "sp106_maxq_montecarlo.toml")
    return replace(study, cases=tuple(CASES), keep_traces=())


def test_study_grid_peaks_within_1e6_of_the_run_path_grid_in_every_case(bundled):
    runs = [0, 1, 2, 3, 4, 5]
    fine_models, fine = _peaks(replace(bundled, grid_tolerance=GRID_TOL), runs)
    coarse_models, coarse = _peaks(bundled, runs)
    assert bundled.grid_tolerance == STUDY_GRID_TOL
    for case in CASES:
        assert coarse_models[case].grid.size <= 0.5 * fine_models[case].grid.size, case  # it saves work
        scale = np.abs(fine[case]).max(axis=0)
        diff = np.abs(coarse[case] - fine[case]).max(axis=0)
        assert np.all(diff <= PEAK_RTOL * scale), (case, float((diff / scale).max()))
        assert np.any(diff > 0.0), case  # the grids really differ


def test_the_difference_shrinks_with_the_grid_tolerance(bundled):
    """Peaks on grids of 1e-8, 1e-9, 1e-10 against 1e-11: the difference falls by about the
    tolerance's factor (at least 3x per decade)."""
    runs = [0, 1, 2]
    study = replace(bundled, cases=("elastic_slosh",))
    _, ref = _peaks(replace(study, grid_tolerance=GRID_TOL), runs)
    errs = []
    for tol in (1e-8, 1e-9, 1e-10):
        _, got = _peaks(replace(study, grid_tolerance=tol), runs)
        a, b = got["elastic_slosh"], ref["elastic_slosh"]
        errs.append(float((np.abs(a - b).max(axis=0) / np.abs(b).max(axis=0)).max()))
    assert errs[0] > 3 * errs[1] > 9 * errs[2] > 0.0, errs


@pytest.mark.parametrize("value", [0.0, 1e-13, 1e-7, "fine"])
def test_grid_tolerance_out_of_range_names_the_key(tmp_path, value):
    s = study_dict(runs=2)
    s["study"]["grid_tolerance"] = value
    with pytest.raises(DescriptionError) as err:
        load_study(write_study(tmp_path, s))
    assert "grid_tolerance" in str(err.value) and "study.toml" in str(err.value)
