"""Wind profiles to a table of the normal wind w_n (m/s) against flight time (docs/model.md section 3).

The horizontal speed W is the sum of the scenario's components, given against flight time
or altitude; altitude is mapped to time through the trajectory table h(t) (which must
increase). w_n = sign W sin(gamma(t)), sign +1 for a head wind, -1 for a tail wind (a
measured profile carries its own sign: its in-plane head-wind component). Turbulence is a
field normal to the path already: it adds to w_n directly (model/turbulence.py, docs/model.md
section 3.7).
The table holds every kink of W, a jump as two entries at the same time, and the smooth
parts sampled every `sample_dt`. `wind_table` also lists the kinks of the tabulated w_n,
the times the integrators put on step boundaries: the kinks and jumps of W and, inside a
1-cosine gust or a design profile (the curved shapes), its samples, where the linear
interpolation of the table bends. Elsewhere the samples are not breakpoints: between kinks W
is straight and w_n bends only with the slow turn of the flight path angle, so an adaptive
step may span many samples. Turbulence samples are not breakpoints either (smooth samples of
a continuous field); only the edges of a turbulence window are (jumps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simcore.description.errors import DescriptionError
from simcore.description.scenario import ALTITUDE_KINDS, Wind, WindComponent
from simcore.description.vehicle import Trajectory
from simcore.model.turbulence import field_along_path, sigma_at_altitude

# --- design wind (type = "design_profile"; docs/scenario_format.md) -----------------------------
DESIGN_ENVELOPE_ALTITUDE_M = np.array([0.0, 1000.0, 5000.0, 10000.0, 14000.0, 16000.0, 20000.0, 25000.0, 30000.0])
DESIGN_ENVELOPE_M_S = {
    # EST throughout: a Kennedy-like scalar wind speed envelope for the windiest monthly reference
    # period, in the shape of NASA-HDBK-1001 (2000) sec. 2.3 / NASA TM-4511 (1993) sec. 2.3 (speed
    # rising through the troposphere to a plateau at the jet-stream level, falling above it), read
    # from the shape of their figures, not from their tables. Anchored on the one stated number:
    # the 95 % wind of about 75 m/s at 10-14 km that SP-106 sec. 7.4 uses (docs/saturn_reference.md C).
    95: np.array([10.0, 18.0, 45.0, 75.0, 75.0, 62.0, 35.0, 25.0, 28.0]),  # EST
    99: np.array([13.0, 24.0, 58.0, 93.0, 93.0, 78.0, 45.0, 33.0, 36.0]),  # EST (about 1.24 x the 95 %)
}
"""Scalar wind speed envelopes (m/s) at DESIGN_ENVELOPE_ALTITUDE_M, per percentile (EST)."""
DESIGN_SHEAR_1KM_M_S = 25.0
"""EST: the 99 % build-up wind speed change over a 1 km layer at 10-14 km at a Kennedy-like
site (NASA-HDBK-1001 / TM-4511 wind shear envelopes; read as about 0.025 1/s)."""
SHEAR_EXPONENT = 0.7
"""Shear against layer thickness: dW(dh) = dW(1 km) (dh / 1 km)^0.7 (Fichtl 1972, J. Spacecraft
Rockets 9; the handbooks' shear envelopes follow it)."""


def design_envelope(percentile: int, altitude_m) -> np.ndarray:
    """Scalar wind speed envelope (m/s) of `percentile` at altitudes (m), linear between the
    tabulated altitudes, held beyond them."""
    return np.interp(np.asarray(altitude_m, dtype=float), DESIGN_ENVELOPE_ALTITUDE_M, DESIGN_ENVELOPE_M_S[percentile])


def design_profile_speed(c: WindComponent, h, side: float = 0.0) -> np.ndarray:
    """Horizontal speed (m/s) of a design_profile at altitudes h (m):

    above the peak altitude H: the envelope E(h), capped at the peak speed W_p = E(H);
    below it: the peak reduced by the build-up shear, max(0, min(E(h), W_p - dW(H - h))),
    dW(dh) = shear_1km (dh / 1 km)^0.7; plus the embedded gust over [gust_start, gust_start + gust_length].
    """
    h = np.asarray(h, dtype=float)
    e = design_envelope(c.percentile, h)
    wp = float(design_envelope(c.percentile, c.peak_altitude))
    below = np.maximum(0.0, np.minimum(e, wp - c.shear_1km * (np.clip(c.peak_altitude - h, 0.0, None) / 1000.0) ** SHEAR_EXPONENT))
    w = np.where(h >= c.peak_altitude, np.minimum(e, wp), below)
    if c.gust_speed > 0:
        w = w + _gust(c.gust_shape, c.gust_start, c.gust_length, c.gust_speed, h, side)
    return w


def shear_depth(c: WindComponent) -> float:
    """How far below the peak (m) the build-up shear curve W_p - dW(dh) reaches zero (where the
    design profile stops bending); 0 without shear."""
    wp = float(design_envelope(c.percentile, c.peak_altitude))
    return 1000.0 * (wp / c.shear_1km) ** (1.0 / SHEAR_EXPONENT) if c.shear_1km > 0 else 0.0


def _gust(shape: str, start: float, length: float, speed: float, u: np.ndarray, side: float) -> np.ndarray:
    """A full 1-cosine ("one_minus_cosine") or a square gust of `speed` over [start, start + length]."""
    if shape == "square":
        a, b = start, start + length
        inside = ((u > a) | ((u == a) & (side > 0))) & ((u < b) | ((u == b) & (side < 0)))
        return np.where(inside, speed, 0.0)
    r = np.clip((u - start) / length, 0.0, 1.0)
    return 0.5 * speed * (1.0 - np.cos(2.0 * np.pi * r))


# --- components ------------------------------------------------------------------------------
def component_reference(wind: Wind, c: WindComponent) -> str:
    """"time" or "altitude": the coordinate component c is given in."""
    return "altitude" if c.kind in ALTITUDE_KINDS else wind.reference


def component_sign(wind: Wind, c: WindComponent) -> float:
    """+1 / -1: head or tail wind; a profile's in-plane speeds carry their own sign."""
    return 1.0 if c.kind == "profile" else wind.sign


def component_kinks(c: WindComponent) -> list[float]:
    """Coordinates where component c has a kink or a jump (s or m)."""
    if c.kind in ("table", "profile"):
        return list(c.points)
    if c.kind == "square_gust":
        return [c.start, c.start + c.ramp, c.start + c.length, c.start + c.length + c.ramp]
    if c.kind == "turbulence":
        return [u for u in (c.start, c.end) if np.isfinite(u)]
    if c.kind == "design_profile":
        out = list(DESIGN_ENVELOPE_ALTITUDE_M) + [c.peak_altitude]
        return out + ([c.gust_start, c.gust_start + c.gust_length] if c.gust_speed > 0 else [])
    return [c.start, c.start + c.length]


def component_jumps(c: WindComponent) -> list[float]:
    """Coordinates where component c jumps (a square edge without ramp, a turbulence window's edges)."""
    if c.kind == "square_gust" and c.ramp == 0.0:
        return [c.start, c.start + c.length]
    if c.kind == "design_profile" and c.gust_speed > 0 and c.gust_shape == "square":
        return [c.gust_start, c.gust_start + c.gust_length]
    if c.kind == "turbulence":
        return component_kinks(c)
    return []


def component_speed(c: WindComponent, u: np.ndarray, side: float = 0.0) -> np.ndarray:
    """Horizontal speed (m/s) of component c at coordinates u (0 for turbulence, which is not
    a horizontal wind: see `wind_tables`).

    `side` = -1/+1 takes the left/right limit at a jump (a square gust without ramp).
    """
    u = np.asarray(u, dtype=float)
    if c.kind == "buildup":
        return c.speed * np.clip((u - c.start) / c.length, 0.0, 1.0)
    if c.kind == "square_gust":
        a, b = c.start, c.start + c.length
        if c.ramp > 0:
            up = np.clip((u - a) / c.ramp, 0.0, 1.0)
            down = np.clip((u - b) / c.ramp, 0.0, 1.0)
            return c.speed * (up - down)
        return _gust("square", a, c.length, c.speed, u, side)
    if c.kind == "one_minus_cosine":
        r = np.clip((u - c.start) / c.length, 0.0, 1.0)
        if c.shape == "ramp":
            return 0.5 * c.speed * (1.0 - np.cos(np.pi * r))
        return 0.5 * c.speed * (1.0 - np.cos(2.0 * np.pi * r))
    if c.kind == "turbulence":
        return np.zeros_like(u)
    if c.kind == "design_profile":
        return design_profile_speed(c, u, side)
    return np.interp(u, np.asarray(c.points), np.asarray(c.speeds))


def horizontal_speed(wind: Wind, u: np.ndarray, side: float = 0.0) -> np.ndarray:
    """The horizontal speed W (m/s, w_n = sign W sin gamma) of the components given in the
    wind's own reference coordinate, at coordinates u; profiles and design profiles (always
    against altitude) count only when the wind's reference is altitude, turbulence never."""
    total = np.zeros_like(np.asarray(u, dtype=float))
    for c in wind.components:
        if component_reference(wind, c) == wind.reference:
            total = total + component_sign(wind, c) * wind.sign * component_speed(c, u, side)
    return total


def turbulence_active(c: WindComponent, times: np.ndarray, to_time, side: float = 0.0) -> np.ndarray:
    """1 where turbulence component c acts at `times` (s), else 0: over [start, end] closed
    without a side (an edge on the table's first or last time is on), and at an edge the left
    (side -1) or right (+1) value."""
    a, b = float(to_time(c.start)), float(to_time(c.end))
    inside = ((times > a) | ((times == a) & (side >= 0))) & ((times < b) | ((times == b) & (side <= 0)))
    return inside.astype(float)


def _snap(u: np.ndarray, exact: list[float]) -> np.ndarray:
    """u with values within round-off of a jump coordinate set to it exactly (an altitude
    mapped to time and back is not bit-exact; the side of a jump needs equality)."""
    u = np.array(u, dtype=float)
    for x in exact:
        u[np.abs(u - x) <= 1e-9 * max(1.0, abs(x))] = x
    return u


@dataclass(frozen=True)
class WindTable:
    """The tabulated normal wind: times (s, non-decreasing, a jump a repeated time), w_n (m/s,
    everything), turbulence (m/s, its turbulence part, on the same times), kinks (s)."""

    times: np.ndarray
    values: np.ndarray
    turbulence: np.ndarray
    kinks: np.ndarray


def wind_table(wind: Wind, traj: Trajectory, t_lo: float, t_hi: float, sample_dt: float,
               file: str = "scenario", window: tuple[float, float] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tabulate w_n(t) on [t_lo, t_hi] (s).

    Returns (times, w_n values, kink times): times non-decreasing (a jump appears as a
    repeated time with the left and right values), kinks the times the integrator must
    put on step boundaries, inside (t_lo, t_hi): component starts / ends, ramp edges and
    table points (in time for an altitude-referenced wind), jumps, trajectory nodes, and the
    samples inside a 1-cosine gust or a design profile. `window`: see `wind_tables`.
    """
    tab = wind_tables(wind, traj, t_lo, t_hi, sample_dt, file, window)
    return tab.times, tab.values, tab.kinks


def wind_tables(wind: Wind, traj: Trajectory, t_lo: float, t_hi: float, sample_dt: float,
                file: str = "scenario", window: tuple[float, float] | None = None) -> WindTable:
    """`wind_table` with the turbulence part kept apart (for the traces).

    `window` (s): the flight window whose slowest speed sets the turbulence grid spacing (the
    table may start earlier for gust penetration; the field must not depend on that).
    """
    tn = traj.time_s
    h = traj.altitude_m
    needs_altitude = [i for i, c in enumerate(wind.components) if component_reference(wind, c) == "altitude"]
    needs_altitude += [i for i, c in enumerate(wind.components) if c.kind == "turbulence" and c.sigma is None]
    if needs_altitude and np.any(np.diff(h) <= 0):
        key = "wind.reference" if wind.reference == "altitude" else f"wind.components[{needs_altitude[0]}].type"
        raise DescriptionError(file, key, "altitude-referenced winds need a strictly increasing trajectory.altitude_m")
    alt_to_time = lambda u: np.interp(u, h, tn, left=-np.inf, right=np.inf)  # noqa: E731
    alt_of = lambda t: np.interp(t, tn, h)  # noqa: E731
    same = lambda u: np.asarray(u, dtype=float)  # noqa: E731
    to_time = {"time": same, "altitude": alt_to_time}
    to_coord = {"time": same, "altitude": alt_of}

    comps = [(c, component_reference(wind, c)) for c in wind.components]
    kinks = [float(to_time[ref](u)) for c, ref in comps for u in component_kinks(c)]
    jump_times = sorted({t for c, ref in comps for t in map(float, to_time[ref](component_jumps(c))) if t_lo < t < t_hi})
    kinks = sorted({k for k in kinks + list(tn) if t_lo < k < t_hi})
    grid = np.arange(t_lo, t_hi + 0.5 * sample_dt, sample_dt)
    grid = grid[grid < t_hi - 1e-9 * sample_dt]
    times = np.unique(np.concatenate([grid, kinks, [t_lo, t_hi]]))

    gamma = np.interp(times, tn, traj.flight_path_angle_rad)
    sin_g = np.sin(gamma)
    w_lo, w_hi = window if window is not None else (t_lo, t_hi)
    turb_fields = []
    for c, ref in comps:
        if c.kind != "turbulence":
            continue
        unit = field_along_path(c.model, c.scale_m, c.seed, tn, traj.velocity_m_s, times, sample_dt,
                                v_window=(w_lo, w_hi))
        sigma = c.sigma if c.sigma is not None else sigma_at_altitude(c.severity, alt_of(times))
        turb_fields.append((c, to_time[ref], sigma * unit))

    def evaluate(idx: np.ndarray, side: float) -> tuple[np.ndarray, np.ndarray]:
        t = times[idx]
        det = np.zeros(t.size)
        for c, ref in comps:
            if c.kind != "turbulence":
                u = _snap(to_coord[ref](t), component_jumps(c)) if ref == "altitude" else t
                det += component_sign(wind, c) * component_speed(c, u, side)
        turb = np.zeros(t.size)
        for c, tt, field in turb_fields:
            turb += field[idx] * turbulence_active(c, t, tt, side)
        return det * sin_g[idx], turb

    everything = np.arange(times.size)
    det, turb = evaluate(everything, 0.0)
    if jump_times:
        j = np.searchsorted(times, jump_times)
        left_d, left_t = evaluate(j, -1.0)
        right_d, right_t = evaluate(j, +1.0)
        keep = np.ones(times.size, dtype=bool)
        keep[j] = False
        jt = times[j]
        all_t = np.concatenate([times[keep], jt, jt])
        order = np.lexsort((np.r_[np.zeros(keep.sum()), np.zeros(jt.size), np.ones(jt.size)], all_t))
        det = np.concatenate([det[keep], left_d, right_d])[order]
        turb = np.concatenate([turb[keep], left_t, right_t])[order]
        times = all_t[order]
    curved = [(float(to_time[ref](c.start)), float(to_time[ref](c.start + c.length)))
              for c, ref in comps if c.kind == "one_minus_cosine"]
    curved += [(float(to_time[ref](c.gust_start)), float(to_time[ref](c.gust_start + c.gust_length)))
               for c, ref in comps if c.kind == "design_profile" and c.gust_speed > 0 and c.gust_shape != "square"]
    curved += [(float(to_time[ref](c.peak_altitude - shear_depth(c))), float(to_time[ref](c.peak_altitude)))
               for c, ref in comps if c.kind == "design_profile"]
    inside = np.zeros(np.shape(times), dtype=bool)
    for a, b in curved:
        inside |= (a < times) & (times < b)
    bends = np.asarray(times)[inside & (t_lo < times) & (times < t_hi)].tolist()
    return WindTable(times, det + turb, turb, np.array(sorted(set(kinks) | set(jump_times) | set(bends))))
