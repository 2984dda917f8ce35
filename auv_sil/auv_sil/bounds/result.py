"""The result of a bound (both bounds return one)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

__all__ = ['BoundResult']


@dataclass(frozen=True)
class BoundResult:
    """One bound of one scenario (condition and seed).

    Efficiencies in percent, 100 (1 - var / var_off), variances in deg^2 over the
    statistics window, as ``auv_sil.sim.stats``. ``fin_angle`` (n, 4) rad at the times ``t``
    (s) is the fin sequence the bound found (the QP's optimum, or the LQG's simulated fins).
    ``extra`` holds the bound's own figures (model check, replay, solver, rho, ...).
    """

    kind: str  # 'preview' or 'causal'
    label: str  # the scenario's label
    roll_eff_pct: float
    pitch_eff_pct: float
    roll_var_deg2: float
    pitch_var_deg2: float
    roll_var_off_deg2: float
    pitch_var_off_deg2: float
    t: NDArray[np.float64]
    fin_angle: NDArray[np.float64]
    extra: dict[str, float | str] = field(default_factory=dict)

    def summary(self) -> dict[str, float | str]:
        """Flat scalars (for a table or CSV row)."""
        out: dict[str, float | str] = {
            'kind': self.kind, 'label': self.label, 'roll_eff_pct': self.roll_eff_pct,
            'pitch_eff_pct': self.pitch_eff_pct, 'roll_var_deg2': self.roll_var_deg2,
            'pitch_var_deg2': self.pitch_var_deg2, 'roll_var_off_deg2': self.roll_var_off_deg2,
            'pitch_var_off_deg2': self.pitch_var_off_deg2}
        out.update(self.extra)
        return out
