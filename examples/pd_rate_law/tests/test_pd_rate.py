"""The example law's own tests: what its author would ship with it. They need only the bench's
law interface (auv_controller, auv_core), not the simulator."""
from __future__ import annotations

import math

import pytest
from pd_rate_law import PdRateLaw, PdRateParams

from auv_controller import registry
from auv_controller.law import LawContext, LawParamError, Sample, make_params
from auv_controller.params import ControlMode


def _law(mode=ControlMode.INTEGRATED, **params):
    ctx = LawContext(T=0.01, mode=mode)
    return PdRateLaw(make_params(PdRateLaw, params), ctx), ctx


def _sample(p=0.0, q=0.0, phi=0.0, theta=0.0, alpha=(0.0,) * 4, mode=ControlMode.INTEGRATED):
    return Sample(0.0, phi, theta, p, q, 0.0, tuple(alpha), (0.0,) * 4, mode)


def test_it_is_registered_by_its_entry_point():
    assert registry.get('pd_rate') is PdRateLaw
    assert PdRateLaw.inputs == frozenset()  # the IMU and the fin state only


def test_no_motion_no_command():
    law, _ = _law()
    assert law.step(_sample()).omega_cmd == (0.0, 0.0, 0.0, 0.0)


def test_the_roll_moment_opposes_the_roll_rate_and_roll_only_leaves_pitch_alone():
    law, ctx = _law(ControlMode.ROLL_ONLY)
    c, d = ctx.lift.moment_rows(ctx.vehicle.U0)
    out = law.step(_sample(p=0.01, q=0.05, mode=ControlMode.ROLL_ONLY)).omega_cmd
    roll = sum(ci * wi for ci, wi in zip(c, out))
    pitch = sum(di * wi for di, wi in zip(d, out))
    assert roll < 0.0 and pitch == pytest.approx(0.0, abs=1e-12)
    law, _ = _law(ControlMode.INTEGRATED)
    out = law.step(_sample(q=0.05)).omega_cmd
    assert sum(di * wi for di, wi in zip(d, out)) < 0.0


def test_the_command_stays_within_the_servo_rate_and_aims_within_the_stops():
    law, ctx = _law(k_rate_roll=1000.0)
    wmax, amax = ctx.actuator.rate_max, ctx.actuator.angle_max
    out = law.step(_sample(p=10.0)).omega_cmd
    assert max(abs(w) for w in out) == pytest.approx(wmax)
    # at the stop already: no command further out
    out = law.step(_sample(p=10.0, alpha=(-amax, -amax, amax, amax))).omega_cmd
    assert all(math.isfinite(w) for w in out)
    assert all(abs(w) <= wmax for w in out)


def test_bad_gains_are_one_line():
    with pytest.raises(LawParamError, match=r'^slew_s = 0: allowed 0 < slew_s <= 10 \(s\)'):
        make_params(PdRateLaw, {'slew_s': 0.0})
    assert PdRateParams().k_rate_roll == 4.0
