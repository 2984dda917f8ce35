"""Fit the lqg/mpc laws' disturbance models (docs/explanation/reference_laws.md 2): OFF runs of the
realistic preset on training seeds (never the scored ones), the 1-DOF row's residual moment
E = I rate' - U0 b22 rate + zG W angle (what the law's Kalman filter sees as the disturbance),
a band-pass resonator fitted to its PSD per condition and to all conditions pooled.

    bash tools/with-env.sh python tools/fit_law_disturbance.py [--seeds 101 102] [--duration 200]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from auv_sil.bounds.disturbance import fit_resonator
from auv_sil.sim.engine import run
from auv_sil.sim.scenario import Scenario, core_params


def residuals(s: Scenario) -> tuple[np.ndarray, np.ndarray, float]:
    rec = run(s, record=True).record
    vp = core_params(s).plant.vehicle
    a, b = vp.lateral_matrices()
    c, d = vp.vertical_matrices()
    dt = s.control_period
    p, q = rec.nu[:, 3], rec.nu[:, 4]
    zgw = vp.zG * vp.W
    e_r = a[1][1] * np.gradient(p, dt) - vp.U0 * b[1][1] * p + zgw * np.sin(rec.phi)
    e_p = c[1][1] * np.gradient(q, dt) - vp.U0 * d[1][1] * q + zgw * np.sin(rec.theta)
    w = rec.t >= s.statistics_from_s
    return e_r[w], e_p[w], dt


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument('--seeds', type=int, nargs='+', default=[101, 102])
    ap.add_argument('--duration', type=float, default=200.0)
    a = ap.parse_args()
    pooled: dict[str, list[np.ndarray]] = {'roll': [], 'pitch': []}
    print('| depth | gamma | axis | w0 (rad/s) | zeta | std (N m) |')
    print('|---:|---:|---|---:|---:|---:|')
    for depth in (5.0, 10.0):
        for gam in (45.0, 90.0, 135.0):
            recs: dict[str, list[np.ndarray]] = {'roll': [], 'pitch': []}
            for seed in a.seeds:
                s = Scenario.from_mapping(
                    {
                        'preset': 'realistic',
                        'mode': 'off',
                        'depth_m': depth,
                        'encounter_deg': gam,
                        'seed': seed,
                        'duration_s': a.duration,
                        'transient_s': 50.0,
                    }
                )
                er, ep, dt = residuals(s)
                recs['roll'].append(er)
                recs['pitch'].append(ep)
            for axis in ('roll', 'pitch'):
                r = fit_resonator(recs[axis], dt)
                pooled[axis] += [x / math.sqrt(np.var(x)) for x in recs[axis]]
                print(
                    f'| {depth:g} | {gam:g} | {axis} | {r.w0:.3f} | {r.zeta:.3f} | {math.sqrt(r.variance):.1f} |',
                    flush=True,
                )
    for axis in ('roll', 'pitch'):
        r = fit_resonator(pooled[axis], dt)
        print(f'| pooled (unit variance) | | {axis} | {r.w0:.3f} | {r.zeta:.3f} | - |')


if __name__ == '__main__':
    main()
