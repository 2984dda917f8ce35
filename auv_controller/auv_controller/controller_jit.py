"""Compiled controller step: ``IntegratedController.step`` and its two ``AdaptiveNeuron``s in numba.

A line-for-line port of the plain-Python-float reference (``controller.py``, ``neuron.py``)
onto arrays, with the same floating-point operations in the same order and libm's
``exp``, ``pow``, ``sin``, ``cos``: bit-identical to the reference
(``tests/unit/test_compiled_cores.py``). The input checks that raise (missing coupled inputs,
``alpha`` without ``omega``) and the error messages stay in Python; the non-finite check
is here (status 1, state unchanged) so that a compiled caller gets it too.

Arrays:

- ``cs`` (21,) state: per neuron (1 at 0, 2 at 8) eps, w1, w2, w3, e(k-1), e(k-2),
  started, clamped; then the internal [49] pair model w_1, w_2, a_1, a_2 (16..19); 20 spare;
- ``kc`` (K_LEN,) constants (``pack_constants``);
- ``out`` (12,): omega_cmd pair rates w1n, w2n, omegadot wd1, wd2, s1, s2, eps1, eps2,
  M_roll_des, M_pitch_des, cos_floored (1/0), eps_clamped (1/0).
"""
from __future__ import annotations

import math

import numpy as np

from auv_core.jit import njit

__all__ = ['K_LEN', 'N_STATE', 'pack_constants', 'init_state', 'step']

N_STATE = 21
# constants
_KPU, _KRU, _MQU, _ZGW = 0, 1, 2, 3
_COUPLED = 4
_CG = 5  # kv_u, kvdot, krdot, kr_extra, mw_u, mwdot, exact (7)
_IR, _IP, _A1, _A2, _I4LF, _I4LF2 = 12, 13, 14, 15, 16, 17
_MODE, _FF, _ADAPT, _T, _FLOOR = 18, 19, 20, 21, 22
_G = 23  # C_roll, eps1, alpha1, beta1, k1, C_pitch, eps2, alpha2, beta2, k2 (10)
_N1 = 33  # neuron: eps0, eps_min, eps_max, k_prime, eta, w0 (3) = 8
_N2 = 41
K_LEN = 49
MODE_OFF, MODE_ROLL_ONLY, MODE_INTEGRATED = 0, 1, 2


def pack_constants(c) -> np.ndarray:
    """The ``kc`` array of an ``IntegratedController`` ``c`` (its precomputed attributes)."""
    kc = np.zeros(K_LEN)
    kc[_KPU], kc[_KRU], kc[_MQU], kc[_ZGW] = c._Kp_u, c._Kr_u, c._Mq_u, c._zGW
    kc[_COUPLED] = 1.0 if c._coupled else 0.0
    kc[_CG:_CG + 7] = [float(x) for x in c._cg]
    kc[_IR], kc[_IP], kc[_A1], kc[_A2] = c._I_roll, c._I_pitch, c._a1, c._a2
    kc[_I4LF], kc[_I4LF2] = c._inv_4lf, c._inv_4Lf
    kc[_MODE] = {'OFF': MODE_OFF, 'ROLL_ONLY': MODE_ROLL_ONLY, 'INTEGRATED': MODE_INTEGRATED}[c._mode.name]
    kc[_FF] = 1.0 if c._feedforward else 0.0
    kc[_ADAPT] = 1.0 if c._adapt else 0.0
    kc[_T], kc[_FLOOR] = c._T, c._cos_floor
    kc[_G:_G + 10] = c._gains
    for base, nr in ((_N1, c._neuron1), (_N2, c._neuron2)):
        kc[base:base + 8] = (nr._eps0, nr._eps_min, nr._eps_max, nr._k_prime, nr._eta, *nr._w0)
    return kc


def init_state(kc: np.ndarray, cs: np.ndarray) -> None:
    """``IntegratedController.reset`` / ``AdaptiveNeuron.reset`` on the state array."""
    cs[:] = 0.0
    for base, kb in ((0, _N1), (8, _N2)):
        cs[base] = min(max(kc[kb], kc[kb + 1]), kc[kb + 2])
        cs[base + 1:base + 4] = kc[kb + 5:kb + 8]


@njit
def _neuron_update(cs, b, kc, kb, s):
    """``AdaptiveNeuron.update`` on cs[b:b+8] with constants kc[kb:kb+8]."""
    if s - s != 0.0:
        return cs[b]
    e = -s
    if cs[b + 6] != 0.0:
        e1 = cs[b + 4]
        e2 = cs[b + 5]
    else:
        e1 = e2 = e
        cs[b + 6] = 1.0
    x1 = e
    x2 = e - e1
    x3 = e - 2.0 * e1 + e2
    g = kc[kb + 4] * e * s
    w1 = cs[b + 1] + g * x1
    w2 = cs[b + 2] + g * x2
    w3 = cs[b + 3] + g * x3
    cs[b + 1] = w1
    cs[b + 2] = w2
    cs[b + 3] = w3
    norm = abs(w1) + abs(w2) + abs(w3)
    eps = cs[b]
    if 0.0 < norm < math.inf:
        eps += kc[kb + 3] * (w1 * x1 + w2 * x2 + w3 * x3) / norm
    elif norm != 0.0:
        cs[b + 1] = kc[kb + 5]
        cs[b + 2] = kc[kb + 6]
        cs[b + 3] = kc[kb + 7]
    if eps < kc[kb + 1]:
        eps = kc[kb + 1]
        cs[b + 7] = 1.0
    elif eps > kc[kb + 2]:
        eps = kc[kb + 2]
        cs[b + 7] = 1.0
    else:
        cs[b + 7] = 0.0
    cs[b] = eps
    cs[b + 5] = e1
    cs[b + 4] = e
    return eps


@njit
def step(cs, kc, out, t, phi, theta, p, q, r, measured, f1, f2, f3, f4, g1, g2, g3, g4,
         mwx, mwy, v, w, vdot, wdot, rdot):
    """``IntegratedController.step`` after its Python-side checks. ``measured`` (bool): the
    fin state f (angles), g (rates) is given; else the internal [49] model is used. mwx,
    mwy: the wave K, M already selected (0 unless FEEDFORWARD and given). v .. rdot are read
    only with coupled model terms. Returns 0, or 1 if an input is not finite (nothing
    changed)."""
    if measured:
        aa1 = 0.5 * (f1 + f3)
        aa2 = 0.5 * (f2 + f4)
        wa1 = 0.5 * (g1 + g3)
        wa2 = 0.5 * (g2 + g4)
    else:
        wa1 = cs[16]
        wa2 = cs[17]
        aa1 = cs[18]
        aa2 = cs[19]
    chk = t + phi + theta + p + q + r + aa1 + aa2 + wa1 + wa2 + mwx + mwy
    coupled = kc[_COUPLED] != 0.0
    if coupled:
        chk += v + w + vdot + wdot + rdot
    if chk - chk != 0.0:
        return 1
    mode = int(kc[_MODE])
    T = kc[_T]
    c_roll = kc[_G]
    eps1_0 = kc[_G + 1]
    alpha1 = kc[_G + 2]
    beta1 = kc[_G + 3]
    k1 = kc[_G + 4]
    c_pitch = kc[_G + 5]
    eps2_0 = kc[_G + 6]
    alpha2 = kc[_G + 7]
    beta2 = kc[_G + 8]
    k2 = kc[_G + 9]
    s1 = -p - c_roll * phi
    s2 = -q - c_pitch * theta
    if mode == MODE_OFF:
        cs[16] = 0.0
        cs[17] = 0.0
        cs[18] = aa1 + wa1 * T
        cs[19] = aa2 + wa2 * T
        out[0] = 0.0
        out[1] = 0.0
        out[2] = -wa1 / T
        out[3] = -wa2 / T
        out[4] = s1
        out[5] = s2
        out[6] = cs[0]
        out[7] = cs[8]
        out[8] = 0.0
        out[9] = 0.0
        out[10] = 0.0
        out[11] = 0.0
        return 0
    adapt = kc[_ADAPT] != 0.0
    eps_clamped = False
    if adapt:
        eps1 = _neuron_update(cs, 0, kc, _N1, s1)
        eps_clamped = cs[7] != 0.0
    else:
        eps1 = eps1_0
    if t > 0.0:
        fade1 = math.exp(-alpha1 * t)
    else:
        fade1 = 1.0
    if s1 != 0.0:
        phidd = eps1 * fade1 * math.copysign(abs(s1) ** beta1, s1) + k1 * s1 - c_roll * p
    else:
        phidd = -c_roll * p
    known = kc[_KPU] * p + kc[_KRU] * r
    restoring = math.sin(phi)
    mw_u = 0.0
    mwdot = 0.0
    if coupled:
        kv_u = kc[_CG]
        kvdot = kc[_CG + 1]
        krdot = kc[_CG + 2]
        kr_extra = kc[_CG + 3]
        mw_u = kc[_CG + 4]
        mwdot = kc[_CG + 5]
        known += kv_u * v + kvdot * vdot + krdot * rdot + kr_extra * r
        if kc[_CG + 6] != 0.0:
            restoring *= math.cos(theta)
    m_roll = kc[_IR] * phidd - known + kc[_ZGW] * restoring - mwx
    if mode == MODE_INTEGRATED:
        if adapt:
            eps2 = _neuron_update(cs, 8, kc, _N2, s2)
            eps_clamped = eps_clamped or cs[15] != 0.0
        else:
            eps2 = eps2_0
        fade2 = math.exp(-alpha2 * t) if t > 0.0 else 1.0
        if s2 != 0.0:
            thdd = eps2 * fade2 * math.copysign(abs(s2) ** beta2, s2) + k2 * s2 - c_pitch * q
        else:
            thdd = -c_pitch * q
        known = kc[_MQU] * q
        if coupled:
            known += mw_u * w + mwdot * wdot
        m_pitch = kc[_IP] * thdd - known + kc[_ZGW] * math.sin(theta) - mwy
    else:
        eps2 = cs[8]
        m_pitch = 0.0
        aa1 = aa2 = 0.5 * (aa1 + aa2)
        wa1 = wa2 = 0.5 * (wa1 + wa2)
    fr = m_roll * kc[_I4LF]
    fp = m_pitch * kc[_I4LF2]
    F1 = fr + fp
    F2 = fr - fp
    a1 = kc[_A1]
    a2 = kc[_A2]
    floor = kc[_FLOOR]
    floored = False
    c1 = math.cos(aa1)
    if abs(c1) < floor:
        c1 = math.copysign(floor, c1)
        floored = True
    c2 = math.cos(aa2)
    if abs(c2) < floor:
        c2 = math.copysign(floor, c2)
        floored = True
    wd1 = (F1 / c1 - a1 * wa1 * abs(wa1)) / a2
    wd2 = (F2 / c2 - a1 * wa2 * abs(wa2)) / a2
    w1n = wa1 + wd1 * T
    w2n = wa2 + wd2 * T
    cs[16] = w1n
    cs[17] = w2n
    cs[18] = aa1 + wa1 * T
    cs[19] = aa2 + wa2 * T
    out[0] = w1n
    out[1] = w2n
    out[2] = wd1
    out[3] = wd2
    out[4] = s1
    out[5] = s2
    out[6] = eps1
    out[7] = eps2
    out[8] = m_roll
    out[9] = m_pitch
    out[10] = 1.0 if floored else 0.0
    out[11] = 1.0 if eps_clamped else 0.0
    return 0
