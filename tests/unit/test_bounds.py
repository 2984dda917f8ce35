"""The performance bounds (auv_sil.bounds, issue 25 item 1; docs/explanation/bounds.md).

Fast: synthetic disturbances on the linear rows for the QP's known answers, one short
realistic run for the replay, and the Kalman filter on its own model.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_core.vehicle import VehicleParams
from auv_sil.bounds import causal as cb
from auv_sil.bounds import disturbance as dd
from auv_sil.bounds import preview as pv
from auv_sil.sim.scenario import Scenario

DT = 0.01
REALISTIC = Scenario.from_mapping({'preset': 'realistic'})


def synthetic_off(d_k, d_m, duration=40.0, transient=15.0) -> dd.OffRun:
    """An OffRun with given row disturbances (functions of t), angles from the rows."""
    t = np.arange(0.0, duration, DT)
    dk, dm = d_k(t), d_m(t)
    vp = VehicleParams()
    z = np.zeros_like(t)
    off = dd.OffRun(scenario=REALISTIC, t=t, phi=z, theta=z, d_k=dk, d_m=dm, ext_lat=np.zeros((len(t), 3)),
                    ext_vert=np.zeros((len(t), 2)), window=t >= transient, nu=np.zeros((len(t), 6)))
    phi = dd.simulate(*_row(vp, 'roll')[:2], dk[:, None], DT) @ np.array([1.0, 0.0])
    theta = dd.simulate(*_row(vp, 'pitch')[:2], dm[:, None], DT) @ np.array([1.0, 0.0])
    return dataclasses.replace(off, phi=phi, theta=theta)


def _row(vp, axis):
    m = dd.axis_model(vp, axis, 'row')
    return m.A, m.B_ext, m


def solve(off, limits, weights=None, rate=20.0, eps=1e-5):
    vp = VehicleParams()
    roll, pitch = dd.axis_model(vp, 'roll', 'row'), dd.axis_model(vp, 'pitch', 'row')
    return pv.solve_preview(off, roll, pitch, pv.allocation(REALISTIC), limits,
                            pv.PreviewParams(qp_rate_hz=rate, model='row', eps=eps), weights=weights)


def eff(y, y_off, w):
    return 100.0 * (1.0 - np.var(y[w]) / np.var(y_off[w]))


NO_LIMITS = pv.FinLimits(None, None, None, 0.0, 'sincos')


def test_no_limits_cancels_the_disturbance_in_the_linear_model():
    # two incommensurate sines per axis: the unlimited fins cancel both (>= 99.9 %)
    off = synthetic_off(lambda t: 300 * np.sin(0.9 * t) + 120 * np.sin(2.1 * t + 1),
                        lambda t: 500 * np.sin(1.3 * t + 0.3) + 200 * np.sin(0.6 * t))
    sol = solve(off, NO_LIMITS)
    assert eff(sol.phi, sol.phi_d, off.window) > 99.9
    assert eff(sol.theta, sol.theta_d, off.window) > 99.9
    # the linear model driven by the disturbance alone is the synthetic OFF record itself
    assert np.allclose(sol.phi_d, off.phi, rtol=0, atol=1e-12)


def _fundamental(y, t, w, win):
    c, s = np.cos(w * t[win]), np.sin(w * t[win])
    return math.hypot(2 * np.mean(y[win] * c), 2 * np.mean(y[win] * s))


@pytest.mark.parametrize('ratio', [0.5, 5.0])
def test_sinusoid_against_a_rate_limit_gives_the_analytic_amplitude(ratio):
    """Roll alone, D = A sin(w t), every fin rate-limited to r. The roll mode (all fins alike)
    makes K = g f, g = sum |c_i|. Within the limit (A < g r / w) the fins cancel D: their
    amplitude is A / g. Far beyond it the optimum slews at +-r all the time: a triangle wave
    whose fundamental is 4 r / (pi w) (the plant filters the harmonics)."""
    L = pv.allocation(REALISTIC)
    g = float(np.abs(L[1]).sum())
    r, w = math.radians(60.0), 1.2
    amp = ratio * g * r / w
    off = synthetic_off(lambda t: amp * np.sin(w * t), lambda t: 0.0 * t)
    limits = pv.FinLimits(None, r, None, 0.0, 'sincos')
    sol = solve(off, limits, weights=(1.0, 0.0), eps=1e-8)
    f = np.stack([np.interp(off.t, sol.t_knots, sol.f_knots[:, i]) for i in range(4)], axis=1)
    f_roll = f @ np.sign(L[1]) / 4.0
    a1 = _fundamental(f_roll, off.t, w, off.window)
    if ratio < 1:
        # 5 %: the cost is on the knots only, which leaves the fins' shape between them free
        # (measured 3.3 % low; the efficiency, on every tick, is the analytic 100 %)
        assert a1 == pytest.approx(amp / g, rel=0.05)
        assert eff(sol.phi, sol.phi_d, off.window) > 99.9
    else:
        # 3 %: the turn-arounds fall on the 20 Hz knots, not on the half-periods (measured 2.4 % low)
        assert a1 == pytest.approx(4.0 * r / (math.pi * w), rel=0.03)
        rate = np.abs(np.diff(sol.f_knots[off.window[::5][:len(sol.f_knots)]], axis=0)) / 0.05
        assert np.mean(rate > 0.98 * r) > 0.9  # slewing at the limit nearly all the time


def test_qp_never_exceeds_the_limits_and_they_bind():
    off = synthetic_off(lambda t: 900 * np.sin(1.1 * t) + 300 * np.sin(2.4 * t),
                        lambda t: 1500 * np.sin(0.8 * t + 0.5) + 400 * np.sin(1.9 * t))
    a_max, r, tau = math.radians(20.0), math.radians(60.0), 0.1
    limits = pv.FinLimits(math.sin(a_max) * math.cos(a_max), r, a_max, tau, 'sincos')
    sol = solve(off, limits)
    f = sol.f_knots
    dtq = 0.05
    slope = np.diff(f, axis=0) / dtq
    tol = 1e-4  # rad: OSQP's eps_abs = 1e-5 on the scaled problem
    assert np.max(np.abs(f)) <= limits.shape_max + 1e-12
    assert np.max(np.abs(slope)) * dtq <= r * dtq + tol
    assert np.max(np.abs(f[:-1] + tau * slope)) <= a_max + tol
    assert np.max(np.abs(f[1:] + tau * slope)) <= a_max + tol
    # the disturbance is beyond the fins: the limits are active
    assert np.max(np.abs(f)) > 0.99 * limits.shape_max
    assert np.max(np.abs(slope)) > 0.99 * r
    alpha = pv.fin_angles(off.t, sol, limits)
    assert np.max(np.abs(alpha)) <= a_max + 1e-9


def test_replay_through_the_plant_agrees_with_the_qp():
    """Realistic preset, 5 m, 90 deg, a 40 s record: the open-loop replay of the QP's fin
    sequence through the nonlinear plant is within 3 points of the QP (docs/explanation/bounds.md; the
    12 documented 200 s cases differ by at most 1.9 points)."""
    s = Scenario.from_mapping({'preset': 'realistic', 'depth_m': 5.0, 'encounter_deg': 90.0, 'seed': 1,
                               'duration_s': 40.0, 'transient_s': 10.0})
    r = pv.preview_bound(s)
    e = r.extra
    assert abs(e['model_check_roll'] - 1.0) < 0.02 and abs(e['model_check_pitch'] - 1.0) < 0.02
    assert e['status'] == 'solved'
    assert abs(e['replay_roll_eff_pct'] - r.roll_eff_pct) < 3.0
    assert abs(e['replay_pitch_eff_pct'] - r.pitch_eff_pct) < 3.0
    assert 50.0 < r.pitch_eff_pct <= 100.0  # the pitch bound is not trivially 0 or 100
    assert r.fin_angle.shape == (s.n_steps, 4)


def test_kalman_filter_predicted_covariance_matches_the_simulated_error():
    """The stationary filter of the roll axis' design model (realistic sensors; the sensor
    processes' correlation times shortened to 1 s and a well-damped resonator, so that
    150 000 steps (1500 s) hold about 1000 independent errors): the sample variance of the
    prediction and filtering errors of the angle, rate and fin-mode angle is within 15 % of
    P_pred, P_filt (the 2-sigma spread of such a sample variance is about 9 %)."""
    ap = cb.axis_plant(REALISTIC, 'roll')
    ap = dataclasses.replace(ap, bias_T=1.0, att_T=1.0)
    res = dd.Resonator(w0=1.3, zeta=0.5, s=200.0)
    d = cb.lqg_design(ap, res, DT, 1.0, 1.0)
    ep, ef = cb.simulate_kf(d, 150000, np.random.default_rng(7))
    ep, ef = ep[1000:], ef[1000:]
    for i in (0, 1, 2):
        assert np.var(ep[:, i]) == pytest.approx(d.P_pred[i, i], rel=0.15), i
        assert np.var(ef[:, i]) == pytest.approx(d.P_filt[i, i], rel=0.15), i
    # the filter is informative: its angle error is well below the attitude sensor's own
    assert d.P_filt[0, 0] < (ap.att_slow_std ** 2 + ap.att_white ** 2)


def test_resonator_fit_recovers_a_known_spectrum():
    """A band-pass resonator realisation is fitted back (w0 within 5 %, zeta within 25 %)."""
    res = dd.Resonator(w0=1.4, zeta=0.12, s=100.0)
    A, B = res.matrices()
    rng = np.random.default_rng(3)
    dt, n = 0.05, 40000
    from scipy import linalg
    E = linalg.expm(A * dt)
    q = linalg.solve_continuous_lyapunov(A, -B @ B.T)
    Q = q - E @ q @ E.T
    Lq = np.linalg.cholesky(Q)
    x, d = np.zeros(2), np.empty(n)
    for k in range(n):
        d[k] = x[1]
        x = E @ x + Lq @ rng.standard_normal(2)
    fit = dd.fit_resonator([d], dt)
    assert fit.w0 == pytest.approx(1.4, rel=0.05)
    assert fit.zeta == pytest.approx(0.12, rel=0.25)
    assert fit.variance == pytest.approx(np.var(d), rel=1e-9)


def test_errors_are_one_line():
    with pytest.raises(dd.BoundsError, match=r"model = 'x': allowed row, block"):
        dd.axis_model(VehicleParams(), 'roll', 'x')
    with pytest.raises(dd.BoundsError, match='qp_rate_hz'):
        pv.PreviewParams(qp_rate_hz=1000.0).validate()
