"""Realistic fin actuator: angle servo with first-order lag, rate limit, angle limit, and an
encoder that quantises the reported fin angle.

Pure numpy/Python, no rclpy. Beside ``auv_core.actuator`` (the ``IDEAL``/``LIMITED``
rate-driven modes of the seed bench), not a change to it.

Servo (per fin, MSS ``npsauv.m``: ``udot = (u_cmd - u) / T_actuator``, T = 0.1 s, with the
state saturated at +-20 deg; here also a rate limit):

    alpha_dot = clip((r - alpha) / T, -rate_max, +rate_max),   r = clip(cmd, +-angle_max)

The motion is integrated exactly, piece by piece: while |r - alpha| > T rate_max the fin
slews at rate_max, otherwise it follows the linear lag (for a held reference
r - alpha(t) = (r - alpha_1) e^{-(t - t_1)/T}; for a reference ramping at v,
r - alpha = vT + (e_1 - vT) e^{-(t - t_1)/T}). The fin never leaves [-angle_max, angle_max]:
r is inside, and the fin only ever moves towards r.

Commands (:meth:`FinServo.command_angle`, :meth:`FinServo.command_rate`):

- a finite angle command is clipped to +-angle_max (1e300 gives +angle_max);
- a rate command (the bench's ``FinRateCommand``) ramps the reference at omega_cmd over
  the control period Tc, stopping at +-angle_max (the reference cannot wind up beyond the
  stops); the fin rate stays continuous (see :class:`FinServo`);
- a non-finite entry (NaN, +inf, -inf) in either command HOLDS that fin's previous
  reference (the servo keeps its last valid set-point; for a rate command this is the
  zero-rate reading of ``auv_core.actuator.sanitize_rate_command``). Finite values of any
  size (1e300) are clipped.

Encoder (:class:`FinEncoder`): the reported angle is round(alpha / lsb) lsb,
lsb = span / 2^bits, so |reported - alpha| <= lsb / 2; the reported rate is the backward
difference of reported angles over the report period.

Values and sources: ``docs/explanation/realistic-vehicle.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_core.spec import derived, param
from auv_core.actuator import ActuatorParams
from auv_core.vehicle import check_named_fields
from auv_plant.errors import PlantInputError, PlantParamError

__all__ = [
    'FinEncoder',
    'FinEncoderParams',
    'FinServo',
    'FinServoParams',
    'lag_step_response',
    'servo_advance',
    'servo_ramp_advance',
]

N_FINS = 4
_DEG = math.pi / 180.0


@dataclass(frozen=True)
class FinServoParams:
    """Fin servo of the realistic vehicle (per fin; all four alike)."""

    # One place for each number: the servo's limits and lag are the plant actuator's
    # (ActuatorParams, used by the plant's SERVO mode).
    angle_max: float = derived(ActuatorParams, 'angle_max',
                               doc='fin angle stop +-angle_max (the reference is clipped to it)')
    time_constant: float = derived(ActuatorParams, 'time_constant')
    rate_max: float = derived(ActuatorParams, 'rate_max', doc='fin slew-rate limit')

    @staticmethod
    def of(actuator: ActuatorParams) -> FinServoParams:
        """The servo of a plant actuator's parameters (its angle_max, time_constant, rate_max)."""
        return FinServoParams(angle_max=actuator.angle_max, time_constant=actuator.time_constant,
                              rate_max=actuator.rate_max)

    def validate(self) -> FinServoParams:
        """Check every field; raise ``PlantParamError`` (one line) on the first bad one."""
        check_named_fields(self, error=PlantParamError)
        return self


def servo_advance(alpha: float, ref: float, h: float, T: float,
                  rate_max: float) -> tuple[float, float]:
    """Exact motion of one fin over h with the reference ``ref`` held.

    alpha_dot = clip((ref - alpha)/T, +-rate_max). Returns (alpha(h), alpha_dot(h^-)): the
    angle at the end and the rate just before the end (rad, rad/s).
    """
    e = ref - alpha
    band = T * rate_max
    if abs(e) > band:
        sgn = 1.0 if e > 0.0 else -1.0
        ts = (abs(e) - band) / rate_max  # time to enter the linear band
        if h <= ts:
            return alpha + sgn * rate_max * h, sgn * rate_max
        h = h - ts
        e = sgn * band
    e_end = e * math.exp(-h / T)
    return ref - e_end, e_end / T


def lag_step_response(alpha0: float, ref: float, t: ArrayLike, T: float,
                      rate_max: float) -> NDArray[np.float64]:
    """Analytic step response alpha(t) of the rate-limited first-order lag (t >= 0), the
    reference for the tests: a ramp at rate_max until |ref - alpha| = T rate_max, then
    exponential. With rate_max = inf it is ref + (alpha0 - ref) e^{-t/T}."""
    tt = np.asarray(t, dtype=float)
    e0 = ref - alpha0
    band = T * rate_max
    if not abs(e0) > band:
        return ref - e0 * np.exp(-tt / T)
    sgn = math.copysign(1.0, e0)
    ts = (abs(e0) - band) / rate_max
    ramp = alpha0 + sgn * rate_max * tt
    expo = ref - sgn * band * np.exp(-(tt - ts) / T)
    return np.where(tt <= ts, ramp, expo)


_V_MAX = 1.0e4  # rad/s: the largest reference speed used (the range in < 0.1 ms)


def servo_ramp_advance(alpha: float, ref: float, v: float, h: float, T: float,
                       rate_max: float, angle_max: float) -> tuple[float, float, float]:
    """Exact motion of one fin over h while its reference ramps at v (rad/s) and stops at
    the angle stop it reaches. Returns (alpha, alpha_dot, ref) at the end.

    Piecewise exact: with e = ref - alpha and band = T rate_max, the fin is linear
    (alpha_dot = e/T, so e(t) = vT + (e0 - vT) e^{-t/T}) while |e| <= band and slews
    (alpha_dot = +-rate_max, e linear) otherwise; the pieces end where the reference reaches
    a stop or e crosses the band.
    """
    band = T * rate_max
    t_left = h
    e = ref - alpha
    # The mode is decided once from the state, then switched only by the events below
    # (so rounding at a band crossing cannot make it flip back and forth).
    slew = abs(e) > band or (abs(e) == band and abs(v) > rate_max and v * e > 0.0)
    for _ in range(32):  # pieces: a stop hit, band entries and exits (<= 5 in practice)
        if t_left <= 0.0:
            break
        if v > 0.0:
            t_stop = (angle_max - ref) / v
        elif v < 0.0:
            t_stop = (-angle_max - ref) / v
        else:
            t_stop = math.inf
        tau = t_left if t_left <= t_stop else t_stop
        e = ref - alpha
        switch = False
        if slew:
            sg = 1.0 if e > 0.0 else -1.0
            de = v - sg * rate_max  # de/dt in the slew
            tb = (abs(e) - band) / abs(de) if de * sg < 0.0 else math.inf
            piece = tau if tau <= tb else tb
            alpha += sg * rate_max * piece
            ref += v * piece
            switch = piece < tau  # entered the band
        else:
            vT = v * T
            tx = math.inf
            if abs(vT) > band:  # the error grows towards vT and leaves the band
                s_ = 1.0 if v > 0.0 else -1.0
                ratio = (s_ * band - vT) / (e - vT)
                if 0.0 < ratio < 1.0:
                    tx = -T * math.log(ratio)
            piece = tau if tau <= tx else tx
            switch = piece < tau
            e_end = (1.0 if v > 0.0 else -1.0) * band if switch else (
                vT + (e - vT) * math.exp(-piece / T))
            ref += v * piece
            alpha = ref - e_end
        t_left -= piece
        if switch:
            slew = not slew
            continue
        if tau == t_stop:  # the reference is on the stop: it stays there
            ref = angle_max if v > 0.0 else -angle_max
            v = 0.0
            slew = abs(ref - alpha) > band
    if t_left > 0.0:  # not reached (the pieces above end every case); keeps the limits
        ref += v * t_left
        ref = max(-angle_max, min(angle_max, ref))
        step = rate_max * t_left
        alpha += max(-step, min(step, ref - alpha))
    ref = max(-angle_max, min(angle_max, ref))
    alpha = max(-angle_max, min(angle_max, alpha))
    w = (ref - alpha) / T
    w = rate_max if w > rate_max else (-rate_max if w < -rate_max else w)
    return alpha, w, ref


class FinServo:
    """Four fin servos. State: angle ``alpha`` (4,), rate ``omega`` (4,), reference ``ref``
    (4,) and its speed over the rest of the control period.

    Usage per control period Tc: ``command_rate(omega_cmd, Tc)`` (or
    ``command_angle(alpha_cmd)``), then ``advance(h)`` once per plant sub-step; each
    returns the state. Deterministic, no randomness.

    - ``command_angle``: the reference jumps to the clipped angle and is held (the
      zero-order hold of MSS ``npsauv.m``); the fin rate jumps with it.
    - ``command_rate``: the reference RAMPS at omega_cmd over the next Tc (then holds),
      stopping at the angle stop; the fin rate is continuous, and the fin acceleration is
      bounded by (|omega_cmd| + rate_max) / T, so the flapping term a2 omegadot [14] sees no
      impulse.
    """

    def __init__(self, params: FinServoParams, alpha0: ArrayLike | None = None) -> None:
        self.params = params.validate()
        a = np.zeros(N_FINS) if alpha0 is None else np.asarray(alpha0, dtype=float)
        if a.shape != (N_FINS,) or not np.all(np.abs(a) <= params.angle_max):
            raise PlantInputError(
                f'alpha0 = {alpha0!r}: must be {N_FINS} angles within +-angle_max')
        self.alpha = [float(x) for x in a]
        self.omega = [0.0] * N_FINS
        self.ref = list(self.alpha)
        self.ref_rate = [0.0] * N_FINS
        self._ramp_left = 0.0

    def _clip(self, x: float) -> float:
        m = self.params.angle_max
        return m if x > m else (-m if x < -m else x)

    def command_angle(self, alpha_cmd: ArrayLike) -> list[float]:
        """Set the references to the commanded angles (rad), clipped, and stop any ramp;
        a non-finite entry holds that fin's reference."""
        cmd = np.asarray(alpha_cmd, dtype=float).reshape(-1)
        if cmd.shape != (N_FINS,):
            raise PlantInputError(f'alpha_cmd has shape {cmd.shape}: must be ({N_FINS},)')
        for i, x in enumerate(cmd.tolist()):
            if math.isfinite(x):
                self.ref[i] = self._clip(x)
        self.ref_rate = [0.0] * N_FINS
        self._ramp_left = 0.0
        return list(self.ref)

    def command_rate(self, omega_cmd: ArrayLike, Tc: float) -> list[float]:
        """Ramp the references at omega_cmd (rad/s) for the next Tc (s); a non-finite entry
        holds that fin's reference (zero rate). Returns the reference rates used (clipped
        to +-1e4 rad/s, at which the reference crosses the range in 0.07 ms)."""
        if not (math.isfinite(Tc) and Tc > 0.0):
            raise PlantInputError(f'Tc = {Tc!r} s: must be finite and > 0')
        cmd = np.asarray(omega_cmd, dtype=float).reshape(-1)
        if cmd.shape != (N_FINS,):
            raise PlantInputError(f'omega_cmd has shape {cmd.shape}: must be ({N_FINS},)')
        rates = []
        for w in cmd.tolist():
            if not math.isfinite(w):
                w = 0.0
            rates.append(_V_MAX if w > _V_MAX else (-_V_MAX if w < -_V_MAX else w))
        self.ref_rate = rates
        self._ramp_left = float(Tc)
        return list(rates)

    def advance(self, h: float) -> tuple[list[float], list[float]]:
        """Integrate the four servos exactly over h (s). Returns (alpha, omega) at the end
        (rad, rad/s)."""
        if not (math.isfinite(h) and h > 0.0):
            raise PlantInputError(f'h = {h!r} s: must be finite and > 0')
        p = self.params
        pieces = [(min(h, self._ramp_left), True), (h - min(h, self._ramp_left), False)]
        for dur, ramping in pieces:
            if dur <= 0.0:
                continue
            for i in range(N_FINS):
                v = self.ref_rate[i] if ramping else 0.0
                if v == 0.0:
                    a, w = servo_advance(self.alpha[i], self.ref[i], dur, p.time_constant,
                                         p.rate_max)
                    r = self.ref[i]
                else:
                    a, w, r = servo_ramp_advance(self.alpha[i], self.ref[i], v, dur,
                                                 p.time_constant, p.rate_max, p.angle_max)
                self.alpha[i] = self._clip(a)
                self.omega[i] = w
                self.ref[i] = r
        self._ramp_left = max(0.0, self._ramp_left - h)
        if self._ramp_left <= 1e-9 * h:  # 0.01 - 10 x 0.001 leaves a rounding residue
            self._ramp_left = 0.0
            self.ref_rate = [0.0] * N_FINS
        return list(self.alpha), list(self.omega)


@dataclass(frozen=True)
class FinEncoderParams:
    """Absolute shaft encoder of each fin, for the reported fin state."""

    bits: int = param(
        12, unit='bit', low=1, high=32,
        doc='encoder resolution: counts per span are 2^bits',
        source='ASSUMPTION: 12 bit per turn (a common absolute magnetic encoder); no NPS '
               'AUV II figure')
    span: float = param(
        2.0 * math.pi, unit='rad', low=0.0, high=2.0 * math.pi, low_open=True,
        doc='shaft angle covered by the encoder code range',
        source='ASSUMPTION: the code range covers one full turn of the shaft')
    rate_source: str = param(
        'difference', choices=('difference', 'servo'),
        doc='the reported fin rate: difference (the backward difference of the reported angles, '
            'what an encoder alone gives: quantised and half a period late) or servo (the servo '
            'drive\'s own rate reading, taken as the true rate)',
        source='ASSUMPTION: an encoder without a rate output (difference)')
    rate_hz: float = param(
        100.0, unit='Hz', low=1.0, high=1000.0,
        doc='rate at which the fin state is reported',
        source='ASSUMPTION: the fin state is reported at the IMU/controller rate, 100 Hz')

    def validate(self) -> FinEncoderParams:
        """Check every field; raise ``PlantParamError`` (one line) on the first bad one."""
        check_named_fields(self, error=PlantParamError)
        return self

    @property
    def lsb(self) -> float:
        """One count (rad): span / 2^bits (0.0879 deg for 12 bit over a turn)."""
        return self.span / float(2 ** self.bits)


class FinEncoder:
    """Quantised fin angles and their backward-difference rate at the report period."""

    def __init__(self, params: FinEncoderParams) -> None:
        self.params = params.validate()
        self.period = 1.0 / params.rate_hz
        self._prev: NDArray[np.float64] | None = None

    def quantise(self, alpha: ArrayLike) -> NDArray[np.float64]:
        """round(alpha / lsb) lsb, element-wise (|error| <= lsb / 2)."""
        a = np.asarray(alpha, dtype=float)
        if not np.all(np.isfinite(a)):
            raise PlantInputError(f'alpha = {alpha!r}: must be finite')
        lsb = self.params.lsb
        return np.round(a / lsb) * lsb

    def report(self, alpha: ArrayLike, omega: ArrayLike | None = None
               ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(quantised angles, rate) of one report; the rate is (q - q_prev) / period, zero
        at the first report, or with ``rate_source = servo`` the true rate ``omega``."""
        q = self.quantise(alpha)
        if self.params.rate_source == 'servo' and omega is not None:
            self._prev = q
            return q, np.asarray(omega, dtype=float).copy()
        rate = np.zeros_like(q) if self._prev is None else (q - self._prev) / self.period
        self._prev = q
        return q, rate
