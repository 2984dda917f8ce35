"""The exceptions of ``auv_plant``: one base, :class:`PlantError`.

::

    PlantError (auv_core.errors.CoreError)
    ├── PlantParamError   a plant, sensor or servo parameter is out of range (also a CoreParamError)
    └── PlantInputError   a run-time input is not usable (also a CoreInputError)

The vehicle, fin, lift and actuator parameters are ``auv_core``'s and raise its
``CoreParamError``; a caller that checks both catches ``CoreParamError``.
"""
from __future__ import annotations

from auv_core.errors import CoreError, CoreInputError, CoreParamError

__all__ = ['PlantError', 'PlantParamError', 'PlantInputError']


class PlantError(CoreError):
    """Base class of every error raised by ``auv_plant``'s cores and node."""


class PlantParamError(PlantError, CoreParamError):
    """A parameter is out of its allowed range (one-line message: name, value, range)."""


class PlantInputError(PlantError, CoreInputError):
    """A run-time input (wave wrench, control period, sample step) is not usable."""
