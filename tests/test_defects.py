"""Regression tests of fixed defects: DOPRI5 breakpoints, the RK4 step grid, the Numba cache
check, dead coefficient columns, least_damped without roots, description files read once,
the boundary command on public argparse API."""

from __future__ import annotations

import ast
import json
import os
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from builders import study_dict, write_study
from simcore import jit_cache
from simcore.analysis.linear import evaluate
from simcore.analysis.root_locus import least_damped, roots_at, window_times
from simcore.integrate.run import StepGridError, simulate
from simcore.model import layout as L

PACKAGE = Path(jit_cache.__file__).resolve().parent


def _err(a, b):
    """Largest state difference, each state scaled by its peak in b."""
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b).max(axis=0), 1e-12)))


# ---- 1. DOPRI5 steps are bounded by the wind's kinks, not by its samples ------------------

def _straight_wind(s):
    """Build-up and a square gust: straight between kinks (the samples are not kinks)."""
    s["actuator"].update(deflection_limit_deg=45.0, rate_limit_deg_s=1000.0)
    s["wind"]["components"] = [
        {"type": "buildup", "start_s": 5.5, "duration_s": 4.0, "speed_m_s": 30.0},
        {"type": "square_gust", "start_s": 11.0, "duration_s": 1.0, "speed_m_s": 6.0}]
    s["output"]["rate_hz"] = 10.0


def test_dopri5_steps_span_the_wind_samples_and_agree_with_rk4(make_scenario):
    sc = make_scenario(None, _straight_wind)
    model = sc.compile("elastic_slosh")
    samples = np.sum((model.wind_t > model.t0) & (model.wind_t < model.t1))
    assert samples > 900  # sampled every 10 ms over 10 s
    ref = simulate(model, replace(sc.integrator, step_s=0.5e-3), 10.0).x  # RK4
    loose = simulate(model, replace(sc.integrator, method="dopri5", rtol=1e-4, atol=1e-7, step_s=1e-3), 10.0)
    assert loose.steps < samples / 2, (loose.steps, samples)  # ~300 (>= 1000 when every sample was a stop)
    # the breakpoints are the coefficient nodes and the true kinks: build-up ends, gust edges
    for edge in (5.5, 9.5, 11.0, 12.0):
        assert np.any(np.isclose(model.breakpoints, edge, rtol=0, atol=1e-12)), edge
    assert model.breakpoints.size < 20
    assert loose.rejected > 0  # reported: the first trial steps and the gust edges are rejected
    assert _err(loose.x, ref) < 2e-3
    tight = simulate(model, replace(sc.integrator, method="dopri5", rtol=1e-7, atol=1e-10, step_s=1e-3), 10.0)
    assert _err(tight.x, ref) < 1e-6  # against an RK4 error of ~1e-10 at 0.5 ms


def test_a_one_minus_cosine_gust_keeps_its_samples_as_breakpoints(make_scenario):
    """Its tabulated shape bends at every sample (linear interpolation): a step over them
    would spoil DOPRI5's error estimate, so inside the gust the samples stay stops."""
    sc = make_scenario()  # the default wind has a 1-cosine gust over 10..11 s
    model = sc.compile("rigid")
    inside = model.wind_t[(model.wind_t > 10.0) & (model.wind_t < 11.0)]
    assert inside.size >= 90 and np.all(np.isin(inside, model.breakpoints))
    outside = model.wind_t[(model.wind_t > 11.0 + 1e-9) & (model.wind_t < model.t1)]
    assert np.sum(np.isin(outside, model.breakpoints)) <= 2  # only coefficient nodes


def test_dispersed_runs_break_only_at_their_own_gust_edges(tmp_path):
    from simcore.montecarlo.batch import base_models
    from simcore.montecarlo.dispersion import dispersed_model, draw
    from simcore.montecarlo.study import load_study

    study = load_study(write_study(tmp_path, study_dict(runs=3)))  # square gusts of random onset and length
    base = base_models(study)["rigid_slosh"]
    for run in range(3):
        v = draw(study, run)
        model = dispersed_model(base, study, v)
        edges = [v["gust_onset_s"], v["gust_onset_s"] + v["gust_duration_s"]]
        assert all(np.any(np.isclose(model.breakpoints, e, rtol=0, atol=1e-12)) for e in edges)
        assert model.breakpoints.size < 20 < model.wind_t.size


def test_gust_penetration_lead_keeps_the_wind_samples_on_the_rk4_step_grid(make_scenario):
    """The table starts early for the tail to see the wind; it starts a whole number of samples
    early, so the samples (no longer breakpoints) still fall on RK4 step boundaries."""
    def slow(v):
        v["trajectory"]["velocity_m_s"] = [260.0 + 240.0 * k / 4 for k in range(5)]  # L/V_min not round

    def pen(s):
        s["wind"]["gust_penetration"] = True

    sc = make_scenario(slow, pen)
    model = sc.compile("rigid")
    h = sc.integrator.step_s
    assert model.wind_t[0] < model.t0 - 60.0 / 260.0
    k = (model.wind_t - model.t0) / h
    np.testing.assert_allclose(k, np.round(k), atol=1e-6)


# ---- 2. RK4 never changes its step to fit the window ---------------------------------------

def test_rk4_refuses_a_window_or_output_interval_that_is_not_whole_steps(make_scenario):
    sc = make_scenario()
    model = sc.compile("rigid")
    rk4 = replace(sc.integrator, method="rk4", step_s=0.001)
    odd = replace(model, t1=model.t0 + 10.005)  # 10005 steps of 1 ms, but 1000.5 outputs at 100 Hz
    with pytest.raises(StepGridError) as exc:
        simulate(odd, rk4, 100.0)
    msg = str(exc.value)
    assert isinstance(exc.value, ValueError) and "\n" not in msg
    assert "10.005 s" in msg and "0.001 s" in msg and "15 s or 15.01 s" in msg
    with pytest.raises(StepGridError, match=r"not a whole number of RK4 steps.*15 s or 15\.0008 s"):  # 12500.6 steps
        simulate(replace(model, t1=model.t0 + 10.0005), replace(rk4, step_s=0.0008), 1250.0)
    with pytest.raises(StepGridError, match="output interval 0.01 s"):  # 10 ms is 3.33 steps of 3 ms
        simulate(model, replace(rk4, step_s=0.003), 100.0)
    with pytest.raises(StepGridError, match="window"):  # DOPRI5 too: outputs must end on t1
        simulate(odd, replace(sc.integrator, method="dopri5", step_s=1e-3), 100.0)
    # a whole window runs at exactly the stated step: steps = window / step, outputs on the grid
    tr = simulate(replace(model, t1=model.t0 + 10.01), rk4, 100.0)
    assert tr.steps == 10010 and tr.t.size == 1002
    np.testing.assert_allclose(tr.t, model.t0 + 0.01 * np.arange(1002), rtol=0, atol=1e-9)


# ---- 3. the Numba cache check: no side effect at import, listed sources exist --------------

def test_every_kernel_source_exists_and_every_kernel_module_is_listed():
    missing = [rel for rel in jit_cache.KERNEL_SOURCES if not (PACKAGE / rel).is_file()]
    assert not missing, f"jit_cache.KERNEL_SOURCES lists missing files: {missing}"
    # (the generated kernels under __pycache__ are named by the listed sources' hash, integrate/generated.py)
    with_kernels = {p.relative_to(PACKAGE).as_posix() for p in PACKAGE.rglob("*.py")
                    if "__pycache__" not in p.parts and "@njit" in p.read_text()}
    assert with_kernels <= set(jit_cache.KERNEL_SOURCES), with_kernels - set(jit_cache.KERNEL_SOURCES)


def _package_copy(tmp_path: Path) -> tuple[Path, list[Path], Path]:
    """A copy of the package with a stale stamp and dummy cache files: (root, dummies, stamp)."""
    root = tmp_path / "site"
    shutil.copytree(PACKAGE, root / "simcore", ignore=shutil.ignore_patterns("__pycache__"))
    dummies = []
    for sub in jit_cache.CACHE_DIRS:
        d = root / "simcore" / sub / "__pycache__"
        d.mkdir(parents=True, exist_ok=True)
        dummies.append(d / "dummy.kernel-1.py311.nbi")
        dummies[-1].write_bytes(b"not a cache index")
    stamp = root / "simcore" / jit_cache.STAMP
    stamp.write_text("stale")
    return root, dummies, stamp


def _python(root: Path, code: str) -> str:
    env = dict(os.environ, PYTHONPATH=str(root), PYTHONDONTWRITEBYTECODE="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=root, capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_importing_the_integrators_leaves_the_numba_cache_alone(tmp_path):
    root, dummies, stamp = _package_copy(tmp_path)
    where = _python(root, "import simcore, simcore.integrate, simcore.integrate.run, simcore.analysis.linear, "
                          "simcore.cli; print(simcore.__file__)")
    assert Path(where).resolve().is_relative_to(root.resolve())  # the copy was imported
    assert all(d.exists() for d in dummies) and stamp.read_text() == "stale"
    # the check itself (run before the first kernel call) does purge a stale cache
    _python(root, "from simcore import jit_cache; jit_cache.ensure_consistent_once()")
    assert not any(d.exists() for d in dummies)
    assert stamp.read_text() == jit_cache._digest(root / "simcore")


def test_the_cache_check_runs_once_before_the_first_kernel_call(make_scenario, monkeypatch):
    calls = []
    monkeypatch.setattr(jit_cache, "_checked", False)
    monkeypatch.setattr(jit_cache, "ensure_consistent", lambda root=PACKAGE: calls.append(root) or False)
    sc = make_scenario()
    model = sc.compile("rigid")
    evaluate(model, model.t0, np.zeros(model.n_states))
    assert len(calls) == 1
    simulate(model, sc.integrator, 10.0)
    assert len(calls) == 1


# ---- 4. no dead coefficient columns ---------------------------------------------------------

#: Columns the kernel does not read, by design: outputs (dynamic pressure, wall wave factors),
#: the sensor stations (kept with the other stations for the record and the cg dispersion),
#: and a mode's displacement at the gyros (the gyros read slopes; the per-point layout is uniform).
OUTPUT_ONLY = ("dynamic_pressure_pa", "x_attitude_gyro_m", "x_rate_gyro_m", "_wall_wave_factor",
               "_Y_attitude_gyro", "_Y_rate_gyro")


def test_the_kernel_reads_every_coefficient_column_but_the_outputs(make_scenario):
    def options(s):
        s["wind"]["gust_penetration"] = True  # the nose station matters
        s["control"]["accelerometer_gain_rad_per_m_s2"] = 0.002

    from simcore.analysis.linear import kernel_rhs

    def rhs(m, t, x):  # the kernel's stage with the model's own wind (a 1-cosine gust at t)
        return kernel_rhs(m, t, x)[0]  # the system evaluated exactly at t from m's coefficients

    sc = make_scenario(None, options)
    model = sc.compile("elastic_slosh")
    params = model.params.copy()
    params[[L.P_BLIM, L.P_RLIM]] = 1e30  # actuator limits off: the gains act on the engine
    model = replace(model, params=params)
    t = 10.3
    x = np.random.default_rng(3).normal(size=model.n_states) * 0.01
    base = rhs(model, t, x)
    dead = []
    for j, name in enumerate(model.columns):
        tab = model.table.copy()
        tab[:, j] += 0.1 * (np.max(np.abs(np.nan_to_num(tab[:, j]))) + 1.0)
        if np.array_equal(rhs(model.with_table(tab), t, x), base):
            dead.append(name)
    unexpected = [n for n in dead if not any(k in n for k in OUTPUT_ONLY)]
    assert not unexpected, f"coefficient columns the kernel never reads: {unexpected}"


# ---- 5. least_damped with no qualifying root ------------------------------------------------

def test_least_damped_is_none_without_roots_and_the_minimum_otherwise(make_scenario):
    model = make_scenario().compile("rigid_slosh")
    assert least_damped(model, []) is None
    times = window_times(model)
    t, root = least_damped(model, times)
    osc = [(r.damping_ratio, float(tt)) for tt in times for r in roots_at(model, tt, loop_only=True)
           if r.imag > 0 and r.frequency_hz > 1e-7]
    assert (root.damping_ratio, t) == min(osc)


# ---- 6. a description file is read once -----------------------------------------------------

def test_read_or_parse_reads_the_file_once(tmp_path, monkeypatch):
    from simcore.description.errors import DescriptionError
    from simcore.description.fields import read_or_parse

    path = tmp_path / "a.toml"
    path.write_text("a = 1\n")
    versions = iter(["a = 1\n", "a = 2\n"])  # the file changes between two reads
    original = Path.read_text
    monkeypatch.setattr(Path, "read_text",
                        lambda self, *a, **k: next(versions) if self == path else original(self, *a, **k))
    table, text = read_or_parse(path, None)
    assert table == {"a": 1} and text == "a = 1\n"  # the text is the one parsed
    monkeypatch.undo()
    with pytest.raises(DescriptionError, match="file not found"):
        read_or_parse(tmp_path / "missing.toml", None)
    (tmp_path / "bad.toml").write_bytes(b"a = \xff\n")
    with pytest.raises(DescriptionError, match="cannot be read"):
        read_or_parse(tmp_path / "bad.toml", None)


# ---- 7. the boundary command on public argparse API -----------------------------------------

BOUNDARY = ["boundary", "--mu", "0.1", "--nu", "2.5", "--zeta-c", "0.7", "--a0", "3.5", "--json"]


def test_boundary_takes_a_negative_range_as_one_value(capsys):
    from simcore.cli import main

    docs = []
    for form in (["--xi-range", "-3.5,1.0"], ["--xi-range=-3.5,1.0"], ["--xi-range", "-.5,1"]):
        assert main(BOUNDARY + form) == 0
        docs.append(json.loads(capsys.readouterr().out))
    assert docs[0]["xi_s"][0] == -3.5 and docs[0]["xi_s"][-1] == 1.0
    assert docs[0] == docs[1]
    assert docs[2]["xi_s"][0] == -0.5
    assert main(BOUNDARY[:-1] + ["--xi-e", "-1"]) == 2  # a plain negative number still reaches the check


def test_the_command_line_uses_no_private_argparse_attributes():
    for rel in ("commands/boundary.py", "cli.py"):
        tree = ast.parse((PACKAGE / rel).read_text())
        private = [n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)
                   and n.attr.startswith("_") and not n.attr.startswith("__")]
        assert not private, (rel, private)


def test_long_rk4_runs_in_pieces_give_the_same_trace_and_report_progress(make_scenario, monkeypatch):
    """A long run is integrated in kernel calls of CHUNK_STEPS steps with progress between them;
    each piece restarts from the stored output state, so the trace equals a single call's."""
    import simcore.integrate.run as integrate_run

    sc = make_scenario()
    model = sc.compile("elastic_slosh")
    whole = integrate_run.simulate(model, sc.integrator, sc.output_rate_hz)
    monkeypatch.setattr(integrate_run, "CHUNK_STEPS", 700)  # 70 outputs of 10 steps a piece
    seen = []
    pieces = integrate_run.simulate(model, sc.integrator, sc.output_rate_hz, progress=lambda f, s: seen.append(f))
    assert pieces.steps == whole.steps and len(seen) == (whole.t.size - 1) // 70
    assert seen == sorted(seen) and 0 < seen[0] < seen[-1] < 1
    np.testing.assert_allclose(pieces.x, whole.x, rtol=0, atol=1e-12 * np.abs(whole.x).max())
    np.testing.assert_allclose(pieces.t, whole.t, rtol=0, atol=1e-12)
