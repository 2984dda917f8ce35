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

What the controller cannot measure is dropped from [34] and [41]: the terms in v, v_dot
(K'v u v, K'vdot v_dot), r_dot (K'rdot r_dot), w, w_dot (M'w u w, M'wdot w_dot). The
paper's phi_dot = p, theta_dot = q is kept (see docs/model_controller.md).

These functions are the readable reference implementation; ``IntegratedController.step``
inlines the same arithmetic for speed, and the tests check that the two agree.
"""
from __future__ import annotations

import math
from typing import Protocol

__all__ = [
    "VehicleLike",
    "desired_acceleration",
    "pitch_righting_moment",
    "reaching_law",
    "roll_righting_moment",
    "signed_power",
    "sliding_surface",
]


class VehicleLike(Protocol):
    """What the control law needs of ``auv_plant.params.VehicleParams`` (SI units)."""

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
) -> float:
    """Desired roll righting moment M_fin1 from [40] (inverse of [34]), N m, FRD.

    M_fin1 = I_roll phi_dd_des - (rho/2) L^4 (K'p U0 p + K'r U0 r) + z_G W sin(phi) - M_wx

    Args:
        phi_dd_des: desired roll acceleration [39], rad/s^2.
        phi: roll angle, rad. p, r: body roll and yaw rates, rad/s.
        vehicle: VehicleParams (or anything with the fields of ``VehicleLike``).
        m_wx: wave roll moment fed forward (FEEDFORWARD mode), N m; 0 otherwise.
    """
    half_rho_l4 = 0.5 * vehicle.rho * vehicle.L**4
    known = half_rho_l4 * vehicle.U0 * (vehicle.Kp * p + vehicle.Kr * r)
    return (
        vehicle.roll_inertia * phi_dd_des - known + vehicle.zG * vehicle.W * math.sin(phi) - m_wx
    )


def pitch_righting_moment(
    theta_dd_des: float,
    theta: float,
    q: float,
    vehicle: VehicleLike,
    m_wy: float = 0.0,
) -> float:
    """Desired pitch righting moment M_fin2 from [47] (inverse of [41]), N m, FRD.

    M_fin2 = I_pitch theta_dd_des - (rho/2) L^4 M'q U0 q + z_G W sin(theta) - M_wy

    Args:
        theta_dd_des: desired pitch acceleration [46], rad/s^2.
        theta: pitch angle, rad. q: body pitch rate, rad/s.
        vehicle: VehicleParams (or anything with the fields of ``VehicleLike``).
        m_wy: wave pitch moment fed forward (FEEDFORWARD mode), N m; 0 otherwise.
    """
    half_rho_l4 = 0.5 * vehicle.rho * vehicle.L**4
    known = half_rho_l4 * vehicle.U0 * vehicle.Mq * q
    return (
        vehicle.pitch_inertia * theta_dd_des
        - known
        + vehicle.zG * vehicle.W * math.sin(theta)
        - m_wy
    )
