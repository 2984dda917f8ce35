"""Wave force and moment on the simplified hull, seed [10]-[13] and the dF/dM integrals.

Force density (body FRD, nominal orientation; docs/explanation/model.md section 3 has the readings):

    drag     dF_d = C_D,d rho |V_rel,d| V_rel,d / 2 dA_d                         [11]
    inertia  dF_d = C_M,d rho (a_W,d - a_body,d) dV                              [12]
    V_rel = V_W - (v_lin - U0 e_x + omega x r),  a_body = v_lin_dot + omega_dot x r   [13]

d = x over the end view (surge, dF_yz), d = y over the side view (sway, dF_xz), d = z over
the plan view (heave, dF_xy). The seed's inertia element rho (column length) (a_W - a) dA
is integrated along each column, i.e. over the volume (exactly the seed's element where a_W
is uniform along the column, and it keeps each point's own phase along the 5.3 m surge
columns). The drag element takes the column-mean relative velocity. Moments about the
origin (centre of buoyancy, mid-length): K = y dFz - z dFy, M = z dFx - x dFz,
N = x dFy - y dFx, or the seed's arms (MomentArms.SEED).

The wave kinematics of each hull point r = (x, y, z) are those of the sea [6]-[7] at the
earth position of that point: phase th_i = w_i t - k_i (X0 + x cos g + y sin g) + eps_i and
attenuation exp(-k_i (d + z)), where X0 = n cos(beta) + e sin(beta) is the vehicle's
position along the wave direction beta, g = beta - psi0 the encounter angle and d the
depth of the origin: with ``DepthReference.NOMINAL`` the fixed h_B = ``nominal_depth`` (the
paper's condition, the vehicle assumed held at h_B by a depth keeping loop outside this
study), with ``DepthReference.ACTUAL`` the vehicle's ``eta[2]``. Since cos(al_i - k_i xi) = cos(al_i) cos(k_i xi) + sin(al_i) sin(k_i xi),
every integral is a fixed linear map of the 2N numbers e^{-k_i d} (cos al_i, sin al_i),
al_i = w_i t - k_i X0 + eps_i: the maps are built once here, so that a call costs one
exp and one cos over 2N values and three small matrix-vector products.
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import loads_jit
from .hull import ColumnQuadrature, HullGeometry, View, column_quadrature, volume_quadrature
from .params import (
    DepthReference,
    MomentArms,
    PhaseReference,
    WaveInputError,
    WaveParamError,
    WaveParams,
)
from auv_core.jit import COMPILED
from .sea import LongCrestedSea, encounter_frequency, sea_from_params

__all__ = ["HullWaveLoads", "WrenchParts"]


@dataclass(frozen=True, eq=False)
class WrenchParts:
    """The wave wrench split into its parts, each (6,) [X Y Z K M N] body FRD (N, N m).

    Attributes:
        drag: drag part [11] on the relative velocity.
        inertia_wave: inertia part of the fluid acceleration, C_M rho int a_W dV [12].
        inertia_body: inertia part of the body's acceleration, -C_M rho int a_body dV [12], [13]
            (zero when ``relative_acceleration`` is False).
    """

    drag: NDArray[np.float64]
    inertia_wave: NDArray[np.float64]
    inertia_body: NDArray[np.float64]

    @property
    def inertia(self) -> NDArray[np.float64]:
        """Inertia part on the relative acceleration, inertia_wave + inertia_body (6,)."""
        return self.inertia_wave + self.inertia_body

    @property
    def total(self) -> NDArray[np.float64]:
        """The wrench, (inertia_wave + drag) + inertia_body (6,); equals ``wrench()``."""
        return (self.inertia_wave + self.drag) + self.inertia_body


def _skew(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """(P, 3, 3) matrices S with S @ f = r x f for (P, 3) points r."""
    x, y, z = r[:, 0], r[:, 1], r[:, 2]
    o = np.zeros_like(x)
    return np.stack([np.stack([o, -z, y], -1), np.stack([z, o, -x], -1),
                     np.stack([-y, x, o], -1)], axis=1)


def _wrench_map(r: NDArray[np.float64], arms: MomentArms) -> NDArray[np.float64]:
    """(P, 6, 3) maps from a point force (Fx, Fy, Fz) at r to [X Y Z K M N] about the origin."""
    T = np.zeros((r.shape[0], 6, 3))
    T[:, 0, 0] = T[:, 1, 1] = T[:, 2, 2] = 1.0
    if arms is MomentArms.CROSS_PRODUCT:
        T[:, 3:, :] = _skew(r)  # K = y Fz - z Fy, M = z Fx - x Fz, N = x Fy - y Fx
    else:  # the seed's dM_x = y dF_xy, dM_y = x dF_xy (FRD: -x Fz), dM_z = x dF_xz
        T[:, 3, 2] = r[:, 1]
        T[:, 4, 2] = -r[:, 0]
        T[:, 5, 1] = r[:, 0]
    return T


def _body_map(r: NDArray[np.float64]) -> NDArray[np.float64]:
    """(P, 3, 6) maps J with J @ nu = v_lin + omega x r at points r [13] (generalised)."""
    J = np.zeros((r.shape[0], 3, 6))
    J[:, 0, 0] = J[:, 1, 1] = J[:, 2, 2] = 1.0
    J[:, :, 3:] = -_skew(r)  # omega x r = -r x omega
    return J


_MAX_QUADRATURE_TERMS = 2.0e7  # (points x components) of the inertia precompute: ~1 GB at most


def _quadrature_size(geom: HullGeometry, kmax: float, wmax: float, n: int) -> tuple[int, int, int]:
    """Volume quadrature (axial, radial, azimuth points) that resolves the shortest wave
    k_max on the hull; WaveParamError if the precompute would be unreasonably large."""
    nx = max(16, math.ceil(kmax * geom.a) + 12)
    rmax = max(geom.R, geom.c)
    nr = max(8, math.ceil(kmax * rmax) + 6)
    nphi = max(16, 2 * math.ceil(kmax * rmax) + 12)
    if nx * nr * nphi * n > _MAX_QUADRATURE_TERMS:
        raise WaveParamError(
            f"the sea's shortest waves ({2.0 * math.pi / kmax:.3g} m, w = {wmax:.3g} rad/s) need a hull "
            f"quadrature of {nx * nr * nphi} points x {n} components; allowed: at most "
            f"{_MAX_QUADRATURE_TERMS:.0e} terms (raise T1, lower w_max or n_components)")
    return nx, nr, nphi


def check_size(params: WaveParams) -> None:
    """Raise WaveParamError (one line) if ``params`` would need an unreasonably large hull
    quadrature; cheap, so scenario validation can run it before any process starts."""
    _, w_hi = params.resolved_band()
    k_hi = w_hi * w_hi / params.g
    _quadrature_size(HullGeometry(params.R, params.L, params.height), k_hi, w_hi, params.n_components)


def _f64(a: ArrayLike) -> NDArray[np.float64]:
    """A (6,) float64 array for the kernel (no copy if ``a`` is one already)."""
    if type(a) is np.ndarray and a.dtype == np.float64:
        return a
    return np.array(a, dtype=np.float64)


def _state_arrays(eta: ArrayLike, nu: ArrayLike,
                  nu_dot: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """eta, nu, nu_dot as float64 arrays; WaveInputError unless each is of shape (6,)."""
    e, v, a = _f64(eta), _f64(nu), _f64(nu_dot)
    if e.shape != (6,) or v.shape != (6,) or a.shape != (6,):
        raise WaveInputError(f"eta, nu, nu_dot must be 6 numbers each (shapes {e.shape}, {v.shape}, "
                             f"{a.shape})")
    return e, v, a


# t, eta, nu, nu_dot as 19 doubles into the head of the kernel's buffer (loads_jit.pack_blob):
# for lists and tuples of numbers, the cheapest conversion there is (a Python float is stored
# as it is, an int or numpy scalar as float() gives it, which is what np.array does too).
_pack_state = struct.Struct(f"{loads_jit.STATE_SIZE}d").pack_into
_ndarray = np.ndarray
_empty = np.empty


def _compiled_wrench(blob: NDArray[np.float64], t: float, eta: ArrayLike, nu: ArrayLike, nu_dot: ArrayLike,
                     out: NDArray[np.float64]) -> float:
    """The compiled kernel on the buffer ``blob`` (``loads_jit.pack_blob``): the wrench into
    ``out``, the elevation zeta returned. Lists and tuples go straight into the buffer's
    state block (see _pack_state); anything else is converted (and checked) first."""
    if type(eta) is not _ndarray and type(nu) is not _ndarray and type(nu_dot) is not _ndarray:
        try:
            _pack_state(blob, 0, t, *eta, *nu, *nu_dot)
            packed = len(eta) == 6 and len(nu) == 6  # (19 numbers in all: nu_dot has 6)
        except (TypeError, struct.error):
            packed = False  # not numbers: the general path converts or raises
        if packed:
            return loads_jit.wrench_packed(blob, out)
    e, v, a = _state_arrays(eta, nu, nu_dot)
    return loads_jit.wrench_packed_state(float(t), e, v, a, blob, out)


def _sinhc(u: NDArray[np.float64]) -> NDArray[np.float64]:
    """sinh(u)/u, 1 at u = 0."""
    out = np.ones_like(u)
    big = np.abs(u) > 1e-4
    out[big] = np.sinh(u[big]) / u[big]
    small = ~big
    out[small] = 1.0 + u[small] ** 2 / 6.0
    return out


class HullWaveLoads:
    """Wave wrench on the simplified NPS AUV II hull (seed [4]-[13]).

    Build once per run; :meth:`wrench` is then cheap (a few microseconds at N = 100) and
    deterministic (same inputs, bit-identical output). Linear theory: the hull grid keeps
    the nominal orientation (roll = pitch = 0, heading psi0 = ``params.heading_deg``); the
    vehicle's actual north/east position (or the nominal track) sets the wave phase, and the
    depth of ``params.depth_reference`` the attenuation: NOMINAL the fixed
    ``params.nominal_depth`` h_B (the paper's condition: the vehicle is assumed held at h_B
    by a depth keeping loop outside this study, seed section 6 gives fixed depths), ACTUAL
    the vehicle's ``eta[2]`` (follows the vehicle). The relative velocity and acceleration
    of [13] are the same in both.

    Args:
        params: sea state, hull and options; validated here.
        dt: the period at which the caller evaluates the wrench (s); the highest encounter
            frequency must be below the Nyquist frequency pi/dt.
        sea: optional explicit sea (e.g. one regular component for tests); default the
            irregular ITTC sea of ``params``. Its direction is the earth-frame travel
            direction beta; the encounter angle used for the hull is beta - psi0.
        compiled: evaluate with the compiled kernel ``loads_jit.wrench_into`` (default,
            unless ``AUV_SIL_CORES=reference``; called through ``loads_jit.wrench_packed``
            on one buffer of its arrays, which is cheaper to call from Python and gives the
            same bits) or with the numpy reference. The two agree to rounding
            (``tests/unit/test_compiled_cores.py``), not bit for bit.

    Raises:
        WaveParamError: a parameter, or dt, is out of range.
    """

    def __init__(self, params: WaveParams, dt: float, *, sea: LongCrestedSea | None = None,
                 compiled: bool = COMPILED) -> None:
        params.validate()
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0.0 < dt <= 10.0):
            raise WaveParamError(f"dt = {dt!r} s is out of range: must be > 0 and <= 10 s")
        self.params = params
        self.dt = float(dt)
        self.sea = sea if sea is not None else sea_from_params(params)
        self.geometry = HullGeometry(params.R, params.L, params.height)
        sea_ = self.sea
        beta = sea_.direction
        gamma = beta - params.heading
        self.encounter_angle = gamma  # gamma (rad) used for the hull phase
        we = np.abs(encounter_frequency(sea_.omega, params.speed, gamma, sea_.g))
        w_top = float(max(np.max(sea_.omega), np.max(we)))
        if w_top * self.dt >= math.pi:
            raise WaveParamError(
                f"dt = {dt} s is out of range: must be < pi/{w_top:.4g} rad/s = "
                f"{math.pi / w_top:.4g} s (Nyquist of the highest wave frequency)")

        n = sea_.n_components
        w, amp, k, eps = sea_.omega, sea_.amplitude, sea_.k, sea_.phase
        cg, sg = math.cos(gamma), math.sin(gamma)
        rho = params.rho
        cm = rho * np.array([params.C_M_axial, params.C_M, params.C_M])  # rho C_M per axis
        cd = 0.5 * rho * np.array([params.C_D_axial, params.C_D, params.C_D])  # rho C_D/2
        geom = self.geometry

        # ---- inertia [12]: volume integrals of the acceleration, per component
        nx, nr, nphi = _quadrature_size(geom, float(np.max(k)), float(np.max(w)), n)
        rv, wv = volume_quadrature(geom, nx, nr, nphi)
        xi = rv[:, 0] * cg + rv[:, 1] * sg
        att = np.exp(-k[:, None] * rv[None, :, 2]) * wv[None, :]  # (N, P) e^{-k z} dV
        Cc = att * np.cos(k[:, None] * xi[None, :])
        Cs = att * np.sin(k[:, None] * xi[None, :])
        aw2 = (amp * w * w)[:, None]
        # a_x = -A w^2 cg sin(th), a_y = -A w^2 sg sin(th), a_z = A w^2 cos(th), with
        # cos(th) = c Cc + s Cs and sin(th) = s Cc - c Cs: coefficients of c and of s
        acc_c = np.stack([aw2 * cg * Cs, aw2 * sg * Cs, aw2 * Cc])  # (3, N, P)
        acc_s = np.stack([-aw2 * cg * Cc, -aw2 * sg * Cc, aw2 * Cs])
        Tv = _wrench_map(rv, params.moment_arms) * cm[None, None, :]  # (P, 6, 3)
        G = np.concatenate([np.einsum("pkd,dnp->kn", Tv, acc_c),
                            np.einsum("pkd,dnp->kn", Tv, acc_s)], axis=1)  # (6, 2N)
        self._A_body: NDArray[np.float64] = np.einsum(
            "p,pkd,pdl->kl", wv, Tv, _body_map(rv))  # (6, 6)

        # ---- drag [11]: column-mean relative velocity at the columns of each view
        rows, bmaps, tcols = [], [], []
        self.columns: tuple[ColumnQuadrature, ...] = tuple(
            column_quadrature(geom, view, params.n_axial, params.n_transverse, params.n_azimuth)
            for view in (View.END, View.SIDE, View.PLAN))
        aw = (amp * w)[:, None]
        for cq in self.columns:
            r = cq.centres
            d = cq.axis
            xi_c = r[:, 0] * cg + r[:, 1] * sg
            kl = k[:, None] * cq.half_length[None, :]
            if cq.view is View.PLAN:
                mean = _sinhc(kl)  # mean of e^{-k s} over the column along z
            elif cq.view is View.SIDE:
                mean = np.sinc(kl * sg / math.pi)  # mean of the phase over y
            else:
                mean = np.sinc(kl * cg / math.pi)  # mean of the phase over x
            fac = np.exp(-k[:, None] * r[None, :, 2]) * mean
            Vc = fac * np.cos(k[:, None] * xi_c[None, :])
            Vs = fac * np.sin(k[:, None] * xi_c[None, :])
            # u_x = A w cg cos(th), u_y = A w sg cos(th), w_z = A w sin(th)
            if d == 0:
                vc, vs = aw * cg * Vc, aw * cg * Vs
            elif d == 1:
                vc, vs = aw * sg * Vc, aw * sg * Vs
            else:
                vc, vs = -aw * Vs, aw * Vc
            rows.append(np.concatenate([vc.T, vs.T], axis=1))  # (P, 2N)
            bmaps.append(_body_map(r)[:, d, :])  # (P, 6)
            tcols.append(_wrench_map(r, params.moment_arms)[:, :, d].T * (cd[d] * cq.area))
        self.n_points = int(sum(cq.area.size for cq in self.columns))
        P = self.n_points
        D = np.concatenate(rows, axis=0)  # (P, 2N) column-mean wave velocity
        B = np.concatenate(bmaps, axis=0)  # (P, 6) body velocity at the columns
        A_body = self._A_body
        if not params.relative_velocity:
            B = np.zeros_like(B)
        if not params.relative_acceleration:
            A_body = np.zeros_like(A_body)
        self._G, self._D, self._B, self._A = G, D, B, A_body
        # fused map of x = [e^{-kd} cos al (N) | e^{-kd} sin al (N) | nu (6) | nu_dot (6)]:
        # y[:6] = G cs - A nu_dot (inertia), y[6:] = D cs - B nu (relative velocity, less U0)
        W = np.zeros((6 + P, 2 * n + 12))
        W[:6, :2 * n] = G
        W[:6, 2 * n + 6:] = -A_body
        W[6:, :2 * n] = D
        W[6:, 2 * n:2 * n + 6] = -B
        self._W = np.ascontiguousarray(W)
        self._b0 = params.speed * B[:, 0]  # the steady surge U0 is not relative motion
        self._T = np.ascontiguousarray(np.concatenate(tcols, axis=1))  # (6, P)

        # ---- per-call phase map: [w | w] t - [k | k] X0 + [eps | eps - pi/2], so that
        # cos() of it gives [cos al | sin al]
        self._n = n
        self._M3 = np.ascontiguousarray(
            np.stack([np.concatenate([w, w]), -np.concatenate([k, k]),
                      np.concatenate([eps, eps - 0.5 * math.pi])], axis=1))  # (2N, 3)
        self._mk2 = -np.concatenate([k, k])
        self._v3 = np.ones(3)
        # DepthReference.NOMINAL: the attenuation e^{-k h_B} is fixed, computed once here
        # (the same expression as the ACTUAL path, so both agree bit for bit at d = h_B)
        self._att_nominal: NDArray[np.float64] | None = None
        if params.depth_reference is DepthReference.NOMINAL:
            self._att_nominal = np.exp(self._mk2 * float(params.nominal_depth))  # type: ignore[arg-type]
        self._amp_elev = np.ascontiguousarray(amp, dtype=np.float64)  # zeta = sum a_i cos(al_i) [4]
        self._cb, self._sb = math.cos(beta), math.sin(beta)
        self._odometry = params.phase_reference is PhaseReference.ODOMETRY
        self._track_rate = params.speed * math.cos(gamma)  # dX0/dt on the nominal track (m/s)
        # The compiled kernel (loads_jit.wrench_into) on these same maps; None: the numpy
        # reference path below (AUV_SIL_CORES=reference, or ``compiled=False``).
        self._kernel_args: tuple[NDArray[np.float64], ...] | None = None
        # The same arrays in one buffer, for the calls from Python (loads_jit.wrench_packed:
        # two array arguments to unbox instead of fourteen); not shared with kernel_args.
        self._blob: NDArray[np.float64] | None = None
        if compiled:
            self._kernel_args = loads_jit.pack(
                self._W, self._b0, self._T, w, k, eps, amp, self._att_nominal,
                odometry=self._odometry, cb=self._cb, sb=self._sb, track_rate=self._track_rate)
            self._blob = loads_jit.pack_blob(*self._kernel_args)

    # ------------------------------------------------------------------ properties
    @property
    def volume(self) -> float:
        """Displaced volume of the hull (m^3), analytic."""
        return self.geometry.volume

    @property
    def added_inertia(self) -> NDArray[np.float64]:
        """(6, 6) A with inertia_body = -A nu_dot, rho int T diag(C_M) J dV (kg, kg m, kg m^2).

        Computed whatever ``relative_acceleration`` says (which only switches its use).
        """
        return self._A_body.copy()

    # ------------------------------------------------------------------ evaluation
    def _x(self, t: float, eta: ArrayLike, nu: ArrayLike, nu_dot: ArrayLike, *, elevation: bool = False):
        """(2N + 12,) [e^{-k d} cos al | e^{-k d} sin al | nu | nu_dot], al = w t - k X0 + eps,
        d = h_B (NOMINAL) or eta[2] (ACTUAL); with ``elevation``, also the surface elevation
        sum a_i cos al_i (m) at (n, e)."""
        if self._odometry:
            X0 = eta[0] * self._cb + eta[1] * self._sb  # type: ignore[index]
        else:
            X0 = self._track_rate * t
        n2 = 2 * self._n
        x = np.empty(n2 + 12)
        c = x[:n2]
        v3 = self._v3  # reused (t, X0, 1): no tuple -> array conversion per call
        v3[0] = t
        v3[1] = X0
        np.dot(self._M3, v3, out=c)
        np.cos(c, out=c)
        zeta = float(self._amp_elev @ c[:self._n]) if elevation else 0.0
        att = self._att_nominal
        if att is None:
            c *= np.exp(self._mk2 * eta[2])  # type: ignore[index]
        else:
            c *= att
        x[n2:n2 + 6] = nu
        x[n2 + 6:] = nu_dot
        return (x, zeta) if elevation else x

    def _wrench_of(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        y = self._W @ x
        v = y[6:]
        v += self._b0
        return y[:6] + self._T @ (v * np.abs(v))

    def wrench_and_elevation(
        self, t: float, eta: ArrayLike, nu: ArrayLike, nu_dot: ArrayLike
    ) -> tuple[NDArray[np.float64], float]:
        """:meth:`wrench` and the surface elevation zeta (m, up) [4] at the vehicle's north/east
        position, from the same component phases (one evaluation of the sea per step).

        The wrench is bit-identical to :meth:`wrench`; the elevation equals
        ``elevation(t, eta[0], eta[1])`` to rounding (the wave node publishes it).
        """
        blob = self._blob
        if blob is not None:
            out = _empty(6)
            return out, _compiled_wrench(blob, t, eta, nu, nu_dot, out)
        x, zeta = self._x(t, eta, nu, nu_dot, elevation=True)
        return self._wrench_of(x), zeta

    def wrench(
        self, t: float, eta: ArrayLike, nu: ArrayLike, nu_dot: ArrayLike
    ) -> NDArray[np.float64]:
        """Wave wrench tau = [X Y Z K M N] (N, N m), body FRD about the origin.

        Args:
            t: time (s).
            eta: (6,) [n e d phi theta psi] NED position (m) and Euler angles (rad); only
                n, e (phase, ODOMETRY) and d (depth of the origin, > R; ACTUAL depth
                reference only) are used.
            nu: (6,) [u v w p q r] body FRD velocities (m/s, rad/s); u includes the steady
                U0, which is removed from the relative velocity.
            nu_dot: (6,) body accelerations (m/s^2, rad/s^2), e.g. a backward difference.

        Returns:
            (6,) float64, a new array. Same inputs give bit-identical output.

        Raises:
            WaveInputError: (compiled path) eta, nu or nu_dot is not 6 numbers.
        """
        blob = self._blob
        if blob is not None:
            out = _empty(6)
            _compiled_wrench(blob, t, eta, nu, nu_dot, out)
            return out
        return self._wrench_of(self._x(t, eta, nu, nu_dot))

    def reference_wrench_and_elevation(
        self, t: float, eta: ArrayLike, nu: ArrayLike, nu_dot: ArrayLike
    ) -> tuple[NDArray[np.float64], float]:
        """:meth:`wrench_and_elevation` by the numpy reference, whatever ``compiled`` says."""
        x, zeta = self._x(t, eta, nu, nu_dot, elevation=True)
        return self._wrench_of(x), zeta

    @property
    def compiled(self) -> bool:
        """True if :meth:`wrench` runs the compiled kernel (``loads_jit``)."""
        return self._kernel_args is not None

    @property
    def kernel_args(self) -> tuple[NDArray[np.float64], ...]:
        """The constant and scratch arrays of ``loads_jit.wrench_into`` (after ``nu_dot``,
        before ``out``), for a compiled caller such as the engine's fused loop."""
        if self._kernel_args is None:
            raise RuntimeError('HullWaveLoads built with compiled=False has no kernel arguments')
        return self._kernel_args

    def wrench_parts(
        self, t: float, eta: ArrayLike, nu: ArrayLike, nu_dot: ArrayLike
    ) -> WrenchParts:
        """The wrench of :meth:`wrench` split into drag, wave inertia and body inertia.

        Same arguments as :meth:`wrench`; ``total`` equals it to rounding (~1e-15 relative).
        """
        x = self._x(t, eta, nu, nu_dot)
        n2 = 2 * self._n
        cs = x[:n2]
        v = self._D @ cs - self._B @ x[n2:n2 + 6] + self._b0
        return WrenchParts(drag=self._T @ (v * np.abs(v)), inertia_wave=self._G @ cs,
                           inertia_body=-(self._A @ x[n2 + 6:]))

    def column_velocity(self, t: float, eta: ArrayLike) -> NDArray[np.float64]:
        """(P,) column-mean wave velocity along each drag column's axis (m/s), END, SIDE, PLAN."""
        x = self._x(t, eta, np.zeros(6), np.zeros(6))
        return self._D @ x[:2 * self._n]

    def elevation(self, t: ArrayLike, x: ArrayLike, y: ArrayLike) -> NDArray[np.float64]:
        """Surface elevation zeta (m, up) [6] at earth north x, east y (m) and time t (s)."""
        return self.sea.elevation(t, x, y)

    def acceleration_estimate(self, nu: ArrayLike, nu_prev: ArrayLike) -> NDArray[np.float64]:
        """Backward difference (nu - nu_prev)/dt (6,), as conventions.md step 2 asks."""
        return (np.asarray(nu, dtype=np.float64) - np.asarray(nu_prev, dtype=np.float64)) / self.dt

    @staticmethod
    def check_state(eta: ArrayLike, nu: ArrayLike, nu_dot: ArrayLike) -> None:
        """Raise WaveInputError unless eta, nu, nu_dot are finite (6,) arrays.

        For the node and engine edges; :meth:`wrench` itself does not check (cost).
        """
        for name, value in (("eta", eta), ("nu", nu), ("nu_dot", nu_dot)):
            a = np.asarray(value, dtype=np.float64)
            if a.shape != (6,) or not np.all(np.isfinite(a)):
                raise WaveInputError(f"{name} = {a!r} is not usable: must be 6 finite numbers")
