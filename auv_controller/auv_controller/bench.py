"""Timing of ``IntegratedController.step`` (not a test: timings depend on the machine).

Run: PYTHONPATH=auv_plant:auv_controller python3 -m auv_controller.bench
"""
from __future__ import annotations

import math
import statistics
import sys
import time

from .controller import IntegratedController
from .params import ControllerParams, ControlMode

__all__ = ["measure_step_time", "main"]


def measure_step_time(
    mode: ControlMode = ControlMode.INTEGRATED,
    *,
    measured_fins: bool = True,
    numpy_inputs: bool = False,
    repeats: int = 50,
    steps: int = 2000,
) -> tuple[float, float]:
    """Median and minimum time of one ``step`` call in microseconds.

    Uses ``auv_plant``'s default NPS AUV II and fin parameters. ``measured_fins``: pass
    fin angles/rates (else the controller's own [49] integration); ``numpy_inputs``:
    pass them and the wave wrench as numpy arrays (else lists of floats).
    """
    from auv_core.fins import FinParams
    from auv_core.vehicle import VehicleParams

    ctl = IntegratedController(ControllerParams(mode=mode), VehicleParams(), FinParams())
    alpha: object = [0.1, 0.2, 0.1, 0.2]
    omega: object = [0.5, -0.3, 0.5, -0.3]
    wave: object = [1.0, 2.0, 3.0, 40.0, 50.0, 6.0]
    if numpy_inputs:
        import numpy as np

        alpha, omega, wave = np.array(alpha), np.array(omega), np.array(wave)
    if not measured_fins:
        alpha = omega = None
    step = ctl.step
    per_call: list[float] = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        for k in range(steps):
            t = k * 1e-3
            phi = 0.05 * math.sin(t)
            step(t, phi, 0.02, 0.01, -0.01, 0.001, alpha, omega, wave)  # type: ignore[arg-type]
        per_call.append((time.perf_counter_ns() - t0) / steps / 1000.0)
    return statistics.median(per_call), min(per_call)


def main() -> int:
    """Print the median step time for each mode and input kind."""
    for mode in ControlMode:
        for measured, np_in, label in ((True, False, "lists"), (True, True, "numpy"),
                                       (False, False, "internal [49]")):
            med, low = measure_step_time(mode, measured_fins=measured, numpy_inputs=np_in)
            print(f"{mode.name:10s} {label:14s} median {med:5.2f} us/step  (min {low:5.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
