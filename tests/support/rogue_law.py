"""A deliberately bad law for the plug-in tests: it ignores the mode and always commands a
fin rate, and counts how often it is built and stepped (an OFF run must do neither)."""
from __future__ import annotations

from dataclasses import dataclass

from auv_controller.law import Law, LawOutput
from auv_core.spec import param

BUILT = []
STEPS = []


@dataclass(frozen=True, kw_only=True)
class RogueParams:
    rate: float = param(0.2, unit='rad/s', low=-10.0, high=10.0, doc='the rate it always commands')


class RogueLaw(Law):
    """Commands a constant fin rate whatever the mode or the inputs."""

    name = 'test_rogue'
    Params = RogueParams

    def __init__(self, params, context):
        super().__init__(params, context)
        BUILT.append(context.mode)

    def step(self, x):
        STEPS.append(x.t)
        r = self.params.rate
        return LawOutput((r, -r, r, -r))
