"""Fin force model [14]-[26] (auv_core.fins) and the fin actuator (auv_core.actuator)."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_core.actuator import (
    ActuatorMode,
    ActuatorParams,
    ideal_acceleration,
    limited_substep,
    sanitize_rate_command,
)
from auv_core.fins import FinParams, fin_force, fin_wrench
from auv_plant.model import Plant, PlantParams
from auv_core.errors import CoreInputError, CoreParamError

FINS = FinParams()


# ----------------------------------------------------------------------------- fin model
def test_a1_a2_from_flat_plate_theory() -> None:
    """[15], [16] with the documented flat-plate values (rel. tol 1e-12)."""
    a, c, e, rho = 0.25, 0.125, 0.25, 1025.0
    k = 0.757 * e / (2 * a)  # Blevins / DNV C_A = 0.757 on the strip reference
    assert FINS.k_added == pytest.approx(k, rel=1e-12)
    assert FINS.a1 == pytest.approx(e * rho / 3 * (1.18 + 3 * k) * (3 * a**2 * c + c**3),
                                    rel=1e-12)
    j = k * rho * math.pi * e * (a**2 * c**2 + a**4 / 8)
    assert FINS.J == pytest.approx(j, rel=1e-12)
    assert FINS.d == pytest.approx(c + a**2 / (8 * c), rel=1e-12)
    assert FINS.a2 == pytest.approx(k * rho * math.pi * a**2 * e * c, rel=1e-12)
    # magnitudes reported in docs/explanation/model.md section 5
    assert FINS.a1 == pytest.approx(5.022, abs=1e-3)
    assert FINS.a2 == pytest.approx(2.3805, abs=1e-4)


def test_fin_force_keeps_the_sign_of_the_rate() -> None:
    """F = a1 w|w| + a2 wdot [14]/[17]; odd in (w, wdot)."""
    w = np.array([1.5, -1.5, 0.0, 0.7])
    wd = np.array([0.0, 0.0, 2.0, -3.0])
    force = fin_force(w, wd, FINS)
    np.testing.assert_allclose(force, FINS.a1 * w * np.abs(w) + FINS.a2 * wd, rtol=1e-14)
    assert force[0] > 0 > force[1] and force[0] == -force[1]
    np.testing.assert_allclose(fin_force(-w, -wd, FINS), -force, rtol=1e-14)


@pytest.mark.parametrize(('fin', 'down'), [(0, True), (1, True), (2, False), (3, False)])
def test_each_fin_force_direction(fin: int, down: bool) -> None:
    """Positive rate on fin 1 or 2 pushes down (+z FRD), on fin 3 or 4 up; the moments are
    K = y Fz, M = -x Fz at the fin's position (conventions.md)."""
    w = np.zeros(4)
    w[fin] = 1.0
    wr = fin_wrench(np.zeros(4), w, np.zeros(4), FINS)
    fz = FINS.a1
    assert wr[2] == pytest.approx(fz if down else -fz, rel=1e-14)
    x, y = FINS.positions[fin]
    assert wr[3] == pytest.approx(y * wr[2], rel=1e-14)
    assert wr[4] == pytest.approx(-x * wr[2], rel=1e-14)
    assert wr[0] == wr[1] == wr[5] == 0.0
    # fin 1 (stern starboard) pushed down: starboard down = positive roll, stern down =
    # nose up = positive pitch
    if fin == 0:
        assert wr[3] > 0 and wr[4] > 0


@pytest.mark.parametrize('seed', range(5))
def test_paired_fins_give_seed_moments(seed: int) -> None:
    """Pairs {1,3}, {2,4} driven alike: Z = 0, K = 2 l_f (F1c1 + F2c2) [25],
    M = 2 L_f (F1c1 - F2c2) [26] (rel. 1e-12)."""
    rng = np.random.default_rng(seed)
    w1, w2, wd1, wd2 = rng.normal(size=4) * 2.0
    a1_, a2_ = rng.uniform(-0.3, 0.3, size=2)
    alpha = np.array([a1_, a2_, a1_, a2_])
    wr = fin_wrench(alpha, [w1, w2, w1, w2], [wd1, wd2, wd1, wd2], FINS)
    f1 = (FINS.a1 * w1 * abs(w1) + FINS.a2 * wd1) * math.cos(a1_)
    f2 = (FINS.a1 * w2 * abs(w2) + FINS.a2 * wd2) * math.cos(a2_)
    assert abs(wr[2]) < 1e-12 * (abs(f1) + abs(f2))
    assert wr[3] == pytest.approx(2 * FINS.l_f * (f1 + f2), rel=1e-12)
    assert wr[4] == pytest.approx(2 * FINS.L_f * (f1 - f2), rel=1e-12)


def test_roll_only_mode_has_no_pitch_moment() -> None:
    wr = fin_wrench(np.full(4, 0.1), np.full(4, 0.8), np.full(4, -0.4), FINS)
    assert abs(wr[4]) < 1e-12 and abs(wr[2]) < 1e-12 and wr[3] != 0.0


def test_steady_lift_option() -> None:
    """Reading 14: s_i (rho/2) U^2 S C_La sin(a) cos(a) per fin, off by default."""
    lift = dataclasses.replace(FINS, steady_lift=True)
    alpha = np.array([0.1, 0.0, 0.0, 0.0])
    assert fin_wrench(alpha, np.zeros(4), np.zeros(4), FINS, u=1.832)[2] == 0.0
    wr = fin_wrench(alpha, np.zeros(4), np.zeros(4), lift, u=1.832)
    ar = 0.25**2 / (0.5 * 0.25)
    cla = 1.8 * math.pi * ar / (1.8 + math.sqrt(ar**2 + 4))
    expected = 0.5 * 1025 * 1.832**2 * 0.125 * cla * math.sin(0.1) * math.cos(0.1)
    assert wr[2] == pytest.approx(expected, rel=1e-12)


def test_fin_params_validate_one_line() -> None:
    with pytest.raises(CoreParamError) as err:
        dataclasses.replace(FINS, span=-1.0).validate()
    msg = str(err.value)
    assert 'FinParams.span' in msg and '-1' in msg and 'allowed' in msg and '\n' not in msg
    with pytest.raises(CoreParamError, match='shaft_offset'):
        dataclasses.replace(FINS, shaft_offset=0.3).validate()  # beyond half-chord
    FINS.validate()


# ----------------------------------------------------------------------------- actuator
def _plant(mode: ActuatorMode, **kw: float) -> Plant:
    return Plant(PlantParams(actuator=ActuatorParams(mode=mode, **kw)))


def test_ideal_actuator_reaches_the_command() -> None:
    """omega(t_k + Tc) = omega_cmd and alpha gains (omega + omega_cmd) Tc / 2 (1e-12)."""
    plant = _plant(ActuatorMode.IDEAL)
    rng = np.random.default_rng(3)
    for tc in (1e-3, 5e-3, 0.02):
        for _ in range(20):
            w0, a0 = plant.omega, plant.alpha
            cmd = rng.normal(size=4) * 3.0
            plant.step(cmd, np.zeros(6), tc)
            np.testing.assert_allclose(plant.omega, cmd, rtol=0, atol=1e-12)
            np.testing.assert_allclose(plant.alpha - a0, 0.5 * (w0 + cmd) * tc, rtol=0,
                                       atol=1e-12)


def test_command_helpers() -> None:
    cmd = sanitize_rate_command(np.array([1.0, math.nan, math.inf, -math.inf]))
    assert cmd == [1.0, 0.0, 0.0, 0.0] and all(type(c) is float for c in cmd)
    assert ideal_acceleration([0.0, 1.0, 2.0, 3.0], [1.0, 1.0, 0.0, 3.0], 0.01) == \
        pytest.approx([100.0, 0.0, -200.0, 0.0], rel=1e-12)


def test_ideal_actuator_treats_non_finite_as_zero() -> None:
    plant = _plant(ActuatorMode.IDEAL)
    plant.step([1.0, 1.0, 1.0, 1.0], np.zeros(6))
    plant.step([math.nan, math.inf, -math.inf, 2.0], np.zeros(6))
    np.testing.assert_array_equal(plant.omega[:3], [0.0, 0.0, 0.0])
    assert plant.omega[3] == pytest.approx(2.0, abs=1e-12)
    assert np.all(np.isfinite(plant.state))


BAD_COMMANDS = [1e6, -1e6, 1e300, -1e300, math.nan, math.inf, -math.inf, 0.0, 3.0, -3.0]


@pytest.mark.parametrize('tc', [1e-3, 0.01])
def test_limited_actuator_holds_limits_whatever_the_command(tc: float) -> None:
    """|alpha| <= angle_max (never past, exact), |omega| <= rate_max, |omegadot| <=
    accel_max between sub-steps, no NaN, for huge, NaN and inf commands."""
    ap = ActuatorParams()
    plant = _plant(ActuatorMode.LIMITED)
    rng = np.random.default_rng(11)
    eps = 1e-9
    n_sub = round(tc / plant.params.h)
    for _ in range(2500 // n_sub):
        cmd = rng.choice(BAD_COMMANDS, size=4)
        w_before = plant.omega
        plant.step(cmd, rng.normal(size=6) * 100.0, tc)
        al, om = plant.alpha, plant.omega
        assert np.all(np.isfinite(plant.state))
        assert np.all(np.abs(al) <= ap.angle_max)
        assert np.all(np.abs(om) <= ap.rate_max + eps)
        assert np.all(np.abs(om - w_before) <= ap.accel_max * tc * (1 + 1e-9) + eps)
        # on a stop the fin never moves outwards
        assert np.all(om[al >= ap.angle_max] <= 0.0)
        assert np.all(om[al <= -ap.angle_max] >= 0.0)


def test_limited_actuator_stops_at_the_stop() -> None:
    """A huge positive command drives each fin to +angle_max at rest, never beyond; then a
    huge negative one takes it to the other stop."""
    ap = ActuatorParams()
    plant = _plant(ActuatorMode.LIMITED)
    peak = 0.0
    for _ in range(2000):  # 2 s, enough for 0.35 rad at 1.05 rad/s
        plant.step(np.full(4, 1e9), np.zeros(6))
        peak = max(peak, float(np.max(plant.alpha)))
        assert peak <= ap.angle_max
    np.testing.assert_array_equal(plant.alpha, np.full(4, ap.angle_max))
    np.testing.assert_array_equal(plant.omega, np.zeros(4))
    for _ in range(2000):
        plant.step(np.full(4, -1e9), np.zeros(6))
        assert np.min(plant.alpha) >= -ap.angle_max
    np.testing.assert_array_equal(plant.alpha, np.full(4, -ap.angle_max))
    np.testing.assert_array_equal(plant.omega, np.zeros(4))


def test_limited_substep_braking_profile() -> None:
    """Near the stop the planned profile ends at the stop at zero rate, and never needs
    more than accel_max when the braking invariant holds."""
    amax, acc, h = 0.35, 10.0, 1e-3
    # rate 4 mrad/s, 1.5 urad from the stop (braking distance 0.8 urad): the stop comes
    # inside this sub-step
    a0, w0 = amax - 1.5e-6, 4e-3
    u, tau = limited_substep(a0, w0, 1.0, h, h, amax, acc)
    assert tau < h
    assert a0 + w0 * tau + 0.5 * u * tau**2 == pytest.approx(amax, abs=1e-15)
    assert w0 + u * tau == pytest.approx(0.0, abs=1e-15)
    assert abs(u) <= acc
    # on the braking curve at speed towards the stop (alpha + w^2/(2A) = angle_max): the
    # command asks to speed up, the profile brakes at accel_max and stays on the curve
    a0, w0 = amax - 1.0 / (2 * acc), 1.0
    u, tau = limited_substep(a0, w0, 1.04, h, h, amax, acc)
    w_end = w0 + u * h
    a_end = a0 + 0.5 * (w0 + w_end) * h
    assert tau == h
    assert u == pytest.approx(-acc, rel=1e-9)
    assert a_end + w_end**2 / (2 * acc) == pytest.approx(amax, abs=1e-12)
    # far from the stop: plain acceleration limit
    u, tau = limited_substep(0.0, 0.0, 1.0, 1e-3, h, amax, acc)
    assert (u, tau) == (acc, h)


def test_actuator_params_validate_one_line() -> None:
    with pytest.raises(CoreParamError) as err:
        ActuatorParams(rate_max=-1.0).validate()
    msg = str(err.value)
    assert msg.startswith('rate_max = -1: allowed') and '-1' in msg and '\n' not in msg
    with pytest.raises(CoreParamError, match='angle_max'):
        ActuatorParams(angle_max=math.nan).validate()
    with pytest.raises(CoreParamError, match='mode'):
        ActuatorParams(mode='ideal').validate()  # type: ignore[arg-type]
    ActuatorParams().validate()


def test_control_period_must_be_a_whole_multiple_of_h() -> None:
    plant = _plant(ActuatorMode.LIMITED)
    with pytest.raises(CoreInputError, match='whole multiple'):
        plant.step(np.zeros(4), np.zeros(6), 1.5e-3)
    with pytest.raises(CoreInputError):
        plant.step(np.zeros(4), np.zeros(6), 0.0)
    with pytest.raises(CoreInputError, match='tau_wave'):
        plant.step(np.zeros(4), [0, math.nan, 0, 0, 0, 0])
