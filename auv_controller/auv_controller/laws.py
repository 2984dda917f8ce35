"""Build a registered control law from its name, its ``law_params`` and a context: the one
place the controller node and the engine build a law (:mod:`auv_controller.registry`)."""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from . import registry
from .law import Input, Law, LawContext, make_params

__all__ = ['build_law', 'law_params', 'required_inputs']


def law_params(name: str, values: Mapping[str, Any] | None, context: LawContext, **bench: Any) -> Any:
    """The typed, validated ``Params`` of law ``name`` from ``values`` and the bench's own
    fields (``mode``, ``T``, and, for laws that have them, ``bench`` such as the paper law's
    ``disturbance`` and ``model_terms``)."""
    cls = registry.get(name)
    return make_params(cls, values, mode=context.mode, T=context.T, **bench)


def required_inputs(name: str, params: Any) -> frozenset[Input]:
    """What law ``name`` with ``params`` reads beyond the IMU and the fin state."""
    return registry.get(name).required_inputs(params)


def build_law(name: str, values: Mapping[str, Any] | None, context: LawContext, **bench: Any) -> Law:
    """Law ``name`` built, validated and reset (raises ``LawParamError`` / ``LawNotFoundError``)."""
    cls = registry.get(name)
    law = cls(law_params(name, values, context, **bench), context)
    law.reset()
    return law
