"""Steady lift of the four horizontal fins at forward speed, and the fins' moment authority.

Pure numpy, no rclpy. Fin numbering, positions and signs as ``auv_core.fins`` and
``auv_stab_msgs/msg/FinRateCommand.msg``: fin 1 stern starboard, 2 bow starboard, 3 bow
port, 4 stern port; s = (+1, +1, -1, -1): a positive angle on fins 1, 2 pushes the fin
down (+z FRD), on fins 3, 4 up. Per fin i at (x_i, y_i, 0):

    Fz_i = s_i q_i f(alpha_i),   q_i = (rho/2) U^2 (S C_La)_i
    f = sin(alpha) cos(alpha)   (law 'sincos', the form of ``fins.fin_wrench``)
      = alpha                   (law 'linear', the textbook (rho/2) U^2 S C_La alpha)
    Z = sum Fz_i,   K = sum y_i Fz_i,   M = -sum x_i Fz_i

Two published parameter sets (:class:`FinLiftParams` factories):

- :meth:`FinLiftParams.seed_fins` (the default): the seed's fins (Table I: chord 0.5 m,
  span 0.25 m, S = 0.125 m^2) with the Whicker & Fehlner (1958) lift slope 0.732 /rad, at
  the seed's arms L_f = 2 m, l_f = 0.625 m. Identical to ``fins.fin_wrench`` with
  ``steady_lift=True`` and no flapping (tested).
- :meth:`FinLiftParams.npsauv_mss`: the NPS AUV II planes of MSS ``npsauv.m`` (Healey &
  Lienard 1993). Z = (rho/2) L^2 u^2 (Zds delta_s + Zdb2 (delta_bp + delta_bs)), so a stern
  fin (half of the stern-plane pair, ASSUMPTION: equal split) has S C_La = L^2 |Zds| / 2
  = 1.025 m^2 and a bow fin L^2 |Zdb2| = 0.365 m^2; the arms follow from the moment
  coefficients, x = -L M'/Z': stern -2.977 m, bow +1.427 m. The lateral arm is not in
  the model (Kdb2 = 0); ASSUMPTION: the seed's l_f = 0.625 m.

:func:`fin_authority` gives the largest roll and pitch moments the four fins can make with
|alpha_i| <= angle_max at a speed: alone (the other moment free) and pure (the other moment
zero). Values and sources: ``docs/explanation/realistic-vehicle.md``.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_core.errors import CoreInputError, CoreParamError
from auv_core.spec import Spec, check_value, format_value, param
from auv_core.vehicle import check_named_fields

__all__ = [
    'FinAuthority',
    'FinLiftParams',
    'fin_authority',
    'lift_forces',
    'lift_wrench',
]

MOUNTING_SIGN = (1.0, 1.0, -1.0, -1.0)
_DEG = math.pi / 180.0
_LAWS = ('sincos', 'linear')
_ANGLE_MAX_SPEC = Spec(
    unit='rad',
    low=0.0,
    high=0.25 * math.pi,
    low_open=True,
    doc='fin angle limit of the authority bound (f(alpha) increasing up to 45 deg)',
)

# Whicker & Fehlner (1958) lift slope of the seed fin, AR = e^2 / S = 0.5:
_AR_SEED = 0.25**2 / (0.5 * 0.25)
_CLA_SEED = 1.8 * math.pi * _AR_SEED / (1.8 + math.sqrt(_AR_SEED**2 + 4.0))
_SCLA_SEED = 0.5 * 0.25 * _CLA_SEED
# MSS npsauv.m (Healey & Lienard 1993): L, Zds, Zdb2, Mds, Mdb2.
_L, _ZDS, _ZDB2, _MDS, _MDB2 = 5.3, -7.3e-2, -1.3e-2, -4.1e-2, 3.5e-3


@dataclass(frozen=True)
class FinLiftParams:
    """Per-fin lift gain S C_La (m^2/rad) and position (m, FRD) of fins 1..4."""

    lift_area: tuple[float, float, float, float] = param(
        (_SCLA_SEED,) * 4,
        unit='m^2/rad',
        low=0.0,
        high=10.0,
        doc='lift gain S C_La of fins 1..4 (fin area times lift slope)',
        source='S C_La: seed Table I fin (S = 0.125 m^2) x Whicker & Fehlner 1958 '
        '(0.732 /rad); npsauv_mss(): MSS npsauv.m Zds/2, Zdb2',
    )
    x: tuple[float, float, float, float] = param(
        (-2.0, 2.0, 2.0, -2.0),
        unit='m',
        low=-4.0,
        high=4.0,
        doc='fin centre of pressure x of fins 1..4 (FRD, forward)',
        source="seed Table I L_f = 2 m; npsauv_mss(): x = -L M'/Z' from MSS npsauv.m "
        '(-2.977 m, aft of the 2.65 m tail: the centre of pressure of the '
        'coefficients, hull interference included)',
    )
    y: tuple[float, float, float, float] = param(
        (0.625, 0.625, -0.625, -0.625),
        unit='m',
        low=-3.0,
        high=3.0,
        doc='fin centre of pressure y of fins 1..4 (FRD, starboard)',
        source='seed Table I l_f = 0.625 m (npsauv_mss(): ASSUMPTION, not in MSS)',
    )
    rho: float = param(
        1025.0,
        unit='kg/m^3',
        low=900.0,
        high=1100.0,
        doc='sea-water density',
        source='nps-auv-ii.md: rho = 1025 kg/m^3 (MSS npsauv.m)',
    )
    law: str = param(
        'sincos',
        choices=_LAWS,
        doc="lift law f(alpha): 'sincos' (sin cos, as fins.fin_wrench) or 'linear' (alpha)",
        source='seed fins.fin_wrench (sincos); textbook linear lift',
    )

    def validate(self) -> FinLiftParams:
        """Check every field; raise ``CoreParamError`` (one line) on the first bad one."""
        for name in ('lift_area', 'x', 'y'):
            v = getattr(self, name)
            if not (isinstance(v, tuple) and len(v) == 4):
                raise CoreParamError(
                    f'FinLiftParams.{name} = {format_value(v)}: allowed a tuple of 4 numbers (fins 1..4)'
                )
        check_named_fields(self)
        return self

    @staticmethod
    def seed_fins(law: str = 'sincos') -> FinLiftParams:
        """The seed's fins at the seed's arms (the default)."""
        return FinLiftParams(law=law)

    @staticmethod
    def npsauv_mss(law: str = 'sincos', l_f: float = 0.625) -> FinLiftParams:
        """NPS AUV II planes of MSS npsauv.m: stern fins 1, 4 share Zds, bow fins 2, 3 each
        Zdb2; arms from the moment coefficients; lateral arm ``l_f`` (ASSUMPTION)."""
        stern = _L * _L * abs(_ZDS) / 2.0
        bow = _L * _L * abs(_ZDB2)
        xs = -_L * _MDS / _ZDS  # -2.977 m: M = -x Fz with Zds, Mds < 0
        xb = -_L * _MDB2 / _ZDB2  # +1.427 m
        return FinLiftParams(lift_area=(stern, bow, bow, stern), x=(xs, xb, xb, xs), y=(l_f, l_f, -l_f, -l_f), law=law)

    def gains(self, speed: float) -> NDArray[np.float64]:
        """(4,) q_i = (rho/2) U^2 (S C_La)_i (N per unit f(alpha))."""
        if not math.isfinite(speed):
            raise CoreInputError(f'speed = {speed!r} m/s: must be finite')
        return 0.5 * self.rho * speed * speed * np.asarray(self.lift_area)

    def shape(self, alpha: ArrayLike) -> NDArray[np.float64]:
        """f(alpha): sin(alpha) cos(alpha) or alpha."""
        a = np.asarray(alpha, dtype=float)
        return np.sin(a) * np.cos(a) if self.law == 'sincos' else a

    def moment_rows(self, speed: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(c, d): K = c . f(alpha), M = d . f(alpha) at the speed (N m per unit f)."""
        q = self.gains(speed) * np.asarray(MOUNTING_SIGN)
        return np.asarray(self.y) * q, -np.asarray(self.x) * q


def lift_forces(alpha: ArrayLike, speed: float, params: FinLiftParams) -> NDArray[np.float64]:
    """(4,) vertical lift Fz_i (N, FRD, + down) of each fin at the angles alpha (rad)."""
    a = np.asarray(alpha, dtype=float)
    if a.shape[-1:] != (4,):
        raise CoreInputError(f'alpha has shape {a.shape}: must be (..., 4)')
    return np.asarray(MOUNTING_SIGN) * params.gains(speed) * params.shape(a)


def lift_wrench(alpha: ArrayLike, speed: float, params: FinLiftParams) -> NDArray[np.float64]:
    """(6,) wrench [X Y Z K M N] (N, N m, FRD) of the four fins' lift about the origin."""
    fz = lift_forces(alpha, speed, params)
    out = np.zeros(6)
    out[2] = float(np.sum(fz))
    out[3] = float(np.sum(np.asarray(params.y) * fz))
    out[4] = float(-np.sum(np.asarray(params.x) * fz))
    return out


@dataclass(frozen=True)
class FinAuthority:
    """Largest fin moments within the angle limit at one speed (N m), with the angles."""

    speed: float  # m/s
    angle_max: float  # rad
    roll_max: float  # max |K| over |alpha_i| <= angle_max, M free
    pitch_max: float  # max |M|, K free
    roll_max_pure: float  # max |K| with M = 0
    pitch_max_pure: float  # max |M| with K = 0
    roll_angles: tuple[float, ...]  # alpha (rad) giving +roll_max
    pitch_angles: tuple[float, ...]  # alpha giving +pitch_max


def _max_with_zero(c: NDArray[np.float64], d: NDArray[np.float64], F: float) -> tuple[float, NDArray[np.float64]]:
    """max c.f subject to d.f = 0, |f_i| <= F (a 4-variable LP), by its vertices: at a
    vertex at least three f_i are at a bound and the fourth solves d.f = 0."""
    best, arg = -math.inf, np.zeros(4)
    if np.all(d == 0.0):
        f = F * np.sign(c)
        return float(c @ f), f
    for j in range(4):
        if d[j] == 0.0:
            continue
        others = [i for i in range(4) if i != j]
        for signs in itertools.product((-1.0, 1.0), repeat=3):
            f = np.zeros(4)
            f[others] = F * np.asarray(signs)
            fj = -float(d[others] @ f[others]) / d[j]
            if abs(fj) <= F * (1.0 + 1e-12):
                f[j] = max(-F, min(F, fj))
                val = float(c @ f)
                if val > best:
                    best, arg = val, f
    return best, arg


def fin_authority(params: FinLiftParams, speed: float, angle_max: float) -> FinAuthority:
    """The fin-authority bound of the steady lift at ``speed`` (m/s) within +-angle_max.

    K and M are linear in f_i = f(alpha_i), and f is odd and increasing on |alpha| <= 45
    deg, so the box |alpha_i| <= angle_max maps onto |f_i| <= F = f(angle_max): the max of
    K alone is F sum |c_i| (each fin at +-angle_max with the sign of c_i); with M = 0 it
    is the LP above, solved exactly at its vertices.
    """
    params.validate()
    check_value('angle_max', angle_max, _ANGLE_MAX_SPEC, error=CoreParamError)
    c, d = params.moment_rows(speed)
    F = float(params.shape(angle_max))
    sincos = params.law == 'sincos'

    def f_inv(v: NDArray[np.float64]) -> NDArray[np.float64]:
        return 0.5 * np.arcsin(2.0 * v) if sincos else v

    fr = F * np.sign(c)
    fp = F * np.sign(d)
    rp, _ = _max_with_zero(c, d, F)
    pp, _ = _max_with_zero(d, c, F)
    return FinAuthority(
        speed=float(speed),
        angle_max=float(angle_max),
        roll_max=float(np.abs(c).sum() * F),
        pitch_max=float(np.abs(d).sum() * F),
        roll_max_pure=rp,
        pitch_max_pure=pp,
        roll_angles=tuple(float(a) for a in f_inv(fr)),
        pitch_angles=tuple(float(a) for a in f_inv(fp)),
    )
