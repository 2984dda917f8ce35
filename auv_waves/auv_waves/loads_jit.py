"""Compiled wave wrench: ``HullWaveLoads.wrench`` / ``wrench_and_elevation`` in one numba kernel.

The same computation as the numpy reference in ``loads.py`` (``HullWaveLoads._x`` and
``_wrench_of``), on the same precomputed maps:

    al_i   = w_i t - k_i X0 + eps_i                    (X0 from the odometry or the track)
    x      = [e^{-k d} cos al | e^{-k d} sin al | nu | nu_dot]           (2N + 12,)
    y      = W x                                         (6 + P,)  fused inertia / velocity map
    v      = y[6:] + b0                                  relative column velocity
    tau    = y[:6] + T (v |v|)                           (6,)
    zeta   = sum_i a_i cos al_i                          surface elevation at (n, e)

It differs from the reference only in rounding: cos and sin of the phases come from one
vectorised reduction and polynomial (``sincos_into``, about 1 ulp; the reference takes
numpy's cos of al and of al - pi/2), the phase block of W is applied as a rank-r product
truncated at double-rounding level (``pack``), and the sums run in this kernel's fixed
order instead of OpenBLAS's. ``tests/unit/test_compiled_cores.py`` bounds the
difference (relative 1e-12 of the wrench's scale). The kernel itself is deterministic: the
wave node (per step) and the engine's fused loop (``auv_sil.sim.engine_jit``) call this very
function, so the graph and the engine stay bit-identical.

Layout of the constants (built once by ``pack``):

- ``ph`` (4, N): rows w, -k, eps and the fixed NOMINAL attenuation e^{-k h_B}
  (ones when the depth reference is ACTUAL: row 1 then gives the exponent);
- ``vtt`` (2N, r), ``ust`` (r, 6 + P): the phase block of W as a rank-r product (see ``pack``);
  ``nub`` (12, 6 + P): the nu and nu_dot columns of W;
- ``sc`` (6,): [odometry (1/0), cos beta, sin beta, dX0/dt on the track, nominal (1/0), N];
- ``b0`` (P,), ``tm`` (6, P): the steady surge of each column and the drag-to-wrench map;
- ``amp`` (N,): the component amplitudes; ``xbuf``, ``ybuf``: scratch of the call.

From Python, numba's dispatcher type-checks and unboxes every array argument: called
from Python, ``wrench_into`` and its 14 arrays cost about 0.8 us more per call than a
two-array entry. So ``HullWaveLoads`` calls it through ``wrench_packed(blob, out)``:
``pack_blob`` copies the arrays of ``pack`` into ONE float64 buffer, headed by the call's
state, and ``wrench_packed`` takes views of it and calls ``wrench_into`` on them (the same
kernel on the same numbers: bit-identical; the engine's fused loop still calls
``wrench_into`` on the arrays of ``pack``). Like the scratch arrays, the buffer makes a call
non-reentrant: one caller at a time per buffer. Layout of the buffer:

    [t | eta (6) | nu (6) | nu_dot (6)]                  STATE_SIZE = 19, written per call
    [N | r | 6 + P]                                      sizes (exact small integers)
    [sc | ph | amp | vtt | ust | nub | b0 | tm | xbuf | ybuf]   row-major, in that order

``wrench_packed_state(t, eta, nu, nu_dot, blob, out)`` is the same with the state given as
(6,) arrays (the buffer's state part is then not read).
"""
from __future__ import annotations

import math

import numpy as np

from auv_core.jit import njit

__all__ = ['STATE_SIZE', 'pack', 'pack_blob', 'wrench_into', 'wrench_packed', 'wrench_packed_state']


# Singular values of the row-normalised phase block kept: above this fraction of the largest.
SVD_RTOL = 1.0e-15
# |phase| (rad) up to which the vectorised sincos is used (its Cody-Waite reduction is exact
# for |q| < 2^20 quadrants); beyond it the kernel takes libm's sin and cos.
_SINCOS_MAX = 1.0e5


def pack(W, b0, T, om, k, eps, amp, att_nominal, *, odometry: bool, cb: float, sb: float,
         track_rate: float):
    """The kernel's constant arrays from the reference maps of ``HullWaveLoads``.

    The phase block W[:, :2N] (inertia and column velocity per component) is smooth over the
    hull, so it has a low numerical rank (about 30-45 of 200 at N = 100): it is stored as
    diag(rn) U S V^T of its row-normalised form, truncated where the singular values fall
    below ``SVD_RTOL`` of the largest (an error at the level of double rounding per row).
    The nu and nu_dot columns stay exact.
    """
    n = int(om.shape[0])
    n2 = 2 * n
    ph = np.empty((4, n))
    ph[0] = om
    ph[1] = -k
    ph[2] = eps
    nominal = att_nominal is not None
    ph[3] = att_nominal[:n] if nominal else 1.0
    sc = np.array([1.0 if odometry else 0.0, cb, sb, track_rate, 1.0 if nominal else 0.0, float(n)])
    blk = np.asarray(W[:, :n2], dtype=np.float64)
    rn = np.sqrt(np.sum(blk * blk, axis=1))
    rn[rn == 0.0] = 1.0
    u, sv, vt = np.linalg.svd(blk / rn[:, None], full_matrices=False)
    r = max(1, int(np.sum(sv > SVD_RTOL * sv[0])))
    r_pad = (r + 3) // 4 * 4
    vtt = np.zeros((n2, r_pad))  # (2N, r): z = sum_j cs_j vtt[j]
    vtt[:, :r] = vt[:r].T
    ust = np.zeros((r_pad, W.shape[0]))  # (r, 6 + P): y = sum_m z_m ust[m]
    ust[:r] = (u[:, :r] * sv[:r] * rn[:, None]).T
    nub = np.ascontiguousarray(W[:, n2:n2 + 12].T)  # (12, 6 + P): the nu, nu_dot columns
    return (sc, np.ascontiguousarray(ph), np.ascontiguousarray(amp, dtype=np.float64),
            vtt, ust, nub, np.ascontiguousarray(b0, dtype=np.float64),
            np.ascontiguousarray(T), np.zeros(3 * n + r_pad), np.zeros(W.shape[0]))


# fdlibm's kernel polynomials (k_sin.c, k_cos.c) and the 3-part pi/2 of e_rem_pio2.c
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11
_PIO2_1, _PIO2_2, _PIO2_3 = 1.57079632673412561417e+00, 6.07710050630396597660e-11, 2.02226624871116645580e-21
_INV_PIO2 = 6.36619772367581382433e-01


@njit
def sincos_into(a, c_out, s_out, n):
    """c_out[i], s_out[i] = cos(a[i]), sin(a[i]) for i < n: one Cody-Waite reduction to
    [-pi/4, pi/4] and fdlibm's polynomials, branch-free so that it vectorises (about 1 ulp;
    libm's for |a| > 1e5)."""
    big = False
    for i in range(n):
        if not abs(a[i]) <= _SINCOS_MAX:
            big = True
    if big:
        for i in range(n):
            c_out[i] = math.cos(a[i])
            s_out[i] = math.sin(a[i])
        return
    for i in range(n):
        x = a[i]
        q = np.floor(x * _INV_PIO2 + 0.5)
        y = ((x - q * _PIO2_1) - q * _PIO2_2) - q * _PIO2_3
        z = y * y
        sn = y + y * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
        cs = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
        qm = q - 4.0 * np.floor(0.25 * q)  # quadrant 0..3
        swap = qm == 1.0 or qm == 3.0
        cc = sn if swap else cs
        ss = cs if swap else sn
        c_out[i] = -cc if (qm == 1.0 or qm == 2.0) else cc
        s_out[i] = -ss if qm >= 2.0 else ss


@njit
def wrench_into(t, eta, nu, nu_dot, sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf, out):
    """Write the wave wrench (6,) into ``out``; return the surface elevation zeta (m).

    ``eta``, ``nu``, ``nu_dot``: (6,) float64 arrays as for ``HullWaveLoads.wrench``; the other
    arguments are the arrays of :func:`pack` (``xbuf``, ``ybuf`` are overwritten).
    """
    n = int(sc[5])
    n2 = 2 * n
    if sc[0] != 0.0:
        x0 = eta[0] * sc[1] + eta[1] * sc[2]
    else:
        x0 = sc[3] * t
    # xbuf: [cos al (N) | sin al (N) | z (r) | al (N)]
    r_pad = vtt.shape[1]
    al = xbuf[n2 + r_pad:]
    for i in range(n):
        al[i] = ph[0, i] * t + ph[1, i] * x0 + ph[2, i]
    sincos_into(al, xbuf[:n], xbuf[n:n2], n)
    zeta = 0.0
    for i in range(n):
        zeta += amp[i] * xbuf[i]
    if sc[4] != 0.0:
        for i in range(n):
            att = ph[3, i]
            xbuf[i] *= att
            xbuf[n + i] *= att
    else:
        d = eta[2]
        for i in range(n):
            att = math.exp(ph[1, i] * d)
            xbuf[i] *= att
            xbuf[n + i] *= att
    # z = V^T cs (r,), as column updates four at a time (vectorised over r)
    z = xbuf[n2:n2 + r_pad]
    for m in range(r_pad):
        z[m] = 0.0
    j = 0
    while j + 3 < n2:
        c0 = xbuf[j]
        c1 = xbuf[j + 1]
        c2 = xbuf[j + 2]
        c3 = xbuf[j + 3]
        v0 = vtt[j]
        v1 = vtt[j + 1]
        v2 = vtt[j + 2]
        v3 = vtt[j + 3]
        for m in range(r_pad):
            z[m] += (v0[m] * c0 + v1[m] * c1) + (v2[m] * c2 + v3[m] * c3)
        j += 4
    while j < n2:
        c0 = xbuf[j]
        v0 = vtt[j]
        for m in range(r_pad):
            z[m] += v0[m] * c0
        j += 1
    # y = (U S) z + W_nu nu + W_nudot nu_dot (6 + P,)
    nrow = ybuf.shape[0]
    for q in range(nrow):
        ybuf[q] = 0.0
    for m in range(0, r_pad, 4):
        c0 = z[m]
        c1 = z[m + 1]
        c2 = z[m + 2]
        c3 = z[m + 3]
        u0 = ust[m]
        u1 = ust[m + 1]
        u2 = ust[m + 2]
        u3 = ust[m + 3]
        for q in range(nrow):
            ybuf[q] += (u0[q] * c0 + u1[q] * c1) + (u2[q] * c2 + u3[q] * c3)
    for jj in range(12):
        c0 = nu[jj] if jj < 6 else nu_dot[jj - 6]
        if c0 != 0.0:
            w0 = nub[jj]
            for q in range(nrow):
                ybuf[q] += w0[q] * c0
    o0 = ybuf[0]
    o1 = ybuf[1]
    o2 = ybuf[2]
    o3 = ybuf[3]
    o4 = ybuf[4]
    o5 = ybuf[5]
    npt = nrow - 6
    for p in range(npt):
        v = ybuf[6 + p] + b0[p]
        g = v * abs(v)
        o0 += tm[0, p] * g
        o1 += tm[1, p] * g
        o2 += tm[2, p] * g
        o3 += tm[3, p] * g
        o4 += tm[4, p] * g
        o5 += tm[5, p] * g
    out[0] = o0
    out[1] = o1
    out[2] = o2
    out[3] = o3
    out[4] = o4
    out[5] = o5
    return zeta


# ---------------------------------------------------------------------- one-buffer entry
STATE_SIZE = 19  # [t | eta | nu | nu_dot] at the head of the buffer of ``pack_blob``
_SIZES = STATE_SIZE  # then [N, r, 6 + P]
_DATA = STATE_SIZE + 3  # then the arrays


def pack_blob(sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf):
    """One contiguous float64 buffer holding a copy of the arrays of :func:`pack` (in that
    order, row-major), after the state block and the sizes N, r, 6 + P; see the module's
    docstring. The scratch parts are fresh zeros (the kernel overwrites them before use)."""
    n = int(ph.shape[1])
    r = int(vtt.shape[1])
    m = int(ust.shape[1])
    shapes = ((6,), (4, n), (n,), (2 * n, r), (r, m), (12, m), (m - 6,), (6, m - 6),
              (3 * n + r,), (m,))
    arrays = (sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf)
    for a, shape in zip(arrays, shapes):
        if a.shape != shape or a.dtype != np.float64:
            raise ValueError(f'pack_blob: an array of shape {a.shape} ({a.dtype}); expected {shape} float64')
    head = np.zeros(_DATA)
    head[_SIZES:_DATA] = (n, r, m)
    parts = [head, *(np.ravel(a) for a in arrays[:8]), np.zeros(3 * n + r), np.zeros(m)]
    return np.ascontiguousarray(np.concatenate(parts), dtype=np.float64)


@njit
def _views(blob):
    """The arrays of :func:`pack` as views of the buffer of :func:`pack_blob`."""
    n = int(blob[_SIZES])
    r = int(blob[_SIZES + 1])
    m = int(blob[_SIZES + 2])
    p = m - 6
    o = _DATA
    sc = blob[o:o + 6]
    o += 6
    ph = blob[o:o + 4 * n].reshape((4, n))
    o += 4 * n
    amp = blob[o:o + n]
    o += n
    vtt = blob[o:o + 2 * n * r].reshape((2 * n, r))
    o += 2 * n * r
    ust = blob[o:o + r * m].reshape((r, m))
    o += r * m
    nub = blob[o:o + 12 * m].reshape((12, m))
    o += 12 * m
    b0 = blob[o:o + p]
    o += p
    tm = blob[o:o + 6 * p].reshape((6, p))
    o += 6 * p
    xbuf = blob[o:o + 3 * n + r]
    o += 3 * n + r
    ybuf = blob[o:o + m]
    return sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf


# The two Python-facing entries keep the GIL (nogil=False): releasing and taking it back
# costs about 0.1 us per call, more than a few-microsecond call in a single-threaded node
# could give to another thread; the kernel called inside is the same either way.
@njit(nogil=False)
def wrench_packed(blob, out):
    """``wrench_into`` on the buffer of :func:`pack_blob`, whose state block holds
    [t | eta | nu | nu_dot]: writes the wrench (6,) into ``out``, returns zeta (m)."""
    sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf = _views(blob)
    return wrench_into(blob[0], blob[1:7], blob[7:13], blob[13:19], sc, ph, amp, vtt, ust,
                       nub, b0, tm, xbuf, ybuf, out)


@njit(nogil=False)
def wrench_packed_state(t, eta, nu, nu_dot, blob, out):
    """``wrench_into`` with the state given as arrays and the constants of the buffer of
    :func:`pack_blob` (its state block is not read)."""
    sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf = _views(blob)
    return wrench_into(t, eta, nu, nu_dot, sc, ph, amp, vtt, ust, nub, b0, tm, xbuf, ybuf, out)
