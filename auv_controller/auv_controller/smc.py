"""Modified exponential reaching-law sliding-mode control law, seed eqs. [28-29], [34-47].

Roll (the pitch equations [41-47] are the same with theta, q, C_pitch, eps2, ...):

    s1 = e_dot_roll + C_roll e_roll = -phi_dot - C_roll phi                     [36]
    s1_dot = -eps1 e^{-alpha1 t} |s1|^beta1 sgn(s1) - k1 s1                     [37]
    s1_dot = -phi_dd - C_roll phi_dot                                           [38]
    phi_dd_des = eps1 e^{-alpha1 t} |s1|^beta1 sgn(s1) + k1 s1 - C_roll phi_dot [39]
    M_fin1 = I_roll phi_dd_des - (rho/2) L^4 (K'p u p + K'r u r)
             + z_G W sin(phi) - M_wx                                            [40]

with I_roll = Ix - (rho/2) L^5 K'pdot and u = U0, from the roll equation [34] read
with reading 13 (restoring moment -z_G W sin(phi)). The pitch righting moment [47]:

    M_fin2 = I_pitch theta_dd_des - (rho/2) L^4 M'q u q + z_G W sin(theta) - M_wy

By default (``ModelTerms.MEASURED``) what an IMU cannot measure is dropped from [34] and
[41]: the terms in v, v_dot (K'v u v, K'vdot v_dot), r_dot (K'rdot r_dot), w, w_dot
(M'w u w, M'wdot w_dot). ``ModelTerms.PAPER`` keeps them, as [40] and [47] print them,
and ``ModelTerms.FULL`` also keeps the rigid-body couplings of the plant's roll row [2]
that [34] leaves out (m zG v_dot, Ixz r_dot, m zG u r, cos(theta) in the restoring
moment); both need v, w, v_dot, w_dot, r_dot from the caller (``coupling_gains``). The
paper's phi_dot = p, theta_dot = q is kept (see docs/explanation/model.md section 8.1).

These functions are the readable reference implementation; ``IntegratedController.step``
inlines the same arithmetic for speed, and the tests check that the two agree.
"""
from __future__ import annotations

import math
from typing import NamedTuple, Protocol

from .params import ControllerParamError, ModelTerms

__all__ = [
    "CouplingGains",
    "CoupledVehicleLike",
    "VehicleLike",
    "coupling_gains",
    "desired_acceleration",
    "pitch_righting_moment",
    "reaching_law",
    "roll_righting_moment",
    "signed_power",
    "sliding_surface",
]


class VehicleLike(Protocol):
    """What the control law needs of ``auv_core.vehicle.VehicleParams`` (SI units)."""

    @property
    def L(self) -> float: ...  # vehicle length, m
    @property
    def rho(self) -> float: ...  # water density, kg/m^3
    @property
    def W(self) -> float: ...  # weight, N
    @property
    def zG(self) -> float: ...  # centre of gravity below the centre of buoyancy, m
    @property
    def U0(self) -> float: ...  # surge speed, m/s
    @property
    def Kp(self) -> float: ...  # K'p, -
    @property
    def Kr(self) -> float: ...  # K'r, -
    @property
    def Mq(self) -> float: ...  # M'q (M'uq), -
    @property
    def roll_inertia(self) -> float: ...  # Ix - (rho/2) L^5 K'pdot, kg m^2
    @property
    def pitch_inertia(self) -> float: ...  # Iy - (rho/2) L^5 M'qdot, kg m^2


class CoupledVehicleLike(VehicleLike, Protocol):
    """What ``ModelTerms.PAPER`` / ``FULL`` need in addition (``VehicleParams`` fields)."""

    @property
    def Kv(self) -> float: ...  # K'v, (rho/2) L^3 u v
    @property
    def Kvdot(self) -> float: ...  # K'vdot, (rho/2) L^4
    @property
    def Krdot(self) -> float: ...  # K'rdot, (rho/2) L^5
    @property
    def Mw(self) -> float: ...  # M'w (M'uw), (rho/2) L^3 u w
    @property
    def Mwdot(self) -> float: ...  # M'wdot, (rho/2) L^4
    @property
    def g(self) -> float: ...  # gravity, m/s^2 (FULL: m = W/g)
    @property
    def Ixz(self) -> float: ...  # product of inertia, Healey's sign, kg m^2 (FULL)


class CouplingGains(NamedTuple):
    """Coefficients of the v, w, r and acceleration terms kept in [40], [47] (SI).

    Roll:  + Kv_u v + Kvdot vdot + Krdot rdot + Kr_u_extra r   (on the right of [34])
    Pitch: + Mw_u w + Mwdot wdot                               (on the right of [41])
    ``exact_restoring``: zG W cos(theta) sin(phi) instead of zG W sin(phi) (FULL).
    """

    Kv_u: float  # N m per m/s: (rho/2) L^3 K'v U0
    Kvdot: float  # N m per m/s^2: (rho/2) L^4 K'vdot (+ m zG in FULL)
    Krdot: float  # N m per rad/s^2: (rho/2) L^5 K'rdot (+ Ixz in FULL)
    Kr_u_extra: float  # N m per rad/s: 0 (PAPER), m zG U0 (FULL, the rest of b23)
    Mw_u: float  # N m per m/s: (rho/2) L^3 M'w U0 (Munk moment)
    Mwdot: float  # N m per m/s^2: (rho/2) L^4 M'wdot
    exact_restoring: bool


def coupling_gains(terms: ModelTerms, vehicle: CoupledVehicleLike) -> CouplingGains:
    """The coefficients of the terms ``terms`` adds to [40], [47] (all 0 for MEASURED).

    PAPER, from [34] and [41] as printed (reading 13 for the restoring moment):
        roll  (rho/2)L^5 K'rdot r_dot + (rho/2)L^4 K'vdot v_dot + (rho/2)L^3 K'v u v
        pitch (rho/2)L^4 M'wdot w_dot + (rho/2)L^3 M'w u w
    FULL, the plant's rows: a21 = -(m zG + (rho/2)L^4 K'vdot),
    a23 = -(Ixz + (rho/2)L^5 K'rdot), b23 = (rho/2)L^4 K'r + m zG moved to the right-hand
    side, i.e. PAPER + m zG v_dot + Ixz r_dot + m zG u r, and zG W cos(theta) sin(phi).

    Raises:
        ControllerParamError: a vehicle constant that the terms need is missing or not
            finite.
    """
    if terms is ModelTerms.MEASURED:
        return CouplingGains(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, False)
    names = ("Kv", "Kvdot", "Krdot", "Mw", "Mwdot")
    if terms is ModelTerms.FULL:
        names += ("g", "Ixz")
    vals = {}
    for name in names + ("rho", "L", "U0", "W", "zG"):
        value = getattr(vehicle, name, None)
        try:
            value = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            value = math.nan
        if not math.isfinite(value):
            raise ControllerParamError(
                f"vehicle.{name} = {getattr(vehicle, name, None)!r} is out of range; allowed: a "
                f"finite number (needed by model_terms = {terms.name})"
            )
        vals[name] = value
    half_rho = 0.5 * vals["rho"]
    L = vals["L"]
    u0 = vals["U0"]
    kv_u = half_rho * L**3 * vals["Kv"] * u0
    kvdot = half_rho * L**4 * vals["Kvdot"]
    krdot = half_rho * L**5 * vals["Krdot"]
    kr_extra = 0.0
    mw_u = half_rho * L**3 * vals["Mw"] * u0
    mwdot = half_rho * L**4 * vals["Mwdot"]
    exact = False
    if terms is ModelTerms.FULL:
        if not vals["g"] > 0.0:
            raise ControllerParamError(
                f"vehicle.g = {vals['g']!r} is out of range; allowed: (0, inf)"
            )
        m_zg = vals["W"] / vals["g"] * vals["zG"]
        kvdot += m_zg
        krdot += vals["Ixz"]
        kr_extra = m_zg * u0
        exact = True
    return CouplingGains(kv_u, kvdot, krdot, kr_extra, mw_u, mwdot, exact)


def signed_power(s: float, beta: float) -> float:
    """|s|^beta sgn(s) (reading 7): keeps the sign of ``s`` for every beta > 0."""
    return math.copysign(abs(s) ** beta, s) if s != 0.0 else 0.0


def sliding_surface(angle: float, rate: float, c: float) -> float:
    """Sliding surface s = -rate - c angle, [36] / [43], rad/s.

    Args:
        angle: phi or theta, rad (desired angle 0, [35] / [42]).
        rate: phi_dot ~ p or theta_dot ~ q, rad/s.
        c: C_roll or C_pitch, 1/s.
    """
    return -rate - c * angle


def reaching_law(s: float, t: float, eps: float, alpha: float, beta: float, k: float) -> float:
    """Modified exponential reaching law with fading factor, [29] / [37] / [44].

    s_dot = -eps e^{-alpha t} |s|^beta sgn(s) - k s, rad/s^2, with t >= 0 in s since
    the controller started (t < 0 is treated as 0).
    """
    fade = math.exp(-alpha * t) if t > 0.0 else 1.0
    return -eps * fade * signed_power(s, beta) - k * s


def desired_acceleration(
    s: float, rate: float, t: float, eps: float, alpha: float, beta: float, k: float, c: float
) -> float:
    """Desired angular acceleration, [39] / [46], rad/s^2.

    phi_dd = eps e^{-alpha t} |s|^beta sgn(s) + k s - c phi_dot: with it,
    s_dot = -phi_dd - c phi_dot [38] equals the reaching law [37].
    """
    return -reaching_law(s, t, eps, alpha, beta, k) - c * rate


def roll_righting_moment(
    phi_dd_des: float,
    phi: float,
    p: float,
    r: float,
    vehicle: VehicleLike,
    m_wx: float = 0.0,
    *,
    terms: ModelTerms = ModelTerms.MEASURED,
    theta: float = 0.0,
    v: float = 0.0,
    vdot: float = 0.0,
    rdot: float = 0.0,
) -> float:
    """Desired roll righting moment M_fin1 from [40] (inverse of [34]), N m, FRD.

    MEASURED (default):
        M_fin1 = I_roll phi_dd_des - (rho/2) L^4 (K'p U0 p + K'r U0 r) + z_G W sin(phi) - M_wx
    PAPER also subtracts (rho/2)L^5 K'rdot r_dot + (rho/2)L^4 K'vdot v_dot
    + (rho/2)L^3 K'v U0 v; FULL the plant's complete roll row (``coupling_gains``).

    Args:
        phi_dd_des: desired roll acceleration [39], rad/s^2.
        phi: roll angle, rad. p, r: body roll and yaw rates, rad/s.
        vehicle: VehicleParams (or anything with the fields of ``VehicleLike``;
            ``CoupledVehicleLike`` for PAPER and FULL).
        m_wx: wave roll moment fed forward (FEEDFORWARD mode), N m; 0 otherwise.
        terms: which terms of [34] to keep.
        theta: pitch, rad (FULL's restoring moment only).
        v, vdot, rdot: sway velocity (m/s), sway and yaw accelerations (m/s^2, rad/s^2),
            used by PAPER and FULL.
    """
    half_rho_l4 = 0.5 * vehicle.rho * vehicle.L**4
    known = half_rho_l4 * vehicle.U0 * (vehicle.Kp * p + vehicle.Kr * r)
    restoring = math.sin(phi)
    if terms is not ModelTerms.MEASURED:
        cg = coupling_gains(terms, vehicle)  # type: ignore[arg-type]
        known += cg.Kv_u * v + cg.Kvdot * vdot + cg.Krdot * rdot + cg.Kr_u_extra * r
        if cg.exact_restoring:
            restoring *= math.cos(theta)
    return vehicle.roll_inertia * phi_dd_des - known + vehicle.zG * vehicle.W * restoring - m_wx


def pitch_righting_moment(
    theta_dd_des: float,
    theta: float,
    q: float,
    vehicle: VehicleLike,
    m_wy: float = 0.0,
    *,
    terms: ModelTerms = ModelTerms.MEASURED,
    w: float = 0.0,
    wdot: float = 0.0,
) -> float:
    """Desired pitch righting moment M_fin2 from [47] (inverse of [41]), N m, FRD.

    MEASURED (default):
        M_fin2 = I_pitch theta_dd_des - (rho/2) L^4 M'q U0 q + z_G W sin(theta) - M_wy
    PAPER and FULL also subtract (rho/2)L^4 M'wdot w_dot + (rho/2)L^3 M'w U0 w.

    Args:
        theta_dd_des: desired pitch acceleration [46], rad/s^2.
        theta: pitch angle, rad. q: body pitch rate, rad/s.
        vehicle: VehicleParams (or anything with the fields of ``VehicleLike``;
            ``CoupledVehicleLike`` for PAPER and FULL).
        m_wy: wave pitch moment fed forward (FEEDFORWARD mode), N m; 0 otherwise.
        terms: which terms of [41] to keep.
        w, wdot: heave velocity (m/s) and acceleration (m/s^2), used by PAPER and FULL.
    """
    half_rho_l4 = 0.5 * vehicle.rho * vehicle.L**4
    known = half_rho_l4 * vehicle.U0 * vehicle.Mq * q
    if terms is not ModelTerms.MEASURED:
        cg = coupling_gains(terms, vehicle)  # type: ignore[arg-type]
        known += cg.Mw_u * w + cg.Mwdot * wdot
    return (
        vehicle.pitch_inertia * theta_dd_des
        - known
        + vehicle.zG * vehicle.W * math.sin(theta)
        - m_wy
    )
