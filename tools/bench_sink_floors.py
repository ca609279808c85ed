"""Benchmark: what the sinks' required content alone costs, against the simulation, side by side.

Whether the target "each sink no slower than the simulation" (tools/bench_sinks.py) can be
met while the files hold what their formats require: this measures, alternately with the
simulation of the default scenario's four cases (median of --repeat rounds), files that
hold only part of a run file, each written as the sinks write theirs (in memory, then
atomically: temporary name, fsync, rename, directory fsync):

HDF5 (docs/hdf5_layout.md):
  * `hdf5 per-signal floor`: only what the per-signal layout requires of each signal - one
    dataset per signal, attached to its case's `time_s` dimension scale (what
    `xarray.open_dataset(..., group="cases/<case>/signals", engine="h5netcdf")` reads as
    the time coordinate), with `units` and `description` attributes - and nothing else;
  * `hdf5 one 2-D dataset per case`: the same values as one (time, signal) dataset per case
    with the names, units and descriptions as three array attributes: the data volume
    without the per-signal objects;
  * `hdf5 run file`: the whole file (`sinks.hdf5.write_run`).
Rerun (docs/implementation.md, the recording):
  * `rerun time series`: the recording with only the summary and the time series;
  * `rerun + blueprint`: and the default blueprint (a view per quantity);
  * `rerun run file`: the whole recording, with the 3D vehicle (`sinks.rerun_sink.write_rrd`).

Usage: python tools/bench_sink_floors.py [SCENARIO] [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import h5py  # noqa: E402
import rerun as rr  # noqa: E402
from h5py import h5ds  # noqa: E402

import simcore  # noqa: E402
from simcore.record import RunRecord  # noqa: E402
from simcore.sinks import hdf5, rerun_sink  # noqa: E402
from simcore.sinks.atomic import atomic_path  # noqa: E402


def hdf5_per_signal_floor(path: Path, record: RunRecord) -> Path:
    def build(f):
        for case, tr in record.cases.items():
            sg = f.create_group(f"cases/{case}/signals", track_order=True)
            t = hdf5._new_dataset(sg, "time_s", tr.time_s, {"units": "s"})
            h5ds.set_scale(t, b"time_s")
            for s in tr.signals.values():
                d = hdf5._new_dataset(sg, s.name, s.values)
                h5ds.attach_scale(d, t, 0)
                hdf5._new_attrs(d, {"units": s.units, "description": s.description})
    return hdf5.write_in_memory(path, build)


def hdf5_matrix_per_case(path: Path, record: RunRecord) -> Path:
    def build(f):
        text = h5py.string_dtype()
        for case, tr in record.cases.items():
            g = f.create_group(f"cases/{case}")
            hdf5._new_dataset(g, "time_s", tr.time_s, {"units": "s"})
            sigs = list(tr.signals.values())
            d = g.create_dataset("signals", data=np.stack([s.values for s in sigs], axis=1))
            for key, values in (("names", [s.name for s in sigs]), ("units", [s.units for s in sigs]),
                                ("descriptions", [s.description for s in sigs])):
                d.attrs.create(key, np.array(values, dtype=object), dtype=text)
    return hdf5.write_in_memory(path, build)


def _encode(record: RunRecord, with_blueprint: bool) -> bytes:
    """The recording's summary and time series (rerun_sink's own logging), with or without
    its default blueprint; no 3D vehicle."""
    rec = rr.RecordingStream("simcore", recording_id=rerun_sink.recording_id(record), send_properties=False)
    stream = rec.binary_stream()
    if with_blueprint:
        rec.send_blueprint(rerun_sink.blueprint(record), make_active=False, make_default=True)
    rec.log("summary", rr.TextDocument(rerun_sink.summary_markdown(record), media_type=rr.MediaType.MARKDOWN), static=True)
    rerun_sink._log_time_series(rec, record)
    data = stream.read(flush=True) or b""
    rec.disconnect()
    return data + (stream.read(flush=False) or b"")


def rerun_part(path: Path, record: RunRecord, with_blueprint: bool) -> int:
    with atomic_path(path) as tmp:
        data = _encode(record, with_blueprint)
        with open(tmp, "wb") as fh:
            fh.write(data)
    return len(data)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="sp106_maxq_gust", help="scenario file or bundled name")
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()
    sc = simcore.load(args.scenario)
    record = simcore.simulate(sc).record  # compile / load the kernel
    with tempfile.TemporaryDirectory() as d:
        out = Path(d)
        steps = {
            "simulation (4 cases)": lambda: simcore.simulate(sc),
            "hdf5 per-signal floor": lambda: hdf5_per_signal_floor(out / "floor.h5", record),
            "hdf5 one 2-D dataset per case": lambda: hdf5_matrix_per_case(out / "matrix.h5", record),
            "hdf5 run file": lambda: hdf5.write_run(out / "run.h5", record),
            "rerun time series": lambda: rerun_part(out / "series.rrd", record, False),
            "rerun + blueprint": lambda: rerun_part(out / "blueprint.rrd", record, True),
            "rerun run file": lambda: rerun_sink.write_rrd(out / "run.rrd", record),
        }
        for fn in steps.values():
            fn()  # warm
        times = {name: [] for name in steps}
        for _ in range(args.repeat):
            for name, fn in steps.items():
                start = time.perf_counter()
                fn()
                times[name].append(time.perf_counter() - start)
        sizes = {name: (out / f).stat().st_size for name, f in (
            ("hdf5 per-signal floor", "floor.h5"), ("hdf5 one 2-D dataset per case", "matrix.h5"),
            ("hdf5 run file", "run.h5"), ("rerun time series", "series.rrd"), ("rerun + blueprint", "blueprint.rrd"),
            ("rerun run file", "run.rrd"))}
    t = {name: float(np.median(v)) for name, v in times.items()}
    t_sim = t["simulation (4 cases)"]
    print(f"scenario {sc.name}, median of {args.repeat} rounds (each file written as the sinks write theirs)")
    print(f"{'file':<34s}{'time (ms)':>10s}{'x sim':>8s}{'size (MB)':>11s}")
    for name, v in t.items():
        size = f"{sizes[name] / 1e6:>11.2f}" if name in sizes else ""
        print(f"{name:<34s}{v * 1e3:>10.1f}{v / t_sim:>8.2f}{size}")
    print(f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main()
