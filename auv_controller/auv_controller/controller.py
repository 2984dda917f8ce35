"""Integrated roll/pitch controller: sliding mode [36-47] + adaptive neuron [30-33] +
fin-pair allocation [48-49], one call per control period T.

Inputs are only what a real vehicle measures: attitude (phi, theta, psi), body rates
(p, q, r), fin angles and rates, and, in the paper's FEEDFORWARD mode, the wave wrench.
With ``ControllerParams.model_terms`` PAPER or FULL the inversion [40]/[47] also uses the
sway and heave velocities v, w (a DVL) and the accelerations v_dot, w_dot, r_dot, passed
as keyword arguments of ``step``.
All arrays are body FRD (docs/reference/conventions.md). ``step`` is deterministic: the same inputs
after ``reset`` give bit-identical outputs. It runs the compiled kernel
``controller_jit.step`` (the default) or, with ``compiled=False`` or
``AUV_SIL_CORES=reference``, the plain-Python-float reference below; the two are
bit-identical (``tests/unit/test_compiled_cores.py``).
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from typing import NamedTuple

from auv_core.jit import COMPILED

from . import controller_jit
from .allocation import FinsLike
from .neuron import AdaptiveNeuron
from .params import (
    ControllerInputError,
    ControllerParamError,
    ControllerParams,
    ControlMode,
    Disturbance,
    ModelTerms,
)
from .smc import VehicleLike, coupling_gains

__all__ = ["ControllerOutput", "IntegratedController"]

_OFF = ControlMode.OFF
_ROLL_ONLY = ControlMode.ROLL_ONLY
_INTEGRATED = ControlMode.INTEGRATED


class ControllerOutput(NamedTuple):
    """Result of one control period.

    Attributes:
        omega_cmd: fin rate commands (4,), rad/s, fins 1..4 = (w1, w2, w1, w2): the rate
            each fin shall reach at the end of the period, w_{k+1} of [49].
        omegadot: fin accelerations (4,), rad/s^2, w_dot_k of [48]
            (omega_cmd = omega + omegadot T).
        s1, s2: roll and pitch sliding surfaces [36], [43], rad/s.
        eps1, eps2: reaching-law gains used this period (adaptive neuron [30-33]).
        M_roll_des, M_pitch_des: righting moments allocated [40], [47], N m, FRD
            (M_pitch_des is exactly 0 in ROLL_ONLY; both are 0 in OFF).
        saturated: the command is limited: the |cos(alpha)| floor of [48] was used for a
            pair, which then delivers less vertical force than asked (same as
            ``cos_floored``; ``ControllerState.saturated``).
        cos_floored: the |cos(alpha)| floor of [48] was used for at least one pair.
        eps_clamped: the adaptive neuron's eps hit eps_min or eps_max on an active axis
            (this limits the adaptation, not the fin command; with Table I's k', eta it
            is true on most samples, so it is kept out of ``saturated``).
    """

    omega_cmd: tuple[float, float, float, float]
    omegadot: tuple[float, float, float, float]
    s1: float
    s2: float
    eps1: float
    eps2: float
    M_roll_des: float
    M_pitch_des: float
    saturated: bool
    cos_floored: bool
    eps_clamped: bool


class IntegratedController:
    """Modified exponential reaching-law sliding-mode controller for roll and pitch.

    Args:
        params: gains and modes (validated here).
        vehicle: ``auv_core.vehicle.VehicleParams`` (fields of ``smc.VehicleLike``).
        fins: ``auv_core.fins.FinParams`` (fields of ``allocation.FinsLike``).

    Raises:
        ControllerParamError: bad parameters, or vehicle/fin constants that make the
            law undefined (a2, l_f, L_f, inertias not > 0).
    """

    def __init__(self, params: ControllerParams, vehicle: VehicleLike, fins: FinsLike, *,
                 compiled: bool = COMPILED) -> None:
        self._params = params.validate()
        self._compiled = bool(compiled)
        self._vehicle = vehicle
        self._fins = fins
        p = params
        half_rho_l4 = 0.5 * float(vehicle.rho) * float(vehicle.L) ** 4
        u0 = float(vehicle.U0)
        # Known terms of [34] / [41], N m per rad/s.
        self._Kp_u = half_rho_l4 * float(vehicle.Kp) * u0  # roll damping (rho/2) L^4 K'p U0
        self._Kr_u = half_rho_l4 * float(vehicle.Kr) * u0  # (rho/2) L^4 K'r U0
        self._Mq_u = half_rho_l4 * float(vehicle.Mq) * u0  # pitch damping (rho/2) L^4 M'q U0
        self._zGW = float(vehicle.zG) * float(vehicle.W)  # restoring, N m
        # ModelTerms.PAPER / FULL: coefficients of the v, w, r and acceleration terms
        self._coupled = p.model_terms is not ModelTerms.MEASURED
        self._cg = tuple(coupling_gains(p.model_terms, vehicle))  # type: ignore[arg-type]
        self._I_roll = float(vehicle.roll_inertia)  # kg m^2
        self._I_pitch = float(vehicle.pitch_inertia)  # kg m^2
        self._a1 = float(fins.a1)
        self._a2 = float(fins.a2)
        l_f = float(fins.l_f)
        L_f = float(fins.L_f)
        for name, value in (
            ("fins.a2", self._a2),
            ("fins.l_f", l_f),
            ("fins.L_f", L_f),
            ("vehicle.roll_inertia", self._I_roll),
            ("vehicle.pitch_inertia", self._I_pitch),
        ):
            if not (0.0 < value < math.inf):
                raise ControllerParamError(
                    f"{name} = {value!r} is out of range; allowed: (0, inf)"
                )
        if not math.isfinite(self._a1):
            raise ControllerParamError(f"fins.a1 = {self._a1!r} is out of range; allowed: finite")
        self._inv_4lf = 1.0 / (4.0 * l_f)
        self._inv_4Lf = 1.0 / (4.0 * L_f)
        self._mode = p.mode
        self._feedforward = p.disturbance is Disturbance.FEEDFORWARD
        self._adapt = p.adapt_eps
        self._T = p.T
        self._cos_floor = p.cos_floor
        # gains of [36]-[47] in one tuple, unpacked once per step
        self._gains = (
            p.C_roll, p.eps1, p.alpha1, p.beta1, p.k1,
            p.C_pitch, p.eps2, p.alpha2, p.beta2, p.k2,
        )
        self._neuron1 = AdaptiveNeuron(
            p.eps1, p.eps1_min, p.eps1_max, p.k_prime, p.eta, p.neuron_w0
        )
        self._neuron2 = AdaptiveNeuron(
            p.eps2, p.eps2_min, p.eps2_max, p.k_prime, p.eta, p.neuron_w0
        )
        # Internal [49] fin-pair model, used when no fin state is measured.
        self._w_1 = 0.0
        self._w_2 = 0.0
        self._a_1 = 0.0
        self._a_2 = 0.0
        # compiled path: constants, state and output arrays of controller_jit.step
        self._kc = controller_jit.pack_constants(self)
        self._cs = np.zeros(controller_jit.N_STATE)
        self._out = np.zeros(12)
        self.reset()

    @property
    def compiled(self) -> bool:
        """True if ``step`` runs the compiled kernel ``controller_jit.step``."""
        return self._compiled

    @property
    def kernel_args(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(cs, kc, out): the live state, constant and output arrays of ``controller_jit.step``."""
        return self._cs, self._kc, self._out

    @property
    def params(self) -> ControllerParams:
        """The (validated) parameters."""
        return self._params

    def reset(self) -> None:
        """Back to t = 0 state: eps = Table I values, neuron weights w0, fins at rest."""
        self._neuron1.reset()
        self._neuron2.reset()
        self._w_1 = self._w_2 = 0.0
        self._a_1 = self._a_2 = 0.0
        controller_jit.init_state(self._kc, self._cs)

    def step(
        self,
        t: float,
        phi: float,
        theta: float,
        p: float,
        q: float,
        r: float,
        alpha: Sequence[float] | None = None,
        omega: Sequence[float] | None = None,
        wave_wrench: Sequence[float] | None = None,
        *,
        v: float | None = None,
        w: float | None = None,
        vdot: float | None = None,
        wdot: float | None = None,
        rdot: float | None = None,
    ) -> ControllerOutput:
        """One control period: sliding surfaces, reaching law, righting moments, allocation.

        Args:
            t: time since the controller started, s (fading factor e^{-alpha t}; t < 0 -> 0).
            phi, theta: roll and pitch, rad (ZYX Euler, NED/FRD). (Yaw is not used.)
            p, q, r: body roll, pitch, yaw rates, rad/s (FRD). phi_dot ~ p, theta_dot ~ q.
            alpha: measured fin angles (4,), rad, fins 1..4, or None to use the
                controller's own [49] integration of its previous commands.
            omega: measured fin rates (4,), rad/s, fins 1..4 (None: as for ``alpha``).
                Pass both or neither.
            wave_wrench: wave wrench (6,) [X, Y, Z, K, M, N] FRD, N / N m, of the previous
                period (conventions: W_{k-1}); used only in FEEDFORWARD mode, None = 0.
            v, w: body sway and heave velocities, m/s (FRD), e.g. from a DVL.
            vdot, wdot, rdot: body sway and heave accelerations (m/s^2) and yaw
                acceleration (rad/s^2), e.g. the backward differences of v, w, r over the
                last period. These five are used only when ``params.model_terms`` is
                PAPER or FULL, and then all five are required (in ROLL_ONLY too); with
                MEASURED (the default) they are ignored.

        Returns:
            ControllerOutput.

        Raises:
            ControllerInputError: an input is NaN or infinite, or PAPER / FULL model terms
                are asked for and one of v, w, vdot, wdot, rdot is missing (state left
                unchanged).
        """
        t = float(t)
        phi = float(phi)
        theta = float(theta)
        p = float(p)
        q = float(q)
        r = float(r)
        if self._compiled:
            return self._step_compiled(t, phi, theta, p, q, r, alpha, omega, wave_wrench,
                                       v, w, vdot, wdot, rdot)
        if alpha is None or omega is None:
            if alpha is not omega:
                raise ControllerInputError("alpha and omega must be given together or not at all")
            wa1 = self._w_1
            wa2 = self._w_2
            aa1 = self._a_1
            aa2 = self._a_2
        else:
            if hasattr(alpha, "tolist"):
                alpha = alpha.tolist()  # type: ignore[union-attr]
            if hasattr(omega, "tolist"):
                omega = omega.tolist()  # type: ignore[union-attr]
            f1, f2, f3, f4 = alpha  # type: ignore[misc]
            g1, g2, g3, g4 = omega  # type: ignore[misc]
            # pair state = mean of its two fins (bit-identical to either when equal)
            aa1 = 0.5 * (float(f1) + float(f3))
            aa2 = 0.5 * (float(f2) + float(f4))
            wa1 = 0.5 * (float(g1) + float(g3))
            wa2 = 0.5 * (float(g2) + float(g4))
        mwx = 0.0
        mwy = 0.0
        if self._feedforward and wave_wrench is not None:
            mwx = float(wave_wrench[3])
            mwy = float(wave_wrench[4])
        chk = t + phi + theta + p + q + r + aa1 + aa2 + wa1 + wa2 + mwx + mwy
        coupled = self._coupled
        if coupled:
            v, w, vdot, wdot, rdot = _coupled_inputs(v, w, vdot, wdot, rdot)
            chk += v + w + vdot + wdot + rdot
        if chk - chk != 0.0:  # some input is NaN or +-inf
            raise ControllerInputError(
                _nonfinite_message(
                    t, phi, theta, p, q, r, alpha, omega, mwx, mwy,
                    (v, w, vdot, wdot, rdot) if coupled else None,
                )
            )

        mode = self._mode
        T = self._T
        c_roll, eps1_0, alpha1, beta1, k1, c_pitch, eps2_0, alpha2, beta2, k2 = self._gains
        # sliding surfaces [36], [43] with phi_dot ~ p, theta_dot ~ q
        s1 = -p - c_roll * phi
        s2 = -q - c_pitch * theta
        n1 = self._neuron1
        n2 = self._neuron2

        if mode is _OFF:
            self._w_1 = self._w_2 = 0.0
            self._a_1 = aa1 + wa1 * T
            self._a_2 = aa2 + wa2 * T
            return ControllerOutput(
                (0.0, 0.0, 0.0, 0.0),
                (-wa1 / T, -wa2 / T, -wa1 / T, -wa2 / T),
                s1, s2, n1.eps, n2.eps, 0.0, 0.0, False, False, False,
            )

        # adaptive neuron [30-33]
        eps_clamped = False
        if self._adapt:
            eps1 = n1.update(s1)
            eps_clamped = n1.clamped
        else:
            eps1 = eps1_0
        # roll: desired acceleration [39], righting moment [40]
        if t > 0.0:
            fade1 = math.exp(-alpha1 * t)
        else:
            fade1 = 1.0
        if s1 != 0.0:
            phidd = eps1 * fade1 * math.copysign(abs(s1) ** beta1, s1) + k1 * s1 - c_roll * p
        else:
            phidd = -c_roll * p
        known = self._Kp_u * p + self._Kr_u * r
        restoring = math.sin(phi)
        if coupled:  # ModelTerms.PAPER / FULL (smc.coupling_gains)
            kv_u, kvdot, krdot, kr_extra, mw_u, mwdot, exact = self._cg
            known += kv_u * v + kvdot * vdot + krdot * rdot + kr_extra * r
            if exact:
                restoring *= math.cos(theta)
        m_roll = self._I_roll * phidd - known + self._zGW * restoring - mwx

        if mode is _INTEGRATED:
            if self._adapt:
                eps2 = n2.update(s2)
                eps_clamped = eps_clamped or n2.clamped
            else:
                eps2 = eps2_0
            fade2 = math.exp(-alpha2 * t) if t > 0.0 else 1.0
            if s2 != 0.0:
                thdd = eps2 * fade2 * math.copysign(abs(s2) ** beta2, s2) + k2 * s2 - c_pitch * q
            else:
                thdd = -c_pitch * q
            known = self._Mq_u * q
            if coupled:
                known += mw_u * w + mwdot * wdot
            m_pitch = self._I_pitch * thdd - known + self._zGW * math.sin(theta) - mwy
        else:  # ROLL_ONLY: all four fins at one rate, pitch moment exactly 0
            eps2 = n2.eps
            m_pitch = 0.0
            aa1 = aa2 = 0.5 * (aa1 + aa2)
            wa1 = wa2 = 0.5 * (wa1 + wa2)

        # allocation [48]: pair vertical forces, then fin accelerations
        fr = m_roll * self._inv_4lf
        fp = m_pitch * self._inv_4Lf
        F1 = fr + fp
        F2 = fr - fp
        a1 = self._a1
        a2 = self._a2
        floor = self._cos_floor
        floored = False
        c1 = math.cos(aa1)
        if abs(c1) < floor:
            c1 = math.copysign(floor, c1)
            floored = True
        c2 = math.cos(aa2)
        if abs(c2) < floor:
            c2 = math.copysign(floor, c2)
            floored = True
        wd1 = (F1 / c1 - a1 * wa1 * abs(wa1)) / a2
        wd2 = (F2 / c2 - a1 * wa2 * abs(wa2)) / a2
        # [49] forward Euler: w_{k+1} = w_k + w_dot T, alpha_{k+1} = alpha_k + w_k T
        w1n = wa1 + wd1 * T
        w2n = wa2 + wd2 * T
        self._w_1 = w1n
        self._w_2 = w2n
        self._a_1 = aa1 + wa1 * T
        self._a_2 = aa2 + wa2 * T
        return ControllerOutput(
            (w1n, w2n, w1n, w2n),
            (wd1, wd2, wd1, wd2),
            s1,
            s2,
            eps1,
            eps2,
            m_roll,
            m_pitch,
            floored,
            floored,
            eps_clamped,
        )


    def _step_compiled(self, t, phi, theta, p, q, r, alpha, omega, wave_wrench, v, w, vdot,
                       wdot, rdot) -> ControllerOutput:
        """``step`` through ``controller_jit.step`` (same checks, same messages)."""
        if alpha is None or omega is None:
            if alpha is not omega:
                raise ControllerInputError("alpha and omega must be given together or not at all")
            measured = False
            f1 = f2 = f3 = f4 = g1 = g2 = g3 = g4 = 0.0
        else:
            if hasattr(alpha, "tolist"):
                alpha = alpha.tolist()  # type: ignore[union-attr]
            if hasattr(omega, "tolist"):
                omega = omega.tolist()  # type: ignore[union-attr]
            f1, f2, f3, f4 = alpha  # type: ignore[misc]
            g1, g2, g3, g4 = omega  # type: ignore[misc]
            measured = True
        mwx = 0.0
        mwy = 0.0
        if self._feedforward and wave_wrench is not None:
            mwx = float(wave_wrench[3])
            mwy = float(wave_wrench[4])
        coupled = self._coupled
        if coupled:
            v, w, vdot, wdot, rdot = _coupled_inputs(v, w, vdot, wdot, rdot)
        else:
            v = w = vdot = wdot = rdot = 0.0
        out = self._out
        status = controller_jit.step(
            self._cs, self._kc, out, t, phi, theta, p, q, r, measured,
            float(f1), float(f2), float(f3), float(f4), float(g1), float(g2), float(g3),
            float(g4), mwx, mwy, v, w, vdot, wdot, rdot)
        if status:
            raise ControllerInputError(
                _nonfinite_message(
                    t, phi, theta, p, q, r, alpha, omega, mwx, mwy,
                    (v, w, vdot, wdot, rdot) if coupled else None,
                )
            )
        w1n, w2n, wd1, wd2, s1, s2, eps1, eps2, m_roll, m_pitch, fl, ec = out.tolist()
        floored = fl != 0.0
        if self._mode is _OFF:
            return ControllerOutput((0.0, 0.0, 0.0, 0.0), (wd1, wd2, wd1, wd2), s1, s2, eps1,
                                    eps2, 0.0, 0.0, False, False, False)
        return ControllerOutput((w1n, w2n, w1n, w2n), (wd1, wd2, wd1, wd2), s1, s2, eps1, eps2,
                                m_roll, m_pitch, floored, floored, ec != 0.0)


def _coupled_inputs(
    v: object, w: object, vdot: object, wdot: object, rdot: object
) -> tuple[float, float, float, float, float]:
    """v, w, vdot, wdot, rdot as floats; raise ControllerInputError if one is missing."""
    values = (v, w, vdot, wdot, rdot)
    if None in values:
        missing = ", ".join(
            n for n, x in zip(("v", "w", "vdot", "wdot", "rdot"), values) if x is None
        )
        raise ControllerInputError(
            f"{missing} = None; allowed: a finite number (model_terms PAPER and FULL need "
            "v, w, vdot, wdot, rdot at every step)"
        )
    return float(v), float(w), float(vdot), float(wdot), float(rdot)  # type: ignore[arg-type]


def _nonfinite_message(
    t: float,
    phi: float,
    theta: float,
    p: float,
    q: float,
    r: float,
    alpha: object,
    omega: object,
    mwx: float,
    mwy: float,
    coupled: tuple[float, ...] | None = None,
) -> str:
    """One line naming the first non-finite input."""
    named: list[tuple[str, object]] = [
        ("t", t), ("phi", phi), ("theta", theta), ("p", p), ("q", q), ("r", r),
    ]
    if alpha is not None and omega is not None:
        named += [(f"alpha[{i}]", v) for i, v in enumerate(alpha)]  # type: ignore[arg-type]
        named += [(f"omega[{i}]", v) for i, v in enumerate(omega)]  # type: ignore[arg-type]
    named += [("wave_wrench[3]", mwx), ("wave_wrench[4]", mwy)]
    if coupled is not None:
        named += list(zip(("v", "w", "vdot", "wdot", "rdot"), coupled))
    for name, value in named:
        if not math.isfinite(float(value)):  # type: ignore[arg-type]
            return f"{name} = {value!r} is out of range; allowed: a finite number"
    return "controller inputs sum to a non-finite value; allowed: finite numbers"
