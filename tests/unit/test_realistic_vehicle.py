"""The realistic vehicle's cores as the plant and the engine use them (issue 14).

- the plant's ``servo`` actuator mode against ``FinServo`` alone (a second implementation)
  and against the analytic first-order lag; its limits for any command;
- ``Sensing``: the true state in ``ideal`` mode; the DVL over ground against an analytic
  orbital velocity; the same seed gives the same samples; the timing checks;
- the ``realistic`` preset and the Scenario fields that map onto the cores.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_core.actuator import ActuatorMode, ActuatorParams
from auv_plant.fin_actuator import FinServo, FinServoParams
from auv_plant.model import Plant, PlantParams
from auv_plant.errors import PlantParamError
from auv_plant.sensing import Sensing, SensingParams, SensorMode
from auv_plant.sensors import DvlParams, ImuParams
from auv_sil.sim.scenario import Scenario, ScenarioError, core_params
from auv_waves.sea import regular_sea

TC = 0.01  # the realistic preset's control period (100 Hz)
DEG = math.pi / 180.0


def _servo_plant(**actuator) -> Plant:
    return Plant(PlantParams(actuator=ActuatorParams(mode=ActuatorMode.SERVO, **actuator)),
                 eta0=[0.0, 0.0, 5.0, 0.0, 0.0, 0.0])


# ----------------------------------------------------------------------------- actuator
def test_servo_plant_fins_move_exactly_as_finservo_alone_and_within_limits() -> None:
    """Any command (random, NaN, +-inf, 1e300): the plant's fin state is FinServo's bit for
    bit, and never leaves +-angle_max, +-rate_max."""
    plant = _servo_plant()
    ap = plant.params.actuator
    servo = FinServo(FinServoParams.of(ap))
    rng = np.random.default_rng(3)
    specials = [math.nan, math.inf, -math.inf, 1e300, -1e300]
    reached = 0.0
    for k in range(400):
        cmd = list(rng.normal((3.0, -3.0, 0.0, 0.0)[k // 100], 3.0, 4))  # to both stops, then about
        if k % 7 == 0:
            cmd[k % 4] = specials[k % len(specials)]
        plant.step(cmd, [0.0] * 6, TC)
        servo.command_rate([c if math.isfinite(c) else 0.0 for c in cmd], TC)
        for _ in range(10):
            a, w = servo.advance(plant.params.h)
        assert plant.alpha.tolist() == a
        assert plant.omega.tolist() == w
        assert np.all(np.abs(plant.alpha) <= ap.angle_max)
        assert np.all(np.abs(plant.omega) <= ap.rate_max * (1 + 1e-12))
        reached = max(reached, float(np.max(np.abs(plant.alpha))))
    assert reached > 0.99 * ap.angle_max, 'the commands must drive the fins onto their stops'


def test_servo_step_response_is_the_first_order_lag() -> None:
    """A reference ramped by Delta over one period, then held (inside the linear band, no rate
    limit): e = vT (1 - e^{-t/T}) during the ramp, then e(Tc) e^{-(t - Tc)/T}; 1e-12 rad."""
    T = 0.1
    plant = _servo_plant(rate_max=100.0, time_constant=T)
    delta = 2.0 * DEG
    v = delta / TC
    plant.step([v] * 4, [0.0] * 6, TC)
    e_tc = v * T * (1.0 - math.exp(-TC / T))
    assert plant.alpha[0] == pytest.approx(delta - e_tc, abs=1e-12)
    for k in range(1, 60):
        t = (k + 1) * TC
        plant.step([0.0] * 4, [0.0] * 6, TC)
        expected = delta - e_tc * math.exp(-(t - TC) / T)
        assert plant.alpha[0] == pytest.approx(expected, abs=1e-12), t
        assert plant.omega[0] == pytest.approx((delta - expected) / T, abs=1e-10)


def test_servo_slews_at_the_rate_limit_then_lags() -> None:
    """A 15 deg reference: the fin slews at exactly rate_max (60 deg/s) until the error is
    T rate_max, then follows the lag; it settles on the reference."""
    plant = _servo_plant()
    ap = plant.params.actuator
    plant.step([15.0 * DEG / TC] * 4, [0.0] * 6, TC)
    a1 = plant.alpha[0]
    plant.step([0.0] * 4, [0.0] * 6, TC)
    assert plant.alpha[0] - a1 == pytest.approx(ap.rate_max * TC, rel=1e-12)
    assert plant.omega[0] == ap.rate_max
    for _ in range(300):
        plant.step([0.0] * 4, [0.0] * 6, TC)
    assert plant.alpha[0] == pytest.approx(15.0 * DEG, abs=1e-9)


def test_servo_plant_refuses_a_moving_start() -> None:
    with pytest.raises(Exception, match='omega0'):
        Plant(PlantParams(actuator=ActuatorParams(mode=ActuatorMode.SERVO)), omega0=[0.1, 0, 0, 0])


# ----------------------------------------------------------------------------- sensing
def _state(eta, nu, alpha=(0.0,) * 4, omega=(0.0,) * 4) -> list[float]:
    return [*eta, *nu, *alpha, *omega]


def test_ideal_sensing_is_the_true_state() -> None:
    s = Sensing(SensingParams(), tick=TC, seed=1)
    x = _state([1, 2, 5, 0.1, -0.2, 0.3], [1.8, 0.1, -0.1, 0.01, 0.02, 0.03], (0.1, 0.2, 0.3, 0.4),
               (1, 2, 3, 4))
    out = s.sense(5, x)
    assert out.stamp_ns == 5 * 10_000_000
    assert out.euler == (0.1, -0.2, 0.3) and out.rates == (0.01, 0.02, 0.03)
    assert out.fin_angle == [0.1, 0.2, 0.3, 0.4] and out.fin_rate == [1, 2, 3, 4]
    assert out.dvl == [] and out.depth == []


def test_dvl_reads_over_ground_the_water_relative_velocity_plus_the_orbital_velocity() -> None:
    """A regular sea (a = 0.5 m, w = 1.2 rad/s, beta = 40 deg): with the noise off, the DVL's
    reading minus (v_r + omega x r) is R^T v_w, v_w = a w e^{-k d} (cos th cos b,
    cos th sin b, sin th) at the DVL point, th = w t - k (x cos b + y sin b) + eps (Airy),
    to 1e-12 m/s."""
    a, w, eps, beta = 0.5, 1.2, 0.3, math.radians(40.0)
    sea = regular_sea(a, w, eps, beta)
    k_wave = w * w / sea.g
    params = SensingParams(mode=SensorMode.REALISTIC,
                           dvl=DvlParams(noise_floor=0.0, noise_fraction=0.0, rate_hz=50.0, latency=0.0))
    sensing = Sensing(params, tick=TC, seed=4, sea=sea)
    lever = np.array([0.0, 0.0, 0.5])
    rng = np.random.default_rng(0)
    checked = 0
    for k in range(50):
        eta = [1.832 * k * TC, 0.3, 6.0, *rng.normal(0.0, 0.1, 3)]
        nu = [1.832, *rng.normal(0.0, 0.2, 5)]
        out = sensing.sense(k, _state(eta, nu))
        if k % 2:  # 50 Hz pings at a 100 Hz tick
            assert out.dvl == []
            continue
        (ping,) = out.dvl
        phi, theta, psi = eta[3:6]
        cph, sph, cth, sth, cps, sps = (math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta),
                                        math.cos(psi), math.sin(psi))
        rot = np.array([[cps * cth, -sps * cph + cps * sth * sph, sps * sph + cps * cph * sth],
                        [sps * cth, cps * cph + sph * sth * sps, -cps * sph + sth * sps * cph],
                        [-sth, cth * sph, cth * cph]])
        point = np.array(eta[:3]) + rot @ lever
        th = w * k * TC - k_wave * (point[0] * math.cos(beta) + point[1] * math.sin(beta)) + eps
        amp = a * w * math.exp(-k_wave * point[2])
        v_w = amp * np.array([math.cos(th) * math.cos(beta), math.cos(th) * math.sin(beta), math.sin(th)])
        v_rel = np.array(nu[:3]) + np.cross(nu[3:6], lever)
        assert ping.valid
        np.testing.assert_allclose(np.array(ping.velocity) - v_rel, rot.T @ v_w, rtol=0, atol=1e-12)
        assert np.linalg.norm(rot.T @ v_w) > 0.01 or checked > 0
        checked += 1
    assert checked == 25


def test_same_seed_same_samples_other_seed_other_samples() -> None:
    params = SensingParams(mode=SensorMode.REALISTIC)

    def record(seed: int) -> list[tuple]:
        s = Sensing(params, tick=TC, seed=seed, sea=regular_sea(0.3, 1.0))
        out = []
        for k in range(100):
            x = _state([0.0, 0.0, 5.0, 0.05 * math.sin(k / 10), 0.0, 0.0], [1.832, 0, 0, 0, 0, 0],
                       (0.01 * k, 0, 0, 0))
            sn = s.sense(k, x)
            out.append((sn.euler, sn.rates, tuple(sn.fin_angle), tuple(sn.fin_rate),
                        tuple(p.velocity for p in sn.dvl), tuple(d.depth for d in sn.depth)))
        return out

    assert record(5) == record(5)
    assert record(5) != record(6)
    # the DVL's 4 ms latency is one tick: the ping of t_k is released at tick k + 1
    s = Sensing(params, tick=TC, seed=1)
    released = {k: [p.stamp_ns for p in s.sense(k, _state([0, 0, 5, 0, 0, 0], [1.832, 0, 0, 0, 0, 0])).dvl]
                for k in range(45)}
    assert {k: v for k, v in released.items() if v} == {1: [0], 21: [200_000_000], 41: [400_000_000]}
    counts = record(5)
    assert sum(len(r[4]) for r in counts) == 5  # 5 Hz DVL over 1 s (100 ticks)
    assert sum(len(r[5]) for r in counts) == 10  # 10 Hz depth


def test_encoder_quantises_the_published_fin_angle() -> None:
    s = Sensing(SensingParams(mode=SensorMode.REALISTIC), tick=TC, seed=1)
    lsb = 2.0 * math.pi / 4096
    out = s.sense(0, _state([0, 0, 5, 0, 0, 0], [1.832, 0, 0, 0, 0, 0], (0.1, -0.2, 0.05, 0.0)))
    for q, true in zip(out.fin_angle, (0.1, -0.2, 0.05, 0.0)):
        assert abs(q - true) <= lsb / 2 and abs(q / lsb - round(q / lsb)) < 1e-9


@pytest.mark.parametrize('changes, message', [
    ({'dvl': DvlParams(rate_hz=7.0)}, 'DvlParams.rate_hz = 7: allowed rates with 1/(rate h) a whole number'),
    ({'imu': ImuParams(latency=0.002)}, 'ImuParams.latency = 0.002: allowed 0'),
    ({'imu': ImuParams(rate_hz=200.0)}, 'ImuParams.rate_hz = 200: allowed the control rate 100'),
])
def test_sensing_timing_errors_are_one_line(changes, message) -> None:
    with pytest.raises(PlantParamError) as err:
        SensingParams(mode=SensorMode.REALISTIC, **changes).validate(TC)
    assert str(err.value).startswith(message) and '\n' not in str(err.value)


# ----------------------------------------------------------------------------- preset
def test_realistic_preset_maps_onto_the_cores() -> None:
    s = Scenario.from_mapping({'preset': 'realistic'})
    p = core_params(s)
    assert p.sensing.mode is SensorMode.REALISTIC
    assert p.plant.actuator.mode is ActuatorMode.SERVO and p.plant.fins.steady_lift
    assert p.plant.actuator.time_constant == 0.1 and p.plant.actuator.angle_max == pytest.approx(20 * DEG)
    assert p.sensing.imu.rate_hz == s.control_rate_hz == 100.0
    assert p.controller.T == pytest.approx(0.01)
    assert s.label.endswith('_realistic')
    # the numbers are the cores' defaults (one place): the preset only switches elements on
    assert p.sensing.imu == ImuParams() and p.sensing.dvl == DvlParams()
    # a field on top of the preset
    s2 = Scenario.from_mapping({'preset': 'realistic', 'fin_rate_max': 2.0})
    assert core_params(s2).plant.actuator.rate_max == 2.0


@pytest.mark.parametrize('fields, message', [
    ({'preset': 'realistic', 'dvl_rate_hz': 500}, 'dvl_rate_hz = 500: allowed 0.1 <= dvl_rate_hz <= 50 (Hz)'),
    ({'preset': 'realistic', 'dvl_rate_hz': 3}, 'DvlParams.rate_hz = 3: allowed rates'),
    ({'preset': 'nosuch'}, "preset = 'nosuch': allowed"),
])
def test_realistic_scenario_errors_are_one_line(fields, message) -> None:
    with pytest.raises(Exception) as err:
        Scenario.from_mapping(fields)
    assert str(err.value).startswith(message), str(err.value)
    assert '\n' not in str(err.value)
    assert isinstance(err.value, (ScenarioError, Exception))


def test_a_stuck_fin_ignores_its_commands_in_every_mode() -> None:
    """actuator.stuck_fin = 3: fin 3 holds its angle whatever it is commanded; the others move."""
    for mode in (ActuatorMode.SERVO, ActuatorMode.LIMITED, ActuatorMode.IDEAL):
        for compiled in (True, False):
            plant = Plant(PlantParams(actuator=ActuatorParams(mode=mode, stuck_fin=3)), compiled=compiled)
            for _ in range(20):
                plant.step([0.5, -0.5, 0.5, -0.5], [0.0] * 6, TC)
            assert plant.alpha[2] == 0.0 and plant.omega[2] == 0.0, (mode, compiled)
            assert abs(plant.alpha[0]) > 0.01
