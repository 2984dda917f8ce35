"""Compiled plant step: ``Plant.step`` (RK4 of [2]-[3] with the fins and the actuator) in numba.

A line-for-line port of the plain-Python-float hot path of ``auv_plant.model.Plant``
(``step``, ``_rk4``, ``_limited_near_stop``, ``_split_substep``, ``_clamp_fins``) onto
arrays, with the same floating-point operations in the same order and the same libm
``sin``/``cos``/``sqrt``: it is bit-identical to that reference
(``tests/unit/test_compiled_cores.py`` checks it on random and physical inputs, IDEAL and
LIMITED and SERVO, one and several sub-steps). ``actuator.limited_substep`` and the servo's
exact motion ``fin_actuator.servo_advance`` / ``servo_ramp_advance`` are compiled as they
stand (the same source, so the same operations in the same order); ``_servo_substep`` is
``FinServo.command_rate`` / ``FinServo.advance`` and the servo branch of ``Plant.step``
written out on the arrays.

Arrays (built by ``Plant`` from its parameters):

- ``s`` (S_LEN,) state: n e d phi theta psi v w p q r (11), alpha (4), omega (4), then the
  servo's reference (4), reference rate (4) and ramp time left (1) (SERVO mode; zero and
  unused otherwise; in SERVO mode alpha and omega are the servo's own angle and rate);
- ``aux`` (13,): t, mean acceleration (6), mean fin wrench (6) of the last step;
- ``kc`` (K_LEN,) constants: the 28 of ``Plant._k``, the inverse mass matrices a^-1 (9) and
  c^-1 (4), per fin s a1, s a2, s lift, y, -x (20), then h, angle_max, rate_max,
  accel_max, alpha_safe, lift_on, mirror, limited, servo, time_constant.
"""
from __future__ import annotations

import math

import numpy as np

from auv_core.actuator import limited_substep as _limited_substep_py
from .fin_actuator import _V_MAX
from .fin_actuator import servo_advance as _servo_advance_py
from .fin_actuator import servo_ramp_advance as _servo_ramp_advance_py
from auv_core.jit import njit

__all__ = ['K_LEN', 'S_LEN', 'pack_constants', 'step', 'limited_substep', 'servo_advance',
           'servo_ramp_advance']

_K0 = 0  # the 28 hot-path constants
_AI = 28  # a^-1, row major (9)
_CI = 37  # c^-1, row major (4)
_FIN = 41  # 4 x 5
_H = 61
_AMAX = 62
_WMAX = 63
_ACCMAX = 64
_SAFE = 65
_LIFT = 66
_MIRROR = 67
_LIMITED = 68
_SERVO = 69
_TAU = 70
K_LEN = 71

# the state array: body (11), alpha (4), omega (4), servo reference, its rate, ramp time left
_REF = 19
_RRATE = 23
_RLEFT = 27
S_LEN = 28

limited_substep = njit(_limited_substep_py)
servo_advance = njit(_servo_advance_py)
servo_ramp_advance = njit(_servo_ramp_advance_py)


def pack_constants(k, ai, ci, fin, h, amax, wmax, accmax, alpha_safe, lift_on, mirror, limited,
                   servo=False, time_constant=0.0):
    """The ``kc`` array from ``Plant``'s precomputed constants (``servo``: the SERVO mode,
    with the servo lag ``time_constant``)."""
    kc = np.zeros(K_LEN)
    kc[_K0:_K0 + 28] = k
    kc[_AI:_AI + 9] = np.asarray(ai, dtype=np.float64).reshape(-1)
    kc[_CI:_CI + 4] = np.asarray(ci, dtype=np.float64).reshape(-1)
    kc[_FIN:_FIN + 20] = np.asarray(fin, dtype=np.float64).reshape(-1)
    kc[_H], kc[_AMAX], kc[_WMAX], kc[_ACCMAX], kc[_SAFE] = h, amax, wmax, accmax, alpha_safe
    kc[_LIFT] = 1.0 if lift_on else 0.0
    kc[_MIRROR] = 1.0 if mirror else 0.0
    kc[_LIMITED] = 1.0 if limited else 0.0
    kc[_SERVO] = 1.0 if servo else 0.0
    kc[_TAU] = time_constant
    return kc


@njit
def _rk4(s, kc, h, u_0, u_1, u_2, u_3, cv, cp, cr, cw, cq):
    """``Plant._rk4``: one RK4 step of length h with fin accelerations u_i held; updates
    ``s`` in place; returns the RK4-weighted mean fin Z, K, M."""
    sin = math.sin
    cos = math.cos
    u0 = kc[0]
    p00 = kc[1]
    p01 = kc[2]
    p02 = kc[3]
    p10 = kc[4]
    p11 = kc[5]
    p12 = kc[6]
    p20 = kc[7]
    p21 = kc[8]
    p22 = kc[9]
    q00 = kc[10]
    q01 = kc[11]
    q10 = kc[12]
    q11 = kc[13]
    gv = kc[14]
    gp = kc[15]
    gr = kc[16]
    kv = kc[17]
    kp = kc[18]
    kr = kc[19]
    hw = kc[20]
    hq = kc[21]
    sw = kc[22]
    sq = kc[23]
    zw_ = kc[24]
    zq_ = kc[25]
    mw_ = kc[26]
    mq_ = kc[27]
    hh = 0.5 * h
    z1 = z2 = z3 = z4 = k1 = k2 = k3 = k4 = m1 = m2 = m3 = m4 = 0.0
    lift_on = kc[_LIFT] != 0.0
    h6 = h / 6.0
    mirror = kc[_MIRROR] != 0.0
    twin0 = mirror and s[11] == s[13] and s[15] == s[17] and u_0 == u_2
    twin1 = mirror and s[12] == s[14] and s[16] == s[18] and u_1 == u_3
    for i in range(4):
        if i >= 2 and (twin1 if i == 3 else twin0):
            s[11 + i] = s[11 + i - 2]
            s[15 + i] = s[15 + i - 2]
            continue
        fb = _FIN + 5 * i
        sa1 = kc[fb]
        sa2 = kc[fb + 1]
        slift = kc[fb + 2]
        yi = kc[fb + 3]
        mxi = kc[fb + 4]
        if i == 0:
            ui = u_0
        elif i == 1:
            ui = u_1
        elif i == 2:
            ui = u_2
        else:
            ui = u_3
        a0 = s[11 + i]
        wf0 = s[15 + i]
        wf2 = wf0 + hh * ui
        wf4 = wf0 + h * ui
        a2 = a0 + hh * wf0
        a3 = a0 + hh * wf2
        a4 = a0 + h * wf2
        g1 = sa2 * ui
        f1 = sa1 * wf0 * abs(wf0) + g1
        f2 = sa1 * wf2 * abs(wf2) + g1
        f4 = sa1 * wf4 * abs(wf4) + g1
        if lift_on:
            f1 += slift * sin(a0)
            fz1 = f1 * cos(a0)
            fz2 = (f2 + slift * sin(a2)) * cos(a2)
            fz3 = (f2 + slift * sin(a3)) * cos(a3)
            fz4 = (f4 + slift * sin(a4)) * cos(a4)
        else:
            fz1 = f1 * cos(a0)
            fz2 = f2 * cos(a2)
            fz3 = f2 * cos(a3)
            fz4 = f4 * cos(a4)
        if i < 2 and (twin1 if i == 1 else twin0):
            yi += yi
            mxi += mxi
        else:
            z1 += fz1
            z2 += fz2
            z3 += fz3
            z4 += fz4
        k1 += yi * fz1
        k2 += yi * fz2
        k3 += yi * fz3
        k4 += yi * fz4
        m1 += mxi * fz1
        m2 += mxi * fz2
        m3 += mxi * fz3
        m4 += mxi * fz4
        s[11 + i] = a0 + h6 * (wf0 + 4.0 * wf2 + wf4)
        s[15 + i] = wf4
    n0 = s[0]
    e0 = s[1]
    d0 = s[2]
    ph0 = s[3]
    th0 = s[4]
    ps0 = s[5]
    v0 = s[6]
    w0 = s[7]
    p0 = s[8]
    q0 = s[9]
    r0 = s[10]
    # stage 1
    sph = sin(ph0)
    cph = cos(ph0)
    sth = sin(th0)
    cth = cos(th0)
    sps = sin(ps0)
    cps = cos(ps0)
    ctsp = cth * sph
    ctcp = cth * cph
    cpsth = cps * sth
    spsth = sps * sth
    t1 = q0 * sph + r0 * cph
    cu = cth * u0
    dn1 = cps * cu + (cpsth * sph - sps * cph) * v0 + (sps * sph + cpsth * cph) * w0
    de1 = sps * cu + (cps * cph + spsth * sph) * v0 + (spsth * cph - cps * sph) * w0
    dd1 = ctsp * v0 + ctcp * w0 - sth * u0
    dps1 = t1 / cth
    dph1 = p0 + dps1 * sth
    dth1 = q0 * cph - r0 * sph
    dv1 = p00 * v0 + p01 * p0 + p02 * r0 + cv + gv * ctsp + kv * k1
    dp1 = p10 * v0 + p11 * p0 + p12 * r0 + cp + gp * ctsp + kp * k1
    dr1 = p20 * v0 + p21 * p0 + p22 * r0 + cr + gr * ctsp + kr * k1
    dw1 = q00 * w0 + q01 * q0 + cw + hw * ctcp + sw * sth + zw_ * z1 + mw_ * m1
    dq1 = q10 * w0 + q11 * q0 + cq + hq * ctcp + sq * sth + zq_ * z1 + mq_ * m1
    # stage 2
    ph = ph0 + hh * dph1
    th = th0 + hh * dth1
    ps = ps0 + hh * dps1
    v = v0 + hh * dv1
    w = w0 + hh * dw1
    p = p0 + hh * dp1
    q = q0 + hh * dq1
    r = r0 + hh * dr1
    sph = sin(ph)
    cph = cos(ph)
    sth = sin(th)
    cth = cos(th)
    sps = sin(ps)
    cps = cos(ps)
    ctsp = cth * sph
    ctcp = cth * cph
    cpsth = cps * sth
    spsth = sps * sth
    t1 = q * sph + r * cph
    cu = cth * u0
    dn2 = cps * cu + (cpsth * sph - sps * cph) * v + (sps * sph + cpsth * cph) * w
    de2 = sps * cu + (cps * cph + spsth * sph) * v + (spsth * cph - cps * sph) * w
    dd2 = ctsp * v + ctcp * w - sth * u0
    dps2 = t1 / cth
    dph2 = p + dps2 * sth
    dth2 = q * cph - r * sph
    dv2 = p00 * v + p01 * p + p02 * r + cv + gv * ctsp + kv * k2
    dp2 = p10 * v + p11 * p + p12 * r + cp + gp * ctsp + kp * k2
    dr2 = p20 * v + p21 * p + p22 * r + cr + gr * ctsp + kr * k2
    dw2 = q00 * w + q01 * q + cw + hw * ctcp + sw * sth + zw_ * z2 + mw_ * m2
    dq2 = q10 * w + q11 * q + cq + hq * ctcp + sq * sth + zq_ * z2 + mq_ * m2
    # stage 3
    ph = ph0 + hh * dph2
    th = th0 + hh * dth2
    ps = ps0 + hh * dps2
    v = v0 + hh * dv2
    w = w0 + hh * dw2
    p = p0 + hh * dp2
    q = q0 + hh * dq2
    r = r0 + hh * dr2
    sph = sin(ph)
    cph = cos(ph)
    sth = sin(th)
    cth = cos(th)
    sps = sin(ps)
    cps = cos(ps)
    ctsp = cth * sph
    ctcp = cth * cph
    cpsth = cps * sth
    spsth = sps * sth
    t1 = q * sph + r * cph
    cu = cth * u0
    dn3 = cps * cu + (cpsth * sph - sps * cph) * v + (sps * sph + cpsth * cph) * w
    de3 = sps * cu + (cps * cph + spsth * sph) * v + (spsth * cph - cps * sph) * w
    dd3 = ctsp * v + ctcp * w - sth * u0
    dps3 = t1 / cth
    dph3 = p + dps3 * sth
    dth3 = q * cph - r * sph
    dv3 = p00 * v + p01 * p + p02 * r + cv + gv * ctsp + kv * k3
    dp3 = p10 * v + p11 * p + p12 * r + cp + gp * ctsp + kp * k3
    dr3 = p20 * v + p21 * p + p22 * r + cr + gr * ctsp + kr * k3
    dw3 = q00 * w + q01 * q + cw + hw * ctcp + sw * sth + zw_ * z3 + mw_ * m3
    dq3 = q10 * w + q11 * q + cq + hq * ctcp + sq * sth + zq_ * z3 + mq_ * m3
    # stage 4
    ph = ph0 + h * dph3
    th = th0 + h * dth3
    ps = ps0 + h * dps3
    v = v0 + h * dv3
    w = w0 + h * dw3
    p = p0 + h * dp3
    q = q0 + h * dq3
    r = r0 + h * dr3
    sph = sin(ph)
    cph = cos(ph)
    sth = sin(th)
    cth = cos(th)
    sps = sin(ps)
    cps = cos(ps)
    ctsp = cth * sph
    ctcp = cth * cph
    cpsth = cps * sth
    spsth = sps * sth
    t1 = q * sph + r * cph
    cu = cth * u0
    dn4 = cps * cu + (cpsth * sph - sps * cph) * v + (sps * sph + cpsth * cph) * w
    de4 = sps * cu + (cps * cph + spsth * sph) * v + (spsth * cph - cps * sph) * w
    dd4 = ctsp * v + ctcp * w - sth * u0
    dps4 = t1 / cth
    dph4 = p + dps4 * sth
    dth4 = q * cph - r * sph
    dv4 = p00 * v + p01 * p + p02 * r + cv + gv * ctsp + kv * k4
    dp4 = p10 * v + p11 * p + p12 * r + cp + gp * ctsp + kp * k4
    dr4 = p20 * v + p21 * p + p22 * r + cr + gr * ctsp + kr * k4
    dw4 = q00 * w + q01 * q + cw + hw * ctcp + sw * sth + zw_ * z4 + mw_ * m4
    dq4 = q10 * w + q11 * q + cq + hq * ctcp + sq * sth + zq_ * z4 + mq_ * m4
    s[0] = n0 + h6 * (dn1 + 2.0 * (dn2 + dn3) + dn4)
    s[1] = e0 + h6 * (de1 + 2.0 * (de2 + de3) + de4)
    s[2] = d0 + h6 * (dd1 + 2.0 * (dd2 + dd3) + dd4)
    s[3] = ph0 + h6 * (dph1 + 2.0 * (dph2 + dph3) + dph4)
    s[4] = th0 + h6 * (dth1 + 2.0 * (dth2 + dth3) + dth4)
    s[5] = ps0 + h6 * (dps1 + 2.0 * (dps2 + dps3) + dps4)
    s[6] = v0 + h6 * (dv1 + 2.0 * (dv2 + dv3) + dv4)
    s[7] = w0 + h6 * (dw1 + 2.0 * (dw2 + dw3) + dw4)
    s[8] = p0 + h6 * (dp1 + 2.0 * (dp2 + dp3) + dp4)
    s[9] = q0 + h6 * (dq1 + 2.0 * (dq2 + dq3) + dq4)
    s[10] = r0 + h6 * (dr1 + 2.0 * (dr2 + dr3) + dr4)
    return ((z1 + 2.0 * (z2 + z3) + z4) / 6.0, (k1 + 2.0 * (k2 + k3) + k4) / 6.0,
            (m1 + 2.0 * (m2 + m3) + m4) / 6.0)


@njit
def _clamp_fins(s, amax):
    for i in range(4):
        if s[11 + i] >= amax:
            s[11 + i] = amax
            if s[15 + i] > 0.0:
                s[15 + i] = 0.0
        elif s[11 + i] <= -amax:
            s[11 + i] = -amax
            if s[15 + i] < 0.0:
                s[15 + i] = 0.0


@njit
def _split_substep(s, kc, h, pu, ptau, cv, cp, cr, cw, cq):
    """``Plant._split_substep``: RK4 over the pieces between the stop times."""
    amax = kc[_AMAX]
    # sorted distinct stop times < h, then h (as sorted({tau for tau < h}) + [h])
    cuts = np.empty(5)
    nc = 0
    for i in range(4):
        tau = ptau[i]
        if tau < h:
            seen = False
            for j in range(nc):
                if cuts[j] == tau:
                    seen = True
            if not seen:
                cuts[nc] = tau
                nc += 1
    cuts[:nc] = np.sort(cuts[:nc])
    cuts[nc] = h
    nc += 1
    t0 = 0.0
    fz_acc = 0.0
    fk_acc = 0.0
    fm_acc = 0.0
    for c in range(nc):
        t1 = cuts[c]
        dt = t1 - t0
        if dt > 0.0:
            a0 = pu[0] if t0 < ptau[0] else 0.0
            a1 = pu[1] if t0 < ptau[1] else 0.0
            a2 = pu[2] if t0 < ptau[2] else 0.0
            a3 = pu[3] if t0 < ptau[3] else 0.0
            fz, fk, fm = _rk4(s, kc, dt, a0, a1, a2, a3, cv, cp, cr, cw, cq)
            fz_acc += fz * dt
            fk_acc += fk * dt
            fm_acc += fm * dt
            for i in range(4):
                if ptau[i] == t1 and t1 < h:
                    s[11 + i] = amax if s[11 + i] > 0.0 else -amax
                    s[15 + i] = 0.0
        t0 = t1
    return fz_acc / h, fk_acc / h, fm_acc / h


@njit
def _limited_near_stop(s, kc, h, t_rem, r0, r1, r2, r3, cv, cp, cr, cw, cq):
    amax = kc[_AMAX]
    acc = kc[_ACCMAX]
    pu = np.empty(4)
    ptau = np.empty(4)
    for i in range(4):
        ref = r0 if i == 0 else (r1 if i == 1 else (r2 if i == 2 else r3))
        u, tau = limited_substep(s[11 + i], s[15 + i], ref, t_rem, h, amax, acc)
        pu[i] = u
        ptau[i] = tau
    if ptau[0] == h and ptau[1] == h and ptau[2] == h and ptau[3] == h:
        out = _rk4(s, kc, h, pu[0], pu[1], pu[2], pu[3], cv, cp, cr, cw, cq)
    else:
        out = _split_substep(s, kc, h, pu, ptau, cv, cp, cr, cw, cq)
    _clamp_fins(s, amax)
    return out


@njit
def _servo_fin(alpha, w, ref, v, d1, d2, T, wmax, amax):
    """``FinServo.advance`` for one fin over h = d1 + d2: the reference ramping at v for d1
    (the rest of the period's ramp), then held for d2; a piece of zero length is skipped.
    Returns (alpha, omega, ref) at the end."""
    if d1 > 0.0:
        if v == 0.0:
            a, w = servo_advance(alpha, ref, d1, T, wmax)
        else:
            a, w, ref = servo_ramp_advance(alpha, ref, v, d1, T, wmax, amax)
        alpha = amax if a > amax else (-amax if a < -amax else a)
    if d2 > 0.0:
        a, w = servo_advance(alpha, ref, d2, T, wmax)
        alpha = amax if a > amax else (-amax if a < -amax else a)
    return alpha, w, ref


@njit
def _servo_command_rate(s, c0, c1, c2, c3, tc):
    """``FinServo.command_rate`` (finite commands): the reference rates clipped to +-_V_MAX,
    ramping for the period tc."""
    vm = _V_MAX
    s[_RRATE] = vm if c0 > vm else (-vm if c0 < -vm else c0)
    s[_RRATE + 1] = vm if c1 > vm else (-vm if c1 < -vm else c1)
    s[_RRATE + 2] = vm if c2 > vm else (-vm if c2 < -vm else c2)
    s[_RRATE + 3] = vm if c3 > vm else (-vm if c3 < -vm else c3)
    s[_RLEFT] = tc


@njit
def _servo_substep(s, kc, h, cv, cp, cr, cw, cq):
    """The servo branch of ``Plant.step``, one sub-step: the servo's exact motion over h
    (``FinServo.advance``) gives each fin's constant acceleration for the RK4; the fin state
    is then the servo's."""
    T = kc[_TAU]
    wmax = kc[_WMAX]
    amax = kc[_AMAX]
    rl = s[_RLEFT]
    d1 = rl if rl < h else h  # min(h, ramp_left)
    d2 = h - d1
    na0, nw0, ref = _servo_fin(s[11], s[15], s[_REF], s[_RRATE], d1, d2, T, wmax, amax)
    s[_REF] = ref
    na1, nw1, ref = _servo_fin(s[12], s[16], s[_REF + 1], s[_RRATE + 1], d1, d2, T, wmax, amax)
    s[_REF + 1] = ref
    na2, nw2, ref = _servo_fin(s[13], s[17], s[_REF + 2], s[_RRATE + 2], d1, d2, T, wmax, amax)
    s[_REF + 2] = ref
    na3, nw3, ref = _servo_fin(s[14], s[18], s[_REF + 3], s[_RRATE + 3], d1, d2, T, wmax, amax)
    s[_REF + 3] = ref
    rl = rl - h
    rl = rl if rl > 0.0 else 0.0  # max(0.0, ramp_left - h)
    if rl <= 1e-9 * h:  # as FinServo.advance: the rounding residue of Tc - n h
        rl = 0.0
        s[_RRATE] = 0.0
        s[_RRATE + 1] = 0.0
        s[_RRATE + 2] = 0.0
        s[_RRATE + 3] = 0.0
    s[_RLEFT] = rl
    u_0 = (nw0 - s[15]) / h
    u_1 = (nw1 - s[16]) / h
    u_2 = (nw2 - s[17]) / h
    u_3 = (nw3 - s[18]) / h
    out = _rk4(s, kc, h, u_0, u_1, u_2, u_3, cv, cp, cr, cw, cq)
    s[11] = na0
    s[12] = na1
    s[13] = na2
    s[14] = na3
    s[15] = nw0
    s[16] = nw1
    s[17] = nw2
    s[18] = nw3
    return out


@njit
def _clip(c, lim):
    return lim if c > lim else (-lim if c < -lim else c)


@njit
def step(s, aux, kc, c0, c1, c2, c3, yw, zw, kw, mw, nw, tc, n_sub):
    """``Plant.step`` after its argument checks: one control period t_k -> t_k + tc in
    ``n_sub`` sub-steps of h (tc = n_sub h). Non-finite commands read as 0. Returns 0, or 1
    (state unchanged) if the wave wrench is not finite."""
    inf = math.inf
    if not -inf < c0 < inf:
        c0 = 0.0
    if not -inf < c1 < inf:
        c1 = 0.0
    if not -inf < c2 < inf:
        c2 = 0.0
    if not -inf < c3 < inf:
        c3 = 0.0
    if not (-inf < yw < inf and -inf < zw < inf and -inf < kw < inf
            and -inf < mw < inf and -inf < nw < inf):
        return 1
    h = kc[_H]
    ai = _AI
    ci = _CI
    cv = kc[ai] * yw + kc[ai + 1] * kw + kc[ai + 2] * nw
    cp = kc[ai + 3] * yw + kc[ai + 4] * kw + kc[ai + 5] * nw
    cr = kc[ai + 6] * yw + kc[ai + 7] * kw + kc[ai + 8] * nw
    cw = kc[ci] * zw + kc[ci + 1] * mw
    cq = kc[ci + 2] * zw + kc[ci + 3] * mw
    xo6 = s[6]
    xo7 = s[7]
    xo8 = s[8]
    xo9 = s[9]
    xo10 = s[10]
    fz_acc = 0.0
    fk_acc = 0.0
    fm_acc = 0.0
    limited = kc[_LIMITED] != 0.0
    servo = kc[_SERVO] != 0.0
    u_0 = u_1 = u_2 = u_3 = 0.0
    r0 = r1 = r2 = r3 = 0.0
    acc = kc[_ACCMAX]
    safe = kc[_SAFE]
    if servo:
        _servo_command_rate(s, c0, c1, c2, c3, tc)
    elif limited:
        wmax = kc[_WMAX]
        r0 = _clip(c0, wmax)
        r1 = _clip(c1, wmax)
        r2 = _clip(c2, wmax)
        r3 = _clip(c3, wmax)
    else:
        u_0 = (c0 - s[15]) / tc
        u_1 = (c1 - s[16]) / tc
        u_2 = (c2 - s[17]) / tc
        u_3 = (c3 - s[18]) / tc
    for j in range(n_sub):
        if servo:
            fz, fk, fm = _servo_substep(s, kc, h, cv, cp, cr, cw, cq)
        elif limited:
            t_rem = tc - j * h
            b0 = s[11]
            b1 = s[12]
            b2 = s[13]
            b3 = s[14]
            if (-safe <= b0 <= safe and -safe <= b1 <= safe and -safe <= b2 <= safe
                    and -safe <= b3 <= safe):
                u_0 = _clip((r0 - s[15]) / t_rem, acc)
                u_1 = _clip((r1 - s[16]) / t_rem, acc)
                u_2 = _clip((r2 - s[17]) / t_rem, acc)
                u_3 = _clip((r3 - s[18]) / t_rem, acc)
                fz, fk, fm = _rk4(s, kc, h, u_0, u_1, u_2, u_3, cv, cp, cr, cw, cq)
            else:
                fz, fk, fm = _limited_near_stop(s, kc, h, t_rem, r0, r1, r2, r3,
                                                cv, cp, cr, cw, cq)
        else:
            fz, fk, fm = _rk4(s, kc, h, u_0, u_1, u_2, u_3, cv, cp, cr, cw, cq)
        fz_acc += fz
        fk_acc += fk
        fm_acc += fm
    aux[0] += tc
    aux[1] = 0.0
    aux[2] = (s[6] - xo6) / tc
    aux[3] = (s[7] - xo7) / tc
    aux[4] = (s[8] - xo8) / tc
    aux[5] = (s[9] - xo9) / tc
    aux[6] = (s[10] - xo10) / tc
    aux[7] = 0.0
    aux[8] = 0.0
    aux[9] = fz_acc / n_sub
    aux[10] = fk_acc / n_sub
    aux[11] = fm_acc / n_sub
    aux[12] = 0.0
    return 0
