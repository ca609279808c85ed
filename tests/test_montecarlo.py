"""Monte Carlo: statistics through the pipeline, reproducibility, replay, failures, resume, killed worker."""

from __future__ import annotations

import json
import os
import signal

import numpy as np
import pytest

import simcore

from builders import scenario_dict, study_dict, write_study
from simcore.cli import main
from simcore.montecarlo.batch import run_batch
from simcore.montecarlo.execute import run_study
from simcore.montecarlo.replay import replay_run
from simcore.montecarlo.results import PartStore
from simcore.montecarlo.study import load_study


def _gust_only(study):
    """Linear case: only the gust magnitude varies, nothing else; no build-up; wide limits."""
    study["wind"]["peak_speed_m_s"] = 0.0
    study["wind"]["gust_duration_s"] = 1.0
    study["wind"]["gust_onset_s"] = 10.0
    study["vehicle"] = {}
    return study


def _wide_limits():
    s = scenario_dict()
    s["actuator"].update(deflection_limit_deg=45.0, rate_limit_deg_s=1000.0)
    return s


@pytest.mark.generated_kernels  # the study compiles its cases' kernels first; the worker loads them
def test_peak_statistics_scale_with_the_gust_through_the_whole_pipeline(tmp_path):
    study = load_study(write_study(tmp_path, _gust_only(study_dict(runs=12)), _wide_limits()))
    out = run_study(study, tmp_path / "out", workers=1, progress=False)
    assert out.runs == 12 and out.failed == 0
    import h5py

    with h5py.File(out.results_h5) as f:
        gust = f["runs/params"][:, list(f["runs/params"].attrs["names"]).index("gust_speed_m_s")]
        slosh = np.abs(f["peaks/elastic_slosh/slosh_lox_m/value"][()])
        st = dict(f["statistics/elastic_slosh/slosh_lox_m"].attrs)
        assert sorted(f["runs/run_id"][()]) == list(range(12))
    ratio = slosh / gust  # a linear system from rest: the peak is proportional to the gust
    assert np.ptp(ratio) / ratio.mean() < 1e-9
    k = ratio.mean()
    assert st["mean"] == pytest.approx(k * gust.mean(), rel=1e-9)
    assert st["p50"] == pytest.approx(k * np.percentile(gust, 50), rel=1e-9)
    assert st["max"] == pytest.approx(k * gust.max(), rel=1e-9)
    assert out.kernel_cache_misses == 0  # the worker loaded the compiled kernel from the cache


def test_same_seed_same_results_and_replay_equals_batch(tmp_path):
    study = load_study(write_study(tmp_path))
    a = run_batch(study, [0, 1, 2, 3])
    b = run_batch(study, [3, 2], threads=2)
    for case in a.peaks:
        for name, (v, t) in a.peaks[case].items():
            np.testing.assert_array_equal(v[[3, 2]], b.peaks[case][name][0])
            np.testing.assert_array_equal(t[[3, 2]], b.peaks[case][name][1])
    np.testing.assert_array_equal(a.params[[3, 2]], b.params)
    assert np.unique(a.params[:, 1]).size == 4  # the gust really is dispersed
    run = replay_run(study, 2)
    values = run.metadata["dispersed_values"]
    assert [values[n] for n in a.param_names] == list(a.params[2])
    for case in run.cases:
        beta = run.trace(case)["engine_deflection_deg"]
        i = int(np.argmax(np.abs(beta)))
        assert beta[i] == a.peaks[case]["engine_deflection_deg"][0][2]
    # the replay's run file holds the run as flown: dispersed values and the dispersed wind table
    stored = simcore.open_run(run.save(tmp_path / "replay", ["h5"])[0])
    assert stored.metadata["dispersed_values"] == values and stored.metadata["run_id"] == 2
    case = run.cases[0]
    flown, nominal = stored.trace(case).raw.model, study.scenario.compile(case)
    assert not np.array_equal(flown.wind_v, nominal.wind_v)
    np.testing.assert_array_equal(flown.wind_v, run.trace(case).raw.model.wind_v)
    assert 1 in a.traces and set(a.traces[1]) == {"rigid_slosh", "elastic_slosh"}


def test_blown_up_runs_are_recorded_as_failed_with_their_values(tmp_path):
    """A step far too large for the 12 Hz rate gyro makes RK4 blow up in every run: each run
    is kept with its drawn values and the reason, and the study still completes."""
    sc = scenario_dict()
    sc["integrator"]["step_s"] = 0.1
    sc["output"]["rate_hz"] = 10.0
    s = study_dict(runs=6)
    s["study"]["cases"] = ["rigid_slosh"]
    study = load_study(write_study(tmp_path, s, sc))
    r = run_batch(study, range(6))
    assert r.failed.all() and np.all(np.isfinite(r.params))
    assert all("integration stopped at t =" in reason and "blow-up" in reason for reason in r.reasons)
    assert r.peaks["rigid_slosh"] == {}  # no run produced a trace, so no peak is reported
    out = run_study(study, tmp_path / "out", workers=1, progress=False)
    assert out.runs == 6 and out.failed == 6
    import h5py

    with h5py.File(out.results_h5) as f:
        assert f["runs/failed"][()].all()
        assert all("blow-up" in (x.decode() if isinstance(x, bytes) else x) for x in f["runs/reason"][()])
        np.testing.assert_array_equal(f["runs/params"][()], r.params)


def test_interrupted_study_resumes_without_losing_or_repeating_runs(tmp_path):
    path = write_study(tmp_path, study_dict(runs=9))
    study = load_study(path)

    def stop_after_two(n):
        if n == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_study(study, tmp_path / "out", workers=1, progress=False, on_task_done=stop_after_two)
    parts = PartStore(tmp_path / "out" / "synthetic_mc.parts")
    assert len(parts.done_ids()) == 6
    with pytest.raises(FileExistsError):
        run_study(study, tmp_path / "out", workers=1, progress=False)
    out = run_study(study, tmp_path / "out", workers=1, progress=False, resume=True)
    merged = parts.merged()
    assert merged.run_ids.tolist() == list(range(9)) and out.runs == 9
    fresh = run_batch(study, range(9))
    np.testing.assert_array_equal(merged.peaks["elastic_slosh"]["slosh_lox_m"][0], fresh.peaks["elastic_slosh"]["slosh_lox_m"][0])


def test_killed_worker_loses_and_repeats_nothing(tmp_path):
    from dask.distributed import Client, LocalCluster

    study = load_study(write_study(tmp_path, study_dict(runs=24)))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        pids = list(client.run(os.getpid).values())
        killed = []

        def kill_one(n):
            if n == 1 and not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        out = run_study(study, tmp_path / "out", client=client, progress=False, on_task_done=kill_one)
    assert killed
    merged = PartStore(tmp_path / "out" / "synthetic_mc.parts").merged()
    assert merged.run_ids.tolist() == list(range(24)) and out.runs == 24 and out.failed == 0


def test_cli_json_and_report(tmp_path, capsys):
    path = write_study(tmp_path, study_dict(runs=6))
    assert main(["montecarlo", str(path), "--workers", "1", "--out", str(tmp_path / "out"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["runs"] == 6 and doc["failed"] == 0
    row = doc["statistics"]["elastic_slosh"]["engine_deflection_deg"]
    assert set(row) == {"mean", "std", "p50", "p95", "p99", "max"}
    import h5py

    with h5py.File(doc["outputs"]["h5"]) as f:  # the statistics are those of the stored per-run |peak|
        peaks = np.abs(f["peaks/elastic_slosh/engine_deflection_deg/value"][()])
    assert peaks.size == 6 and np.ptp(peaks) > 0
    assert row["mean"] == pytest.approx(peaks.mean(), rel=1e-12)
    assert row["std"] == pytest.approx(peaks.std(ddof=1), rel=1e-12)
    for key, q in (("p50", 50), ("p95", 95), ("p99", 99)):
        assert row[key] == pytest.approx(np.percentile(peaks, q), rel=1e-12), key
    assert row["max"] == pytest.approx(peaks.max(), rel=1e-12)
    png = tmp_path / "mc.png"
    assert main(["montecarlo", "--report", doc["outputs"]["h5"], "--plot", str(png)]) == 0
    assert "p99_87" in capsys.readouterr().out and png.read_bytes()[:4] == b"\x89PNG"
    assert main(["montecarlo", str(path), "--runs", "0"]) == 2


def test_measured_profiles_give_the_head_wind_component_against_altitude(tmp_path):
    (tmp_path / "winds").mkdir()
    rows = "altitude_m,speed_m_s,direction_deg\n0,0,270\n8000,40,270\n12000,60,250\n20000,20,270\n"
    (tmp_path / "winds" / "a.csv").write_text(rows)
    (tmp_path / "winds" / "b.csv").write_text(rows.replace("270", "90"))
    s = study_dict(runs=4)
    s["wind"] = {"profiles_dir": "winds", "launch_azimuth_deg": 90.0}
    study = load_study(write_study(tmp_path, s))
    from simcore.montecarlo.dispersion import dispersed_model, draw
    from simcore.montecarlo.batch import base_models

    base = base_models(study)["rigid_slosh"]
    traj = study.scenario.vehicle.trajectory
    for run in range(4):
        values = draw(study, run)
        p = study.profiles[int(values["profile_index"])]
        model = dispersed_model(base, study, values)
        t = np.array([6.0, 10.0, 14.0])
        h = np.interp(t, traj.time_s, traj.altitude_m)
        head = np.interp(h, p.altitude_m, p.speed_m_s * np.cos(p.direction_rad - np.radians(90.0)))
        expected = head * np.sin(np.interp(t, traj.time_s, traj.flight_path_angle_rad))
        np.testing.assert_allclose(np.interp(t, model.wind_t, model.wind_v), expected, rtol=1e-6, atol=1e-9)
        # a wind from the west (270 deg) on an eastward launch blows downrange: a tail wind, w_n < 0
        assert (expected[1] < 0) == (p.name == "a.csv")
    assert {p.name for p in study.profiles} == {"a.csv", "b.csv"}


def test_beam_vehicle_studies_report_the_bending_moment(tmp_path):
    from pathlib import Path

    from builders import to_toml
    from simcore.description import DescriptionError

    scen = Path(__file__).resolve().parent.parent / "scenarios" / "sp106_maxq_gust_beam.toml"
    s = study_dict(runs=2)
    s["study"].update(scenario=str(scen), cases=["elastic"])
    s["wind"] = {"buildup_start_s": 58.5, "buildup_duration_s": 11.5, "peak_speed_m_s": 75.0,
                 "gust_speed_m_s": {"dist": "uniform", "low": 6.0, "high": 12.0}, "gust_duration_s": 1.0,
                 "gust_onset_s": 70.0}
    path = tmp_path / "beam_study.toml"
    path.write_text(to_toml(s))
    with pytest.raises(DescriptionError, match="cg_shift_m"):
        load_study(path)
    del s["vehicle"]["cg_shift_m"]
    path.write_text(to_toml(s))
    study = load_study(path)
    r = run_batch(study, [0, 1])
    moment = r.peaks["elastic"]["bending_moment_max_n_m"][0]
    assert np.all(np.isfinite(moment)) and np.all(np.abs(moment) > 1e6)
    m1 = replay_run(study, 1).trace("elastic")["bending_moment_max_n_m"]
    assert m1[np.argmax(np.abs(m1))] == moment[1]


def test_worker_processes_give_the_results_of_worker_threads(tmp_path, capsys):
    import h5py

    path = write_study(tmp_path, study_dict(runs=6))
    files = {}
    for flag in ([], ["--processes"]):  # the local cluster's workers: threads (default) or processes
        out = tmp_path / ("processes" if flag else "threads")
        assert main(["montecarlo", str(path), "--workers", "2", "--out", str(out), "--json", *flag]) == 0
        files[bool(flag)] = json.loads(capsys.readouterr().out)["outputs"]["h5"]
    with h5py.File(files[False]) as a, h5py.File(files[True]) as b:
        assert sorted(a["peaks"]) == sorted(b["peaks"]) == ["elastic_slosh", "rigid_slosh"]
        for case in a["peaks"]:
            for name in a["peaks"][case]:
                for what in ("value", "time_s"):
                    np.testing.assert_array_equal(a[f"peaks/{case}/{name}/{what}"][()], b[f"peaks/{case}/{name}/{what}"][()])
    assert main(["montecarlo", str(path), "--processes", "--scheduler", "tcp://127.0.0.1:8786",
                 "--out", str(tmp_path / "x")]) == 2  # a running cluster has its own workers
    assert "--processes" in capsys.readouterr().err
