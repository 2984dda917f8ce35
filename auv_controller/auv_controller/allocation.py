"""Fin-pair allocation and fin-rate integration, seed eqs. [14-26], [48-49].

Fins and pairs as in docs/reference/conventions.md: pair 1 = fins {1, 3}, pair 2 = fins {2, 4};
the two fins of a pair run at the same rate and push with equal and opposite vertical
forces, so with pair forces F1, F2 (fin force F = a1 w|w| + a2 w_dot [14-17], vertical
part F cos(alpha) [19], [22]):

    M_roll  = 2 l_f (F1 cos(alpha_1) + F2 cos(alpha_2))          [25]
    M_pitch = 2 L_f (F1 cos(alpha_1) - F2 cos(alpha_2))          [26]

[48] inverts these for the pair vertical forces and the fin accelerations:

    F1 = M_roll / (4 l_f) + M_pitch / (4 L_f)
    F2 = M_roll / (4 l_f) - M_pitch / (4 L_f)
    w_dot_i = (F_i / cos(alpha_i) - a1 w_i |w_i|) / a2

(|cos(alpha_i)| is floored at ``cos_floor``, keeping its sign, and the floor is reported
as saturation), and [49] integrates by forward Euler over the sample time T:

    w_{k+1} = w_k + w_dot_k T,   alpha_{k+1} = alpha_k + w_k T

The fin rate command is w_{k+1}, for fins 1..4 = (w_pair1, w_pair2, w_pair1, w_pair2).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

__all__ = [
    "FinsLike",
    "euler_step",
    "pair_forces",
    "pair_rate_derivative",
    "safe_command",
]


class FinsLike(Protocol):
    """What the allocation needs of ``auv_core.fins.FinParams`` (SI units)."""

    @property
    def a1(self) -> float: ...  # drag coefficient of F = a1 w|w| + a2 w_dot, N s^2
    @property
    def a2(self) -> float: ...  # added-inertia coefficient, N s^2 (kg m)
    @property
    def l_f(self) -> float: ...  # roll righting arm, m
    @property
    def L_f(self) -> float: ...  # pitch righting arm, m


def pair_forces(m_roll: float, m_pitch: float, l_f: float, L_f: float) -> tuple[float, float]:
    """Vertical pair forces (F1, F2) in N that give (m_roll, m_pitch) in N m, [25-26], [48].

    Solves M_roll = 2 l_f (F1 + F2), M_pitch = 2 L_f (F1 - F2). With m_pitch = 0 the
    two are bit-identical (roll-only mode).
    """
    fr = m_roll / (4.0 * l_f)
    fp = m_pitch / (4.0 * L_f)
    return fr + fp, fr - fp


def pair_rate_derivative(
    force: float, alpha: float, omega: float, a1: float, a2: float, cos_floor: float
) -> tuple[float, bool]:
    """Fin acceleration w_dot (rad/s^2) that makes vertical force ``force`` (N), [48].

    w_dot = (force / cos(alpha) - a1 w |w|) / a2, with |cos(alpha)| floored at
    ``cos_floor`` (sign kept, cos = 0 counts as +). Returns (w_dot, floored).
    """
    c = math.cos(alpha)
    floored = False
    if abs(c) < cos_floor:
        c = math.copysign(cos_floor, c)
        floored = True
    return (force / c - a1 * omega * abs(omega)) / a2, floored


def euler_step(omega: float, alpha: float, omegadot: float, T: float) -> tuple[float, float]:
    """Forward-Euler step [49]: (w_{k+1}, alpha_{k+1}) = (w + w_dot T, alpha + w T)."""
    return omega + omegadot * T, alpha + omega * T


def safe_command(
    alpha: Sequence[float],
    omega: Sequence[float],
    rate_limit: float,
    T: float,
    *,
    return_time: float = 1.0,
) -> tuple[float, float, float, float]:
    """Fin rate commands (rad/s, fins 1..4) that bring every fin back to alpha = 0.

    For faulty controller inputs (NaN, inf, stale). Each fin gets
    ``clip(-(alpha_i + omega_i T) / tau, -rate_limit, +rate_limit)``, where
    alpha_i + omega_i T is the fin angle predicted for the end of the period [49] and
    tau = max(return_time, 4 T): a first-order return to neutral, at most
    ``rate_limit`` fast. A fin whose angle is not finite is commanded 0 (stop); a rate
    that is not finite counts as 0. Never returns NaN or inf.

    Args:
        alpha: measured fin angles (4,), rad.
        omega: measured fin rates (4,), rad/s.
        rate_limit: largest |command|, rad/s (not finite or <= 0: all commands 0).
        T: control period, s (not finite or <= 0: 1 ms is used).
        return_time: time constant of the return to neutral, s.
    """
    if not (rate_limit > 0.0):  # also NaN
        return (0.0, 0.0, 0.0, 0.0)
    if not (0.0 < T < math.inf):
        T = 1e-3
    tau = return_time if (return_time == return_time and return_time < math.inf) else 1.0
    tau = max(tau, 4.0 * T)
    out = [0.0, 0.0, 0.0, 0.0]
    for i in range(4):
        a = float(alpha[i])
        if not math.isfinite(a):
            continue
        w = float(omega[i])
        if not math.isfinite(w):
            w = 0.0
        cmd = -(a + w * T) / tau
        if not math.isfinite(cmd):
            cmd = -math.copysign(rate_limit, a)
        if cmd > rate_limit:
            cmd = rate_limit
        elif cmd < -rate_limit:
            cmd = -rate_limit
        out[i] = float(cmd)
    return (out[0], out[1], out[2], out[3])
