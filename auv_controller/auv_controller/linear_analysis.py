"""Linearised analysis of the wave-free law on one axis (roll or pitch): closed-loop poles,
the loop's gain and phase margins, with the servo lag and the sampling in the loop.

Pure numpy/scipy (no rclpy). The model (docs/explanation/observer_smc.md, section 4):

- plant, continuous: I x'' = D x' - zG W x + G a + c2 a'' + disturbance, x the angle, D the
  hydrodynamic damping U0 b22 (U0 d22), G the fins' lift moment per unit common fin angle
  (sum |c_i|, sum |d_i| of ``fin_lift.moment_rows``), c2 the seed's flapping term a2 sum |y_i|
  (sum |x_i|) on the fin acceleration; the fin a follows the servo reference r with the lag
  a' = (r - a)/T_s (the linear band: no slew); the reference ramps over each period from r_k
  to the commanded r_{k+1} (``FinServo.command_rate``): states [x, x', a, r, rho], rho the
  ramp rate, discretised exactly (matrix exponential) over the control period T;
- controller, discrete: the very difference equations of ``ObserverSmcController.step``
  for that axis (complementary filter, ESO of order 1 or 2, the two high-passes, the sliding
  surface with the boundary layer's slope eta/eps, the allocation u = M_des / G); no
  saturation (small signals), no lead;
- measurements: the true angle, rate and fin angle of t_k, optionally ``delay`` samples old.

The loop is broken at the command (the new reference r_{k+1}): L(z) = -u_out/u_in, with the
controller's own model of the servo reference following the applied command (as it does in
the closed loop). The margins come from L on the unit circle up to the Nyquist frequency;
``LoopAnalysis.open_loop_stable`` says whether the Nyquist reading of them is the simple one.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import expm

from auv_core.actuator import ActuatorParams
from auv_core.fin_lift import FinLiftParams
from auv_core.fins import FinParams
from auv_core.vehicle import VehicleParams

from .observer_smc import ObserverSmcParams

__all__ = ['AxisModel', 'LoopAnalysis', 'axis_model', 'analyse']


@dataclass(frozen=True)
class AxisModel:
    """One axis's linear model: the plant's numbers and the law's."""

    axis: str  # 'roll' or 'pitch'
    T: float  # control period (s)
    inertia: float  # plant I (kg m^2)
    damping: float  # plant D = U0 b22 / U0 d22 (N m s), negative
    restoring: float  # plant zG W (N m / rad)
    gain: float  # plant G (N m / rad of common fin angle)
    flap: float  # plant c2 (N m / (rad/s^2))
    Ts: float  # servo time constant (s)
    law: ObserverSmcParams
    # the controller's own model of the plant (mismatch: the law's model_*_scale)
    model_inertia: float
    model_damping: float
    model_restoring: float
    delay: int = 0  # measurement delay (samples)
    schedule: float = 1.0  # the law's speed schedule min(1, (U0 / design_speed)^2)


def axis_model(axis: str, *, speed: float | None = None, T: float = 0.01, law: ObserverSmcParams | None = None,
               actuator: ActuatorParams | None = None, delay: int = 0) -> AxisModel:
    """The model of ``axis`` at ``speed`` (default the vehicle's U0) for the law's gains."""
    vp = VehicleParams() if speed is None else VehicleParams(U0=speed)
    lw = law or ObserverSmcParams()
    ap = actuator or ActuatorParams()
    a, b = vp.lateral_matrices()
    c, d = vp.vertical_matrices()
    rows_c, rows_d = FinLiftParams.seed_fins().moment_rows(vp.U0)
    fp = FinParams()
    pos = np.asarray(fp.positions)
    if axis == 'roll':
        inertia, damping, gain = a[1][1], vp.U0 * b[1][1], float(np.sum(np.abs(rows_c)))
        flap = fp.a2 * float(np.sum(np.abs(pos[:, 1])))
    elif axis == 'pitch':
        inertia, damping, gain = c[1][1], vp.U0 * d[1][1], float(np.sum(np.abs(rows_d)))
        flap = fp.a2 * float(np.sum(np.abs(pos[:, 0])))
    else:
        raise ValueError(f'axis = {axis!r}: allowed roll, pitch')
    zgw = vp.zG * vp.W
    return AxisModel(axis=axis, T=T, inertia=inertia, damping=damping, restoring=zgw, gain=gain, flap=flap,
                     Ts=ap.time_constant, law=lw, model_inertia=lw.model_inertia_scale * inertia,
                     model_damping=lw.model_damping_scale * damping, model_restoring=lw.model_restoring_scale * zgw,
                     delay=delay, schedule=min(1.0, (vp.U0 / lw.design_speed) ** 2))


# state layout: plant [x, x', a, r, rho] (5), controller [x_c, rate_hat, d_hat, d_rate, hx_y, hx_prev,
# hd_y, hd_prev, r_hat, rho_hat, lp1, lp2] (12; r_hat, rho_hat: the reference and ramp rate the
# controller's own commands left; lp1, lp2: the demand low-pass), then the measurement delay line
# (3 per sample: x, x', a)
_NP, _NC = 5, 12


def _plant_matrices(m: AxisModel) -> NDArray[np.float64]:
    """Continuous A of [x, x', a, r, rho] with the fin acceleration term."""
    I, D, K, G, c2, Ts = m.inertia, m.damping, m.restoring, m.gain, m.flap, m.Ts
    A = np.zeros((5, 5))
    A[0, 1] = 1.0
    # a' = (r - a)/Ts, a'' = (rho - a')/Ts = (rho - (r - a)/Ts)/Ts
    A[2, 2], A[2, 3] = -1.0 / Ts, 1.0 / Ts
    A[3, 4] = 1.0
    # I x'' = D x' - K x + G a + c2 a''
    A[1, 0] = -K / I
    A[1, 1] = D / I
    A[1, 2] = G / I + c2 / (I * Ts * Ts)
    A[1, 3] = -c2 / (I * Ts * Ts)
    A[1, 4] = c2 / (I * Ts)
    return A


def _step(m: AxisModel, Phi: NDArray[np.float64], x: NDArray[np.float64], u_in: float | None
          ) -> tuple[NDArray[np.float64], float]:
    """One control period of the linear loop: returns (next state, the controller's command).
    With ``u_in`` the loop is open: the plant takes u_in instead of the command."""
    lw = m.law
    T = m.T
    nd = m.delay
    p = x[:_NP].copy()
    c = x[_NP:_NP + _NC].copy()
    line = x[_NP + _NC:].copy()
    meas = p[:3] if nd == 0 else line[3 * (nd - 1):3 * nd]
    ang_m, rate_m, a_m = meas
    # complementary filter (Euler rate = the axis rate at small angles)
    ac = 1.0 / (1.0 + lw.attitude_crossover * T)
    c[0] = ac * (c[0] + T * rate_m) + (1.0 - ac) * ang_m
    ang = c[0]
    # ESO
    bw = lw.observer_bandwidth if m.axis == 'roll' else lw.observer_bandwidth_pitch
    if lw.observer_order == 1:
        l1, l2, l3 = 2.0 * bw, bw * bw, 0.0
    else:
        l1, l2, l3 = 3.0 * bw, 3.0 * bw * bw, bw ** 3
    Im = m.model_inertia
    e = rate_m - c[1]
    # the fins' moment as the law models it: lift of the measured angle, flapping term of the
    # servo motion its own commands drive (r_hat, the last ramp rate rho_hat)
    fin = m.gain * a_m + m.flap * (c[9] - (c[8] - a_m) / m.Ts) / m.Ts
    acc = (m.model_damping * c[1] - m.model_restoring * ang + fin + c[2]) / Im
    c[1] = c[1] + T * (acc + l1 * e)
    c[2] = c[2] + T * (c[3] + Im * l2 * e)
    if lw.observer_order == 2:
        c[3] = c[3] + T * Im * l3 * e
    # high-passes
    ah = 1.0 / (1.0 + lw.attitude_highpass * T) if lw.attitude_highpass > 0 else None
    ad = 1.0 / (1.0 + lw.disturbance_highpass * T) if lw.disturbance_highpass > 0 else None
    if ah is None:
        ang_h = ang
    else:
        c[4] = ah * (c[4] + ang - c[5])
        c[5] = ang
        ang_h = c[4]
    if ad is None:
        d_h = c[2]
    else:
        c[6] = ad * (c[6] + c[2] - c[7])
        c[7] = c[2]
        d_h = c[6]
    lam = lw.lambda_roll if m.axis == 'roll' else lw.lambda_pitch
    k = lw.k_roll if m.axis == 'roll' else lw.k_pitch
    eta = lw.eta_roll if m.axis == 'roll' else lw.eta_pitch
    s = c[1] + lam * ang_h
    m_des = -d_h - Im * (lam * c[1] + k * s + (eta / lw.boundary) * s)
    m_des = m.schedule * m_des
    if lw.demand_lowpass > 0.0:  # as ObserverSmcController: two first-order stages
        al = 1.0 / (1.0 + lw.demand_lowpass * T)
        c[10] = al * c[10] + (1.0 - al) * m_des
        c[11] = al * c[11] + (1.0 - al) * c[10]
        m_des = c[11]
    u_out = m_des / m.gain
    u = u_out if u_in is None else u_in
    # the controller's model of the reference follows the command applied (closed: its own)
    c[9] = (u - c[8]) / T
    c[8] = u
    # plant over the period: the reference ramps from r_k to u
    p[4] = (u - p[3]) / T
    p = Phi @ p
    if nd > 0:
        line = np.concatenate([p_now_meas(x), line[:-3]]) if nd > 1 else p_now_meas(x)
    return np.concatenate([p, c, line]), u_out


def p_now_meas(x: NDArray[np.float64]) -> NDArray[np.float64]:
    return x[:3].copy()


@dataclass(frozen=True)
class LoopAnalysis:
    """Poles and margins of one axis."""

    model: AxisModel
    poles: NDArray[np.complex128]  # closed-loop poles, z-plane
    s_poles: NDArray[np.complex128]  # log(z)/T, s-plane
    gain_margin_db: float  # inf if the phase never crosses -180 deg below Nyquist
    phase_margin_deg: float  # inf if |L| never crosses 1
    crossover_rad_s: float  # gain crossover frequency (nan if none)
    delay_margin_s: float  # phase margin / crossover frequency
    dominant: tuple[float, float]  # natural frequency (rad/s) and damping of the slowest oscillatory pair
    open_loop_stable: bool  # every open-loop pole inside the unit circle

    @property
    def stable(self) -> bool:
        return bool(np.all(np.abs(self.poles) < 1.0))


def _matrices(m: AxisModel) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                      NDArray[np.float64], float]:
    """(A_cl, A_ol, B_ol, C_ol, D_ol) by applying the (linear) step to unit vectors."""
    Phi = expm(_plant_matrices(m) * m.T)
    n = _NP + _NC + 3 * m.delay
    eye = np.eye(n)
    A_cl = np.column_stack([_step(m, Phi, eye[:, i], None)[0] for i in range(n)])
    cols = [_step(m, Phi, eye[:, i], 0.0) for i in range(n)]
    A_ol = np.column_stack([c[0] for c in cols])
    C_ol = np.array([c[1] for c in cols])
    x1, u1 = _step(m, Phi, np.zeros(n), 1.0)
    B_ol = x1
    D_ol = u1  # the command does not depend on u_in: 0
    return A_cl, A_ol, B_ol, C_ol, D_ol


def simulate(m: AxisModel, angle0: float, n: int) -> NDArray[np.float64]:
    """The closed loop's angle over n periods from rest at ``angle0``, the controller started
    as ``ObserverSmcController`` starts (filters at the first sample)."""
    Phi = expm(_plant_matrices(m) * m.T)
    x = np.zeros(_NP + _NC + 3 * m.delay)
    x[0] = angle0
    x[_NP + 0] = angle0  # complementary filter starts at the measured angle
    x[_NP + 5] = angle0  # the high-pass's previous input
    out = np.empty(n)
    for k in range(n):
        out[k] = x[0]
        x, _ = _step(m, Phi, x, None)
    return out


def analyse(m: AxisModel) -> LoopAnalysis:
    """Closed-loop poles and the margins of the loop broken at the command."""
    A_cl, A_ol, B_ol, C_ol, D_ol = _matrices(m)
    poles = np.linalg.eigvals(A_cl)
    T = m.T
    with np.errstate(divide='ignore'):
        s_poles = np.log(poles.astype(complex)) / T
    w = np.logspace(-3, math.log10(math.pi / T) - 1e-6, 4000)
    n = A_ol.shape[0]
    eye = np.eye(n)
    L = np.array([-(C_ol @ np.linalg.solve(np.exp(1j * wi * T) * eye - A_ol, B_ol) + D_ol) for wi in w])
    mag = np.abs(L)
    # the phase of L plus 180 deg, wrapped to (-180, 180]: zero where L crosses -180 deg
    rel = (np.degrees(np.unwrap(np.angle(L))) + 180.0 + 180.0) % 360.0 - 180.0
    pm, wc = math.inf, math.nan
    idx = np.where((mag[:-1] >= 1.0) & (mag[1:] < 1.0))[0]
    if idx.size:  # the gain crossover (the last downward crossing of |L| = 1)
        i = int(idx[-1])
        f = (1.0 - mag[i]) / (mag[i + 1] - mag[i])
        wc = float(w[i] + f * (w[i + 1] - w[i]))
        pm = float(rel[i] + f * (rel[i + 1] - rel[i]))
    gm = math.inf
    for i in range(len(w) - 1):  # phase crossovers: the smallest 1/|L| there
        if rel[i] * rel[i + 1] <= 0.0 and abs(rel[i + 1] - rel[i]) < 90.0:
            f = 0.0 if rel[i + 1] == rel[i] else rel[i] / (rel[i] - rel[i + 1])
            g = -20.0 * math.log10(float(mag[i] + f * (mag[i + 1] - mag[i])))
            gm = min(gm, g)
    dm = math.radians(pm) / wc if math.isfinite(pm) and math.isfinite(wc) and wc > 0 else math.inf
    osc = [s for s in s_poles if abs(s.imag) > 1e-6]
    if osc:
        sl = min(osc, key=lambda s: abs(s))
        wn = abs(sl)
        dominant = (float(wn), float(-sl.real / wn))
    else:
        sl = min(s_poles, key=lambda s: abs(s))
        dominant = (float(abs(sl)), 1.0)
    return LoopAnalysis(model=m, poles=poles, s_poles=s_poles, gain_margin_db=gm, phase_margin_deg=pm,
                        crossover_rad_s=wc, delay_margin_s=dm, dominant=dominant,
                        open_loop_stable=bool(np.all(np.abs(np.linalg.eigvals(A_ol)) < 1.0 + 1e-9)))
