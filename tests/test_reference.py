"""The Numba kernel against the independent plain-NumPy reference (simcore/model/reference.py).

(a) derivative and auxiliary outputs at random states and times, every case and several
sensor / control / actuator / wind options: the kernel's stage with the system evaluated
exactly at the time, to round-off, and with the integrators' interpolated system tables
(simcore/model/system.py): to round-off at the grid nodes, within the stated model
difference between them (docs/implementation.md); (b) whole integrations (kernel RK4 and
Dormand-Prince against piecewise DOP853 of the reference), including the peaks of every
summary signal; (c) the physical checks of docs/model.md section 2 on the reference itself,
so (a) does not merely compare two copies of one mistake.
"""

from __future__ import annotations

import zlib

import numpy as np

import simcore
import pytest

from builders import scenario_dict, vehicle_dict, write_case
from simcore.analysis.linear import kernel_rhs as stage_rhs
from simcore.analysis.peaks import peaks
from simcore.cases import CASES
from simcore.integrate.run import RawTrace, simulate
from simcore.model import layout as L
from simcore.model.equations import find_interval
from simcore.model.reference import reference_solve, reference_terms
from simcore.model.system import GRID_TOL, system_nodes
from simcore.traces import build_traces

AUX_KEYS = {L.A_BETA_C: "beta_c", L.A_BETA_DOT: "beta_dot", L.A_WIND: "wind", L.A_ALPHA: "alpha",
            L.A_PHI_I: "phi_i", L.A_RATE: "rate", L.A_ACCEL: "accel", L.A_ACCEL_IN: "accel_in",
            L.A_COMMAND: "beta_c",  # the actuator input: beta_c itself without a command delay
            L.A_COMMAND_RATE: "command_rate"}
RATE = L.A_COMMAND_RATE
"""The command rate d(beta_c)/dt = c . z' + c' . z: the stage with the system frozen at t
has c' = 0 (compared with the reference's frozen rate c . z'); the tables' c' is the slope
of their quadratic piece, one-sided at a coefficient node where the reference's central
difference averages both sides (compared within twice the c' . z term)."""


def wide_limits(sc: dict) -> dict:
    sc["actuator"].update(deflection_limit_deg=45.0, rate_limit_deg_s=1000.0)
    return sc


def _lag1_act2(sc):
    sc["control"]["lag_p1_s"] = 0.02
    sc["actuator"] = {"order": 2, "frequency_hz": 15.0, "damping_ratio": 0.6,
                      "deflection_limit_deg": 45.0, "rate_limit_deg_s": 1000.0}


def _act2_binding(sc):
    sc["actuator"] = {"order": 2, "frequency_hz": 8.0, "damping_ratio": 0.6,
                      "deflection_limit_deg": 8.0, "rate_limit_deg_s": 20.0}


VARIANTS = {  # name: (modifier of the wide-limit default scenario, scale of the random states)
    "default": (lambda sc: None, 0.01),
    "ideal_sensors_g2": (lambda sc: (sc.update(sensors={}), sc["control"].update(accelerometer_gain_rad_per_m_s2=0.002)), 0.01),
    "lag2_g2": (lambda sc: sc["control"].update(lag_p1_s=0.05, lag_p2_s2=0.001, accelerometer_gain_rad_per_m_s2=0.002), 0.01),
    "lag1_act2": (_lag1_act2, 0.01),
    "act1_limits_bind": (lambda sc: sc["actuator"].update(deflection_limit_deg=8.0, rate_limit_deg_s=20.0), 0.3),
    "act2_limits_bind": (_act2_binding, 0.3),
    "gust_penetration": (lambda sc: sc["wind"].update(gust_penetration=True), 0.01),
}


def load(tmp_path, modify=None, step_s: float | None = None):
    sc = wide_limits(scenario_dict())
    if modify is not None:
        modify(sc)
    if step_s is not None:
        sc["integrator"]["step_s"] = step_s
    return simcore.load(write_case(tmp_path, vehicle_dict(), sc))


def kernel_rhs(model, t, x, exact=True):
    """(dx, aux, wind interval) from the Numba stage at time t: with the system evaluated
    exactly at t, or (exact=False) with the model's interpolated system tables."""
    iw = find_interval(model.wind_t, t, 0)
    dx, aux = stage_rhs(model, t, x, exact=exact)
    return dx, aux, iw


def model_difference_bound(model, t, x):
    """Bounds on |dx - dx_exact| and |aux - aux_exact| of the interpolated system tables at
    time t, from the grid test (simcore/model/system.py `refine_grid`): every row r of G and H
    within GRID_TOL max_j |G_rj| of the exact matrices at the pieces' quarter points, where
    the interpolation error of the quadratic peaks (within a few per cent), so with a factor
    2 everywhere in the piece: |dy_r| <= 2 GRID_TOL max_j |G_rj| sum_j |z_j|. Positions are
    exact; the actuator rows see the command's bound through their gain."""
    lay, p = model.layout, model.params
    nq = 2 + int(lay[L.L_NB]) + int(lay[L.L_NS])
    oact, na = int(lay[L.L_OACT]), int(lay[L.L_NA])
    g, h, _, bad = system_nodes(np.array([t]), model.t_nodes, model.table, model.slope, lay, p)
    assert bad < 0
    z1 = np.abs(x).sum() + na * np.abs(model.wind_v).max()  # sum_j |z_j|: states, station winds
    by = 2 * GRID_TOL * np.abs(g[0]).max(axis=0) * z1 + 1e-14
    dx_bound = np.zeros(model.n_states)
    dx_bound[nq:oact] = by[:-1]
    gain = 1.0 / p[L.P_TAU] if lay[L.L_ACT] == 1 else p[L.P_WACT] ** 2
    dx_bound[oact:] = gain * by[-1] + 1e-14
    aux_bound = 2 * GRID_TOL * np.abs(h[0]).max(axis=0) * z1 + 1e-14
    aux_bound[L.A_COMMAND] = by[-1]  # the actuator input: the G row (A_BETA_C comes from H)
    aux_bound[L.A_BETA_C] = max(aux_bound[L.A_BETA_C], by[-1])
    aux_bound[L.A_BETA_DOT] = dx_bound[oact]
    return dx_bound, aux_bound


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize("case", CASES)
def test_rhs_matches_kernel(tmp_path, case, variant):
    modify, scale = VARIANTS[variant]
    model = load(tmp_path, modify).compile(case)
    rng = np.random.default_rng(zlib.crc32(f"{case}/{variant}".encode()))
    grid = model.system.t
    nodes = np.concatenate([[model.t0, model.t1], rng.choice(grid, 4)])  # system grid nodes (10 s is one)
    between = np.concatenate([[10.5], rng.uniform(model.t0, model.t1, 4)])
    assert 10.0 in grid and not np.any(np.isin(between, grid))
    worst = 0.0
    for t in np.concatenate([nodes, between]):
        for _ in range(3):
            x = rng.normal(size=model.n_states) * scale
            # (1) the stage with the system evaluated exactly at t: the coefficient-interpolated
            # equations, to round-off at any time
            dk, aux, iw = kernel_rhs(model, t, x)
            ref = reference_terms(model, t, x, iw)
            np.testing.assert_allclose(dk, ref["dx"], rtol=1e-10, atol=1e-14, err_msg=f"{case} {variant} t={t}")
            for k, name in AUX_KEYS.items():
                name = "command_rate_frozen" if k == RATE else name
                np.testing.assert_allclose(aux[k], ref[name], rtol=1e-10, atol=1e-14, err_msg=f"aux {name} t={t}")
            gain_change = abs(ref["command_rate"] - ref["command_rate_frozen"])
            worst = max(worst, np.max(np.abs(dk - ref["dx"]) / np.maximum(np.abs(ref["dx"]), 1e-300)))
            # (2) the interpolated system tables the integrators step: round-off at the grid
            # nodes; between them within the model difference of docs/implementation.md
            dt, auxt, _ = kernel_rhs(model, t, x, exact=False)
            assert abs(auxt[RATE] - ref["command_rate"]) <= 2 * gain_change + 1e-9 * abs(ref["command_rate"]) + 1e-14
            auxt[RATE] = ref["command_rate"]  # checked just above
            if t in nodes:
                np.testing.assert_allclose(dt, ref["dx"], rtol=1e-10, atol=1e-14, err_msg=f"tables at node t={t}")
                for k, name in AUX_KEYS.items():
                    np.testing.assert_allclose(auxt[k], ref[name], rtol=1e-10, atol=1e-14, err_msg=f"aux {name} t={t}")
            else:
                dx_bound, aux_bound = model_difference_bound(model, t, x)
                assert np.all(np.abs(dt - ref["dx"]) <= dx_bound), (t, np.abs(dt - ref["dx"]) / dx_bound)
                ref_aux = np.array([ref[AUX_KEYS[k]] for k in range(L.A_SIZE)])
                assert np.all(np.abs(auxt - ref_aux) <= aux_bound), (t, np.abs(auxt - ref_aux) / aux_bound)
    assert worst < 1e-10


@pytest.mark.parametrize("case", CASES)
def test_reference_physics_checks(tmp_path, case):
    """docs/model.md sec. 2 checks, on the reference: M SPD; a rotated rigid vehicle accelerates at g phi."""
    model = load(tmp_path).compile(case)
    nq = 2 + int(model.layout[L.L_NB]) + int(model.layout[L.L_NS])
    t, phi = 5.2, 0.01  # before the wind build-up starts (w_n = 0)
    m, F, D, V = (np.interp(t, model.t_nodes, model.table[:, k]) for k in (L.C_M, L.C_F, L.C_D, L.C_V))
    g = (F - D) / m
    x = np.zeros(model.n_states)
    x[1] = phi
    # 1) no normal force, beta = 0, any lateral speed: yddot = g phi, everything else at rest
    ns, na = int(model.layout[L.L_NS]), int(model.layout[L.L_NA])
    quiet = model.table.copy()
    quiet[:, [L.aero_base(ns, i) + 1 for i in range(na)]] = 0.0
    x[nq] = 3.0
    r = reference_terms(model.with_table(quiet), t, x)
    M = r["M"]
    assert np.allclose(M, M.T, rtol=0, atol=0) and np.all(np.linalg.eigvalsh(M) > 0)
    np.testing.assert_allclose(r["qdd"], np.eye(nq)[0] * g * phi, rtol=1e-12, atol=1e-14 * g)
    # 2) the nominal trajectory rotated by phi (ydot = V phi): no alpha, no slosh, no accelerometer output
    x[nq] = V * phi
    r = reference_terms(model, t, x)
    np.testing.assert_allclose(r["N"], 0.0, atol=1e-9)
    np.testing.assert_allclose(r["qdd"], np.eye(nq)[0] * g * phi, rtol=1e-12, atol=1e-14 * g)
    assert abs(r["alpha"]) < 1e-15 and abs(r["accel_in"]) < 1e-12


def compare_run(model, integ, rate_hz):
    trace = simulate(model, integ, rate_hz)
    ref = reference_solve(model, 1e-11, 1e-13, trace.t)
    peak = np.abs(ref).max(axis=0)
    rel = np.abs(trace.x - ref).max(axis=0) / peak
    return rel, dict(zip(model.state_names, rel))


def test_rk4_matches_reference_elastic_slosh(tmp_path):
    scen = load(tmp_path, step_s=1e-3)
    model = scen.compile("elastic_slosh")
    rel, named = compare_run(model, scen.integrator, scen.output_rate_hz)
    assert rel.max() < 1e-6, named  # observed ~3e-9 (order-4 step error; 2e-10 at 0.5 ms)


def test_dopri5_matches_reference_square_gust(tmp_path):
    """Wind jumps (square gust without ramp): left value before, right value after, in both."""
    def modify(sc):
        sc["wind"]["components"].append({"type": "square_gust", "start_s": 8.0, "duration_s": 1.0, "speed_m_s": 5.0})
        sc["integrator"].update(method="dopri5", rtol=1e-10, atol=1e-12, step_s=1e-3)
    scen = load(tmp_path, modify)
    model = scen.compile("elastic_slosh")
    assert np.sum(np.diff(model.wind_t) == 0) == 2
    rel, named = compare_run(model, scen.integrator, scen.output_rate_hz)
    assert rel.max() < 1e-6, named  # observed ~1e-9


def test_rk4_matches_reference_lags_actuator2(tmp_path):
    """Second-order control lag, accelerometer feedback and second-order actuator (rigid_slosh)."""
    def modify(sc):
        sc["control"].update(lag_p1_s=0.02, lag_p2_s2=1e-4, accelerometer_gain_rad_per_m_s2=0.001)
        sc["actuator"] = {"order": 2, "frequency_hz": 15.0, "damping_ratio": 0.6,
                          "deflection_limit_deg": 45.0, "rate_limit_deg_s": 1000.0}
    scen = load(tmp_path, modify, step_s=1e-3)
    model = scen.compile("rigid_slosh")
    assert list(model.layout[[L.L_CF, L.L_ACT]]) == [2, 2]
    rel, named = compare_run(model, scen.integrator, scen.output_rate_hz)
    assert rel.max() < 1e-6, named  # observed ~2e-8


def reference_trace(model, t_out):
    """The summary signals of the coefficient-interpolated NumPy reference: states by piecewise
    DOP853 at rtol 1e-11 (`reference_solve`), derivatives and auxiliary outputs from
    `reference_terms` at the output times (the wind interval looked up as the kernel does)."""
    x = reference_solve(model, 1e-11, 1e-13, t_out)
    dx = np.empty_like(x)
    aux = np.empty((x.shape[0], L.A_SIZE))
    for i, t in enumerate(t_out):
        r = reference_terms(model, t, x[i], find_interval(model.wind_t, t, 0))
        dx[i] = r["dx"]
        aux[i] = [r[AUX_KEYS[k]] for k in range(L.A_SIZE)]
    return build_traces(RawTrace(model, t_out, x, dx, aux, 0, 0.0))


@pytest.mark.parametrize("scenario", ["synthetic", "sp106_maxq_gust"])
def test_peaks_match_the_coefficient_interpolated_reference(tmp_path, scenario):
    """The model difference of the interpolated system tables (docs/implementation.md), on what
    users read: the peak of every summary signal of a kernel RK4 run (the scenario's 1 ms step)
    within 1e-6 relative of the NumPy reference, which interpolates the coefficients, for the
    full elastic_slosh case of the synthetic test scenario (its actuator limits do not bind)
    and of the default scenario (the engine rate limit binds)."""
    scen = load(tmp_path, step_s=1e-3) if scenario == "synthetic" else simcore.load(scenario)
    model = scen.compile("elastic_slosh")
    kernel = build_traces(simulate(model, scen.integrator, scen.output_rate_hz))
    ref = peaks(reference_trace(model, kernel.time_s))
    got = peaks(kernel)
    assert set(got) == set(ref) and len(got) >= 8
    rel = {n: abs(got[n].value - ref[n].value) / abs(ref[n].value) for n in ref}
    assert max(rel.values()) < 1e-6, rel  # observed 1.6e-8 (sp106), 7e-9 (synthetic): both the engine rate


@pytest.mark.parametrize("variant", ["lag2_g2", "act2_limits_bind", "gust_penetration"])
def test_derivatives_of_many_states_give_each_the_bits_of_it_alone(tmp_path, variant):
    """`equations.derivatives` takes a matrix of states (the system builder's unit vectors,
    all at once): each column gets exactly what that state alone gets, the actuator's limits
    (its command beyond the deflection limit in some columns) and the station winds included."""
    from simcore.model.equations import DERIVATIVES_EXTRA, derivatives, mass_factor

    modify, scale = VARIANTS[variant]
    model = load(tmp_path, modify).compile("elastic_slosh")
    lay, p = model.layout, model.params
    nx, na, ns, nb = (int(lay[k]) for k in (L.L_NX, L.L_NA, L.L_NS, L.L_NB))
    nr, npt = 2 + nb, L.N_FIXED_POINTS + ns + na
    rng = np.random.default_rng(zlib.crc32(variant.encode()))
    t = 10.3
    i = find_interval(model.t_nodes, t, 0)
    c = model.table[i] + (t - model.t_nodes[i]) * model.slope[i]
    mr = np.empty((nr, nr))
    assert mass_factor(c, lay, mr)

    def run(x, wn):
        m = x.shape[1]
        dx, aux = np.full((nx, m), np.nan), np.zeros((L.A_SIZE, m))  # (the stage sets A_COMMAND_RATE)
        derivatives(x, c, wn, 1.5, lay, p, dx, aux, mr, np.empty((nr, m)),
                    np.empty((2 * npt + na + ns + DERIVATIVES_EXTRA, m)))
        return dx, aux

    x = rng.normal(size=(nx, 12)) * scale
    x[:, ::2] *= 200.0  # half the columns far enough out for the deflection limit
    wn = rng.normal(size=(max(na, 1), 12)) * 10.0
    dx, aux = run(x, wn)
    assert np.all(np.isfinite(dx)) and np.all(np.isfinite(aux))
    o, blim = int(lay[L.L_OACT]), p[L.P_BLIM]
    stopped = np.abs(aux[L.A_COMMAND]) > blim  # the command beyond the deflection limit: clamped
    assert 0 < stopped.sum() < x.shape[1], (aux[L.A_COMMAND], blim)
    for j in range(x.shape[1]):
        dx1, aux1 = run(np.ascontiguousarray(x[:, j:j + 1]), np.ascontiguousarray(wn[:, j:j + 1]))
        assert dx1[:, 0].tobytes() == dx[:, j].tobytes() and aux1[:, 0].tobytes() == aux[:, j].tobytes(), j
