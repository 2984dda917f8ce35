"""Steady fin lift at speed and the fin-authority bound (auv_core.fin_lift)."""
from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from scipy.optimize import linprog

from auv_core.fin_lift import FinLiftParams, fin_authority, lift_forces, lift_wrench
from auv_core.fins import FinParams, fin_wrench
from auv_core.errors import CoreParamError

DEG = math.pi / 180.0
U0 = 1.832
RHO = 1025.0


def test_small_angle_moment_is_the_hand_formula() -> None:
    """alpha = 1e-3 rad on one fin: Fz = s (rho/2) U^2 S C_La alpha, K = y Fz, M = -x Fz,
    S = 0.125 m^2, C_La = 1.8 pi AR/(1.8 + sqrt(AR^2 + 4)) = 0.7322 /rad at AR = 0.5
    (rel 1e-6: sin a cos a = a (1 - 2a^2/3))."""
    cla = 1.8 * math.pi * 0.5 / (1.8 + math.sqrt(0.25 + 4.0))
    assert cla == pytest.approx(0.7322, abs=1e-4)
    q = 0.5 * RHO * U0 ** 2 * 0.125 * cla * 1e-3
    assert q == pytest.approx(0.1574, abs=1e-4)  # N; 157 N per unit sin cos at U0
    for law in ('sincos', 'linear'):
        p = FinLiftParams.seed_fins(law)
        for fin, (x, y, s) in enumerate([(-2, 0.625, 1), (2, 0.625, 1), (2, -0.625, -1),
                                          (-2, -0.625, -1)]):
            a = np.zeros(4)
            a[fin] = 1e-3
            w = lift_wrench(a, U0, p)
            assert w[2] == pytest.approx(s * q, rel=1e-6)
            assert w[3] == pytest.approx(y * s * q, rel=1e-6)
            assert w[4] == pytest.approx(-x * s * q, rel=1e-6)
            assert w[0] == w[1] == w[5] == 0.0
    # 20 deg on one fin: 157.43 x sin 20 cos 20 = 50.60 N (docs/explanation/model.md: 51 N)
    f = lift_forces([20 * DEG, 0, 0, 0], U0, FinLiftParams())
    assert f[0] == pytest.approx(50.60, abs=0.01)


def test_seed_fins_equal_the_plant_steady_lift() -> None:
    """The default equals fins.fin_wrench with steady_lift=True and no flapping (1e-12)."""
    fins = dataclasses.replace(FinParams(), steady_lift=True)
    rng = np.random.default_rng(1)
    for _ in range(20):
        a = rng.uniform(-20 * DEG, 20 * DEG, 4)
        np.testing.assert_allclose(lift_wrench(a, U0, FinLiftParams()),
                                   fin_wrench(a, np.zeros(4), np.zeros(4), fins, u=U0),
                                   rtol=1e-12, atol=1e-12)


def test_mss_planes_reproduce_npsauv_coefficients() -> None:
    """Stern planes at delta (fin 1 at +d, fin 4 at -d: both push the same way) give
    |Z| = (rho/2) L^2 U^2 |Zds| d and |M| = (rho/2) L^3 U^2 |Mds| d; one bow fin gives
    |Zdb2| and |Mdb2| (linear law, rel 1e-12). No net roll from the pair (Kdb2 = 0)."""
    p = FinLiftParams.npsauv_mss('linear')
    d, L = 0.1, 5.3
    w = lift_wrench([d, 0, 0, -d], U0, p)
    assert abs(w[2]) == pytest.approx(0.5 * RHO * L ** 2 * U0 ** 2 * 0.073 * d, rel=1e-12)
    assert abs(w[4]) == pytest.approx(0.5 * RHO * L ** 3 * U0 ** 2 * 0.041 * d, rel=1e-12)
    assert w[3] == pytest.approx(0.0, abs=1e-9)
    w = lift_wrench([0, d, 0, 0], U0, p)
    assert abs(w[2]) == pytest.approx(0.5 * RHO * L ** 2 * U0 ** 2 * 0.013 * d, rel=1e-12)
    assert abs(w[4]) == pytest.approx(0.5 * RHO * L ** 3 * U0 ** 2 * 0.0035 * d, rel=1e-12)
    assert p.x[0] == pytest.approx(-2.977, abs=1e-3) and p.x[1] == pytest.approx(1.427,
                                                                                  abs=1e-3)


@pytest.mark.parametrize('params', [FinLiftParams.seed_fins(), FinLiftParams.npsauv_mss(),
                                    FinLiftParams.seed_fins('linear')])
def test_authority_is_the_max_over_a_grid_of_fin_angles(params) -> None:
    """roll_max and pitch_max equal the max |K|, |M| over a 9^4 grid of angles in +-20 deg
    (the grid holds the corners, rel 1e-12), and no grid point exceeds them; the pure
    bounds equal the max over the grid points with the other moment zero (1e-9)."""
    amax = 20 * DEG
    auth = fin_authority(params, U0, amax)
    g = np.linspace(-amax, amax, 9)
    A = np.array(list(itertools.product(g, repeat=4)))
    W = np.array([lift_wrench(a, U0, params) for a in A])
    K, M = W[:, 3], W[:, 4]
    assert np.abs(K).max() == pytest.approx(auth.roll_max, rel=1e-12)
    assert np.abs(M).max() == pytest.approx(auth.pitch_max, rel=1e-12)
    assert np.abs(M[np.abs(K) < 1e-9]).max() == pytest.approx(auth.pitch_max_pure, rel=1e-9)
    assert np.abs(K[np.abs(M) < 1e-9]).max() == pytest.approx(auth.roll_max_pure, rel=1e-9)
    assert lift_wrench(auth.roll_angles, U0, params)[3] == pytest.approx(auth.roll_max,
                                                                         rel=1e-12)
    assert lift_wrench(auth.pitch_angles, U0, params)[4] == pytest.approx(auth.pitch_max,
                                                                          rel=1e-12)


def test_pure_authority_lp_against_scipy_for_unequal_fins() -> None:
    """With unequal fins and arms, max K subject to M = 0 (and the converse) from the
    vertex enumeration equals scipy's linprog (rel 1e-7), and is below the free max."""
    p = FinLiftParams(lift_area=(0.3, 0.1, 0.2, 0.25), x=(-2.2, 1.8, 1.5, -2.0),
                      y=(0.7, 0.5, -0.6, -0.625))
    auth = fin_authority(p, 1.2, 15 * DEG)
    c, d = p.moment_rows(1.2)
    F = math.sin(15 * DEG) * math.cos(15 * DEG)
    for obj, eq, got, free in ((c, d, auth.roll_max_pure, auth.roll_max),
                               (d, c, auth.pitch_max_pure, auth.pitch_max)):
        res = linprog(-obj, A_eq=eq[None, :], b_eq=[0.0], bounds=[(-F, F)] * 4,
                      method='highs')
        assert res.success
        assert got == pytest.approx(-res.fun, rel=1e-7)
        assert got < free
    assert auth.roll_max == pytest.approx(F * np.abs(c).sum(), rel=1e-12)


def test_authority_numbers_and_speed_scaling() -> None:
    """Seed fins at U0, 20 deg: roll 126.5 N m, pitch 404.8 N m; MSS planes 960.8 and
    3950 N m; the bound scales with U^2 (0.5 m/s: (0.5/1.832)^2 of it, rel 1e-12)."""
    amax = 20 * DEG
    s = fin_authority(FinLiftParams(), U0, amax)
    assert (s.roll_max, s.pitch_max) == pytest.approx((126.49, 404.77), abs=0.01)
    m = fin_authority(FinLiftParams.npsauv_mss(), U0, amax)
    assert (m.roll_max, m.pitch_max) == pytest.approx((960.84, 3950.49), abs=0.01)
    s05 = fin_authority(FinLiftParams(), 0.5, amax)
    assert s05.roll_max == pytest.approx(s.roll_max * (0.5 / U0) ** 2, rel=1e-12)


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'rho': 0.0}, 'FinLiftParams.rho = 0: allowed 900 <= FinLiftParams.rho <= 1100 (kg/m^3)'),
    ({'lift_area': (0.1, -0.1, 0.1, 0.1)},
     'FinLiftParams.lift_area[1] = -0.1: allowed 0 <= FinLiftParams.lift_area[1] <= 10 (m^2/rad)'),
    ({'x': (0.0, 0.0)}, 'FinLiftParams.x = (0.0, 0.0): allowed a tuple of 4 numbers (fins 1..4)'),
    ({'law': 'cubic'}, "FinLiftParams.law = 'cubic': allowed sincos, linear"),
])
def test_bad_parameter_one_line(kwargs, message) -> None:
    with pytest.raises(CoreParamError) as err:
        dataclasses.replace(FinLiftParams(), **kwargs).validate()
    assert str(err.value) == message
    with pytest.raises(CoreParamError, match=r'^angle_max = 1'):
        fin_authority(FinLiftParams(), U0, 1.0)
