"""Which controller core a configuration builds (``ControllerParams.law``): one place for the
nodes and the engine."""
from __future__ import annotations

from auv_plant.actuator import ActuatorParams
from auv_plant.fins import FinParams
from auv_plant.params import VehicleParams

from .controller import IntegratedController
from .observer_smc import ObserverSmcController, ObserverSmcParams
from .params import ControlLaw, ControllerParams

__all__ = ['build_controller']


def build_controller(params: ControllerParams, vehicle: VehicleParams, fins: FinParams,
                     actuator: ActuatorParams | None = None, *, observer: ObserverSmcParams | None = None,
                     compiled: bool | None = None) -> IntegratedController | ObserverSmcController:
    """The core of ``params.law``: the paper's ``IntegratedController`` or the wave-free
    ``ObserverSmcController`` (which needs the fin actuator's limits and lag, ``actuator``);
    ``compiled`` as each one's own default when None."""
    kw = {} if compiled is None else {'compiled': compiled}
    if params.law is ControlLaw.OBSERVER_SMC:
        return ObserverSmcController(params, vehicle, actuator or ActuatorParams(), observer, **kw)
    return IntegratedController(params, vehicle, fins, **kw)
