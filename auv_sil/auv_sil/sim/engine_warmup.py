"""Ahead-of-time warm-up of the compiled cores (``tools/setup.sh`` step 5).

A short engine run, fused and per step, compiles every kernel the engine and the nodes call
into numba's cache (``auv_core.jit``), so that no node compiles (tens of seconds) inside a
lockstep start-up timeout; then the wave wrench's entry for array inputs
(``loads_jit.wrench_packed_state``), which the nodes do not use but analysis code may.
The realistic preset's fused loop is the realistic run's; the wave-free law's kernel as the
controller node calls it is the per-step observer run's.

Usage: ``tools/with-env.sh python -m auv_sil.sim.engine_warmup`` (exit 0, or a traceback).
"""
from __future__ import annotations

import dataclasses
import sys

import numpy as np


def main() -> int:
    from auv_sil.sim import engine
    from auv_sil.sim.presets import load
    from auv_sil.sim.scenario import Scenario

    s = Scenario(duration_s=0.01, transient_s=0.0)
    engine.run(s)
    engine.run(s, fused=False)
    realistic = dataclasses.replace(Scenario.from_mapping(load('realistic').overlay), duration_s=0.02,
                                    transient_s=0.0)
    engine.run(realistic)  # the realistic fused loop (engine_realistic_jit)
    observer = dataclasses.replace(realistic, law='observer_smc')
    engine.run(observer, fused=False)  # the wave-free law's kernel called from Python (the node's)
    cores = engine.build_cores(s)
    z = np.zeros(6)
    cores.waves.wrench(0.0, z, z, z)
    cores.waves.wrench_and_elevation(0.0, z, z, z)
    return 0


if __name__ == '__main__':
    sys.exit(main())
