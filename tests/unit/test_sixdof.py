"""The 6-DOF NPS AUV II core (auv_plant.sixdof) against second implementations, analytic
results and invariants. Tolerances are stated in each test; docs/explanation/sixdof.md has the tables."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_plant import sixdof as s
from auv_core.fin_lift import FinLiftParams
from auv_core.fins import FinParams
from auv_core.vehicle import VehicleParams
from auv_plant.errors import PlantParamError
from auv_plant.model import linearised_lateral, linearised_vertical

U0 = 1.832
N0 = s.propeller_rpm_for_speed(U0)
P = s.SixDofParams().validate()
P_MSS = s.SixDofParams().msslike().validate()


def _cruise(**kw) -> np.ndarray:
    return s.state_vector(nu=[U0, 0, 0, 0, 0, 0], rpm=N0, **kw)


# --------------------------------------------------------------------------- npsauv.m
def _npsauv(x: np.ndarray, ui: np.ndarray) -> np.ndarray:
    """MSS npsauv.m (rev. 2025-06-05) transliterated line by line, no current: the second
    implementation. x (17,) = [u v w p q r x y z phi theta psi dr ds dbp dbs n(rpm)]; the
    actuator saturation sat(u_actual) is left out (the tests stay inside the limits)."""
    u, v, w, p, q, r = x[0:6]
    phi, theta, psi = x[9:12]
    ua = x[12:17]
    udot = (ui - ua) / 0.1
    dr, ds, dbp, dbs = ua[0:4]
    n_p = ua[4] / 60 * 2 * math.pi
    L, g, xG, yG, zG = 5.3, 9.81, 0.0, 0.0, 0.061
    W = B = 53400.0
    rho = 1025.0
    mass = W / g
    Ix, Iy, Iz, Ixy, Iyz, Ixz = 2038, 13587, 13587, -13.58, -13.58, -13.58
    Cdy, Cdz = 0.5, 0.6
    r2, r3, r4, r5 = (0.5 * rho * L ** k for k in (2, 3, 4, 5))
    m = mass / r3
    Xpp, Xqq, Xrr, Xpr = 7.0e-3, -1.5e-2, 4.0e-3, 7.5e-4
    Xudot, Xwq, Xvp, Xvr = -7.6e-3, -2.0e-1, -3.0e-3, 2.0e-2
    Xqds, Xqdb2, Xrdr, Xvv = 2.5e-2, -1.3e-3, -1.0e-3, 5.3e-2
    Xww, Xvdr, Xwds, Xwdb2 = 1.7e-1, 1.7e-3, 4.6e-2, 0.5e-2
    Xdsds, Xdrdr, Xqdsn, Xwdsn, Xdsdsn = -1.0e-2, -1.0e-2, 2.0e-3, 3.5e-3, -1.6e-3
    Ypdot, Yrdot, Ypq, Yqr = 1.2e-4, 1.2e-3, 4.0e-3, -6.5e-3
    Yvdot, Yp, Yr, Yvq = -5.5e-2, 3.0e-3, 3.0e-2, 2.4e-2
    Ywp, Ywr, Yv, Yvw, Ydr = 2.3e-1, -1.9e-2, -1.0e-1, 6.8e-2, 2.7e-2
    Zqdot, Zpp, Zpr, Zrr = -6.8e-3, 1.3e-4, 6.7e-3, -7.4e-3
    Zwdot, Zq, Zvp, Zvr = -2.4e-1, -1.4e-1, -4.8e-2, 4.5e-2
    Zw, Zvv, Zds, Zdb2 = -3.0e-1, -6.8e-2, -7.3e-2, -1.3e-2
    Zqn, Zwn, Zdsn = -2.9e-3, -5.1e-3, -1.0e-2
    Kpdot, Krdot, Kpq, Kqr = -1.0e-3, -3.4e-5, -6.9e-5, 1.7e-2
    Kvdot, Kp, Kr, Kvq = 1.2e-4, -1.1e-2, -8.4e-4, -5.1e-3
    Kwp, Kwr, Kv, Kvw = -1.3e-4, 1.4e-2, 3.1e-3, -1.9e-1
    Kdb2, Kpn, Kprop = 0.0, -5.7e-4, 0.0
    Mqdot, Mpp, Mpr, Mrr = -1.7e-2, 5.3e-5, 5.0e-3, 2.9e-3
    Mwdot, Muq, Mvp, Mvr = -6.8e-3, -6.8e-2, 1.2e-3, 1.7e-2
    Muw, Mvv, Mds, Mdb2 = 1.0e-1, -2.6e-2, -4.1e-2, 3.5e-3
    Mqn, Mwn, Mdsn = -1.6e-3, -2.9e-3, -5.2e-3
    Npdot, Nrdot, Npq, Nqr = -3.4e-5, -3.4e-3, -2.1e-2, 2.7e-3
    Nvdot, Np, Nr, Nvq = 1.2e-3, -8.4e-4, -1.6e-2, -1.0e-2
    Nwp, Nwr, Nv, Nvw = -1.7e-2, 7.4e-3, -7.4e-3, -2.7e-2
    Ndr, Nprop = -1.3e-2, 0.0
    I_g = np.array([[Ix, -Ixy, -Ixz], [-Ixy, Iy, -Iyz], [-Ixz, -Iyz, Iz]])
    S = np.array([[0, -zG, yG], [zG, 0, -xG], [-yG, xG, 0]])
    MRB = np.block([[mass * np.eye(3), -mass * S], [mass * S, I_g]])
    MA = -np.array([[Xudot, 0, 0, 0, 0, 0], [0, Yvdot, 0, Ypdot, 0, Yrdot],
                    [0, 0, Zwdot, 0, Zqdot, 0], [0, Kvdot, 0, Kpdot, 0, Krdot],
                    [0, 0, Mwdot, 0, Mqdot, 0], [0, Nvdot, 0, Npdot, 0, Nrdot]])
    Tinv = np.diag([1, 1, 1, L, L, L])
    M = MRB + r3 * Tinv @ MA @ Tinv
    Cd0 = 0.00385
    prop = 0.012 * n_p / (u + 1e-10)
    Xprop = Cd0 * (abs(prop) * prop - 1)
    Ct = 0.008 * L ** 2 * abs(prop) * prop / 2
    Ct1 = 0.008 * L ** 2 / 2
    epsilon = -1 + np.sign(n_p) / np.sign(u + 1e-10) * (math.sqrt(Ct + 1) - 1) / (math.sqrt(Ct1 + 1) - 1 + 1e-10)
    ur, vr, wr = u, v, w
    tau1 = (r3 * (Xrdr * ur * r * dr + (Xqds * ds + Xqdb2 * dbp + Xqdb2 * dbs) * ur * q)
            + r2 * (Xvdr * ur * vr * dr + (Xwds * ds + Xwdb2 * dbs + Xwdb2 * dbp) * ur * wr
                    + (Xdsds * ds ** 2 + Xdrdr * dr ** 2) * ur ** 2)
            + r3 * Xqdsn * ur * q * ds * epsilon + r2 * (Xwdsn * ur * wr * ds + Xdsdsn * ur ** 2 * ds ** 2) * epsilon
            + r2 * ur ** 2 * Xprop)
    tau2 = r2 * Ydr * ur ** 2 * dr
    tau3 = (r2 * ur ** 2 * (Zds * ds + Zdb2 * dbs + Zdb2 * dbp)
            + r3 * Zqn * ur * q * epsilon + r2 * (Zwn * ur * wr + Zdsn * ur ** 2 * ds) * epsilon)
    tau4 = r4 * Kpn * ur * p * epsilon + r3 * ur ** 3 * Kprop + r3 * ur ** 2 * (Kdb2 * dbp + Kdb2 * dbs)
    tau5 = (r4 * Mqn * ur * q * epsilon + r3 * (Mwn * wr * ur + Mdsn * ur ** 2 * ds) * epsilon
            + r3 * ur ** 2 * (Mds * ds + Mdb2 * dbp + Mdb2 * dbs))
    tau6 = r3 * ur ** 2 * Nprop + r3 * ur ** 2 * Ndr * dr
    dxL = L / 10
    Cy = Cz = Cm = Cn = 0.0
    for xL in np.arange(11) * dxL - L / 2:
        Ucf = math.sqrt((vr + xL * r) ** 2 + (wr - xL * q) ** 2) + 1e-6
        dt = Cdy * 0.53 * (vr + xL * r) ** 2 + Cdz * 0.53 * (wr - xL * q) ** 2
        Cy += dxL * dt * (vr + xL * r) / Ucf
        Cz += dxL * dt * (wr - xL * q) / Ucf
        Cm += dxL * dt * (wr + xL * q) / Ucf * xL
        Cn += dxL * dt * (vr + xL * r) / Ucf * xL
    tau_cf = rho / 2 * np.array([0, -Cy, -Cz, 0, -Cm, -Cn])
    sth, cth, sph, cph = math.sin(theta), math.cos(theta), math.sin(phi), math.cos(phi)
    gv = np.array([(W - B) * sth, -(W - B) * cth * sph, -(W - B) * cth * cph,
                   -(yG * W) * cth * cph + (zG * W) * cth * sph,
                   (zG * W) * sth + (xG * W) * cth * cph, -(xG * W) * cth * sph - (yG * W) * sth])
    X_h = (r2 * (Xvv * vr ** 2 + Xww * wr ** 2) + r3 * ((m + Xvr) * vr * r + (Xwq - m) * wr * q + Xvp * vr * p)
           + r4 * ((m * xG / L + Xqq) * q ** 2 + (m * xG / L + Xrr) * r ** 2 - m * yG / L * p * q
                   + (Xpr - m * zG / L) * p * r + Xpp * p ** 2))
    Y_h = (r2 * (Yv * ur * vr + Yvw * vr * wr) + r3 * (Yp * ur * p + Yr * ur * r + Yvq * vr * q + Ywp * wr * p + Ywr * wr * r)
           + r4 * (Ypq * p * q + Yqr * q * r) - mass * (ur * r - wr * p + xG * p * q - yG * (p ** 2 + r ** 2) + zG * q * r))
    Z_h = (r2 * (Zw * wr * ur + Zvv * vr ** 2) + r3 * (Zq * ur * q + Zvp * vr * p + Zvr * vr * r)
           + r4 * (Zpp * p ** 2 + Zpr * p * r + Zrr * r ** 2)
           + mass * (vr * p - ur * q + xG * p * r + yG * q * r - zG * (p ** 2 + q ** 2)))
    K_h = (r3 * (Kv * ur * vr + Kvw * vr * wr) + r4 * (Kp * ur * p + Kr * ur * r + Kvq * vr * q + Kwp * wr * p + Kwr * wr * r)
           + r5 * (Kpq * p * q + Kqr * q * r) + (Iy - Iz) * q * r - Ixy * p * r - (r ** 2 - q ** 2) * Iyz + Ixz * p * q
           - mass * (yG * (vr * p - ur * q) - zG * (ur * r - wr * p)))
    M_h = (r3 * (Muw * ur * wr + Mvv * vr ** 2) + r4 * (Muq * ur * q + Mvp * vr * p + Mvr * vr * r)
           + r5 * (Mpp * p ** 2 + Mpr * p * r + Mrr * r ** 2) - (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q
           - (p ** 2 - r ** 2) * Ixz + mass * (xG * (vr * p - ur * q) - zG * (wr * q - vr * r)))
    N_h = (r3 * (Nv * ur * vr + Nvw * vr * wr) + r4 * (Np * ur * p + Nr * ur * r + Nvq * vr * q + Nwp * wr * p + Nwr * wr * r)
           + r5 * (Npq * p * q + Nqr * q * r) + (Ix - Iy) * p * q + (p ** 2 - q ** 2) * Ixy + Iyz * p * r - Ixz * q * r
           - mass * (xG * (ur * r - wr * p) - yG * (wr * q - vr * r)))
    tau = np.array([tau1, tau2, tau3, tau4, tau5, tau6]) + np.array([X_h, Y_h, Z_h, K_h, M_h, N_h]) + tau_cf - gv
    cps, sps = math.cos(psi), math.sin(psi)
    R = np.array([[cps * cth, -sps * cph + cps * sth * sph, sps * sph + cps * cph * sth],
                  [sps * cth, cps * cph + sph * sth * sps, -cps * sph + sth * sps * cph],
                  [-sth, cth * sph, cth * cph]])
    T = np.array([[1, sph * sth / cth, cph * sth / cth], [0, cph, -sph], [0, sph / cth, cph / cth]])
    return np.concatenate([np.linalg.solve(M, tau), R @ x[0:3], T @ x[3:6], udot])


def test_msslike_equals_npsauv_m_transliterated():
    """f with msslike() against npsauv.m transliterated (17 states): nu_dot, eta_dot and the
    rudder, stern-plane and rpm lags at random states; tolerance 1e-9 relative to the
    largest component of each block (round-off of two evaluation orders)."""
    rng = np.random.default_rng(23)
    for _ in range(20):
        nu = np.array([U0, 0, 0, 0, 0, 0]) + rng.normal(0, 1, 6) * [0.3, 0.3, 0.3, 0.2, 0.1, 0.1]
        eta = rng.normal(0, 1, 6) * [10, 10, 3, 0.3, 0.3, 2] + [0, 0, 5, 0, 0, 0]
        dr, ds, dbs, dbp = rng.uniform(-0.3, 0.3, 4)
        rpm = rng.uniform(500, 1500)
        cmd = rng.uniform(-0.3, 0.3, 2)
        # fins 2, 3 carry the bow planes (delta_bs = -alpha_2, delta_bp = +alpha_3), the
        # stern planes are the trim state (fins 1, 4 at zero)
        x = s.state_vector(eta=eta, nu=nu, alpha=[0, -dbs, dbp, 0], delta_r=dr, delta_t=ds, rpm=rpm)
        u = s.input_vector(delta_r=cmd[0], delta_t=cmd[1], rpm=1400.0)
        mine = s.f(0.0, x, u, P_MSS)
        x17 = np.concatenate([nu, eta, [dr, ds, dbp, dbs, rpm]])
        ref = _npsauv(x17, np.array([cmd[0], cmd[1], 0.0, 0.0, 1400.0]))
        np.testing.assert_allclose(mine[6:12], ref[0:6], rtol=0, atol=1e-9 * np.abs(ref[0:6]).max())
        np.testing.assert_allclose(mine[0:6], ref[6:12], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(mine[[20, 21, 22]], ref[[12, 13, 16]], rtol=1e-12)


def test_rk4_matches_solve_ivp():
    """Fixed-step RK4 (h = 0.01 s) against scipy's DOP853 (rtol 1e-11, atol 1e-12) on the
    same f, 20 s of a combined rudder + stern-plane + fin manoeuvre from a 10 deg roll with
    orbital flow at the fins and a wave wrench: max |difference| <= 1e-7 on every state
    (position in m, angles in rad, velocities in m/s, rad/s)."""
    x0 = _cruise(eta=[0, 0, 5, math.radians(10), 0, 0], alpha=[0.05, 0.0, 0.02, -0.03])
    u = s.input_vector(omegadot=[0.01, -0.02, 0.0, 0.01], delta_r=math.radians(8),
                       delta_t=math.radians(-3), rpm=N0, tau_ext=[0, 50, 80, 20, -40, 10],
                       v_flow=np.tile([0.05, 0.0, -0.1], 4))
    t, xs = s.simulate(P, x0, 20.0, 0.01, u)
    sol = solve_ivp(lambda tt, xx: s.f(tt, xx, u, P), (0.0, 20.0), x0, method='DOP853',
                    rtol=1e-11, atol=1e-12, t_eval=t[::100])
    assert sol.success
    err = np.abs(sol.y.T - xs[::100]).max()
    assert err <= 1e-7, err
    assert abs(xs[-1, s.IX.R]) > 0.01  # the manoeuvre did turn (the test is not vacuous)


def test_rest_is_an_equilibrium():
    """At rest (neutral buoyancy, zero speed, no thrust, level): f = 0 exactly, and 100 s of
    RK4 leave the state unchanged to 1e-12."""
    x0 = s.state_vector(eta=[0, 0, 5, 0, 0, 0])
    for p in (P, P_MSS, P.with_seed_fins(), P.with_seed_fins(keep_planes=False)):
        assert np.array_equal(s.f(0.0, x0, s.input_vector(), p), np.zeros(s.N_STATE))
        _, xs = s.simulate(p, x0, 100.0, 0.5, s.input_vector())
        assert np.abs(xs[-1] - x0).max() <= 1e-12


def test_straight_run_holds_speed():
    """At the balance rpm (1457.9 rpm for 1.832 m/s: prop = 0.012 n/u = 1) the straight run
    is an equilibrium: |nu_dot| < 1e-10 and after 60 s |u - U0| < 1e-8 m/s."""
    assert N0 == pytest.approx(1457.86, abs=0.005)
    x0 = _cruise(eta=[0, 0, 5, 0, 0, 0])
    u = s.input_vector(rpm=N0)
    assert np.abs(s.f(0.0, x0, u, P)[s.IX.NU]).max() < 1e-10
    _, xs = s.simulate(P, x0, 60.0, 0.1, u)
    assert abs(xs[-1, s.IX.U] - U0) < 1e-8
    assert xs[-1, s.IX.N] == pytest.approx(60.0 * U0, rel=1e-9)


def test_energy_decays_without_forcing_or_thrust():
    """Coasting (n = 0, no deflection, no external load) from three random motions with 10 deg
    roll: the energy (kinetic with added mass + W zG (1 - cos phi cos theta)) never rises
    from one 0.05 s step to the next, and falls below 60 % in 30 s."""
    rng = np.random.default_rng(5)
    for _ in range(3):
        nu = np.array([1.8, 0, 0, 0, 0, 0]) + rng.normal(0, 1, 6) * [0.2, 0.2, 0.2, 0.1, 0.05, 0.05]
        x0 = s.state_vector(eta=[0, 0, 5, math.radians(10), math.radians(-5), 0], nu=nu)
        _, xs = s.simulate(P, x0, 30.0, 0.05, s.input_vector())
        e = np.array([s.energy(x, P) for x in xs])
        assert np.diff(e).max() < 0.0
        assert e[-1] < 0.6 * e[0]


def _inviscid(p: s.SixDofParams) -> s.SixDofParams:
    """Every hydrodynamic coefficient zero except the added masses: a free rigid body with
    added mass (planes as MSS's terms, no propeller drag)."""
    keep = {'Xudot', 'Yvdot', 'Ypdot', 'Yrdot', 'Zwdot', 'Zqdot', 'Kvdot', 'Kpdot', 'Krdot',
            'Mwdot', 'Mqdot', 'Nvdot', 'Npdot', 'Nrdot'}
    zero = {f.name: 0.0 for f in dataclasses.fields(p)
            if f.metadata['spec'].unit == '1' and f.name not in keep and f.name[0] in 'XYZKMN'}
    return dataclasses.replace(p, fin_model='mss', Cd0=0.0, Cdy=0.0, Cdz=0.0, **zero)


def test_rigid_body_terms_do_no_work():
    """With every damping coefficient zero, Newton-Euler's rigid-body Coriolis terms do no
    work: nu . tau = 0 to 1e-9 of |nu||tau| at random states. npsauv.m's signs (rigid_body
    'mss') do work: the same power is >= 1e-3 of |nu||tau| at some state (docs/explanation/sixdof.md 2)."""
    rng = np.random.default_rng(7)
    worst_newton, worst_mss = 0.0, 0.0
    for p_ in (P, P_MSS):
        pi = _inviscid(p_)
        for _ in range(50):
            nu = rng.normal(0, 1, 6) * [1, 0.5, 0.5, 0.3, 0.3, 0.3]
            x = s.state_vector(eta=[0, 0, 5, 0, 0, 0], nu=nu)
            parts = s.generalised_forces(x, s.input_vector(), pi)
            tau = parts['hydro'] + parts['control']
            ratio = abs(nu @ tau) / (np.linalg.norm(nu) * np.linalg.norm(tau) + 1e-30)
            if p_ is P:
                worst_newton = max(worst_newton, ratio)
            else:
                worst_mss = max(worst_mss, ratio)
    assert worst_newton < 1e-9
    assert worst_mss > 1e-3


def test_linear_rows_agree_with_the_simplified_plant():
    """Linearised at the straight run (numerical Jacobian), the 6-DOF's sway-roll-yaw rows on
    [v p r phi] and heave-pitch rows on [w q theta] against model.linearised_lateral /
    linearised_vertical: relative row error <= 1e-5 (lateral) and <= 1e-3 (vertical: the
    surge-pitch coupling m zG of M_RB and the products of inertia, absent from [2]-[3]).
    The cross-plane entries (roll row on w q theta u, pitch row on v p r phi u) are
    < 6e-3 /s. npsauv.m's heave sign (msslike) breaks the heave row: error > 1."""
    vp = VehicleParams()
    al, av = linearised_lateral(vp), linearised_vertical(vp)
    lat = [s.IX.V, s.IX.P, s.IX.R, s.IX.PHI]
    ver = [s.IX.W, s.IX.Q, s.IX.THETA]
    x0, u0 = _cruise(), s.input_vector(rpm=N0)
    for p in (P, dataclasses.replace(P, fin_model='mss')):
        a, _ = s.jacobian(x0, u0, p)
        a_lat, a_ver = a[np.ix_(lat, lat)], a[np.ix_(ver, ver)]
        for i in range(3):
            assert np.linalg.norm(a_lat[i] - al[i]) <= 1e-5 * np.linalg.norm(al[i])
        for i in range(2):
            assert np.linalg.norm(a_ver[i] - av[i]) <= 1e-3 * np.linalg.norm(av[i])
        assert np.abs(a[s.IX.P, [s.IX.W, s.IX.Q, s.IX.THETA, s.IX.U]]).max() < 6e-3
        assert np.abs(a[s.IX.Q, [s.IX.V, s.IX.P, s.IX.R, s.IX.PHI, s.IX.U]]).max() < 6e-3
    a, _ = s.jacobian(x0, u0, P_MSS)
    assert np.linalg.norm(a[s.IX.W, ver] - av[0]) > 1.0 * np.linalg.norm(av[0])


def test_seed_fins_replace_or_join_the_planes():
    """with_seed_fins(keep_planes=False): the planes' linear lift leaves the hull derivatives
    and the seed's fins bring their own, so dK/dp and dZ/dw change by exactly
    -U0 sum (k_seed - k_planes)_i y_i^2 and -U0 sum (k_seed - k_planes)_i, k = (rho/2) S C_La.
    keep_planes=True (the default): the planes stay and the fins add -U0 sum k_seed y^2 and
    -U0 sum k_seed; the depth hold's trim then acts through npsauv.m's stern-plane terms,
    Z = (rho/2) L^2 u^2 Z'ds delta_t, M = (rho/2) L^3 u^2 M'ds delta_t. 1e-6 relative
    (central differences), 1e-8 for the trim (the propeller's epsilon term, Z'dsn and M'dsn
    times epsilon ~ 1e-10 at the balance rpm, is not exactly zero)."""
    u0 = s.input_vector(rpm=N0)
    y = np.asarray(P.fin_y)

    def tau(p, nu):
        g = s.generalised_forces(s.state_vector(nu=nu, rpm=N0), u0, p)
        return g['hydro'] + g['fins']

    e = 1e-5
    for keep in (False, True):
        ps = P.with_seed_fins(keep_planes=keep).validate()
        dk = 0.5 * P.rho * (np.asarray(ps.fin_lift_area) - (0.0 if keep else np.asarray(P.fin_lift_area)))
        dkdp = [(tau(p, [U0, 0, 0, e, 0, 0])[3] - tau(p, [U0, 0, 0, -e, 0, 0])[3]) / (2 * e) for p in (ps, P)]
        dzdw = [(tau(p, [U0, 0, e, 0, 0, 0])[2] - tau(p, [U0, 0, -e, 0, 0, 0])[2]) / (2 * e) for p in (ps, P)]
        assert dkdp[0] - dkdp[1] == pytest.approx(-U0 * float(dk @ y ** 2), rel=1e-6)
        assert dzdw[0] - dzdw[1] == pytest.approx(-U0 * float(dk.sum()), rel=1e-6)
    ps = P.with_seed_fins()
    dt = math.radians(3.0)
    g = s.generalised_forces(s.state_vector(nu=[U0, 0, 0, 0, 0, 0], delta_t=dt, rpm=N0), u0, ps)
    assert g['fins'][2] == 0.0
    assert g['control'][2] == pytest.approx(P.q(2) * U0 ** 2 * P.Zds * dt, rel=1e-8)
    assert g['control'][4] == pytest.approx(P.q(3) * U0 ** 2 * P.Mds * dt, rel=1e-8)
    with pytest.raises(PlantParamError, match=r'^SixDofParams\.planes_kept = true with fin_model'):
        dataclasses.replace(P_MSS, planes_kept=True).validate()


def test_local_lift_does_not_count_the_planes_twice():
    """The planes' linear lift on the vehicle's motion is in MSS's hull derivatives once:
    with the local angle of attack ('local') the Jacobian on every state but the fin angles
    equals MSS's plane terms ('mss') to 1e-10 relative, and on the fin angles the Z and M
    generalised forces agree to 1e-9 relative; 'local' adds K = sum y_i Fz_i."""
    x0, u0 = _cruise(), s.input_vector(rpm=N0)
    a_loc, _ = s.jacobian(x0, u0, P)
    a_mss, _ = s.jacobian(x0, u0, dataclasses.replace(P, fin_model='mss'))
    cols = [i for i in range(s.N_STATE) if not 12 <= i < 16]
    assert np.abs(a_loc[:, cols] - a_mss[:, cols]).max() <= 1e-10 * np.abs(a_mss[:, cols]).max()
    for i in range(4):
        alpha = np.zeros(4)
        alpha[i] = 1e-4
        x = _cruise(alpha=alpha)
        g_loc = s.generalised_forces(x, u0, P)
        g_mss = s.generalised_forces(x, u0, dataclasses.replace(P, fin_model='mss'))
        z_loc, m_loc = g_loc['fins'][2], g_loc['fins'][4]
        z_mss, m_mss = g_mss['control'][2], g_mss['control'][4]
        assert z_loc == pytest.approx(z_mss, rel=1e-9)
        assert m_loc == pytest.approx(m_mss, rel=1e-9)
        assert g_loc['fins'][3] == pytest.approx(P.fin_y[i] * z_loc, rel=1e-12)
        assert g_mss['control'][3] == 0.0


def test_fin_in_uniform_orbital_flow_sees_the_analytic_angle():
    """Straight run at U0, water moving up at 0.1 m/s (w_f = -0.1, FRD) and aft at 0.05 m/s
    at every fin: each fin's angle of attack is atan2(0.1, U0 + 0.05) = 3.0415 deg (+ its
    deflection), its force -(rho/2) S C_La (c_u^2 + c_w^2) a, to 1e-12; with a pitch rate q
    the stern fin (x = -2.977 m) adds -x q to c_w: atan2(0.1 + 2.977 q, U0 + 0.05)."""
    flow = np.tile([-0.05, 0.0, -0.1], 4)
    nu = [U0, 0, 0, 0, 0, 0]
    c, a = s.fin_inflow(nu, flow, P)
    expect = math.atan2(0.1, U0 + 0.05)
    assert math.degrees(expect) == pytest.approx(3.0415, abs=1e-4)
    np.testing.assert_allclose(a, expect, rtol=0, atol=1e-15)
    alpha = np.array([0.02, -0.01, 0.03, 0.04])
    fz = s.fin_forces(nu, alpha, np.zeros(4), np.zeros(4), flow, 0.0, P)
    d = -np.array([1, 1, -1, -1]) * alpha
    k = 0.5 * P.rho * np.asarray(P.fin_lift_area)
    np.testing.assert_allclose(fz, -k * ((U0 + 0.05) ** 2 + 0.01) * (d + expect), rtol=1e-12)
    q = 0.03
    _, a = s.fin_inflow([U0, 0, 0, 0, q, 0], flow, P)
    assert a[0] == pytest.approx(math.atan2(0.1 - P.fin_x[0] * q, U0 + 0.05), abs=1e-15)
    # roll rate at the span: w + p y
    p_ = 0.1
    _, a = s.fin_inflow([U0, 0, 0, p_, 0, 0], np.zeros(12), P)
    np.testing.assert_allclose(a, np.arctan2(p_ * np.asarray(P.fin_y), U0), atol=1e-15)
    # the fins lift up (Fz < 0) in an upward flow: the flow pushes the vehicle up
    g = s.generalised_forces(_cruise(), s.input_vector(rpm=N0, v_flow=flow), P)
    assert g['fins'][2] < 0.0
    assert g['fins'][2] == pytest.approx(-(k.sum()) * ((U0 + 0.05) ** 2 + 0.01) * expect, rel=1e-12)


def test_constant_stern_plane_gives_the_linear_steady_state():
    """A constant 0.2 deg stern-plane trim held 200 s: the steady pitch angle, heave velocity,
    pitch rate and descent rate against the linear heave-pitch model of [3] (the simplified
    plant's VehicleParams.vertical_matrices with MSS's Zds, Mds): with q = 0,
    w = -Z_d / (U0 d11), theta = (U0 d21 w + M_d) / (zG W), z_dot = -U0 sin(theta) + w cos(theta).
    Tolerance: 0.2 % on theta, w, z_dot; |q| < 1e-6 rad/s."""
    vp = VehicleParams()
    _, d = vp.vertical_matrices()
    ds = math.radians(0.2)
    zd = P.q(2) * U0 ** 2 * P.Zds * ds
    md = P.q(3) * U0 ** 2 * P.Mds * ds
    w = -zd / (U0 * d[0][0])
    th = (U0 * d[1][0] * w + md) / (P.zG * P.W)
    zdot = -U0 * math.sin(th) + w * math.cos(th)
    _, xs = s.simulate(P, _cruise(eta=[0, 0, 5, 0, 0, 0]), 200.0, 0.1,
                       s.input_vector(delta_t=ds, rpm=N0))
    assert xs[-1, s.IX.THETA] == pytest.approx(th, rel=2e-3)
    assert xs[-1, s.IX.W] == pytest.approx(w, rel=2e-3)
    assert (xs[-1, s.IX.D] - xs[-11, s.IX.D]) / 1.0 == pytest.approx(zdot, rel=2e-3)
    assert abs(xs[-1, s.IX.Q]) < 1e-6
    assert math.degrees(th) == pytest.approx(-1.027, abs=1e-3)


def test_constant_rudder_gives_the_linear_steady_turn():
    """A constant 0.5 deg rudder held 150 s: steady yaw rate, sway and heel against the
    linear sway-roll-yaw model [2] (VehicleParams.lateral_matrices with MSS's Ydr, Ndr):
    U0 b [v p r] + [0, -zG W phi, 0] + U0^2 [Y_d, 0, N_d] = 0 with p = 0. Tolerance 1 %."""
    vp = VehicleParams()
    _, b = vp.lateral_matrices()
    b = np.array(b)
    dr = math.radians(0.5)
    yd, nd = P.q(2) * U0 ** 2 * P.Ydr * dr, P.q(3) * U0 ** 2 * P.Ndr * dr
    # unknowns v, r, phi: rows Y, K, N of U0 b [v 0 r] + [0, -zGW phi, 0] = -[yd, 0, nd]
    m = np.array([[U0 * b[0, 0], U0 * b[0, 2], 0.0],
                  [U0 * b[1, 0], U0 * b[1, 2], -P.zG * P.W],
                  [U0 * b[2, 0], U0 * b[2, 2], 0.0]])
    v, r, phi = np.linalg.solve(m, -np.array([yd, 0.0, nd]))
    _, xs = s.simulate(P, _cruise(eta=[0, 0, 5, 0, 0, 0]), 150.0, 0.1,
                       s.input_vector(delta_r=dr, rpm=N0))
    assert xs[-1, s.IX.R] == pytest.approx(r, rel=1e-2)
    assert xs[-1, s.IX.V] == pytest.approx(v, rel=1e-2)
    assert xs[-1, s.IX.PHI] == pytest.approx(phi, rel=1e-2)


@pytest.mark.parametrize('which,expect', [
    # nps-auv-ii.md, "MSS's own manoeuvres" (RK4 at 0.05 s, 1.832 m/s, no waves)
    ('turn', {'r_degs': (-3.1, 0.05), 'radius': (30.0, 0.5), 'heel': (1.7, 0.05)}),
    ('dive', {'theta5': (-3.6, 0.05), 'z5': (0.28, 0.01), 'theta10': (-6.7, 0.05), 'z10': (1.14, 0.01)}),
])
def test_msslike_reproduces_the_mss_manoeuvres(which, expect):
    """npsauv.m as written (msslike) against the published MSS manoeuvre figures of
    nps-auv-ii.md, within their printed rounding (tolerance = half the last digit, doubled):
    +10 deg rudder -> -3.1 deg/s, 30 m, 1.7 deg heel at steady state (120 s); +5 deg stern
    plane -> -3.6 deg, 0.28 m at 5 s and -6.7 deg, 1.14 m at 10 s."""
    x0 = _cruise(eta=[0, 0, 0, 0, 0, 0])
    if which == 'turn':
        _, xs = s.simulate(P_MSS, x0, 120.0, 0.05, s.input_vector(delta_r=math.radians(10), rpm=N0))
        r = xs[-1, s.IX.R]
        got = {'r_degs': math.degrees(r), 'radius': math.hypot(xs[-1, s.IX.U], xs[-1, s.IX.V]) / abs(r),
               'heel': math.degrees(xs[-1, s.IX.PHI])}
    else:
        _, xs = s.simulate(P_MSS, x0, 10.0, 0.05, s.input_vector(delta_t=math.radians(5), rpm=N0))
        got = {'theta5': math.degrees(xs[100, s.IX.THETA]), 'z5': xs[100, s.IX.D],
               'theta10': math.degrees(xs[200, s.IX.THETA]), 'z10': xs[200, s.IX.D]}
    for key, (value, tol) in expect.items():
        assert got[key] == pytest.approx(value, abs=tol), (key, got[key])


def test_heading_autopilot_turns_and_settles():
    """PD heading autopilot: a 30 deg heading step settles within 0.5 deg by 60 s with at
    most 10 % overshoot, the rudder never beyond 20 deg; heading error sign: positive
    rudder for psi > psi_d (Ndr < 0)."""
    hp = s.HeadingAutopilotParams()
    assert s.heading_autopilot(0.1, 0.0, 0.0, hp) > 0.0
    assert s.heading_autopilot(3.0, 0.0, -3.0, hp) < 0.0  # wraps: -3 - 3 -> +0.28 rad error
    plant = s.SixDofPlant(P, x0=_cruise(eta=[0, 0, 5, 0, 0, 0]), h=0.05, heading=hp,
                          psi_d=math.radians(30))
    psi, rud = [], []
    for _ in range(1200):
        x = plant.step(np.zeros(4), tc=0.05)
        psi.append(x[s.IX.PSI])
        rud.append(x[s.IX.DELTA_R])
    psi = np.degrees(psi)
    assert abs(psi[-1] - 30.0) < 0.5
    assert psi.max() < 33.0
    assert np.abs(rud).max() <= math.radians(20.0) + 1e-12


def test_depth_hold_returns_to_depth_without_rolling():
    """Depth hold on the stern planes (compiled stepper): from 6 m with z_d = 5 m the vehicle is within 0.1 m
    of 5 m after 300 s, never shallower than 4.8 m (overshoot < 20 %; measured 4.85 m), |pitch|
    below 1 deg (a slow loop), and the trim (common mode of fins 1 and 4) makes no roll
    moment (|K_fins| < 1e-9 N m)."""
    dh = s.DepthHold(z_d=5.0)
    plant = s.SixDofPlant(P, x0=_cruise(eta=[0, 0, 6, 0, 0, 0]), h=0.1, depth=dh)
    th, z = [], []
    for _ in range(3000):
        x = plant.step(np.zeros(4), tc=0.1)
        th.append(x[s.IX.THETA])
        z.append(x[s.IX.D])
    assert abs(x[s.IX.D] - 5.0) < 0.1
    assert min(z) > 4.8
    assert np.abs(np.degrees(th)).max() < 1.0
    g = s.generalised_forces(s.state_vector(nu=[U0, 0, 0, 0, 0, 0], delta_t=0.1, rpm=N0),
                             s.input_vector(rpm=N0), P)
    assert abs(g['fins'][3]) < 1e-9
    assert g['fins'][4] < 0.0  # positive trim: stern up, nose down


def test_parameters_and_sources():
    """Defaults equal the project's other copies of the same numbers; bad values give one
    line with the name, value and allowed range."""
    seed = FinLiftParams.seed_fins()
    mss = FinLiftParams.npsauv_mss()
    np.testing.assert_allclose(P.fin_lift_area, mss.lift_area, rtol=1e-12)
    np.testing.assert_allclose(P.fin_x, mss.x, rtol=1e-12)
    np.testing.assert_allclose(P.with_seed_fins().fin_lift_area, seed.lift_area, rtol=1e-12)
    assert P.with_seed_fins().fin_x == seed.x
    assert P.with_seed_fins().planes_kept and not P.with_seed_fins(keep_planes=False).planes_kept
    assert (P.a1, P.a2) == pytest.approx((FinParams().a1, FinParams().a2), rel=1e-12)
    vp = VehicleParams()
    for name in ('Yv', 'Yr', 'Kp', 'Nr', 'Zw', 'Zq', 'Mqdot', 'Zwdot', 'Ix', 'zG', 'W'):
        assert getattr(P, name) == getattr(vp, name), name
    assert P.Muq == vp.Mq and P.Muw == vp.Mw
    for f in dataclasses.fields(P):
        assert f.metadata['spec'].source, f.name
    with pytest.raises(PlantParamError, match=r'^SixDofParams\.rho = 100: allowed 900 <= SixDofParams\.rho <= 1100 \(kg/m\^3\)$'):
        dataclasses.replace(P, rho=100.0).validate()
    with pytest.raises(PlantParamError, match=r'^SixDofParams\.fin_model = .nope.: allowed local, mss$'):
        dataclasses.replace(P, fin_model='nope').validate()
    with pytest.raises(PlantParamError, match=r'SixDofParams\.fin_x\[1\] = 9'):
        dataclasses.replace(P, fin_x=(-2.0, 9.0, 2.0, -2.0)).validate()


def test_roll_release_decays_without_overshoot():
    """nps-auv-ii.md: a 5 deg roll released with no deflection decays without overshoot. Both
    readings: below 0.5 deg by 10 s, and the overshoot past zero below 0.5 % of the release
    (measured: 0.0043 deg, 0.09 %, from the sway-yaw coupling)."""
    for p in (P, P_MSS):
        x0 = _cruise(eta=[0, 0, 5, math.radians(5), 0, 0])
        _, xs = s.simulate(p, x0, 30.0, 0.05, s.input_vector(rpm=N0))
        phi = np.degrees(xs[:, s.IX.PHI])
        assert abs(phi[200]) < 0.5
        assert phi.min() > -0.005 * 5.0


def test_compiled_kernel_equals_the_reference():
    """sixdof_jit.deriv against f at 30 random states and inputs for each of the four
    readings (local / mss planes, Newton / MSS signs, flapping on), and sixdof_jit.rk4
    against rk4_step over 200 steps: 1e-12 relative to the largest component (the two are
    not bit-identical: the operation order differs)."""
    from auv_plant import sixdof_jit as sj
    rng = np.random.default_rng(11)
    variants = (P, P_MSS, dataclasses.replace(P.with_seed_fins(), flapping=True),
                P.with_seed_fins(keep_planes=False),
                dataclasses.replace(P, rigid_body='mss', crossflow='mss'))
    for p in variants:
        k = sj.pack(p)
        out = np.empty(s.N_STATE)
        for _ in range(30):
            x = s.state_vector(eta=rng.normal(0, 1, 6) * [5, 5, 2, 0.3, 0.3, 2] + [0, 0, 5, 0, 0, 0],
                               nu=np.array([U0, 0, 0, 0, 0, 0]) + rng.normal(0, 1, 6) * [0.3, 0.2, 0.2, 0.2, 0.1, 0.1],
                               alpha=rng.uniform(-0.3, 0.3, 4), omega=rng.uniform(-1, 1, 4),
                               delta_r=rng.uniform(-0.3, 0.3), delta_t=rng.uniform(-0.2, 0.2),
                               rpm=rng.uniform(0, 1500))
            u = s.input_vector(omegadot=rng.normal(0, 1, 4), delta_r=rng.uniform(-0.5, 0.5),
                               delta_t=rng.uniform(-0.5, 0.5), rpm=rng.uniform(0, 2000),
                               tau_ext=rng.normal(0, 100, 6), v_flow=rng.normal(0, 0.2, 12))
            ref = s.f(0.0, x, u, p)
            sj.deriv(x, u, k, out)
            np.testing.assert_allclose(out, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
        xr = x.copy()
        xc = x.copy()
        for _ in range(200):
            xr = s.rk4_step(xr, u, 0.01, p)
        sj.rk4(xc, u, 0.01, k, 200)
        np.testing.assert_allclose(xc, xr, rtol=0, atol=1e-12 * np.abs(xr).max())
    # the stepper: compiled and reference SixDofPlant with both autopilots, 2 s in 50 ms periods
    runs = []
    for compiled in (True, False):
        plant = s.SixDofPlant(P.with_seed_fins(), x0=_cruise(eta=[0, 0, 6, 0.1, 0, 0]), h=0.01,
                              heading=s.HeadingAutopilotParams(), psi_d=0.3,
                              depth=s.DepthHold(z_d=5.0), compiled=compiled)
        for _ in range(40):
            plant.step([0.1, -0.1, 0.05, 0.0], tau_wave=[0, 30, 20, 5, -10, 0],
                       v_flow=np.tile([0.0, 0.1, -0.05], 4), tc=0.05)
        runs.append(plant.x)
    np.testing.assert_allclose(runs[0], runs[1], rtol=0, atol=1e-11 * np.abs(runs[1]).max())


def test_kept_planes_see_the_orbital_flow_like_the_fins():
    """kept_planes_flow_wrench (the kept planes' lift on an external flow) against the default
    vehicle, whose fins are the planes, in the same small flow (w_f = +-1e-4 m/s, different
    at each plane): Z, K, M agree to 1e-6 relative (the fins' lift is exact in the angle,
    the kept planes' linear); zero when the planes are not kept."""
    flow = np.array([[0, 0, 1e-4], [0, 0, -0.5e-4], [0, 0, 0.8e-4], [0, 0, -1e-4]])
    g = s.generalised_forces(_cruise(), s.input_vector(rpm=N0, v_flow=flow), P)['fins']
    ps = P.with_seed_fins()
    assert np.allclose(s.plane_positions(ps), np.stack([P.fin_x, P.fin_y, np.zeros(4)], axis=1))
    w = s.kept_planes_flow_wrench([U0, 0, 0, 0, 0, 0], flow, ps)
    np.testing.assert_allclose(w[2:5], g[2:5], rtol=1e-6)
    assert np.abs(g[2:5]).min() > 0.0
    assert not np.any(s.kept_planes_flow_wrench([U0, 0, 0, 0, 0, 0], flow, P))
