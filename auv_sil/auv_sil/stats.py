"""Statistics of a run: roll/pitch variance and the paper's stabilisation efficiency.

One implementation, used by the in-process engine, the graph runner (on the bags) and the
report, so every table of the bench is computed the same way.

- variance: of the angle about its own mean over the statistics window t >= transient,
  in deg^2 (the paper's Tables II and III print "angle variance /deg", read as deg^2);
- significant amplitude: 2 sigma (half the significant double amplitude 4 sigma of a
  narrow-banded Gaussian record; ITTC usage);
- stabilisation efficiency (section 6): (var_off - var_on) / var_off, in percent, against
  the uncontrolled run of the same condition and sea.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = ['RunStats', 'run_stats', 'efficiency_pct']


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
