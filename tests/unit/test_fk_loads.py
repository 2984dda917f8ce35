"""Froude-Krylov + diffraction hull loads (auv_waves.fk_loads) against analytic results."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_plant import sixdof
from auv_waves.fk_loads import FKLoadParams, FroudeKrylovLoads, rotation_zyx
from auv_waves.params import WaveParamError
from auv_waves.sea import irregular_sea, regular_sea


def _analytic_acc(sea, t, p):
    """Deep-water regular-wave acceleration at one NED point p, written out (sea.py [7])."""
    a, w, k, eps, beta = sea.amplitude[0], sea.omega[0], sea.k[0], sea.phase[0], sea.direction
    X = p[0] * math.cos(beta) + p[1] * math.sin(beta)
    th = w * t - k * X + eps
    att = math.exp(-k * p[2])
    du = -a * w * w * att * math.sin(th)
    return np.array([du * math.cos(beta), du * math.sin(beta), a * w * w * att * math.cos(th)])


def test_sphere_held_fixed_gets_the_analytic_froude_krylov_force():
    """A sphere (L = 2R) held fixed in a regular deep-water wave (lambda = 10 m, 2 m deep),
    Froude-Krylov only (C_a = 0): each component of the wave acceleration is a harmonic
    function, so its volume integral is V times its value at the centre (mean-value theorem):
    F = rho V a_W(centre) exactly. Tolerance 1e-9 of |F|, at four times and two headings."""
    R = 0.8
    p = FKLoadParams(R=R, L=2 * R, C_at=0.0, C_ax=0.0, n_axial=1, n_radial=12, n_azimuth=24)
    omega = math.sqrt(9.81 * 2 * math.pi / 10.0)
    for beta in (0.0, 1.0):
        sea = regular_sea(0.5, omega, phase=0.3, direction=beta)
        loads = FroudeKrylovLoads(sea, p)
        for t in (0.0, 0.7, 1.9, 3.2):
            eta = [1.0, -2.0, 2.0, 0.1, -0.2, 0.4]
            f = loads.wrench(t, eta)
            rot = rotation_zyx(*eta[3:])
            expect = 1025.0 * (4.0 / 3.0 * math.pi * R ** 3) * (rot.T @ _analytic_acc(sea, t, eta[:3]))
            assert np.abs(f[:3] - expect).max() <= 1e-9 * np.linalg.norm(expect)


def test_long_wave_gives_rho_v_one_plus_ca_and_no_moment():
    """The hull in a very long wave (w = 0.002 rad/s, k L = 2e-6: uniform over the hull):
    F = rho V (1 + C_a) a_W in each axis and M = 0 (a uniform acceleration has no moment about
    the centre of buoyancy when the moment is the cross product). Tolerance 1e-6 relative."""
    p = FKLoadParams()
    sea = regular_sea(5000.0, 0.002, phase=0.4, direction=math.radians(60))
    loads = FroudeKrylovLoads(sea, p)
    eta = [0.0, 0.0, 5.0, 0.0, 0.0, math.radians(20)]
    a = rotation_zyx(*eta[3:]).T @ _analytic_acc(sea, 1.0, eta[:3])
    f = loads.wrench(1.0, eta)
    expect = 1025.0 * p.volume * (1.0 + np.array([p.C_ax, p.C_at, p.C_at])) * a
    np.testing.assert_allclose(f[:3], expect, rtol=1e-6, atol=1e-9 * np.linalg.norm(expect))
    assert np.abs(f[3:]).max() <= 1e-6 * np.linalg.norm(expect) * p.L


def test_axisymmetric_hull_has_no_wave_roll_moment():
    """K = int (y dFz - z dFy) = rho (1 + C_at) int d(phi_t)/d(angle about x) dV = 0 on a
    body of revolution about x (isotropic C_at): at 5 m in beam seas with the paper's
    irregular sea, |K| <= 1e-9 of |Y| x R at ten times, while Y itself is of order kN."""
    sea = irregular_sea(1.0, 3.86, 100, 0.8, 4.5, seed=1, direction=math.pi / 2)
    loads = FroudeKrylovLoads(sea, FKLoadParams.from_sixdof(sixdof.SixDofParams()))
    ymax = 0.0
    for t in np.linspace(0.0, 30.0, 10):
        w = loads.wrench(t, [0, 0, 5.0, 0, 0, 0])
        assert abs(w[3]) <= 1e-9 * abs(w[1]) * 0.5 + 1e-9
        ymax = max(ymax, abs(w[1]))
    assert ymax > 300.0


def test_diffraction_is_the_plants_added_mass_counted_once():
    """from_sixdof(): the long-wave diffraction force equals the 6-DOF's own added mass times
    the flow acceleration (sway -(rho/2)L^3 Y'vdot = 4196 kg, surge -(rho/2)L^3 X'udot), i.e.
    the same number as in its mass matrix M_A, once; 1e-12 relative."""
    p6 = sixdof.SixDofParams()
    p = FKLoadParams.from_sixdof(p6)
    ma = sixdof.mass_matrix(p6) - np.block([[p6.mass * np.eye(3), np.zeros((3, 3))],
                                             [np.zeros((3, 3)), np.zeros((3, 3))]])
    assert p.rho * p.volume * p.C_at == pytest.approx(ma[1, 1], rel=1e-12)
    assert p.rho * p.volume * p.C_ax == pytest.approx(ma[0, 0], rel=1e-12)
    assert ma[1, 1] == pytest.approx(4196.4, abs=0.5)
    assert p.C_at == pytest.approx(1.050, abs=1e-3)


def test_flow_at_the_fins_and_errors():
    """flow_at gives the body-frame orbital velocity at body points (analytic, 1e-12), and a
    bad parameter gives one line."""
    sea = regular_sea(0.5, 1.6, phase=0.2, direction=math.pi / 2)
    loads = FroudeKrylovLoads(sea)
    eta = [3.0, 1.0, 5.0, 0.05, 0.02, 0.3]
    pts = np.array([[-2.977, 0.625, 0.0], [1.427, -0.625, 0.0]])
    v = loads.flow_at(2.0, eta, pts)
    rot = rotation_zyx(*eta[3:])
    for i, r in enumerate(pts):
        pe = np.asarray(eta[:3]) + rot @ r
        a, w, k = 0.5, 1.6, 1.6 ** 2 / 9.81
        th = w * 2.0 - k * pe[1] + 0.2
        att = math.exp(-k * pe[2])
        vn = np.array([0.0, a * w * att * math.cos(th), a * w * att * math.sin(th)])
        np.testing.assert_allclose(v[i], rot.T @ vn, rtol=1e-12, atol=1e-14)
    with pytest.raises(WaveParamError, match=r'^FKLoadParams\.C_at = -1: allowed 0 <= FKLoadParams\.C_at <= 10 \(1\)$'):
        FKLoadParams(C_at=-1.0).validate()


def test_uncontrolled_roll_is_within_a_factor_two_of_the_sway_coupling_estimate():
    """Issue 23: the fins-fixed roll at 5 m in beam seas must be within a factor 2 of the
    bench's sway-coupling estimate, 0.10 deg^2 (docs/results.md 13.1). The linearised 6-DOF
    with these loads (tools/sixdof_roll_check.py linear, component by component) gives
    0.105 deg^2 from the hull alone and 0.084 deg^2 with the fins' orbital lift; the bounds
    are 0.05..0.20 deg^2, and the hull-only figure within 10 % of 0.10 (it is the same
    mechanism: the hull's wave roll moment is zero, test above)."""
    import argparse
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / 'tools' / 'sixdof_roll_check.py'
    spec = importlib.util.spec_from_file_location('sixdof_roll_check', path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    for no_flow, (lo, hi) in ((True, (0.09, 0.11)), (False, (0.05, 0.20))):
        args = argparse.Namespace(depth=5.0, encounter=90.0, fins='mss', no_fin_flow=no_flow)
        var_roll, _ = mod.linear(args)
        assert lo <= var_roll <= hi, (no_flow, var_roll)


def test_existing_compiled_loads_reproduce_it_when_configured():
    """The integration path needs no new kernel: auv_waves.loads.HullWaveLoads (compiled,
    ~5 us) with C_D = C_D_axial = 0, C_M = 1 + C_at, C_M_axial = 1 + C_ax, no relative
    acceleration, cross-product arms and the actual depth gives the same wrench as
    FroudeKrylovLoads.from_sixdof at level attitude (the old loads keep the hull grid at the
    nominal orientation; linear theory): 1e-9 of the largest component, 45/90/135 deg,
    along the moving vehicle's track."""
    from auv_waves.loads import HullWaveLoads
    from auv_waves.params import DepthReference, MomentArms, PhaseReference, WaveParams
    from auv_waves.sea import sea_from_params

    fk = FKLoadParams.from_sixdof(sixdof.SixDofParams())
    for enc in (45.0, 90.0, 135.0):
        wp = WaveParams(encounter_deg=enc, C_D=0.0, C_D_axial=0.0, C_M=1 + fk.C_at,
                        C_M_axial=1 + fk.C_ax, relative_acceleration=False,
                        relative_velocity=False, moment_arms=MomentArms.CROSS_PRODUCT,
                        depth_reference=DepthReference.ACTUAL,
                        phase_reference=PhaseReference.ODOMETRY)
        old = HullWaveLoads(wp, 0.001)
        new = FroudeKrylovLoads(sea_from_params(wp), fk)
        for t in np.linspace(0.0, 40.0, 11):
            eta = [1.832 * t, 0.3, 5.0 + 0.1 * math.sin(t), 0.0, 0.0, 0.0]
            a = old.wrench(t, eta, [1.832, 0.1, -0.05, 0.02, 0.01, 0.0], np.ones(6))
            b = new.wrench(t, eta)
            assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max()
