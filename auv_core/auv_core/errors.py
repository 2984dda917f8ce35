"""The exceptions of ``auv_core``: one base, :class:`CoreError`.

::

    CoreError
    ├── CoreParamError   a parameter is out of its allowed range (name, value, range)
    │   └── SpecError    (auv_core.spec) a value is not allowed for its typed parameter
    └── CoreInputError   a run-time input is not usable

The plant's errors (``auv_plant.errors.PlantError``) derive from these, so a caller that
validates any vehicle or plant parameter catches :class:`CoreParamError`.
"""

from __future__ import annotations

__all__ = ['CoreError', 'CoreParamError', 'CoreInputError']


class CoreError(Exception):
    """Base class of every error raised by ``auv_core``."""


class CoreParamError(CoreError, ValueError):
    """A parameter is out of its allowed range (one-line message: name, value, range)."""


class CoreInputError(CoreError, ValueError):
    """A run-time input (wave wrench, control period) is not usable."""
