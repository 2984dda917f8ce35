"""The wave-free stabiliser: disturbance-observer sliding-mode control of roll and pitch.

Pure Python (no rclpy). It reads only what the realistic vehicle's drivers publish: the
AHRS attitude and gyro rates (``/auv/imu``) and the encoder fin angles
(``/auv/fins/state``); no wave wrench, no water-relative velocity. It commands fin rates
(``FinRateCommand``) that move each fin's servo reference to the allocated angle.

Model (per axis, decoupled; docs/explanation/observer_smc.md, the plant's rows [2], [3]):

    roll:  I_r p_dot = U0 b22 p - zG W cos(theta) sin(phi) + K_fin(alpha) + D_K
    pitch: I_p q_dot = U0 d22 q - zG W sin(theta)          + M_fin(alpha) + D_M

with I_r = a22, I_p = c22 (the mass-matrix diagonal), K_fin, M_fin the fins' steady lift
at U0 (``auv_core.fin_lift``, rows c, d: K = c . f(alpha), M = d . f(alpha),
f = sin(alpha) cos(alpha)), and D_K, D_M the lumped disturbance: the waves plus every
coupling the rows leave out (sway, yaw, heave, the seed's flapping terms, model error).

1. **Extended-state observer** (per axis, on the gyro rate; forward Euler at T):
       e = p_m - p_hat
       p_hat += T [(U0 b22 p_hat - zG W cos(theta_m) sin(phi_m) + K_fin + D_hat) / I_r + 2 w_o e]
       D_hat += T I_r w_o^2 e
   Error dynamics: a double pole at -w_o (``observer_bandwidth``); D_hat follows D with
   w_o^2/(s + w_o)^2 (a lag of about 2/w_o at wave frequencies: 9.5 deg at 1 rad/s for
   w_o = 12 rad/s; tested). K_fin is computed from the MEASURED fin angles, so the
   observer sees what the fins really do: no wind-up at the angle and rate limits.
2. **High-pass** (``attitude_highpass``, first order) of the measured attitude and of D_hat:
   the AHRS error is slow (a Gauss-Markov process of about 10 s, 0.3 deg RMS, larger than
   the wave-induced roll); regulating the measured attitude to zero would write that error
   onto the true attitude. The stabiliser acts in the wave band only.
3. **Sliding surface and control** (the sliding-mode structure of the seed, with the
   observer in place of the wave feedforward and of the model inversion):
       s = p_m + lambda phi_hp
       K_des = -D_hp - I_r (lambda p_m + k s + eta sat(s / eps))
   giving s_dot = -k s - eta sat(s/eps) + (D - D_hat)/I_r on the linear model. The
   vehicle's own damping and restoring moments are kept, not cancelled.
4. **Allocation with roll priority** within the angle limit: the pure-roll fin pattern
   f_i = a sign(c_i) and the pure-pitch pattern f_i = b sign(d_i) (the fins' left-right and
   fore-aft symmetry makes them orthogonal); |a| <= F = f(angle_max), then
   |b| <= F - |a| (pitch gets what roll leaves). alpha_i = asin(2 f_i) / 2.
5. **Servo reference within the rate limit**: the reference is kept within the servo's
   linear band T_s rate_max of the measured fin angle (the servo then never slews: no
   rate-limit wind-up) and within the stops, optionally led by ``servo_lead`` x T_s of its
   own rate (inverting part of the servo lag); the command is the rate that moves the
   servo's reference there in one period, (alpha_ref - r_hat)/T, r_hat the reference the
   previous command left (re-synchronised to the measured angle if it is off by more than
   the band, e.g. after a fault).

Gains scale with speed through the lift rows (U0^2) and the hydrodynamic damping (U0).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from auv_core.jit import COMPILED
from auv_core.spec import check_fields, param
from auv_core.actuator import ActuatorParams
from auv_core.fin_lift import FinLiftParams
from auv_core.fins import FinParams
from auv_core.vehicle import VehicleParams

from . import observer_jit
from .controller import ControllerOutput
from .params import ControllerInputError, ControllerParamError, ControllerParams, ControlMode

__all__ = ['ObserverSmcController', 'ObserverSmcParams', 'EsoAxis']


@dataclass(frozen=True, kw_only=True)
class ObserverSmcParams:
    """Gains of the wave-free law (choices of this bench; docs/explanation/observer_smc.md)."""

    observer_bandwidth: float = param(6.0, unit='rad/s', low=0.0, high=50.0, low_open=True,
                                      doc='extended-state observer bandwidth w_o of the roll axis (multiple pole)',
                                      source='design: tuned on the realistic preset, 60 s, seed 1 '
                                             '(docs/explanation/observer_smc.md); order 2: 4 -> 67 / 95 %, 6 -> 83 / 97 %, '
                                             '10 -> 94 % (90 deg) roll at 135 / 45 deg')
    observer_order: int = param(2, low=1, high=2, doc='extended-state observer order: 1 (disturbance) or 2 '
                                '(disturbance and its rate: no lag in the wave band, more noise)',
                                source='design: order 2 at 6 rad/s gives 94 / 73 % roll / pitch at 90 deg '
                                       'against order 1 at 12 rad/s 92 / 70 % (realistic preset, 60 s, seed 1)')
    observer_bandwidth_pitch: float = param(6.0, unit='rad/s', low=0.0, high=50.0, low_open=True,
                                            doc='extended-state observer bandwidth of the pitch axis',
                                            source='design: tuned as the roll axis (order 2: 4 -> 39 %, 6 -> 45 % '
                                                   'pitch at 135 deg; 6 -> 73 %, 10 -> 66 % at 90 deg)')
    attitude_crossover: float = param(0.01, unit='rad/s', low=0.0, high=10.0, low_open=True,
                                      doc='crossover of the complementary filter: the AHRS attitude below it, '
                                          'the integrated gyro rates above',
                                      source='design: the AHRS error (0.3 deg, 10 s) is as large as the wave '
                                             'roll in the wave band, the gyro (0.01 deg/s/sqrt(Hz)) is not; '
                                             '0.2 -> -37 %, 0.05 -> 68 %, 0.01 -> 75 % roll at 90 deg')
    attitude_highpass: float = param(0.5, unit='rad/s', low=0.0, high=5.0,
                                     doc='corner of the high-pass on the attitude and the disturbance estimate '
                                         '(0: none)',
                                     source='design: roll variance over t = 50-200 s at 90 deg, 5 m, seed 1 '
                                            '(OFF 0.0127 deg^2): 0.1 -> 0.0032, 0.3 -> 0.0012, 0.5 -> 0.0007, '
                                            '1.0 -> 0.0006 deg^2; below the roll natural frequency 0.88 rad/s')
    disturbance_highpass: float = param(0.5, unit='rad/s', low=0.0, high=5.0,
                                        doc='corner of the high-pass on the disturbance estimates (0: none)',
                                        source='design: 0.1 leaves the slow sensor errors in the estimate '
                                               '(135 deg, 5 m: roll worse than OFF)')
    pitch_share: float = param(0.7, low=0.0, high=1.0,
                               doc='largest fraction of the fin lift the pitch demand may use (roll has '
                                   'priority within the rest)',
                               source='design: 135 deg, 5 m, t = 50-200 s: 1.0 -> roll 82 %, 0.7 -> 80-87 %, '
                                      '0.5 -> 83-89 % with the pitch unchanged (authority-bound there)')
    lambda_roll: float = param(0.1, unit='1/s', low=0.0, high=100.0, doc='sliding-surface slope, roll',
                               source='design: the attitude path carries the AHRS error; 200 s, seeds 1-2: '
                                      '1.0 -> 92 / 12-27 %, 0.3 -> 48-54 %, 0.1 -> 95 / 56-60 % roll at '
                                      '90 deg 5 m / 135 deg 10 m')
    k_roll: float = param(1.0, unit='1/s', low=0.0, high=100.0, doc='linear reaching rate, roll', source='design')
    eta_roll: float = param(0.002, unit='rad/s^2', low=0.0, high=10.0, doc='switching gain, roll',
                            source='design: about the observer residual')
    lambda_pitch: float = param(0.1, unit='1/s', low=0.0, high=100.0, doc='sliding-surface slope, pitch',
                                source='design: as lambda_roll')
    k_pitch: float = param(0.3, unit='1/s', low=0.0, high=100.0, doc='linear reaching rate, pitch',
                           source='design: 1.0 -> 18-43 %, 0.3 -> 42-52 % pitch at 90 deg, 5 m (seeds 1-2)')
    eta_pitch: float = param(0.002, unit='rad/s^2', low=0.0, high=10.0, doc='switching gain, pitch',
                             source='design')
    boundary: float = param(0.01, unit='rad/s', low=0.0, high=10.0, low_open=True,
                            doc='boundary layer eps of sat(s/eps)', source='design: above the gyro noise')
    design_speed: float = param(1.832, unit='m/s', low=0.0, high=10.0, low_open=True,
                                doc='speed the gains are designed at: below it the demanded moments scale '
                                    'with (U0 / design_speed)^2, the fins\' lift, so the fin motion per unit '
                                    'disturbance stays that of the design speed',
                                source='design: at 0.5 m/s the unscheduled loop is unstable '
                                       '(linear_analysis: a pole at z = -7, the flapping reaction 20x the lift)')
    servo_lead: float = param(0.0, low=0.0, high=1.0,
                              doc='fraction of the servo time constant the reference leads by (0: none)',
                              source='design')
    demand_lowpass: float = param(10.0, unit='rad/s', low=0.0, high=1000.0,
                                  doc='corner of a second-order (critically damped) low-pass on the demanded '
                                      'moments, against the gyro noise the observer passes to the fins (0: none)',
                                  source='issue 25 (docs/explanation/reference_laws.md 4), realistic preset, 100 s, seed 1, '
                                         'roll / pitch % and fin-rate rms: 5 m 90 deg: 0 -> 94.2 / 54.8, 37.0 deg/s; '
                                         '10 -> 95.5 / 57.7, 22.7; 7 -> 94.7 / 56.2, 20.9; 5 -> 91.8 / 49.6, 19.7; '
                                         '10 m 135 deg: 0 -> 40.9 / 65.5, 40.1; 10 -> 41.9 / 77.3, 22.8')
    # the controller's model against the plant's (robustness studies; 1: the plant's own)
    model_inertia_scale: float = param(1.0, low=0.1, high=10.0, doc='factor on the model inertias I_r, I_p',
                                       source='1: the plant\'s a22, c22')
    model_restoring_scale: float = param(1.0, low=0.0, high=10.0, doc='factor on the model restoring zG W',
                                         source='1: the plant\'s zG W')
    model_damping_scale: float = param(1.0, low=0.0, high=10.0, doc='factor on the model damping U0 b22, U0 d22',
                                       source='1: the plant\'s')

    def validate(self) -> ObserverSmcParams:
        check_fields(self, error=ControllerParamError)
        return self


class EsoAxis:
    """One axis of the extended-state observer: the rate and the lumped disturbance (order
    1), or also the disturbance's rate (order 2, a generalised PI observer).

    Order 1: l1 = 2 w_o, l2 = w_o^2, D_hat/D = w_o^2/(s + w_o)^2.
    Order 2: l1 = 3 w_o, l2 = 3 w_o^2, l3 = w_o^3, D_hat/D = (3 w_o^2 s + w_o^3)/(s + w_o)^3:
    nearly no lag in the wave band (0.2 deg at 1 rad/s for w_o = 12 rad/s against 9.5 deg
    of order 1), for more noise.
    """

    def __init__(self, inertia: float, damping: float, bandwidth: float, T: float, order: int = 1) -> None:
        self.inertia = inertia
        self.damping = damping  # U0 b22 (roll) or U0 d22 (pitch), N m s
        self.order = order
        if order == 1:
            self.l1, self.l2, self.l3 = 2.0 * bandwidth, bandwidth * bandwidth, 0.0
        else:
            self.l1, self.l2, self.l3 = 3.0 * bandwidth, 3.0 * bandwidth ** 2, bandwidth ** 3
        self.T = T
        self.rate = 0.0
        self.d = 0.0
        self.d_rate = 0.0

    def reset(self, rate: float) -> None:
        self.rate = rate
        self.d = 0.0
        self.d_rate = 0.0

    def update(self, rate_m: float, restoring: float, fin_moment: float) -> float:
        """One step with the measured rate, the restoring moment -zG W ... and the fins'
        moment (N m); returns the disturbance estimate (N m)."""
        e = rate_m - self.rate
        acc = (self.damping * self.rate + restoring + fin_moment + self.d) / self.inertia
        self.rate += self.T * (acc + self.l1 * e)
        self.d += self.T * (self.d_rate + self.inertia * self.l2 * e)
        if self.order == 2:
            self.d_rate += self.T * self.inertia * self.l3 * e
        return self.d


class _Complementary:
    """First-order complementary filter: x = a (x_prev + T rate) + (1 - a) x_m, a = 1/(1 + w_c T):
    the measured angle x_m below w_c, the integrated rate above."""

    def __init__(self, crossover: float, T: float) -> None:
        self.a = 1.0 / (1.0 + crossover * T)
        self.T = T
        self.x = 0.0

    def reset(self, x: float) -> None:
        self.x = x

    def __call__(self, x_m: float, rate: float) -> float:
        self.x = self.a * (self.x + self.T * rate) + (1.0 - self.a) * x_m
        return self.x


class _HighPass:
    """First-order high-pass y' = -w y + x' (backward Euler: y = a (y_prev + x - x_prev))."""

    def __init__(self, corner: float, T: float) -> None:
        self.a = 1.0 / (1.0 + corner * T)
        self.on = corner > 0.0
        self.x = 0.0
        self.y = 0.0

    def reset(self, x: float) -> None:
        self.x, self.y = x, 0.0

    def __call__(self, x: float) -> float:
        if not self.on:
            return x
        self.y = self.a * (self.y + x - self.x)
        self.x = x
        return self.y


def _sat(x: float) -> float:
    return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)


class ObserverSmcController:
    """The wave-free law (module docstring); ``step`` has the signature of
    ``IntegratedController.step`` and returns a ``ControllerOutput`` (s1, s2 = the sliding
    surfaces; eps1, eps2 = the disturbance estimates D_hat (N m); M_roll_des, M_pitch_des =
    the allocated moments; saturated = the allocation clipped a demand)."""

    def __init__(self, params: ControllerParams, vehicle: VehicleParams, actuator: ActuatorParams,
                 law: ObserverSmcParams | None = None, lift: FinLiftParams | None = None,
                 fins: FinParams | None = None, *, compiled: bool = COMPILED) -> None:
        # compiled: ``step`` runs the kernel ``observer_jit.step`` (bit-identical to the
        # plain-float path below, tests/unit/test_observer_jit.py); False: the reference
        self.compiled = bool(compiled)
        self.params = params.validate()
        self.law = (law or ObserverSmcParams()).validate()
        self.vehicle = vehicle.validate()
        self.actuator = actuator.validate()
        self.lift = (lift or FinLiftParams.seed_fins()).validate()
        a, b = vehicle.lateral_matrices()
        c, d = vehicle.vertical_matrices()
        u0 = vehicle.U0
        T = params.T
        lw = self.law
        self.I_r = lw.model_inertia_scale * a[1][1]
        self.I_p = lw.model_inertia_scale * c[1][1]
        self.zgw = lw.model_restoring_scale * vehicle.zG * vehicle.W
        damp = lw.model_damping_scale * u0
        self.eso_r = EsoAxis(self.I_r, damp * b[1][1], lw.observer_bandwidth, T, lw.observer_order)
        self.eso_p = EsoAxis(self.I_p, damp * d[1][1], lw.observer_bandwidth_pitch, T, lw.observer_order)
        self.hp = [_HighPass(lw.attitude_highpass, T), _HighPass(lw.attitude_highpass, T),
                   _HighPass(lw.disturbance_highpass, T), _HighPass(lw.disturbance_highpass, T)]  # phi, theta, D_K, D_M
        self.cf = [_Complementary(lw.attitude_crossover, T) for _ in range(2)]  # phi, theta
        rows_c, rows_d = self.lift.moment_rows(u0)
        self.c = [float(x) for x in rows_c]
        self.d = [float(x) for x in rows_d]
        self.sum_c = sum(abs(x) for x in self.c)
        self.sum_d = sum(abs(x) for x in self.d)
        self.sign_c = [math.copysign(1.0, x) for x in self.c]
        self.sign_d = [math.copysign(1.0, x) for x in self.d]
        amax = actuator.angle_max
        self.F = math.sin(amax) * math.cos(amax) if self.lift.law == 'sincos' else amax
        self.amax = amax
        self.band = actuator.time_constant * actuator.rate_max
        self.Ts = actuator.time_constant
        self.T = T
        self.schedule = min(1.0, (u0 / self.law.design_speed) ** 2)
        # the seed's flapping terms [14] of each fin, s_i (a1 w|w| + a2 w_dot) cos(alpha), as
        # K = y Fz, M = -x Fz: per fin (y s a1, y s a2, -x s a1, -x s a2)
        fp = fins or FinParams()
        pos, sign = fp.positions.tolist(), fp.mounting_sign.tolist()
        self.flap = [(pos[i][1] * sign[i] * fp.a1, pos[i][1] * sign[i] * fp.a2,
                      -pos[i][0] * sign[i] * fp.a1, -pos[i][0] * sign[i] * fp.a2) for i in range(4)]
        if self.compiled:  # constants, state and output arrays of observer_jit.step
            self.kernel_args = (np.zeros(observer_jit.N_STATE), observer_jit.pack_constants(self),
                                np.zeros(observer_jit.N_OUT))
        self.reset()

    def reset(self) -> None:
        """Back to the state before the first step (observer, filters, reference)."""
        self._started = False
        self.ref = [0.0] * 4
        self.ref_rate = [0.0] * 4  # the rate commanded last period (the servo reference's ramp)
        self.alpha_des_prev = [0.0] * 4
        self.lp = [0.0, 0.0, 0.0, 0.0]  # the demand low-pass: (K stage 1, K stage 2, M stage 1, M stage 2)
        if self.compiled:
            self.kernel_args[0][:] = 0.0

    def _f(self, alpha: float) -> float:
        return math.sin(alpha) * math.cos(alpha) if self.lift.law == 'sincos' else alpha

    def _f_inv(self, f: float) -> float:
        return 0.5 * math.asin(2.0 * f) if self.lift.law == 'sincos' else f

    def step(self, t: float, phi: float, theta: float, p: float, q: float, r: float,
             alpha: Sequence[float] | None = None, omega: Sequence[float] | None = None,
             wave_wrench: Sequence[float] | None = None, **_unused: float | None) -> ControllerOutput:
        """One control period from the measured attitude, rates and fin angles; the wave
        wrench and the velocities are not read (the law has no wave knowledge)."""
        if alpha is None:
            raise ControllerInputError('alpha: the observer law needs the measured fin angles')
        if self.compiled:
            return self._step_compiled(phi, theta, p, q, r, alpha, omega)
        al = [float(x) for x in alpha]
        values = (phi, theta, p, q, *al)
        if not all(-math.inf < v < math.inf for v in values):
            raise ControllerInputError(f'non-finite input (phi, theta, p, q, alpha) = {values!r}')
        if not self._started:
            self.eso_r.reset(p)
            self.eso_p.reset(q)
            self.cf[0].reset(phi)
            self.cf[1].reset(theta)
            for h, x in zip(self.hp, (phi, theta, 0.0, 0.0)):
                h.reset(x)
            self.ref = list(al)
            self.alpha_des_prev = list(al)
            self._started = True
        # 0. the attitude: the AHRS below the crossover, the integrated gyro (Euler rates) above
        sph, cph, tth = math.sin(phi), math.cos(phi), math.tan(theta)
        phi = self.cf[0](phi, p + tth * (q * sph + r * cph))
        theta = self.cf[1](theta, q * cph - r * sph)
        # 1. the fins' moments: the lift of the measured angles, and the flapping terms [14] of
        #    the servo's motion as the commanded reference drives it (w = (r - alpha)/T_s,
        #    w_dot = (r_rate - w)/T_s in the servo's linear band); the observer
        f_meas = [self._f(a) for a in al]
        k_fin = sum(ci * fi for ci, fi in zip(self.c, f_meas))
        m_fin = sum(di * fi for di, fi in zip(self.d, f_meas))
        for i in range(4):
            w_i = (self.ref[i] - al[i]) / self.Ts
            wd_i = (self.ref_rate[i] - w_i) / self.Ts
            ka1, ka2, ma1, ma2 = self.flap[i]
            ca = math.cos(al[i])
            k_fin += (ka1 * w_i * abs(w_i) + ka2 * wd_i) * ca
            m_fin += (ma1 * w_i * abs(w_i) + ma2 * wd_i) * ca
        cth = math.cos(theta)
        d_k = self.eso_r.update(p, -self.zgw * cth * math.sin(phi), k_fin)
        d_m = self.eso_p.update(q, -self.zgw * math.sin(theta), m_fin)
        # 2. the wave band only
        hp_phi, hp_theta, hp_dk, hp_dm = self.hp
        phi_h, theta_h = hp_phi(phi), hp_theta(theta)
        d_kh, d_mh = hp_dk(d_k), hp_dm(d_m)
        # 3. sliding surfaces and demanded moments
        lw = self.law
        mode = self.params.mode
        p_f, q_f = self.eso_r.rate, self.eso_p.rate  # the observer's rates: the gyro noise filtered
        s1 = p_f + lw.lambda_roll * phi_h
        s2 = q_f + lw.lambda_pitch * theta_h
        k_des = -d_kh - self.I_r * (lw.lambda_roll * p_f + lw.k_roll * s1 + lw.eta_roll * _sat(s1 / lw.boundary))
        m_des = -d_mh - self.I_p * (lw.lambda_pitch * q_f + lw.k_pitch * s2 + lw.eta_pitch * _sat(s2 / lw.boundary))
        k_des *= self.schedule
        m_des *= self.schedule
        if lw.demand_lowpass > 0.0:  # two first-order stages (backward Euler), unit DC gain
            a = 1.0 / (1.0 + lw.demand_lowpass * self.T)
            lp = self.lp
            lp[0] = a * lp[0] + (1.0 - a) * k_des
            lp[1] = a * lp[1] + (1.0 - a) * lp[0]
            lp[2] = a * lp[2] + (1.0 - a) * m_des
            lp[3] = a * lp[3] + (1.0 - a) * lp[2]
            k_des, m_des = lp[1], lp[3]
        if mode is ControlMode.OFF:
            k_des = m_des = 0.0
        elif mode is ControlMode.ROLL_ONLY:
            m_des = 0.0
        # 4. allocation, roll first
        F = self.F
        a_roll = k_des / self.sum_c
        saturated = False
        if abs(a_roll) > F:
            a_roll, saturated = math.copysign(F, a_roll), True
        b_pitch = m_des / self.sum_d
        room = min(F - abs(a_roll), lw.pitch_share * F)
        if abs(b_pitch) > room:
            b_pitch, saturated = math.copysign(room, b_pitch), True
        k_alloc = a_roll * self.sum_c
        m_alloc = b_pitch * self.sum_d
        alpha_des = [self._f_inv(a_roll * sc + b_pitch * sd) for sc, sd in zip(self.sign_c, self.sign_d)]
        if mode is ControlMode.OFF:
            alpha_des = [0.0] * 4
        # 5. the servo reference: led, within the stops and the linear band of the measured angle
        lead = lw.servo_lead * self.Ts / self.T
        band, amax = self.band, self.amax
        cmd = []
        for i in range(4):
            ref = alpha_des[i] + lead * (alpha_des[i] - self.alpha_des_prev[i])
            lo, hi = max(-amax, al[i] - band), min(amax, al[i] + band)
            ref = lo if ref < lo else (hi if ref > hi else ref)
            if abs(self.ref[i] - al[i]) > 1.5 * band:  # out of step (a fault, a held reference)
                self.ref[i] = al[i]
            cmd.append((ref - self.ref[i]) / self.T)
            self.ref[i] = ref
        self.ref_rate = cmd
        self.alpha_des_prev = alpha_des
        om = list(omega) if omega is not None else [0.0] * 4
        omegadot = tuple((c - w) / self.T for c, w in zip(cmd, om))
        return ControllerOutput(tuple(cmd), omegadot, s1, s2, d_k, d_m, k_alloc, m_alloc,  # type: ignore[arg-type]
                                saturated, False, False)

    def _step_compiled(self, phi, theta, p, q, r, alpha, omega) -> ControllerOutput:  # type: ignore[no-untyped-def]
        """``step`` through ``observer_jit.step`` (same checks, same message)."""
        a0, a1, a2, a3 = (float(x) for x in alpha)
        w0, w1, w2, w3 = (0.0, 0.0, 0.0, 0.0) if omega is None else (float(x) for x in omega)
        cs, kc, out = self.kernel_args
        if observer_jit.step(cs, kc, out, float(phi), float(theta), float(p), float(q), float(r),
                             a0, a1, a2, a3, w0, w1, w2, w3):
            values = (phi, theta, p, q, a0, a1, a2, a3)
            raise ControllerInputError(f'non-finite input (phi, theta, p, q, alpha) = {values!r}')
        o = out.tolist()
        return ControllerOutput((o[0], o[1], o[2], o[3]), (o[4], o[5], o[6], o[7]), o[8], o[9], o[10],
                                o[11], o[12], o[13], o[14] != 0.0, False, False)
