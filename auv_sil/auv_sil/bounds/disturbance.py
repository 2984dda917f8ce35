"""The disturbance the fins must cancel, the linear axis models, and a disturbance model.

Pure numpy/scipy, no rclpy. Three pieces, shared by the two bounds (``docs/explanation/bounds.md``):

1. :func:`off_run`: an uncontrolled (OFF) in-process run of one condition and seed, and
   from it the moments on roll and pitch with the fins still, as ``auv_sil.analysis.authority``
   computes them (docs/explanation/model.md [2], [3]; nu_dot by central differences):

       D_K = K_wave + U0 (b21 v + b23 r) - (a21 v_dot + a23 r_dot)
       D_M = M_wave + U0 d21 w - c21 w_dot

   and, for the coupled blocks, the whole exogenous generalised force of each block, what
   its linear equations leave unexplained in the OFF record:

       lateral  [Y K N]_ext = a nu_dot - U0 b nu - [(W-B) phi, -zG W phi, 0]
       vertical [Z M]_ext   = c nu_dot - U0 d nu - [0, -zG W theta]

2. :class:`AxisModel`: the linear model of one axis, ``x' = A x + B_fin [Z K M] + B_ext e``
   with output the angle. ``row``: the 1-DOF row I phi'' + d phi' + k phi = D + u
   (I = a22, d = -U0 b22, k = zG W; pitch I = c22, d = -U0 d22, k = zG W). ``block``: the
   coupled sway-roll-yaw [v p r phi] or heave-pitch [w q theta] linearisation of the plant
   (``auv_plant.model.linearised_lateral`` / ``linearised_vertical``), in which the fins'
   heave force and the coupling of roll into sway and yaw act as in the plant.
   :func:`simulate` integrates one exactly for a piecewise-linear input (first-order hold).

3. :class:`Resonator` and :func:`fit_resonator`: a band-pass second-order resonator driven
   by white noise, x'' + 2 zeta w0 x' + w0^2 x = s w, d = x', fitted to the power spectrum of a disturbance
   record (the causal bound's disturbance model, identified on OFF runs of other seeds).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import linalg, optimize, signal

from auv_core.vehicle import VehicleParams

from auv_sil.errors import SilError
from auv_sil.sim.engine import run as run_engine
from auv_sil.sim.scenario import ControlMode, Scenario, core_params

__all__ = ['OffRun', 'off_run', 'AxisModel', 'axis_model', 'Reaction', 'reaction', 'foh_matrices', 'simulate',
           'Resonator', 'fit_resonator', 'BoundsError', 'MODELS']

Array = NDArray[np.float64]
MODELS = ('row', 'block')


class BoundsError(SilError, ValueError):
    """A bound's input is not allowed (one line: what was wrong and what is allowed)."""


@dataclass(frozen=True)
class OffRun:
    """The OFF run of one scenario and the disturbances extracted from it (SI units)."""

    scenario: Scenario  # the OFF scenario that was run
    t: Array  # (n,) s, control ticks
    phi: Array  # (n,) rad, the nonlinear plant's roll
    theta: Array  # (n,) rad
    d_k: Array  # (n,) N m, D_K (row disturbance)
    d_m: Array  # (n,) N m, D_M
    ext_lat: Array  # (n, 3) [Y K N] exogenous of the lateral block
    ext_vert: Array  # (n, 2) [Z M] exogenous of the vertical block
    window: NDArray[np.bool_]  # (n,) t >= statistics_from_s
    nu: Array  # (n, 6) body velocity relative to the water

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])

    @property
    def roll_var(self) -> float:
        """OFF roll variance over the window (rad^2), as ``auv_sil.sim.stats``."""
        return float(np.var(self.phi[self.window]))

    @property
    def pitch_var(self) -> float:
        return float(np.var(self.theta[self.window]))


def off_run(s: Scenario) -> OffRun:
    """Run scenario ``s`` with the fins still (mode OFF) and extract its disturbances."""
    off = dataclasses.replace(s, mode=ControlMode.OFF).validate()
    rec = run_engine(off, record=True).record
    assert rec is not None
    vp = core_params(off).plant.vehicle
    a, b = (np.asarray(m) for m in vp.lateral_matrices())
    c, d = (np.asarray(m) for m in vp.vertical_matrices())
    tc = off.control_period
    nu = rec.nu
    acc = np.gradient(nu, tc, axis=0)
    u0 = vp.U0
    d_k = (rec.wave_roll_moment + u0 * (b[1, 0] * nu[:, 1] + b[1, 2] * nu[:, 5])
           - (a[1, 0] * acc[:, 1] + a[1, 2] * acc[:, 5]))
    d_m = rec.wave_pitch_moment + u0 * d[1, 0] * nu[:, 2] - c[1, 0] * acc[:, 2]
    lat, vert = nu[:, [1, 3, 5]], nu[:, [2, 4]]
    zgw, wmb = vp.zG * vp.W, vp.W - vp.B
    g_lat = np.stack([wmb * rec.phi, -zgw * rec.phi, 0.0 * rec.phi], axis=1)
    g_vert = np.stack([0.0 * rec.theta, -zgw * rec.theta], axis=1)
    ext_lat = acc[:, [1, 3, 5]] @ a.T - u0 * lat @ b.T - g_lat
    ext_vert = acc[:, [2, 4]] @ c.T - u0 * vert @ d.T - g_vert
    window = rec.t >= off.statistics_from_s - 1e-12
    return OffRun(scenario=off, t=rec.t, phi=rec.phi, theta=rec.theta, d_k=d_k, d_m=d_m,
                  ext_lat=ext_lat, ext_vert=ext_vert, window=window, nu=nu)


@dataclass(frozen=True)
class AxisModel:
    """x' = A x + B_fin g + B_ext e, angle = C x; g = fin [Z K M] (N, N m), e = the
    exogenous input of the OFF record (``row``: D; ``block``: the block's forces)."""

    axis: str  # 'roll' or 'pitch'
    kind: str  # 'row' or 'block'
    A: Array
    B_fin: Array  # (n, 3) from [Z K M]
    B_ext: Array  # (n, m)
    C: Array  # (n,) angle row

    def exogenous(self, off: OffRun) -> Array:
        """(N, m) the OFF record's exogenous input of this model."""
        if self.kind == 'row':
            return (off.d_k if self.axis == 'roll' else off.d_m)[:, None]
        return off.ext_lat if self.axis == 'roll' else off.ext_vert


@dataclass(frozen=True)
class Reaction:
    """The wave loads' linear reaction to the vehicle's motion, W = ... - A_add nu_dot + J nu:
    A_add the body-inertia part (exact, ``HullWaveLoads.added_inertia``), J the drag's
    Jacobian in nu averaged over the OFF run (statistical linearisation). (6, 6) each."""

    A_add: Array
    J: Array


def reaction(off: OffRun, *, samples: int = 200, step: float = 1.0e-3) -> Reaction:
    """The wave loads' reaction of ``off``'s scenario, the drag Jacobian by central
    differences (``step`` m/s, rad/s) at ``samples`` times of the statistics window along
    the OFF run (position n = U0 t, e = 0, psi = 0: the record has no position)."""
    from auv_sil.sim.engine import build_cores

    cores = build_cores(off.scenario)
    waves = cores.waves
    p = core_params(off.scenario)
    u0 = p.plant.vehicle.U0
    ks = np.flatnonzero(off.window)
    ks = ks[np.linspace(0, len(ks) - 1, min(samples, len(ks))).astype(int)]
    J = np.zeros((6, 6))
    for k in ks:
        t = float(off.t[k])
        eta = [u0 * t, 0.0, off.scenario.depth_m, float(off.phi[k]), float(off.theta[k]), 0.0]
        nu = off.nu[k].copy()
        acc = np.zeros(6)
        for j in (1, 2, 3, 4, 5):
            up, dn = nu.copy(), nu.copy()
            up[j] += step
            dn[j] -= step
            J[:, j] += (np.asarray(waves.wrench(t, eta, up, acc)) - np.asarray(waves.wrench(t, eta, dn, acc))) / (2 * step)
    return Reaction(A_add=np.asarray(waves.added_inertia), J=J / len(ks))


def axis_model(vp: VehicleParams, axis: str, kind: str, react: Reaction | None = None) -> AxisModel:
    """The linear model of ``axis`` ('roll', 'pitch') of kind 'row' or 'block'; with
    ``react``, the wave loads' reaction is part of its mass and damping (the model of the
    fins' effect; the OFF record's disturbance already holds the reaction along the OFF run)."""
    if axis not in ('roll', 'pitch'):
        raise BoundsError(f'axis = {axis!r}: allowed roll, pitch')
    if kind not in MODELS:
        raise BoundsError(f'model = {kind!r}: allowed {", ".join(MODELS)}')
    a, b = (np.asarray(m) for m in vp.lateral_matrices())
    c, d = (np.asarray(m) for m in vp.vertical_matrices())
    idx = [1, 3, 5] if axis == 'roll' else [2, 4]
    mass = a if axis == 'roll' else c
    damp = vp.U0 * (b if axis == 'roll' else d)
    if react is not None:
        mass = mass + react.A_add[np.ix_(idx, idx)]
        damp = damp + react.J[np.ix_(idx, idx)]
    k = vp.zG * vp.W
    if kind == 'row':
        inertia, dmp = mass[1, 1], -damp[1, 1]  # the p (q) row and column of the block
        A = np.array([[0.0, 1.0], [-k / inertia, -dmp / inertia]])  # [angle, rate]
        col = np.array([0.0, 1.0 / inertia])
        B_fin = np.zeros((2, 3))
        B_fin[:, 1 if axis == 'roll' else 2] = col
        return AxisModel(axis, kind, A, B_fin, col[:, None], np.array([1.0, 0.0]))
    minv = np.linalg.inv(mass)
    nb = len(idx)
    A = np.zeros((nb + 1, nb + 1))
    A[:nb, :nb] = minv @ damp
    g = np.array([vp.W - vp.B, -k, 0.0]) if axis == 'roll' else np.array([0.0, -k])
    A[:nb, nb] = minv @ g
    A[nb, 1] = 1.0  # the angle's rate is p (q): the second state of the block
    B_ext = np.zeros((nb + 1, nb))
    B_ext[:nb, :] = minv
    B_fin = np.zeros((nb + 1, 3))
    if axis == 'roll':  # [v p r phi]; fins give no Y, N: only K enters
        B_fin[:, 1] = B_ext[:, 1]
    else:  # [w q theta]; fins give Z and M
        B_fin[:, 0], B_fin[:, 2] = B_ext[:, 0], B_ext[:, 1]
    C = np.zeros(nb + 1)
    C[nb] = 1.0
    return AxisModel(axis, kind, A, B_fin, B_ext, C)


def foh_matrices(A: Array, B: Array, dt: float) -> tuple[Array, Array, Array]:
    """(Ad, B0, B1) with x_{k+1} = Ad x_k + B0 u_k + B1 u_{k+1}: exact for an input linear
    between the samples (first-order hold), from one matrix exponential."""
    n, m = B.shape
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n], M[:n, n:n + m], M[n:n + m, n + m:] = A, B, np.eye(m)
    E = linalg.expm(M * dt)
    ad, g1, g2 = E[:n, :n], E[:n, n:n + m], E[:n, n + m:]
    return ad, g1 - g2 / dt, g2 / dt


def simulate(A: Array, B: Array, u: Array, dt: float) -> Array:
    """(N, n) states of x' = A x + B u from x = 0, u (N, m) linear between samples."""
    ad, b0, b1 = foh_matrices(A, B, dt)
    u = np.asarray(u, dtype=float).reshape(len(u), -1)
    f = u[:-1] @ b0.T + u[1:] @ b1.T
    x = np.zeros((len(u), A.shape[0]))
    for k in range(len(u) - 1):
        x[k + 1] = ad @ x[k] + f[k]
    return x


@dataclass(frozen=True)
class Resonator:
    """A band-pass resonator: x'' + 2 zeta w0 x' + w0^2 x = s w (w: unit white noise), the
    disturbance d = x' (no power at zero frequency, as a wave spectrum: a plain resonator's
    flat low-frequency plateau would drive the slow pitch row ~20 times too hard).
    One-sided PSD per Hz S(w) = 2 s^2 w^2 / ((w0^2 - w^2)^2 + (2 zeta w0 w)^2), variance
    s^2 / (4 zeta w0)."""

    w0: float  # rad/s
    zeta: float
    s: float  # input intensity

    @property
    def variance(self) -> float:
        return self.s * self.s / (4.0 * self.zeta * self.w0)

    def psd(self, w: Array) -> Array:
        """One-sided PSD per Hz at the angular frequencies ``w`` (rad/s)."""
        w = np.asarray(w, dtype=float)
        return 2.0 * self.s ** 2 * w * w / ((self.w0 ** 2 - w * w) ** 2 + (2.0 * self.zeta * self.w0 * w) ** 2)

    def matrices(self) -> tuple[Array, Array]:
        """(A, B) of the state [x, x' = d] with the unit white-noise input."""
        return (np.array([[0.0, 1.0], [-self.w0 ** 2, -2.0 * self.zeta * self.w0]]),
                np.array([[0.0], [self.s]]))


def fit_resonator(records: list[Array], dt: float, *, band: tuple[float, float] = (0.1, 6.0),
                  floor: float = 0.01) -> Resonator:
    """The resonator whose PSD best fits (log least squares, within ``band`` rad/s where the
    PSD is above ``floor`` times its peak) the mean Welch PSD of the records (each sampled at ``dt``); its variance is then matched to the
    records' variance exactly."""
    if not records:
        raise BoundsError('fit_resonator: no records; allowed a list of >= 1 disturbance records')
    fs = 1.0 / dt
    nper = min(len(r) for r in records)
    nper = int(min(nper, round(60.0 * fs)))  # 60 s segments: 0.1 rad/s resolution
    psds = []
    for r in records:
        f, p = signal.welch(np.asarray(r) - np.mean(r), fs=fs, nperseg=nper)
        psds.append(p)
    w = 2.0 * math.pi * f
    p = np.mean(psds, axis=0)
    sel = (w >= band[0]) & (w <= band[1]) & (p > 0)
    sel &= p >= floor * np.max(p[sel])  # the spectrum's body: its far tails do not set zeta
    var = float(np.mean([np.var(r) for r in records]))
    w_peak = float(w[sel][np.argmax(p[sel])])

    def model(z: Array) -> Resonator:
        w0, zeta = math.exp(z[0]), math.exp(z[1])
        return Resonator(w0, zeta, math.sqrt(var * 4.0 * zeta * w0))

    def resid(z: Array) -> Array:
        return np.log(model(z).psd(w[sel])) - np.log(p[sel])

    fit = optimize.least_squares(resid, x0=[math.log(w_peak), math.log(0.3)],
                                 bounds=([math.log(0.05), math.log(0.02)], [math.log(20.0), math.log(2.0)]))
    return model(fit.x)
