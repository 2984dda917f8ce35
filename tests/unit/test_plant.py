"""NPS AUV II plant (auv_plant.model): equilibrium, 1-DOF roll and pitch against analytic
solutions, fast path against the numpy reference and solve_ivp, RK4 order."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_core.actuator import ActuatorMode, ActuatorParams, limited_substep
from auv_core.fins import FinParams, fin_wrench
from auv_plant.model import (
    Plant,
    PlantParams,
    f,
    linearised_lateral,
    linearised_vertical,
    rk4_step,
)
from auv_core.errors import CoreParamError
from auv_core.vehicle import VehicleParams

VP = VehicleParams()
IDEAL = ActuatorParams(mode=ActuatorMode.IDEAL)


def _state0() -> np.ndarray:
    """A non-trivial start state: angles, body rates and fins all away from zero."""
    x = np.zeros(20)
    x[0:6] = [3.0, -2.0, 5.0, 0.2, -0.15, 0.7]
    x[6:12] = [VP.U0, 0.05, -0.03, 0.04, 0.02, -0.01]
    x[12:16] = [0.1, -0.05, 0.2, -0.15]
    x[16:20] = [0.3, -0.2, 0.1, 0.4]
    return x


def _plant_from(x: np.ndarray, params: PlantParams) -> Plant:
    return Plant(params, eta0=x[0:6], nu0=x[6:12], alpha0=x[12:16], omega0=x[16:20])


# --------------------------------------------------------------------- equilibrium
@pytest.mark.parametrize('tc', [1e-3, 1e-2])
def test_zero_input_from_rest_stays_at_rest(tc: float) -> None:
    """At the zero-angle equilibrium with no input only n grows, as U0 t (1e-12)."""
    plant = Plant()
    for _ in range(round(2.0 / tc)):
        plant.step(np.zeros(4), np.zeros(6), tc)
    assert np.max(np.abs(plant.eta[3:])) <= 1e-12
    assert np.max(np.abs(plant.nu[1:])) <= 1e-12
    assert np.max(np.abs(plant.alpha)) <= 1e-12 and np.max(np.abs(plant.omega)) <= 1e-12
    assert plant.nu[0] == VP.U0
    assert plant.eta[0] == pytest.approx(VP.U0 * plant.t, rel=1e-12)
    assert abs(plant.eta[1]) <= 1e-12 and abs(plant.eta[2]) <= 1e-12
    assert plant.t == pytest.approx(2.0, rel=1e-12)


# --------------------------------------------------------------------- magnitudes
def test_magnitudes_match_reference_check() -> None:
    """nps-auv-ii.md 'A quick check on magnitudes' (within 2 %)."""
    assert VP.roll_inertia == pytest.approx(4.2e3, rel=0.02)
    assert VP.righting_stiffness == pytest.approx(3.26e3, rel=0.02)
    assert VP.q(4) * VP.Kp * VP.U0 == pytest.approx(-8.1e3, rel=0.02)
    assert VP.m == pytest.approx(5443.0, abs=1.0)
    # every mode of both linearised planes decays
    assert np.all(np.linalg.eigvals(linearised_lateral(VP)).real < 0.0)
    assert np.all(np.linalg.eigvals(linearised_vertical(VP)).real < 0.0)


def test_vehicle_params_validate_one_line() -> None:
    VP.validate()
    with pytest.raises(CoreParamError) as err:
        dataclasses.replace(VP, Ix=-5.0).validate()
    msg = str(err.value)
    assert 'VehicleParams.Ix' in msg and '-5' in msg and 'allowed' in msg and '\n' not in msg
    with pytest.raises(CoreParamError, match='Kp'):
        dataclasses.replace(VP, Kp=math.nan).validate()
    with pytest.raises(CoreParamError, match='h'):
        PlantParams(h=0.0).validate()


# --------------------------------------------------------------------- 1-DOF roll and pitch
def _roll_only(vp: VehicleParams) -> VehicleParams:
    """Coefficients chosen so that a21 = a23 = a12 = a32 = b21 = b23 = b12 = b32 = 0:
    roll obeys a22 pdot = U0 b22 p - zG W cos(theta) sin(phi) alone, v and r stay 0."""
    q4, q5, mzg = vp.q(4), vp.q(5), vp.m * vp.zG
    return dataclasses.replace(
        vp, Kvdot=-mzg / q4, Krdot=-vp.Ixz / q5, Kv=0.0, Kr=-mzg / q4,
        Ypdot=-mzg / q4, Npdot=-vp.Ixz / q5, Yp=0.0, Np=0.0)


def _pitch_only(vp: VehicleParams) -> VehicleParams:
    """c12 = c21 = d12 = d21 = 0: c22 qdot = U0 d22 q - zG W sin(theta), w stays 0."""
    return dataclasses.replace(vp, Mwdot=0.0, Mw=0.0, Zqdot=0.0, Zq=-vp.m / vp.q(3))


def _free_decay(vp: VehicleParams, dof: int, angle0: float, t_end: float,
                tc: float) -> tuple[np.ndarray, np.ndarray]:
    eta0 = np.zeros(6)
    eta0[dof] = angle0
    plant = Plant(PlantParams(vehicle=vp, actuator=IDEAL), eta0=eta0)
    n = round(t_end / tc)
    t = np.empty(n + 1)
    y = np.empty(n + 1)
    t[0], y[0] = 0.0, angle0
    for k in range(n):
        plant.step(np.zeros(4), np.zeros(6), tc)
        t[k + 1], y[k + 1] = plant.t, plant.eta[dof]
    # the other plane and the coupled states stay at rest
    other = 4 if dof == 3 else 3
    assert np.max(np.abs(plant.eta[other])) < 1e-12
    return t, y


def _one_dof(vp: VehicleParams, dof: int) -> tuple[float, float, float]:
    """(inertia, damping c >= 0, stiffness) of I x'' + c x' + k x = 0 from the coefficients."""
    if dof == 3:
        return vp.roll_inertia, -vp.U0 * vp.q(4) * vp.Kp, vp.zG * vp.W
    return vp.pitch_inertia, -vp.U0 * vp.q(4) * vp.Mq, vp.zG * vp.W


@pytest.mark.parametrize(('dof', 't_end', 'fit_from'), [(3, 20.0, 10.0), (4, 60.0, 30.0)])
def test_released_angle_overdamped_decay(dof: int, t_end: float, fit_from: float) -> None:
    """Default coefficients: roll (zeta = 1.10) and pitch (zeta = 1.97) are overdamped in
    1 DOF. The simulated release of 0.01 rad matches the analytic two-exponential solution
    within 2 % of the initial angle, and the late decay rate matches the slow root within
    2 %."""
    vp = _roll_only(VP) if dof == 3 else _pitch_only(VP)
    inertia, c, k = _one_dof(vp, dof)
    disc = c * c - 4.0 * inertia * k
    assert disc > 0.0  # overdamped
    lam1 = (-c + math.sqrt(disc)) / (2 * inertia)  # slow
    lam2 = (-c - math.sqrt(disc)) / (2 * inertia)  # fast
    x0 = 0.01
    t, y = _free_decay(vp, dof, x0, t_end, 0.01)
    y_an = x0 * (lam2 * np.exp(lam1 * t) - lam1 * np.exp(lam2 * t)) / (lam2 - lam1)
    assert np.max(np.abs(y - y_an)) <= 0.02 * x0
    late = t >= fit_from
    rate = np.polyfit(t[late], np.log(y[late]), 1)[0]
    assert rate == pytest.approx(lam1, rel=0.02)
    # the documented numbers
    expected = {3: (-0.5615, -1.3875), 4: (-0.06945, -0.9376)}[dof]
    assert (lam1, lam2) == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize(('dof', 'scale', 't_end'), [(3, 0.2, 40.0), (4, 0.1, 120.0)])
def test_released_angle_underdamped_period_and_damping(dof: int, scale: float,
                                                        t_end: float) -> None:
    """With the rate damping scaled down (K'p x 0.2, M'q x 0.1) the 1-DOF release
    oscillates: the damped period (zero crossings) and the damping ratio (log decrement of
    successive peaks) match omega_n = sqrt(k/I), zeta = c/(2 sqrt(k I)) within 2 %."""
    base = _roll_only(VP) if dof == 3 else _pitch_only(VP)
    vp = (dataclasses.replace(base, Kp=base.Kp * scale) if dof == 3
          else dataclasses.replace(base, Mq=base.Mq * scale))
    inertia, c, k = _one_dof(vp, dof)
    wn = math.sqrt(k / inertia)
    zeta = c / (2.0 * math.sqrt(k * inertia))
    assert zeta < 0.5
    period = 2.0 * math.pi / (wn * math.sqrt(1.0 - zeta * zeta))
    t, y = _free_decay(vp, dof, 0.01, t_end, 0.005)
    # zero crossings, linear interpolation
    idx = np.nonzero(np.sign(y[:-1]) != np.sign(y[1:]))[0]
    tz = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    assert len(tz) >= 4
    period_sim = 2.0 * np.mean(np.diff(tz))
    assert period_sim == pytest.approx(period, rel=0.02)
    # positive peaks: local maxima above zero
    pk = np.nonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:]) & (y[1:-1] > 0))[0] + 1
    assert len(pk) >= 2
    delta = math.log(y[pk[0]] / y[pk[1]])
    zeta_sim = delta / math.sqrt(4.0 * math.pi ** 2 + delta ** 2)
    assert zeta_sim == pytest.approx(zeta, rel=0.02)


# --------------------------------------------------------------------- two implementations
def _compare_with_numpy(params: PlantParams, tc: float, n_steps: int, seed: int,
                        cmd_scale: float, paired: bool = False) -> None:
    """Plant.step against rk4_step of f with the same fin accelerations (rtol, atol 1e-12).
    ``paired``: pairs {1,3}, {2,4} share state and command (the fast path's twin case)."""
    rng = np.random.default_rng(seed)
    x = _state0()
    if paired:
        x[14:16], x[18:20] = x[12:14], x[16:18]
    plant = _plant_from(x, params)
    h = params.h
    n_sub = round(tc / h)
    ap = params.actuator
    for _ in range(n_steps):
        cmd = rng.normal(size=4) * cmd_scale
        if paired:
            cmd[2:4] = cmd[0:2]
        tau = rng.normal(size=6) * np.array([100.0, 300.0, 300.0, 50.0, 200.0, 100.0])
        if ap.mode is ActuatorMode.IDEAL:
            acc = (cmd - x[16:20]) / tc
        ref = np.clip(cmd, -ap.rate_max, ap.rate_max)
        for j in range(n_sub):
            if ap.mode is ActuatorMode.LIMITED:
                prof = [limited_substep(x[12 + i], x[16 + i], ref[i], tc - j * h, h,
                                        ap.angle_max, ap.accel_max) for i in range(4)]
                cuts = sorted({tau_i for _, tau_i in prof if tau_i < h}) + [h]
                t0 = 0.0
                for t1 in cuts:  # pieces between the stop times (Plant._split_substep)
                    acc = np.array([u if t0 < tau_i else 0.0 for u, tau_i in prof])
                    x = rk4_step(x, np.concatenate([acc, tau]), t1 - t0, params)
                    for i, (_, tau_i) in enumerate(prof):
                        if tau_i == t1 < h:
                            x[12 + i], x[16 + i] = math.copysign(ap.angle_max, x[12 + i]), 0.0
                    t0 = t1
                on_stop = np.abs(x[12:16]) >= ap.angle_max
                x[12:16] = np.clip(x[12:16], -ap.angle_max, ap.angle_max)
                outwards = on_stop & (x[16:20] * x[12:16] > 0.0)
                x[16:20][outwards] = 0.0
            else:
                x = rk4_step(x, np.concatenate([acc, tau]), h, params)
        plant.step(cmd, tau, tc)
        np.testing.assert_allclose(plant.state, x, rtol=1e-12, atol=1e-12)


def test_fast_path_equals_numpy_reference_ideal() -> None:
    _compare_with_numpy(PlantParams(actuator=IDEAL), 1e-3, 300, 1, 3.0)
    _compare_with_numpy(PlantParams(actuator=IDEAL), 4e-3, 100, 2, 3.0)


def test_fast_path_equals_numpy_reference_limited() -> None:
    _compare_with_numpy(PlantParams(), 5e-3, 100, 3, 0.5)


def test_fast_path_equals_numpy_reference_limited_at_the_stops() -> None:
    """Commands far beyond the limits: the fins brake onto their stops (split sub-steps)."""
    _compare_with_numpy(PlantParams(), 1e-3, 1500, 8, 5.0)
    _compare_with_numpy(PlantParams(), 1e-2, 150, 9, 5.0, paired=True)


def test_fast_path_equals_numpy_reference_paired_fins() -> None:
    _compare_with_numpy(PlantParams(actuator=IDEAL), 1e-3, 300, 6, 3.0, paired=True)
    _compare_with_numpy(PlantParams(), 2e-3, 150, 7, 0.5, paired=True)


def test_fast_path_equals_numpy_reference_with_lift_and_buoyancy() -> None:
    vp = dataclasses.replace(VP, B=VP.W * 1.01)  # W != B exercises the (W - B) terms
    params = PlantParams(vehicle=vp, fins=FinParams(steady_lift=True), actuator=IDEAL)
    _compare_with_numpy(params, 2e-3, 150, 4, 2.0)


def test_f_matches_direct_equations() -> None:
    """f() against a direct solve of [2], [3] and the kinematics at one large-angle state."""
    x = _state0()
    x[3:6] = [0.6, -0.4, 2.0]
    u = np.concatenate([[0.5, -1.0, 2.0, 0.1], [10.0, 200.0, -300.0, 40.0, -80.0, 25.0]])
    params = PlantParams(actuator=IDEAL)
    dx = f(0.0, x, u, params)
    a, b = (np.array(m) for m in VP.lateral_matrices())
    c, d = (np.array(m) for m in VP.vertical_matrices())
    phi, th = x[3:5]
    v, w, p, q, r = x[7], x[8], x[9], x[10], x[11]
    fw = fin_wrench(x[12:16], x[16:20], u[0:4], params.fins)
    tau = u[4:10] + fw
    zgw = VP.zG * VP.W
    lat = np.linalg.solve(a, VP.U0 * b @ [v, p, r] + [tau[1], tau[3] - zgw * math.cos(th)
                                                       * math.sin(phi), tau[5]])
    ver = np.linalg.solve(c, VP.U0 * d @ [w, q] + [tau[2], tau[4] - zgw * math.sin(th)])
    np.testing.assert_allclose(dx[[7, 9, 11]], lat, rtol=1e-12)
    np.testing.assert_allclose(dx[[8, 10]], ver, rtol=1e-12)
    assert dx[6] == 0.0
    # Euler rates, Fossen (2011) eq. 2.29
    assert dx[3] == pytest.approx(p + (q * math.sin(phi) + r * math.cos(phi)) * math.tan(th),
                                  rel=1e-12)
    assert dx[4] == pytest.approx(q * math.cos(phi) - r * math.sin(phi), rel=1e-12)
    assert dx[5] == pytest.approx((q * math.sin(phi) + r * math.cos(phi)) / math.cos(th),
                                  rel=1e-12)
    # down rate: -sin(theta) u + cos(theta) sin(phi) v + cos(theta) cos(phi) w
    assert dx[2] == pytest.approx(-math.sin(th) * VP.U0 + math.cos(th) * math.sin(phi) * v
                                  + math.cos(th) * math.cos(phi) * w, rel=1e-12)
    np.testing.assert_array_equal(dx[12:16], x[16:20])
    np.testing.assert_array_equal(dx[16:20], u[0:4])


def test_agrees_with_solve_ivp_on_a_forced_case() -> None:
    """Each 50 ms period of a forced run (fin commands and wave wrench held) against
    DOP853 at rtol 1e-12 from the same start: rtol 1e-8 (atol 1e-10)."""
    params = PlantParams(actuator=IDEAL)
    rng = np.random.default_rng(5)
    x = _state0()
    plant = _plant_from(x, params)
    tc = 0.05
    for _ in range(20):
        x = plant.state
        cmd = rng.normal(size=4) * 2.0
        tau = rng.normal(size=6) * np.array([100.0, 800.0, 800.0, 150.0, 600.0, 300.0])
        u = np.concatenate([(cmd - x[16:20]) / tc, tau])
        sol = solve_ivp(lambda t, y, u=u: f(t, y, u, params), (0.0, tc), x,
                        method='DOP853', rtol=1e-12, atol=1e-14)
        plant.step(cmd, tau, tc)
        np.testing.assert_allclose(plant.state, sol.y[:, -1], rtol=1e-8, atol=1e-10)


def test_rk4_is_fourth_order() -> None:
    """Smooth case (one long period: constant wave wrench, constant fin acceleration):
    halving h divides the error at t = 1 s by 16 (stated tolerance 13.5 .. 18.5)."""
    x0 = _state0()
    tau = np.array([0.0, 500.0, -400.0, 100.0, 300.0, -200.0])
    cmd = np.array([1.0, -2.0, 0.5, 3.0])
    t_end = 1.0
    u = np.concatenate([(cmd - x0[16:20]) / t_end, tau])
    ref = solve_ivp(lambda t, y: f(t, y, u, PlantParams(actuator=IDEAL)), (0.0, t_end), x0,
                    method='DOP853', rtol=1e-13, atol=1e-15).y[:, -1]
    errs = []
    for h in (0.05, 0.025, 0.0125):
        plant = _plant_from(x0, PlantParams(actuator=IDEAL, h=h))
        plant.step(cmd, tau, t_end)
        errs.append(np.max(np.abs(plant.state - ref)))
    ratios = [errs[0] / errs[1], errs[1] / errs[2]]
    assert errs[2] > 1e-12  # still above round-off
    for ratio in ratios:
        assert 13.5 <= ratio <= 18.5


# --------------------------------------------------------------------- outputs
def test_mean_acceleration_is_the_velocity_difference() -> None:
    plant = _plant_from(_state0(), PlantParams(actuator=IDEAL))
    np.testing.assert_array_equal(plant.mean_acceleration, np.zeros(6))
    nu0 = plant.nu
    tc = 0.01
    plant.step([1.0, 0.5, -0.5, 0.0], [0.0, 300.0, 200.0, 50.0, -40.0, 10.0], tc)
    np.testing.assert_allclose(plant.mean_acceleration, (plant.nu - nu0) / tc, rtol=1e-12,
                               atol=1e-15)
    assert plant.mean_acceleration[0] == 0.0


def test_fin_wrench_mean_constant_rate() -> None:
    """Fins turning at a constant rate with alpha held near 0 over one 1 ms step: the mean
    fin wrench is the fin wrench at the mean angle (rel. 1e-6)."""
    w = np.array([2.0, -1.0, 2.0, -1.0])
    plant = Plant(PlantParams(actuator=IDEAL), omega0=w)
    plant.step(w, np.zeros(6))
    expected = fin_wrench(0.5 * w * 1e-3, w, np.zeros(4), plant.params.fins)
    np.testing.assert_allclose(plant.fin_wrench_mean, expected, rtol=1e-6, atol=1e-9)
