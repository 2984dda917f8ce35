"""The reference LQG law (``law: lqg``, issue 25 item 2): a discrete Kalman filter with the
attitude, rate, fin, wave-disturbance, gyro-bias and AHRS-error states, and an LQR on the
fin-rate command, per axis; allocation through the fins' lift rows with roll priority; the
servo reference kept within the stops and the servo's linear band (anti-windup).

Pure numpy / scipy (no rclpy, no plant, no sea): it reads the IMU and the fin encoders only.
``docs/explanation/reference_laws.md`` gives the design and the tuning record.

Per axis (roll shown; pitch uses I = c22, c = -U0 d22 and the d rows), continuous time:

    states x = [angle, rate, a, x_d, d, b, e],  known: r (the mode's servo reference)
    I rate' = -zG W angle - c rate + g a + d            (1-DOF row, g = sum |c_i|, N m per unit lift)
    a' = (r - a) / T_s,  r' = v                          (servo lag; v: the mode's fin-rate command)
    x_d'' + 2 zeta w0 x_d' + w0^2 x_d = s w,  d = x_d'   (band-pass wave disturbance, N m)
    b, e: first-order Gauss-Markov (gyro bias; the AHRS's slow attitude error)
    y = [angle + e + v_a, rate + b + v_g, a + v_q]       (AHRS, gyro, encoders: mode lift of four fins)

``a`` is the mode's lift shape f = sin(alpha) cos(alpha) (the law measures it from the encoders,
so the lift's curvature is in the measurement, not a model error). Discretised exactly at the
control period T with the reference ramping at v over the period (what a rate command does to
the servo's reference): x_{k+1} = Phi x_k + G_r r_k + G_v v_k. The Kalman filter (stationary
gain from the discrete Riccati equation; the filtered estimate x_k|k, as the law acts on the
sample of its own tick) and the LQR on [x, r] (cost angle^2 / angle_scale^2 + rho (v / rate_max)^2
+ (a / F)^2 fin_weight per step) come from ``scipy.linalg.solve_discrete_are``.

Anti-windup: the filter is predicted with the fin-rate command actually sent (after the limits)
and corrected with the measured fin angles, so no state winds up at the stops or at the rate
limit. Limits: the modes' references with roll priority (|r_roll| <= F, |r_pitch| <= F - |r_roll|
in lift), each fin's reference within the stops and within T_s rate_max of its measured angle
(the servo never slews), as ``observer_smc`` step 5.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import linalg

from auv_core.spec import check_fields, param

from .law import Law, LawContext, LawInputError, LawOutput, LawParamError, Sample
from .params import ControlMode

__all__ = ['LqgParams', 'AxisDesign', 'design_axis', 'LqgLaw', 'LawCore']

Array = NDArray[np.float64]
_DEG = math.pi / 180.0
_MTI = 'Xsens MTi-300 datasheet (../shared/reference/realistic-vehicle.md); the realistic preset\'s ImuParams'


@dataclass(frozen=True, kw_only=True)
class LqgParams:
    """The LQG law's design figures: the sensor-noise models (the realistic vehicle's), the
    disturbance models, the cost weights."""

    # sensors (the design's noise models; docs/explanation/realistic-vehicle.md section 2)
    gyro_noise_density: float = param(0.01 * _DEG, unit='rad/s/sqrt(Hz)', low=0.0, high=0.01, low_open=True,
                                      doc='gyro white-noise density N (per-sample std N sqrt(1/T))',
                                      source=_MTI + ': 0.01 deg/s/sqrt(Hz)')
    gyro_bias_std: float = param(10.0 / 0.6174 * _DEG / 3600.0, unit='rad/s', low=0.0, high=0.1, low_open=True,
                                 doc='gyro bias steady std (Gauss-Markov)',
                                 source=_MTI + ': bias stability 10 deg/h as the Allan minimum, /0.6174')
    gyro_bias_time: float = param(100.0, unit='s', low=0.1, high=1e5, doc='gyro bias correlation time',
                                  source='ASSUMPTION of the realistic preset (docs/explanation/realistic-vehicle.md 2)')
    attitude_slow_std: float = param(math.sqrt(0.3 ** 2 - 0.01 ** 2) * _DEG, unit='rad', low=0.0, high=0.1,
                                     low_open=True, doc='AHRS slow attitude error std (Gauss-Markov)',
                                     source='Xsens MT0605P: MTi-300 dynamic roll/pitch 0.3 deg RMS, less the white part')
    attitude_time: float = param(10.0, unit='s', low=0.1, high=1e4, doc='AHRS attitude error correlation time',
                                 source='ASSUMPTION of the realistic preset (docs/explanation/realistic-vehicle.md 2)')
    attitude_white_std: float = param(0.01 * _DEG, unit='rad', low=0.0, high=0.1, low_open=True,
                                      doc='AHRS white attitude noise per sample',
                                      source='ASSUMPTION of the realistic preset (docs/explanation/realistic-vehicle.md 2)')
    encoder_lsb: float = param(2.0 * math.pi / 4096, unit='rad', low=0.0, high=0.1, low_open=True,
                               doc='fin encoder resolution (quantisation noise lsb^2/12 per fin)',
                               source='12-bit encoder over a turn (FinEncoderParams, docs/explanation/realistic-vehicle.md)')
    # disturbance models: band-pass resonators (docs/explanation/reference_laws.md: fitted on OFF runs of
    # seeds 101-102, never the scored seeds, over both depths and the three headings)
    roll_dist_w0: float = param(1.2, unit='rad/s', low=0.05, high=20.0, doc='roll disturbance centre frequency',
                                source='design: the fits on OFF runs of seed 101 give 1.0-1.35 rad/s over the six '
                                       'conditions (tools/fit_law_disturbance.py, docs/explanation/reference_laws.md 2); set '
                                       'above them with a wide band (zeta 0.5) to cover other headings and speeds')
    roll_dist_zeta: float = param(0.1, low=0.02, high=2.0, doc='roll disturbance damping ratio (band width)',
                                  source='design: the fits give 0.06-0.11 (narrow); widened to cover the headings')
    roll_dist_std: float = param(20.0, unit='N m', low=0.0, high=1e5, low_open=True,
                                 doc='roll disturbance moment std of the filter model',
                                 source='design: the fits give 7-26 N m; the filter needs more (the 1-DOF row '
                                        'misses couplings): 60 -> 73 %, 150 -> 87 %, 300 -> 91 % roll at 5 m 90 deg, '
                                        'but 300 amplifies the 10 m 135 deg roll (60 s, seed 1)')
    pitch_dist_w0: float = param(1.2, unit='rad/s', low=0.05, high=20.0, doc='pitch disturbance centre frequency',
                                 source='design: fits 0.95-1.47 rad/s (tools/fit_law_disturbance.py), as roll')
    pitch_dist_zeta: float = param(0.1, low=0.02, high=2.0, doc='pitch disturbance damping ratio',
                                   source='design: fits 0.06-0.26, widened')
    pitch_dist_std: float = param(300.0, unit='N m', low=0.0, high=1e6, low_open=True,
                                  doc='pitch disturbance moment std of the filter model',
                                  source='design: fits 96-618 N m; 150 -> -60 %, 1000 -> -2 %, 3000 -> 39 % pitch at '
                                         '5 m 90 deg (60 s, seed 1): the model misses much of the pitch dynamics')
    # the wave loads' body-inertia reaction (added to the vehicle's rigid-body + hydrodynamic inertia)
    roll_added_inertia: float = param(486.37, unit='kg m^2', low=0.0, high=1e6,
                                      doc='roll inertia the wave loads add (their -A_add nu_dot reaction)',
                                      source='auv_waves HullWaveLoads.added_inertia of the seed hull, A_add[3, 3] '
                                             '(docs/explanation/bounds.md 1a; tools: auv_sil.bounds.disturbance.reaction)')
    pitch_added_inertia: float = param(16548.39, unit='kg m^2', low=0.0, high=1e7,
                                       doc='pitch inertia the wave loads add', source='as roll_added_inertia, A_add[4, 4]')
    heave_added_mass: float = param(7996.66, unit='kg', low=0.0, high=1e7,
                                    doc='heave mass the wave loads add', source='as roll_added_inertia, A_add[2, 2]')
    pitch_heave: bool = param(True, doc='pitch model with the heave-pitch coupling (hidden heave velocity w) '
                              'instead of the 1-DOF row',
                              source='docs/explanation/bounds.md 1a: the 1-DOF pitch row misses the heave coupling')
    # the sea-adaptive disturbance model (docs/explanation/reference_laws.md 2)
    adapt: bool = param(True, doc='schedule each axis\' disturbance model (centre frequency and std) on the '
                        'measured sea: a band-pass bank on the row\'s residual moment picks the frequency, its rms '
                        'the std; the fixed *_dist_* figures are used until adapt_warmup',
                        source='design: the fitted narrow models reach 89-98 % roll (10 m 135 deg, 5 m 90 deg) '
                               'where one fixed model reaches 12-91 %; the sea is not known to the vehicle')
    adapt_pitch: bool = param(True, doc='adapt the pitch model too (false: the fixed pitch_dist_* model)',
                              source='design')
    adapt_time: float = param(30.0, unit='s', low=1.0, high=1e4, doc='averaging time of the sea estimate',
                              source='design: about ten encounter periods')
    adapt_warmup: float = param(20.0, unit='s', low=0.0, high=1e4, doc='time before the first switch',
                                source='design')
    adapt_period: float = param(5.0, unit='s', low=0.1, high=1e4, doc='least time between two switches',
                                source='design')
    adapt_w_min: float = param(0.5, unit='rad/s', low=0.05, high=20.0, doc='lowest centre frequency of the bank',
                               source='design: below the slowest encounter of docs/explanation/model.md 1.2 (0.85 rad/s)')
    adapt_w_max: float = param(2.5, unit='rad/s', low=0.1, high=50.0, doc='highest centre frequency of the bank',
                               source='design: the fitted peaks are 0.95-1.47 rad/s (docs/explanation/reference_laws.md 2); '
                                      'with 4 rad/s the residual\'s high-frequency floor (fin flapping, noise) '
                                      'won at 10 m 135 deg')
    adapt_n_w: int = param(14, low=2, high=64, doc='centre frequencies of the bank (log spaced)', source='design')
    adapt_std_gain: float = param(1.0, low=0.1, high=100.0,
                                  doc='factor on the measured residual std for the model\'s std', source='design')
    # cost
    angle_scale: float = param(0.1 * _DEG, unit='rad', low=1e-6, high=1.0,
                               doc='angle that costs as much as the full fin rate (cost angle^2 / scale^2)',
                               source='design (docs/explanation/reference_laws.md 3)')
    rho_roll: float = param(1.0, low=1e-6, high=1e6,
                            doc='weight of the roll mode\'s fin rate (v / rate_max)^2 against the angle',
                            source='design: fin-rate rms <= 20 deg/s on the realistic preset (docs/explanation/reference_laws.md 3)')
    rho_pitch: float = param(10.0, low=1e-6, high=1e6, doc='weight of the pitch mode\'s fin rate',
                             source='design, 100 s records, seed 1, adaptive models: pitch at 5 m 90 deg '
                                    '3 -> 1 %, 10 -> 17 %, 30 -> 25 %, 100 -> 15 %; at 10 m 135 deg 3 -> 44 %, '
                                    '30 -> 14 %; at 5 m 45 deg 3 -> 32 %, 30 -> 23 % (docs/explanation/reference_laws.md 3)')
    fin_weight: float = param(0.01, low=0.0, high=1e6,
                              doc='weight of the mode lift (a / F)^2: keeps the fins off the stops',
                              source='design (docs/explanation/reference_laws.md 3)')
    pitch_share: float = param(1.0, low=0.0, high=1.0,
                               doc='largest fraction of the lift limit the pitch mode may use (roll has priority '
                                   'within it)',
                               source='design: the roll demand is small against the authority (fits 7-26 N m of '
                                      '126 N m); pitch at 5 m 90 deg, rho_pitch 10: 0.7 -> 17 %, 1.0 -> 17 %')
    design_speed: float = param(1.832, unit='m/s', low=0.1, high=10.0,
                                doc='speed the cost is designed at; the model itself is at the vehicle\'s U0',
                                source='the seed\'s U0')
    stale_after: float = param(0.5, unit='s', low=0.0, high=60.0, low_open=True,
                               doc='a sample more than this after the previous one (or not after it) is stale: '
                                   'LawInputError (the safe state) and a re-start of the filter',
                               source='design: 50 periods at 100 Hz')

    def validate(self) -> LqgParams:
        check_fields(self, error=LawParamError)
        return self


@dataclass(frozen=True)
class AxisDesign:
    """One axis' discrete model, Kalman filter and LQR (state order of the module docstring)."""

    Phi: Array  # (7, 7)
    Gr: Array  # (7,) the held part of the reference
    Gv: Array  # (7,) the reference's ramp over the period
    H: Array  # (3, 7)
    Qd: Array  # (7, 7)
    R: Array  # (3, 3)
    M: Array  # (7, 3) filter gain: x_k|k = z + M (y - H z)
    P_pred: Array  # (7, 7) stationary prediction error covariance
    P_filt: Array  # (7, 7) stationary filtering error covariance
    K: Array  # (8,) v = -K [x_k|k, r]
    A8: Array  # (8, 8) the augmented model [x, r] for MPC
    B8: Array  # (8,)
    Q8: Array  # (8, 8) stage cost of the state
    r_v: float  # stage cost of v
    S8: Array  # (8, 8) the LQR's cost-to-go (MPC terminal cost)


def design_axis(*, inertia: float, damping: float, stiffness: float, gain: float, servo_T: float, T: float,
                dist_w0: float, dist_zeta: float, dist_std: float, p: LqgParams, rate_max: float, lift_max: float,
                rho: float, heave: tuple[float, float, float, float, float] | None = None) -> AxisDesign:
    """The discrete model of one axis, its stationary Kalman filter and its LQR.

    ``heave`` (pitch only): (c11, c12, U0 d11, U0 d12, U0 d21) of the heave-pitch block
    c [w', q']^T = U0 d [w, q]^T + [0, M]^T; the heave velocity w is then a hidden state of the
    model (not measured) and the angle row carries its coupling."""
    # continuous [angle, rate, a, x_d, d] + r (+ w), input v
    n = 6 if heave is None else 7
    A = np.zeros((n, n))
    A[0, 1] = 1.0
    if heave is None:
        A[1, 0], A[1, 1], A[1, 2], A[1, 4] = -stiffness / inertia, -damping / inertia, gain / inertia, 1.0 / inertia
    else:
        c11, c12, ud11, ud12, ud21 = heave
        Mm = np.array([[c11, c12], [c12, inertia]])
        Mi = np.linalg.inv(Mm)
        # forces on [w, q]: [ud11 w + ud12 q, ud21 w - damping q - stiffness angle + gain a + d]
        F = np.zeros((2, n))
        F[0, 6], F[0, 1] = ud11, ud12
        F[1, 6], F[1, 1], F[1, 0], F[1, 2], F[1, 4] = ud21, -damping, -stiffness, gain, 1.0
        acc = Mi @ F
        A[6] = acc[0]
        A[1] = acc[1]
    A[2, 2], A[2, 5] = -1.0 / servo_T, 1.0 / servo_T
    A[3, 4] = 1.0
    A[4, 3], A[4, 4] = -dist_w0 ** 2, -2.0 * dist_zeta * dist_w0
    if heave is not None:  # reorder to [angle, rate, a, x_d, d, r, w] -> keep r last: [.., w, r]
        perm = [0, 1, 2, 3, 4, 6, 5]
        A = A[np.ix_(perm, perm)]
    B = np.zeros((n, 1))
    B[n - 1, 0] = 1.0
    E = linalg.expm(np.block([[A, B], [np.zeros((1, n + 1))]]) * T)
    Ad, Bd = E[:n, :n], E[:n, n]
    s = dist_std * math.sqrt(4.0 * dist_zeta * dist_w0)
    G = np.zeros((n, 1))
    G[4, 0] = s
    V = linalg.expm(np.block([[-A, G @ G.T], [np.zeros((n, n)), A.T]]) * T)
    Qc = V[n:, n:].T @ V[:n, n:]
    # the filter model (r known): [mechanical and disturbance states, b, e]; Phi, Gr, Gv
    nm = n - 1
    nf = nm + 2
    Phi = np.eye(nf)
    Phi[:nm, :nm] = Ad[:nm, :nm]
    Gr = np.zeros(nf)
    Gr[:nm] = Ad[:nm, nm]
    Gv = np.zeros(nf)
    Gv[:nm] = Bd[:nm]
    Qd = np.zeros((nf, nf))
    Qd[:nm, :nm] = Qc[:nm, :nm]
    for i, (sig, tc) in ((nm, (p.gyro_bias_std, p.gyro_bias_time)), (nm + 1, (p.attitude_slow_std, p.attitude_time))):
        a = math.exp(-T / tc)
        Phi[i, i] = a
        Qd[i, i] = sig * sig * (1.0 - a * a)
    H = np.zeros((3, nf))
    H[0, 0], H[0, nm + 1], H[1, 1], H[1, nm], H[2, 2] = 1.0, 1.0, 1.0, 1.0, 1.0
    R = np.diag([p.attitude_white_std ** 2, p.gyro_noise_density ** 2 / T, p.encoder_lsb ** 2 / 12.0 / 4.0])
    Qs = 0.5 * (Qd + Qd.T) + 1e-16 * np.eye(nf) * np.diag(Qd).max()
    P = linalg.solve_discrete_are(Phi.T, H.T, Qs, R)
    M = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    P_filt = (np.eye(nf) - M @ H) @ P
    # the LQR on [x, r]
    na = nf + 1
    A8 = np.zeros((na, na))
    A8[:nf, :nf] = Phi
    A8[:nf, nf] = Gr
    A8[nf, nf] = 1.0
    B8 = np.zeros(na)
    B8[:nf] = Gv
    B8[nf] = T
    Q8 = np.zeros((na, na))
    Q8[0, 0] = 1.0 / p.angle_scale ** 2
    Q8[2, 2] = p.fin_weight / lift_max ** 2
    Q8 += 1e-9 * np.eye(na) / p.angle_scale ** 2  # keeps the Riccati equation regular
    r_v = rho / rate_max ** 2
    S = linalg.solve_discrete_are(A8, B8[:, None], Q8, np.array([[r_v]]))
    K = np.linalg.solve(B8[None, :] @ S @ B8[:, None] + r_v, B8[None, :] @ S @ A8)[0]
    return AxisDesign(Phi=Phi, Gr=Gr, Gv=Gv, H=H, Qd=Qd, R=R, M=M, P_pred=P, P_filt=P_filt, K=K,
                      A8=A8, B8=B8, Q8=Q8, r_v=r_v, S8=S)


class SeaAnalyser:
    """The measured sea per axis: the row's residual moment E = I rate' + c rate + k angle - g a
    (gyro, AHRS, encoders), through a bank of band-pass filters (unit peak gain, damping 0.1) at
    log-spaced centre frequencies; exponential averages of each output's power and of the
    residual's own (0.2-6 rad/s band) power. :meth:`models` gives per axis (w0, std): the bank's
    strongest frequency, and the residual's rms on a grid of factor sqrt(2)."""

    def __init__(self, p: LqgParams, T: float, models: dict) -> None:
        from scipy import signal

        self.p = p
        self.T = T
        self.w = np.geomspace(p.adapt_w_min, p.adapt_w_max, p.adapt_n_w)
        self.rows = {}
        for axis, m in models.items():
            self.rows[axis] = (m['inertia'], m['damping'], m['stiffness'], m['gain'])
        coefs = []
        for wj in self.w:
            b, a = signal.bilinear([2 * 0.1 * wj, 0.0], [1.0, 2 * 0.1 * wj, wj * wj], fs=1.0 / T)
            coefs.append((b, a))
        self.b = np.array([c[0] for c in coefs])  # (n, 3)
        self.a = np.array([c[1] for c in coefs])
        # the broad band: a second-order band-pass 0.2-6 rad/s (high-pass x low-pass)
        bb, ab = signal.butter(2, [0.2, 6.0], btype='bandpass', analog=True)
        self.bb, self.ab = signal.bilinear(bb, ab, fs=1.0 / T)
        self.alpha = T / p.adapt_time
        self.reset()

    def reset(self) -> None:
        n = len(self.w)
        self.zi = {ax: np.zeros((2, n)) for ax in self.rows}
        self.zb = {ax: np.zeros(len(self.ab) - 1) for ax in self.rows}
        self.pw = {ax: np.zeros(n) for ax in self.rows}
        self.pb = {ax: 0.0 for ax in self.rows}
        self.prev: dict[str, float] | None = None
        self.n = 0

    def update(self, t: float, y_r: Array, y_p: Array) -> None:
        rates = {'roll': float(y_r[1]), 'pitch': float(y_p[1])}
        if self.prev is None:
            self.prev = rates
            return
        al = self.alpha
        for ax, y in (('roll', y_r), ('pitch', y_p)):
            inertia, damping, stiffness, gain = self.rows[ax]
            e = (inertia * (rates[ax] - self.prev[ax]) / self.T + damping * rates[ax] + stiffness * float(y[0])
                 - gain * float(y[2]))
            if not abs(e) < 1e9:  # an absurd sample (finite but out of any sea): not a sea estimate
                continue
            z = self.zi[ax]
            out = self.b[:, 0] * e + z[0]
            z[0] = self.b[:, 1] * e - self.a[:, 1] * out + z[1]
            z[1] = self.b[:, 2] * e - self.a[:, 2] * out
            self.pw[ax] += al * (out * out - self.pw[ax])
            zb = self.zb[ax]
            ob = self.bb[0] * e + zb[0]
            for i in range(len(zb)):
                zb[i] = self.bb[i + 1] * e - self.ab[i + 1] * ob + (zb[i + 1] if i + 1 < len(zb) else 0.0)
            self.pb[ax] += al * (ob * ob - self.pb[ax])
        self.prev = rates
        self.n += 1

    def models(self) -> dict[str, tuple[float, float]]:
        out = {}
        for ax in self.rows:
            j = int(np.argmax(self.pw[ax]))
            # a resonator process through the same-shaped band-pass keeps about half its variance
            std = self.p.adapt_std_gain * math.sqrt(max(2.0 * float(self.pw[ax][j]), 1e-12))
            q = 2.0 ** (round(2.0 * math.log2(std)) / 2.0)
            out[ax] = (float(self.w[j]), float(q))
        return out


def roll_model(p: LqgParams, veh) -> dict:
    """The roll row's inertia, damping and stiffness (the vehicle's, plus the wave loads' inertia)."""
    a, b = veh.lateral_matrices()
    return dict(inertia=a[1][1] + p.roll_added_inertia, damping=-veh.U0 * b[1][1], stiffness=veh.zG * veh.W)


def pitch_model(p: LqgParams, veh) -> dict:
    """The pitch model: the row's figures and, with ``pitch_heave``, the heave-pitch block's."""
    c, d = veh.vertical_matrices()
    u0 = veh.U0
    out = dict(inertia=c[1][1] + p.pitch_added_inertia, damping=-u0 * d[1][1], stiffness=veh.zG * veh.W)
    if p.pitch_heave:
        out['heave'] = (c[0][0] + p.heave_added_mass, c[0][1], u0 * d[0][0], u0 * d[0][1], u0 * d[1][0])
    return out


class LawCore:
    """What ``lqg`` and ``mpc`` share: the axis designs, the filters, the fin geometry, the
    limits and the servo reference (module docstring)."""

    def __init__(self, p: LqgParams, ctx: LawContext) -> None:
        self.p = p
        self.ctx = ctx
        veh, act, lift = ctx.vehicle, ctx.actuator, ctx.lift
        u0 = veh.U0
        if u0 <= 0.05:
            raise LawParamError(f'vehicle U0 = {u0}: allowed > 0.05 m/s (the lqg/mpc design needs the fins\' lift)')
        rows_c, rows_d = lift.moment_rows(u0)
        self.sc = np.sign(np.asarray(rows_c, dtype=float))
        self.sd = np.sign(np.asarray(rows_d, dtype=float))
        g_r, g_p = float(np.abs(rows_c).sum()), float(np.abs(rows_d).sum())
        self.g_r, self.g_p = g_r, g_p
        if not (g_r > 0.0 and g_p > 0.0) or abs(float(self.sc @ self.sd)) > 1e-9:
            raise LawParamError('lift rows: the lqg/mpc allocation needs four fins with orthogonal roll and pitch '
                                'patterns (sign(c) . sign(d) = 0)')
        self.sincos = lift.law == 'sincos'
        amax = act.angle_max
        self.amax = amax
        self.F = math.sin(amax) * math.cos(amax) if self.sincos else amax
        self.Ts = max(act.time_constant, 1e-3)
        self.band = self.Ts * act.rate_max
        self.rate_max = act.rate_max
        self.T = ctx.T
        # the cost follows the lift: at a lower speed the same rho asks less of the fins
        sched = min(1.0, (u0 / p.design_speed) ** 2)
        self._kw: dict[str, Any] = dict(servo_T=self.Ts, p=p, rate_max=act.rate_max, lift_max=self.F)
        self._models: dict[str, dict[str, Any]] = {'roll': dict(**roll_model(p, veh), gain=g_r, rho=p.rho_roll / sched, zeta=p.roll_dist_zeta),
                        'pitch': dict(**pitch_model(p, veh), gain=g_p, rho=p.rho_pitch / sched,
                                      zeta=p.pitch_dist_zeta)}
        self._cache: dict[tuple, AxisDesign] = {}
        self.default_dist = {'roll': (p.roll_dist_w0, p.roll_dist_std), 'pitch': (p.pitch_dist_w0, p.pitch_dist_std)}
        self.roll = self.design('roll', *self.default_dist['roll'])
        self.pitch = self.design('pitch', *self.default_dist['pitch'])
        self.analyser = SeaAnalyser(p, self.T, self._models) if p.adapt else None
        self.reset()

    def design(self, axis: str, w0: float, std: float, T: float | None = None) -> AxisDesign:
        """The axis' design for the disturbance model (w0, std) at period T (cached)."""
        T = self.T if T is None else T
        key = (axis, round(w0, 9), round(std, 9), T)
        d = self._cache.get(key)
        if d is None:
            m = dict(self._models[axis])
            zeta = m.pop('zeta')
            d = design_axis(**m, dist_w0=w0, dist_zeta=zeta, dist_std=std, T=T, **self._kw)
            self._cache[key] = d
        return d

    def reset(self) -> None:
        self.started = False
        self.t_last = -math.inf
        self.roll = self.design('roll', *self.default_dist['roll'])
        self.pitch = self.design('pitch', *self.default_dist['pitch'])
        self.dist = dict(self.default_dist)  # the disturbance models in use: axis -> (w0, std)
        self.version = 0  # counts the switches of design (the MPC rebuilds its QP on a change)
        self.t_switch = -math.inf
        if self.analyser is not None:
            self.analyser.reset()
        self.z = [np.zeros(self.roll.Phi.shape[0]), np.zeros(self.pitch.Phi.shape[0])]  # predicted (roll, pitch)
        self.xf = [z.copy() for z in self.z]
        self.ref = np.zeros(4)  # each fin's servo reference as the law's commands left it

    def f(self, alpha: Array) -> Array:
        return np.sin(alpha) * np.cos(alpha) if self.sincos else alpha

    def f_inv(self, f: Array) -> Array:
        return 0.5 * np.arcsin(np.clip(2.0 * f, -1.0, 1.0)) if self.sincos else f

    def check(self, x: Sample) -> Array:
        """The sample's fin angles; LawInputError for a non-finite or stale sample."""
        try:
            al = np.array([float(v) for v in x.fin_angle], dtype=float)
            vals = np.array([float(x.t), float(x.phi), float(x.theta), float(x.p), float(x.q)])
        except (TypeError, ValueError) as err:
            self.started = False
            raise LawInputError(f'sample not numeric: {err}') from err
        if al.shape != (4,) or not (np.all(np.isfinite(al)) and np.all(np.isfinite(vals))):
            self.started = False
            raise LawInputError(f'non-finite input (t, phi, theta, p, q, alpha) = {tuple(vals)}, {tuple(al)}')
        if self.started and not (0.0 < x.t - self.t_last <= self.p.stale_after):
            self.started = False
            raise LawInputError(f'stale sample: t = {x.t} after {self.t_last} (allowed within '
                                f'(0, {self.p.stale_after}] s)')
        return al

    def estimate(self, x: Sample, al: Array) -> tuple[Array, Array]:
        """The filtered states (roll, pitch) from the sample (the filters re-start on the first
        sample and after a fault: measured angle and rate, the rest zero)."""
        fm = self.f(al)
        y_r = np.array([x.phi, x.p, float(self.sc @ fm) / 4.0])
        y_p = np.array([x.theta, x.q, float(self.sd @ fm) / 4.0])
        if not self.started:
            for i, y in enumerate((y_r, y_p)):
                z = np.zeros(self.z[i].shape[0])
                z[0], z[1], z[2] = y
                self.z[i] = z
            self.ref = al.copy()
            self.started = True
        if self.analyser is not None:
            self._adapt(x, y_r, y_p)
        out = []
        for i, (dsg, y) in enumerate(((self.roll, y_r), (self.pitch, y_p))):
            z = self.z[i]
            xf = z + dsg.M @ (y - dsg.H @ z)
            if not np.all(np.abs(xf) < 1e6):  # an absurd sample drove the filter out: re-start it
                self.started = False
                raise LawInputError(f'filter state out of range after the sample (phi, theta, p, q) = '
                                    f'{(x.phi, x.theta, x.p, x.q)}; the filters re-start')
            self.xf[i] = xf
            out.append(xf)
        self.t_last = float(x.t)
        return out[0], out[1]

    def _adapt(self, x: Sample, y_r: Array, y_p: Array) -> None:
        an = self.analyser
        if an is None:
            return
        an.update(float(x.t), y_r, y_p)
        p = self.p
        if x.t < p.adapt_warmup or x.t - self.t_switch < p.adapt_period or an.n < 2:
            return
        new = an.models()
        if not p.adapt_pitch:
            new['pitch'] = self.default_dist['pitch']
        if new != self.dist:
            self.dist = new
            self.roll = self.design('roll', *new['roll'])
            self.pitch = self.design('pitch', *new['pitch'])
            self.version += 1
        self.t_switch = float(x.t)

    def mode_refs(self) -> tuple[float, float]:
        """The modes' references (lift units) of the fins' current references."""
        fr = self.f(self.ref)
        return float(self.sc @ fr) / 4.0, float(self.sd @ fr) / 4.0

    def apply(self, r_roll: float, r_pitch: float, al: Array, mode: ControlMode) -> tuple[Array, bool, float, float]:
        """Fin-rate commands that move the fins' references to the modes' targets (lift units)
        within the limits (roll priority, stops, the servo's linear band); predicts the filters
        with what was applied. Returns (commands, saturated, applied roll, applied pitch)."""
        F = self.F
        sat = False
        if not math.isfinite(r_roll) or not math.isfinite(r_pitch):
            r_roll, r_pitch, sat = 0.0, 0.0, True
        if mode is ControlMode.ROLL_ONLY:
            r_pitch = 0.0
        if abs(r_roll) > F:
            r_roll, sat = math.copysign(F, r_roll), True
        room = min(F - abs(r_roll), self.p.pitch_share * F)
        if abs(r_pitch) > room:
            r_pitch, sat = math.copysign(room, r_pitch), True
        target = self.f_inv(r_roll * self.sc + r_pitch * self.sd)
        lo = np.maximum(-self.amax, al - self.band)
        hi = np.minimum(self.amax, al + self.band)
        off = np.abs(self.ref - al) > 1.5 * self.band  # out of step (a fault, a held reference)
        self.ref[off] = al[off]
        new = np.clip(target, lo, hi)
        if np.any(np.abs(new - target) > 1e-12):
            sat = True
        r0_r, r0_p = self.mode_refs()
        cmd = (new - self.ref) / self.T
        self.ref = new
        r1_r, r1_p = self.mode_refs()
        for i, (dsg, r0, r1) in enumerate(((self.roll, r0_r, r1_r), (self.pitch, r0_p, r1_p))):
            v = (r1 - r0) / self.T
            self.z[i] = dsg.Phi @ self.xf[i] + dsg.Gr * r0 + dsg.Gv * v
        return cmd, sat, r1_r, r1_p


def _holder(obj: Any) -> Callable[[], Any]:
    return lambda: obj


class LqgLaw(Law):
    """Reference LQG: Kalman filter (attitude, rate, fin, wave disturbance, gyro bias, AHRS
    error) and LQR on the fin rate, per axis, roll priority, anti-windup at the limits."""

    name = 'lqg'
    Params = LqgParams
    inputs = frozenset()

    #: the most recent instance, as a call (a study reads its sea estimate after a run)
    last: Callable[[], LqgLaw] | None = None

    def __init__(self, params: LqgParams, context: LawContext) -> None:
        super().__init__(params, context)
        self.core = LawCore(params.validate(), context)
        LqgLaw.last = _holder(self)

    def reset(self) -> None:
        self.core.reset()

    def step(self, x: Sample) -> LawOutput:
        c = self.core
        al = c.check(x)
        xr, xp = c.estimate(x, al)
        rr, rp = c.mode_refs()
        vr = -float(c.roll.K[:-1] @ xr + c.roll.K[-1] * rr)
        vp = -float(c.pitch.K[:-1] @ xp + c.pitch.K[-1] * rp)
        cmd, sat, ar, ap = c.apply(rr + c.T * vr, rp + c.T * vp, al, x.mode)
        return LawOutput((float(cmd[0]), float(cmd[1]), float(cmd[2]), float(cmd[3])), float(xr[0]), float(xp[0]), float(xr[4]), float(xp[4]),
                         ar * c.g_r, ap * c.g_p, bool(sat))
