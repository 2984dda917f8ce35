"""Integrated roll/pitch modified exponential reaching-law sliding-mode controller with adaptive-neuron gain tuning; controller node.

The core (this package's modules except the node) is plain Python and never imports rclpy:
``params`` (ControllerParams, modes, errors), ``smc`` (sliding surfaces, reaching law,
righting moments [36-47]), ``neuron`` (adaptive neuron [30-33]), ``allocation`` (fin-pair
allocation and integration [48-49], safe_command) and ``controller`` (IntegratedController).
"""
from __future__ import annotations

from .allocation import safe_command
from .controller import ControllerOutput, IntegratedController
from .neuron import AdaptiveNeuron
from .params import (
    ControllerError,
    ControllerInputError,
    ControllerParamError,
    ControllerParams,
    ControlMode,
    Disturbance,
    ModelTerms,
)

__all__ = [
    "AdaptiveNeuron",
    "ControlMode",
    "ControllerError",
    "ControllerInputError",
    "ControllerOutput",
    "ControllerParamError",
    "ControllerParams",
    "Disturbance",
    "IntegratedController",
    "ModelTerms",
    "safe_command",
]
