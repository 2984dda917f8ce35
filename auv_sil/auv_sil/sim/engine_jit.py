"""The engine's fused loop: a whole run in one compiled call over the per-step kernels.

``run_loop`` is ``auv_sil.sim.engine.run``'s step loop (docs/reference/conventions.md step order) written
in numba, calling the very per-step kernels that the cores' classes call in the node graph:
``auv_waves.loads_jit.wrench_into`` (the wave node's ``wrench_and_elevation``),
``auv_controller.controller_jit.step`` (the controller node's ``IntegratedController.step``),
``auv_plant.plant_jit.step`` (the plant node's ``Plant.step``) and the compiled
``auv_core.frames.roll_pitch_via_rep103`` (the IMU quaternion round trip), with the
backward difference of ``auv_waves.motion.BackwardDifference`` written out (same
arithmetic). ``tests/unit/test_compiled_cores.py`` checks that a fused run equals the
per-step path through the classes bit for bit.
"""
from __future__ import annotations

import numpy as np

from auv_controller import controller_jit
from auv_plant import plant_jit
from auv_core.frames import roll_pitch_via_rep103
from auv_core.jit import njit
from auv_waves import loads_jit

__all__ = ['roll_pitch', 'run_loop']

roll_pitch = njit(roll_pitch_via_rep103)


@njit
def run_loop(n, tc, n_sub, coupled, feedforward, u0,
             ps, paux, pkc,
             sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf,
             cs, ckc, cout,
             phi_log, theta_log, record, k_log, m_log, a_log, w_log, c_log, nu_log):
    """Run n control steps; the plant (ps, paux), the controller (cs) and the logs are
    updated in place. Returns -1, or the step k at which the controller or the plant found
    a non-finite input (the run stops there)."""
    eta = np.empty(6)
    nu = np.empty(6)
    nu_prev = np.empty(6)
    accel = np.zeros(6)
    wave = np.zeros(6)
    wave_prev = np.zeros(6)
    for k in range(n):
        t = k * tc
        for j in range(6):
            eta[j] = ps[j]
        nu[0] = u0
        for j in range(5):
            nu[1 + j] = ps[6 + j]
        phi_log[k] = eta[3]
        theta_log[k] = eta[4]
        if k == 0:
            for j in range(6):
                accel[j] = 0.0
        else:
            for j in range(6):
                accel[j] = (nu[j] - nu_prev[j]) / tc
        for j in range(6):
            nu_prev[j] = nu[j]
        loads_jit.wrench_into(t, eta, nu, accel, sc, ph, amp, vtt, ust, nub, b0, tm, xbuf,
                              ybuf, wave)
        phi, theta = roll_pitch(eta[3], eta[4], eta[5])
        mwx = wave_prev[3] if feedforward else 0.0
        mwy = wave_prev[4] if feedforward else 0.0
        if coupled:
            v, w, vdot, wdot, rdot = nu[1], nu[2], accel[1], accel[2], accel[5]
        else:
            v = w = vdot = wdot = rdot = 0.0
        st = controller_jit.step(cs, ckc, cout, t, phi, theta, nu[3], nu[4], nu[5], True,
                                 ps[11], ps[12], ps[13], ps[14], ps[15], ps[16], ps[17], ps[18],
                                 mwx, mwy, v, w, vdot, wdot, rdot)
        if st != 0:
            return k
        c1 = cout[0]
        c2 = cout[1]
        if record:
            k_log[k] = wave[3]
            m_log[k] = wave[4]
            for j in range(4):
                a_log[k, j] = ps[11 + j]
                w_log[k, j] = ps[15 + j]
            c_log[k, 0] = c1
            c_log[k, 1] = c2
            c_log[k, 2] = c1
            c_log[k, 3] = c2
            for j in range(6):
                nu_log[k, j] = nu[j]
        st = plant_jit.step(ps, paux, pkc, c1, c2, c1, c2, wave[1], wave[2], wave[3], wave[4],
                            wave[5], tc, n_sub)
        if st != 0:
            return k
        for j in range(6):
            wave_prev[j] = wave[j]
    return -1
