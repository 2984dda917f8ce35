"""ITTC two-parameter wave spectrum [8] and its spectral moments.

    S(w) = A w^-5 exp(-B w^-4),   A = 172.75 H^2 / T1^4,   B = 691 / T1^4

with H = h1/3 the significant wave height (m) and T1 = 2 pi m0/m1 the mean (centroid)
period (s) (ITTC 1978; Journee & Massie, "Offshore Hydromechanics", TU Delft 2001, sect.
5.5.3). The seed prints A = 173 H^2/T^4; 173 is the customary rounding of 172.75 = 691/4,
the value for which m0 = A/(4B) = H^2/16 holds exactly (h1/3 = 4 sqrt(m0)). With 173 the
variance would be 0.14 % too large. See docs/explanation/model.md section 1.1.

Closed forms used here (u = B w^-4): the energy below w is m0 exp(-B w^-4), and
m_n = int w^n S dw = (A/4) B^((n-4)/4) Gamma((4-n)/4) for n < 4 (m4 diverges).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .params import WaveInputError

__all__ = [
    "ITTC_A",
    "ITTC_B",
    "ITTC_ONE_PARAMETER",
    "default_mean_period",
    "energy_band",
    "energy_fraction_below",
    "ittc_coefficients",
    "ittc_spectrum",
    "mean_period",
    "spectral_moment",
]

ITTC_A: float = 691.0 / 4.0  # A T1^4 / H^2 = 172.75 (-), so that m0 = H^2/16; seed prints 173
ITTC_B: float = 691.0  # B T1^4 (-); B itself in rad^4/s^4
ITTC_ONE_PARAMETER: float = 3.86  # T1 = 3.86 sqrt(h1/3), T1 in s, h1/3 in m (ITTC one-parameter)


def default_mean_period(H13: float) -> float:
    """ITTC one-parameter mean period T1 = 3.86 sqrt(H13) (s) for H13 in m (3.86 s at 1 m)."""
    return ITTC_ONE_PARAMETER * math.sqrt(H13)


def ittc_coefficients(H13: float, T1: float) -> tuple[float, float]:
    """Coefficients of [8]: A = 172.75 H13^2/T1^4 (m^2 rad^4/s^4), B = 691/T1^4 (rad^4/s^4)."""
    if not (H13 > 0.0 and T1 > 0.0):
        raise WaveInputError(f"H13 = {H13} m, T1 = {T1} s: both must be > 0")
    t4 = T1**4
    return ITTC_A * H13**2 / t4, ITTC_B / t4


def ittc_spectrum(omega: ArrayLike, H13: float, T1: float) -> NDArray[np.float64]:
    """ITTC two-parameter spectral density S(w) [8] (m^2 s/rad).

    Args:
        omega: wave frequencies w (rad/s), any shape; S = 0 where w <= 0.
        H13: significant wave height (m).
        T1: mean (centroid) period 2 pi m0/m1 (s).

    Returns:
        S(w), same shape as ``omega``.
    """
    A, B = ittc_coefficients(H13, T1)
    w = np.asarray(omega, dtype=np.float64)
    out = np.zeros_like(w)
    pos = w > 0.0
    wp = w[pos]
    out[pos] = A * wp**-5 * np.exp(-B * wp**-4)
    return out


def spectral_moment(n: int, H13: float, T1: float) -> float:
    """Spectral moment m_n = int_0^inf w^n S(w) dw of [8], closed form, for n in 0..3.

    m_n = (A/4) B^((n-4)/4) Gamma((4-n)/4); units m^2 (rad/s)^n. m0 = H13^2/16 exactly.

    Raises:
        WaveInputError: n < 0 or n >= 4 (m4 and up diverge for the w^-5 tail).
    """
    if not (isinstance(n, int) and 0 <= n < 4):
        raise WaveInputError(f"n = {n!r} is out of range: must be an integer in [0, 3]")
    A, B = ittc_coefficients(H13, T1)
    return 0.25 * A * B ** ((n - 4) / 4.0) * math.gamma((4 - n) / 4.0)


def mean_period(H13: float, T1: float) -> float:
    """Mean (centroid) period 2 pi m0/m1 (s) of [8] from the moments.

    Equals 2 pi / (Gamma(3/4) 691^(1/4)) T1 = 1.0000612 T1: the ITTC's B = 691 is the
    rounding of (2 pi/Gamma(3/4))^4 = 691.17.
    """
    return 2.0 * math.pi * spectral_moment(0, H13, T1) / spectral_moment(1, H13, T1)


def energy_fraction_below(omega: ArrayLike, T1: float) -> NDArray[np.float64]:
    """Fraction of m0 below w: exp(-B w^-4) (-), 0 at w <= 0. Independent of H13."""
    w = np.asarray(omega, dtype=np.float64)
    out = np.zeros_like(w)
    pos = w > 0.0
    out[pos] = np.exp(-(ITTC_B / T1**4) * w[pos] ** -4)
    return out


def energy_band(T1: float, fraction: float = 0.995) -> tuple[float, float]:
    """Band (w_min, w_max) (rad/s) holding ``fraction`` of m0, with equal tails.

    Leaves q = (1 - fraction)/2 of m0 below w_min and q above w_max:
    w_min = (B / -ln q)^(1/4), w_max = (B / -ln(1 - q))^(1/4), B = 691/T1^4.
    For T1 = 3.86 s and 99.5 %: 0.849 and 5.94 rad/s.
    """
    if not 0.0 < fraction < 1.0:
        raise WaveInputError(f"fraction = {fraction} is out of range: must be in (0, 1)")
    q = 0.5 * (1.0 - fraction)
    B = ITTC_B / T1**4
    return (B / -math.log(q)) ** 0.25, (B / -math.log1p(-q)) ** 0.25
