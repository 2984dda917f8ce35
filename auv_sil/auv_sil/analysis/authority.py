"""The fin-authority bound: what the four fins can do against what they must cancel.

For each condition (depth, encounter angle, speed) an uncontrolled (OFF) in-process run
gives the moments that act on roll and pitch with the fins still; the fins' largest steady
lift moment within their angle limit at that speed (``auv_core.fin_lift.fin_authority``,
the seed's fins and arms) is the bound any controller on this vehicle is up against.

The moments the fins must cancel to hold the vehicle level (phi = p = 0, theta = q = 0),
from the plant's linear lateral and vertical equations (``VehicleParams.lateral_matrices``,
``vertical_matrices``, docs/explanation/model.md [2], [3]):

    roll:  D_K = K_wave + U0 (b21 v + b23 r) - (a21 v_dot + a23 r_dot)
    pitch: D_M = M_wave + U0 d21 w - c21 w_dot

(the restoring moments vanish at zero attitude). ``K_wave``, ``M_wave`` are the wave node's
moments; the rest is the coupling from sway, yaw and heave. Their std and peak over the
statistics window are reported beside the authority; the ratio peak / authority above 1
means no controller within the limits can hold the vehicle level at the peaks.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from dataclasses import dataclass

import numpy as np

from auv_core.fin_lift import FinLiftParams, fin_authority
from auv_sil.sim.engine import run as run_engine
from auv_sil.sim.scenario import ControlMode, Scenario, core_params

__all__ = ['AuthorityRow', 'authority_row', 'authority_rows', 'format_authority']


@dataclass(frozen=True)
class AuthorityRow:
    """One condition: the fins' bound and the moments to cancel (N m)."""

    depth_m: float
    encounter_deg: float
    speed: float
    H13: float
    roll_authority: float  # max |K| of the fins' lift within +-angle_max (M free)
    pitch_authority: float  # max |M| (K free)
    roll_wave_std: float
    roll_wave_peak: float
    roll_total_std: float  # D_K: wave + coupling
    roll_total_peak: float
    pitch_wave_std: float
    pitch_wave_peak: float
    pitch_total_std: float  # D_M
    pitch_total_peak: float

    @property
    def roll_ratio(self) -> float:
        """Peak of D_K over the roll authority (> 1: the peaks are out of reach)."""
        return self.roll_total_peak / self.roll_authority if self.roll_authority > 0 else float('inf')

    @property
    def pitch_ratio(self) -> float:
        return self.pitch_total_peak / self.pitch_authority if self.pitch_authority > 0 else float('inf')


def authority_row(s: Scenario) -> AuthorityRow:
    """The bound and the moments of scenario ``s`` (run with the fins still: mode OFF)."""
    off = dataclasses.replace(s, mode=ControlMode.OFF).validate()
    res = run_engine(off, record=True)
    rec = res.record
    assert rec is not None
    p = core_params(off)
    vp = p.plant.vehicle
    a, b = vp.lateral_matrices()
    c, d = vp.vertical_matrices()
    tc = off.control_period
    nu = rec.nu
    acc = np.gradient(nu, tc, axis=0)  # central differences (one-sided at the ends)
    u0 = vp.U0
    d_k = (rec.wave_roll_moment + u0 * (b[1][0] * nu[:, 1] + b[1][2] * nu[:, 5])
           - (a[1][0] * acc[:, 1] + a[1][2] * acc[:, 5]))
    d_m = rec.wave_pitch_moment + u0 * d[1][0] * nu[:, 2] - c[1][0] * acc[:, 2]
    window = rec.t >= off.statistics_from_s - 1e-12
    auth = fin_authority(FinLiftParams.seed_fins(), u0, p.plant.actuator.angle_max)

    def stats(x: np.ndarray) -> tuple[float, float]:
        x = x[window]
        return float(np.std(x)), float(np.max(np.abs(x)))

    kw_std, kw_peak = stats(rec.wave_roll_moment)
    kt_std, kt_peak = stats(d_k)
    mw_std, mw_peak = stats(rec.wave_pitch_moment)
    mt_std, mt_peak = stats(d_m)
    return AuthorityRow(depth_m=off.depth_m, encounter_deg=off.encounter_deg, speed=u0, H13=off.H13,
                        roll_authority=auth.roll_max, pitch_authority=auth.pitch_max,
                        roll_wave_std=kw_std, roll_wave_peak=kw_peak, roll_total_std=kt_std,
                        roll_total_peak=kt_peak, pitch_wave_std=mw_std, pitch_wave_peak=mw_peak,
                        pitch_total_std=mt_std, pitch_total_peak=mt_peak)


def authority_rows(base: Scenario, *, depths: Iterable[float], encounters: Iterable[float],
                   speeds: Iterable[float], progress: Callable[[int, AuthorityRow], None] | None = None
                   ) -> list[AuthorityRow]:
    """One row per (speed, depth, encounter angle), from ``base``; ``progress(i, row)`` after
    each (i from 1), so that a caller can say how far it is."""
    rows = []
    for u in speeds:
        for h in depths:
            for g in encounters:
                rows.append(authority_row(base.replace(speed=u, depth_m=h, encounter_deg=g)))
                if progress is not None:
                    progress(len(rows), rows[-1])
    return rows


def format_authority(rows: Iterable[AuthorityRow]) -> str:
    """A Markdown table: authority, moment std and peak, peak / authority (N m)."""
    lines = ['| U0 (m/s) | depth (m) | gamma (deg) | roll authority | roll wave std / peak | roll wave+coupling '
             'std / peak | peak / authority | pitch authority | pitch wave std / peak | pitch wave+coupling '
             'std / peak | peak / authority |',
             '|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|']
    for r in rows:
        lines.append(
            f'| {r.speed:g} | {r.depth_m:g} | {r.encounter_deg:g} | {r.roll_authority:.1f} | '
            f'{r.roll_wave_std:.1f} / {r.roll_wave_peak:.1f} | {r.roll_total_std:.1f} / {r.roll_total_peak:.1f} | '
            f'{r.roll_ratio:.2f} | {r.pitch_authority:.1f} | {r.pitch_wave_std:.1f} / {r.pitch_wave_peak:.1f} | '
            f'{r.pitch_total_std:.1f} / {r.pitch_total_peak:.1f} | {r.pitch_ratio:.2f} |')
    return '\n'.join(lines)
