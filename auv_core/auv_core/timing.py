"""The lockstep clock of the SIL graph: control (lockstep) rate and record length.

Pure (no rclpy). Every node of the graph steps at ``Lockstep.control_rate_hz``; the plant
integrates each control period in whole plant steps (``check_lockstep``).
"""

from __future__ import annotations

from dataclasses import dataclass

from auv_core.spec import param

__all__ = ['Lockstep', 'check_lockstep']


@dataclass(frozen=True, kw_only=True)
class Lockstep:
    """The simulated clock the plant owns: the lockstep (control) rate and the record length.

    The control rate is every node's (plant, waves, controller); the controller's sample
    period ``ControllerParams.T`` derives from it.
    """

    control_rate_hz: float = param(
        1000.0,
        unit='Hz',
        low=0.0,
        high=1000.0,
        low_open=True,
        doc='lockstep and control rate 1/Tc',
        source='seed [49]: T = 1 ms',
    )
    duration_s: float = param(
        200.0,
        unit='s',
        low=0.0,
        high=1.0e6,
        doc='simulated time to run (the plant node: then exit; 0 = until stopped)',
        source='docs/explanation/results.md section 11: 200 s records',
    )


def check_lockstep(control_rate_hz: float, plant_step_s: float) -> None:
    """Raise ``ValueError`` unless 1/control_rate_hz is a whole number of plant steps."""
    ratio = 1.0 / (control_rate_hz * plant_step_s)
    if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
        raise ValueError(
            f'control_rate_hz = {control_rate_hz:g}: allowed 1/(n plant_step_s), n = 1, 2, ... (Hz; '
            f'plant_step_s = {plant_step_s:g} s: e.g. 1000, 500, 100 Hz)'
        )
