"""Tests of the integrated roll/pitch sliding-mode controller core (auv_controller).

Run (from the repository root):
    PYTHONPATH=auv_waves:auv_plant:auv_controller:auv_sil \
        python3 -m pytest -q tests/unit/test_controller.py

The closed-loop tests use the seed's 1-DOF roll and pitch equations [34], [41] (without the
unmeasured v, w terms the controller drops) with the four fins driven by an ideal actuator
(constant fin acceleration over each control period, conventions.md), integrated by RK4.
On that model the inversion [40], [47] is exact, so the sliding surfaces must follow the
reaching law [37], [44] up to the fin discretisation and the cos(alpha) floor.
"""
from __future__ import annotations

import dataclasses
import math
import random

import numpy as np
import pytest

from auv_controller import (
    ControllerInputError,
    ControllerOutput,
    ControllerParamError,
    ControllerParams,
    ControlMode,
    Disturbance,
    IntegratedController,
    safe_command,
)
from auv_controller.allocation import euler_step, pair_forces, pair_rate_derivative
from auv_controller.neuron import AdaptiveNeuron
from auv_controller.smc import (
    desired_acceleration,
    pitch_righting_moment,
    reaching_law,
    roll_righting_moment,
    signed_power,
    sliding_surface,
)
from auv_core.actuator import ActuatorMode, ActuatorParams
from auv_core.fins import FinParams, fin_force, fin_wrench
from auv_plant.model import Plant, PlantParams
from auv_core.vehicle import VehicleParams
from support.core_defaults import measured_controller_params

T = 1e-3  # control period (s)
VEHICLE = VehicleParams()
FINS = FinParams()


# --------------------------------------------------------------------------- 1-DOF model
class RollPitchModel:
    """Seed's [34] and [41] with v = w = r = 0, fins with an ideal actuator, RK4.

    I_roll p_dot  = (rho/2) L^4 K'p U0 p - zG W sin(phi)   + K_wave + K_fin
    I_pitch q_dot = (rho/2) L^4 M'q U0 q - zG W sin(theta) + M_wave + M_fin
    phi_dot = p, theta_dot = q. Over a period the fin acceleration is
    (omega_cmd - omega_k) / Tc, so omega and alpha are exact ramps/parabolas in time and
    the fin moment (conventions.md, K = y Fz, M = -x Fz) is evaluated at each RK4 stage.
    Pure Python floats, so that tens of thousands of steps stay fast.
    """

    X = (-1.0, 1.0, 1.0, -1.0)  # fin x / L_f
    Y = (1.0, 1.0, -1.0, -1.0)  # fin y / l_f
    S = (1.0, 1.0, -1.0, -1.0)  # mounting signs

    def __init__(self, phi: float = 0.0, theta: float = 0.0) -> None:
        v = VEHICLE
        h = 0.5 * v.rho * v.L**4 * v.U0
        self.kp = h * v.Kp
        self.mq = h * v.Mq
        self.zgw = v.zG * v.W
        self.ir = v.roll_inertia
        self.ip = v.pitch_inertia
        self.x = [phi, theta, 0.0, 0.0]
        self.alpha = [0.0] * 4
        self.omega = [0.0] * 4

    def fin_moments(self, tau: float, wd: list[float]) -> tuple[float, float]:
        a1, a2, lf, big = FINS.a1, FINS.a2, FINS.l_f, FINS.L_f
        k = m = 0.0
        for i in range(4):
            w = self.omega[i] + wd[i] * tau
            al = self.alpha[i] + self.omega[i] * tau + 0.5 * wd[i] * tau * tau
            fz = self.S[i] * (a1 * w * abs(w) + a2 * wd[i]) * math.cos(al)
            k += self.Y[i] * lf * fz
            m -= self.X[i] * big * fz
        return k, m

    def deriv(
        self, x: list[float], tau: float, wd: list[float], kw: float, mw: float
    ) -> list[float]:
        kf, mf = self.fin_moments(tau, wd)
        phi, th, p, q = x
        return [
            p,
            q,
            (self.kp * p - self.zgw * math.sin(phi) + kw + kf) / self.ir,
            (self.mq * q - self.zgw * math.sin(th) + mw + mf) / self.ip,
        ]

    def step(self, omega_cmd: tuple[float, ...], kw: float, mw: float, h: float) -> None:
        wd = [(omega_cmd[i] - self.omega[i]) / h for i in range(4)]
        x = self.x
        k1 = self.deriv(x, 0.0, wd, kw, mw)
        k2 = self.deriv([x[i] + 0.5 * h * k1[i] for i in range(4)], 0.5 * h, wd, kw, mw)
        k3 = self.deriv([x[i] + 0.5 * h * k2[i] for i in range(4)], 0.5 * h, wd, kw, mw)
        k4 = self.deriv([x[i] + h * k3[i] for i in range(4)], h, wd, kw, mw)
        self.x = [x[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(4)]
        self.alpha = [self.alpha[i] + self.omega[i] * h + 0.5 * wd[i] * h * h for i in range(4)]
        self.omega = [float(c) for c in omega_cmd]


def run_closed_loop(
    params: ControllerParams,
    n: int,
    phi0: float = 0.0,
    theta0: float = 0.0,
    wave: object = None,
) -> tuple[np.ndarray, RollPitchModel, list[ControllerOutput]]:
    """Closed loop, conventions.md step order: the controller sees W_{k-1}. Returns the
    record [t, phi, theta, s1, s2, eps1, eps2] per step, the model and the outputs."""
    model = RollPitchModel(phi0, theta0)
    ctl = IntegratedController(params, VEHICLE, FINS)
    rec = np.empty((n, 7))
    outs: list[ControllerOutput] = []
    prev = (0.0,) * 6
    for k in range(n):
        t = k * T
        phi, th, p, q = model.x
        out = ctl.step(t, phi, th, p, q, 0.0, model.alpha, model.omega, prev)
        kw, mw = wave(t) if wave is not None else (0.0, 0.0)  # type: ignore[operator]
        model.step(out.omega_cmd, kw, mw, T)
        prev = (0.0, 0.0, 0.0, kw, mw, 0.0)
        rec[k] = (t, phi, th, out.s1, out.s2, out.eps1, out.eps2)
        outs.append(out)
    return rec, model, outs


def test_model_fin_moments_match_auv_plant_fin_wrench() -> None:
    """The test model's fin moments are auv_core.fins.fin_wrench's (second implementation)."""
    model = RollPitchModel()
    model.alpha = [0.3, -0.2, 0.3, -0.2]
    model.omega = [1.5, -0.7, 1.5, -0.7]
    wd = [3.0, 2.0, 3.0, 2.0]
    k, m = model.fin_moments(0.0, wd)
    ref = fin_wrench(model.alpha, model.omega, wd, FINS)
    assert k == pytest.approx(ref[3], rel=1e-13)
    assert m == pytest.approx(ref[4], rel=1e-13)


# --------------------------------------------------------------------------- parameters
def test_table_one_defaults() -> None:
    p = ControllerParams()
    assert (p.eps1, p.alpha1, p.beta1, p.k1) == (0.04, 0.1, 2.0, 0.6)
    assert (p.eps2, p.alpha2, p.beta2, p.k2) == (0.01, 0.1, 2.0, 0.8)
    assert (p.C_roll, p.C_pitch, p.k_prime, p.eta, p.T) == (0.3, 0.3, 0.5, 2.0, 0.001)
    assert p.mode is ControlMode.INTEGRATED and p.disturbance is Disturbance.FEEDFORWARD
    assert p.validate() is p


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("eps1", 0.0),
        ("eps1", 1.0),  # above eps1_max
        ("k1", -0.6),
        ("beta2", 0.0),
        ("C_pitch", math.nan),
        ("T", 0.0),
        ("cos_floor", 1.5),
        ("eps2_min", -1.0),
        ("eta", math.inf),
        ("neuron_w0", (0.0, 0.0, 0.0)),
        ("mode", "integrated"),
    ],
)
def test_validate_one_line_message(field: str, value: object) -> None:
    bad = dataclasses.replace(measured_controller_params(), **{field: value})
    with pytest.raises(ControllerParamError) as err:
        bad.validate()
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(field)
    assert "allowed" in msg
    with pytest.raises(ValueError):  # ControllerParamError is a ValueError
        IntegratedController(bad, VEHICLE, FINS)


def test_from_mapping_parses_modes_and_rejects_unknown_keys() -> None:
    p = ControllerParams.from_mapping({"mode": "roll_only", "disturbance": "none", "k1": 1})
    assert p.mode is ControlMode.ROLL_ONLY and p.disturbance is Disturbance.NONE and p.k1 == 1.0
    with pytest.raises(ControllerParamError, match="^gain_x is not a controller parameter"):
        ControllerParams.from_mapping({"gain_x": 1.0})
    with pytest.raises(ControllerParamError, match="^mode = 'sideways'"):
        ControllerParams.from_mapping({"mode": "sideways"})
    assert ControlMode.parse(2) is ControlMode.INTEGRATED


# --------------------------------------------------------------------------- reaching law
@pytest.mark.parametrize("s", [-2.0, -0.3, -1e-6, 1e-6, 0.3, 2.0])
def test_reaching_law_keeps_sign_of_s(s: float) -> None:
    """|s|^beta sgn(s) (reading 7) keeps the sign of s for beta = 2; s_dot opposes s."""
    sp = signed_power(s, 2.0)
    assert math.copysign(1.0, sp) == math.copysign(1.0, s)
    assert sp == pytest.approx(s * abs(s), rel=1e-15)
    sd = reaching_law(s, 0.0, 0.04, 0.1, 2.0, 0.6)
    assert sd == pytest.approx(-0.04 * s * abs(s) - 0.6 * s, rel=1e-15)
    assert sd * s < 0.0
    assert signed_power(0.0, 2.0) == 0.0


def test_fading_factor() -> None:
    """[29]: the eps term fades as e^{-alpha t}."""
    s, eps, alpha = 0.5, 0.04, 0.1
    d0 = reaching_law(s, 0.0, eps, alpha, 2.0, 0.0)
    d10 = reaching_law(s, 10.0, eps, alpha, 2.0, 0.0)
    assert d10 / d0 == pytest.approx(math.exp(-1.0), rel=1e-14)


def test_desired_acceleration_gives_reaching_law() -> None:
    """[38] with [39]: s_dot = -phi_dd - C phi_dot equals the reaching law [37]."""
    phi, p, t = 0.1, -0.05, 3.0
    c = 0.3
    s = sliding_surface(phi, p, c)
    assert s == pytest.approx(-p - c * phi, rel=1e-15)
    phidd = desired_acceleration(s, p, t, 0.04, 0.1, 2.0, 0.6, c)
    assert -phidd - c * p == pytest.approx(reaching_law(s, t, 0.04, 0.1, 2.0, 0.6), rel=1e-14)


def test_step_matches_reference_functions() -> None:
    """The inlined hot path equals smc.py's [36]-[47] and allocation.py's [48]-[49]."""
    ctl = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    alpha = [0.2, -0.1, 0.2, -0.1]
    omega = [0.8, -1.2, 0.8, -1.2]
    ww = [10.0, 20.0, 30.0, 400.0, -900.0, 5.0]
    t, phi, th, p, q, r = 2.5, 0.08, -0.04, 0.03, 0.02, 0.01
    out = ctl.step(t, phi, th, p, q, r, alpha, omega, ww)
    pr = ctl.params
    s1 = sliding_surface(phi, p, pr.C_roll)
    s2 = sliding_surface(th, q, pr.C_pitch)
    assert (out.s1, out.s2) == (s1, s2)
    phidd = desired_acceleration(s1, p, t, out.eps1, pr.alpha1, pr.beta1, pr.k1, pr.C_roll)
    thdd = desired_acceleration(s2, q, t, out.eps2, pr.alpha2, pr.beta2, pr.k2, pr.C_pitch)
    m_r = roll_righting_moment(phidd, phi, p, r, VEHICLE, ww[3])
    m_p = pitch_righting_moment(thdd, th, q, VEHICLE, ww[4])
    assert out.M_roll_des == pytest.approx(m_r, rel=1e-13)
    assert out.M_pitch_des == pytest.approx(m_p, rel=1e-13)
    f1, f2 = pair_forces(m_r, m_p, FINS.l_f, FINS.L_f)
    wd1, _ = pair_rate_derivative(f1, alpha[0], omega[0], FINS.a1, FINS.a2, pr.cos_floor)
    wd2, _ = pair_rate_derivative(f2, alpha[1], omega[1], FINS.a1, FINS.a2, pr.cos_floor)
    w1, _ = euler_step(omega[0], alpha[0], wd1, T)
    w2, _ = euler_step(omega[1], alpha[1], wd2, T)
    assert out.omega_cmd == pytest.approx((w1, w2, w1, w2), rel=1e-12)
    # Disturbance.NONE ignores the wave wrench
    ctl0 = IntegratedController(measured_controller_params(disturbance=Disturbance.NONE), VEHICLE, FINS)
    out0 = ctl0.step(t, phi, th, p, q, r, alpha, omega, ww)
    assert out0.M_roll_des == pytest.approx(m_r + ww[3], rel=1e-13)
    assert out0.M_pitch_des == pytest.approx(m_p + ww[4], rel=1e-13)


# --------------------------------------------------------------------------- allocation
@pytest.mark.parametrize(
    ("alpha", "omega", "wave"),
    [
        ((0.0, 0.0), (0.0, 0.0), (300.0, -800.0)),
        ((0.4, -0.7), (2.0, -1.5), (-500.0, 1200.0)),
        ((2.5, 1.2), (-3.0, 4.0), (150.0, 2000.0)),  # cos(alpha) < 0 on pair 1
    ],
)
def test_unsaturated_allocation_reproduces_moments(
    alpha: tuple[float, float], omega: tuple[float, float], wave: tuple[float, float]
) -> None:
    """[48] inverts [25-26]: fin_wrench of the commanded accelerations gives the moments."""
    ctl = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    a4 = np.array([alpha[0], alpha[1], alpha[0], alpha[1]])
    w4 = np.array([omega[0], omega[1], omega[0], omega[1]])
    ww = np.array([0.0, 0.0, 0.0, wave[0], wave[1], 0.0])
    out = ctl.step(1.0, 0.05, -0.03, 0.02, 0.01, 0.0, a4, w4, ww)
    assert not out.cos_floored and not out.saturated
    wrench = fin_wrench(a4, w4, np.array(out.omegadot), FINS)
    assert wrench[3] == pytest.approx(out.M_roll_des, rel=1e-12)
    assert wrench[4] == pytest.approx(out.M_pitch_des, rel=1e-12)
    assert wrench[2] == 0.0  # pairs push equal and opposite: no heave force
    # pair forces through fin_force: F_i cos(alpha_i) equals [48]'s F1, F2
    f = fin_force(w4, np.array(out.omegadot), FINS) * np.cos(a4)
    f1, f2 = pair_forces(out.M_roll_des, out.M_pitch_des, FINS.l_f, FINS.L_f)
    np.testing.assert_allclose(f[:2], [f1, f2], rtol=1e-12)
    # the ideal actuator's acceleration (omega_cmd - omega)/T gives the same moments
    wd_act = (np.array(out.omega_cmd) - w4) / T
    wrench2 = fin_wrench(a4, w4, wd_act, FINS)
    scale = abs(out.M_roll_des) + abs(out.M_pitch_des)
    assert abs(wrench2[3] - out.M_roll_des) <= 1e-9 * scale
    assert abs(wrench2[4] - out.M_pitch_des) <= 1e-9 * scale


def test_roll_only_gives_exactly_zero_pitch_moment() -> None:
    """ROLL_ONLY: one rate for all fins, M_pitch_des == 0 and the fins' pitch moment == 0."""
    params = measured_controller_params(mode=ControlMode.ROLL_ONLY)
    ctl = IntegratedController(params, VEHICLE, FINS)
    out = ctl.step(0.5, 0.1, 0.2, -0.05, 0.3, 0.0, [0.3] * 4, [1.1] * 4, [0, 0, 0, 500.0, 3e3, 0])
    assert out.M_pitch_des == 0.0
    assert out.omega_cmd[0] == out.omega_cmd[1] == out.omega_cmd[2] == out.omega_cmd[3]
    assert fin_wrench([0.3] * 4, [1.1] * 4, np.array(out.omegadot), FINS)[4] == 0.0
    # closed loop with a pitch disturbance: every step, fins equal, pitch moment exactly 0
    def wave(t: float) -> tuple[float, float]:
        return 300.0 * math.sin(1.3 * t), 2000.0 * math.sin(0.9 * t)

    _, model, outs = run_closed_loop(params, 3000, 0.1, 0.05, wave)
    assert all(o.M_pitch_des == 0.0 for o in outs)
    assert all(o.omega_cmd[0] == o.omega_cmd[1] for o in outs)
    assert model.alpha[0] == model.alpha[1] and model.omega[0] == model.omega[1]
    wd = [1.0] * 4
    assert model.fin_moments(0.0, wd)[1] == 0.0
    assert fin_wrench(model.alpha, model.omega, wd, FINS)[4] == 0.0


def test_off_mode_commands_zero_and_no_force_from_rest() -> None:
    ctl = IntegratedController(measured_controller_params(mode=ControlMode.OFF), VEHICLE, FINS)
    out = ctl.step(0.0, 0.2, 0.1, 0.1, 0.1, 0.0, [0.0] * 4, [0.0] * 4, [0, 0, 0, 1e3, 1e3, 0])
    assert out.omega_cmd == (0.0, 0.0, 0.0, 0.0)
    assert out.M_roll_des == 0.0 and out.M_pitch_des == 0.0
    assert np.all(fin_wrench([0.0] * 4, [0.0] * 4, np.array(out.omegadot), FINS) == 0.0)
    rec, model, _ = run_closed_loop(measured_controller_params(mode=ControlMode.OFF), 200, 0.1, 0.05)
    assert model.alpha == [0.0] * 4 and model.omega == [0.0] * 4


def test_cos_floor_flags_saturation_and_stays_finite() -> None:
    ctl = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    a = [math.pi / 2] * 4
    out = ctl.step(0.0, 0.1, 0.1, 0.0, 0.0, 0.0, a, [0.0] * 4, None)
    assert out.cos_floored and out.saturated
    assert all(math.isfinite(w) for w in out.omega_cmd)
    # with the floor, the flapping force is F / cos_floor (sign of cos kept: + at 0)
    f1, _ = pair_forces(out.M_roll_des, out.M_pitch_des, FINS.l_f, FINS.L_f)
    flap = FINS.a2 * out.omegadot[0]
    assert flap == pytest.approx(f1 / ctl.params.cos_floor, rel=1e-12)


def test_internal_fin_model_is_eq_49() -> None:
    """Without measured fin state the controller integrates its commands by [49]; fed the
    same [49] states as 'measurements' it gives bit-identical commands."""
    a = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    b = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    alpha = [0.0] * 4
    omega = [0.0] * 4
    for k in range(500):
        t = k * T
        phi, th = 0.1 * math.cos(t), 0.05 * math.sin(t)
        p, q = -0.1 * math.sin(t), 0.05 * math.cos(t)
        oa = a.step(t, phi, th, p, q, 0.0)
        ob = b.step(t, phi, th, p, q, 0.0, alpha, omega)
        assert oa == ob
        alpha = [alpha[i] + omega[i] * T for i in range(4)]  # alpha_{k+1} = alpha_k + w_k T
        omega = list(ob.omega_cmd)  # w_{k+1} = w_k + w_dot_k T


# --------------------------------------------------------------------------- closed loop
def test_closed_loop_reaches_and_stays_on_sliding_surface() -> None:
    """From phi0 = 0.1 rad, theta0 = 0.05 rad, no disturbance, on [34]/[41]:
    s follows the reaching law (|s| <= 3e-3 rad/s after 5 s, <= 1e-3 after 10 s and
    staying there), and phi, theta decay below 2 % of their initial values in 25 s."""
    phi0, th0 = 0.1, 0.05
    n = 25000
    rec, _, outs = run_closed_loop(measured_controller_params(disturbance=Disturbance.NONE), n, phi0, th0)
    t, phi, th, s1, s2 = rec[:, 0], rec[:, 1], rec[:, 2], rec[:, 3], rec[:, 4]
    assert s1[0] == pytest.approx(-0.3 * phi0) and s2[0] == pytest.approx(-0.3 * th0)
    after5 = t >= 5.0
    after10 = t >= 10.0
    assert np.max(np.abs(s1[after5])) <= 3e-3
    assert np.max(np.abs(s2[after5])) <= 3e-3
    assert np.max(np.abs(s1[after10])) <= 1e-3
    assert np.max(np.abs(s2[after10])) <= 1e-3
    # early reaching phase close to the reaching-law solution s(t) ~ s0 e^{-k t}
    i1 = int(1.0 / T)
    assert s1[i1] == pytest.approx(-0.3 * phi0 * math.exp(-0.6), rel=0.25)
    assert s2[i1] == pytest.approx(-0.3 * th0 * math.exp(-0.8), rel=0.25)
    assert abs(phi[-1]) < 0.02 * phi0 and abs(th[-1]) < 0.02 * th0
    assert all(math.isfinite(w) for o in outs for w in o.omega_cmd)


def run_plant(mode: ControlMode, n: int, phi0: float, theta0: float) -> tuple[np.ndarray, Plant]:
    """auv_plant's full [2]/[3] plant, ideal actuator (the seed's case), no waves, depth
    5 m. Record per step: [t, phi, theta, s1, s2, fin pitch moment over the period]."""
    pp = PlantParams(actuator=ActuatorParams(mode=ActuatorMode.IDEAL))
    plant = Plant(pp, eta0=[0.0, 0.0, 5.0, phi0, theta0, 0.0])
    ctl = IntegratedController(
        measured_controller_params(mode=mode, disturbance=Disturbance.NONE), pp.vehicle, pp.fins
    )
    rec = np.empty((n, 6))
    zero = (0.0,) * 6
    for k in range(n):
        x = plant.state_list()  # [eta (6), nu (6), alpha (4), omega (4)]
        out = ctl.step(k * T, x[3], x[4], x[9], x[10], x[11], x[12:16], x[16:20], None)
        plant.step(out.omega_cmd, zero, T)
        rec[k] = (k * T, x[3], x[4], out.s1, out.s2, plant.fin_wrench_mean[4])
    return rec, plant


def test_closed_loop_on_auv_plant() -> None:
    """On the full plant the unmeasured v, w, r_dot couplings stay uncancelled, so the
    band is wider: |s| <= 5e-3 rad/s after 5 s and <= 3e-3 after 10 s; after 25 s roll is
    below 2 % and pitch below 10 % of the initial value, and pitch well below the
    uncontrolled (OFF) pitch."""
    phi0, th0 = 0.1, 0.05
    rec, _ = run_plant(ControlMode.INTEGRATED, 25000, phi0, th0)
    t, s1, s2 = rec[:, 0], rec[:, 3], rec[:, 4]
    assert np.max(np.abs(s1[t >= 5.0])) <= 5e-3 and np.max(np.abs(s2[t >= 5.0])) <= 5e-3
    assert np.max(np.abs(s1[t >= 10.0])) <= 3e-3 and np.max(np.abs(s2[t >= 10.0])) <= 3e-3
    assert abs(rec[-1, 1]) < 0.02 * phi0 and abs(rec[-1, 2]) < 0.10 * th0
    off, _ = run_plant(ControlMode.OFF, 25000, phi0, th0)
    assert abs(rec[-1, 2]) < 0.25 * abs(off[-1, 2])


def test_roll_only_on_auv_plant_zero_pitch_moment() -> None:
    """ROLL_ONLY on the full plant: the fins' pitch moment is exactly 0 at every period."""
    rec, plant = run_plant(ControlMode.ROLL_ONLY, 3000, 0.1, 0.05)
    assert np.all(rec[:, 5] == 0.0)
    al, om = plant.alpha, plant.omega
    assert al[0] == al[1] == al[2] == al[3] and om[0] == om[1] == om[2] == om[3]


def test_eps_stays_within_bounds_long_run_large_disturbance() -> None:
    """eps1, eps2 stay in [eps_min, eps_max] over 20 s with large wave moments (no
    feedforward, so |s| is large) and under a direct stress of the neuron."""
    params = measured_controller_params(disturbance=Disturbance.NONE)

    def wave(t: float) -> tuple[float, float]:
        return 3000.0 * math.sin(1.1 * t) + 1500.0 * math.sin(2.3 * t), 2e4 * math.sin(0.8 * t)

    rec, _, _ = run_closed_loop(params, 20000, 0.2, 0.1, wave)
    eps1, eps2 = rec[:, 5], rec[:, 6]
    assert np.all((eps1 >= params.eps1_min) & (eps1 <= params.eps1_max))
    assert np.all((eps2 >= params.eps2_min) & (eps2 <= params.eps2_max))
    assert np.max(np.abs(rec[:, 3])) > 0.05  # the disturbance really was large
    # the neuron alone, driven by huge and erratic sliding-surface values
    rng = random.Random(7)
    n = AdaptiveNeuron(0.04, 0.004, 0.4, 0.5, 2.0)
    for _ in range(100000):
        s = rng.gauss(0.0, 1.0) * 10.0 ** rng.uniform(-6.0, 6.0)
        eps = n.update(s)
        assert 0.004 <= eps <= 0.4


def test_neuron_matches_equations_30_33() -> None:
    """Second implementation of [30-33] (with the documented first-sample history)."""
    rng = random.Random(3)
    s_seq = [rng.uniform(-0.05, 0.05) for _ in range(300)]
    n = AdaptiveNeuron(0.04, -1e9, 1e9, 0.5, 2.0, (0.2, 0.5, 0.3))  # bounds out of reach
    w = np.array([0.2, 0.5, 0.3])
    eps = 0.04
    e_hist = [-s_seq[0], -s_seq[0]]  # e(k-1), e(k-2)
    for s in s_seq:
        e = 0.0 - s  # [31], r_d = 0
        x = np.array([e, e - e_hist[0], e - 2 * e_hist[0] + e_hist[1]])  # [32]
        w = w + 2.0 * e * s * x  # [30], [33]
        eps = 0.5 * float(np.dot(w / np.sum(np.abs(w)), x)) + eps  # [30]
        e_hist = [e, e_hist[0]]
        assert n.update(s) == pytest.approx(eps, rel=1e-12, abs=1e-15)
    np.testing.assert_allclose(n.weights, w, rtol=1e-12)


def test_neuron_zero_weight_sum_is_guarded() -> None:
    n = AdaptiveNeuron(0.04, 0.004, 0.4, 0.5, 2.0, (0.0, 0.0, 0.0))
    for _ in range(5):
        assert n.update(0.0) == 0.04  # sum |w| = 0: eps(k) = eps(k-1), no division
    n2 = AdaptiveNeuron(0.04, 0.004, 0.4, 0.5, 2.0)
    fresh = AdaptiveNeuron(0.04, 0.004, 0.4, 0.5, 2.0)
    assert n2.update(math.nan) == 0.04  # a non-finite sample is skipped
    assert n2.update(math.inf) == 0.04
    assert n2.update(0.01) == fresh.update(0.01)  # and leaves no trace in the history
    big = AdaptiveNeuron(0.04, 0.004, 0.4, 0.5, 2.0)
    big.update(1e200)  # weights overflow to inf: restarted from w0, eps held
    assert big.weights == (1.0 / 3.0,) * 3 and big.eps == 0.04


def test_fixed_eps_when_adaptation_off() -> None:
    rec, _, _ = run_closed_loop(measured_controller_params(adapt_eps=False), 500, 0.1, 0.05)
    assert np.all(rec[:, 5] == 0.04) and np.all(rec[:, 6] == 0.01)


# --------------------------------------------------------------------------- robustness
def test_deterministic_bit_identical() -> None:
    def run() -> list[ControllerOutput]:
        ctl = IntegratedController(measured_controller_params(), VEHICLE, FINS)
        outs = []
        for k in range(2000):
            t = k * T
            outs.append(
                ctl.step(t, 0.1 * math.sin(t), 0.05 * math.cos(t), 0.1 * math.cos(t),
                         -0.05 * math.sin(t), 0.01, [0.1] * 4, [0.2] * 4,
                         [0, 0, 0, 100 * math.sin(3 * t), 50.0, 0])
            )
        return outs

    a = run()
    assert a == run()
    ctl = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    inputs = (0.0, 0.1, 0.05, 0.1, -0.05, 0.01, [0.1] * 4, [0.2] * 4, [0, 0, 0, 0.0, 50.0, 0])
    first = ctl.step(*inputs)  # type: ignore[arg-type]
    ctl.step(0.001, 0.3, 0.2, 0.1, 0.1, 0.0)
    ctl.reset()
    assert ctl.step(*inputs) == first  # type: ignore[arg-type]


@pytest.mark.parametrize("bad", ["phi", "q", "alpha", "omega", "wave"])
def test_nonfinite_input_raises_and_keeps_state(bad: str) -> None:
    args = dict(t=0.0, phi=0.1, theta=0.05, p=0.0, q=0.0, r=0.0,
                alpha=[0.0] * 4, omega=[0.0] * 4, wave_wrench=[0.0] * 6)
    if bad in ("alpha", "omega"):
        args[bad] = [0.0, math.nan, 0.0, 0.0]
    elif bad == "wave":
        args["wave_wrench"] = [0.0, 0.0, 0.0, math.inf, 0.0, 0.0]
    else:
        args[bad] = math.nan
    a = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    b = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    with pytest.raises(ControllerInputError) as err:
        a.step(**args)  # type: ignore[arg-type]
    assert "\n" not in str(err.value) and "allowed" in str(err.value)
    good = (0.001, 0.1, 0.05, 0.01, 0.0, 0.0, [0.0] * 4, [0.0] * 4, [0.0] * 6)
    assert a.step(*good) == b.step(*good)  # type: ignore[arg-type]


def test_safe_command_returns_fins_to_neutral_within_rate_limit() -> None:
    alpha = [2.0, -0.5, 7.0, 0.01]
    omega = [5.0, -3.0, 0.0, 0.0]
    limit = 2.0
    for _ in range(20000):  # 20 s, ideal actuator
        cmd = safe_command(alpha, omega, limit, T)
        assert all(abs(c) <= limit for c in cmd)
        alpha = [alpha[i] + 0.5 * (omega[i] + cmd[i]) * T for i in range(4)]
        omega = list(cmd)
    assert max(abs(a) for a in alpha) < 1e-4
    assert max(abs(w) for w in omega) < 1e-4
    nasty = safe_command([math.nan, math.inf, 1e308, -1.0], [math.nan, 1.0, math.inf, -math.inf],
                         limit, T)
    assert all(math.isfinite(c) and abs(c) <= limit for c in nasty)
    assert nasty[0] == 0.0 and nasty[1] == 0.0
    assert safe_command([1.0] * 4, [0.0] * 4, math.nan, T) == (0.0,) * 4
    assert all(math.isfinite(c) for c in safe_command([1.0] * 4, [0.0] * 4, 1.0, math.nan))


# --------------------------------------------------------------------------- model terms
# ModelTerms.PAPER / FULL: the inversion [40]/[47] with the body velocities v, w and the
# accelerations v_dot, w_dot, r_dot supplied by the caller (docs/explanation/controller_findings.md).
COUPLED = dict(v=0.07, w=-0.04, vdot=0.15, wdot=-0.2, rdot=0.03)


def test_model_terms_default_parse_and_validate() -> None:
    from auv_controller.params import ModelTerms

    assert ControllerParams().model_terms is ModelTerms.FULL  # the paper's experiment, the one default
    p = ControllerParams.from_mapping({"model_terms": "paper"})
    assert p.model_terms is ModelTerms.PAPER
    assert ModelTerms.parse("FULL") is ModelTerms.FULL
    assert ModelTerms.parse(0) is ModelTerms.MEASURED
    with pytest.raises(ControllerParamError, match="^model_terms = 'dvl'"):
        ControllerParams.from_mapping({"model_terms": "dvl"})
    with pytest.raises(ControllerParamError, match="^model_terms"):
        bad = dataclasses.replace(measured_controller_params(), model_terms="paper")  # type: ignore[arg-type]
        bad.validate()


def test_measured_ignores_body_velocity_inputs() -> None:
    """MEASURED (default): v, w and the accelerations change nothing, bit for bit."""
    a = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    b = IntegratedController(measured_controller_params(), VEHICLE, FINS)
    for k in range(200):
        t = k * T
        args = (t, 0.1 * math.sin(t), 0.05, 0.02, -0.01, 0.003, [0.1] * 4, [0.2] * 4,
                [0.0, 500.0, 300.0, 40.0, -80.0, 3.0])
        assert a.step(*args) == b.step(*args, **COUPLED)  # type: ignore[arg-type]


def test_paper_terms_are_eq_40_and_47_as_printed() -> None:
    """PAPER adds exactly the printed terms of [34] and [41] to the MEASURED moments."""
    from auv_controller.params import ModelTerms

    v = VEHICLE
    args = (2.5, 0.08, -0.04, 0.03, 0.02, 0.01, [0.2, -0.1, 0.2, -0.1], [0.8, -1.2, 0.8, -1.2],
            [10.0, 20.0, 30.0, 400.0, -900.0, 5.0])
    base = IntegratedController(measured_controller_params(), v, FINS).step(*args)  # type: ignore[arg-type]
    pap = IntegratedController(
        ControllerParams(model_terms=ModelTerms.PAPER), v, FINS
    ).step(*args, **COUPLED)  # type: ignore[arg-type]
    u = v.U0
    c = COUPLED
    roll_terms = (v.q(5) * v.Krdot * c["rdot"] + v.q(4) * v.Kvdot * c["vdot"]
                  + v.q(3) * v.Kv * u * c["v"])
    pitch_terms = v.q(4) * v.Mwdot * c["wdot"] + v.q(3) * v.Mw * u * c["w"]
    assert (pap.s1, pap.s2, pap.eps1, pap.eps2) == (base.s1, base.s2, base.eps1, base.eps2)
    assert pap.M_roll_des == pytest.approx(base.M_roll_des - roll_terms, rel=1e-12, abs=1e-9)
    assert pap.M_pitch_des == pytest.approx(base.M_pitch_des - pitch_terms, rel=1e-12, abs=1e-9)


def test_full_terms_invert_the_plant_rows_exactly() -> None:
    """FULL is the plant's roll row of [2] and pitch row of [3] solved for the fin moment:
    with the same state and accelerations, the plant's p_dot and q_dot are the desired
    [39] and [46] (rel 1e-12), using auv_plant's own matrices."""
    from auv_controller.params import ModelTerms

    vp = VEHICLE
    t, phi, th, p, q, r = 2.5, 0.08, -0.04, 0.03, 0.02, 0.01
    ww = [10.0, 20.0, 30.0, 400.0, -900.0, 5.0]
    ctl = IntegratedController(ControllerParams(model_terms=ModelTerms.FULL), vp, FINS)
    out = ctl.step(t, phi, th, p, q, r, [0.2, -0.1, 0.2, -0.1], [0.8, -1.2, 0.8, -1.2], ww,
                   **COUPLED)
    pr = ctl.params
    phidd = desired_acceleration(out.s1, p, t, out.eps1, pr.alpha1, pr.beta1, pr.k1, pr.C_roll)
    thdd = desired_acceleration(out.s2, q, t, out.eps2, pr.alpha2, pr.beta2, pr.k2, pr.C_pitch)
    a, b = vp.lateral_matrices()
    c, d = vp.vertical_matrices()
    u, zgw, cv = vp.U0, vp.zG * vp.W, COUPLED
    # row 2 of [2]: a21 vdot + a22 pdot + a23 rdot
    #               = u (b21 v + b22 p + b23 r) + K - zG W cos(th) sin(phi)
    pdot = (u * (b[1][0] * cv["v"] + b[1][1] * p + b[1][2] * r) + ww[3] + out.M_roll_des
            - zgw * math.cos(th) * math.sin(phi) - a[1][0] * cv["vdot"]
            - a[1][2] * cv["rdot"]) / a[1][1]
    # row 2 of [3]: c21 wdot + c22 qdot = u (d21 w + d22 q) + M - zG W sin(th)
    qdot = (u * (d[1][0] * cv["w"] + d[1][1] * q) + ww[4] + out.M_pitch_des
            - zgw * math.sin(th) - c[1][0] * cv["wdot"]) / c[1][1]
    assert pdot == pytest.approx(phidd, rel=1e-12, abs=1e-15)
    assert qdot == pytest.approx(thdd, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("terms", ["PAPER", "FULL"])
def test_step_matches_reference_functions_with_model_terms(terms: str) -> None:
    from auv_controller.params import ModelTerms

    mt = ModelTerms[terms]
    ctl = IntegratedController(ControllerParams(model_terms=mt), VEHICLE, FINS)
    ww = [10.0, 20.0, 30.0, 400.0, -900.0, 5.0]
    t, phi, th, p, q, r = 2.5, 0.08, -0.04, 0.03, 0.02, 0.01
    out = ctl.step(t, phi, th, p, q, r, [0.2, -0.1, 0.2, -0.1], [0.8, -1.2, 0.8, -1.2], ww,
                   **COUPLED)
    pr = ctl.params
    phidd = desired_acceleration(out.s1, p, t, out.eps1, pr.alpha1, pr.beta1, pr.k1, pr.C_roll)
    thdd = desired_acceleration(out.s2, q, t, out.eps2, pr.alpha2, pr.beta2, pr.k2, pr.C_pitch)
    c = COUPLED
    m_r = roll_righting_moment(phidd, phi, p, r, VEHICLE, ww[3], terms=mt, theta=th, v=c["v"],
                               vdot=c["vdot"], rdot=c["rdot"])
    m_p = pitch_righting_moment(thdd, th, q, VEHICLE, ww[4], terms=mt, w=c["w"], wdot=c["wdot"])
    assert out.M_roll_des == pytest.approx(m_r, rel=1e-13)
    assert out.M_pitch_des == pytest.approx(m_p, rel=1e-13)


@pytest.mark.parametrize("missing", ["v", "w", "vdot", "wdot", "rdot"])
def test_coupled_terms_need_all_inputs_and_keep_state(missing: str) -> None:
    from auv_controller.params import ModelTerms

    params = ControllerParams(model_terms=ModelTerms.PAPER)
    a = IntegratedController(params, VEHICLE, FINS)
    b = IntegratedController(params, VEHICLE, FINS)
    args = (0.0, 0.1, 0.05, 0.0, 0.0, 0.0, [0.0] * 4, [0.0] * 4, [0.0] * 6)
    kw = {k: val for k, val in COUPLED.items() if k != missing}
    with pytest.raises(ControllerInputError, match=f"^{missing} = None"):
        a.step(*args, **kw)  # type: ignore[arg-type]
    with pytest.raises(ControllerInputError, match=f"^{missing} = nan") as err:
        a.step(*args, **kw, **{missing: math.nan})  # type: ignore[arg-type]
    assert "\n" not in str(err.value)
    good = (0.001, 0.1, 0.05, 0.01, 0.0, 0.0, [0.0] * 4, [0.0] * 4, [0.0] * 6)
    assert a.step(*good, **COUPLED) == b.step(*good, **COUPLED)  # type: ignore[arg-type]


def synthetic_wave(t: float) -> tuple[float, float, float, float, float, float]:
    """Sway and heave forces (N) of the size the hull loads give at 5 m (std 1-2 kN) and
    small roll/pitch moments (N m): the coupling, not K and M, dominates."""
    return (0.0, 1500.0 * math.sin(1.2 * t) + 900.0 * math.sin(1.9 * t + 0.4),
            2000.0 * math.sin(1.1 * t + 0.2) + 800.0 * math.sin(2.0 * t),
            20.0 * math.sin(1.5 * t + 1.0), 200.0 * math.sin(1.4 * t), 0.0)


def run_coupled(mode: ControlMode, terms: object, n: int = 20000) -> np.ndarray:
    """auv_plant's coupled [2]/[3] plant, ideal actuator, depth 5 m, synthetic wave wrench W_k
    applied and W_{k-1} fed forward (conventions.md). v, w are the plant's and the
    accelerations are the backward differences of the last period (plant.mean_acceleration).
    Returns the (roll, pitch) variance (rad^2) for t >= 5 s."""
    pp = PlantParams(actuator=ActuatorParams(mode=ActuatorMode.IDEAL))
    plant = Plant(pp, eta0=[0.0, 0.0, 5.0, 0.0, 0.0, 0.0])
    params = measured_controller_params(mode=mode, model_terms=terms)  # type: ignore[arg-type]
    ctl = IntegratedController(params, pp.vehicle, pp.fins)
    prev = (0.0,) * 6
    rec = np.empty((n, 2))
    for k in range(n):
        t = k * T
        x = plant.state_list()
        acc = plant.mean_acceleration
        out = ctl.step(t, x[3], x[4], x[9], x[10], x[11], x[12:16], x[16:20], prev,
                       v=x[7], w=x[8], vdot=acc[1], wdot=acc[2], rdot=acc[5])
        wk = synthetic_wave(t)
        plant.step(out.omega_cmd, wk, T)
        prev = wk
        rec[k] = x[3], x[4]
    return rec[np.arange(n) * T >= 5.0].var(axis=0)


def test_coupled_plant_needs_the_v_w_terms() -> None:
    """On the coupled plant under a sway/heave force (20 s, statistics from 5 s), with the
    wave K, M fed forward. Measured (20 s): MEASURED roll efficiency -220 %, pitch -13 %;
    PAPER roll +8 %, pitch +99.5 %; FULL roll +98.3 %, pitch +99.4 %. Asserted with margin:
    MEASURED makes roll worse than no control (var > 2 x OFF) and does not reduce pitch
    (< 10 %); PAPER reduces pitch > 98 % but roll < 50 % (it lacks m zG v_dot); FULL
    reduces roll > 95 % and pitch > 98 %."""
    from auv_controller.params import ModelTerms

    off = run_coupled(ControlMode.OFF, ModelTerms.MEASURED)
    eff = {
        mt: 1.0 - run_coupled(ControlMode.INTEGRATED, mt) / off
        for mt in (ModelTerms.MEASURED, ModelTerms.PAPER, ModelTerms.FULL)
    }
    assert eff[ModelTerms.MEASURED][0] < -1.0 and eff[ModelTerms.MEASURED][1] < 0.10
    assert eff[ModelTerms.PAPER][1] > 0.98 and eff[ModelTerms.PAPER][0] < 0.50
    assert eff[ModelTerms.FULL][0] > 0.95 and eff[ModelTerms.FULL][1] > 0.98
