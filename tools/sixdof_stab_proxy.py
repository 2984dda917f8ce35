"""Proxy stabiliser with the depth hold on the 6-DOF (docs/explanation/sixdof.md section 5).

A PD stabiliser (not a shipped law) on roll and pitch through the four fins,
K_d = -(6500 phi + 5000 p), M_d = -(20000 theta + 30000 q), allocated by pseudo-inverse on
the fins' linear lift at U0, with angles limited to 20 deg. It runs together with the
heading autopilot and, optionally, the depth hold (start 6 m, z_d = 5 m), in the paper's
sea at 5 m in beam seas for 300 s; the statistics are taken over [50, 300] s.

Usage: python tools/sixdof_stab_proxy.py {mss|seed} STAB(0|1) DEPTH_HOLD(0|1)
"""

from __future__ import annotations

import math
import sys

import numpy as np

from auv_plant import sixdof as s
from auv_plant import sixdof_jit as sj
from auv_waves.fk_loads import FKLoadParams, FroudeKrylovLoads
from auv_waves.params import WaveParams
from auv_waves.sea import sea_from_params

U0 = 1.832


def main() -> None:
    fins_mode, stab_on, dh_on = sys.argv[1], sys.argv[2] == '1', sys.argv[3] == '1'
    p = s.SixDofParams().with_seed_fins() if fins_mode == 'seed' else s.SixDofParams()
    n0 = s.propeller_rpm_for_speed(U0)
    sea = sea_from_params(WaveParams(encounter_deg=90.0, nominal_depth=5.0))
    loads = FroudeKrylovLoads(sea, FKLoadParams.from_sixdof(p, n_axial=8, n_radial=4, n_azimuth=12))
    k = sj.pack(p)
    h = 0.05
    fins = np.stack([p.fin_x, p.fin_y, np.zeros(4)], axis=1)
    planes = s.plane_positions(p)
    gain = 0.5 * p.rho * np.asarray(p.fin_lift_area) * U0**2
    sgn = np.array([1.0, 1.0, -1.0, -1.0])
    # f_i = s_i alpha_i gives Fz_i = gain_i f_i; rows K = sum y Fz, M = -sum x Fz
    alloc = np.linalg.pinv(np.vstack([np.asarray(p.fin_y) * gain, -np.asarray(p.fin_x) * gain]))
    x = s.state_vector(eta=[0, 0, 6.0, 0, 0, 0], nu=[U0, 0, 0, 0, 0, 0], rpm=n0)
    depth_hold, heading = s.DepthHold(z_d=5.0), s.HeadingAutopilotParams()
    n = int(300 / h)
    rec = np.empty((n, s.N_STATE))
    amax = math.radians(20)
    for j in range(n):
        t = j * h
        tau = loads.wrench(t, x[:6])
        flow = loads.flow_at(t, x[:6], fins)
        if p.planes_kept:
            tau = tau + s.kept_planes_flow_wrench(x[6:12], loads.flow_at(t, x[:6], planes), p)
        if stab_on:
            kd = -(6500 * x[s.IX.PHI] + 5000 * x[s.IX.P])
            md = -(20000 * x[s.IX.THETA] + 30000 * x[s.IX.Q])
            a_cmd = np.clip(sgn * (alloc @ np.array([kd, md])), -amax, amax)
        else:
            a_cmd = np.zeros(4)
        om_cmd = np.clip((a_cmd - x[12:16]) / 0.2, -1.0, 1.0)
        rot = s._rot_and_t(x[3], x[4], x[5])[0]
        trim = depth_hold.step(x[2], x[4], x[10], h, float(rot[2] @ x[6:9])) if dh_on else 0.0
        u = s.input_vector(
            omegadot=(om_cmd - x[16:20]) / h,
            delta_r=s.heading_autopilot(x[5], x[11], 0.0, heading),
            delta_t=trim,
            rpm=n0,
            tau_ext=tau,
            v_flow=flow,
        )
        sj.rk4(x, u, h, k, 1)
        rec[j] = x
    sel = rec[int(50 / h) :]
    print(
        f'{fins_mode} stabiliser {stab_on} depth hold {dh_on}: roll var '
        f'{np.var(np.degrees(sel[:, 3])):.4f}, pitch var {np.var(np.degrees(sel[:, 4])):.4f} deg^2; '
        f'depth at 50 s {rec[int(50 / h) - 1, 2]:.2f} m, range {sel[:, 2].min():.2f}..{sel[:, 2].max():.2f} m; '
        f'max |alpha| {np.degrees(np.abs(sel[:, 12:16]).max()):.1f} deg'
    )


if __name__ == '__main__':
    main()
