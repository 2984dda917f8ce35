"""The causal bound: a discrete H2/LQG design with the preset's sensor noise, the servo lag
and a disturbance model identified on OFF runs of other seeds (issue 25, item 1b;
``docs/explanation/bounds.md``).

Per axis (roll, pitch) a 1-DOF model, with the wave loads' reaction in its inertia and
damping (``disturbance.reaction``), the fins in that axis' mode (every fin at the sign of
its moment row, so the other moment and the heave force cancel) and the servo lag:

    states  x = [angle, rate, a (mode fin angle), x_d, d = x_d' (resonator), b (gyro bias), e (AHRS)]
    I rate' = -k angle - c rate + g a + d       a' = (r - a) / T   (r: the servo reference)
    x_d'' + 2 zeta w0 x_d' + w0^2 x_d = s w     b, e: Gauss-Markov (sigma_b, T_b), (sigma_e, T_a)
    y = [angle + e + v_a, rate + b + v_g, a + v_q]

v_a: the AHRS's white part, v_g: the gyro white noise N sqrt(f), v_q: the encoders'
quantisation as white noise lsb^2 / 12 (per fin, /4 for the mode's mean of four). The
disturbance model (w0, zeta, s) is fitted to the PSD of D on OFF runs of *other* seeds.
Discretised at the control period (zero-order hold on r; exact GM and Van Loan noise),
the LQR (cost E[angle^2] / var_off + rho E[r^2] / a_max^2) and the Kalman filter (the
filtered estimate x_k|k, as the controller acts on the IMU sample of its own tick) come
from ``scipy.linalg.solve_discrete_are``. For each rho of a grid the closed loop's
stationary covariance (a discrete Lyapunov equation) gives the variance, the fin angle and
rate; the pair (rho_roll, rho_pitch) with the least roll + pitch variance ratio whose
shared fins stay within the limits most of the time (2 sigma of each fin's angle within the
stops and of its rate within the servo's limit) is the design. It is then simulated with
the held-out seed's real OFF disturbance, the preset's noise models and the nonlinear servo
(rate limit, stops, lift sin cos); that efficiency is the causal bound.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import linalg

from auv_core.spec import check_fields, param
from auv_plant.fin_actuator import servo_advance

from auv_sil.bounds.disturbance import BoundsError, OffRun, Resonator, axis_model, fit_resonator, off_run, reaction
from auv_sil.bounds.preview import allocation
from auv_sil.bounds.result import BoundResult
from auv_sil.sim.scenario import Scenario, core_params

__all__ = ['exogenous_moment', 'CausalParams', 'AxisPlant', 'LqgDesign', 'lqg_design', 'closed_loop_cov', 'causal_bound',
           'axis_plant', 'simulate_kf']

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CausalParams:
    """How the causal bound is designed and simulated."""

    train_seed_offset: int = param(100, low=1, high=10**6,
                                   doc='the disturbance model is fitted on seeds seed + offset, + offset + 1',
                                   source='issue 25: a disturbance model identified from OFF runs of other seeds')
    n_train: int = param(2, low=1, high=10, doc='number of training seeds', source='ASSUMPTION')
    rho_min: float = param(1.0e-4, low=1.0e-9, high=1.0, doc='smallest rho of the grid', source='ASSUMPTION')
    rho_max: float = param(1.0e2, low=1.0e-3, high=1.0e6, doc='largest rho of the grid', source='ASSUMPTION')
    n_rho: int = param(13, low=2, high=100, doc='rho values (log spaced)', source='ASSUMPTION')
    sigmas: float = param(3.0, low=0.5, high=5.0,
                          doc='the fins stay within the limits at this many std (3: 99.7 % of the time)',
                          source='measured (docs/explanation/bounds.md): with 2 the rate limit and stops cost the simulation up to 16 points against the model')
    noise_seed: int = param(0, low=0, high=2**31,
                            doc='added to the scenario seed for the simulated sensor noise',
                            source='ASSUMPTION')

    def validate(self) -> CausalParams:
        check_fields(self, error=BoundsError, prefix='CausalParams.')
        return self


@dataclass(frozen=True)
class AxisPlant:
    """One axis' design model, continuous: I, c, k (1-DOF row), g (N m per rad of the mode
    angle), the servo T, the sensors."""

    inertia: float
    damping: float
    stiffness: float
    gain: float
    T: float
    gyro_white: float  # rad/s per sample
    bias_std: float
    bias_T: float
    att_slow_std: float
    att_T: float
    att_white: float  # rad per sample
    enc_var: float  # rad^2, the mode angle's quantisation noise


@dataclass(frozen=True)
class LqgDesign:
    """The discrete model and its LQG gains (state order of the module docstring)."""

    Phi: Array
    Gam: Array
    H: Array
    Qd: Array
    R: Array
    K: Array  # (1, 7) u = -K x_k|k
    M: Array  # (7, 3) x_k|k = z + M (y - H z)
    P_pred: Array  # (7, 7) stationary error covariance of z = x_k|k-1
    P_filt: Array


def axis_plant(s: Scenario, axis: str, react=None) -> AxisPlant:
    """The 1-DOF design model of ``axis`` of scenario ``s``."""
    p = core_params(s)
    vp = p.plant.vehicle
    mdl = axis_model(vp, axis, 'row', react)
    inertia = 1.0 / mdl.B_ext[1, 0]
    L = allocation(s)
    gain = float(np.abs(L[1 if axis == 'roll' else 2]).sum())
    imu, enc = p.sensing.imu, p.sensing.encoder
    realistic = p.sensing.mode.name.lower() == 'realistic'
    lsb = enc.span / 2 ** enc.bits
    slow = float(imu.attitude_slow_std[0 if axis == 'roll' else 1])
    tiny = 1e-12  # ideal sensors: a vanishing noise keeps the Riccati equations regular
    return AxisPlant(inertia=inertia, damping=-mdl.A[1, 1] * inertia, stiffness=-mdl.A[1, 0] * inertia,
                     gain=gain, T=max(p.plant.actuator.time_constant, 1e-3),
                     gyro_white=imu.gyro_white_std if realistic else tiny,
                     bias_std=imu.gyro_bias_std if realistic else tiny, bias_T=imu.gyro_bias_corr_time,
                     att_slow_std=slow if realistic else tiny, att_T=imu.attitude_corr_time,
                     att_white=imu.attitude_white_std if realistic else tiny,
                     enc_var=lsb * lsb / 12.0 / 4.0 if realistic else tiny ** 2)


def _discrete(ap: AxisPlant, res: Resonator, dt: float) -> tuple[Array, Array, Array, Array, Array]:
    A = np.zeros((7, 7))
    A[0, 1] = 1.0
    A[1, 0], A[1, 1], A[1, 2], A[1, 4] = (-ap.stiffness / ap.inertia, -ap.damping / ap.inertia,
                                          ap.gain / ap.inertia, 1.0 / ap.inertia)
    A[2, 2] = -1.0 / ap.T
    ar, br = res.matrices()
    A[3:5, 3:5] = ar
    Bu = np.zeros((7, 1))
    Bu[2, 0] = 1.0 / ap.T
    # ZOH of the plant + servo + resonator (states 0..4) and its white-noise covariance (Van Loan)
    n = 5
    Ac, Bc = A[:n, :n], Bu[:n]
    Gc = np.zeros((n, 1))
    Gc[3:5] = br
    E = linalg.expm(np.block([[Ac, Bc], [np.zeros((1, n + 1))]]) * dt)
    Phi = np.eye(7)
    Phi[:n, :n], Gam = E[:n, :n], np.zeros((7, 1))
    Gam[:n] = E[:n, n:]
    V = linalg.expm(np.block([[-Ac, Gc @ Gc.T], [np.zeros((n, n)), Ac.T]]) * dt)
    Qd = np.zeros((7, 7))
    Qd[:n, :n] = V[n:, n:].T @ V[:n, n:]
    # the sensors' Gauss-Markov processes, exactly as auv_plant.sensors.GaussMarkov
    for i, (sig, tcor) in ((5, (ap.bias_std, ap.bias_T)), (6, (ap.att_slow_std, ap.att_T))):
        a = math.exp(-dt / tcor)
        Phi[i, i] = a
        Qd[i, i] = sig * sig * (1.0 - a * a)
    H = np.array([[1.0, 0, 0, 0, 0, 0, 1.0], [0, 1.0, 0, 0, 0, 1.0, 0], [0, 0, 1.0, 0, 0, 0, 0]])
    R = np.diag([ap.att_white ** 2, ap.gyro_white ** 2, ap.enc_var])
    return Phi, Gam, H, Qd, R


def lqg_design(ap: AxisPlant, res: Resonator, dt: float, q_angle: float, r_input: float) -> LqgDesign:
    """The LQG of ``ap`` with the disturbance model ``res`` at period ``dt``: cost
    q_angle angle^2 + r_input r^2 per step."""
    Phi, Gam, H, Qd, R = _discrete(ap, res, dt)
    Q = np.zeros((7, 7))
    Q[0, 0] = q_angle
    # the disturbance and sensor states are uncontrollable but stable: a tiny weight keeps the DARE regular
    S = linalg.solve_discrete_are(Phi, Gam, Q + 1e-12 * np.eye(7), np.array([[r_input]]))
    K = np.linalg.solve(Gam.T @ S @ Gam + r_input, Gam.T @ S @ Phi)
    P = linalg.solve_discrete_are(Phi.T, H.T, Qd + 1e-30 * np.eye(7), R)
    M = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    return LqgDesign(Phi=Phi, Gam=Gam, H=H, Qd=Qd, R=R, K=K, M=M, P_pred=P, P_filt=(np.eye(7) - M @ H) @ P)


def closed_loop_cov(d: LqgDesign, ap: AxisPlant) -> tuple[float, float, float]:
    """Stationary (var angle, var mode fin angle, var fin rate) of the LQG loop on its model."""
    n = 7
    I = np.eye(n)
    KM = d.K @ d.M
    Acl = np.block([[d.Phi - d.Gam @ KM @ d.H, -d.Gam @ d.K @ (I - d.M @ d.H)],
                    [(d.Phi - d.Gam @ d.K) @ d.M @ d.H, (d.Phi - d.Gam @ d.K) @ (I - d.M @ d.H)]])
    Bn = np.block([[I, -d.Gam @ KM], [np.zeros((n, n)), (d.Phi - d.Gam @ d.K) @ d.M]])
    W = linalg.block_diag(d.Qd, d.R)
    Sig = linalg.solve_discrete_lyapunov(Acl, Bn @ W @ Bn.T)
    # fin rate (r - a) / T, r = -K [(I - M H) z + M H x + M v]
    g = np.concatenate([-(KM @ d.H)[0], -(d.K @ (I - d.M @ d.H))[0]])
    g[2] -= 1.0
    gv = -KM[0]
    rate_var = (g @ Sig @ g + gv @ d.R @ gv) / ap.T ** 2
    return float(Sig[0, 0]), float(Sig[2, 2]), float(rate_var)


def simulate_kf(d: LqgDesign, n: int, rng: np.random.Generator) -> tuple[Array, Array]:
    """Simulate the design model open loop (u = 0) with its own noise and run the stationary
    filter; returns the prediction errors x - z (n, 7) and the filtering errors x - x_k|k."""
    lam, V = np.linalg.eigh(0.5 * (d.Qd + d.Qd.T))  # Qd is singular (the servo state has no noise)
    L = V * np.sqrt(np.clip(lam, 0.0, None))
    Rs = np.sqrt(np.diag(d.R))
    x, z = np.zeros(7), np.zeros(7)
    ep, ef = np.empty((n, 7)), np.empty((n, 7))
    for k in range(n):
        y = d.H @ x + Rs * rng.standard_normal(3)
        xf = z + d.M @ (y - d.H @ z)
        ep[k], ef[k] = x - z, x - xf
        x = d.Phi @ x + L @ rng.standard_normal(7)
        z = d.Phi @ xf
    return ep, ef


def _simulate_loop(s: Scenario, off: OffRun, designs: dict[str, LqgDesign], plants: dict[str, AxisPlant],
                   dists: dict[str, Array], rng: np.random.Generator) -> tuple[Array, Array, Array]:
    """The two LQG loops on the rows (with the reaction) driven by the exogenous moments, with the
    preset's noises, the servo (lag, rate limit, stops) per fin and the sin cos lift."""
    p = core_params(s)
    act = p.plant.actuator
    L = allocation(s)
    modes = {'roll': np.sign(L[1]), 'pitch': np.sign(L[2])}
    dist = dists
    dt, n = off.dt, len(off.t)
    lsb = p.sensing.encoder.span / 2 ** p.sensing.encoder.bits
    angle = {a: np.zeros(n) for a in designs}
    st = {a: np.zeros(2) for a in designs}  # [angle, rate] (row with the reaction)
    z = {a: np.zeros(7) for a in designs}
    bias = {a: plants[a].bias_std * rng.standard_normal() for a in designs}
    att = {a: plants[a].att_slow_std * rng.standard_normal() for a in designs}
    fins, ref = np.zeros(4), np.zeros(4)
    fin_log = np.zeros((n, 4))
    # exact ZOH of the 1-DOF rows for the moment over a tick
    disc = {a: _row_zoh(plants[a], dt) for a in designs}
    realistic = p.sensing.mode.name.lower() == 'realistic'
    for k in range(n):
        enc = np.round(fins / lsb) * lsb if realistic else fins
        cmd = np.zeros(4)
        for a, d in designs.items():
            ap = plants[a]
            ang, rat = st[a]
            y = np.array([ang + att[a] + ap.att_white * rng.standard_normal(),
                          rat + bias[a] + ap.gyro_white * rng.standard_normal(),
                          float(modes[a] @ enc) / 4.0])
            xf = z[a] + d.M @ (y - d.H @ z[a])
            u = float(-(d.K @ xf)[0])
            cmd += u * modes[a]
            z[a] = d.Phi @ xf + d.Gam[:, 0] * u
            ab = math.exp(-dt / ap.bias_T)
            bias[a] = ab * bias[a] + ap.bias_std * math.sqrt(1 - ab * ab) * rng.standard_normal()
            ae = math.exp(-dt / ap.att_T)
            att[a] = ae * att[a] + ap.att_slow_std * math.sqrt(1 - ae * ae) * rng.standard_normal()
            angle[a][k] = ang
        ref = np.clip(cmd, -act.angle_max, act.angle_max)
        f0 = np.sin(fins) * np.cos(fins)
        for i in range(4):
            fins[i], _ = servo_advance(float(fins[i]), float(ref[i]), dt, act.time_constant, act.rate_max)
        fm = 0.5 * (f0 + np.sin(fins) * np.cos(fins))  # the lift shape over the tick (trapezoid)
        g = L @ fm
        for a in designs:
            ad, bd = disc[a]
            st[a] = ad @ st[a] + bd * (g[1 if a == 'roll' else 2] + 0.5 * (dist[a][k] + dist[a][min(k + 1, n - 1)]))
        fin_log[k] = fins
    return angle.get('roll', np.zeros(n)), angle.get('pitch', np.zeros(n)), fin_log


def causal_bound(s: Scenario, params: CausalParams = CausalParams(), *, off: OffRun | None = None,
                 train: list[OffRun] | None = None) -> BoundResult:
    """The causal (LQG) bound of scenario ``s`` (its condition and seed).

    ``train``: the OFF runs the disturbance models are fitted on (default: seeds
    seed + train_seed_offset + i, i < n_train, same condition). ``extra``: the chosen rho per
    axis, the analytic (model) efficiencies, the validation of the disturbance model on this
    seed (its variance over the record's), the fin angle and rate rms of the simulation.
    """
    params.validate()
    off = off_run(s) if off is None else off
    s = off.scenario
    if train is None:
        train = [off_run(s.replace(seed=s.seed + params.train_seed_offset + i)) for i in range(params.n_train)]
    if any(t.scenario.seed == s.seed for t in train):
        raise BoundsError(f'causal_bound: a training OFF run has the scenario\'s seed {s.seed}; allowed other seeds')
    react = reaction(off)
    act = core_params(s).plant.actuator
    dt = off.dt
    plants, res, var_off, curves = {}, {}, {}, {}
    rhos = np.geomspace(params.rho_min, params.rho_max, params.n_rho)
    extra: dict[str, float | str] = {}
    dists = {}
    for axis in ('roll', 'pitch'):
        plants[axis] = axis_plant(s, axis, react)
        recs = [exogenous_moment(t, axis, react)[t.window] for t in train]
        res[axis] = fit_resonator(recs, dt)
        dists[axis] = exogenous_moment(off, axis, react)
        own = dists[axis][off.window]
        extra[f'{axis}_dist_w0'] = res[axis].w0
        extra[f'{axis}_dist_zeta'] = res[axis].zeta
        extra[f'{axis}_dist_var_ratio'] = res[axis].variance / float(np.var(own))  # held-out validation
        var_off[axis] = float(np.var((off.phi if axis == 'roll' else off.theta)[off.window]))
        curve = []
        for rho in rhos:
            d = lqg_design(plants[axis], res[axis], dt, 1.0 / var_off[axis], rho / act.angle_max ** 2)
            curve.append((rho, d, *closed_loop_cov(d, plants[axis])))
        curves[axis] = curve
    # open-loop model variance per axis (rho -> inf limit is the OFF variance of the model)
    best = None
    for cr in curves['roll']:
        for cp in curves['pitch']:
            ang = math.sqrt(cr[3] + cp[3])
            rate = math.sqrt(cr[4] + cp[4])
            if params.sigmas * ang > act.angle_max or params.sigmas * rate > act.rate_max:
                continue
            cost = cr[2] / var_off['roll'] + cp[2] / var_off['pitch']
            if best is None or cost < best[0]:
                best = (cost, cr, cp)
    if best is None:
        raise BoundsError('causal_bound: no rho of the grid keeps the fins within the limits; allowed a larger rho_max')
    _, cr, cp = best
    designs = {'roll': cr[1], 'pitch': cp[1]}
    rng = np.random.default_rng([s.seed, params.noise_seed, 0x4C51])
    phi, theta, fins = _simulate_loop(s, off, designs, plants, dists, rng)
    w = off.window
    # the row models' own OFF variance (the same loop with the fins held)
    vr_on, vp_on = float(np.var(phi[w])), float(np.var(theta[w]))
    vr_off, vp_off = _row_off_var(off, plants, dists)
    deg = 180.0 / math.pi
    rate = np.gradient(fins, dt, axis=0)[w]
    extra.update({'rho_roll': cr[0], 'rho_pitch': cp[0],
                  'model_roll_eff_pct': 100.0 * (1.0 - cr[2] / _model_off_var(plants['roll'], res['roll'], dt)),
                  'model_pitch_eff_pct': 100.0 * (1.0 - cp[2] / _model_off_var(plants['pitch'], res['pitch'], dt)),
                  'row_check_roll': vr_off / off.roll_var, 'row_check_pitch': vp_off / off.pitch_var,
                  'fin_angle_rms_deg': float(deg * np.sqrt(np.mean(fins[w] ** 2))),
                  'fin_rate_rms_deg_s': float(deg * np.sqrt(np.mean(rate ** 2))),
                  'time_at_stops_pct': float(100.0 * np.mean(np.abs(fins[w]) > act.angle_max - 1e-6))})
    eff_r, eff_p = 100.0 * (1.0 - vr_on / vr_off), 100.0 * (1.0 - vp_on / vp_off)
    return BoundResult(kind='causal', label=s.label, roll_eff_pct=eff_r, pitch_eff_pct=eff_p,
                       roll_var_deg2=(1.0 - eff_r / 100.0) * off.roll_var * deg * deg,
                       pitch_var_deg2=(1.0 - eff_p / 100.0) * off.pitch_var * deg * deg,
                       roll_var_off_deg2=off.roll_var * deg * deg, pitch_var_off_deg2=off.pitch_var * deg * deg,
                       t=off.t, fin_angle=fins, extra=extra)


def _model_off_var(ap: AxisPlant, res: Resonator, dt: float) -> float:
    """The design model's angle variance with the fins still (resonator-driven)."""
    Phi, _, _, Qd, _ = _discrete(ap, res, dt)
    Sig = linalg.solve_discrete_lyapunov(Phi[:5, :5], Qd[:5, :5])
    return float(Sig[0, 0])


def exogenous_moment(off: OffRun, axis: str, react) -> Array:
    """(n,) the row's exogenous moment E = D + A_add rate' - J rate along the OFF run: D less
    the wave loads' reaction to the OFF motion, so that the row *with* the reaction, driven by
    E, reproduces the OFF angle (and the fins' effect adds to it)."""
    i = 3 if axis == 'roll' else 4
    d = off.d_k if axis == 'roll' else off.d_m
    rate = off.nu[:, i]
    return d + react.A_add[i, i] * np.gradient(rate, off.dt) - react.J[i, i] * rate


def _row_zoh(ap: AxisPlant, dt: float) -> tuple[Array, Array]:
    """(Ad, Bd) of the row [angle, rate] with the moment held over dt."""
    A = np.array([[0.0, 1.0], [-ap.stiffness / ap.inertia, -ap.damping / ap.inertia]])
    B = np.array([[0.0], [1.0 / ap.inertia]])
    E = linalg.expm(np.block([[A, B], [np.zeros((1, 3))]]) * dt)
    return E[:2, :2], E[:2, 2]


def _row_off_var(off: OffRun, plants: dict[str, AxisPlant], dists: dict[str, Array]) -> tuple[float, float]:
    """The rows' (with the reaction) OFF variances over the window, driven by E (fins still)."""
    out = []
    for a in ('roll', 'pitch'):
        dist = dists[a]
        ad, bd = _row_zoh(plants[a], off.dt)
        x, y = np.zeros(2), np.empty(len(dist))
        for k in range(len(dist)):
            y[k] = x[0]
            x = ad @ x + bd * 0.5 * (dist[k] + dist[min(k + 1, len(dist) - 1)])
        out.append(float(np.var(y[off.window])))
    return out[0], out[1]
