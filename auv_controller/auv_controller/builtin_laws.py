"""The bench's own laws as registry entries (:mod:`auv_controller.registry`).

- ``paper_smc``: the seed's integrated sliding-mode controller
  (:class:`auv_controller.controller.IntegratedController`), unchanged. Its parameters are
  :class:`auv_controller.params.ControllerParams` (Table I gains); ``disturbance`` and
  ``model_terms`` are set by the scenario's top-level fields of the same names (the paper's
  experiment varies them), ``mode`` and ``T`` by the bench.
- ``observer_smc``: the wave-free disturbance-observer sliding-mode law
  (:class:`auv_controller.observer_smc.ObserverSmcController`, ``docs/explanation/observer_smc.md``),
  parameters :class:`auv_controller.observer_smc.ObserverSmcParams`. It reads the IMU and
  the fin state only.
"""
from __future__ import annotations

from typing import Any

from .law import Input, Law, LawContext, LawOutput, Sample
from .observer_smc import ObserverSmcController, ObserverSmcParams
from .params import ControllerParams, Disturbance, ModelTerms

__all__ = ['PaperSmcLaw', 'ObserverSmcLaw']


class PaperSmcLaw(Law):
    """The seed paper's integrated roll/pitch sliding-mode controller (Table I gains)."""

    name = 'paper_smc'
    Params = ControllerParams
    inputs = frozenset({Input.ODOMETRY, Input.WAVE_WRENCH})  # at most; required_inputs says which
    bench_fields = frozenset({'mode', 'T', 'disturbance', 'model_terms'})

    @classmethod
    def required_inputs(cls, params: ControllerParams) -> frozenset[Input]:
        need = set()
        if params.model_terms is not ModelTerms.MEASURED:
            need.add(Input.ODOMETRY)
        if params.disturbance is Disturbance.FEEDFORWARD:
            need.add(Input.WAVE_WRENCH)
        return frozenset(need)

    def __init__(self, params: ControllerParams, context: LawContext) -> None:
        super().__init__(params, context)
        from .controller import IntegratedController  # numba: only when the law is built

        kw = {} if context.compiled is None else {'compiled': context.compiled}
        self.core = IntegratedController(params, context.vehicle, context.fins, **kw)
        self._coupled = params.model_terms is not ModelTerms.MEASURED
        self.fused_core = self.core  # the engine's fused loop runs its compiled kernel

    def reset(self) -> None:
        self.core.reset()

    def step(self, x: Sample) -> Any:
        if self._coupled:
            v, w, _ = x.velocity if x.velocity is not None else (None, None, None)
            vdot, wdot, rdot = x.acceleration if x.acceleration is not None else (None, None, None)
            return self.core.step(x.t, x.phi, x.theta, x.p, x.q, x.r, x.fin_angle, x.fin_rate, x.wave_wrench,
                                  v=v, w=w, vdot=vdot, wdot=wdot, rdot=rdot)
        return self.core.step(x.t, x.phi, x.theta, x.p, x.q, x.r, x.fin_angle, x.fin_rate, x.wave_wrench)


class ObserverSmcLaw(Law):
    """The wave-free disturbance-observer sliding-mode law (IMU and fin state only)."""

    name = 'observer_smc'
    Params = ObserverSmcParams
    inputs = frozenset()

    def __init__(self, params: ObserverSmcParams, context: LawContext) -> None:
        super().__init__(params, context)
        ctl = ControllerParams(T=context.T, mode=context.mode, model_terms=ModelTerms.MEASURED,
                               disturbance=Disturbance.NONE)
        kw = {} if context.compiled is None else {'compiled': context.compiled}
        self.core = ObserverSmcController(ctl, context.vehicle, context.actuator, params, lift=context.lift,
                                          fins=context.fins, **kw)  # its kernel: observer_jit.step

    def reset(self) -> None:
        self.core.reset()

    def step(self, x: Sample) -> Any:
        return self.core.step(x.t, x.phi, x.theta, x.p, x.q, x.r, x.fin_angle, x.fin_rate)


def output_of(out: Any) -> LawOutput:
    """A law's output as a :class:`LawOutput` (the built-ins return ``ControllerOutput``)."""
    if isinstance(out, LawOutput):
        return out
    return LawOutput(tuple(out.omega_cmd), out.s1, out.s2, out.eps1, out.eps2, out.M_roll_des, out.M_pitch_des,
                     bool(out.saturated))
