"""Compiled step of the wave-free law: ``ObserverSmcController.step`` in numba.

A line-for-line port of the plain-Python-float reference (``observer_smc``:
``ObserverSmcController.step``, ``EsoAxis.update``, ``_Complementary``, ``_HighPass``,
``_sat``) onto arrays, with the same floating-point operations in the same order and the
same libm ``sin`` / ``cos`` / ``tan`` / ``asin``, so it is bit-identical to that reference
(``tests/unit/test_observer_jit.py`` checks it on random and physical inputs, every mode,
both observer orders and both lift laws). Python's ``sum`` of floats on CPython 3.11 is a
plain left-to-right sum from 0, ``min`` / ``max`` of two floats return the first unless the
second is strictly smaller / larger: both written out here the same way.

Arrays (built by ``ObserverSmcController`` from its parameters, ``pack_constants``):

- ``cs`` (N_STATE,) state: started, roll ESO (rate, d, d_rate), pitch ESO (rate, d,
  d_rate), the two complementary filters' x, the four high-passes' x then y, the servo
  reference (4), its rate (4), the previous allocated angles (4);
- ``kc`` (K_LEN,) constants (the layout below);
- ``out`` (N_OUT,): omega_cmd (4), omegadot (4), s1, s2, D_K, D_M, K_alloc, M_alloc,
  saturated (1.0 / 0.0).
"""
from __future__ import annotations

import math

import numpy as np

from auv_core.jit import njit

__all__ = ['K_LEN', 'N_OUT', 'N_STATE', 'pack_constants', 'step']

# state
_STARTED = 0
_ESO_R = 1  # rate, d, d_rate
_ESO_P = 4
_CF = 7  # phi, theta
_HPX = 9  # phi, theta, D_K, D_M
_HPY = 13
_REF = 17
_RRATE = 21
_ADES = 25
_LPS = 29  # the demand low-pass: K stage 1, K stage 2, M stage 1, M stage 2
N_STATE = 33

# constants
_IR = 0
_IP = 1
_ZGW = 2
_ER = 3  # damping, l1, l2, l3, T, order (6)
_EP = 9
_HPA = 15  # a (4)
_HPON = 19  # on (4)
_CFA = 23  # a (2)
_CFT = 25
_C = 26  # (4)
_D = 30  # (4)
_SUMC = 34
_SUMD = 35
_SIGNC = 36  # (4)
_SIGND = 40  # (4)
_F = 44
_AMAX = 45
_BAND = 46
_TS = 47
_T = 48
_SCHED = 49
_FLAP = 50  # 4 x (ka1, ka2, ma1, ma2)
_SINCOS = 66
_LR = 67
_KR = 68
_ETAR = 69
_LP = 70
_KP = 71
_ETAP = 72
_BOUND = 73
_PSHARE = 74
_LEAD = 75
_MODE = 76  # 0: roll and pitch, 1: OFF, 2: ROLL_ONLY
_LPA = 77  # the demand low-pass: a = 1 / (1 + w T)
_LPON = 78
K_LEN = 79
N_OUT = 15

MODE_BOTH = 0
MODE_OFF = 1
MODE_ROLL_ONLY = 2


def pack_constants(c) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The constants array of an ``ObserverSmcController`` ``c`` (its own attributes)."""
    from .params import ControlMode

    kc = np.zeros(K_LEN)
    kc[_IR], kc[_IP], kc[_ZGW] = c.I_r, c.I_p, c.zgw
    for base, eso in ((_ER, c.eso_r), (_EP, c.eso_p)):
        kc[base:base + 6] = (eso.damping, eso.l1, eso.l2, eso.l3, eso.T, float(eso.order))
    for i, h in enumerate(c.hp):
        kc[_HPA + i] = h.a
        kc[_HPON + i] = 1.0 if h.on else 0.0
    kc[_CFA], kc[_CFA + 1] = c.cf[0].a, c.cf[1].a
    kc[_CFT] = c.cf[0].T
    kc[_C:_C + 4] = c.c
    kc[_D:_D + 4] = c.d
    kc[_SUMC], kc[_SUMD] = c.sum_c, c.sum_d
    kc[_SIGNC:_SIGNC + 4] = c.sign_c
    kc[_SIGND:_SIGND + 4] = c.sign_d
    kc[_F], kc[_AMAX], kc[_BAND], kc[_TS], kc[_T] = c.F, c.amax, c.band, c.Ts, c.T
    kc[_SCHED] = c.schedule
    for i in range(4):
        kc[_FLAP + 4 * i:_FLAP + 4 * i + 4] = c.flap[i]
    kc[_SINCOS] = 1.0 if c.lift.law == 'sincos' else 0.0
    lw = c.law
    kc[_LR], kc[_KR], kc[_ETAR] = lw.lambda_roll, lw.k_roll, lw.eta_roll
    kc[_LP], kc[_KP], kc[_ETAP] = lw.lambda_pitch, lw.k_pitch, lw.eta_pitch
    kc[_BOUND], kc[_PSHARE] = lw.boundary, lw.pitch_share
    kc[_LEAD] = lw.servo_lead * c.Ts / c.T  # as the reference: (lead Ts) / T
    kc[_LPON] = 1.0 if lw.demand_lowpass > 0.0 else 0.0
    kc[_LPA] = 1.0 / (1.0 + lw.demand_lowpass * c.T)  # as the reference computes it
    mode = c.params.mode
    kc[_MODE] = (MODE_OFF if mode is ControlMode.OFF else
                 MODE_ROLL_ONLY if mode is ControlMode.ROLL_ONLY else MODE_BOTH)
    return kc


@njit
def _eso_update(cs, kc, s, k, rate_m, restoring, fin_moment, inertia):
    """``EsoAxis.update`` on cs[s:s+3] (rate, d, d_rate) with constants kc[k:k+6]."""
    rate = cs[s]
    d = cs[s + 1]
    d_rate = cs[s + 2]
    damping = kc[k]
    l1 = kc[k + 1]
    l2 = kc[k + 2]
    l3 = kc[k + 3]
    T = kc[k + 4]
    e = rate_m - rate
    acc = (damping * rate + restoring + fin_moment + d) / inertia
    cs[s] = rate + T * (acc + l1 * e)
    cs[s + 1] = d + T * (d_rate + inertia * l2 * e)
    if kc[k + 5] == 2.0:
        cs[s + 2] = d_rate + T * inertia * l3 * e
    return cs[s + 1]


@njit
def _highpass(cs, kc, i, x):
    """``_HighPass.__call__`` of filter i."""
    if kc[_HPON + i] == 0.0:
        return x
    y = kc[_HPA + i] * (cs[_HPY + i] + x - cs[_HPX + i])
    cs[_HPY + i] = y
    cs[_HPX + i] = x
    return y


@njit
def _sat(x):
    return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)


@njit
def step(cs, kc, out, phi, theta, p, q, r, a0, a1, a2, a3, w0, w1, w2, w3):
    """One control period (``ObserverSmcController.step``): the measured attitude phi,
    theta, rates p, q, r, fin angles a0..a3 and fin rates w0..w3 (for omegadot). Writes
    ``out``; returns 0, or 1 (state unchanged) if phi, theta, p, q or an angle is not
    finite (the reference raises ``ControllerInputError`` there)."""
    al = np.empty(4)
    al[0] = a0
    al[1] = a1
    al[2] = a2
    al[3] = a3
    inf = math.inf
    if not (-inf < phi < inf and -inf < theta < inf and -inf < p < inf and -inf < q < inf
            and -inf < a0 < inf and -inf < a1 < inf and -inf < a2 < inf and -inf < a3 < inf):
        return 1
    if cs[_STARTED] == 0.0:
        cs[_ESO_R] = p
        cs[_ESO_R + 1] = 0.0
        cs[_ESO_R + 2] = 0.0
        cs[_ESO_P] = q
        cs[_ESO_P + 1] = 0.0
        cs[_ESO_P + 2] = 0.0
        cs[_CF] = phi
        cs[_CF + 1] = theta
        cs[_HPX] = phi
        cs[_HPX + 1] = theta
        cs[_HPX + 2] = 0.0
        cs[_HPX + 3] = 0.0
        for i in range(4):
            cs[_HPY + i] = 0.0
            cs[_REF + i] = al[i]
            cs[_ADES + i] = al[i]
        cs[_STARTED] = 1.0
    T_cf = kc[_CFT]
    # 0. the attitude: complementary filters
    sph = math.sin(phi)
    cph = math.cos(phi)
    tth = math.tan(theta)
    a = kc[_CFA]
    x = a * (cs[_CF] + T_cf * (p + tth * (q * sph + r * cph))) + (1.0 - a) * phi
    cs[_CF] = x
    phi = x
    a = kc[_CFA + 1]
    x = a * (cs[_CF + 1] + T_cf * (q * cph - r * sph)) + (1.0 - a) * theta
    cs[_CF + 1] = x
    theta = x
    # 1. the fins' moments and the observer
    sincos = kc[_SINCOS] != 0.0
    k_fin = 0.0
    m_fin = 0.0
    for i in range(4):
        fi = math.sin(al[i]) * math.cos(al[i]) if sincos else al[i]
        k_fin += kc[_C + i] * fi
    for i in range(4):
        fi = math.sin(al[i]) * math.cos(al[i]) if sincos else al[i]
        m_fin += kc[_D + i] * fi
    Ts = kc[_TS]
    for i in range(4):
        w_i = (cs[_REF + i] - al[i]) / Ts
        wd_i = (cs[_RRATE + i] - w_i) / Ts
        ka1 = kc[_FLAP + 4 * i]
        ka2 = kc[_FLAP + 4 * i + 1]
        ma1 = kc[_FLAP + 4 * i + 2]
        ma2 = kc[_FLAP + 4 * i + 3]
        ca = math.cos(al[i])
        k_fin += (ka1 * w_i * abs(w_i) + ka2 * wd_i) * ca
        m_fin += (ma1 * w_i * abs(w_i) + ma2 * wd_i) * ca
    cth = math.cos(theta)
    zgw = kc[_ZGW]
    I_r = kc[_IR]
    I_p = kc[_IP]
    d_k = _eso_update(cs, kc, _ESO_R, _ER, p, -zgw * cth * math.sin(phi), k_fin, I_r)
    d_m = _eso_update(cs, kc, _ESO_P, _EP, q, -zgw * math.sin(theta), m_fin, I_p)
    # 2. the wave band only
    phi_h = _highpass(cs, kc, 0, phi)
    theta_h = _highpass(cs, kc, 1, theta)
    d_kh = _highpass(cs, kc, 2, d_k)
    d_mh = _highpass(cs, kc, 3, d_m)
    # 3. sliding surfaces and demanded moments
    p_f = cs[_ESO_R]
    q_f = cs[_ESO_P]
    lr = kc[_LR]
    lp = kc[_LP]
    bound = kc[_BOUND]
    s1 = p_f + lr * phi_h
    s2 = q_f + lp * theta_h
    k_des = -d_kh - I_r * (lr * p_f + kc[_KR] * s1 + kc[_ETAR] * _sat(s1 / bound))
    m_des = -d_mh - I_p * (lp * q_f + kc[_KP] * s2 + kc[_ETAP] * _sat(s2 / bound))
    k_des *= kc[_SCHED]
    m_des *= kc[_SCHED]
    if kc[_LPON] > 0.5:  # the demand low-pass, as the reference (two first-order stages)
        a = kc[_LPA]
        cs[_LPS] = a * cs[_LPS] + (1.0 - a) * k_des
        cs[_LPS + 1] = a * cs[_LPS + 1] + (1.0 - a) * cs[_LPS]
        cs[_LPS + 2] = a * cs[_LPS + 2] + (1.0 - a) * m_des
        cs[_LPS + 3] = a * cs[_LPS + 3] + (1.0 - a) * cs[_LPS + 2]
        k_des = cs[_LPS + 1]
        m_des = cs[_LPS + 3]
    mode = kc[_MODE]
    if mode == MODE_OFF:
        k_des = 0.0
        m_des = 0.0
    elif mode == MODE_ROLL_ONLY:
        m_des = 0.0
    # 4. allocation, roll first
    F = kc[_F]
    sum_c = kc[_SUMC]
    sum_d = kc[_SUMD]
    a_roll = k_des / sum_c
    saturated = False
    if abs(a_roll) > F:
        a_roll = math.copysign(F, a_roll)
        saturated = True
    b_pitch = m_des / sum_d
    room = F - abs(a_roll)  # min(F - |a|, share F): the first unless the second is smaller
    share = kc[_PSHARE] * F
    if share < room:
        room = share
    if abs(b_pitch) > room:
        b_pitch = math.copysign(room, b_pitch)
        saturated = True
    k_alloc = a_roll * sum_c
    m_alloc = b_pitch * sum_d
    ades = np.empty(4)
    for i in range(4):
        f = a_roll * kc[_SIGNC + i] + b_pitch * kc[_SIGND + i]
        ades[i] = 0.5 * math.asin(2.0 * f) if sincos else f
    if mode == MODE_OFF:
        for i in range(4):
            ades[i] = 0.0
    # 5. the servo reference
    lead = kc[_LEAD]
    band = kc[_BAND]
    amax = kc[_AMAX]
    T = kc[_T]
    for i in range(4):
        ref = ades[i] + lead * (ades[i] - cs[_ADES + i])
        lo = -amax  # max(-amax, al - band)
        v = al[i] - band
        if v > lo:
            lo = v
        hi = amax  # min(amax, al + band)
        v = al[i] + band
        if v < hi:
            hi = v
        ref = lo if ref < lo else (hi if ref > hi else ref)
        if abs(cs[_REF + i] - al[i]) > 1.5 * band:
            cs[_REF + i] = al[i]
        c = (ref - cs[_REF + i]) / T
        out[i] = c
        cs[_RRATE + i] = c
        cs[_REF + i] = ref
        cs[_ADES + i] = ades[i]
    out[4] = (out[0] - w0) / T
    out[5] = (out[1] - w1) / T
    out[6] = (out[2] - w2) / T
    out[7] = (out[3] - w3) / T
    out[8] = s1
    out[9] = s2
    out[10] = d_k
    out[11] = d_m
    out[12] = k_alloc
    out[13] = m_alloc
    out[14] = 1.0 if saturated else 0.0
    return 0
