"""The reference laws lqg and mpc (issue 25, item 2): limits for any input, the Kalman
filter's covariance, and the closed loop against OFF on short records."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_controller.law import LawContext, LawInputError, Sample, make_params
from auv_controller.lqg import LqgLaw, LqgParams
from auv_controller.mpc import MpcLaw, timing_summary
from auv_controller.params import ControlMode
from auv_core.actuator import ActuatorParams


def _context(mode=ControlMode.INTEGRATED) -> LawContext:
    return LawContext(T=0.01, mode=mode, actuator=ActuatorParams())


def _sample(t, phi=0.0, theta=0.0, p=0.0, q=0.0, alpha=(0.0, 0.0, 0.0, 0.0), mode=ControlMode.INTEGRATED):
    return Sample(t, phi, theta, p, q, 0.0, tuple(alpha), (0.0,) * 4, mode)


@pytest.mark.parametrize('cls', [MpcLaw, LqgLaw])
def test_limits_hold_for_any_input_and_bad_samples_give_the_safe_state(cls):
    """Random and extreme finite inputs: every fin's reference within the stops and within the
    servo's linear band of its measured angle (so the fin rate within the limit); NaN, +-inf and
    stale samples raise LawInputError (the node's safe state), and the law recovers after."""
    law = cls(make_params(cls, {'horizon': 5} if cls is MpcLaw else {}), _context())
    act = ActuatorParams()
    band = act.time_constant * act.rate_max
    rng = np.random.default_rng(3)
    alpha = np.zeros(4)
    t = 0.0
    for k in range(400):
        t += 0.01
        scale = [1e-3, 0.1, 1.0, 1e6, 1e300][k % 5]
        phi, theta, p, q = (scale * rng.standard_normal(4)).tolist()
        try:
            out = law.step(_sample(t, phi, theta, p, q, alpha))
        except LawInputError:  # an absurd finite sample: the safe state (the filters re-start)
            assert scale >= 1e6
            continue
        cmd = np.asarray(out.omega_cmd)
        assert np.all(np.isfinite(cmd))
        ref = law.core.ref
        assert np.all(np.abs(ref) <= act.angle_max + 1e-12)
        assert np.all(np.abs(ref - alpha) <= band + 1e-12)
        alpha = np.clip(alpha + rng.uniform(-1, 1, 4) * act.rate_max * 0.01, -act.angle_max, act.angle_max)
    for bad in (math.nan, math.inf, -math.inf):
        with pytest.raises(LawInputError):
            law.step(_sample(t + 0.01, phi=bad, alpha=alpha))
        t += 0.01
        with pytest.raises(LawInputError):
            law.step(_sample(t + 0.01, alpha=(0.0, bad, 0.0, 0.0)))
        t += 0.01
    law.step(_sample(t + 0.01, alpha=alpha))  # a good sample re-starts the filters
    t += 0.01
    with pytest.raises(LawInputError, match='stale'):
        law.step(_sample(t, alpha=alpha))  # not after the previous sample
    law.step(_sample(t + 0.01, alpha=alpha))
    with pytest.raises(LawInputError, match='stale'):
        law.step(_sample(t + 10.0, alpha=alpha))  # a gap of 10 s > stale_after


def test_roll_only_commands_no_pitch():
    law = LqgLaw(LqgParams(), _context(ControlMode.ROLL_ONLY))
    t = 0.0
    for _ in range(200):
        t += 0.01
        out = law.step(_sample(t, 0.01 * math.sin(t), 0.02 * math.sin(1.3 * t), 0.01, 0.02,
                               mode=ControlMode.ROLL_ONLY))
        assert out.M_pitch_des == 0.0
    r = law.core.ref
    assert abs(float(law.core.sd @ np.sin(r) * 1.0)) < 1e-12  # the references have no pitch pattern


def test_kalman_prediction_covariance_matches_the_simulated_error():
    """The design model simulated open loop with its own noise, the stationary filter run on it:
    the sample variances of the prediction and filtering errors of the angle, the rate and the
    disturbance agree with P_pred and P_filt within 15 % (100000 steps, 1000 s: the angle error is slow, of the AHRS error's 10 s)."""
    core = LqgLaw(LqgParams(adapt=False), _context()).core
    for d in (core.roll, core.pitch):
        nf = d.Phi.shape[0]
        rng = np.random.default_rng(7)
        lam, V = np.linalg.eigh(0.5 * (d.Qd + d.Qd.T))
        L = V * np.sqrt(np.clip(lam, 0.0, None))
        Rs = np.sqrt(np.diag(d.R))
        # start from the stationary state distribution (the slow states need no burn-in)
        Sig = np.eye(nf) * 0.0
        for _ in range(3000):
            Sig = d.Phi @ Sig @ d.Phi.T + d.Qd
        lam0, V0 = np.linalg.eigh(0.5 * (Sig + Sig.T))
        x = (V0 * np.sqrt(np.clip(lam0, 0, None))) @ rng.standard_normal(nf)
        z = x + (np.linalg.cholesky(d.P_pred + 1e-30 * np.eye(nf)) @ rng.standard_normal(nf))
        n = 100000
        ep, ef = np.empty((n, nf)), np.empty((n, nf))
        for k in range(n):
            y = d.H @ x + Rs * rng.standard_normal(3)
            xf = z + d.M @ (y - d.H @ z)
            ep[k], ef[k] = x - z, x - xf
            x = d.Phi @ x + L @ rng.standard_normal(nf)
            z = d.Phi @ xf
        for i in (0, 1, 4):  # angle, rate, disturbance
            assert np.var(ep[:, i]) == pytest.approx(d.P_pred[i, i], rel=0.15)
            assert np.var(ef[:, i]) == pytest.approx(d.P_filt[i, i], rel=0.15)


def test_timing_summary():
    s = timing_summary([0.001, 0.002, 0.003])
    assert s['n'] == 3 and s['median_ms'] == pytest.approx(2.0) and s['max_ms'] == pytest.approx(3.0)
    assert math.isnan(timing_summary([])['median_ms'])


@pytest.mark.parametrize('law', ['lqg', 'mpc'])
def test_each_reference_law_beats_off_at_45_90_and_135_deg(law):
    """Closed loop on short records (realistic preset, 5 m, seed 1, 60 s with the statistics from
    30 s: after the sea-adaptive models' 20 s warm-up; on 30 s from 10 s, with the warm-up's fixed
    model, lqg's pitch at 135 deg was 17 % worse than OFF)."""
    from auv_sil.sim.engine import run
    from auv_sil.sim.scenario import Scenario

    for gam in (45.0, 90.0, 135.0):
        base = {'preset': 'realistic', 'depth_m': 5.0, 'encounter_deg': gam, 'duration_s': 60.0,
                'transient_s': 30.0, 'seed': 1}
        off = run(Scenario.from_mapping({**base, 'mode': 'off'})).stats
        on = run(Scenario.from_mapping({**base, 'mode': 'integrated', 'law': law})).stats
        assert on.roll_var_deg2 < off.roll_var_deg2, (law, gam)
        assert on.pitch_var_deg2 < off.pitch_var_deg2, (law, gam)
