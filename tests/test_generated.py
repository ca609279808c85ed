"""The kernels generated per model pattern (simcore/integrate/generated.py) equal the generic
RK4 kernels bit for bit: outputs of a full run, running peaks of a peaks-only run, the
status, step and last finite state of a blow-up; for gust penetration, a second-order
actuator with active limits, a command delay, and the sparse patterns of the synthetic
study's cases (which its Monte Carlo tests compile too)."""

from __future__ import annotations

import os
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

import simcore
from builders import study_dict, write_case, write_study
from simcore.integrate import generated
from simcore.integrate.common import NON_FINITE, OK
from simcore.integrate.peaks import rk4_peaks
from simcore.integrate.rk4 import rk4_integrate
from simcore.model.delay import with_command_delay
from simcore.model.layout import A_SIZE, A_WIND
from simcore.montecarlo.batch import base_models, run_batch
from simcore.montecarlo.study import load_study

pytestmark = pytest.mark.generated_kernels


def _full(model, kernel, h, n_steps, every, x0=None):
    """(status tuple, t, x, dx, aux, fail_x) of one kernel call over n_steps of h (s)."""
    n_out = n_steps // every + 1
    nx = model.n_states
    outs = (np.zeros(n_out), np.zeros((n_out, nx)), np.zeros((n_out, nx)), np.zeros((n_out, A_SIZE)), np.zeros(nx))
    x0 = np.array(model.x0 if x0 is None else x0, dtype=float)
    args = (*model.system.kernel_arrays(), model.wind_t, model.wind_v, model.kernel_breakpoints, model.layout,
            model.params, x0, model.t0, h, n_steps, every, *outs)
    if kernel == "generic":
        status = rk4_integrate(*args)
    else:
        p = generated.pattern_of(model)
        status = generated.kernels(p).integrate(*args, *generated.compact_tables(model.system, p))
    return (status, *outs)


def _assert_same_run(model, h=1e-3, n_steps=None, every=10, x0=None):
    n_steps = n_steps or int(round((model.t1 - model.t0) / h))
    a = _full(model, "generic", h, n_steps, every, x0)
    b = _full(model, "generated", h, n_steps, every, x0)
    assert a[0] == b[0]
    for u, v in zip(a[1:5], b[1:5]):
        np.testing.assert_array_equal(u, v)  # bit for bit (== also holds across a signed zero)
    return a


@pytest.fixture(scope="module")
def bundled():
    return simcore.load("sp106_maxq_gust")


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """The synthetic scenario of tests/builders.py (its cases' patterns are those of the
    synthetic Monte Carlo studies: compiled once for both)."""
    return simcore.load(write_case(tmp_path_factory.mktemp("synthetic")))


@pytest.mark.parametrize("where, case", [("synthetic", "elastic_slosh"), ("synthetic", "rigid_slosh")])
def test_generated_run_equals_the_generic_kernel_bit_for_bit(request, where, case):
    sc = request.getfixturevalue(where)
    model = sc.compile(case)
    p = generated.pattern_of(model)
    assert len(p.entries) < p.nz * p.nd  # a sparse pattern: the kernel skips the zeros of G
    status, t, x, *_ = _assert_same_run(model, h=sc.integrator.step_s)
    assert status[0] == OK and np.max(np.abs(x)) > 0.0


def test_generated_kernel_with_penetration_second_order_actuator_and_delay(make_scenario):
    def edit(s):
        s["wind"]["gust_penetration"] = True
        s["actuator"] = {"order": 2, "frequency_hz": 8.0, "damping_ratio": 0.6, "deflection_limit_deg": 0.5,
                         "rate_limit_deg_s": 2.0}

    sc = make_scenario(edit_scenario=edit)
    model = with_command_delay(sc.compile("rigid"), 0.02, 2)
    p = generated.pattern_of(model)
    assert p.pen == 1 and p.order == 2 and p.nz - p.nx > 1  # station winds, each with its delay
    status, t, x, dx, aux, _ = _assert_same_run(model, h=sc.integrator.step_s, every=5)
    assert status[0] == OK
    beta = x[:, p.oact]
    lim = np.deg2rad(0.5)
    assert np.max(np.abs(beta)) == pytest.approx(lim, rel=1e-12)  # the deflection stop is reached and held


def test_generated_run_with_wind_jumps_on_and_off_the_step_grid(synthetic):
    # a step taken whole skips the searches (rk4.whole_step); around a jump, a zero-length wind
    # interval, a sample on a step end or inside a step and a breakpoint inside a step it must not
    model = synthetic.compile("elastic_slosh")
    h = synthetic.integrator.step_s
    t0 = model.t0
    jump_off, jump_on = t0 + 37.4 * h, t0 + 120 * h  # a square gust's edges: inside a step, on a step end
    kink = t0 + 55.7 * h  # a sample inside a step that is not a breakpoint: the stages straddle it
    wt = np.array([t0, t0 + 10 * h, jump_off, jump_off, kink, t0 + 80 * h, jump_on, jump_on, model.t1])
    wv = np.array([0.0, 2.0, 3.0, 9.0, 12.0, 8.0, 8.5, -4.0, -3.0])
    assert np.count_nonzero(np.diff(wt) == 0.0) == 2
    windy = model.replace(wind_t=wt, wind_v=wv, breakpoints=np.union1d(model.breakpoints, [jump_off, jump_on]))
    assert np.any(np.abs((windy.kernel_breakpoints - t0) / h % 1.0 - 0.4) < 1e-9)  # a step split in two
    status, t, x, dx, aux, _ = _assert_same_run(windy, h=h, n_steps=300)
    assert status[0] == OK
    i_off = np.searchsorted(t, jump_off)  # the outputs see each side of the jumps
    assert aux[i_off - 1, A_WIND] == pytest.approx(3.0, abs=0.5) and aux[i_off + 1, A_WIND] > 8.0
    assert aux[-1, A_WIND] < -3.0


def test_generated_blow_up_stops_at_the_same_step_with_the_same_last_state(synthetic):
    model = synthetic.compile("rigid_slosh")
    # a step far beyond RK4's stability bound for the fast sensor modes: the state explodes
    a = _full(model, "generic", 0.05, 400, 1, x0=np.full(model.n_states, 1e-3))
    b = _full(model, "generated", 0.05, 400, 1, x0=np.full(model.n_states, 1e-3))
    assert a[0][0] == NON_FINITE and a[0] == b[0]
    np.testing.assert_array_equal(a[5], b[5])  # fail_x: the last finite state
    assert np.all(np.isfinite(a[5])) and np.max(np.abs(a[5])) > 1e3


def test_generated_peaks_equal_the_generic_peaks_only_kernel(synthetic):
    model = synthetic.compile("elastic_slosh")
    h = synthetic.integrator.step_s
    n_steps = int(round((model.t1 - model.t0) / h))
    nx = model.n_states
    # signals: a state, a derivative, an aux entry, a sum; the fourth taken at the first's peak
    ptr = np.array([0, 1, 2, 3, 5], dtype=np.int64)
    index = np.array([0, nx + 3, 2 * nx + 1, 1, 2 * nx], dtype=np.int64)
    coef = np.array([1.0, 2.0, -1.0, 0.5, 0.25])
    ref = np.array([0, 1, 2, 0], dtype=np.int64)
    lim = np.full(4, np.inf)
    found = []
    for kernel in ("generic", "generated"):
        best, val, tim = np.full(4, -1.0), np.full(4, np.nan), np.full(4, np.nan)
        x_end, fail = np.zeros(nx), np.zeros(nx)
        args = (*model.system.kernel_arrays(), model.wind_t, model.wind_v, model.kernel_breakpoints, model.layout,
                model.params, np.array(model.x0, dtype=float), model.t0, h, n_steps, 10, True, ptr, index, coef, ref,
                lim, best, val, tim, x_end, fail)
        if kernel == "generic":
            status = rk4_peaks(*args)
        else:
            p = generated.pattern_of(model)
            status = generated.kernels(p).peaks(*args, *generated.compact_tables(model.system, p))
        found.append((status, best, val, tim, x_end))
    assert found[0][0] == found[1][0] == (OK, n_steps, pytest.approx(model.t1))
    for u, v in zip(found[0][1:], found[1][1:]):
        np.testing.assert_array_equal(u, v)
    assert np.all(found[0][1][:3] > 0.0) and np.all(np.isfinite(found[0][2]))  # each signal observed


def test_a_dispersed_model_is_covered_by_its_case_pattern(bundled):
    base = bundled.compile("elastic")
    p = generated.pattern_of(base)
    scaled = base.replace(table=base.table * 1.1)
    assert generated.covers(p, scaled)
    assert generated.cached_pattern(scaled) == p
    assert not generated.covers(p, bundled.compile("rigid"))  # another layout
    # an entry of the model's G or H that the pattern lacks: not covered
    assert not generated.covers(replace(p, entries=p.entries[1:]), scaled)
    assert not generated.covers(replace(p, hentries=p.hentries[:-1]), scaled)
    nan = base.system.gq.copy()
    j, r = next((j, r) for j in range(nan.shape[2]) for r in range(nan.shape[3]) if (j, r) not in p.entries)
    nan[-1, 2, j, r] = np.nan  # a NaN off the pattern, in the last piece's curvature
    assert not generated.covers(p, SimpleNamespace(layout=base.layout, system=replace(base.system, gq=nan)))


def test_the_generated_module_is_named_by_pattern_and_written_once(bundled, tmp_path, monkeypatch):
    monkeypatch.setenv(generated.DIR_ENV, str(tmp_path))
    a = generated.pattern_of(bundled.compile("rigid"))
    b = generated.pattern_of(bundled.compile("elastic"))
    assert a.name != b.name
    path = generated.module_path(a)
    assert path.parent == tmp_path
    generated._write(path, generated.kernel_source(a))
    stamp = path.stat().st_mtime_ns
    generated._write(path, "changed")  # an existing module is never rewritten (its stamp keys Numba's cache)
    assert path.stat().st_mtime_ns == stamp and "def advance" in path.read_text()
    assert not list(tmp_path.glob("*.tmp"))


def test_kernel_mode_is_checked(monkeypatch):
    monkeypatch.setenv(generated.MODE_ENV, "fast")
    with pytest.raises(ValueError, match="SIMCORE_KERNELS='fast'"):
        generated.mode()
    monkeypatch.setenv(generated.MODE_ENV, "generic")
    assert generated.choose(simcore.load("sp106_maxq_gust").compile("rigid"), "peaks") is None


def test_generated_kernels_share_the_generic_helpers_one_version_each(synthetic):
    from test_kernel_signatures import _one_version_each

    model = synthetic.compile("rigid_slosh")
    _assert_same_run(model, h=synthetic.integrator.step_s, n_steps=200)
    mod = generated.kernels(generated.pattern_of(model))
    names = _one_version_each((rk4_integrate, mod.integrate))
    for name in ("advance", "actuator", "limit_actuator", "find_interval", "wind_interval", "substep_end", "outputs"):
        assert name in names, f"{name} is not on the generated run path"


def test_a_study_batch_is_the_same_with_either_kernel(tmp_path, monkeypatch):
    study = load_study(write_study(tmp_path, study_dict(runs=4)))
    found = {}
    for mode in ("generic", "auto"):  # auto: the peaks-only runs take the generated kernel
        monkeypatch.setenv(generated.MODE_ENV, mode)
        found[mode] = run_batch(study, [0, 2, 3], threads=2)
    a, b = found["generic"], found["auto"]
    assert not a.failed.any() and a.peaks.keys() == b.peaks.keys()
    for case in a.peaks:
        for name, (v, t) in a.peaks[case].items():
            np.testing.assert_array_equal(v, b.peaks[case][name][0])
            np.testing.assert_array_equal(t, b.peaks[case][name][1])
    ran = generated.dispatcher_stats()  # the generated kernels were imported and ran in this process
    assert sum(sum(st.cache_hits.values()) + sum(st.cache_misses.values()) for st in ran) > 0
    assert any(generated.is_ready(generated.cached_pattern(m), kernel) for m in base_models(study).values()
               for kernel in ("peaks", "peaks_lanes"))  # the single runs' kernel or the lanes


def test_using_sets_the_kernel_choice_for_a_block_and_restores_it(monkeypatch):
    monkeypatch.delenv(generated.MODE_ENV, raising=False)
    with generated.using("generic"):
        assert generated.mode() == "generic"
        with generated.using("generated"):
            assert generated.mode() == "generated"
        assert generated.mode() == "generic"
    assert generated.mode() == "auto" and generated.MODE_ENV not in os.environ
    with pytest.raises(ValueError, match="'fast'"):
        with generated.using("fast"):
            pass


def test_an_unwritable_kernel_directory_falls_back_to_the_generic_kernel(synthetic, tmp_path, monkeypatch):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    monkeypatch.setenv(generated.DIR_ENV, str(blocker / "kernels"))  # cannot be created: a file is in the way
    monkeypatch.setattr(generated, "_modules", {})
    monkeypatch.setattr(generated, "_warned", [])
    model = synthetic.compile("rigid_slosh")
    with pytest.warns(RuntimeWarning, match="generic kernels run"):
        assert generated.choose(model, "peaks") is None
    monkeypatch.setenv(generated.MODE_ENV, "generated")  # asked for explicitly: the error is not hidden
    with pytest.raises(OSError):
        generated.choose(model, "peaks")


def test_the_compile_command_makes_simulate_take_the_generated_kernel(tmp_path, monkeypatch, capsys):
    import json

    from simcore.cli import main

    monkeypatch.setenv(generated.DIR_ENV, str(tmp_path / "kernels"))  # an empty kernel directory
    monkeypatch.setattr(generated, "_ready", set())
    monkeypatch.setattr(generated, "_modules", {})
    monkeypatch.setenv(generated.MODE_ENV, "auto")
    path = write_case(tmp_path)
    scenario = simcore.load(path)
    model = scenario.compile("rigid")
    assert generated.choose(model, "integrate") is None  # not compiled: simulate runs the generic kernel
    said: list[str] = []
    before = simcore.simulate(scenario, ["rigid"], progress=said.append)
    assert any("`simcore compile`" in line for line in said)  # and says how to take the generated one
    assert main(["compile", str(path), "--case", "rigid", "--json"]) == 0
    first = json.loads(capsys.readouterr().out)["kernels"]
    assert [(k["case"], k["kernel"], k["compiled"], k["was_ready"]) for k in first] == [("rigid", "integrate", True,
                                                                                         False)]
    chosen = generated.choose(model, "integrate")
    assert chosen is not None and chosen[2].name == first[0]["pattern"]
    said.clear()
    after = simcore.simulate(scenario, ["rigid"], progress=said.append)
    assert not any("`simcore compile`" in line for line in said)
    np.testing.assert_array_equal(before.trace("rigid").raw.x, after.trace("rigid").raw.x)  # the same bits
    assert main(["compile", str(path), "--case", "rigid", "--json"]) == 0  # once only
    again = json.loads(capsys.readouterr().out)["kernels"]
    assert again[0]["was_ready"] and not again[0]["compiled"]
    assert main(["compile", str(path), "--case", "nonsense"]) == 2
    assert "nonsense: not a case" in capsys.readouterr().err
