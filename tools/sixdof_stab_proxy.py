"""Proxy stabiliser with the depth hold on the 6-DOF (docs/sixdof.md section 5).

A PD stabiliser (not a shipped law) on roll and pitch through the four fins,
K_d = -(6500 phi + 5000 p), M_d = -(20000 theta + 30000 q), allocated by pseudo-inverse on
the fins' linear lift at U0, with angles limited to 20 deg. It runs together with the
heading autopilot and, optionally, the depth hold (start 6 m, z_d = 5 m), in the paper's
sea at 5 m in beam seas for 300 s; the statistics are taken over [50, 300] s.

Usage: python tools/sixdof_stab_proxy.py {mss|seed} STAB(0|1) DEPTH_HOLD(0|1)
import numpy as np, math, sys, time
from auv_plant import sixdof as s, sixdof_jit as sj
from auv_waves.fk_loads import FKLoadParams, FroudeKrylovLoads
from auv_waves.params import WaveParams
from auv_waves.sea import sea_from_params
fins_mode, stab_on, dh_on = sys.argv[1], sys.argv[2] == '1', sys.argv[3] == '1'
p = s.SixDofParams().with_seed_fins() if fins_mode == 'seed' else s.SixDofParams()
U0 = 1.832; n0 = s.propeller_rpm_for_speed(U0)
sea = sea_from_params(WaveParams(encounter_deg=90.0, nominal_depth=5.0))
loads = FroudeKrylovLoads(sea, FKLoadParams.from_sixdof(p, n_axial=8, n_radial=4, n_azimuth=12))
k = sj.pack(p); h = 0.05
fins = np.stack([p.fin_x, p.fin_y, np.zeros(4)], axis=1); planes = s.plane_positions(p)
g = 0.5 * p.rho * np.asarray(p.fin_lift_area) * U0 ** 2
sgn = np.array([1, 1, -1, -1.0])
# f_i = s_i alpha_i -> Fz_i = g_i f_i ; rows K, M
Bm = np.vstack([np.asarray(p.fin_y) * g, -np.asarray(p.fin_x) * g])
Bp = np.linalg.pinv(Bm)
x = s.state_vector(eta=[0, 0, 6.0, 0, 0, 0], nu=[U0, 0, 0, 0, 0, 0], rpm=n0)
dh, hp = s.DepthHold(z_d=5.0), s.HeadingAutopilotParams()
n = int(300 / h); rec = np.empty((n, s.N_STATE)); amax = math.radians(20)
for j in range(n):
    t = j * h
    tau = loads.wrench(t, x[:6]); flow = loads.flow_at(t, x[:6], fins)
    if p.planes_kept:
        tau = tau + s.kept_planes_flow_wrench(x[6:12], loads.flow_at(t, x[:6], planes), p)
    if stab_on:
        kd = -(6500 * x[3] + 5000 * x[9]); md = -(20000 * x[4] + 30000 * x[10])
        f_cmd = Bp @ np.array([kd, md]); a_cmd = np.clip(sgn * f_cmd, -amax, amax)
    else:
        a_cmd = np.zeros(4)
    om_cmd = np.clip((a_cmd - x[12:16]) / 0.2, -1.0, 1.0)
    omegadot = (om_cmd - x[16:20]) / h
    rot = s._rot_and_t(x[3], x[4], x[5])[0]
    dt_cmd = dh.step(x[2], x[4], x[10], h, float(rot[2] @ x[6:9])) if dh_on else 0.0
    u = s.input_vector(omegadot=omegadot, delta_r=s.heading_autopilot(x[5], x[11], 0.0, hp), delta_t=dt_cmd,
                       rpm=n0, tau_ext=tau, v_flow=flow)
    sj.rk4(x, u, h, k, 1); rec[j] = x
sel = rec[int(50 / h):]
print(fins_mode, 'stab', stab_on, 'depthhold', dh_on, 'roll var %.4f pitch var %.4f deg2; depth at 50 s %.2f, %.2f..%.2f, end %.2f; max |alpha| %.1f deg' % (
    np.var(np.degrees(sel[:, 3])), np.var(np.degrees(sel[:, 4])), rec[int(50/h)-1, 2], sel[:, 2].min(), sel[:, 2].max(), sel[-1, 2], np.degrees(np.abs(sel[:, 12:16]).max())), flush=True)
