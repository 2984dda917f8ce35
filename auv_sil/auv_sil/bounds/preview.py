"""The perfect-preview bound: the constrained optimum of the fins against the OFF run's
disturbance, a convex QP solved with OSQP (issue 25, item 1a; method in ``docs/explanation/bounds.md``).

Given the OFF run of one condition and seed, the roll and pitch of the linear axis models
(``disturbance.AxisModel``) are

    phi   = phi_D   + G_phi   * g,     theta = theta_D + G_theta * g,     g = [Z K M] = L f

with phi_D, theta_D the models driven by the OFF record's disturbance and g the fins'
lift. L (3 x 4) is the allocation: fin i at (x_i, y_i) lifts Fz_i = s_i q f_i,
q = (rho/2) U0^2 S C_La, f_i = sin(alpha_i) cos(alpha_i), so Z = sum Fz_i, K = sum y_i Fz_i,
M = -sum x_i Fz_i: every fin's lift enters both moments, and the four fins' angle limits are
shared by roll and pitch (``allocation='shared'``, the true bound). ``'per_axis'`` solves
roll alone and pitch alone, each with all the fins' limits (optimistic).

The fins' lift shapes f_i are piecewise linear between knots at ``qp_rate_hz`` (the
models' response is exact for such an input: first-order hold). The constraints are a
convex relaxation of the servo's reachable set (so the QP stays a bound):

    |f_i| <= sin(a_max) cos(a_max)                      (the angle stops)
    |f_i(j+1) - f_i(j)| <= rate_max dt                  (|df/dt| = |cos 2 alpha| |alpha'|)
    |f_i + T f_i'| <= a_max at both ends of each piece  (servo mode: the lag's reference
                                                         r = alpha + T alpha' is clipped to
                                                         the stops; f + T f' <= alpha + T alpha')

with f_i = 0 at the start (the fins start still, as in the OFF run). The cost is the mean
square of roll and of pitch over the statistics window, each over its OFF variance, so the
QP maximises the sum of the two efficiencies.

``replay`` plays the optimal fin angles alpha_i = asin(2 f_i) / 2 open loop through the
nonlinear plant (the servo's reference r = alpha + T alpha', as a rate command), which
checks the linear model: the replay's efficiency must agree with the QP's.

With the ideal actuator (the paper preset) the fins have no limits: the QP has no
inequality and cancels the disturbance (100 % in the linear model); with no steady lift
(the paper's zero-speed fins) the decision variables are the fins' forces directly.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from auv_core.spec import check_fields, param
from auv_core.actuator import ActuatorMode

from auv_sil.bounds.disturbance import (
    MODELS,
    AxisModel,
    BoundsError,
    OffRun,
    axis_model,
    foh_matrices,
    off_run,
    reaction,
    simulate,
)
from auv_sil.bounds.result import BoundResult
from auv_sil.sim.engine import build_cores
from auv_sil.sim.scenario import Scenario, core_params

__all__ = ['PreviewParams', 'FinLimits', 'PreviewSolution', 'fin_limits', 'allocation',
           'solve_preview', 'preview_bound', 'replay', 'ALLOCATIONS']

Array = NDArray[np.float64]
ALLOCATIONS = ('shared', 'per_axis')


@dataclass(frozen=True)
class PreviewParams:
    """How the perfect-preview QP is set up and solved."""

    qp_rate_hz: float = param(20.0, unit='Hz', low=1.0, high=100.0,
                              doc='knot rate of the piecewise-linear fin sequence (QP decimation)',
                              source='benchmarking-laws.md: decimating to 10-20 Hz keeps the QP small')
    model: str = param('block', choices=MODELS,
                       doc="axis model: 'row' (1-DOF I phi'' + d phi' + k phi = D + u) or 'block' (the "
                           "coupled sway-roll-yaw / heave-pitch linearisation)",
                       source='docs/explanation/bounds.md: block reproduces the replay closer (measured)')
    allocation: str = param('shared', choices=ALLOCATIONS,
                            doc="'shared': roll and pitch share the four fins' limits (the true bound); "
                                "'per_axis': each axis alone within the full limits (optimistic)",
                            source='issue 25: the four fins share their stops')
    reaction: bool = param(True, doc='the fins\' model includes the wave loads\' reaction to the motion '
                           '(added inertia, linearised drag; disturbance.reaction)',
                           source='docs/explanation/bounds.md: without it the replay misses the QP by ~15 points in pitch')
    servo_reference_limit: bool = param(True, doc='constrain the servo lag\'s reference alpha + T alpha\' '
                                        'to the stops (servo mode)', source='auv_plant.fin_actuator')
    eps: float = param(1.0e-5, low=1.0e-10, high=1.0e-2, doc='OSQP eps_abs = eps_rel',
                       source='measured: 1e-5 and 1e-6 agree to 0.001 point (docs/explanation/bounds.md)')
    max_iter: int = param(200000, low=100, high=10000000, doc='OSQP iteration limit',
                          source='ASSUMPTION')

    def validate(self) -> PreviewParams:
        check_fields(self, error=BoundsError, prefix='PreviewParams.')
        return self


@dataclass(frozen=True)
class FinLimits:
    """The fins' limits as the QP sees them; None: no limit (the ideal actuator)."""

    shape_max: float | None  # max |f| (sin cos of the stop angle, or None)
    rate_max: float | None  # rad/s
    angle_max: float | None  # rad, the servo reference's stop
    time_constant: float  # s (servo lag; 0: none)
    lift: str  # 'sincos' (f = sin cos alpha) or 'force' (f is the fin force, N)


def fin_limits(s: Scenario) -> FinLimits:
    """The limits of scenario ``s``'s actuator (the plant's ``ActuatorParams``)."""
    p = core_params(s).plant
    ap = p.actuator
    lift = 'sincos' if p.fins.steady_lift else 'force'
    if ap.mode is ActuatorMode.IDEAL:
        return FinLimits(None, None, None, 0.0, lift)
    if lift == 'force':
        raise BoundsError(f'actuator = {ap.mode.name.lower()} without steady_lift: allowed a limited or servo '
                          'actuator only with steady_lift = true (the zero-speed flapping force is not a '
                          'linear function of the fin angle), or the ideal actuator')
    tc = ap.time_constant if ap.mode is ActuatorMode.SERVO else 0.0
    return FinLimits(math.sin(ap.angle_max) * math.cos(ap.angle_max), ap.rate_max, ap.angle_max, tc, lift)


def allocation(s: Scenario) -> Array:
    """(3, 4) L: [Z K M] = L f (N, N m) of the fins' lift shapes f (or forces)."""
    p = core_params(s).plant
    fins = p.fins
    gain = fins.lift_gain * p.vehicle.U0 ** 2 if fins.steady_lift else 1.0
    fz = fins.mounting_sign * gain
    pos = fins.positions
    return np.stack([fz, pos[:, 1] * fz, -pos[:, 0] * fz])


@dataclass(frozen=True)
class PreviewSolution:
    """The QP's optimum: knots, fin shapes, the linear model's angles (rad) at the ticks."""

    t_knots: Array
    f_knots: Array  # (N, 4)
    phi: Array  # (n,) linear model, at the record's ticks
    theta: Array
    phi_d: Array  # (n,) the linear models driven by the disturbance alone
    theta_d: Array
    status: str
    solve_s: float
    iterations: int


def _disturbed(model: AxisModel, off: OffRun) -> Array:
    x = simulate(model.A, model.B_ext, model.exogenous(off), off.dt)
    return x @ model.C


def solve_preview(off: OffRun, roll: AxisModel, pitch: AxisModel, L: Array, limits: FinLimits,
                  params: PreviewParams = PreviewParams(), *, weights: tuple[float, float] | None = None,
                  phi_d: Array | None = None, theta_d: Array | None = None) -> PreviewSolution:
    """The QP of the module docstring. ``weights`` (roll, pitch) default to the inverse OFF
    variances of the linear models (``(1, 0)``: roll alone, ``(0, 1)``: pitch alone)."""
    import osqp

    params.validate()
    dt = off.dt
    m = int(round(1.0 / (params.qp_rate_hz * dt)))
    if m < 1 or abs(m * dt * params.qp_rate_hz - 1.0) > 1e-6:
        raise BoundsError(f'qp_rate_hz = {params.qp_rate_hz:g}: allowed a divisor of the control rate '
                          f'{1.0 / dt:g} Hz')
    n = len(off.t)
    idx = np.arange(0, n, m)
    nk = len(idx)
    dtq = m * dt
    if phi_d is None:
        phi_d = _disturbed(roll, off)
    if theta_d is None:
        theta_d = _disturbed(pitch, off)
    win = off.window[idx]
    nw = max(int(win.sum()), 1)
    if weights is None:
        wr = 1.0 / max(float(np.var(phi_d[off.window])), 1e-30)
        wp = 1.0 / max(float(np.var(theta_d[off.window])), 1e-30)
    else:
        wr, wp = (1.0 / max(float(np.var(y[off.window])), 1e-30) * w
                  for y, w in ((phi_d, weights[0]), (theta_d, weights[1])))
    nf = 4
    blocks = [(roll, phi_d[idx], wr / nw), (pitch, theta_d[idx], wp / nw)]
    nx = [mdl.A.shape[0] for mdl, _, _ in blocks]
    n_var = nk * nf + nk * sum(nx)
    off_x = [nk * nf, nk * nf + nk * nx[0]]
    # cost: sum_j w (y_j + C x_j)^2 over the window knots
    P_diag, q = [sp.csc_matrix((nk * nf, nk * nf))], [np.zeros(nk * nf)]
    # state scaling (x = sc x~, sc: the states' size under a step of the fin shapes that excites every mode): OSQP converges
    scales = []
    for mdl, _, _ in blocks:
        ad, b0, b1 = foh_matrices(mdl.A, mdl.B_fin @ L, dtq)
        x, xs = np.zeros(mdl.A.shape[0]), []
        for _ in range(min(nk, int(60.0 / dtq))):
            x = ad @ x + (b0 + b1) @ np.array([0.1, 0.03, -0.06, 0.02])  # every mode
            xs.append(x.copy())
        sc = np.std(xs, axis=0) + np.max(np.abs(xs), axis=0)
        scales.append(np.where(sc > 0, sc, 1.0))
    for (mdl, yd, w), _nxi, sc in zip(blocks, nx, scales):
        cs = mdl.C * sc
        cc = np.outer(cs, cs)
        wj = 2.0 * w * win.astype(float)
        P_diag.append(sp.kron(sp.diags(wj), sp.csc_matrix(cc)))
        q.append((wj * yd)[:, None] * cs[None, :])
    P = sp.block_diag(P_diag, format='csc')
    qv = np.concatenate([q[0]] + [qq.reshape(-1) for qq in q[1:]])
    # dynamics: x_{j+1} - Ad x_j - B0 L f_j - B1 L f_{j+1} = 0, x_0 = 0; f_0 = 0
    rows, lo, hi = [], [], []
    for (mdl, _, _), nxi, ox, sc in zip(blocks, nx, off_x, scales):
        ad, b0, b1 = foh_matrices(mdl.A, mdl.B_fin @ L, dtq)
        ad, b0, b1 = ad * sc[None, :] / sc[:, None], b0 / sc[:, None], b1 / sc[:, None]  # x = sc x~
        shift = sp.eye(nk, k=-1, format='csc')  # row j+1 picks x_j
        eye_x = sp.eye(nk, format='csc')
        Ax = sp.kron(eye_x, sp.eye(nxi)) - sp.kron(shift, sp.csc_matrix(ad))
        first = sp.csc_matrix(([1.0], ([0], [0])), shape=(nk, nk))
        Af = -(sp.kron(shift, sp.csc_matrix(b0)) + sp.kron(eye_x - first, sp.csc_matrix(b1)))
        blk = sp.hstack([Af, sp.csc_matrix((nk * nxi, ox - nk * nf)), Ax,
                         sp.csc_matrix((nk * nxi, n_var - ox - nk * nxi))])
        rows.append(blk)
        lo.append(np.zeros(nk * nxi))
        hi.append(np.zeros(nk * nxi))
    f0 = sp.hstack([sp.eye(nf), sp.csc_matrix((nf, n_var - nf))])
    rows.append(f0)
    lo.append(np.zeros(nf))
    hi.append(np.zeros(nf))
    sel_f = sp.hstack([sp.eye(nk * nf), sp.csc_matrix((nk * nf, n_var - nk * nf))], format='csc')
    diff = (sp.eye(nk - 1, nk, k=1) - sp.eye(nk - 1, nk)).tocsc()
    Dif = sp.kron(diff, sp.eye(nf)) @ sel_f
    if limits.shape_max is not None:
        rows.append(sel_f)
        lo.append(np.full(nk * nf, -limits.shape_max))
        hi.append(np.full(nk * nf, limits.shape_max))
    if limits.rate_max is not None:
        rows.append(Dif)
        lo.append(np.full((nk - 1) * nf, -limits.rate_max * dtq))
        hi.append(np.full((nk - 1) * nf, limits.rate_max * dtq))
    if limits.angle_max is not None and limits.time_constant > 0.0 and params.servo_reference_limit:
        g = limits.time_constant / dtq
        start = sp.kron(sp.eye(nk - 1, nk), sp.eye(nf)) @ sel_f
        end = sp.kron(sp.eye(nk - 1, nk, k=1), sp.eye(nf)) @ sel_f
        for ends in (start, end):
            rows.append((ends + g * Dif).tocsc())
            lo.append(np.full((nk - 1) * nf, -limits.angle_max))
            hi.append(np.full((nk - 1) * nf, limits.angle_max))
    A = sp.vstack(rows, format='csc')
    solver = osqp.OSQP()
    solver.setup(P=P, q=qv, A=A, l=np.concatenate(lo), u=np.concatenate(hi), eps_abs=params.eps,
                 eps_rel=params.eps, max_iter=params.max_iter, polishing=True, verbose=False)
    t0 = time.perf_counter()
    res = solver.solve(raise_error=False)
    solve_s = time.perf_counter() - t0
    status = str(res.info.status)
    if res.x is None or not np.all(np.isfinite(res.x)):
        raise BoundsError(f'preview QP: OSQP returned no solution (status {status}); allowed: a solved QP')
    f = res.x[:nk * nf].reshape(nk, nf)
    if limits.shape_max is not None:  # the solver's tolerance, not a looser limit
        f = np.clip(f, -limits.shape_max, limits.shape_max)
    t_knots = off.t[idx]
    f_tick = np.stack([np.interp(off.t, t_knots, f[:, i]) for i in range(nf)], axis=1)
    g_tick = f_tick @ L.T
    phi = phi_d + simulate(roll.A, roll.B_fin, g_tick, dt) @ roll.C
    theta = theta_d + simulate(pitch.A, pitch.B_fin, g_tick, dt) @ pitch.C
    return PreviewSolution(t_knots=t_knots, f_knots=f, phi=phi, theta=theta, phi_d=phi_d, theta_d=theta_d,
                           status=status, solve_s=solve_s, iterations=int(res.info.iter))


def fin_angles(t: Array, sol: PreviewSolution, limits: FinLimits) -> Array:
    """(n, 4) the fin angles (rad) of the optimal shapes at the times t."""
    f = np.stack([np.interp(t, sol.t_knots, sol.f_knots[:, i]) for i in range(4)], axis=1)
    if limits.lift == 'force':
        return np.full_like(f, np.nan)  # the zero-speed fins' forces: no angle sequence
    return 0.5 * np.arcsin(np.clip(2.0 * f, -1.0, 1.0))


def replay(s: Scenario, alpha: Array) -> tuple[Array, Array, Array]:
    """Play the fin angles ``alpha`` (n, 4) (rad, at the control ticks) open loop through
    the nonlinear plant of scenario ``s`` (the waves of its seed); returns (phi, theta,
    fin angle) (rad) at the ticks. The servo gets the reference alpha + T alpha' as a rate
    command; the other actuators the rate alpha'."""
    s = s.validate()
    cores = build_cores(s)
    plant, waves, motion = cores.plant, cores.waves, cores.motion
    n, tc = s.n_steps, s.control_period
    if alpha.shape != (n, 4) or not np.all(np.isfinite(alpha)):
        raise BoundsError(f'replay: alpha has shape {alpha.shape}: allowed ({n}, 4) finite angles (rad)')
    ap = plant.params.actuator
    rate = np.gradient(alpha, tc, axis=0)
    if ap.mode is ActuatorMode.SERVO:
        ref = np.clip(alpha + ap.time_constant * rate, -ap.angle_max, ap.angle_max)
        ref0 = np.zeros(4)
        cmd = np.diff(np.vstack([ref0, ref[1:]]), axis=0) / tc
        cmd = np.vstack([cmd, np.zeros((1, 4))])[:n]
    else:
        cmd = rate
    phi, theta, fins = np.empty(n), np.empty(n), np.empty((n, 4))
    for k in range(n):
        x = plant.state_list()
        eta, nu = x[0:6], x[6:12]
        phi[k], theta[k] = eta[3], eta[4]
        fins[k] = x[12:16]
        accel = motion.update(nu)
        wave = waves.wrench(k * tc, eta, nu, accel)
        plant.step(cmd[k], wave, tc)
    return phi, theta, fins


def _eff(var_off: float, var_on: float) -> float:
    return 100.0 * (1.0 - var_on / var_off) if var_off > 0 else float('nan')


def preview_bound(s: Scenario, params: PreviewParams = PreviewParams(), *, off: OffRun | None = None,
                  do_replay: bool = True) -> BoundResult:
    """The perfect-preview bound of scenario ``s`` (its condition and seed; the mode is
    ignored: the OFF run is made here unless given as ``off``).

    ``extra``: the linear models' OFF variance over the simulation's (``model_check_*``,
    ratio), the QP's own efficiencies (``qp_*_eff_pct``, the linear model), the replay's
    (``replay_*_eff_pct``, nonlinear plant), the solver status and time, the allocation
    and model used. The headline efficiencies are the QP's.
    """
    params.validate()
    off = off_run(s) if off is None else off
    vp = core_params(off.scenario).plant.vehicle
    react = reaction(off) if params.reaction else None
    roll, pitch = (axis_model(vp, a, params.model, react) for a in ('roll', 'pitch'))
    limits = fin_limits(off.scenario)
    L = allocation(off.scenario)
    phi_d = _disturbed(axis_model(vp, 'roll', params.model), off)
    theta_d = _disturbed(axis_model(vp, 'pitch', params.model), off)
    w = off.window
    vr_d, vp_d = float(np.var(phi_d[w])), float(np.var(theta_d[w]))
    extra: dict[str, float | str] = {
        'model': params.model, 'allocation': params.allocation, 'qp_rate_hz': params.qp_rate_hz,
        'reaction': str(params.reaction),
        'model_check_roll': vr_d / off.roll_var, 'model_check_pitch': vp_d / off.pitch_var}
    if params.allocation == 'shared':
        sols = [solve_preview(off, roll, pitch, L, limits, params, phi_d=phi_d, theta_d=theta_d)] * 2
    else:
        sols = [solve_preview(off, roll, pitch, L, limits, params, weights=wt, phi_d=phi_d, theta_d=theta_d)
                for wt in ((1.0, 0.0), (0.0, 1.0))]
    vr, vpt = float(np.var(sols[0].phi[w])), float(np.var(sols[1].theta[w]))
    extra.update({'status': ' / '.join(sorted({x.status for x in sols})),
                  'solve_s': sum(x.solve_s for x in sols[:1 if params.allocation == 'shared' else 2]),
                  'iterations': float(sols[0].iterations)})
    roll_eff, pitch_eff = _eff(vr_d, vr), _eff(vp_d, vpt)
    extra['qp_roll_eff_pct'], extra['qp_pitch_eff_pct'] = roll_eff, pitch_eff
    alpha = fin_angles(off.t, sols[0], limits)
    if do_replay and limits.lift == 'sincos' and params.allocation == 'shared':
        rp, rt, fins = replay(off.scenario, alpha)
        extra['replay_roll_eff_pct'] = _eff(off.roll_var, float(np.var(rp[w])))
        extra['replay_pitch_eff_pct'] = _eff(off.pitch_var, float(np.var(rt[w])))
        extra['replay_fin_error_deg'] = float(np.degrees(np.max(np.abs(fins - alpha))))
    deg2 = (180.0 / math.pi) ** 2
    return BoundResult(kind='preview', label=off.scenario.label, roll_eff_pct=roll_eff, pitch_eff_pct=pitch_eff,
                       roll_var_deg2=vr * deg2 * off.roll_var / vr_d, pitch_var_deg2=vpt * deg2 * off.pitch_var / vp_d,
                       roll_var_off_deg2=off.roll_var * deg2, pitch_var_off_deg2=off.pitch_var * deg2,
                       t=off.t, fin_angle=alpha, extra=extra)
