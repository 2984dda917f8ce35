"""NPS AUV II vehicle parameters for the seed's simplified model [1]-[3].

All numbers are the NPS AUV II model of Healey & Lienard (1993), "Multivariable sliding
mode control for autonomous diving and steering of unmanned underwater vehicles", IEEE J.
Oceanic Eng. 18(3), as carried by Fossen's Marine Systems Simulator, file ``npsauv.m``
(see ``shared/reference/nps-auv-ii.md``). Frames: body FRD, origin at the centre of
buoyancy at mid-length, so r_B = 0 and r_G = (0, 0, zG).

Non-dimensional ("prime") coefficients are scaled by (rho/2) L^k: forces L^2 (velocity),
L^3 (rate or linear acceleration), L^4 (angular acceleration); moments one power more.
The reference speed is the surge speed u = U0 [1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from auv_core.errors import CoreError, CoreInputError, CoreParamError
from auv_core.spec import Spec, check_fields, check_value, param, specs

__all__ = [
    'CoreError',
    'CoreInputError',
    'CoreParamError',
    'VehicleParams',
    'InitialCondition',
    'Lockstep',
    'check_lockstep',
    'check_named_fields',
    'check_range',
]


def check_range(
    name: str,
    value: float | None,
    low: float = -math.inf,
    high: float = math.inf,
    *,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = '',
    error: type[Exception] = CoreParamError,
) -> None:
    """Raise ``CoreParamError`` unless ``value`` is a finite number inside the range (the
    bench's one check, :func:`auv_core.spec.check_value`, for fields declared without a spec).

    Args:
        name: qualified parameter name for the message, e.g. ``'FinParams.chord'``.
        value: the value to check.
        low, high: the bounds; ``low_open``/``high_open`` exclude them.
        unit: unit shown after the range in the message.
    """
    spec = Spec(
        unit=unit,
        low=None if low == -math.inf else low,
        high=None if high == math.inf else high,
        low_open=low_open,
        high_open=high_open,
    )
    check_value(name, value, spec, float, error=error)


def check_named_fields(obj: object, *, error: type[Exception] = CoreParamError) -> None:
    """Check every spec'd field of the dataclass ``obj`` (:func:`auv_core.spec.check_fields`), named
    ``Class.field`` in the message, and each element of a tuple-valued field (a tuple of numbers,
    named ``Class.field[i]``) against the field's spec; raise ``CoreParamError`` (one line) on
    the first bad value. The realistic-vehicle parameter classes (``sensors``, ``fin_actuator``,
    ``fin_lift``) validate with it.
    """
    cls = type(obj)
    prefix = f'{cls.__name__}.'
    check_fields(obj, error=error, prefix=prefix)  # tuple fields are skipped there
    for name, spec in specs(cls).items():
        value = getattr(obj, name)
        if isinstance(value, tuple):
            for i, item in enumerate(value):
                check_value(f'{prefix}{name}[{i}]', item, spec, float, error=error)


# The lockstep clock is every node's (plant, waves, controller): its parameters live in
# auv_core.timing, so that the wave package needs nothing of the plant's.
from auv_core.timing import Lockstep  # noqa: E402  (re-exported)
from auv_core.timing import check_lockstep as _check_lockstep  # noqa: E402


def check_lockstep(control_rate_hz: float, plant_step_s: float) -> None:
    """Raise ``CoreParamError`` unless 1/control_rate_hz is a whole number of plant steps."""
    try:
        _check_lockstep(control_rate_hz, plant_step_s)
    except ValueError as err:
        raise CoreParamError(str(err)) from None


@dataclass(frozen=True, kw_only=True)
class InitialCondition:
    """Where the vehicle starts: depth of the hull axis and attitude at t = 0."""

    depth_m: float = param(
        5.0,
        unit='m',
        low=0.0,
        high=1.0e4,
        low_open=True,
        doc='initial depth of the hull axis below the mean free surface h_B',
        source='seed section 6: 5 m and 10 m',
    )
    initial_roll_deg: float = param(
        0.0, unit='deg', low=-60.0, high=60.0, doc='initial roll angle (FRD, starboard down +)'
    )
    initial_pitch_deg: float = param(0.0, unit='deg', low=-60.0, high=60.0, doc='initial pitch angle (FRD, bow up +)')

    def validate(self) -> InitialCondition:
        """Check every field; raise ``CoreParamError`` (one line)."""
        check_fields(self, error=CoreParamError)
        return self

    def eta0(self) -> list[float]:
        """(6,) initial pose [n, e, d, phi, theta, psi] (m, rad), NED."""
        return [0.0, 0.0, self.depth_m, math.radians(self.initial_roll_deg), math.radians(self.initial_pitch_deg), 0.0]


@dataclass(frozen=True)
class VehicleParams:
    """NPS AUV II rigid-body data and hydrodynamic coefficients (defaults: Healey & Lienard
    1993 via MSS ``npsauv.m``; values and sources in ``shared/reference/nps-auv-ii.md``).

    Only the coefficients that the seed's linear blocks [2] and [3] need are kept. The
    hydrostatics are exact in the angles (reading 13): roll ``-zG W cos(theta) sin(phi)``,
    pitch ``-zG W sin(theta)``; with W != B, also ``(W - B) cos(theta) sin(phi)`` in sway and
    ``(W - B) cos(theta) cos(phi)`` in heave (Fossen 2011, eq. 4.6).
    """

    # --- rigid body (nps-auv-ii.md, "Rigid body") ---
    L: float = 5.3  # vehicle length (m)
    rho: float = 1025.0  # sea-water density (kg/m^3); legacy MSS uses 1000
    g: float = 9.81  # gravity (m/s^2); legacy MSS uses 9.8
    W: float = 53400.0  # weight (N)
    B: float = 53400.0  # buoyancy (N), neutrally buoyant
    zG: float = 0.061  # centre of gravity below the centre of buoyancy (m), FRD
    Ix: float = 2038.0  # roll moment of inertia (kg m^2)
    Iy: float = 13587.0  # pitch moment of inertia (kg m^2)
    Iz: float = 13587.0  # yaw moment of inertia (kg m^2)
    # Products of inertia in Healey's sign convention: the inertia matrix holds -Ixy, -Iyz,
    # -Ixz off the diagonal (so MSS's matrix shows +13.58). Ixy and Iyz couple the two planes
    # and are dropped by the seed's decoupling assumption (2); only Ixz enters [2].
    Ixy: float = -13.58  # (kg m^2)
    Iyz: float = -13.58  # (kg m^2)
    Ixz: float = -13.58  # (kg m^2)
    U0: float = param(
        1.832, unit='m/s', low=0.0, high=10.0, doc='surge speed U0 held constant [1]', source='nps-auv-ii.md: 6 ft/s'
    )

    # --- sway Y (nps-auv-ii.md, "Sway Y"), non-dimensional ---
    Yvdot: float = -5.5e-2  # (rho/2) L^3
    Ypdot: float = 1.2e-4  # (rho/2) L^4
    Yrdot: float = 1.2e-3  # (rho/2) L^4
    Yv: float = -1.0e-1  # (rho/2) L^2 u v
    Yp: float = 3.0e-3  # (rho/2) L^3 u p
    Yr: float = 3.0e-2  # (rho/2) L^3 u r

    # --- roll K ---
    Kvdot: float = 1.2e-4  # (rho/2) L^4
    Kpdot: float = -1.0e-3  # (rho/2) L^5
    Krdot: float = -3.4e-5  # (rho/2) L^5
    Kv: float = 3.1e-3  # (rho/2) L^3 u v
    Kp: float = -1.1e-2  # (rho/2) L^4 u p
    Kr: float = -8.4e-4  # (rho/2) L^4 u r

    # --- yaw N ---
    Nvdot: float = 1.2e-3  # (rho/2) L^4
    Npdot: float = -3.4e-5  # (rho/2) L^5
    Nrdot: float = -3.4e-3  # (rho/2) L^5
    Nv: float = -7.4e-3  # (rho/2) L^3 u v
    Np: float = -8.4e-4  # (rho/2) L^4 u p
    Nr: float = -1.6e-2  # (rho/2) L^4 u r

    # --- heave Z ---
    Zwdot: float = -2.4e-1  # (rho/2) L^3
    Zqdot: float = -6.8e-3  # (rho/2) L^4
    Zw: float = -3.0e-1  # (rho/2) L^2 u w
    Zq: float = -1.4e-1  # (rho/2) L^3 u q

    # --- pitch M ---
    Mwdot: float = -6.8e-3  # (rho/2) L^4
    Mqdot: float = -1.7e-2  # (rho/2) L^5
    Mw: float = 1.0e-1  # (rho/2) L^3 u w
    Mq: float = -6.8e-2  # (rho/2) L^4 u q

    @property
    def m(self) -> float:
        """Mass W/g (kg); 5443 kg with the defaults."""
        return self.W / self.g

    def q(self, k: int) -> float:
        """Dimensional scale (rho/2) L^k (units kg m^(k-3))."""
        return 0.5 * self.rho * self.L**k

    @property
    def roll_inertia(self) -> float:
        """Ix - (rho/2) L^5 K'pdot (kg m^2): the [34] roll inertia, ~4.18e3 with defaults."""
        return self.Ix - self.q(5) * self.Kpdot

    @property
    def pitch_inertia(self) -> float:
        """Iy - (rho/2) L^5 M'qdot (kg m^2): the [41] pitch inertia, ~5.00e4 with defaults."""
        return self.Iy - self.q(5) * self.Mqdot

    @property
    def righting_stiffness(self) -> float:
        """zG W (N m/rad): small-angle roll and pitch restoring stiffness [34], [41]."""
        return self.zG * self.W

    def validate(self) -> VehicleParams:
        """Check every field; raise ``CoreParamError`` (one line) on the first bad one.

        Returns self, so ``VehicleParams(...).validate()`` can be chained.
        """
        positive = {
            'L': 'm',
            'rho': 'kg/m^3',
            'g': 'm/s^2',
            'W': 'N',
            'B': 'N',
            'Ix': 'kg m^2',
            'Iy': 'kg m^2',
            'Iz': 'kg m^2',
        }
        for name, unit in positive.items():
            check_range(f'VehicleParams.{name}', getattr(self, name), 0.0, low_open=True, unit=unit)
        check_fields(self, error=CoreParamError)  # U0
        for f in fields(self):
            if f.name not in positive and f.name != 'U0':
                check_range(f'VehicleParams.{f.name}', getattr(self, f.name))
        # The mass matrices of [2] and [3] must be positive definite (leading minors > 0).
        a, _ = self.lateral_matrices()
        c, _ = self.vertical_matrices()
        det_a = (
            a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
        )
        minors = (
            ('lateral mass matrix [2] a11', a[0][0]),
            ('lateral mass matrix [2] minor a11*a22 - a12*a21', a[0][0] * a[1][1] - a[0][1] * a[1][0]),
            ('lateral mass matrix [2] determinant', det_a),
            ('vertical mass matrix [3] c11', c[0][0]),
            ('vertical mass matrix [3] determinant', c[0][0] * c[1][1] - c[0][1] * c[1][0]),
        )
        for what, val in minors:
            if not val > 0.0:
                raise CoreParamError(
                    f'VehicleParams gives {what} = {val:g}; allowed range (0, inf) '
                    '(mass matrix must be positive definite)'
                )
        return self

    def lateral_matrices(self) -> tuple[list[list[float]], list[list[float]]]:
        """Mass matrix ``a`` (3x3) and damping matrix ``b`` (3x3) of [2], states [v, p, r].

        ``a @ [vdot, pdot, rdot] = u * b @ [v, p, r] + [Y, K, N]`` with u = U0 [1]. Entries
        follow Healey & Lienard (1993) / Fossen (1994) linearised about u = U0 (the seed's
        printed matrix has OCR slips; each reading is listed in docs/explanation/model.md section 4):

        - a11 = m - (rho/2)L^3 Y'vdot, a12 = -(m zG + (rho/2)L^4 Y'pdot),
          a13 = -(rho/2)L^4 Y'rdot
        - a21 = -(m zG + (rho/2)L^4 K'vdot), a22 = Ix - (rho/2)L^5 K'pdot,
          a23 = -(Ixz + (rho/2)L^5 K'rdot)   (seed prints no Ixz here)
        - a31 = -(rho/2)L^4 N'vdot, a32 = -(Ixz + (rho/2)L^5 N'pdot)  (seed prints "Ix"),
          a33 = Iz - (rho/2)L^5 N'rdot      (seed prints "+")
        - b11 = (rho/2)L^2 Y'v, b12 = (rho/2)L^3 Y'p, b13 = (rho/2)L^3 Y'r - m
        - b21 = (rho/2)L^3 K'v, b22 = (rho/2)L^4 K'p, b23 = (rho/2)L^4 K'r + m zG
        - b31 = (rho/2)L^3 N'v, b32 = (rho/2)L^4 N'p, b33 = (rho/2)L^4 N'r

        Units: a in kg, kg m, kg m^2 by row/column; b such that u*b gives N, N m.
        """
        m, zg, ixz = self.m, self.zG, self.Ixz
        q2, q3, q4, q5 = self.q(2), self.q(3), self.q(4), self.q(5)
        a = [
            [m - q3 * self.Yvdot, -(m * zg + q4 * self.Ypdot), -q4 * self.Yrdot],
            [-(m * zg + q4 * self.Kvdot), self.Ix - q5 * self.Kpdot, -(ixz + q5 * self.Krdot)],
            [-q4 * self.Nvdot, -(ixz + q5 * self.Npdot), self.Iz - q5 * self.Nrdot],
        ]
        b = [
            [q2 * self.Yv, q3 * self.Yp, q3 * self.Yr - m],
            [q3 * self.Kv, q4 * self.Kp, q4 * self.Kr + m * zg],
            [q3 * self.Nv, q4 * self.Np, q4 * self.Nr],
        ]
        return a, b

    def vertical_matrices(self) -> tuple[list[list[float]], list[list[float]]]:
        """Mass matrix ``c`` (2x2) and damping matrix ``d`` (2x2) of [3], states [w, q].

        ``c @ [wdot, qdot] = u * d @ [w, q] + [Z, M]`` with u = U0 [1]:

        - c11 = m - (rho/2)L^3 Z'wdot, c12 = -(rho/2)L^4 Z'qdot   (seed prints "+")
        - c21 = -(rho/2)L^4 M'wdot,    c22 = Iy - (rho/2)L^5 M'qdot
        - d11 = (rho/2)L^2 Z'w,        d12 = (rho/2)L^3 Z'q + m   (seed omits "+ m", the
          rigid-body term m u q of the heave equation)
        - d21 = (rho/2)L^3 M'w (seed: M'uw), d22 = (rho/2)L^4 M'q (seed: M'uq)
        """
        m = self.m
        q2, q3, q4, q5 = self.q(2), self.q(3), self.q(4), self.q(5)
        c = [
            [m - q3 * self.Zwdot, -q4 * self.Zqdot],
            [-q4 * self.Mwdot, self.Iy - q5 * self.Mqdot],
        ]
        d = [
            [q2 * self.Zw, q3 * self.Zq + m],
            [q3 * self.Mw, q4 * self.Mq],
        ]
        return c, d
