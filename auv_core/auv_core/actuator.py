"""Fin actuator: from the controller's fin-rate command to each fin's acceleration.

The fin state is alpha (4,) (rad) and omega (4,) (rad/s). The controller sends a rate
command omega_cmd (4,) once per control period Tc (conventions.md, step order). Within a
plant step the fin acceleration is piecewise constant, so the fins' own RK4 stages are
exact and the flapping force [14] is evaluated from the fin's own omega and omegadot.

Two modes (``ActuatorMode``):

- ``IDEAL`` (the default: the seed's configuration, no limits): over the period the acceleration is
  constant, omegadot = (omega_cmd - omega(t_k)) / Tc, so omega(t_k + Tc) = omega_cmd and
  alpha gains (omega(t_k) + omega_cmd) Tc / 2. This is the seed's fin integration [49]
  with the controller's desired omegadot.
- ``LIMITED``: per plant sub-step the fin tracks the command clipped to
  +-rate_max with |omegadot| <= accel_max, aiming to reach it by the end of the period, and
  brakes so that it stops (omega = 0) exactly at the angle stop +-angle_max, never past it.
  The braking keeps the invariant alpha + omega|omega|/(2 accel_max) within the stops; when
  the stop is reached inside a sub-step, that sub-step is split into a braking piece and a
  rest piece (see ``limited_substep``).
- ``SERVO`` (the realistic vehicle, ``auv_plant.fin_actuator.FinServo``): each fin is an
  angle servo with the first-order lag of MSS ``npsauv.m`` (time_constant), a slew-rate limit
  (rate_max) and the angle stops (angle_max). The rate command ramps the servo's reference
  over the period; the servo's exact piecewise motion gives the fin acceleration of each
  plant sub-step.

Whatever the mode, a non-finite command (NaN, +-inf) is read as a zero-rate command.

Defaults (``ActuatorParams``):

- angle_max = 20 deg: MSS ``npsauv.m`` limits the stern and bow planes to +-20 deg
  (nps-auv-ii.md, "Control surfaces").
- rate_max = 60 deg/s: NO citable source was found for NPS AUV II's plane rate (the MSS
  model gives none). 60 deg/s is a chosen, conservative value for an electric fin servo;
  change it to the actual actuator's figure.
- accel_max = rate_max / 0.1 s = 600 deg/s^2: full rate in one time constant of the
  first-order plane actuator lag, T = 0.1 s, of the current MSS ``npsauv.m``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from enum import Enum

from auv_core.errors import CoreParamError
from auv_core.spec import check_fields, param

__all__ = [
    'ActuatorMode',
    'ActuatorParams',
    'ideal_acceleration',
    'limited_substep',
    'sanitize_rate_command',
]

_INF = math.inf


class ActuatorMode(Enum):
    """How a fin-rate command becomes fin motion."""

    IDEAL = 'ideal'  # seed (default): constant omegadot reaching omega_cmd at t_k + Tc, no limits
    LIMITED = 'limited'  # angle stop, rate and acceleration limits
    SERVO = 'servo'  # the realistic vehicle: angle servo, first-order lag, rate and angle limits


@dataclass(frozen=True)
class ActuatorParams:
    """Fin actuator parameters (module docstring gives the sources)."""

    mode: ActuatorMode = param(
        ActuatorMode.IDEAL,
        doc='fin actuator model: ideal (the seed: no limits), '
        'limited (angle, rate, acceleration limits) or servo (first-order lag '
        'with rate and angle limits, auv_plant.fin_actuator)',
        source='seed [49]',
    )
    angle_max: float = param(
        math.radians(20.0),
        unit='rad',
        low=0.0,
        high=0.5 * math.pi,
        low_open=True,
        doc='fin angle stop',
        source='MSS npsauv.m: 20 deg',
    )
    rate_max: float = param(
        math.radians(60.0),
        unit='rad/s',
        low=0.0,
        high=100.0,
        low_open=True,
        doc='fin rate limit (limited and servo modes)',
        source='ASSUMPTION: 60 deg/s (no published fin rate for NPS AUV II, REMUS, Iver '
        'or Bluefin; docs/explanation/realistic-vehicle.md, sensitivity in docs/explanation/results.md)',
    )
    accel_max: float = param(
        math.radians(60.0) / 0.1,
        unit='rad/s^2',
        low=0.0,
        high=1.0e4,
        low_open=True,
        doc='fin acceleration limit (limited mode)',
        source='rate_max / T, T = 0.1 s of MSS npsauv.m',
    )
    stuck_fin: int = param(
        0,
        low=0,
        high=4,
        doc='a fin that ignores its commands (1..4; 0: none): it holds its angle (a jammed servo; robustness studies)',
        source='fault study: none by default',
    )
    time_constant: float = param(
        0.1,
        unit='s',
        low=0.0,
        high=10.0,
        low_open=True,
        doc='time constant T of the first-order fin servo lag (servo mode)',
        source='MSS npsauv.m: T_actuator = 0.1 s (first-order lag)',
    )

    def validate(self) -> ActuatorParams:
        """Check every field; raise ``CoreParamError`` (one line) on the first bad one."""
        check_fields(self, error=CoreParamError)
        return self


def sanitize_rate_command(omega_cmd: Iterable[float]) -> list[float]:
    """(4,) fin-rate command (rad/s) as Python floats, non-finite entries set to 0."""
    vals = omega_cmd.tolist() if hasattr(omega_cmd, 'tolist') else list(omega_cmd)
    out = []
    for x in vals:
        x = float(x)
        out.append(x if -_INF < x < _INF else 0.0)
    return out


def ideal_acceleration(omega: list[float], omega_cmd: list[float], Tc: float) -> list[float]:
    """IDEAL mode: the constant acceleration (rad/s^2) over the period,
    (omega_cmd - omega(t_k)) / Tc, per fin. Inputs must be finite (see
    ``sanitize_rate_command``)."""
    return [(c - w) / Tc for w, c in zip(omega, omega_cmd, strict=True)]


def limited_substep(
    alpha: float,
    omega: float,
    omega_ref: float,
    t_remaining: float,
    h: float,
    angle_max: float,
    accel_max: float,
) -> tuple[float, float]:
    """LIMITED mode, one fin, one plant sub-step of length h: its acceleration profile.

    The fin aims to reach ``omega_ref`` (already clipped to +-rate_max and finite) by the end
    of the control period, ``t_remaining`` from now, with |omegadot| <= accel_max, and keeps
    alpha + omega|omega| / (2 accel_max) inside [-angle_max, angle_max] so that it can always
    stop at the angle stop. The profile is omegadot = ``u`` for 0 <= t < ``tau`` and
    omegadot = 0 (fin at rest on its stop) for tau <= t < h; tau = h unless the fin reaches
    a stop inside the sub-step.

    Args:
        alpha: fin angle at the start of the sub-step (rad), inside the stops.
        omega: fin rate at the start (rad/s); zero or pointing inwards when on a stop.
        omega_ref: target rate (rad/s).
        t_remaining: time left in the control period (s), >= h.
        h: plant sub-step (s).
        angle_max: stop angle (rad).
        accel_max: acceleration limit (rad/s^2).
    Returns:
        (u, tau): acceleration (rad/s^2) and the length (s) of its piece, 0 < tau <= h.
    """
    u = (omega_ref - omega) / t_remaining
    if u > accel_max:
        u = accel_max
    elif u < -accel_max:
        u = -accel_max
    we = omega + u * h
    # Upper stop. r >= 0: the largest end rate we >= 0 that keeps the braking invariant at
    # the end of the sub-step solves we^2/(2A) + we h/2 = angle_max - alpha - omega h/2.
    if omega > 0.0 or we > 0.0:
        dist = angle_max - alpha
        if we >= 0.0:
            r = dist - 0.5 * omega * h
            if r >= 0.0:
                ah = 0.5 * accel_max * h
                cap = math.sqrt(ah * ah + 2.0 * accel_max * r) - ah
                if we > cap:
                    we = cap
            else:  # omega > 0 and the stop is closer than omega h / 2: stop on it
                tau = 2.0 * dist / omega
                return -omega / tau, tau
        elif alpha + 0.5 * omega * omega * h / (omega - we) > angle_max:
            tau = 2.0 * dist / omega  # reversal peak would pass the stop: stop on it
            return -omega / tau, tau
    # Lower stop, mirror image.
    if omega < 0.0 or we < 0.0:
        dist = angle_max + alpha
        if we <= 0.0:
            r = dist + 0.5 * omega * h
            if r >= 0.0:
                ah = 0.5 * accel_max * h
                cap = math.sqrt(ah * ah + 2.0 * accel_max * r) - ah
                if we < -cap:
                    we = -cap
            else:
                tau = -2.0 * dist / omega
                return -omega / tau, tau
        elif alpha + 0.5 * omega * omega * h / (omega - we) < -angle_max:
            tau = -2.0 * dist / omega
            return -omega / tau, tau
    return (we - omega) / h, h
