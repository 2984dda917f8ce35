"""The ROS-free core of the AUV stabilisation bench, shared by the plant and the controller.

What a vehicle's controller and the simulator both need, and nothing that needs ROS or the
sea:

- :mod:`auv_core.spec`: typed parameters, the one place for a number's default, unit,
  range and source (``param``, ``derived``, one validation message style);
- :mod:`auv_core.vehicle`: the NPS AUV II vehicle (:class:`VehicleParams`) and the initial
  condition;
- :mod:`auv_core.fins`, :mod:`auv_core.fin_lift`, :mod:`auv_core.actuator`: the fin
  geometry, the fins' lift, and the fin actuator's limits and modes;
- :mod:`auv_core.frames`: NED/FRD <-> ENU/FLU (REP-103) conversions;
- :mod:`auv_core.timing`: the lockstep clock (control rate, record length);
- :mod:`auv_core.jit`: the numba set-up (JIT cache, ``AUV_SIL_CORES=reference``);
- :mod:`auv_core.errors`: :class:`CoreError`, the base of every error raised here.

Importing this package imports neither numba nor the submodules.
"""

from __future__ import annotations

from auv_core.errors import CoreError, CoreInputError, CoreParamError

__all__ = ['CoreError', 'CoreInputError', 'CoreParamError']
