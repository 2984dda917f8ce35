"""The engine's fused loop for realistic sensors: a whole run in one compiled call.

``run_loop`` is ``auv_sil.sim.engine.run``'s step loop (docs/conventions.md step order) with
``sensors: realistic`` (the ``realistic`` preset), written in numba over the very per-step
kernels that the cores' classes call or are tested equal to, in the same order:

1. the plant state at t_k (``Plant.state_list``: the arrays of ``plant_jit``);
2. the backward difference of ``auv_waves.motion.BackwardDifference`` (same arithmetic as
   ``engine_jit``) and the wave wrench ``auv_waves.loads_jit.wrench_into`` (what
   ``HullWaveLoads.wrench`` calls, bit-identical through its one-buffer entry);
3. the sensed state of ``auv_plant.sensing.Sensing.sense``: the IMU sample
   (``auv_plant.sensors_jit.imu_sample`` == ``Imu.sample``, on the IMU's normals drawn up
   front from its own generator, ``sensors_jit.predraw_imu``) and the fin encoder's report
   (``sensors_jit.encoder_report`` == ``FinEncoder.report``); the IMU quaternion round trip
   (``engine_jit.roll_pitch``);
4. the law: ``auv_controller.observer_jit.step`` (``ObserverSmcController.step``) or
   ``auv_controller.controller_jit.step`` (``IntegratedController.step``), on the sensed
   attitude, rates and fin state; in mode OFF (the bench's) zero commands and no law;
5. ``auv_plant.plant_jit.step`` (``Plant.step``; a stuck fin's command zeroed first, as
   ``Plant.step`` does).

The DVL and the depth sensor are not sampled here: no core of the engine reads them (the
laws read the IMU and the fin state only), and each has its own noise stream
(``sensors.SensorStreams``), so leaving them out changes no IMU sample and no result. The
plant node still samples and publishes them. ``tests/unit/test_engine_realistic.py`` checks
that a fused run equals the per-step path through the classes (``fused=False``) bit for bit.
"""
from __future__ import annotations

import math

import numpy as np

from auv_controller import controller_jit, observer_jit
from auv_core.jit import njit
from auv_plant import plant_jit, sensors_jit
from auv_sil.sim.engine_jit import roll_pitch
from auv_waves import loads_jit

__all__ = ['LAW_OBSERVER', 'LAW_OFF', 'LAW_PAPER', 'run_loop']

LAW_PAPER = 0
LAW_OBSERVER = 1
LAW_OFF = 2  # the bench's mode OFF: zero fin-rate commands, no law called


@njit
def run_loop(n, tc, n_sub, law, coupled, feedforward, u0, stuck,
             ps, paux, pkc,
             sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf,
             ist, ikc, iz, es, lsb, enc_period, enc_servo,
             cs, ckc, cout,
             phi_log, theta_log, record, k_log, m_log, a_log, w_log, c_log, nu_log):
    """Run n control steps; the plant (ps, paux), the sensors (ist, es), the controller
    (cs) and the logs are updated in place. Returns -1, or the step k at which a core found
    a non-finite input (the run stops there; the classes raise at that step)."""
    inf = math.inf
    eta = np.empty(6)
    nu = np.empty(6)
    nu_prev = np.empty(6)
    accel = np.zeros(6)
    wave = np.zeros(6)
    wave_prev = np.zeros(6)
    imu = np.empty(12)
    fq = np.empty(4)
    fr = np.empty(4)
    cmd = np.empty(4)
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
        # the sensors refuse a non-finite pose or velocity (Sensing.sense -> SensorSuite.step)
        for j in range(6):
            if not (-inf < eta[j] < inf and -inf < nu[j] < inf):
                return k
        sensors_jit.imu_sample(ist, ikc, iz, k, eta[3], eta[4], eta[5], nu[3], nu[4], nu[5], imu)
        if sensors_jit.encoder_report(es, lsb, enc_period, enc_servo, ps[11], ps[12], ps[13], ps[14],
                                      ps[15], ps[16], ps[17], ps[18], fq, fr) != 0:
            return k
        if law == LAW_OFF:
            for j in range(4):
                cmd[j] = 0.0
        elif law == LAW_OBSERVER:
            phi, theta = roll_pitch(imu[0], imu[1], imu[2])
            if observer_jit.step(cs, ckc, cout, phi, theta, imu[3], imu[4], imu[5],
                                 fq[0], fq[1], fq[2], fq[3], fr[0], fr[1], fr[2], fr[3]) != 0:
                return k
            for j in range(4):
                cmd[j] = cout[j]
        else:
            phi, theta = roll_pitch(imu[0], imu[1], imu[2])
            mwx = wave_prev[3] if feedforward else 0.0
            mwy = wave_prev[4] if feedforward else 0.0
            if coupled:
                v, w, vdot, wdot, rdot = nu[1], nu[2], accel[1], accel[2], accel[5]
            else:
                v = w = vdot = wdot = rdot = 0.0
            if controller_jit.step(cs, ckc, cout, t, phi, theta, imu[3], imu[4], imu[5], True,
                                   fq[0], fq[1], fq[2], fq[3], fr[0], fr[1], fr[2], fr[3],
                                   mwx, mwy, v, w, vdot, wdot, rdot) != 0:
                return k
            cmd[0] = cout[0]
            cmd[1] = cout[1]
            cmd[2] = cout[0]
            cmd[3] = cout[1]
        if record:
            k_log[k] = wave[3]
            m_log[k] = wave[4]
            for j in range(4):
                a_log[k, j] = ps[11 + j]
                w_log[k, j] = ps[15 + j]
                c_log[k, j] = cmd[j]
            for j in range(6):
                nu_log[k, j] = nu[j]
        c0 = cmd[0]
        c1 = cmd[1]
        c2 = cmd[2]
        c3 = cmd[3]
        if stuck == 1:
            c0 = 0.0
        elif stuck == 2:
            c1 = 0.0
        elif stuck == 3:
            c2 = 0.0
        elif stuck == 4:
            c3 = 0.0
        if plant_jit.step(ps, paux, pkc, c0, c1, c2, c3, wave[1], wave[2], wave[3], wave[4],
                          wave[5], tc, n_sub) != 0:
            return k
        for j in range(6):
            wave_prev[j] = wave[j]
    return -1
