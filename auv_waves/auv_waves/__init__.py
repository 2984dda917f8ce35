"""ITTC irregular long-crested sea and wave loads on the simplified NPS AUV II hull; wave node.

The core (seed [4]-[13]) is pure numpy/scipy and never imports rclpy. Modules: ``params``
(WaveParams, modes, errors), ``spectrum`` (ITTC two-parameter spectrum, moments), ``sea``
(long-crested irregular sea, Airy kinematics), ``hull`` (geometry and quadratures),
``loads`` (HullWaveLoads).
"""
from __future__ import annotations

from .loads import HullWaveLoads, WrenchParts
from .params import (
    DepthReference,
    MomentArms,
    PhaseReference,
    WaveError,
    WaveInputError,
    WaveParamError,
    WaveParams,
)
from .sea import LongCrestedSea, encounter_frequency, irregular_sea, regular_sea

__all__ = [
    "DepthReference",
    "HullWaveLoads",
    "LongCrestedSea",
    "MomentArms",
    "PhaseReference",
    "WaveError",
    "WaveInputError",
    "WaveParamError",
    "WaveParams",
    "WrenchParts",
    "encounter_frequency",
    "irregular_sea",
    "regular_sea",
]
