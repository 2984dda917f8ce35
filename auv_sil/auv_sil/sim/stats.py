"""Statistics of a run: roll/pitch variance and the paper's stabilisation efficiency.

One implementation, used by the in-process engine, the graph runner (on the bags) and the
report, so every table of the bench is computed the same way.

- variance: of the angle about its own mean over the statistics window t >= transient,
  in deg^2 (the paper's Tables II and III print "angle variance /deg", read as deg^2);
- significant amplitude: 2 sigma (half the significant double amplitude 4 sigma of a
  narrow-banded Gaussian record; ITTC usage);
- stabilisation efficiency (section 6): (var_off - var_on) / var_off, in percent, against
  the uncontrolled run of the same condition and sea;
- confidence intervals of the variance and of the efficiency (the report's; the method is
  in ``docs/explanation/analysis.md``): a variance estimate of a record of n correlated samples is
  treated as sigma^2 chi^2_nu / nu with nu = n / tau_var, tau_var = sum_k rho_k^2 over all
  lags (Bartlett's formula for the variance of the sample variance of a Gaussian process),
  rho_k estimated by FFT and summed over an automatic window (Sokal's rule,
  M >= 5 tau_var(M)); the ratio of two variances is then F(nu_on, nu_off) distributed, which
  gives the interval of the efficiency 100 (1 - var_on / var_off).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ['RunStats', 'run_stats', 'efficiency_pct', 'CI_LEVEL', 'SOKAL_C', 'VarianceCI', 'variance_dof',
           'variance_ci', 'ratio_ci', 'efficiency_ci']

CI_LEVEL = 0.95  # confidence level of every interval of the report
SOKAL_C = 5.0  # automatic window: smallest M with M >= SOKAL_C * tau_var(M)


@dataclass(frozen=True)
class RunStats:
    """Roll and pitch statistics over the window (degrees)."""

    roll_var_deg2: float
    pitch_var_deg2: float
    roll_std_deg: float
    pitch_std_deg: float
    roll_sig_amp_deg: float
    pitch_sig_amp_deg: float
    roll_mean_deg: float
    pitch_mean_deg: float
    n_samples: int
    window_s: float


def run_stats(t: ArrayLike, phi: ArrayLike, theta: ArrayLike, transient_s: float) -> RunStats:
    """Statistics of roll ``phi`` and pitch ``theta`` (rad, (n,)) at times ``t`` (s), t >= transient."""
    t = np.asarray(t, dtype=float)
    mask = t >= transient_s - 1e-12
    if not mask.any():
        raise ValueError(f'no sample at or after the transient {transient_s:g} s (record ends at '
                         f'{t[-1] if t.size else 0.0:g} s)')
    roll = np.degrees(np.asarray(phi, dtype=float)[mask])
    pitch = np.degrees(np.asarray(theta, dtype=float)[mask])
    rv, pv = float(np.var(roll)), float(np.var(pitch))
    return RunStats(roll_var_deg2=rv, pitch_var_deg2=pv, roll_std_deg=math.sqrt(rv),
                    pitch_std_deg=math.sqrt(pv), roll_sig_amp_deg=2.0 * math.sqrt(rv),
                    pitch_sig_amp_deg=2.0 * math.sqrt(pv), roll_mean_deg=float(roll.mean()),
                    pitch_mean_deg=float(pitch.mean()), n_samples=int(mask.sum()),
                    window_s=float(t[mask][-1] - t[mask][0]) if mask.sum() > 1 else 0.0)


def efficiency_pct(var_off: float, var_on: float) -> float:
    """Stabilisation efficiency (var_off - var_on) / var_off in percent (NaN if var_off = 0)."""
    if not var_off > 0.0:
        return float('nan')
    return 100.0 * (var_off - var_on) / var_off


# ---------------------------------------------------------------------- confidence intervals
def variance_dof(x: NDArray[np.float64] | Sequence[float], *, c: float = SOKAL_C) -> tuple[float, float, int, bool]:
    """Effective degrees of freedom of the sample variance of a correlated record.

    tau_var = 1 + 2 sum_{k=1}^{M} rho_k^2 (Bartlett: Var(s^2) = 2 sigma^4 tau_var / n for a
    Gaussian process), rho_k the sample autocorrelation (FFT, biased estimator), M the
    smallest lag with M >= c tau_var(M) (Sokal's automatic window).

    Returns (nu = n / tau_var, tau_var in samples, M, reliable); ``reliable`` is False when
    the window reached the end of the record before the rule was met (record too short
    for its correlation time: the interval is then only indicative).
    """
    x = np.asarray(x, dtype=np.float64)
    n = x.size
    if n < 2:
        return 1.0, float(max(n, 1)), 0, False
    d = x - x.mean()
    c0 = float(d @ d) / n
    if not c0 > 0.0:
        return float(n), 1.0, 0, True
    nfft = 1 << int(2 * n - 1).bit_length()
    spec = np.fft.rfft(d, nfft)
    acov = np.fft.irfft(spec.real ** 2 + spec.imag ** 2, nfft)[:n] / n
    rho2 = (acov / c0) ** 2
    cum = 1.0 + 2.0 * np.cumsum(rho2[1:])  # tau(M) for M = 1 .. n-1
    lags = np.arange(1, n)
    ok = np.nonzero(lags >= c * cum)[0]
    if ok.size:
        m = int(ok[0])
        tau, window, reliable = float(cum[m]), int(lags[m]), True
    else:
        tau, window, reliable = float(cum[-1]), n - 1, False
    tau = max(tau, 1.0)
    return n / tau, tau, window, reliable


@dataclass(frozen=True)
class VarianceCI:
    """A variance estimate with its confidence interval."""

    value: float
    lo: float
    hi: float
    nu: float  # effective degrees of freedom n / tau_var
    tau: float  # tau_var (samples)
    reliable: bool


def variance_ci(x: NDArray[np.float64] | Sequence[float], *, level: float = CI_LEVEL, scale: float = 1.0) -> VarianceCI:
    """Variance (about the mean, np.var) of ``x`` times ``scale``, with its ``level`` interval
    from nu s^2 / sigma^2 ~ chi^2_nu, nu = n / tau_var (:func:`variance_dof`)."""
    from scipy.special import chdtri  # chi^2 quantile by survival probability (lighter than scipy.stats)

    x = np.asarray(x, dtype=np.float64)
    value = float(np.var(x)) * scale
    nu, tau, _, reliable = variance_dof(x)
    a = 0.5 * (1.0 - level)
    lo = value * nu / float(chdtri(nu, a))  # chi^2_nu quantile 1 - a
    hi = value * nu / float(chdtri(nu, 1.0 - a))  # chi^2_nu quantile a
    return VarianceCI(value, lo, hi, nu, tau, reliable)


def ratio_ci(num: VarianceCI, den: VarianceCI, *, level: float = CI_LEVEL) -> tuple[float, float, float]:
    """Ratio num/den of two variances and its interval: (r_hat / r) ~ F(nu_num, nu_den),
    the records taken as independent (for one sea seed they are positively correlated,
    which makes this interval conservative)."""
    from scipy.special import fdtri  # F quantile

    if not den.value > 0.0:
        return float('nan'), float('nan'), float('nan')
    r = num.value / den.value
    a = 0.5 * (1.0 - level)
    lo = r / float(fdtri(num.nu, den.nu, 1.0 - a))
    hi = r / float(fdtri(num.nu, den.nu, a))
    return r, lo, hi


def efficiency_ci(on: VarianceCI, off: VarianceCI, *, level: float = CI_LEVEL) -> tuple[float, float, float]:
    """Stabilisation efficiency 100 (1 - var_on/var_off) (%) and its interval."""
    _, lo, hi = ratio_ci(on, off, level=level)
    return efficiency_pct(off.value, on.value), 100.0 * (1.0 - hi), 100.0 * (1.0 - lo)
