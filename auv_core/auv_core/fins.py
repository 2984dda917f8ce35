"""Zero-speed fin (flapping horizontal rudder) force model, seed eqs [14]-[26].

Each of the four horizontal rudders flaps about a spanwise shaft. The seed (after Jin et
al. 2007) gives its resultant force as

    F = a1 omega|omega| + a2 omegadot                                  [14], [17]
    a1 = (e rho / 3) (Cd + 3 k) (3 a^2 c + c^3)                         [15]
    a2 = J / d                                                          [16]

with chord 2a, span e and shaft offset c from mid-chord. The drag part keeps the sign of
the rate (reading 4). The vertical component of fin i in the body frame FRD is
``Fz_i = s_i F_i cos(alpha_i)`` (reading 5, conventions.md), applied at the fin's position
(x_i, y_i, 0), so ``K = y Fz`` and ``M = -x Fz``. For the paired fins this gives the seed's
roll moment M_fin1 = 2 l_f (F1 + F2) [25] and pitch moment M_fin2 = 2 L_f (F1 - F2) [26].

The seed gives no values for Cd, k, J, d. They are derived here from flat-plate theory:

- Cd = 1.18: drag coefficient of a rectangular flat plate normal to the flow, side ratio
  1..5 (Hoerner 1965, "Fluid-Dynamic Drag", ch. 3, rectangular plates: 1.17 for a square
  plate, about 1.18-1.2 up to side ratio 5).
- k: added-mass coefficient of [12] referred to the 2-D strip value rho pi a^2 per unit
  span (k = 1 is strip theory). A rectangular plate of side ratio 2 has C_A = 0.757 on the
  reference volume (pi/4) e^2 (2a) (Blevins 1979, "Formulas for Natural Frequency and Mode
  Shape", Table 14-2; DNV-RP-C205 Table A-2), which is k = 0.757 e / (2a) = 0.3785 on the
  strip reference.
- J: added moment of inertia about the shaft. A 2-D flat plate of half-chord a has added
  mass rho pi a^2 (normal translation) and rho pi a^4 / 8 (rotation about mid-chord)
  (Newman 1977, "Marine Hydrodynamics", sec. 4.13, ellipse with zero thickness). About a
  shaft offset c from mid-chord: J = k rho pi e (a^2 c^2 + a^4 / 8).
- d: the added-mass force, k rho pi a^2 e c omegadot, acts at d = J / (k rho pi a^2 e c)
  = c + a^2 / (8 c) from the shaft; hence a2 = J / d = k rho pi a^2 e c.

Optional steady lift from forward speed (reading 14, off by default as in the seed):
``Fz_lift_i = s_i (rho/2) U^2 S C_La sin(alpha_i) cos(alpha_i)``, S = 2a e, with the lift
slope of Whicker & Fehlner (1958, DTMB report 933) for low-aspect-ratio all-movable
surfaces, C_La = 1.8 pi AR / (1.8 + sqrt(AR^2 + 4)), AR = e^2 / S. The sign assumes the
shaft lies forward of mid-chord (as on zero-speed fins), so a positive angle and a positive
rate push the fin the same way; ``shaft_forward=False`` flips it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_core.spec import param
from auv_core.vehicle import check_range

__all__ = [
    'N_FINS',
    'FinParams',
    'fin_force',
    'fin_wrench',
    'flat_plate_added_inertia',
    'whicker_fehlner_lift_slope',
]

N_FINS = 4  # number of horizontal rudders (sternplanes 1, 4; bowplanes 2, 3)

#: Hoerner (1965) ch. 3: normal flat plate, rectangular, side ratio 1..5.
CD_FLAT_PLATE = 1.18  # (-)
#: Blevins (1979) Table 14-2 / DNV-RP-C205 Table A-2: rectangular plate, side ratio 2.
CA_RECT_PLATE_RATIO_2 = 0.757  # (-) on reference volume (pi/4) * short_side^2 * long_side


def flat_plate_added_inertia(
    chord: float,
    span: float,
    shaft_offset: float,
    rho: float,
    k_added: float,
) -> tuple[float, float]:
    """Added moment of inertia J (kg m^2) about the shaft and the lever arm d (m) of the
    added-mass force, from 2-D flat-plate theory with the 3-D factor ``k_added``.

    J = k rho pi e (a^2 c^2 + a^4/8), d = c + a^2/(8c) (Newman 1977, sec. 4.13); a = chord/2,
    e = span, c = shaft_offset. d is infinite (returned as inf) when c = 0.
    """
    a = 0.5 * chord
    j = k_added * rho * math.pi * span * (a * a * shaft_offset**2 + a**4 / 8.0)
    d = shaft_offset + a * a / (8.0 * shaft_offset) if shaft_offset > 0.0 else math.inf
    return j, d


def whicker_fehlner_lift_slope(aspect_ratio: float) -> float:
    """Lift-curve slope (1/rad) of a low-aspect-ratio all-movable surface, zero sweep:
    1.8 pi AR / (1.8 + sqrt(AR^2 + 4)) (Whicker & Fehlner 1958)."""
    return 1.8 * math.pi * aspect_ratio / (1.8 + math.sqrt(aspect_ratio**2 + 4.0))


@dataclass(frozen=True)
class FinParams:
    """Geometry and hydrodynamics of the four zero-speed fins [14]-[26], Table I.

    ``J``, ``d`` and ``lift_slope`` left as ``None`` are derived from the geometry in
    ``__post_init__`` (flat-plate theory, module docstring). Note that
    ``dataclasses.replace`` copies the derived values: pass ``J=None, d=None,
    lift_slope=None`` with a new geometry to derive them again.
    """

    chord: float = 0.5  # 2a, chord length (m), Table I
    span: float = 0.25  # e, span (m), Table I
    shaft_offset: float = 0.125  # c, mid-chord to shaft distance (m), Table I
    rho: float = 1025.0  # water density (kg/m^3), as VehicleParams.rho
    Cd: float = CD_FLAT_PLATE  # normal-plate drag coefficient (-), Hoerner 1965
    k_added: float = CA_RECT_PLATE_RATIO_2 * 0.25 / 0.5  # added-mass coeff. (-), 0.3785
    l_f: float = 0.625  # rolling righting arm (m), Table I
    L_f: float = 2.0  # pitching righting arm (m), Table I
    J: float | None = None  # added moment of inertia about the shaft (kg m^2); None: derive
    d: float | None = None  # shaft to added-mass force distance (m); None: derive
    steady_lift: bool = param(
        False,
        doc="add each fin's steady lift (rho/2) U^2 S C_L(alpha) at speed (reading 14) to the seed's flapping terms",
        source='seed: off (its fins are zero-speed flapping plates); the realistic preset turns it on (reading 14)',
    )
    lift_slope: float | None = None  # C_L slope (1/rad); None: Whicker & Fehlner 1958
    shaft_forward: bool = True  # shaft forward of mid-chord: lift sign of a positive angle

    def __post_init__(self) -> None:
        j, d = flat_plate_added_inertia(self.chord, self.span, self.shaft_offset, self.rho, self.k_added)
        if self.J is None:
            object.__setattr__(self, 'J', j)
        if self.d is None:
            object.__setattr__(self, 'd', d)
        if self.lift_slope is None:
            ar = self.span**2 / (self.chord * self.span) if self.chord > 0 else 0.0
            object.__setattr__(self, 'lift_slope', whicker_fehlner_lift_slope(ar))

    # --- [15], [16] ---
    @property
    def a1(self) -> float:
        """a1 = (e rho/3)(Cd + 3k)(3 a^2 c + c^3) [15], N/(rad/s)^2 (= kg m)."""
        a, c = 0.5 * self.chord, self.shaft_offset
        return (self.span * self.rho / 3.0) * (self.Cd + 3.0 * self.k_added) * (3.0 * a * a * c + c**3)

    @property
    def a2(self) -> float:
        """a2 = J/d [16], N/(rad/s^2) (= kg m)."""
        assert self.J is not None and self.d is not None
        return self.J / self.d

    @property
    def area(self) -> float:
        """Planform area S = 2a e (m^2)."""
        return self.chord * self.span

    @property
    def lift_gain(self) -> float:
        """(rho/2) S C_La times the shaft sign (N s^2/m^2 per unit sin(a)cos(a));
        multiply by U^2 for the steady lift amplitude."""
        assert self.lift_slope is not None
        sign = 1.0 if self.shaft_forward else -1.0
        return sign * 0.5 * self.rho * self.area * self.lift_slope

    @property
    def positions(self) -> NDArray[np.float64]:
        """(4, 2) fin positions [x, y] (m) in body FRD, fins 1..4 (conventions.md):
        1 stern starboard, 2 bow starboard, 3 bow port, 4 stern port."""
        lf, big = self.l_f, self.L_f
        return np.array([[-big, lf], [big, lf], [big, -lf], [-big, -lf]])

    @property
    def mounting_sign(self) -> NDArray[np.float64]:
        """(4,) s_i: +1 for fins 1, 2 (a positive rate pushes down, +z FRD), -1 for 3, 4."""
        return np.array([1.0, 1.0, -1.0, -1.0])

    def validate(self) -> FinParams:
        """Check every field; raise ``PlantParamError`` (one line) on the first bad one."""
        check_range('FinParams.chord', self.chord, 0.0, low_open=True, unit='m')
        check_range('FinParams.span', self.span, 0.0, low_open=True, unit='m')
        check_range('FinParams.shaft_offset', self.shaft_offset, 0.0, 0.5 * self.chord, low_open=True, unit='m')
        check_range('FinParams.rho', self.rho, 0.0, low_open=True, unit='kg/m^3')
        check_range('FinParams.Cd', self.Cd, 0.0, 3.0)
        check_range('FinParams.k_added', self.k_added, 0.0, 2.0)
        check_range('FinParams.l_f', self.l_f, 0.0, low_open=True, unit='m')
        check_range('FinParams.L_f', self.L_f, 0.0, low_open=True, unit='m')
        check_range('FinParams.J', self.J, 0.0, unit='kg m^2')
        check_range('FinParams.d', self.d, 0.0, low_open=True, unit='m')
        check_range('FinParams.lift_slope', self.lift_slope, 0.0, 2.0 * math.pi, unit='1/rad')
        return self


def fin_force(omega: ArrayLike, omegadot: ArrayLike, fins: FinParams) -> NDArray[np.float64]:
    """Flapping force of each fin, F_i = a1 omega_i|omega_i| + a2 omegadot_i [14], [17].

    Args:
        omega: (4,) fin rates (rad/s).
        omegadot: (4,) fin angular accelerations (rad/s^2).
        fins: fin parameters.
    Returns:
        (4,) force magnitudes F_i (N) along each fin's normal, signed as the rate; the body
        frame direction is ``s_i cos(alpha_i)`` (see ``fin_wrench``).
    """
    w = np.asarray(omega, dtype=float)
    wd = np.asarray(omegadot, dtype=float)
    return cast(NDArray[np.float64], fins.a1 * w * np.abs(w) + fins.a2 * wd)


def fin_wrench(
    alpha: ArrayLike,
    omega: ArrayLike,
    omegadot: ArrayLike,
    fins: FinParams,
    *,
    u: float = 0.0,
) -> NDArray[np.float64]:
    """Wrench of the four fins about the body origin, [X Y Z K M N] in FRD (N, N m).

    Fz_i = s_i F_i cos(alpha_i) at (x_i, y_i, 0) [19]-[24]; K = sum y_i Fz_i,
    M = -sum x_i Fz_i, Z = sum Fz_i, X = Y = N = 0. For pairs {1,3}, {2,4} driven alike this
    is K = 2 l_f (F1 cos a1 + F2 cos a2) [25], M = 2 L_f (F1 cos a1 - F2 cos a2) [26].
    With ``fins.steady_lift`` each fin adds s_i (rho/2) u^2 S C_La sin(alpha_i)cos(alpha_i).

    Args:
        alpha: (4,) fin angles (rad).
        omega: (4,) fin rates (rad/s).
        omegadot: (4,) fin angular accelerations (rad/s^2).
        fins: fin parameters.
        u: surge speed (m/s), used only by the steady-lift option.
    Returns:
        (6,) wrench [X, Y, Z, K, M, N].
    """
    al = np.asarray(alpha, dtype=float)
    fz = fins.mounting_sign * fin_force(omega, omegadot, fins) * np.cos(al)
    if fins.steady_lift:
        fz = fz + fins.mounting_sign * fins.lift_gain * u * u * np.sin(al) * np.cos(al)
    pos = fins.positions
    out = np.zeros(6)
    out[2] = float(np.sum(fz))
    out[3] = float(np.sum(pos[:, 1] * fz))
    out[4] = float(-np.sum(pos[:, 0] * fz))
    return out
