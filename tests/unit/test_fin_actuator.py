"""Realistic fin servo (auv_plant.fin_actuator): first-order lag with rate and angle limits,
command sanitising, encoder quantisation."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_plant.fin_actuator import (
    FinEncoder,
    FinEncoderParams,
    FinServo,
    FinServoParams,
    lag_step_response,
    servo_advance,
)
from auv_plant.errors import PlantInputError, PlantParamError

DEG = math.pi / 180.0
P = FinServoParams()
T, RMAX, AMAX = 0.1, 60.0 * DEG, 20.0 * DEG


def test_defaults_are_the_documented_values() -> None:
    assert (P.time_constant, P.rate_max, P.angle_max) == (T, RMAX, AMAX)


def test_small_step_is_the_analytic_first_order_lag() -> None:
    """A 2 deg step (inside the linear band T rate_max = 6 deg): alpha(t) = r(1 - e^{-t/T})
    at every 1 ms step for 1 s (abs 1e-13 rad), rate r/T e^{-t/T}."""
    servo = FinServo(P)
    r = 2.0 * DEG
    servo.command_angle([r, -r, 0.5 * r, 0.0])
    for i in range(1, 1001):
        alpha, omega = servo.advance(1e-3)
        t = i * 1e-3
        exp = np.array([r, -r, 0.5 * r, 0.0]) * (1.0 - math.exp(-t / T))
        np.testing.assert_allclose(alpha, exp, atol=1e-13, rtol=0)
        np.testing.assert_allclose(omega, (np.array([r, -r, 0.5 * r, 0.0]) - exp) / T,
                                   atol=1e-11, rtol=0)
    assert alpha[0] == pytest.approx(r * (1 - math.exp(-10.0)), abs=1e-13)


def test_large_step_slews_at_the_rate_limit_then_lags() -> None:
    """0 -> 20 deg: slew at 60 deg/s until 6 deg short (0.2333 s), then exponential. The
    1 ms stepping equals the analytic response (1e-12 rad) and the analytic response equals
    a 1 us Euler integration of alpha_dot = clip((r - alpha)/T, +-rate_max) (2e-6 rad)."""
    servo = FinServo(P)
    servo.command_angle([AMAX] * 4)
    t = np.arange(1, 1001) * 1e-3
    got = np.array([servo.advance(1e-3)[0][0] for _ in t])
    ref = lag_step_response(0.0, AMAX, t, T, RMAX)
    np.testing.assert_allclose(got, ref, atol=1e-12, rtol=0)
    ts = (AMAX - T * RMAX) / RMAX
    assert ts == pytest.approx(0.23333, abs=1e-5)
    assert ref[round(ts * 1000) - 1] == pytest.approx(AMAX - T * RMAX, abs=RMAX * 1e-3)
    a, h, out = 0.0, 1e-6, []
    for i in range(1, 1_000_001):
        a += h * max(-RMAX, min(RMAX, (AMAX - a) / T))
        if i % 1000 == 0:
            out.append(a)
    np.testing.assert_allclose(ref, out, atol=2e-6, rtol=0)
    # the step size does not matter: one 0.5 s advance = 500 x 1 ms
    alpha, _ = servo_advance(0.0, AMAX, 0.5, T, RMAX)
    assert alpha == pytest.approx(got[499], abs=1e-12)


@pytest.mark.parametrize('cmd', [math.nan, math.inf, -math.inf, 1e300, -1e300, 1e-300,
                                 5.0, -5.0, 0.3])
def test_limits_hold_for_any_angle_command(cmd: float) -> None:
    """|alpha| <= 20 deg and |alpha_dot| <= 60 deg/s at every step (1e-12) for any angle
    command; a non-finite one holds the previous reference, a huge finite one clips."""
    servo = FinServo(P)
    servo.command_angle([0.1, -0.1, 0.05, 0.0])
    for _ in range(50):
        servo.advance(1e-3)
    ref_before = list(servo.ref)
    servo.command_angle([cmd] * 4)
    if math.isfinite(cmd):
        assert servo.ref == [max(-AMAX, min(AMAX, cmd))] * 4
    else:
        assert servo.ref == ref_before
    prev = list(servo.alpha)
    for _ in range(1000):
        alpha, omega = servo.advance(1e-3)
        assert all(abs(a) <= AMAX for a in alpha)
        assert all(abs(w) <= RMAX * (1 + 1e-12) for w in omega)
        assert all(abs(a - b) <= RMAX * 1e-3 * (1 + 1e-9) for a, b in zip(alpha, prev))
        prev = alpha


def euler_reference(alpha0, ref_fn, t_end, h=1e-6, every=1000):
    """1 us Euler integration of alpha_dot = clip((ref(t) - alpha)/T, +-rate_max)."""
    a, out = alpha0, []
    for i in range(1, round(t_end / h) + 1):
        a += h * max(-RMAX, min(RMAX, (ref_fn((i - 1) * h) - a) / T))
        if i % every == 0:
            out.append(a)
    return np.array(out)


def test_rate_command_ramps_the_reference_analytically() -> None:
    """A rate command below the rate limit (v = 0.5 rad/s from rest, held by re-commanding
    every 10 ms): alpha(t) = v (t - T (1 - e^{-t/T})) (abs 1e-13 rad over 0.5 s, before the
    stop), alpha_dot = v (1 - e^{-t/T}): continuous, no jump at the command instants."""
    servo = FinServo(P)
    v = 0.5
    for j in range(50):
        servo.command_rate([v, -v, 0.0, 0.2], 0.01)
        for i in range(10):
            alpha, omega = servo.advance(1e-3)
            t = (10 * j + i + 1) * 1e-3
            exp = v * (t - T * (1 - math.exp(-t / T)))
            assert alpha[0] == pytest.approx(exp, abs=1e-13)
            assert alpha[1] == pytest.approx(-exp, abs=1e-13)
            assert omega[0] == pytest.approx(v * (1 - math.exp(-t / T)), abs=1e-12)
    np.testing.assert_allclose(servo.ref, [0.25, -0.25, 0.0, 0.1], atol=1e-12)


@pytest.mark.parametrize('v', [2.0, -50.0])
def test_fast_rate_command_slews_and_stops_at_the_limit(v: float) -> None:
    """A rate command above the rate limit, held for 1 s: the reference ramps into the stop,
    the fin enters the slew and ends on the stop; the exact piecewise solution equals a
    1 us Euler integration of the ODE with ref(t) = clip(v t) (2e-5 rad at every ms)."""
    servo = FinServo(P)
    got = []
    for _ in range(100):
        servo.command_rate([v] * 4, 0.01)
        for _ in range(10):
            got.append(servo.advance(1e-3)[0][0])
    ref = euler_reference(0.0, lambda t: max(-AMAX, min(AMAX, v * t)), 1.0)
    np.testing.assert_allclose(got, ref, atol=2e-5, rtol=0)
    assert AMAX - 1e-3 < abs(got[-1]) <= AMAX
    assert servo.ref == [math.copysign(AMAX, v)] * 4


def test_limits_hold_for_any_rate_command_sequence() -> None:
    """Rate commands (the bench's FinRateCommand) at Tc = 10 ms, 2000 periods drawn from
    finite values up to 1e300 in size, NaN and +-inf: the fins stay inside +-20 deg and slew
    at most 60 deg/s at every 1 ms step; a non-finite entry is a zero-rate command (that
    fin's reference holds)."""
    rng = np.random.default_rng(17)
    pool = np.array([math.nan, math.inf, -math.inf, 1e300, -1e300, 0.0, 1.0, -1.0, 50.0])
    servo = FinServo(P)
    prev = list(servo.alpha)
    for _ in range(2000):
        cmd = np.where(rng.random(4) < 0.5, rng.choice(pool, 4), rng.normal(0, 3, 4))
        ref0 = list(servo.ref)
        used = servo.command_rate(cmd, 0.01)
        for _ in range(10):
            alpha, omega = servo.advance(1e-3)
            assert max(abs(a) for a in alpha) <= AMAX
            assert max(abs(r) for r in servo.ref) <= AMAX
            assert max(abs(w) for w in omega) <= RMAX * (1 + 1e-12)
            assert max(abs(a - b) for a, b in zip(alpha, prev)) <= RMAX * 1e-3 * (1 + 1e-9)
            prev = alpha
        for i in range(4):
            if not math.isfinite(cmd[i]):
                assert used[i] == 0.0 and servo.ref[i] == ref0[i]
            elif abs(cmd[i]) >= 1e4:
                assert servo.ref[i] == math.copysign(AMAX, cmd[i])
            else:
                assert servo.ref[i] == pytest.approx(
                    max(-AMAX, min(AMAX, ref0[i] + cmd[i] * 0.01)), abs=1e-12)
    assert max(abs(a) for a in servo.alpha) > 0.9 * AMAX  # the stops were reached


def test_rate_commands_give_a_bounded_fin_acceleration() -> None:
    """Random rate commands within +-0.5 rad/s every 10 ms: the fin rate changes by at most
    (0.5 + rate_max)/T x 1 ms = 0.0155 rad/s per 1 ms step (continuous rate). An angle
    command of the same reference step would jump the rate by 0.05 rad/s."""
    rng = np.random.default_rng(5)
    servo = FinServo(P)
    w_prev = list(servo.omega)
    dmax = 0.0
    for _ in range(500):
        servo.command_rate(rng.uniform(-0.5, 0.5, 4), 0.01)
        for _ in range(10):
            _, w = servo.advance(1e-3)
            dmax = max(dmax, max(abs(a - b) for a, b in zip(w, w_prev)))
            w_prev = w
    assert dmax <= (0.5 + RMAX) / T * 1e-3
    jump = FinServo(P)
    jump.command_angle([0.5 * 0.01, 0, 0, 0])
    assert jump.advance(1e-6)[1][0] == pytest.approx(0.05, rel=1e-4)


def test_rate_command_reference_and_errors() -> None:
    """omega_cmd Tc moves the reference over the period, then it holds."""
    servo = FinServo(P)
    servo.command_rate([0.1, -0.1, 0.0, 0.2], 0.01)
    for _ in range(30):
        servo.advance(1e-3)
    np.testing.assert_allclose(servo.ref, [1e-3, -1e-3, 0.0, 2e-3], atol=1e-15)
    with pytest.raises(PlantInputError, match='Tc'):
        servo.command_rate([0, 0, 0, 0], math.nan)
    with pytest.raises(PlantInputError, match='shape'):
        servo.command_angle([0, 0, 0])
    with pytest.raises(PlantInputError, match='alpha0'):
        FinServo(P, alpha0=[0.5, 0, 0, 0])


def test_encoder_quantisation_is_within_half_an_lsb() -> None:
    """12 bit over a turn: lsb = 2 pi / 4096 = 0.0879 deg; |q - alpha| <= lsb/2 (+1e-15)
    over 1e5 random angles in +-20 deg, the error spans +-lsb/2 (max > 0.49 lsb), q is a
    whole number of counts; the rate is the backward difference over 10 ms."""
    enc = FinEncoder(FinEncoderParams())
    lsb = 2 * math.pi / 4096
    assert enc.params.lsb == pytest.approx(lsb, rel=1e-15)
    a = np.random.default_rng(3).uniform(-AMAX, AMAX, (25_000, 4))
    q = enc.quantise(a)
    err = np.abs(q - a)
    assert err.max() <= lsb / 2 + 1e-15 and err.max() > 0.49 * lsb
    np.testing.assert_allclose(q / lsb, np.round(q / lsb), atol=1e-9)
    q0, r0 = enc.report([0.0, 0.01, -0.01, 0.1])
    q1, r1 = enc.report([0.001, 0.01, -0.02, 0.1])
    np.testing.assert_array_equal(r0, 0.0)
    np.testing.assert_allclose(r1, (q1 - q0) / 0.01, rtol=1e-15)
    with pytest.raises(PlantInputError):
        enc.quantise([math.nan, 0, 0, 0])


@pytest.mark.parametrize(('cls', 'field', 'value', 'message'), [
    (FinServoParams, 'rate_max', -1.0,
     'FinServoParams.rate_max = -1: allowed 0 < FinServoParams.rate_max <= 100 (rad/s)'),
    (FinServoParams, 'time_constant', math.inf,
     'FinServoParams.time_constant = inf: allowed 0 < FinServoParams.time_constant <= 10 (s)'),
    (FinServoParams, 'angle_max', 2.0,
     'FinServoParams.angle_max = 2: allowed 0 < FinServoParams.angle_max <= 1.5708 (rad)'),
    (FinEncoderParams, 'bits', 12.5,
     'FinEncoderParams.bits = 12.5: allowed an integer 1 <= FinEncoderParams.bits <= 32 (bit)'),
    (FinEncoderParams, 'bits', 0,
     'FinEncoderParams.bits = 0: allowed an integer 1 <= FinEncoderParams.bits <= 32 (bit)'),
])
def test_bad_parameter_one_line(cls, field, value, message) -> None:
    with pytest.raises(PlantParamError) as err:
        dataclasses.replace(cls(), **{field: value}).validate()
    assert str(err.value) == message and '\n' not in str(err.value)
