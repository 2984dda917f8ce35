"""The reference MPC law (``law: mpc``, issue 25 item 2): the ``lqg`` law's Kalman filters and
model, with the fin-rate commands from a constrained quadratic programme solved by OSQP.

Pure numpy / scipy / OSQP (no rclpy, no plant, no sea). ``docs/explanation/reference_laws.md`` gives the
design and the measured solve times.

- **Estimate**: the two axes' Kalman filters of :mod:`auv_controller.lqg` at the control period.
- **Prediction model**: the same axes discretised at ``decimation`` control periods (dt_m),
  stacked into one model [x_roll, r_roll, x_pitch, r_pitch] with the inputs
  (v_roll, v_pitch), the modes' reference rates held over dt_m (the reference ramps). The
  wave-disturbance resonators are in the prediction: the controller acts on the predicted
  disturbance over the horizon.
- **Cost**: the LQR's stage cost of each axis over ``horizon`` steps, its Riccati cost-to-go as
  the terminal cost (with the limits inactive the MPC is the LQR).
- **Constraints** (every step of the horizon, each fin i = sign(c_i) r_roll + sign(d_i) r_pitch,
  the four fins' two distinct sign combinations): the reference within the stops,
  |r_roll +- r_pitch| <= F, and within the servo's linear band of the fin,
  |(r_roll - a_roll) +- (r_pitch - a_pitch)| <= T_s rate_max (so the predicted fin rate is
  within the rate limit). In roll-only mode the pitch inputs are fixed at zero.
- **Solver**: OSQP on the condensed QP (the inputs only: 2 x horizon variables), set up once;
  per solve only the linear cost and the bounds change (``update``), warm-started from the
  previous solution. A solve that does not finish (status not solved / solved inaccurate, or
  the iteration limit) falls back to the LQR on the same estimate.
- **Limits, whatever the solver returns**: the commands go through the same limit stage as
  ``lqg`` (roll priority, the stops, the servo's linear band of each measured fin angle), so
  the fin-rate commands keep every fin within its limits for any input. A non-finite or stale
  sample raises :class:`LawInputError` (the node commands the safe state).

Solve times: every solve's wall time (s) is kept in ``MpcLaw.solve_times`` (and the whole
step's in ``step_times``); :func:`timing_summary` gives the median, p99 and max.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import sparse

from auv_core.spec import check_fields, param

from .law import Law, LawContext, LawOutput, LawParamError, Sample
from .lqg import AxisDesign, LawCore, LqgParams, _holder
from .params import ControlMode

__all__ = ['MpcParams', 'MpcLaw', 'timing_summary']


@dataclass(frozen=True, kw_only=True)
class MpcParams(LqgParams):
    """The LQG law's figures (the filters, the disturbance models, the cost) and the MPC's horizon."""

    horizon: int = param(20, low=2, high=200, doc='prediction steps N',
                         source='design: N dt_m = 1 s, about a third of the wave encounter periods')
    decimation: int = param(5, low=1, high=50,
                            doc='prediction step dt_m in control periods (and the solve period)',
                            source='design: dt_m = 50 ms at 100 Hz (the servo lag is 0.1 s)')
    eps: float = param(1e-4, low=1e-8, high=1e-1, doc='OSQP absolute and relative tolerances', source='design')
    max_iter: int = param(200, low=10, high=100000, doc='OSQP iteration limit per solve',
                          source='design: keeps the solve within the control period on a shared core')

    def validate(self) -> MpcParams:
        check_fields(self, error=LawParamError)
        return self


def _stack(r: AxisDesign, p: AxisDesign) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    nr, npp = r.A8.shape[0], p.A8.shape[0]
    n = nr + npp
    A = np.zeros((n, n))
    A[:nr, :nr], A[nr:, nr:] = r.A8, p.A8
    B = np.zeros((n, 2))
    B[:nr, 0], B[nr:, 1] = r.B8, p.B8
    Q = np.zeros((n, n))
    Q[:nr, :nr], Q[nr:, nr:] = r.Q8, p.Q8
    S = np.zeros((n, n))
    S[:nr, :nr], S[nr:, nr:] = r.S8, p.S8
    return A, B, Q, S


class MpcLaw(Law):
    """Reference MPC: the LQG's Kalman filters and an OSQP constrained MPC on the fin-rate
    commands (angle and rate limits of the shared fins), warm-started, decimated."""

    name = 'mpc'
    Params = MpcParams
    inputs = frozenset()
    #: the most recent instance, as a call (a timing study reads it after a run)
    last: Callable[[], MpcLaw] | None = None

    def __init__(self, params: MpcParams, context: LawContext) -> None:
        super().__init__(params, context)
        p = params.validate()
        self.core = LawCore(p, context)
        self.solve_times: list[float] = []
        self.step_times: list[float] = []
        self.fallbacks = 0
        self.rebuilds = 0
        self._built = -1
        self._build()
        self._k = 0
        self._v = np.zeros(2)
        MpcLaw.last = _holder(self)

    def _build(self) -> None:
        """The condensed QP of the core's current disturbance models (set up once per model)."""
        import osqp  # the controller package's solver dependency (rosdep key python3-osqp)

        p, c = self.params, self.core
        dt_m = p.decimation * c.T
        dr = c.design('roll', *c.dist['roll'], T=dt_m)
        dp = c.design('pitch', *c.dist['pitch'], T=dt_m)
        A, B, Q, S = _stack(dr, dp)
        N = p.horizon
        nx = A.shape[0]
        nr = dr.A8.shape[0]
        ir, ip = nr - 1, nx - 1  # the modes' references
        self._nr = nr
        # condensed prediction X_j = A^j X0 + sum A^(j-1-i) B U_i, j = 1..N
        Sx = np.zeros((N * nx, nx))
        Su = np.zeros((N * nx, 2 * N))  # U ordered [v_r(0), v_p(0), v_r(1), ...]
        powers = [np.eye(nx)]
        for _ in range(N):
            powers.append(A @ powers[-1])
        for j in range(1, N + 1):
            Sx[(j - 1) * nx:j * nx] = powers[j]
            for i in range(j):
                Su[(j - 1) * nx:j * nx, 2 * i:2 * i + 2] = powers[j - 1 - i] @ B
        Qbar = sparse.block_diag([Q] * (N - 1) + [S]).toarray()
        Rbar = np.diag(np.tile([dr.r_v, dp.r_v], N))
        H = Su.T @ Qbar @ Su + Rbar
        H = 0.5 * (H + H.T)
        self._F = Su.T @ Qbar @ Sx  # q = F X0
        # constraints per step j: the stops (r_r + r_p, r_r - r_p) and the servo's linear band
        Crow = np.zeros((4, nx))
        Crow[0, ir], Crow[0, ip] = 1.0, 1.0
        Crow[1, ir], Crow[1, ip] = 1.0, -1.0
        Crow[2, ir], Crow[2, 2], Crow[2, ip], Crow[2, nr + 2] = 1.0, -1.0, 1.0, -1.0
        Crow[3, ir], Crow[3, 2], Crow[3, ip], Crow[3, nr + 2] = 1.0, -1.0, -1.0, 1.0
        Cbar = np.kron(np.eye(N), Crow)
        G = Cbar @ Su
        self._CSx = Cbar @ Sx
        self._lim = np.tile([c.F, c.F, c.band, c.band], N)
        vmax = 10.0 * c.rate_max
        roll_only = self.context.mode is ControlMode.ROLL_ONLY
        self._ub = np.tile([vmax, 0.0 if roll_only else vmax], N)
        Afull = np.vstack([G, np.eye(2 * N)])
        self._solver = osqp.OSQP()
        self._solver.setup(P=sparse.csc_matrix(np.triu(H)), q=np.zeros(2 * N), A=sparse.csc_matrix(Afull),
                           l=np.concatenate([-self._lim, -self._ub]), u=np.concatenate([self._lim, self._ub]),
                           eps_abs=p.eps, eps_rel=p.eps, max_iter=p.max_iter, warm_starting=True, polishing=False,
                           verbose=False)
        self._K = np.zeros((2, nx))
        self._K[0, :nr], self._K[1, nr:] = c.roll.K, c.pitch.K  # the LQR fallback (at the control period)
        self._built = c.version
        self.rebuilds += 1

    def reset(self) -> None:
        self.core.reset()
        if self._built != self.core.version:
            self._build()
        self._k = 0
        self._v = np.zeros(2)

    def _state(self, xr: np.ndarray, xp: np.ndarray) -> np.ndarray:
        rr, rp = self.core.mode_refs()
        return np.concatenate([xr, [rr], xp, [rp]])

    def step(self, x: Sample) -> LawOutput:
        t0 = time.perf_counter()
        c = self.core
        al = c.check(x)
        xr, xp = c.estimate(x, al)
        if self._built != c.version:  # the sea model switched: the QP of the new model
            self._build()
        X0 = self._state(xr, xp)
        if self._k % self.params.decimation == 0:
            q = self._F @ X0
            cx = self._CSx @ X0
            l = np.concatenate([-self._lim - cx, -self._ub])
            u = np.concatenate([self._lim - cx, self._ub])
            self._solver.update(q=q, l=l, u=u)
            ts = time.perf_counter()
            res = self._solver.solve(raise_error=False)  # the status is checked below
            self.solve_times.append(time.perf_counter() - ts)
            ok = res.info.status in ('solved', 'solved inaccurate') and res.x is not None \
                and np.all(np.isfinite(res.x))
            if ok:
                self._v = np.asarray(res.x[:2], dtype=float)
            else:
                self.fallbacks += 1
                self._v = -(self._K @ X0)
        self._k += 1
        rr, rp = X0[self._nr - 1], X0[-1]
        cmd, sat, ar, ap = c.apply(rr + c.T * float(self._v[0]), rp + c.T * float(self._v[1]), al, x.mode)
        self.step_times.append(time.perf_counter() - t0)
        return LawOutput((float(cmd[0]), float(cmd[1]), float(cmd[2]), float(cmd[3])), float(xr[0]), float(xp[0]), float(xr[4]), float(xp[4]),
                         ar * c.g_r, ap * c.g_p, bool(sat))


def timing_summary(times: list[float]) -> dict[str, float]:
    """Median, p99 and max (ms) of a list of wall times (s)."""
    if not times:
        return {'n': 0, 'median_ms': math.nan, 'p99_ms': math.nan, 'max_ms': math.nan}
    a = 1e3 * np.asarray(times)
    return {'n': int(a.size), 'median_ms': float(np.median(a)), 'p99_ms': float(np.percentile(a, 99)),
            'max_ms': float(a.max())}
