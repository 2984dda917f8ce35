"""The wave-free law (auv_controller.observer_smc): the observer against analytic responses,
the law's invariants, and short closed-loop records on the realistic vehicle (issue 15)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_controller.observer_smc import EsoAxis, ObserverSmcController, ObserverSmcParams
from auv_controller.params import ControllerParams, ControlMode, ModelTerms
from auv_core.actuator import ActuatorParams
from auv_core.vehicle import VehicleParams
from auv_sil.sim import engine
from auv_sil.sim.scenario import Scenario

T = 0.01
VP = VehicleParams()
A, B = VP.lateral_matrices()
I_R = A[1][1]
DAMP = VP.U0 * B[1][1]
ZGW = VP.zG * VP.W


def _roll_plant(disturbance, w_o: float, duration: float, noise: float = 0.0, seed: int = 0):
    """A 1-DOF roll plant I p_dot = U0 b22 p - zG W sin(phi) + D(t), integrated with RK4 at
    1 ms, sampled by the ESO at T = 10 ms (optionally with white gyro noise)."""
    eso = EsoAxis(I_R, DAMP, w_o, T)
    rng = np.random.default_rng(seed)
    phi = p = 0.0
    h = 1e-3
    t_log, d_log, dhat_log = [], [], []

    def f(t, phi, p):
        return p, (DAMP * p - ZGW * math.sin(phi) + disturbance(t)) / I_R

    t = 0.0
    for _ in range(int(round(duration / T))):
        pm = p + noise * rng.standard_normal()
        dh = eso.update(pm, -ZGW * math.sin(phi), 0.0)
        t_log.append(t)
        d_log.append(disturbance(t))
        dhat_log.append(dh)
        for _ in range(10):
            k1 = f(t, phi, p)
            k2 = f(t + h / 2, phi + h / 2 * k1[0], p + h / 2 * k1[1])
            k3 = f(t + h / 2, phi + h / 2 * k2[0], p + h / 2 * k2[1])
            k4 = f(t + h, phi + h * k3[0], p + h * k3[1])
            phi += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            p += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            t += h
    return np.array(t_log), np.array(d_log), np.array(dhat_log)


def test_observer_converges_on_a_step_within_its_bandwidth() -> None:
    """A 20 N m step at t = 1 s: the error dynamics have a double pole at -w_o, so the
    estimate's error is e^{-x}(1 + x) of the step at x = w_o (t - 1) (0.7 % at x = 7) on a
    plant without damping; the plant's own damping and the 10 ms discretisation slow it a
    little: within 2 % after (1 + 7 / w_o) s, and it stays there; before the step it is zero."""
    w_o = 12.0
    t, d, dh = _roll_plant(lambda t: 20.0 if t >= 1.0 else 0.0, w_o, 4.0)
    assert np.max(np.abs(dh[t < 1.0])) < 1e-9
    settled = t >= 1.0 + 7.0 / w_o
    assert np.max(np.abs(dh[settled] - 20.0)) < 0.02 * 20.0
    assert np.max(dh) < 20.0 * 1.2, 'no large overshoot'


@pytest.mark.parametrize('w', [0.5, 1.0, 2.0])
def test_observer_follows_a_sinusoid_as_its_transfer_function(w: float) -> None:
    """D = 30 sin(w t): after the transient the estimate's amplitude and phase are those of
    w_o^2/(s + w_o)^2 at s = j w (the error dynamics e1' = e2 - l1 e1, e2' = D' - l2 e1 with
    l1 = 2 w_o, l2 = w_o^2), within 2 % and 1 deg (forward Euler at 10 ms)."""
    w_o = 12.0
    t, d, dh = _roll_plant(lambda t: 30.0 * math.sin(w * t), w_o, 20.0 + 4 * math.pi / w)
    keep = t >= 10.0
    s = 1j * w
    H = w_o ** 2 / (s + w_o) ** 2
    basis = np.column_stack([np.sin(w * t[keep]), np.cos(w * t[keep])])
    coef, *_ = np.linalg.lstsq(basis, dh[keep], rcond=None)
    amp = math.hypot(*coef) / 30.0
    phase = math.degrees(math.atan2(coef[1], coef[0]))
    assert amp == pytest.approx(abs(H), rel=0.02)
    assert phase == pytest.approx(math.degrees(np.angle(H)), abs=1.0)


def test_observer_stays_at_zero_within_the_noise() -> None:
    """No disturbance, gyro white noise at the realistic IMU's 0.1 deg/s per sample: the
    estimate's mean is zero (within 4 standard errors of its correlated samples) and its std
    is below the noise bound I_r sigma sqrt(w_o^3 T / 2) (the observer's noise bandwidth
    for white samples)."""
    w_o = 12.0
    sigma = math.radians(0.1)
    t, d, dh = _roll_plant(lambda t: 0.0, w_o, 120.0, noise=sigma, seed=3)
    x = dh[t >= 5.0]
    bound = I_R * sigma * math.sqrt(w_o ** 3 * T / 2.0)
    assert np.std(x) < bound
    n_eff = x.size * T * w_o / 2.0  # record length over the estimate's correlation time 2 / w_o
    assert abs(np.mean(x)) < 4.0 * np.std(x) / math.sqrt(n_eff)


def _law(mode=ControlMode.INTEGRATED, **kw) -> ObserverSmcController:
    return ObserverSmcController(ControllerParams(T=T, mode=mode, model_terms=ModelTerms.MEASURED), VP,
                                 ActuatorParams(), ObserverSmcParams(**kw))


def test_commands_keep_the_reference_within_the_stops_and_the_servo_band() -> None:
    """Whatever the inputs (large attitudes, rates), the reference the commands build stays
    within +-20 deg and within T_s rate_max of the measured fin angle, so the servo never
    slews; OFF commands the fins to zero; ROLL_ONLY allocates no pitch moment."""
    law = _law()
    ap = ActuatorParams()
    band = ap.time_constant * ap.rate_max
    rng = np.random.default_rng(5)
    alpha = np.zeros(4)
    ref = np.zeros(4)
    for k in range(500):
        phi, theta = rng.normal(0, 0.3, 2)
        p, q, r = rng.normal(0, 0.5, 3)
        out = law.step(k * T, phi, theta, p, q, r, alpha.tolist(), [0.0] * 4)
        ref = ref + np.array(out.omega_cmd) * T
        assert np.all(np.abs(ref) <= ap.angle_max + 1e-12)
        assert np.all(np.abs(ref - alpha) <= band + 1e-12)
        alpha = alpha + 0.5 * (ref - alpha)  # a fin that follows half-way each period
    off = _law(ControlMode.OFF)
    out = off.step(0.0, 0.1, 0.1, 0.1, 0.1, 0.0, [0.05, -0.05, 0.0, 0.0], [0.0] * 4)
    assert out.M_roll_des == 0.0 and out.M_pitch_des == 0.0
    roll_only = _law(ControlMode.ROLL_ONLY)
    for k in range(50):
        out = roll_only.step(k * T, 0.05, 0.05, 0.1, 0.1, 0.0, [0.0] * 4, [0.0] * 4)
        assert out.M_pitch_des == 0.0


def test_non_finite_input_is_refused_with_one_line() -> None:
    from auv_controller.params import ControllerInputError

    with pytest.raises(ControllerInputError) as err:
        _law().step(0.0, math.nan, 0.0, 0.0, 0.0, 0.0, [0.0] * 4, [0.0] * 4)
    assert '\n' not in str(err.value)


# ------------------------------------------------------------------ closed loop (short records)
def _closed_loop(encounter: float, mode: str, **extra):
    s = Scenario.from_mapping({'preset': 'realistic', 'law': 'observer_smc', 'duration_s': 40.0,
                               'transient_s': 10.0, 'encounter_deg': encounter, 'mode': mode, **extra})
    return engine.run(s, record=True)


@pytest.fixture(scope='module')
def closed_loop_runs():
    return {(g, m): _closed_loop(g, m) for g in (45.0, 90.0, 135.0) for m in ('off', 'integrated', 'roll_only')}


@pytest.mark.parametrize('encounter', [45.0, 90.0, 135.0])
def test_integrated_mode_beats_off_in_roll_and_pitch(closed_loop_runs, encounter) -> None:
    off = closed_loop_runs[(encounter, 'off')].stats
    on = closed_loop_runs[(encounter, 'integrated')].stats
    assert on.roll_var_deg2 < off.roll_var_deg2
    assert on.pitch_var_deg2 < off.pitch_var_deg2


@pytest.mark.parametrize('encounter', [45.0, 90.0, 135.0])
def test_roll_only_leaves_the_pitch_within_ten_percent(closed_loop_runs, encounter) -> None:
    off = closed_loop_runs[(encounter, 'off')].stats
    on = closed_loop_runs[(encounter, 'roll_only')].stats
    assert on.roll_var_deg2 < off.roll_var_deg2
    assert on.pitch_var_deg2 == pytest.approx(off.pitch_var_deg2, rel=0.10)


def test_fins_stay_inside_their_limits(closed_loop_runs) -> None:
    ap = ActuatorParams()
    for run in closed_loop_runs.values():
        rec = run.record
        assert np.max(np.abs(rec.fin_angle)) <= ap.angle_max
        assert np.max(np.abs(rec.fin_rate)) <= ap.rate_max * (1.0 + 1e-12)


# ------------------------------------------------------------------ linearised analysis
def test_linear_model_reproduces_the_closed_loop_and_has_margins() -> None:
    """The linear model the margins are computed on (auv_controller.linear_analysis) against
    the real closed loop: a 2 deg roll release in a calm sea (H13 = 1 mm), realistic fins
    and lift, noise-free sensors: the two roll histories agree to 0.01 deg over 10 s (0.5 %
    of the release). The loop has margins at U0 (gain >= 20 dB, phase >= 60 deg, delay >=
    0.5 s) and both axes are stable at U0 and at 0.5 m/s."""
    from auv_controller.linear_analysis import analyse, axis_model, simulate

    s = Scenario.from_mapping({'preset': 'realistic', 'law': 'observer_smc', 'sensors': 'ideal', 'H13': 0.001,
                               'T1': 3.86, 'initial_roll_deg': 2.0, 'duration_s': 10.0, 'transient_s': 0.0})
    rec = engine.run(s, record=True).record
    lin = simulate(axis_model('roll'), math.radians(2.0), s.n_steps)
    assert np.max(np.abs(rec.phi - lin)) < math.radians(0.01)
    assert rec.phi[-1] < math.radians(1.0), 'the release must actually decay'
    for axis in ('roll', 'pitch'):
        a = analyse(axis_model(axis))
        assert a.stable and a.open_loop_stable
        assert a.gain_margin_db >= 20.0 and a.phase_margin_deg >= 60.0 and a.delay_margin_s >= 0.5, a
        assert analyse(axis_model(axis, speed=0.5)).stable
    # the unscheduled law without the demand low-pass is unstable at 0.5 m/s (the flapping reaction
    # dwarfs the lift there; the pole is at the Nyquist frequency, which the low-pass of issue 25
    # removes: with it the unscheduled loop is stable, gain margin 24.6 dB)
    unscheduled = ObserverSmcParams(design_speed=0.5, demand_lowpass=0.0)
    assert not analyse(axis_model('roll', speed=0.5, law=unscheduled)).stable or \
        analyse(axis_model('roll', speed=0.5, law=unscheduled)).gain_margin_db < 6.0
