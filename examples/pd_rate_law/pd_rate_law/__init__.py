"""``pd_rate``: an example stabiliser plug-in (a law of the bench's plug-in interface).

Each fin is driven to the angle that makes a roll (and, in ``integrated`` mode, a pitch)
lift moment against the measured rate and angle:

    a_roll  = -(k_rate_roll p + k_angle_roll phi)         (rad of fin angle)
    a_pitch = -(k_rate_pitch q + k_angle_pitch theta)     (0 in roll_only)
    alpha_des_i = a_roll sign(c_i) + a_pitch sign(d_i),   clipped to the stops

with c_i, d_i each fin's roll and pitch lift-moment rows (``LawContext.lift``), and the
fin-rate command (alpha_des_i - alpha_i) / slew_s within the servo's rate limit. It reads
the IMU and the fin state only. It needs fins that lift (the ``realistic`` preset's
``steady_lift``): on the ``paper`` preset's flapping-only fins a fin angle makes no moment.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from auv_controller.law import Law, LawContext, LawOutput, Sample
from auv_controller.params import ControlMode
from auv_core.spec import param

__all__ = ['PdRateLaw', 'PdRateParams']


@dataclass(frozen=True, kw_only=True)
class PdRateParams:
    """Gains of the example law (choices of the example, not tuned)."""

    k_rate_roll: float = param(4.0, unit='s', low=0.0, high=1000.0, doc='fin angle per roll rate',
                               source='example: about 1 deg of fin per 0.25 deg/s of roll rate')
    k_angle_roll: float = param(1.0, low=0.0, high=1000.0, doc='fin angle per roll angle', source='example')
    k_rate_pitch: float = param(4.0, unit='s', low=0.0, high=1000.0, doc='fin angle per pitch rate',
                                source='example')
    k_angle_pitch: float = param(1.0, low=0.0, high=1000.0, doc='fin angle per pitch angle', source='example')
    slew_s: float = param(0.05, unit='s', low=0.0, high=10.0, low_open=True,
                          doc='time to close the fin-angle error (the rate command is error / slew_s)',
                          source='example: about the servo time constant')


class PdRateLaw(Law):
    """PD fin angles on the roll and pitch rates (an example plug-in)."""

    name = 'pd_rate'
    Params = PdRateParams

    def __init__(self, params: PdRateParams, context: LawContext) -> None:
        super().__init__(params, context)
        c, d = context.lift.moment_rows(context.vehicle.U0)
        self.sign_c = [math.copysign(1.0, float(x)) for x in c]
        self.sign_d = [math.copysign(1.0, float(x)) for x in d]
        self.amax = context.actuator.angle_max
        self.wmax = context.actuator.rate_max

    def step(self, x: Sample) -> LawOutput:
        k = self.params
        a_roll = -(k.k_rate_roll * x.p + k.k_angle_roll * x.phi)
        a_pitch = 0.0 if x.mode is ControlMode.ROLL_ONLY else -(k.k_rate_pitch * x.q + k.k_angle_pitch * x.theta)
        cmd = []
        for i in range(4):
            want = min(self.amax, max(-self.amax, a_roll * self.sign_c[i] + a_pitch * self.sign_d[i]))
            rate = (want - x.fin_angle[i]) / k.slew_s
            cmd.append(min(self.wmax, max(-self.wmax, rate)))
        return LawOutput(tuple(cmd), s1=x.p, s2=x.q, M_roll_des=math.nan, M_pitch_des=math.nan)  # type: ignore[arg-type]
