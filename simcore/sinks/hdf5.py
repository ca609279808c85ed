"""HDF5 run files (h5py): everything needed to reopen a run without recomputing anything.
Layout (docs/hdf5_layout.md), format_version 2:

/                      attrs: format, format_version, provenance (with run_id, the id shared by the run's
                       .h5/.mcap/.rrd files), scenario name and files, metadata_json
/scenario/text         the scenario TOML as given; vehicle_text the vehicle TOML; changes_json;
                       wind_files_json (the texts of the wind profile files it reads)
/modes/slosh/<name>/   the slosh mode tables used (time_s, mass_kg, station_m, frequency_hz, ...)
/modes/bending/<n>/    the bending mode tables used (time_s, frequency_hz, ..., shape, slope_per_m)
/cases/<case>/         attrs: integrator, step_s, steps, rejected, nfev (right-hand-side evaluations), wall_s
    time_s             output times (s): a hard link to signals/time_s
    signals/time_s     output times (s), an HDF5 dimension scale
    signals/<name>     one dataset per signal on that scale; attrs units, description, kind, group, label
    states, state_derivatives, aux   raw kernel outputs (outputs x states / aux columns)
    peaks              compound table: signal, value, time_s, units
    coefficients/      the compiled model: t_nodes (s), table (attr columns), wind_t (s), wind_v (m/s),
                       breakpoints (s), layout, params, x0, system_t (s: the nodes of the system
                       grid, simcore/model/system.py; the tables are rebuilt from the
                       coefficients on it when the model is integrated again, not on reading)
    loads/             vehicles with a [beam]: stations_m, shear_force_n and bending_moment_n_m (time x
                       station), residuals at the aft free end, envelope/ (max |.| per station and time)

`xarray.open_dataset(path, group="cases/<case>/signals", engine="h5netcdf")` reads one case's
signals with the time coordinate and the units.
"""

from __future__ import annotations

import functools
import json
from pathlib import Path

import h5py
import numpy as np
from h5py import h5a, h5d, h5ds, h5o, h5p, h5s, h5t

from simcore.analysis.loads import Loads
from simcore.analysis.peaks import peaks
from simcore.derive import VehicleModes
from simcore.description.errors import DescriptionError
from simcore.description.scenario import load_scenario
from simcore.description.tables import BendingMode, SloshMode
from simcore.integrate.run import RawTrace
from simcore.model.compile import CompiledModel, interval_slopes
from simcore.record import RunRecord
from simcore.signals import KIND, Signal
from simcore.sinks.atomic import atomic_path
from simcore.traces import CaseTrace

FORMAT = "simcore-run"
FORMAT_VERSION = 2
_STR = h5py.string_dtype()
# No compression: LZF shrinks the raw state arrays about 3x but at ~100 MB/s costs more than
# the whole rest of the file; a four-case run file is a few MB.
_SCALAR = h5s.create(h5s.SCALAR)
_VSTR_FILE, _VSTR_MEM = h5t.py_create(_STR, logical=True), h5t.py_create(_STR)
# What h5py's create_dataset uses, made once for the ~180 datasets of a file: contiguous
# layout, no object timestamps (the file's bytes depend on the run only), no attribute
# creation order; links create intermediate groups ("envelope/...").
_DCPL = h5p.create(h5p.DATASET_CREATE)
_DCPL.set_obj_track_times(False)
_DCPL.set_attr_creation_order(0)
_LCPL = {}
for _cset in (h5t.CSET_ASCII, h5t.CSET_UTF8):
    _LCPL[_cset] = h5p.create(h5p.LINK_CREATE)
    _LCPL[_cset].set_create_intermediate_group(True)
    _LCPL[_cset].set_char_encoding(_cset)
_SLOSH_TABLES = ("time_s", "mass_kg", "station_m", "frequency_hz", "damping_ratio")
_BENDING_TABLES = ("time_s", "frequency_hz", "damping_ratio", "generalized_mass_kg", "stations_m", "shape", "slope_per_m")
_LOADS = (("stations_m", "m", "data stations of the cuts (beam mesh nodes)"),
          ("shear_force_n", "N", "shear force, (output time, station)"),
          ("bending_moment_n_m", "N m", "bending moment, (output time, station)"),
          ("residual_shear_n", "N", "shear force at the aft free end (equilibrium check, ideally 0)"),
          ("residual_moment_n_m", "N m", "bending moment at the aft free end (ideally 0)"))


# -- writing ------------------------------------------------------------------------------
def write_run(path: Path, record: RunRecord) -> Path:
    """Write one run file atomically; returns the final path.

    The file is built in memory (HDF5 core driver, no backing store) and its image written
    by Python: HDF5 itself never meets a write error. (On a full disk HDF5 spews errors from
    object deallocation and can crash the interpreter at exit; Python's write raises one
    OSError ENOSPC, which simcore/sinks/atomic.py turns into a one-line error.)"""
    return write_in_memory(Path(path), lambda f: _write_file(f, record))


def write_in_memory(path: Path, build) -> Path:
    """`build(file)` fills an HDF5 file held in memory; its image is then written to `path`
    atomically (`write_run`); returns the path."""
    with h5py.File(path.name, "w", driver="core", backing_store=False) as f:
        build(f)
        f.flush()
        image = f.id.get_file_image()
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        fh.write(image)
    return path


def _name(name: str) -> tuple[bytes, h5p.PropLCID]:
    """A link name as HDF5 gets it from h5py: ASCII if it is, else UTF-8."""
    try:
        return name.encode("ascii"), _LCPL[h5t.CSET_ASCII]
    except UnicodeEncodeError:
        return name.encode(), _LCPL[h5t.CSET_UTF8]


@functools.lru_cache(maxsize=64)
def _file_type(dtype: np.dtype) -> h5t.TypeID:
    """The HDF5 type a dataset of `dtype` is stored with (h5py's choice), made once per dtype:
    HDF5 copies it into each dataset, and a file has about 180 of them."""
    return h5t.py_create(dtype, logical=True)


@functools.lru_cache(maxsize=64)
def _memory_type(dtype: np.dtype) -> h5t.TypeID:
    """The HDF5 type of a numeric scalar attribute of `dtype`, made once per dtype."""
    return h5t.py_create(dtype)


@functools.lru_cache(maxsize=256)
def _space(shape: tuple) -> h5s.SpaceID:
    """A simple dataspace of `shape`, made once per shape (HDF5 copies it on use)."""
    return h5s.create_simple(shape)


def _new_dataset(parent, name: str, data, attrs: dict | None = None) -> h5d.DatasetID:
    """A new numeric dataset `name` in `parent` (group or its id) holding the array `data`,
    with scalar `attrs` (_new_attrs): what `parent.create_dataset(name, data=data)` writes,
    through h5py's low-level calls with the one shared property list, at about a third of
    the Python cost (h5py's create_dataset checks and builds every option each time)."""
    data = np.ascontiguousarray(data)
    key, lcpl = _name(name)
    d = h5d.create(parent.id if isinstance(parent, h5py.Group) else parent, key, _file_type(data.dtype),
                   _space(data.shape), dcpl=_DCPL, lcpl=lcpl)
    d.write(h5s.ALL, h5s.ALL, data)
    if attrs:
        _new_attrs(d, attrs)
    return d


def _new_attrs(obj, values: dict) -> None:
    """Scalar attributes (text or numpy scalars) on an object (h5py object or low-level id)
    that has none of these names yet: what `obj.attrs[k] = v` writes (text as variable-length
    UTF-8), through h5py's low-level calls, at under half the Python cost per attribute (a
    run file has hundreds)."""
    oid = obj.id if isinstance(obj, (h5py.Group, h5py.Dataset)) else obj
    for key, v in values.items():
        if isinstance(v, str):
            a = h5a.create(oid, key.encode(), _VSTR_FILE, _SCALAR)
            a.write(np.array(v, dtype=_STR), mtype=_VSTR_MEM)
        else:
            v = np.asarray(v)
            a = h5a.create(oid, key.encode(), _memory_type(v.dtype), _SCALAR)
            a.write(v)
        a.close()


def _write_file(f: h5py.File, record: RunRecord) -> None:
    spec = record.spec
    _new_attrs(f, {"format": FORMAT, "format_version": FORMAT_VERSION, **{k: str(v) for k, v in record.provenance.items()},
                   "scenario_name": spec.name, "scenario_file": spec.file, "vehicle_file": spec.vehicle.file,
                   "metadata_json": json.dumps(record.metadata)})
    g = f.create_group("scenario")
    g.create_dataset("text", data=spec.text, dtype=_STR)
    g.create_dataset("vehicle_text", data=spec.vehicle.text, dtype=_STR)
    g.create_dataset("changes_json", data=json.dumps(dict(spec.changes)), dtype=_STR)
    g.create_dataset("wind_files_json", data=json.dumps(spec.wind.profile_files()), dtype=_STR)
    _write_modes(f.create_group("modes"), record.modes)
    cases = f.create_group("cases", track_order=True)
    for name, tr in record.cases.items():
        _write_case(cases.create_group(name), spec, tr, record.loads.get(name))


def _write_modes(g: h5py.Group, modes: VehicleModes) -> None:
    _new_attrs(g, {"description": "slosh and bending mode tables the run used (typed in or derived, simcore/derive)"})
    sl = g.create_group("slosh", track_order=True)
    for m in modes.slosh:
        mg = sl.create_group(m.name)
        _new_attrs(mg, {"tank": m.tank, "mode": m.mode, "description": m.description})
        for key in _SLOSH_TABLES:
            _new_dataset(mg, key, getattr(m, key))
        if m.wall_wave_factor is not None:
            _new_dataset(mg, "wall_wave_factor", m.wall_wave_factor)
    bg = g.create_group("bending", track_order=True)
    for b in modes.bending:
        mg = bg.create_group(str(b.mode))
        _new_attrs(mg, {"mode": b.mode})
        for key in _BENDING_TABLES:
            _new_dataset(mg, key, getattr(b, key))


def _write_case(g: h5py.Group, spec, tr: CaseTrace, loads: Loads | None) -> None:
    raw, model = tr.raw, tr.raw.model
    _new_attrs(g, {"integrator": spec.integrator.method, "step_s": spec.integrator.step_s, "steps": raw.steps,
                   "rejected": raw.rejected, "nfev": raw.nfev, "wall_s": raw.wall_s})
    sg = g.create_group("signals", track_order=True)
    t = _new_dataset(sg, "time_s", tr.time_s, {"units": "s", "long_name": "flight time"})
    h5ds.set_scale(t, b"time_s")
    h5o.link(t, g.id, b"time_s", lcpl=_LCPL[h5t.CSET_ASCII])  # hard link: the same dataset as /cases/<case>/time_s
    for s in tr.signals.values():
        d = _new_dataset(sg, s.name, s.values)
        h5ds.attach_scale(d, t, 0)
        _new_attrs(d, {"units": s.units, "description": s.description, "long_name": s.label, "kind": s.kind.name,
                       "group": s.group})
    # the presentation flags of every signal in one attribute (each is its family's, `kind`)
    _new_attrs(sg, {"flags_json": json.dumps({s.name: {"headline": s.headline, "summary": s.summary,
                                                       "at_peak_of": s.at_peak_of or ""} for s in tr.signals.values()})})
    names = np.array(model.state_names, dtype=object)
    for key, data in (("states", raw.x), ("state_derivatives", raw.dx), ("aux", raw.aux)):
        d = _new_dataset(g, key, data, {"units": "SI (m, rad, m/s, rad/s)" if key != "aux" else "SI (simcore/model/layout.py A_*)"})
        if key != "aux":
            g[key].attrs["state_names"] = names
    pk = peaks(tr)
    table = np.array([(n, p.value, p.time_s, p.units) for n, p in pk.items()],
                     dtype=[("signal", _STR), ("value", "f8"), ("time_s", "f8"), ("units", _STR)])
    g.create_dataset("peaks", data=table)
    c = g.create_group("coefficients")
    _new_attrs(c, {"case": model.case, "t0": model.t0, "t1": model.t1,
                   "names_json": json.dumps({"slosh": list(model.slosh_names), "bending": list(model.bending_modes),
                                             "aero": list(model.aero_names)})})
    seconds = {"units": "s"}
    _new_dataset(c, "t_nodes", model.t_nodes, seconds)
    _new_dataset(c, "table", model.table)
    c["table"].attrs["columns"] = np.array(model.columns, dtype=object)
    _new_dataset(c, "wind_t", model.wind_t, seconds)
    _new_dataset(c, "wind_v", model.wind_v, {"units": "m/s"})
    _new_dataset(c, "breakpoints", model.breakpoints, seconds)
    _new_dataset(c, "layout", model.layout)
    _new_dataset(c, "params", model.params)
    _new_dataset(c, "x0", model.x0)
    _new_dataset(c, "system_t", model.grid, seconds)
    if loads is not None:
        _write_loads(g.create_group("loads"), loads)


def _write_loads(g: h5py.Group, loads: Loads) -> None:
    """Loads histories and envelope of one case (simcore/analysis/loads.py, docs/hdf5_layout.md)."""
    _new_attrs(g, {"method": "force summation (simcore/analysis/loads.py)",
                   "sign_convention": ("bending moment = EI d2u/dx2 (u lateral displacement, x body station); shear force = "
                                       "transverse force of the part forward of the station on the part aft of it, +y")})
    env = loads.envelope()
    rows = [(name, getattr(loads, name), units, description) for name, units, description in _LOADS]
    rows += [("envelope/bending_moment_n_m", env.bending_moment_n_m, "N m", "per station: signed bending moment of largest |M| over the run"),
             ("envelope/bending_moment_time_s", env.bending_moment_time_s, "s", "per station: time of that moment"),
             ("envelope/shear_force_n", env.shear_force_n, "N", "per station: signed shear force of largest |V| over the run"),
             ("envelope/shear_force_time_s", env.shear_force_time_s, "s", "per station: time of that shear force")]
    for name, data, units, description in rows:
        _new_dataset(g, name, data, {"units": units, "description": description})


# -- reading ------------------------------------------------------------------------------
# Every problem of a file given to read_run (a foreign HDF5 file, a damaged or truncated run
# file, a part deleted or rewritten with another type) becomes one DescriptionError naming
# the file and the part: "not a simcore run file: missing /cases/..." or "damaged: ...".
class _Bad(Exception):
    def __init__(self, where: str, reason: str):
        super().__init__(reason)
        self.where, self.reason = where, reason


def _missing(where: str) -> _Bad:
    return _Bad(where, f"not a simcore run file: missing {where}")


def _damaged(where: str, what: str) -> _Bad:
    return _Bad(where, f"damaged: {what}")


def _one_line(text) -> str:
    return " ".join(str(text).split())


def _where(g, key: str) -> str:
    return f"{g.name.rstrip('/')}/{key}"


def _get(g, key: str, kind=h5py.Dataset):
    """g[key], which must be a `kind` (h5py.Dataset or h5py.Group)."""
    where = _where(g, key)
    try:
        obj = g[key]
    except KeyError:
        raise _missing(where) from None
    if not isinstance(obj, kind):
        raise _damaged(where, f"{where} is a {type(obj).__name__.lower()}, expected a {kind.__name__.lower()}")
    return obj


def _attr(obj, key: str):
    where = f"{obj.name} attrs {key}"
    try:
        return obj.attrs[key], where
    except KeyError:
        raise _missing(where) from None


def _str_attr(obj, key: str) -> str:
    v, where = _attr(obj, key)
    if isinstance(v, (bytes, np.bytes_)):
        try:
            return bytes(v).decode()
        except UnicodeDecodeError:
            raise _damaged(where, f"{where} is not UTF-8 text") from None
    if not isinstance(v, str):
        raise _damaged(where, f"{where} is {_describe(v)}, expected text")
    return str(v)


def _num_attr(obj, key: str, integer: bool = False) -> float | int:
    v, where = _attr(obj, key)
    ok = (np.integer, int) if integer else (np.integer, np.floating, int, float)
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, ok):
        raise _damaged(where, f"{where} is {_describe(v)}, expected {'an integer' if integer else 'a number'}")
    return int(v) if integer else float(v)


def _str_list_attr(obj, key: str) -> tuple[str, ...]:
    v, where = _attr(obj, key)
    if not isinstance(v, np.ndarray) or v.ndim != 1 or not all(isinstance(x, (str, bytes)) for x in v):
        raise _damaged(where, f"{where} is {_describe(v)}, expected a list of names")
    return tuple(x.decode() if isinstance(x, bytes) else x for x in v)


def _describe(v) -> str:
    if isinstance(v, np.ndarray):
        return f"an array of {v.dtype} {v.shape}"
    return f"{type(v).__name__} {v!r}"[:80]


def _array(g, key: str, shape: tuple, kind: str = "f", finite: bool = False) -> np.ndarray:
    """The dataset g[key] read as an array: dtype kind among `kind` ('f' floating point,
    'iu' integer), shape `shape` (None: any length in that axis); `finite`: refuse NaN/inf."""
    d = _get(g, key)
    where = d.name
    if d.dtype.kind not in kind:
        raise _damaged(where, f"{where} has dtype {d.dtype}, expected {'floating point' if kind == 'f' else 'integers'}")
    if len(d.shape) != len(shape) or any(n is not None and m != n for m, n in zip(d.shape, shape)):
        expected = "(" + ", ".join("n" if n is None else str(n) for n in shape) + ("," if len(shape) == 1 else "") + ")"
        raise _damaged(where, f"{where} has shape {d.shape}, expected {expected}")
    v = d[()]
    if finite:
        bad = ~np.isfinite(v)
        if bad.any():
            i = np.unravel_index(int(np.argmax(bad)), v.shape)
            raise _damaged(where, f"non-finite value {v[i]} in {where} at index {i[0] if len(i) == 1 else i} "
                           f"({int(bad.sum())} of {v.size} values)")
    return v


def _text(g, key: str) -> str:
    d = _get(g, key)
    try:
        v = d[()]
    except (TypeError, ValueError):
        v = None
    if isinstance(v, bytes):
        try:
            return v.decode()
        except UnicodeDecodeError:
            raise _damaged(d.name, f"{d.name} is not UTF-8 text") from None
    if not isinstance(v, str):
        raise _damaged(d.name, f"{d.name} has dtype {d.dtype} and shape {d.shape}, expected one text")
    return v


def _json(text: str, where: str, kind=dict):
    try:
        v = json.loads(text)
    except ValueError as exc:
        raise _damaged(where, f"{where} is not valid JSON ({_one_line(exc)})") from None
    if not isinstance(v, kind):
        raise _damaged(where, f"{where} holds {type(v).__name__}, expected a JSON {'object' if kind is dict else 'list'}")
    return v


def check_run_file(f: h5py.File, path: Path) -> None:
    """Refuse files that are not simcore run files (names the file and what was found)."""
    fmt = f.attrs.get("format")
    if isinstance(fmt, bytes):
        fmt = fmt.decode(errors="replace")
    if fmt != FORMAT:
        raise DescriptionError(path, "/ attrs format", f"not a simcore run file (format attribute is {fmt!r}, expected {FORMAT!r})")
    try:
        version = _num_attr(f, "format_version", integer=True)
    except _Bad as exc:
        raise DescriptionError(path, "/ attrs format_version", exc.reason) from None
    if version != FORMAT_VERSION:
        raise DescriptionError(path, "/ attrs format_version", f"format version {version}; this simcore reads version "
                               f"{FORMAT_VERSION} (re-run the scenario to rewrite it)")


HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def open_run_file(path: Path) -> h5py.File:
    """Open a run file for reading; a missing, non-HDF5 or damaged file gives a DescriptionError."""
    try:
        f = h5py.File(path, "r")
    except FileNotFoundError:
        raise DescriptionError(path, "-", "file not found") from None
    except OSError as exc:
        try:
            with open(path, "rb") as fh:
                hdf5 = fh.read(8) == HDF5_SIGNATURE
        except OSError:
            hdf5 = False
        what = "damaged HDF5 file (truncated or overwritten?)" if hdf5 else "not an HDF5 file"
        raise DescriptionError(path, "-", f"{what} ({_one_line(exc)})") from None
    try:
        check_run_file(f, path)
    except DescriptionError:
        f.close()
        raise
    except Exception as exc:
        f.close()
        raise DescriptionError(path, "/ attrs", f"damaged: {type(exc).__name__}: {_one_line(exc)}") from None
    return f


def read_run(path: Path) -> RunRecord:
    """The RunRecord stored in a run file: no kernel, no tank or beam analysis. Raises
    DescriptionError naming the file and the missing or damaged part (never another error
    for a bad file: a foreign, truncated or damaged file, missing parts, wrong types, NaN)."""
    path = Path(path)
    with open_run_file(path) as f:
        try:
            prov = {k: v.decode(errors="replace") if isinstance(v, bytes) else str(v)
                    for k, v in f.attrs.items() if k not in ("format", "format_version", "metadata_json")}
            metadata = _json(_str_attr(f, "metadata_json"), "/ attrs metadata_json") if "metadata_json" in f.attrs else {}
            sg = _get(f, "scenario", h5py.Group)
            changes = _json(_text(sg, "changes_json"), "/scenario/changes_json")
            scenario_file = _str_attr(f, "scenario_file") if "scenario_file" in f.attrs else "?"
            wind_files = _json(_text(sg, "wind_files_json"), "/scenario/wind_files_json") if "wind_files_json" in sg else {}
            spec = load_scenario(f"{path}:/scenario/text ({scenario_file})", _text(sg, "text"),
                                 _text(sg, "vehicle_text"), changes, wind_files=wind_files)
            modes = _read_modes(_get(f, "modes", h5py.Group))
            cases, loads = {}, {}
            cg = _get(f, "cases", h5py.Group)
            for case in cg:
                g = _get(cg, case, h5py.Group)
                cases[case] = _read_case(case, g)
                loads[case] = _read_loads(_get(g, "loads", h5py.Group), cases[case].time_s) if "loads" in g else None
            if not cases:
                raise _damaged("/cases", "/cases holds no case")
        except DescriptionError:
            raise
        except _Bad as exc:
            raise DescriptionError(path, exc.where, exc.reason) from None
        except Exception as exc:  # anything else a damaged file can raise (h5py OSError on a bad block, ...)
            raise DescriptionError(path, "-", f"damaged: {type(exc).__name__}: {_one_line(exc)}") from None
    return RunRecord(spec, modes, cases, loads, prov, metadata)


def _read_modes(g: h5py.Group) -> VehicleModes:
    slosh = []
    for name in _get(g, "slosh", h5py.Group):
        mg = _get(g["slosh"], name, h5py.Group)
        time_s = _array(mg, "time_s", (None,))
        n = time_s.size
        tables = [time_s] + [_array(mg, k, (n,)) for k in _SLOSH_TABLES[1:]]
        wave = _array(mg, "wall_wave_factor", (n,)) if "wall_wave_factor" in mg else None
        slosh.append(SloshMode(_str_attr(mg, "tank"), _num_attr(mg, "mode", integer=True), _str_attr(mg, "description"),
                               *tables, wave))
    bending = []
    for name in _get(g, "bending", h5py.Group):
        mg = _get(g["bending"], name, h5py.Group)
        tables = {"time_s": _array(mg, "time_s", (None,)), "stations_m": _array(mg, "stations_m", (None,))}
        n, k = tables["time_s"].size, tables["stations_m"].size
        for key in _BENDING_TABLES:
            if key not in tables:
                tables[key] = _array(mg, key, (n, k) if key in ("shape", "slope_per_m") else (n,))
        bending.append(BendingMode(_num_attr(mg, "mode", integer=True), *(tables[key] for key in _BENDING_TABLES)))
    return VehicleModes(tuple(slosh), tuple(sorted(bending, key=lambda b: b.mode)), None)


def _read_case(case: str, g: h5py.Group) -> CaseTrace:
    c = _get(g, "coefficients", h5py.Group)
    where = f"{c.name} attrs names_json"
    names = _json(_str_attr(c, "names_json"), where)
    for key in ("slosh", "bending", "aero"):
        if not isinstance(names.get(key), list):
            raise _missing(f"{where} {key}") if key not in names else _damaged(where, f"{where} {key} is not a list")
    columns = _str_list_attr(_get(c, "table"), "columns")
    t_nodes = _array(c, "t_nodes", (None,), finite=True)
    table = _array(c, "table", (t_nodes.size, len(columns)))
    wind_t = _array(c, "wind_t", (None,))
    state_names = _str_list_attr(_get(g, "states"), "state_names")
    model = CompiledModel(
        case=_str_attr(c, "case"), t0=_num_attr(c, "t0"), t1=_num_attr(c, "t1"), t_nodes=t_nodes, table=table,
        slope=interval_slopes(t_nodes, table), columns=columns,
        layout=_array(c, "layout", (None,), kind="iu"), params=_array(c, "params", (None,)), wind_t=wind_t,
        wind_v=_array(c, "wind_v", (wind_t.size,)), breakpoints=_array(c, "breakpoints", (None,)),
        x0=_array(c, "x0", (len(state_names),)), state_names=state_names,
        slosh_names=tuple(names["slosh"]), bending_modes=tuple(names["bending"]), aero_names=tuple(names["aero"]),
        grid_t=_array(c, "system_t", (None,), finite=True) if "system_t" in c else None)
    sg = _get(g, "signals", h5py.Group)
    time_s = _array(sg, "time_s", (None,), finite=True)
    if time_s.size < 2 or not np.all(np.diff(time_s) > 0):
        raise _damaged(f"{sg.name}/time_s", f"{sg.name}/time_s is not an increasing grid of at least two times")
    n = time_s.size
    raw = RawTrace(model, time_s, _array(g, "states", (n, len(state_names)), finite=True),
                   _array(g, "state_derivatives", (n, len(state_names)), finite=True), _array(g, "aux", (n, None), finite=True),
                   _num_attr(g, "steps", integer=True), _num_attr(g, "wall_s"),
                   *(_num_attr(g, key, integer=True) if key in g.attrs else 0 for key in ("rejected", "nfev")))
    signals = {}
    for name in sg:
        if name == "time_s":
            continue
        d = _get(sg, name)
        family = _str_attr(d, "kind")
        kind = KIND.get(family)
        if kind is None:
            raise _damaged(f"{d.name} attrs kind", f"signal family {family!r} of {d.name}, unknown to this simcore")
        signals[name] = Signal(name, kind, _array(sg, name, (n,), finite=True), _str_attr(d, "description"),
                               _str_attr(d, "long_name"))
    if not signals:
        raise _damaged(sg.name, f"{sg.name} holds no signal")
    return CaseTrace(case, time_s, signals, raw)


def _read_loads(g: h5py.Group, time_s: np.ndarray) -> Loads:
    n = time_s.size
    stations = _array(g, "stations_m", (None,), finite=True)
    k = stations.size
    shapes = {"shear_force_n": (n, k), "bending_moment_n_m": (n, k)}
    return Loads(time_s, stations, *(_array(g, name, shapes.get(name, (n,)), finite=True) for name, _, _ in _LOADS[1:]))
