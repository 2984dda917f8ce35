"""Compiled (numba) kernel of the 6-DOF NPS AUV II: the same equations as ``sixdof.f``.

``pack(params)`` turns a ``SixDofParams`` into one float array (the prime coefficients, the
rigid-body data, the flags of the readings, the fins, M^-1 and the planes' share, in the
order of ``NAMES`` and ``OFFSETS``). ``deriv(x, u, k)`` is dx/dt and ``rk4(x, u, h, k, n)``
takes n RK4 steps with the input held, in place. ``tests/unit/test_sixdof.py`` checks them
against the reference ``sixdof.f`` and ``sixdof.rk4_step`` (1e-12 relative; the two are not
bit-identical, the operation order differs). The compiled path is what an engine or a plant
node would call per 1 ms step (~2 us against ~0.4 ms for ``f``).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auv_core.jit import njit

__all__ = ['NAMES', 'OFFSETS', 'deriv', 'pack', 'rk4']

NAMES = ['Xpp', 'Xqq', 'Xrr', 'Xpr', 'Xwq', 'Xvp', 'Xvr', 'Xqds', 'Xqdb2', 'Xrdr', 'Xvv', 'Xww', 'Xvdr', 'Xwds', 'Xwdb2', 'Xdsds', 'Xdrdr', 'Xqdsn', 'Xwdsn', 'Xdsdsn', 'Ypq', 'Yqr', 'Yp', 'Yr', 'Yvq', 'Ywp', 'Ywr', 'Yv', 'Yvw', 'Ydr', 'Zpp', 'Zpr', 'Zrr', 'Zq', 'Zvp', 'Zvr', 'Zw', 'Zvv', 'Zds', 'Zdb2', 'Zqn', 'Zwn', 'Zdsn', 'Kpq', 'Kqr', 'Kp', 'Kr', 'Kvq', 'Kwp', 'Kwr', 'Kv', 'Kvw', 'Kdb2', 'Kpn', 'Kprop', 'Mpp', 'Mpr', 'Mrr', 'Muq', 'Mvp', 'Mvr', 'Muw', 'Mvv', 'Mds', 'Mdb2', 'Mqn', 'Mwn', 'Mdsn', 'Npq', 'Nqr', 'Np', 'Nr', 'Nvq', 'Nwp', 'Nwr', 'Nv', 'Nvw', 'Ndr', 'Nprop', 'L', 'rho', 'mass', 'xG', 'yG', 'zG', 'Ix', 'Iy', 'Iz', 'Ixy', 'Iyz', 'Ixz', 'W', 'B', 'Cdy', 'Cdz', 'Hx', 'Bx', 'n_strips', 'Cd0', 'prop_ratio', 'Ct_coeff', 'T_actuator', 'delta_max', 'rpm_max', 'a1', 'a2', 'f_local', 'f_newton', 'f_consistent', 'f_flapping', 'f_kept']
_N = len(NAMES)
#: start index of the arrays after the scalars of NAMES
OFFSETS = {'fin_lift_area': _N, 'fin_x': _N + 4, 'fin_y': _N + 8, 'minv': _N + 12,
           'share': _N + 48, 'end': _N + 66}


def pack(params) -> NDArray[np.float64]:  # noqa: ANN001 (SixDofParams; no import cycle)
    """The constant array k of ``deriv`` / ``rk4`` for validated ``SixDofParams``."""
    from auv_plant import sixdof  # local: sixdof does not import this module at load

    flags = {'f_local': float(params.fin_model == 'local'),
             'f_newton': float(params.rigid_body == 'newton'),
             'f_consistent': float(params.crossflow == 'consistent'),
             'f_flapping': float(params.flapping), 'f_kept': float(params.planes_kept),
             'mass': params.mass,
             'n_strips': float(params.n_strips)}
    k = np.zeros(OFFSETS['end'])
    for i, name in enumerate(NAMES):
        k[i] = flags[name] if name in flags else float(getattr(params, name))
    k[OFFSETS['fin_lift_area']:OFFSETS['fin_x']] = params.fin_lift_area
    k[OFFSETS['fin_x']:OFFSETS['fin_y']] = params.fin_x
    k[OFFSETS['fin_y']:OFFSETS['minv']] = params.fin_y
    k[OFFSETS['minv']:OFFSETS['share']] = np.linalg.inv(sixdof.mass_matrix(params)).reshape(-1)
    if params.fin_model == 'local' and not params.planes_kept:
        k[OFFSETS['share']:OFFSETS['end']] = sixdof._plane_share(params).reshape(-1)
    return k


@njit
def deriv(x: NDArray[np.float64], u: NDArray[np.float64], k: NDArray[np.float64],
          out: NDArray[np.float64]) -> None:
    """dx/dt (23,) into ``out`` for state x (23,), input u (25,), constants k (``pack``)."""
    Xpp = k[0]
    Xqq = k[1]
    Xrr = k[2]
    Xpr = k[3]
    Xwq = k[4]
    Xvp = k[5]
    Xvr = k[6]
    Xqds = k[7]
    Xqdb2 = k[8]
    Xrdr = k[9]
    Xvv = k[10]
    Xww = k[11]
    Xvdr = k[12]
    Xwds = k[13]
    Xwdb2 = k[14]
    Xdsds = k[15]
    Xdrdr = k[16]
    Xqdsn = k[17]
    Xwdsn = k[18]
    Xdsdsn = k[19]
    Ypq = k[20]
    Yqr = k[21]
    Yp = k[22]
    Yr = k[23]
    Yvq = k[24]
    Ywp = k[25]
    Ywr = k[26]
    Yv = k[27]
    Yvw = k[28]
    Ydr = k[29]
    Zpp = k[30]
    Zpr = k[31]
    Zrr = k[32]
    Zq = k[33]
    Zvp = k[34]
    Zvr = k[35]
    Zw = k[36]
    Zvv = k[37]
    Zds = k[38]
    Zdb2 = k[39]
    Zqn = k[40]
    Zwn = k[41]
    Zdsn = k[42]
    Kpq = k[43]
    Kqr = k[44]
    Kp = k[45]
    Kr = k[46]
    Kvq = k[47]
    Kwp = k[48]
    Kwr = k[49]
    Kv = k[50]
    Kvw = k[51]
    Kdb2 = k[52]
    Kpn = k[53]
    Kprop = k[54]
    Mpp = k[55]
    Mpr = k[56]
    Mrr = k[57]
    Muq = k[58]
    Mvp = k[59]
    Mvr = k[60]
    Muw = k[61]
    Mvv = k[62]
    Mds = k[63]
    Mdb2 = k[64]
    Mqn = k[65]
    Mwn = k[66]
    Mdsn = k[67]
    Npq = k[68]
    Nqr = k[69]
    Np = k[70]
    Nr = k[71]
    Nvq = k[72]
    Nwp = k[73]
    Nwr = k[74]
    Nv = k[75]
    Nvw = k[76]
    Ndr = k[77]
    Nprop = k[78]
    L = k[79]
    rho = k[80]
    mass = k[81]
    xG = k[82]
    yG = k[83]
    zG = k[84]
    Ix = k[85]
    Iy = k[86]
    Iz = k[87]
    Ixy = k[88]
    Iyz = k[89]
    Ixz = k[90]
    W = k[91]
    B = k[92]
    Cdy = k[93]
    Cdz = k[94]
    Hx = k[95]
    Bx = k[96]
    n_strips = k[97]
    Cd0 = k[98]
    prop_ratio = k[99]
    Ct_coeff = k[100]
    T_actuator = k[101]
    delta_max = k[102]
    rpm_max = k[103]
    a1 = k[104]
    a2 = k[105]
    f_local = k[106]
    f_newton = k[107]
    f_consistent = k[108]
    f_flapping = k[109]
    f_kept = k[110]
    o_area = k.shape[0] - 66
    o_x = o_area + 4
    o_y = o_area + 8
    o_minv = o_area + 12
    o_share = o_area + 48
    r2 = 0.5 * rho * L ** 2
    r3 = 0.5 * rho * L ** 3
    r4 = 0.5 * rho * L ** 4
    r5 = 0.5 * rho * L ** 5
    m = mass / r3
    phi = x[3]
    theta = x[4]
    psi = x[5]
    uu = x[6]
    v = x[7]
    w = x[8]
    p = x[9]
    q = x[10]
    r = x[11]
    delta_r = x[20]
    delta_t = x[21]
    n_rpm = x[22]
    # --- hydrodynamic and rigid-body terms (sixdof._hydro)
    X = (r2 * (Xvv * v * v + Xww * w * w)
         + r3 * ((m + Xvr) * v * r + (Xwq - m) * w * q + Xvp * v * p)
         + r4 * ((m * xG / L + Xqq) * q * q + (m * xG / L + Xrr) * r * r
                 - m * yG / L * p * q + (Xpr - m * zG / L) * p * r + Xpp * p * p))
    Y = (r2 * (Yv * uu * v + Yvw * v * w)
         + r3 * (Yp * uu * p + Yr * uu * r + Yvq * v * q + Ywp * w * p + Ywr * w * r)
         + r4 * (Ypq * p * q + Yqr * q * r)
         - mass * (uu * r - w * p + xG * p * q - yG * (p * p + r * r) + zG * q * r))
    z_rb = mass * (v * p - uu * q + xG * p * r + yG * q * r - zG * (p * p + q * q))
    Z = (r2 * (Zw * w * uu + Zvv * v * v)
         + r3 * (Zq * uu * q + Zvp * v * p + Zvr * v * r)
         + r4 * (Zpp * p * p + Zpr * p * r + Zrr * r * r))
    Z += -z_rb if f_newton == 1.0 else z_rb
    K = (r3 * (Kv * uu * v + Kvw * v * w)
         + r4 * (Kp * uu * p + Kr * uu * r + Kvq * v * q + Kwp * w * p + Kwr * w * r)
         + r5 * (Kpq * p * q + Kqr * q * r)
         + (Iy - Iz) * q * r - Ixy * p * r - (r * r - q * q) * Iyz + Ixz * p * q
         - mass * (yG * (v * p - uu * q) - zG * (uu * r - w * p)))
    m_pr = (Iz - Ix) * p * r
    M = (r3 * (Muw * uu * w + Mvv * v * v)
         + r4 * (Muq * uu * q + Mvp * v * p + Mvr * v * r)
         + r5 * (Mpp * p * p + Mpr * p * r + Mrr * r * r))
    M += m_pr if f_newton == 1.0 else -m_pr
    M += (Ixy * q * r - Iyz * p * q - (p * p - r * r) * Ixz
          + mass * (xG * (v * p - uu * q) - zG * (w * q - v * r)))
    N = (r3 * (Nv * uu * v + Nvw * v * w)
         + r4 * (Np * uu * p + Nr * uu * r + Nvq * v * q + Nwp * w * p + Nwr * w * r)
         + r5 * (Npq * p * q + Nqr * q * r)
         + (Ix - Iy) * p * q + (p * p - q * q) * Ixy + Iyz * p * r - Ixz * q * r
         - mass * (xG * (uu * r - w * p) - yG * (w * q - v * r)))
    # --- planes' linear share out of the hull derivatives ('local')
    if f_local == 1.0:
        Z -= uu * (k[o_share + 6] * w + k[o_share + 7] * p + k[o_share + 8] * q)
        K -= uu * (k[o_share + 9] * w + k[o_share + 10] * p + k[o_share + 11] * q)
        M -= uu * (k[o_share + 12] * w + k[o_share + 13] * p + k[o_share + 14] * q)
    # --- cross-flow drag (sixdof._crossflow)
    ns = int(n_strips)
    dx = L / ns
    cy = 0.0
    cz = 0.0
    cm = 0.0
    cn = 0.0
    for j in range(ns + 1):
        xs = -0.5 * L + dx * j
        vy = v + xs * r
        wz = w - xs * q
        ucf = math.sqrt(vy * vy + wz * wz) + 1e-6
        drag = Cdy * Hx * vy * vy + Cdz * Bx * wz * wz
        cy += drag * vy / ucf
        cz += drag * wz / ucf
        wm = wz if f_consistent == 1.0 else w + xs * q
        cm += drag * wm / ucf * xs
        cn += drag * vy / ucf * xs
    half = 0.5 * rho
    Y -= half * dx * cy
    Z -= half * dx * cz
    M += (half if f_consistent == 1.0 else -half) * dx * cm
    N -= half * dx * cn
    # --- restoring (-g(eta), r_B = 0)
    sph = math.sin(phi)
    cph = math.cos(phi)
    sth = math.sin(theta)
    cth = math.cos(theta)
    wb = W - B
    X -= wb * sth
    Y += wb * cth * sph
    Z += wb * cth * cph
    K -= -yG * W * cth * cph + zG * W * cth * sph
    M -= zG * W * sth + xG * W * cth * cph
    N -= -xG * W * cth * sph - yG * W * sth
    # --- deflections (MSS sense) of fins 1..4: -s_i alpha_i (+ trim on 1, 4)
    trim = 0.0 if f_kept == 1.0 else delta_t
    d0 = -x[12] + trim
    d1 = -x[13]
    d2 = x[14]
    d3 = x[15] + trim
    if f_kept == 1.0:  # the kept planes carry the trim, bow planes at zero
        ds = delta_t
        dbs = 0.0
        dbp = 0.0
    else:
        ds = 0.5 * (d0 + d3)
        dbs = d1
        dbp = d2
    # --- propeller (npsauv.m)
    n_rad = n_rpm / 60.0 * 2.0 * math.pi
    prop = prop_ratio * n_rad / (uu + 1e-10)
    xprop = Cd0 * (abs(prop) * prop - 1.0)
    ct = Ct_coeff * L * L * abs(prop) * prop / 2.0
    ct1 = Ct_coeff * L * L / 2.0
    su = uu + 1e-10
    sgn_u = 0.0 if su == 0.0 else (1.0 if su > 0.0 else -1.0)
    sgn_n = 0.0 if n_rad == 0.0 else (1.0 if n_rad > 0.0 else -1.0)
    ratio = sgn_n / sgn_u if sgn_u != 0.0 else 0.0
    eps = -1.0 + ratio * (math.sqrt(ct + 1.0) - 1.0) / (math.sqrt(ct1 + 1.0) - 1.0 + 1e-10)
    # --- control terms (sixdof._control)
    X += (r3 * (Xrdr * uu * r * delta_r + (Xqds * ds + Xqdb2 * dbp + Xqdb2 * dbs) * uu * q)
          + r2 * (Xvdr * uu * v * delta_r + (Xwds * ds + Xwdb2 * dbs + Xwdb2 * dbp) * uu * w
                  + (Xdsds * ds * ds + Xdrdr * delta_r * delta_r) * uu * uu)
          + r3 * Xqdsn * uu * q * ds * eps
          + r2 * (Xwdsn * uu * w * ds + Xdsdsn * uu * uu * ds * ds) * eps
          + r2 * uu * uu * xprop)
    Y += r2 * Ydr * uu * uu * delta_r
    Z += r3 * Zqn * uu * q * eps + r2 * (Zwn * uu * w + Zdsn * uu * uu * ds) * eps
    K += r4 * Kpn * uu * p * eps + r3 * uu ** 3 * Kprop
    M += r4 * Mqn * uu * q * eps + r3 * (Mwn * w * uu + Mdsn * uu * uu * ds) * eps
    N += r3 * uu * uu * Nprop + r3 * uu * uu * Ndr * delta_r
    if f_local == 1.0:
        # --- fins on their local angle of attack (sixdof.fin_forces)
        for i in range(4):
            xi = k[o_x + i]
            yi = k[o_y + i]
            if i == 0:
                di = d0
            elif i == 1:
                di = d1
            elif i == 2:
                di = d2
            else:
                di = d3
            cu = uu - r * yi - u[13 + 3 * i]
            cw = w + p * yi - q * xi - u[15 + 3 * i]
            a = di + math.atan2(cw, cu)
            fz = -0.5 * rho * k[o_area + i] * (cu * cu + cw * cw) * a
            if f_flapping == 1.0:
                om = x[16 + i]
                sgn = 1.0 if i < 2 else -1.0
                fz += sgn * (a1 * om * abs(om) + a2 * u[i]) * math.cos(x[12 + i])
            Z += fz
            K += yi * fz
            M -= xi * fz
    if f_local != 1.0 or f_kept == 1.0:
        Z += r2 * uu * uu * (Zds * ds + Zdb2 * dbs + Zdb2 * dbp)
        K += r3 * uu * uu * (Kdb2 * dbp + Kdb2 * dbs)
        M += r3 * uu * uu * (Mds * ds + Mdb2 * dbp + Mdb2 * dbs)
    # --- external wrench
    X += u[7]
    Y += u[8]
    Z += u[9]
    K += u[10]
    M += u[11]
    N += u[12]
    for i in range(6):
        b = o_minv + 6 * i
        out[6 + i] = (k[b] * X + k[b + 1] * Y + k[b + 2] * Z + k[b + 3] * K + k[b + 4] * M
                      + k[b + 5] * N)
    # --- kinematics (Fossen 2021, eqs. 2.18, 2.29)
    sps = math.sin(psi)
    cps = math.cos(psi)
    out[0] = (cps * cth * uu + (-sps * cph + cps * sth * sph) * v
              + (sps * sph + cps * cph * sth) * w)
    out[1] = (sps * cth * uu + (cps * cph + sph * sth * sps) * v
              + (-cps * sph + sth * sps * cph) * w)
    out[2] = -sth * uu + cth * sph * v + cth * cph * w
    out[3] = p + sph * sth / cth * q + cph * sth / cth * r
    out[4] = cph * q - sph * r
    out[5] = sph / cth * q + cph / cth * r
    for i in range(4):
        out[12 + i] = x[16 + i]
        out[16 + i] = u[i]
    out[20] = (min(max(u[4], -delta_max), delta_max) - delta_r) / T_actuator
    out[21] = (min(max(u[5], -delta_max), delta_max) - delta_t) / T_actuator
    out[22] = (min(max(u[6], -rpm_max), rpm_max) - n_rpm) / T_actuator


@njit
def rk4(x: NDArray[np.float64], u: NDArray[np.float64], h: float, k: NDArray[np.float64],
        n_steps: int) -> None:
    """n_steps classical RK4 steps of ``deriv`` with u held, updating x (23,) in place."""
    n = x.shape[0]
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    xs = np.empty(n)
    for _ in range(n_steps):
        deriv(x, u, k, k1)
        for i in range(n):
            xs[i] = x[i] + 0.5 * h * k1[i]
        deriv(xs, u, k, k2)
        for i in range(n):
            xs[i] = x[i] + 0.5 * h * k2[i]
        deriv(xs, u, k, k3)
        for i in range(n):
            xs[i] = x[i] + h * k3[i]
        deriv(xs, u, k, k4)
        for i in range(n):
            x[i] = x[i] + (h / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
