"""Compiled sensor models: the AHRS/IMU sample and the fin encoder's report in numba.

Line-for-line ports of the plain-float references, with the same floating-point operations
in the same order, so they are bit-identical to them (``tests/unit/test_sensors_jit.py``):

- :func:`imu_sample` is ``auv_plant.sensors.Imu.sample`` (white gyro noise, the gyro bias
  and the slow attitude error as first-order Gauss-Markov processes, the yaw wrapped to
  [-pi, pi) with Python's float ``%``), given the sample's 12 unit normals;
- :func:`encoder_report` is ``auv_plant.fin_actuator.FinEncoder.report`` (quantised angles
  ``rint(alpha / lsb) lsb``, numpy's ``round``, and the backward-difference rate, or the
  servo's rate).

The random numbers stay the reference's: the IMU's generator is a numpy ``Generator``, which
keeps no state between calls but the bit generator's (no cached normal), so one
``standard_normal((n, 12))`` draws the same numbers, in the same order, as n calls of
``standard_normal(12)`` (the reference draws one such call per sample). A run therefore
draws all its IMU normals up front (:func:`predraw_imu`) and the kernel consumes row k at
sample k; the test checks the samples against ``Imu.sample`` on the same seed.

Arrays (``pack_imu``): ``st`` (6,) the bias (3) and the slow attitude error (3) the next
sample carries; ``kc`` (14,) the gyro white std, the attitude white std, then a and b of
the bias (3 + 3) and of the attitude error (3 + 3), x' = a x + b w. ``out`` (12,): euler
(3), rates (3), gyro bias (3) and attitude error (3) of the sample (``ImuSample``'s fields).
Encoder state ``es`` (5,): a report was made (1.0 / 0.0), the previous reported angles (4).
"""
from __future__ import annotations

import math

import numpy as np

from auv_core.jit import njit

__all__ = ['encoder_report', 'imu_sample', 'pack_imu', 'predraw_imu', 'wrap']

_TWO_PI = 2.0 * math.pi


def pack_imu(imu) -> tuple[np.ndarray, np.ndarray]:  # type: ignore[no-untyped-def]
    """(st, kc) of an ``auv_plant.sensors.Imu`` as it stands (its next sample's state)."""
    ab, bb, ae, be = imu._gm
    st = np.array(list(imu._b) + list(imu._e), dtype=float)
    kc = np.array([imu._gyro_std, imu.params.attitude_white_std, *ab, *bb, *ae, *be], dtype=float)
    return st, kc


def predraw_imu(imu, n: int) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The unit normals of the next ``n`` samples of ``imu``, (n, 12), drawn from its own
    generator (which advances as n calls of ``Imu.sample`` would advance it)."""
    return imu._rng.standard_normal((int(n), 12))


@njit
def wrap(a):
    """(a + pi) % (2 pi) - pi: numba's float ``%`` has Python's semantics (the sign of the
    divisor; CPython's float_rem), checked bit for bit by the test."""
    return (a + math.pi) % _TWO_PI - math.pi


@njit
def imu_sample(st, kc, z, j, eu0, eu1, eu2, wr0, wr1, wr2, out):
    """One IMU sample (``Imu.sample`` after its checks) of the true Euler angles eu and rates
    wr with the normals z[j, 0:12]; advances ``st``, writes ``out``."""
    sg = kc[0]
    sw = kc[1]
    b0 = st[0]
    b1 = st[1]
    b2 = st[2]
    e0 = st[3]
    e1 = st[4]
    e2 = st[5]
    out[3] = wr0 + b0 + sg * z[j, 0]
    out[4] = wr1 + b1 + sg * z[j, 1]
    out[5] = wr2 + b2 + sg * z[j, 2]
    err0 = e0 + sw * z[j, 3]
    err1 = e1 + sw * z[j, 4]
    err2 = e2 + sw * z[j, 5]
    out[0] = eu0 + err0
    out[1] = eu1 + err1
    out[2] = wrap(eu2 + err2)
    st[0] = kc[2] * b0 + kc[5] * z[j, 6]
    st[1] = kc[3] * b1 + kc[6] * z[j, 7]
    st[2] = kc[4] * b2 + kc[7] * z[j, 8]
    st[3] = kc[8] * e0 + kc[11] * z[j, 9]
    st[4] = kc[9] * e1 + kc[12] * z[j, 10]
    st[5] = kc[10] * e2 + kc[13] * z[j, 11]
    out[6] = b0
    out[7] = b1
    out[8] = b2
    out[9] = err0
    out[10] = err1
    out[11] = err2


@njit
def encoder_report(es, lsb, period, servo, a0, a1, a2, a3, w0, w1, w2, w3, q, rate):
    """One report (``FinEncoder.report``) of the fin angles a and rates w: writes the
    quantised angles ``q`` (4,) and the reported ``rate`` (4,), advances ``es``. Returns 0,
    or 1 (nothing changed) if an angle is not finite (the reference raises there).
    ``servo``: rate_source = servo (the rate is w)."""
    inf = math.inf
    if not (-inf < a0 < inf and -inf < a1 < inf and -inf < a2 < inf and -inf < a3 < inf):
        return 1
    q[0] = np.rint(a0 / lsb) * lsb
    q[1] = np.rint(a1 / lsb) * lsb
    q[2] = np.rint(a2 / lsb) * lsb
    q[3] = np.rint(a3 / lsb) * lsb
    if servo:
        rate[0] = w0
        rate[1] = w1
        rate[2] = w2
        rate[3] = w3
    elif es[0] == 0.0:
        for i in range(4):
            rate[i] = 0.0
    else:
        for i in range(4):
            rate[i] = (q[i] - es[1 + i]) / period
    es[0] = 1.0
    for i in range(4):
        es[1 + i] = q[i]
    return 0
