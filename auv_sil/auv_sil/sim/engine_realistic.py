"""The engine's fused path for realistic sensors (``engine_realistic_jit.run_loop``).

``auv_sil.sim.engine.run`` takes this path by default when the cores are compiled and the
sensors are realistic (the ``realistic`` preset with either built-in law, or mode OFF);
``fused=False`` steps the classes from Python as the nodes do, and both give the same
records bit for bit (``tests/unit/test_engine_realistic.py``).
"""
from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from auv_controller.controller import IntegratedController
from auv_controller.observer_smc import ObserverSmcController
from auv_controller.params import ModelTerms

if TYPE_CHECKING:
    from auv_sil.sim.engine import Cores, RunResult
    from auv_sil.sim.scenario import Scenario

__all__ = ['fusable', 'run_fused']


def _kernel(cores: Cores):  # type: ignore[no-untyped-def]
    """(law id, core) of the law's compiled kernel for the loop, or None if it has none: the
    bench's OFF (no law), the paper law's ``IntegratedController``, the wave-free law's
    ``ObserverSmcController``; a plug-in law without a kernel steps from Python."""
    from auv_sil.sim import engine_realistic_jit as rj

    law = cores.law
    if law is None:
        return rj.LAW_OFF, None
    core = getattr(law, 'core', None)
    if isinstance(core, ObserverSmcController) and core.compiled:
        return rj.LAW_OBSERVER, core
    fused = law.fused_core
    if isinstance(fused, IntegratedController) and fused.compiled:
        return rj.LAW_PAPER, fused
    return None


def fusable(cores: Cores) -> bool:
    """True if the realistic fused loop runs these cores: every core compiled (the law with
    a kernel, or mode OFF), realistic sensors with the IMU and the encoder at every tick (what
    ``SensingParams.validate`` demands of the control rate)."""
    sensing = cores.sensing
    if not (sensing.realistic and cores.plant.compiled and cores.waves.compiled):
        return False
    if _kernel(cores) is None:
        return False
    sch = sensing.suite.imu.schedule
    return sch.period_steps == 1 and sch.offset_steps == 0 and sch.latency_steps == 0


def run_fused(s: Scenario, cores: Cores, record: bool) -> RunResult:
    """``engine.run``'s loop as one call of ``engine_realistic_jit.run_loop``."""
    from auv_plant import sensors_jit
    from auv_sil.sim import engine_realistic_jit as rj  # numba compiles (or loads its cache) on first use
    from auv_sil.sim.engine import _result

    if not fusable(cores):
        raise ValueError('the realistic fused engine needs compiled cores and realistic sensors '
                         'sampled at every tick')
    plant, waves, sensing = cores.plant, cores.waves, cores.sensing
    n, tc = s.n_steps, s.control_period
    n_sub = 1 if tc == plant.params.h else plant._substeps(tc)
    phi_log = np.empty(n)
    theta_log = np.empty(n)
    m = n if record else 0
    k_log, m_log = np.empty(m), np.empty(m)
    a_log, w_log, c_log = np.empty((m, 4)), np.empty((m, 4)), np.empty((m, 4))
    nu_log = np.empty((m, 6))
    t0 = time.perf_counter()  # the wall time includes drawing the IMU's normals
    imu = sensing.suite.imu
    ist, ikc = sensors_jit.pack_imu(imu)
    iz = sensors_jit.predraw_imu(imu, n)  # the n samples' normals, from the IMU's own stream
    enc = sensing.encoder
    es = np.zeros(5)
    law, controller = _kernel(cores)
    coupled = feedforward = False
    if law == rj.LAW_PAPER:
        coupled = controller.params.model_terms is not ModelTerms.MEASURED
        feedforward = controller._feedforward
    if controller is None:  # mode OFF: zero commands, no law called
        cs, ckc, cout = np.zeros(1), np.zeros(1), np.zeros(1)
    else:
        cs, ckc, cout = controller.kernel_args
    ps, paux, pkc = plant.kernel_args
    bad = rj.run_loop(n, float(tc), n_sub, law, coupled, feedforward,
                      float(plant.params.vehicle.U0), int(plant.params.actuator.stuck_fin),
                      ps, paux, pkc, *waves.kernel_args,
                      ist, ikc, iz, es, float(enc.params.lsb), float(enc.period),
                      enc.params.rate_source == 'servo',
                      cs, ckc, cout, phi_log, theta_log, record,
                      k_log, m_log, a_log, w_log, c_log, nu_log)
    wall = time.perf_counter() - t0
    if bad >= 0:
        raise RuntimeError(f'fused engine: non-finite input at step {bad} (t = {bad * tc:g} s)')
    logs = (k_log, m_log, a_log, w_log, c_log, nu_log) if record else None
    return _result(s, phi_log, theta_log, logs, wall)
