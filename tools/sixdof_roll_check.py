"""Uncontrolled roll and pitch of the 6-DOF NPS AUV II in the paper's sea (docs/explanation/sixdof.md 7).

Two independent estimates of the fins-fixed (no stabiliser) roll and pitch variance:

- ``linear``: frequency domain. Per wave component: the complex Froude-Krylov + diffraction
  wrench and the fin orbital flow at the vehicle moving at U0, through
  (i w_e I - A)^-1 B of the linearised 6-DOF (``sixdof.jacobian``). No autopilots.
- With ``--fins seed`` the NPS AUV II planes are kept (``with_seed_fins()``), and their lift
  on the orbital flow is added to the hull wrench (``sixdof.kept_planes_flow_wrench``).
- ``time``: time domain, the nonlinear 6-DOF (compiled RK4, h = 0.05 s, wrench and fin flow
  held over each step). The vehicle is at its actual pose, with the heading autopilot
  (psi_d = 0) and the depth hold (z_d = the depth). The variance is taken over
  [transient, duration].

Usage: python tools/sixdof_roll_check.py {linear|time} [--depth 5] [--encounter 90]
       [--fins mss|seed] [--no-fin-flow] [--duration 300] [--transient 50]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from auv_plant import sixdof as s
from auv_plant import sixdof_jit as sj
from auv_waves.fk_loads import FKLoadParams, FroudeKrylovLoads
from auv_waves.params import WaveParams
from auv_waves.sea import regular_sea, sea_from_params

U0 = 1.832


def _setup(args: argparse.Namespace):
    p = s.SixDofParams().with_seed_fins() if args.fins == 'seed' else s.SixDofParams()
    sea = sea_from_params(WaveParams(encounter_deg=args.encounter, nominal_depth=args.depth))
    fins = np.stack([p.fin_x, p.fin_y, np.zeros(4)], axis=1)
    return p.validate(), sea, fins, s.plane_positions(p)


def linear(args: argparse.Namespace) -> tuple[float, float]:
    """(var roll, var pitch) in deg^2 from the linearised 6-DOF, component by component."""
    p, sea, fins, planes = _setup(args)
    n0 = s.propeller_rpm_for_speed(U0, p)
    a, b = s.jacobian(
        s.state_vector(eta=[0, 0, args.depth, 0, 0, 0], nu=[U0, 0, 0, 0, 0, 0], rpm=n0), s.input_vector(rpm=n0), p
    )
    we = sea.encounter_frequency(U0, math.radians(args.encounter))
    var_r = var_p = 0.0
    for i in range(sea.n_components):
        comp = regular_sea(sea.amplitude[i], sea.omega[i], sea.phase[i], sea.direction, sea.g)
        loads = FroudeKrylovLoads(comp, FKLoadParams.from_sixdof(p, n_axial=12))

        def at(t: float) -> tuple[np.ndarray, np.ndarray]:
            eta = [U0 * t, 0.0, args.depth, 0.0, 0.0, 0.0]
            flow = loads.flow_at(t, eta, fins).reshape(-1) if not args.no_fin_flow else np.zeros(12)
            wrench = loads.wrench(t, eta)
            if p.planes_kept and not args.no_fin_flow:
                wrench = wrench + s.kept_planes_flow_wrench([U0, 0, 0, 0, 0, 0], loads.flow_at(t, eta, planes), p)
            return wrench, flow

        w0, f0 = at(0.0)
        w1, f1 = at(math.pi / (2.0 * we[i]))  # a quarter encounter period later
        rhs = b[:, s.IU.TAU] @ (w0 - 1j * w1) + b[:, s.IU.FLOW] @ (f0 - 1j * f1)
        x = np.linalg.solve(1j * we[i] * np.eye(s.N_STATE) - a, rhs)
        var_r += 0.5 * abs(x[s.IX.PHI]) ** 2
        var_p += 0.5 * abs(x[s.IX.THETA]) ** 2
    return math.degrees(1.0) ** 2 * var_r, math.degrees(1.0) ** 2 * var_p


def time_domain(args: argparse.Namespace) -> tuple[float, float, dict[str, float]]:
    """(var roll, var pitch) in deg^2 and a few statistics from the nonlinear 6-DOF run."""
    p, sea, fins, planes = _setup(args)
    n0 = s.propeller_rpm_for_speed(U0, p)
    loads = FroudeKrylovLoads(sea, FKLoadParams.from_sixdof(p, n_axial=12))
    k = sj.pack(p)
    h = 0.05
    x = s.state_vector(eta=[0, 0, args.depth, 0, 0, 0], nu=[U0, 0, 0, 0, 0, 0], rpm=n0)
    depth_hold, heading = s.DepthHold(z_d=args.depth), s.HeadingAutopilotParams()
    n = int(round(args.duration / h))
    rec = np.empty((n, s.N_STATE))
    for j in range(n):
        t = j * h
        tau = loads.wrench(t, x[:6])
        flow = loads.flow_at(t, x[:6], fins) if not args.no_fin_flow else np.zeros((4, 3))
        if p.planes_kept and not args.no_fin_flow:
            tau = tau + s.kept_planes_flow_wrench(x[6:12], loads.flow_at(t, x[:6], planes), p)
        rot = s._rot_and_t(x[3], x[4], x[5])[0]
        u = s.input_vector(
            delta_r=s.heading_autopilot(x[s.IX.PSI], x[s.IX.R], 0.0, heading),
            delta_t=depth_hold.step(x[s.IX.D], x[s.IX.THETA], x[s.IX.Q], h, float(rot[2] @ x[6:9])),
            rpm=n0,
            tau_ext=tau,
            v_flow=flow,
        )
        sj.rk4(x, u, h, k, 1)
        rec[j] = x
    sel = rec[int(round(args.transient / h)) :]
    stats = {
        'depth_min': float(sel[:, s.IX.D].min()),
        'depth_max': float(sel[:, s.IX.D].max()),
        'psi_std_deg': float(np.degrees(sel[:, s.IX.PSI]).std()),
        'u_mean': float(sel[:, s.IX.U].mean()),
    }
    return (float(np.var(np.degrees(sel[:, s.IX.PHI]))), float(np.var(np.degrees(sel[:, s.IX.THETA]))), stats)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('mode', choices=('linear', 'time'))
    ap.add_argument('--depth', type=float, default=5.0)
    ap.add_argument('--encounter', type=float, default=90.0)
    ap.add_argument('--fins', choices=('mss', 'seed'), default='mss')
    ap.add_argument('--no-fin-flow', action='store_true')
    ap.add_argument('--duration', type=float, default=300.0)
    ap.add_argument('--transient', type=float, default=50.0)
    args = ap.parse_args()
    t0 = time.perf_counter()
    label = (
        f'{args.mode}: {args.depth:g} m, {args.encounter:g} deg, fins {args.fins}, '
        f'fin flow {"off" if args.no_fin_flow else "on"}'
    )
    if args.mode == 'linear':
        vr, vp = linear(args)
        print(f'{label}: var roll {vr:.4f} deg^2, var pitch {vp:.4f} deg^2 ({time.perf_counter() - t0:.0f} s)')
    else:
        vr, vp, st = time_domain(args)
        print(
            f'{label}: var roll {vr:.4f} deg^2, var pitch {vp:.4f} deg^2; depth '
            f'{st["depth_min"]:.2f}..{st["depth_max"]:.2f} m, psi std {st["psi_std_deg"]:.2f} deg, '
            f'mean u {st["u_mean"]:.3f} m/s ({time.perf_counter() - t0:.0f} s)'
        )


if __name__ == '__main__':
    main()
