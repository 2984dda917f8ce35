"""The wave-free law's compiled step (``auv_controller.observer_jit``) against its
plain-float reference (``ObserverSmcController(compiled=False)``): bit for bit.

Claims checked here:

- on random inputs (attitudes and rates over several scales, fin angles up to and past the
  stops, the fin rates), every control mode, both observer orders, both lift laws, with and
  without the high-passes and the servo lead, and with the controller's model scaled: every
  field of every ``ControllerOutput`` is the same float;
- a non-finite phi, theta, p, q or fin angle raises ``ControllerInputError`` in both, and
  leaves both states so that the next steps still agree; a NaN yaw rate r (not checked by
  the reference) propagates the same way in both;
- ``reset`` returns the compiled state to the state before the first step;
- on the realistic preset, the closed loop of the per-step engine with the compiled law
  equals the one with the reference law (roll, pitch and fin records).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_controller.observer_smc import ObserverSmcController, ObserverSmcParams
from auv_controller.params import ControllerInputError, ControllerParams, ControlMode, ModelTerms
from auv_core.actuator import ActuatorParams
from auv_core.fin_lift import FinLiftParams
from auv_core.vehicle import VehicleParams
from auv_sil.sim import engine
from auv_sil.sim.scenario import Scenario

SEED = 20261222
VP = VehicleParams()


def _pair(mode=ControlMode.INTEGRATED, T=0.01, lift='sincos', **law):
    params = ControllerParams(T=T, mode=mode, model_terms=ModelTerms.MEASURED)
    kw = dict(lift=FinLiftParams.seed_fins(lift))
    lw = ObserverSmcParams(**law)
    c = ObserverSmcController(params, VP, ActuatorParams(), lw, compiled=True, **kw)
    r = ObserverSmcController(params, VP, ActuatorParams(), lw, compiled=False, **kw)
    assert c.compiled and not r.compiled
    return c, r


CASES = [
    dict(),
    dict(mode=ControlMode.OFF),
    dict(mode=ControlMode.ROLL_ONLY),
    dict(observer_order=1, observer_bandwidth=12.0),
    dict(lift='linear'),
    dict(attitude_highpass=0.0, disturbance_highpass=0.0),
    dict(servo_lead=0.7, pitch_share=0.3),
    dict(model_inertia_scale=1.7, model_restoring_scale=0.4, model_damping_scale=2.5, T=0.001),
    dict(design_speed=5.0, eta_roll=3.0, boundary=0.5),
]


@pytest.mark.parametrize('case', CASES, ids=[str(i) for i in range(len(CASES))])
def test_compiled_step_is_bit_identical_to_the_reference(case):
    case = dict(case)
    mode = case.pop('mode', ControlMode.INTEGRATED)
    T = case.pop('T', 0.01)
    lift = case.pop('lift', 'sincos')
    c, r = _pair(mode, T, lift, **case)
    rng = np.random.default_rng(SEED)
    amax = ActuatorParams().angle_max
    alpha = np.zeros(4)
    saturated = 0
    for k in range(3000):
        scale = (0.01, 0.3, 3.0)[(k // 400) % 3]
        phi, theta = rng.normal(0.0, scale, 2).tolist()
        p, q, rr = rng.normal(0.0, scale, 3).tolist()
        # fin angles: follow the commands (the servo's band), sometimes jump (a fault), or
        # sit past the stops
        if k % 211 == 0:
            alpha = rng.uniform(-1.5 * amax, 1.5 * amax, 4)
        omega = rng.normal(0.0, 0.5, 4)
        out_c = c.step(k * T, phi, theta, p, q, rr, alpha.tolist(), omega.tolist())
        out_r = r.step(k * T, phi, theta, p, q, rr, alpha.tolist(), omega.tolist())
        assert tuple(out_c) == tuple(out_r), k
        saturated += out_r.saturated
        alpha = np.clip(alpha + 0.9 * np.array(out_r.omega_cmd) * T, -amax, amax)
    if mode is not ControlMode.OFF:
        assert saturated > 50  # the clipped allocation branches ran


def test_non_finite_inputs_raise_in_both_and_leave_them_equal():
    c, r = _pair()
    rng = np.random.default_rng(SEED + 1)
    for k in range(400):
        x = rng.normal(0.0, 0.1, 9).tolist()
        if k % 37 == 5:
            x[k % 4 if k % 2 else 5 + k % 4] = (math.nan, math.inf, -math.inf)[k % 3]
            for law in (c, r):
                with pytest.raises(ControllerInputError, match='non-finite'):
                    law.step(k * 0.01, x[0], x[1], x[2], x[3], x[4], x[5:9], None)
            continue
        if k % 50 == 7:
            x[4] = math.nan  # r: not checked by the law, propagates
        out_c = c.step(k * 0.01, x[0], x[1], x[2], x[3], x[4], x[5:9], None)
        out_r = r.step(k * 0.01, x[0], x[1], x[2], x[3], x[4], x[5:9], None)
        assert repr(tuple(out_c)) == repr(tuple(out_r)), k  # repr: NaN == NaN


def test_reset_returns_the_compiled_state_to_the_start():
    c, r = _pair()
    inputs = [(0.01 * k, 0.1, -0.05, 0.2, 0.1, 0.0, [0.01, -0.02, 0.03, 0.0], None) for k in range(50)]
    first = [tuple(c.step(*a)) for a in inputs]
    c.reset()
    assert not c.kernel_args[0].any()
    again = [tuple(c.step(*a)) for a in inputs]
    assert again == first == [tuple(r.step(*a)) for a in inputs]


def test_realistic_closed_loop_with_the_compiled_law_equals_the_reference_law(monkeypatch):
    """The per-step engine (the classes, as the nodes run them) on the realistic preset with
    observer_smc: only the law's implementation differs between the two runs."""
    s = Scenario.from_mapping({'preset': 'realistic', 'law': 'observer_smc', 'duration_s': 3.0,
                               'transient_s': 0.0, 'encounter_deg': 90.0})
    recs = []
    real = engine.build_law
    for compiled in (True, False):
        def build(s, compiled=None, _c=compiled):  # the law alone compiled or not
            return real(s, compiled=_c)
        monkeypatch.setattr(engine, 'build_law', build)
        res = engine.run(s, record=True, fused=False)
        recs.append(res.record)
    a, b = recs
    for f in dataclasses.fields(a):
        assert np.array_equal(getattr(a, f.name), getattr(b, f.name)), f.name
    assert np.max(np.abs(a.rate_cmd)) > 0.0
