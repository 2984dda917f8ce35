"""NPS AUV II near-surface plant: the seed's simplified model [1]-[3] with four fins.

Model (conventions.md: NED earth frame, FRD body frame, origin at the centre of buoyancy):

- surge held, u = U0 [1];
- sway-roll-yaw [2]:  a @ [vdot, pdot, rdot] = U0 b @ [v, p, r] + [Y, K, N] + g_lat
- heave-pitch [3]:    c @ [wdot, qdot] = U0 d @ [w, q] + [Z, M] + g_vert
  with the matrices of ``VehicleParams.lateral_matrices`` / ``vertical_matrices`` and the
  exact hydrostatics (reading 13, [34], [41]) g_lat = [(W-B) cos(theta) sin(phi),
  -zG W cos(theta) sin(phi), 0], g_vert = [(W-B) cos(theta) cos(phi), -zG W sin(theta)];
- [X Y Z K M N] = tau_wave + fin wrench (``auv_core.fins``, [14]-[26]); X is ignored
  because surge is held;
- kinematics (Fossen 2011, eqs. 2.18 and 2.29): NED position rate = R_zyx(phi, theta, psi)
  @ [U0, v, w], Euler rates = T(phi, theta) @ [p, q, r];
- fins: alpha_dot = omega, omega_dot from the actuator (``auv_core.actuator``).

State x (20,) = [eta (6): n, e, d (m), phi, theta, psi (rad); nu (6): u, v, w (m/s), p, q,
r (rad/s); alpha (4) (rad); omega (4) (rad/s)]. Input u (10,) = [omegadot (4) (rad/s^2),
tau_wave (6) [X Y Z K M N] (N, N m)].

Three implementations: ``f`` (numpy, readable, the python-control signature) with
``rk4_step``; ``Plant`` with ``compiled=False`` (plain Python floats, ~10x faster), which
must agree with ``f`` to 1e-12; and ``Plant`` compiled (the default; ``plant_jit``, numba),
a port of the plain-float path that is bit-identical to it.
"""
from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_core.spec import check_fields, param
from auv_plant import plant_jit
from auv_core.actuator import ActuatorMode, ActuatorParams, limited_substep
from auv_plant.fin_actuator import FinServo, FinServoParams
from auv_core.fins import FinParams, fin_wrench
from auv_core.jit import COMPILED
from auv_core.vehicle import VehicleParams, check_range
from auv_plant.errors import PlantInputError, PlantParamError

__all__ = [
    'N_INPUT',
    'N_STATE',
    'Plant',
    'PlantParams',
    'f',
    'linearised_lateral',
    'linearised_vertical',
    'rk4_step',
]

FloatVector = Sequence[float] | NDArray[np.float64]  # (n,) floats: list or ndarray
N_STATE = 20  # eta (6), nu (6), alpha (4), omega (4)
N_INPUT = 10  # omegadot (4), tau_wave (6)
_INF = math.inf


@dataclass(frozen=True)
class PlantParams:
    """Everything the plant needs: vehicle, fins, actuator and the RK4 step."""

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    fins: FinParams = field(default_factory=FinParams)
    actuator: ActuatorParams = field(default_factory=ActuatorParams)
    h: float = param(1.0e-3, unit='s', low=0.0, high=0.1, low_open=True, doc='fixed RK4 step h',
                     source='seed [49]: T = 1 ms')

    def validate(self) -> PlantParams:
        """Validate all parts; raise ``PlantParamError`` (one line) on the first bad one."""
        self.vehicle.validate()
        self.fins.validate()
        self.actuator.validate()
        check_fields(self, error=PlantParamError)  # h
        if abs(self.fins.rho - self.vehicle.rho) > 1e-9 * self.vehicle.rho:
            raise PlantParamError(
                f'FinParams.rho = {self.fins.rho:g} kg/m^3 differs from VehicleParams.rho = '
                f'{self.vehicle.rho:g} kg/m^3; allowed: equal')
        return self


@functools.lru_cache(maxsize=64)
def _numpy_matrices(vp: VehicleParams) -> tuple[NDArray[np.float64], ...]:
    a, b = vp.lateral_matrices()
    c, d = vp.vertical_matrices()
    return (np.linalg.inv(np.array(a)), np.array(b), np.linalg.inv(np.array(c)), np.array(d))


def f(t: float, x: ArrayLike, u: ArrayLike, params: PlantParams) -> NDArray[np.float64]:
    """State derivative dx/dt (20,) of the plant; python-control signature.

    Args:
        t: time (s); the model is time-invariant, t is unused.
        x: (20,) state [eta, nu, alpha, omega] (module docstring). x[6] (surge) is not
            used: u = U0 [1] everywhere, and its derivative is 0.
        u: (10,) input [omegadot (4) (rad/s^2), tau_wave (6) FRD (N, N m)].
        params: plant parameters.
    Returns:
        (20,) [eta_dot, nu_dot, alpha_dot = omega, omega_dot = omegadot].
    """
    del t
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    vp = params.vehicle
    a_inv, b, c_inv, d = _numpy_matrices(vp)
    u0 = vp.U0
    phi, theta, psi = x[3], x[4], x[5]
    v, w, p, q, r = x[7], x[8], x[9], x[10], x[11]
    alpha, omega = x[12:16], x[16:20]
    omegadot, tau_wave = u[0:4], u[4:10]

    tau = tau_wave + fin_wrench(alpha, omega, omegadot, params.fins, u=u0)
    sph, cph, sth, cth = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    zgw, wmb = vp.zG * vp.W, vp.W - vp.B
    # [2] sway-roll-yaw, hydrostatics of reading 13
    rhs_lat = u0 * (b @ np.array([v, p, r])) + np.array(
        [tau[1] + wmb * cth * sph, tau[3] - zgw * cth * sph, tau[5]])
    vdot, pdot, rdot = a_inv @ rhs_lat
    # [3] heave-pitch
    rhs_vert = u0 * (d @ np.array([w, q])) + np.array(
        [tau[2] + wmb * cth * cph, tau[4] - zgw * sth])
    wdot, qdot = c_inv @ rhs_vert
    # kinematics, Fossen (2011) eq. 2.18 (R_zyx) and 2.29 (T_theta)
    sps, cps = np.sin(psi), np.cos(psi)
    rot = np.array([
        [cps * cth, -sps * cph + cps * sth * sph, sps * sph + cps * cph * sth],
        [sps * cth, cps * cph + sph * sth * sps, -cps * sph + sth * sps * cph],
        [-sth, cth * sph, cth * cph],
    ])
    tmat = np.array([
        [1.0, sph * sth / cth, cph * sth / cth],
        [0.0, cph, -sph],
        [0.0, sph / cth, cph / cth],
    ])
    pos_dot = rot @ np.array([u0, v, w])
    euler_dot = tmat @ np.array([p, q, r])
    return np.concatenate([pos_dot, euler_dot, [0.0, vdot, wdot, pdot, qdot, rdot],
                           omega, omegadot])


def rk4_step(x: ArrayLike, u: ArrayLike, h: float, params: PlantParams,
             t: float = 0.0) -> NDArray[np.float64]:
    """One classical RK4 step of ``f`` with the input held: x(t) (20,) -> x(t + h) (20,)."""
    x = np.asarray(x, dtype=float)
    k1 = f(t, x, u, params)
    k2 = f(t + 0.5 * h, x + 0.5 * h * k1, u, params)
    k3 = f(t + 0.5 * h, x + 0.5 * h * k2, u, params)
    k4 = f(t + h, x + h * k3, u, params)
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def linearised_lateral(vp: VehicleParams) -> NDArray[np.float64]:
    """(4, 4) system matrix of [2] linearised at rest, states [v, p, r, phi] (yaw angle
    and position are pure integrators and left out)."""
    a_inv, b, _, _ = _numpy_matrices(vp)
    out = np.zeros((4, 4))
    out[:3, :3] = vp.U0 * (a_inv @ b)
    out[:3, 3] = a_inv @ np.array([vp.W - vp.B, -vp.zG * vp.W, 0.0])
    out[3, 1] = 1.0
    return out


def linearised_vertical(vp: VehicleParams) -> NDArray[np.float64]:
    """(3, 3) system matrix of [3] linearised at rest, states [w, q, theta]."""
    _, _, c_inv, d = _numpy_matrices(vp)
    out = np.zeros((3, 3))
    out[:2, :2] = vp.U0 * (c_inv @ d)
    out[:2, 2] = c_inv @ np.array([0.0, -vp.zG * vp.W])
    out[2, 1] = 1.0
    return out


def _vec(name: str, value: ArrayLike | None, n: int) -> list[float]:
    if value is None:
        return [0.0] * n
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (n,) or not np.all(np.isfinite(arr)):
        raise PlantParamError(f'{name} = {value!r} must be {n} finite numbers')
    return arr.tolist()


class Plant:
    """The plant with its state, stepped once per control period (conventions.md, step 4).

    ``step(omega_cmd, tau_wave, Tc)`` integrates from t_k to t_k + Tc in Tc/h fixed RK4
    sub-steps with the fin-rate command and the wave wrench held. The fin forces are
    evaluated inside every RK4 stage from the fin's own stage omega and omegadot. The hot
    path uses plain Python floats; ``f``/``rk4_step`` is the reference it must match.

    Attributes (read-only properties, fresh numpy arrays): ``t`` (s), ``eta`` (6,), ``nu``
    (6,), ``alpha`` (4,), ``omega`` (4,), ``state`` (20,), ``mean_acceleration`` (6,) =
    (nu(t_k+Tc) - nu(t_k)) / Tc of the last step (zero before the first; the body-frame
    rate of nu, without omega x v or gravity),
    ``fin_wrench_mean`` (6,) = the fin wrench averaged over the last step (RK4 weights).
    """

    def __init__(
        self,
        params: PlantParams | None = None,
        *,
        eta0: ArrayLike | None = None,
        nu0: ArrayLike | None = None,
        alpha0: ArrayLike | None = None,
        omega0: ArrayLike | None = None,
        compiled: bool = COMPILED,
    ) -> None:
        self._params = (params if params is not None else PlantParams()).validate()
        # The servo mode's reference path steps auv_plant.fin_actuator.FinServo (its exact
        # piecewise servo motion); the compiled kernel carries the servo state in its arrays.
        self._servo_mode = self._params.actuator.mode is ActuatorMode.SERVO
        self._compiled = bool(compiled)
        self._precompute()
        self._tc_cache: tuple[float, int] = (-1.0, 0)
        self.reset(eta0=eta0, nu0=nu0, alpha0=alpha0, omega0=omega0)

    # ------------------------------------------------------------------ set-up
    def _precompute(self) -> None:
        pp = self._params
        vp, fp, ap = pp.vehicle, pp.fins, pp.actuator
        a, b = vp.lateral_matrices()
        c, d = vp.vertical_matrices()
        ai = np.linalg.inv(np.array(a))
        ci = np.linalg.inv(np.array(c))
        u0 = vp.U0
        pmat = (u0 * (ai @ np.array(b))).tolist()
        qmat = (u0 * (ci @ np.array(d))).tolist()
        zgw, wmb = vp.zG * vp.W, vp.W - vp.B
        glat = (ai @ np.array([wmb, -zgw, 0.0])).tolist()
        self._ai = ai.tolist()  # for the wave wrench [Y, K, N]
        self._ci = ci.tolist()  # for [Z, M]
        # Per-step constants of the hot path, in one tuple (unpacked once per step).
        self._k = tuple(float(k) for k in (
            u0,
            *pmat[0], *pmat[1], *pmat[2],
            *qmat[0], *qmat[1],
            *glat,  # x (cos(theta) sin(phi))
            ai[0][1], ai[1][1], ai[2][1],  # x K_fin
            ci[0][0] * wmb, ci[1][0] * wmb,  # x cos(theta) cos(phi)
            -ci[0][1] * zgw, -ci[1][1] * zgw,  # x sin(theta)
            ci[0][0], ci[1][0],  # x Z_fin
            ci[0][1], ci[1][1],  # x M_fin
        ))
        s = fp.mounting_sign.tolist()
        pos = fp.positions.tolist()
        a1, a2 = fp.a1, fp.a2
        lift = fp.lift_gain * u0 * u0 if fp.steady_lift else 0.0
        # per fin: s a1, s a2, s lift, y, -x
        self._fin = tuple(
            (float(s[i] * a1), float(s[i] * a2), float(s[i] * lift), float(pos[i][1]),
             float(-pos[i][0]))
            for i in range(4))
        self._lift_on = fp.steady_lift
        # fins 3, 4 mirror fins 1, 2 (position and mounting sign): see _rk4
        self._mirror = all(
            self._fin[i + 2][k] == -self._fin[i][k] for i in (0, 1) for k in range(5))
        self._h = pp.h
        self._limited = ap.mode is ActuatorMode.LIMITED
        self._amax = ap.angle_max
        self._wmax = ap.rate_max
        self._accmax = ap.accel_max
        # |alpha| below which no stop constraint of ``limited_substep`` can bind in one
        # sub-step, whatever the rate (|omega| <= rate_max): with R = rate_max + A h,
        # |alpha| + R h + R^2 / (2 A) <= angle_max (see limited_substep's braking law).
        reach = ap.rate_max + ap.accel_max * pp.h
        self._alpha_safe = ap.angle_max - reach * pp.h - reach * reach / (2.0 * ap.accel_max)
        self._kc = plant_jit.pack_constants(
            self._k, self._ai, self._ci, self._fin, pp.h, ap.angle_max, ap.rate_max,
            ap.accel_max, self._alpha_safe, self._lift_on, self._mirror, self._limited,
            servo=self._servo_mode, time_constant=ap.time_constant)

    def reset(
        self,
        *,
        eta0: ArrayLike | None = None,
        nu0: ArrayLike | None = None,
        alpha0: ArrayLike | None = None,
        omega0: ArrayLike | None = None,
        t0: float = 0.0,
    ) -> None:
        """Set the state (defaults: zero; nu0[0] is ignored, surge is U0 [1])."""
        eta = _vec('eta0', eta0, 6)
        nu = _vec('nu0', nu0, 6)
        al = _vec('alpha0', alpha0, 4)
        om = _vec('omega0', omega0, 4)
        if self._limited or self._servo_mode:
            for i in range(4):
                check_range(f'alpha0[{i}]', al[i], -self._amax, self._amax, unit='rad')
                check_range(f'omega0[{i}]', om[i], -self._wmax, self._wmax, unit='rad/s')
        if self._servo_mode:
            if any(om):
                raise PlantInputError(f'omega0 = {om!r}: allowed zero in the servo actuator mode '
                                      '(a first-order servo at rest on its reference)')
            servo = FinServo(FinServoParams.of(self._params.actuator), alpha0=al)  # validates
            # the reference path steps it; the compiled path holds its state in self._s
            self._servo = None if self._compiled else servo
        nu[0] = self._params.vehicle.U0
        self._x = eta + nu[1:]  # n e d phi theta psi v w p q r
        self._al = al
        self._om = om
        self._t = float(t0)
        self._acc = [0.0] * 6
        self._fin_mean = [0.0] * 6
        # compiled path: the state in arrays (plant_jit); the lists above are then unused.
        # Servo mode: reference = alpha0, reference rate 0, no ramp (FinServo's start).
        self._s = np.zeros(plant_jit.S_LEN)
        self._s[0:19] = self._x + al + om
        if self._servo_mode:
            self._s[19:23] = al
        self._aux = np.zeros(13)
        self._aux[0] = self._t

    # ------------------------------------------------------------------ access
    @property
    def params(self) -> PlantParams:
        """The validated parameters."""
        return self._params

    @property
    def compiled(self) -> bool:
        """True if ``step`` runs the compiled kernel ``plant_jit.step``."""
        return self._compiled

    @property
    def kernel_args(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """(s, aux, kc): the state, output and constant arrays of ``plant_jit.step`` (live:
        a compiled caller such as the engine's fused loop steps this plant through them).
        s is (``plant_jit.S_LEN``,): the 19 of [eta w/o surge, nu w/o u, alpha, omega] and,
        in the servo mode, the servo's reference, reference rate and ramp time left."""
        return self._s, self._aux, self._kc

    @property
    def t(self) -> float:
        """Plant time (s)."""
        return float(self._aux[0]) if self._compiled else self._t

    @property
    def eta(self) -> NDArray[np.float64]:
        """(6,) [n, e, d (m), phi, theta, psi (rad)], NED."""
        if self._compiled:
            return self._s[0:6].copy()
        return np.array(self._x[0:6])

    @property
    def nu(self) -> NDArray[np.float64]:
        """(6,) [u, v, w (m/s), p, q, r (rad/s)], FRD."""
        x = self._s if self._compiled else self._x
        return np.array([self._k[0], x[6], x[7], x[8], x[9], x[10]])

    @property
    def alpha(self) -> NDArray[np.float64]:
        """(4,) fin angles (rad)."""
        if self._compiled:
            return self._s[11:15].copy()
        return np.array(self._al)

    @property
    def omega(self) -> NDArray[np.float64]:
        """(4,) fin rates (rad/s)."""
        if self._compiled:
            return self._s[15:19].copy()
        return np.array(self._om)

    @property
    def state(self) -> NDArray[np.float64]:
        """(20,) [eta, nu, alpha, omega]."""
        return np.array(self.state_list())

    def state_list(self) -> list[float]:
        """The (20,) state as a list of floats (cheaper than ``state`` in a loop)."""
        if self._compiled:
            x = self._s.tolist()
            return x[0:6] + [self._k[0]] + x[6:19]
        x = self._x
        return x[0:6] + [self._k[0]] + x[6:11] + self._al + self._om

    @property
    def mean_acceleration(self) -> NDArray[np.float64]:
        """(6,) (nu(t_k + Tc) - nu(t_k)) / Tc over the last step (m/s^2, rad/s^2), FRD."""
        if self._compiled:
            return self._aux[1:7].copy()
        return np.array(self._acc)

    @property
    def fin_wrench_mean(self) -> NDArray[np.float64]:
        """(6,) fin wrench [X Y Z K M N] (N, N m) averaged over the last step."""
        if self._compiled:
            return self._aux[7:13].copy()
        return np.array(self._fin_mean)

    # ------------------------------------------------------------------ stepping
    def _substeps(self, tc: float) -> int:
        cached_tc, n = self._tc_cache
        if tc == cached_tc:
            return n
        h = self._h
        if not (0.0 < tc < _INF):
            raise PlantInputError(f'Tc = {tc!r} s must be a positive whole multiple of '
                                  f'h = {h:g} s')
        n = round(tc / h)
        if n < 1 or abs(n * h - tc) > 1e-9 * tc:
            raise PlantInputError(f'Tc = {tc:g} s is not a whole multiple of h = {h:g} s; '
                                  f'allowed: Tc = n h, n >= 1')
        self._tc_cache = (tc, n)
        return n

    def step(self, omega_cmd: FloatVector, tau_wave: FloatVector,
             Tc: float | None = None) -> None:
        """Integrate one control period, t_k -> t_k + Tc.

        Args:
            omega_cmd: (4,) fin-rate command (rad/s), held over the period; non-finite
                entries are read as 0.
            tau_wave: (6,) wave wrench [X Y Z K M N] FRD (N, N m), held over the period.
            Tc: control period (s), a whole multiple of ``params.h``; default h.
        Raises:
            PlantInputError: Tc not a whole multiple of h, or tau_wave not 6 finite numbers.
        """
        h = self._h
        if Tc is None or Tc == h:
            tc, n_sub = h, 1
        else:
            tc = float(Tc)
            n_sub = self._substeps(tc)
        inf = _INF
        try:
            c0, c1, c2, c3 = (omega_cmd.tolist() if hasattr(omega_cmd, 'tolist')
                              else [float(c) for c in omega_cmd])
            _, yw, zw, kw, mw, nw = (tau_wave.tolist() if hasattr(tau_wave, 'tolist')
                                     else [float(c) for c in tau_wave])
        except (TypeError, ValueError) as err:
            raise PlantInputError(f'omega_cmd needs 4 and tau_wave 6 numbers ({err})') from err
        # non-finite commands read as zero rate
        if not -inf < c0 < inf:
            c0 = 0.0
        if not -inf < c1 < inf:
            c1 = 0.0
        if not -inf < c2 < inf:
            c2 = 0.0
        if not -inf < c3 < inf:
            c3 = 0.0
        stuck = self._params.actuator.stuck_fin  # a jammed fin: its command is not obeyed
        if stuck:
            if stuck == 1:
                c0 = 0.0
            elif stuck == 2:
                c1 = 0.0
            elif stuck == 3:
                c2 = 0.0
            else:
                c3 = 0.0
        if not (-inf < yw < inf and -inf < zw < inf and -inf < kw < inf
                and -inf < mw < inf and -inf < nw < inf):
            raise PlantInputError(f'tau_wave = {[yw, zw, kw, mw, nw]!r} (Y Z K M N) must be '
                                  'finite')
        if self._compiled:
            plant_jit.step(self._s, self._aux, self._kc, c0, c1, c2, c3, yw, zw, kw, mw, nw,
                           tc, n_sub)
            return
        ai, ci = self._ai, self._ci
        # constant accelerations from the wave wrench over the whole period
        cv = ai[0][0] * yw + ai[0][1] * kw + ai[0][2] * nw
        cp = ai[1][0] * yw + ai[1][1] * kw + ai[1][2] * nw
        cr = ai[2][0] * yw + ai[2][1] * kw + ai[2][2] * nw
        cw = ci[0][0] * zw + ci[0][1] * mw
        cq = ci[1][0] * zw + ci[1][1] * mw
        x_old = self._x
        fz_acc = fk_acc = fm_acc = 0.0
        al, om = self._al, self._om
        limited = self._limited
        if self._servo_mode:
            servo = self._servo
            servo.command_rate((c0, c1, c2, c3), tc)
            for _ in range(n_sub):
                # the servo's exact motion over the sub-step gives each fin's (constant)
                # acceleration for the RK4 of the body and the flapping terms; the fin state
                # is then the servo's own (the RK4's fin angle differs by O(h^3))
                a_new, w_new = servo.advance(h)
                acc_u = [(w_new[0] - om[0]) / h, (w_new[1] - om[1]) / h, (w_new[2] - om[2]) / h,
                         (w_new[3] - om[3]) / h]
                fz, fk, fm = self._rk4(h, acc_u, cv, cp, cr, cw, cq)
                al[:] = a_new
                om[:] = w_new
                fz_acc += fz
                fk_acc += fk
                fm_acc += fm
        elif limited:
            wmax, acc = self._wmax, self._accmax
            safe = self._alpha_safe
            refs = [wmax if c > wmax else (-wmax if c < -wmax else c) for c in (c0, c1, c2, c3)]
            r0, r1, r2, r3 = refs
        else:
            acc_u = [(c0 - om[0]) / tc, (c1 - om[1]) / tc, (c2 - om[2]) / tc,
                     (c3 - om[3]) / tc]
        for j in range(0 if self._servo_mode else n_sub):
            if limited:
                t_rem = tc - j * h
                b0, b1, b2, b3 = al
                if (-safe <= b0 <= safe and -safe <= b1 <= safe and -safe <= b2 <= safe
                        and -safe <= b3 <= safe):
                    # every fin so far inside its stops that no stop constraint can bind
                    # within this sub-step: the acceleration-limited tracking alone
                    u0 = (r0 - om[0]) / t_rem
                    u1 = (r1 - om[1]) / t_rem
                    u2 = (r2 - om[2]) / t_rem
                    u3 = (r3 - om[3]) / t_rem
                    acc_u = [acc if u0 > acc else (-acc if u0 < -acc else u0),
                             acc if u1 > acc else (-acc if u1 < -acc else u1),
                             acc if u2 > acc else (-acc if u2 < -acc else u2),
                             acc if u3 > acc else (-acc if u3 < -acc else u3)]
                    fz, fk, fm = self._rk4(h, acc_u, cv, cp, cr, cw, cq)
                else:
                    fz, fk, fm = self._limited_near_stop(h, t_rem, refs, cv, cp, cr, cw, cq)
            else:
                fz, fk, fm = self._rk4(h, acc_u, cv, cp, cr, cw, cq)
            fz_acc += fz
            fk_acc += fk
            fm_acc += fm
        self._t += tc
        x = self._x
        self._acc = [0.0, (x[6] - x_old[6]) / tc, (x[7] - x_old[7]) / tc,
                     (x[8] - x_old[8]) / tc, (x[9] - x_old[9]) / tc, (x[10] - x_old[10]) / tc]
        self._fin_mean = [0.0, 0.0, fz_acc / n_sub, fk_acc / n_sub, fm_acc / n_sub, 0.0]

    def _limited_near_stop(self, h: float, t_rem: float, refs: list[float], cv: float,
                           cp: float, cr: float, cw: float,
                           cq: float) -> tuple[float, float, float]:
        """LIMITED sub-step with some fin near a stop: ``limited_substep`` for each fin,
        split at the stop times when a fin reaches its stop inside the sub-step."""
        al, om = self._al, self._om
        amax, acc = self._amax, self._accmax
        prof = [limited_substep(al[i], om[i], refs[i], t_rem, h, amax, acc) for i in range(4)]
        if prof[0][1] == h and prof[1][1] == h and prof[2][1] == h and prof[3][1] == h:
            out = self._rk4(h, [pr[0] for pr in prof], cv, cp, cr, cw, cq)
        else:
            out = self._split_substep(h, prof, cv, cp, cr, cw, cq)
        self._clamp_fins()
        return out

    def _split_substep(self, h: float, prof: list[tuple[float, float]], cv: float,
                       cp: float, cr: float, cw: float, cq: float) -> tuple[float, float, float]:
        """A sub-step in which some fin reaches its stop: RK4 over the pieces between the
        stop times (piecewise-constant fin accelerations, so still exact for the fins)."""
        cuts = sorted({tau for _, tau in prof if tau < h})
        t0 = 0.0
        fz_acc = fk_acc = fm_acc = 0.0
        for t1 in [*cuts, h]:
            dt = t1 - t0
            if dt > 0.0:
                acc_u = [u if t0 < tau else 0.0 for u, tau in prof]
                fz, fk, fm = self._rk4(dt, acc_u, cv, cp, cr, cw, cq)
                fz_acc += fz * dt
                fk_acc += fk * dt
                fm_acc += fm * dt
                for i, (_, tau) in enumerate(prof):
                    if tau == t1 < h:  # this fin has just reached its stop: at rest
                        self._al[i] = self._amax if self._al[i] > 0.0 else -self._amax
                        self._om[i] = 0.0
            t0 = t1
        return fz_acc / h, fk_acc / h, fm_acc / h

    def _clamp_fins(self) -> None:
        """Guard against round-off: never past a stop, never moving outwards on it."""
        amax = self._amax
        al, om = self._al, self._om
        for i in range(4):
            if al[i] >= amax:
                al[i] = amax
                if om[i] > 0.0:
                    om[i] = 0.0
            elif al[i] <= -amax:
                al[i] = -amax
                if om[i] < 0.0:
                    om[i] = 0.0

    def _rk4(self, h: float, acc_u: list[float], cv: float, cp: float, cr: float,
             cw: float, cq: float) -> tuple[float, float, float]:
        """One RK4 step of length h of the body and the fins with fin accelerations acc_u
        (4,) held; updates the state in place; returns the RK4-weighted mean fin Z, K, M."""
        sin, cos = math.sin, math.cos
        (u0, p00, p01, p02, p10, p11, p12, p20, p21, p22, q00, q01, q10, q11,
         gv, gp, gr, kv, kp, kr, hw, hq, sw, sq, zw_, zq_, mw_, mq_) = self._k
        hh = 0.5 * h
        # --- fins: RK4 stage states of alpha' = omega, omega' = u (exact for the fins) and
        # the fin wrench Z, K, M at each of the four stages
        z1 = z2 = z3 = z4 = k1 = k2 = k3 = k4 = m1 = m2 = m3 = m4 = 0.0
        al, om = self._al, self._om
        lift_on = self._lift_on
        h6 = h / 6.0
        # Paired fins {1,3}, {2,4} in the mirrored layout of conventions.md with equal
        # states and accelerations give Fz_3 = -Fz_1 at the mirrored position: Z cancels
        # and K, M double, so the second fin of such a pair is not evaluated again.
        mirror = self._mirror
        fins = self._fin
        twin0 = mirror and al[0] == al[2] and om[0] == om[2] and acc_u[0] == acc_u[2]
        twin1 = mirror and al[1] == al[3] and om[1] == om[3] and acc_u[1] == acc_u[3]
        for i in range(4):
            if i >= 2 and (twin1 if i == 3 else twin0):
                al[i] = al[i - 2]
                om[i] = om[i - 2]
                continue
            sa1, sa2, slift, yi, mxi = fins[i]
            a0, wf0, ui = al[i], om[i], acc_u[i]
            wf2 = wf0 + hh * ui  # omega at stages 2 and 3
            wf4 = wf0 + h * ui  # omega at stage 4
            a2 = a0 + hh * wf0
            a3 = a0 + hh * wf2
            a4 = a0 + h * wf2
            g1 = sa2 * ui  # s a2 omegadot [14]
            f1 = sa1 * wf0 * abs(wf0) + g1  # s a1 omega|omega| + s a2 omegadot [14]
            f2 = sa1 * wf2 * abs(wf2) + g1
            f4 = sa1 * wf4 * abs(wf4) + g1
            if lift_on:  # reading 14: + s (rho/2) U^2 S C_La sin(alpha) cos(alpha)
                f1 += slift * sin(a0)
                fz1 = f1 * cos(a0)
                fz2 = (f2 + slift * sin(a2)) * cos(a2)
                fz3 = (f2 + slift * sin(a3)) * cos(a3)
                fz4 = (f4 + slift * sin(a4)) * cos(a4)
            else:  # Fz = s F cos(alpha) [19]-[24]
                fz1 = f1 * cos(a0)
                fz2 = f2 * cos(a2)
                fz3 = f2 * cos(a3)
                fz4 = f4 * cos(a4)
            if i < 2 and (twin1 if i == 1 else twin0):
                yi += yi
                mxi += mxi
            else:
                z1 += fz1
                z2 += fz2
                z3 += fz3
                z4 += fz4
            k1 += yi * fz1  # K = y Fz
            k2 += yi * fz2
            k3 += yi * fz3
            k4 += yi * fz4
            m1 += mxi * fz1  # M = -x Fz
            m2 += mxi * fz2
            m3 += mxi * fz3
            m4 += mxi * fz4
            al[i] = a0 + h6 * (wf0 + 4.0 * wf2 + wf4)
            om[i] = wf4
        # --- body, 11 states n e d phi theta psi v w p q r; derivatives written out per
        # stage (same expressions as ``f``; a helper function costs ~25 % more)
        n0, e0, d0, ph0, th0, ps0, v0, w0, p0, q0, r0 = self._x
        # stage 1
        sph = sin(ph0)
        cph = cos(ph0)
        sth = sin(th0)
        cth = cos(th0)
        sps = sin(ps0)
        cps = cos(ps0)
        ctsp = cth * sph
        ctcp = cth * cph
        cpsth = cps * sth
        spsth = sps * sth
        t1 = q0 * sph + r0 * cph
        cu = cth * u0
        dn1 = cps * cu + (cpsth * sph - sps * cph) * v0 + (sps * sph + cpsth * cph) * w0
        de1 = sps * cu + (cps * cph + spsth * sph) * v0 + (spsth * cph - cps * sph) * w0
        dd1 = ctsp * v0 + ctcp * w0 - sth * u0
        dps1 = t1 / cth
        dph1 = p0 + dps1 * sth
        dth1 = q0 * cph - r0 * sph
        dv1 = p00 * v0 + p01 * p0 + p02 * r0 + cv + gv * ctsp + kv * k1
        dp1 = p10 * v0 + p11 * p0 + p12 * r0 + cp + gp * ctsp + kp * k1
        dr1 = p20 * v0 + p21 * p0 + p22 * r0 + cr + gr * ctsp + kr * k1
        dw1 = q00 * w0 + q01 * q0 + cw + hw * ctcp + sw * sth + zw_ * z1 + mw_ * m1
        dq1 = q10 * w0 + q11 * q0 + cq + hq * ctcp + sq * sth + zq_ * z1 + mq_ * m1
        # stage 2
        ph = ph0 + hh * dph1
        th = th0 + hh * dth1
        ps = ps0 + hh * dps1
        v = v0 + hh * dv1
        w = w0 + hh * dw1
        p = p0 + hh * dp1
        q = q0 + hh * dq1
        r = r0 + hh * dr1
        sph = sin(ph)
        cph = cos(ph)
        sth = sin(th)
        cth = cos(th)
        sps = sin(ps)
        cps = cos(ps)
        ctsp = cth * sph
        ctcp = cth * cph
        cpsth = cps * sth
        spsth = sps * sth
        t1 = q * sph + r * cph
        cu = cth * u0
        dn2 = cps * cu + (cpsth * sph - sps * cph) * v + (sps * sph + cpsth * cph) * w
        de2 = sps * cu + (cps * cph + spsth * sph) * v + (spsth * cph - cps * sph) * w
        dd2 = ctsp * v + ctcp * w - sth * u0
        dps2 = t1 / cth
        dph2 = p + dps2 * sth
        dth2 = q * cph - r * sph
        dv2 = p00 * v + p01 * p + p02 * r + cv + gv * ctsp + kv * k2
        dp2 = p10 * v + p11 * p + p12 * r + cp + gp * ctsp + kp * k2
        dr2 = p20 * v + p21 * p + p22 * r + cr + gr * ctsp + kr * k2
        dw2 = q00 * w + q01 * q + cw + hw * ctcp + sw * sth + zw_ * z2 + mw_ * m2
        dq2 = q10 * w + q11 * q + cq + hq * ctcp + sq * sth + zq_ * z2 + mq_ * m2
        # stage 3
        ph = ph0 + hh * dph2
        th = th0 + hh * dth2
        ps = ps0 + hh * dps2
        v = v0 + hh * dv2
        w = w0 + hh * dw2
        p = p0 + hh * dp2
        q = q0 + hh * dq2
        r = r0 + hh * dr2
        sph = sin(ph)
        cph = cos(ph)
        sth = sin(th)
        cth = cos(th)
        sps = sin(ps)
        cps = cos(ps)
        ctsp = cth * sph
        ctcp = cth * cph
        cpsth = cps * sth
        spsth = sps * sth
        t1 = q * sph + r * cph
        cu = cth * u0
        dn3 = cps * cu + (cpsth * sph - sps * cph) * v + (sps * sph + cpsth * cph) * w
        de3 = sps * cu + (cps * cph + spsth * sph) * v + (spsth * cph - cps * sph) * w
        dd3 = ctsp * v + ctcp * w - sth * u0
        dps3 = t1 / cth
        dph3 = p + dps3 * sth
        dth3 = q * cph - r * sph
        dv3 = p00 * v + p01 * p + p02 * r + cv + gv * ctsp + kv * k3
        dp3 = p10 * v + p11 * p + p12 * r + cp + gp * ctsp + kp * k3
        dr3 = p20 * v + p21 * p + p22 * r + cr + gr * ctsp + kr * k3
        dw3 = q00 * w + q01 * q + cw + hw * ctcp + sw * sth + zw_ * z3 + mw_ * m3
        dq3 = q10 * w + q11 * q + cq + hq * ctcp + sq * sth + zq_ * z3 + mq_ * m3
        # stage 4
        ph = ph0 + h * dph3
        th = th0 + h * dth3
        ps = ps0 + h * dps3
        v = v0 + h * dv3
        w = w0 + h * dw3
        p = p0 + h * dp3
        q = q0 + h * dq3
        r = r0 + h * dr3
        sph = sin(ph)
        cph = cos(ph)
        sth = sin(th)
        cth = cos(th)
        sps = sin(ps)
        cps = cos(ps)
        ctsp = cth * sph
        ctcp = cth * cph
        cpsth = cps * sth
        spsth = sps * sth
        t1 = q * sph + r * cph
        cu = cth * u0
        dn4 = cps * cu + (cpsth * sph - sps * cph) * v + (sps * sph + cpsth * cph) * w
        de4 = sps * cu + (cps * cph + spsth * sph) * v + (spsth * cph - cps * sph) * w
        dd4 = ctsp * v + ctcp * w - sth * u0
        dps4 = t1 / cth
        dph4 = p + dps4 * sth
        dth4 = q * cph - r * sph
        dv4 = p00 * v + p01 * p + p02 * r + cv + gv * ctsp + kv * k4
        dp4 = p10 * v + p11 * p + p12 * r + cp + gp * ctsp + kp * k4
        dr4 = p20 * v + p21 * p + p22 * r + cr + gr * ctsp + kr * k4
        dw4 = q00 * w + q01 * q + cw + hw * ctcp + sw * sth + zw_ * z4 + mw_ * m4
        dq4 = q10 * w + q11 * q + cq + hq * ctcp + sq * sth + zq_ * z4 + mq_ * m4
        self._x = [
            n0 + h6 * (dn1 + 2.0 * (dn2 + dn3) + dn4),
            e0 + h6 * (de1 + 2.0 * (de2 + de3) + de4),
            d0 + h6 * (dd1 + 2.0 * (dd2 + dd3) + dd4),
            ph0 + h6 * (dph1 + 2.0 * (dph2 + dph3) + dph4),
            th0 + h6 * (dth1 + 2.0 * (dth2 + dth3) + dth4),
            ps0 + h6 * (dps1 + 2.0 * (dps2 + dps3) + dps4),
            v0 + h6 * (dv1 + 2.0 * (dv2 + dv3) + dv4),
            w0 + h6 * (dw1 + 2.0 * (dw2 + dw3) + dw4),
            p0 + h6 * (dp1 + 2.0 * (dp2 + dp3) + dp4),
            q0 + h6 * (dq1 + 2.0 * (dq2 + dq3) + dq4),
            r0 + h6 * (dr1 + 2.0 * (dr2 + dr3) + dr4),
        ]

        return ((z1 + 2.0 * (z2 + z3) + z4) / 6.0, (k1 + 2.0 * (k2 + k3) + k4) / 6.0,
                (m1 + 2.0 * (m2 + m3) + m4) / 6.0)
