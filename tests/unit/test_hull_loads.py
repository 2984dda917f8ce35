"""Wave force and moment on the simplified hull [9]-[13] (auv_waves.HullWaveLoads)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.typing import NDArray

from auv_waves import (
    HullWaveLoads,
    LongCrestedSea,
    MomentArms,
    WaveParamError,
    WaveParams,
    regular_sea,
)
from auv_waves.hull import HullGeometry, View, column_quadrature, volume_quadrature
from support.core_defaults import general_wave_params

U0 = 1.832  # m/s
REST = np.array([U0, 0.0, 0.0, 0.0, 0.0, 0.0])  # steady surge only: no relative motion
ZERO = np.zeros(6)


# ----------------------------------------------------------------- brute-force reference
def _mid(n: int, lo: float, hi: float) -> tuple[NDArray[np.float64], float]:
    h = (hi - lo) / n
    return lo + (np.arange(n) + 0.5) * h, h


def brute_force(
    p: WaveParams, sea: LongCrestedSea, t: float, eta: NDArray[np.float64],
    nu: NDArray[np.float64], nu_dot: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """(drag, inertia_wave, inertia_body) by the definitions, on fine midpoint grids.

    Independent of the production path: kinematics point by point from
    LongCrestedSea.kinematics (no separable form), and midpoint rules in angle variables
    (x = a + R sin(phi) on the caps, y = rho sin(psi), z = h sin(chi)) that remove the
    square-root edges of the column lengths [10]. Inertia: C_M rho int (a_W - a_body) dV.
    Drag: C_D rho/2 |V| V dA per view, V the column-mean relative velocity along the view's
    axis, the column's mean taken over 40 (200 along x) points.
    """
    R, L = p.R, p.L
    c = R if p.height is None else 0.5 * p.height
    a = 0.5 * L - R
    psi0 = math.radians(p.heading_deg)
    cp, sp = math.cos(psi0), math.sin(psi0)
    CM = p.rho * np.array([p.C_M_axial, p.C_M, p.C_M])
    CD = 0.5 * p.rho * np.array([p.C_D_axial, p.C_D, p.C_D])
    nu_rel = np.array(nu, dtype=float)
    nu_rel[0] -= p.speed
    seed_arms = p.moment_arms is MomentArms.SEED

    def kin(rb: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        ned = np.stack([eta[0] + rb[:, 0] * cp - rb[:, 1] * sp,
                        eta[1] + rb[:, 0] * sp + rb[:, 1] * cp, eta[2] + rb[:, 2]], axis=1)
        v, acc = sea.kinematics(t, ned)
        rot = lambda q: np.stack([q[:, 0] * cp + q[:, 1] * sp,  # noqa: E731
                                  -q[:, 0] * sp + q[:, 1] * cp, q[:, 2]], axis=1)
        return rot(v), rot(acc)

    def rigid(rb: NDArray[np.float64], vec: NDArray[np.float64]) -> NDArray[np.float64]:
        return vec[None, :3] + np.cross(vec[None, 3:], rb)  # [13]: v + omega x r

    def wrench(rb: NDArray[np.float64], F: NDArray[np.float64]) -> NDArray[np.float64]:
        if seed_arms:
            mom = np.stack([rb[:, 1] * F[:, 2], -rb[:, 0] * F[:, 2], rb[:, 0] * F[:, 1]], 1)
        else:
            mom = np.cross(rb, F)
        return np.concatenate([F.sum(0), mom.sum(0)])

    xc, hx = _mid(120, -a, a)
    ph, hph = _mid(40, 0.0, 0.5 * math.pi)
    xs = np.concatenate([xc, a + R * np.sin(ph), -(a + R * np.sin(ph))])
    dxs = np.concatenate([np.full(xc.size, hx), R * np.cos(ph) * hph, R * np.cos(ph) * hph])
    rhos = np.concatenate([np.full(xc.size, R), R * np.cos(ph), R * np.cos(ph)])
    psi, hpsi = _mid(40, -0.5 * math.pi, 0.5 * math.pi)
    chi, hchi = _mid(40, -0.5 * math.pi, 0.5 * math.pi)
    colw = 0.5 * np.cos(chi) * hchi  # mean over a column z = h sin(chi): (1/2) int f cos dchi

    # inertia: volume
    I, PS, CH = np.meshgrid(np.arange(xs.size), psi, chi, indexing="ij")
    rx = rhos[I]
    hz = (c / R) * rx * np.cos(PS)
    rb = np.stack([xs[I].ravel(), (rx * np.sin(PS)).ravel(), (hz * np.sin(CH)).ravel()], 1)
    dV = (dxs[I] * rx * np.cos(PS) * hpsi * hz * np.cos(CH) * hchi).ravel()
    _, aw = kin(rb)
    iw = wrench(rb, CM * aw * dV[:, None])
    ib = -wrench(rb, CM * rigid(rb, np.asarray(nu_dot, float)) * dV[:, None])
    if not p.relative_acceleration:
        ib = np.zeros(6)

    I2, PS2 = np.meshgrid(np.arange(xs.size), psi, indexing="ij")
    rx2 = rhos[I2].ravel()
    views = []
    # plan view (heave), columns along z
    yp = rx2 * np.sin(PS2.ravel())
    hzp = (c / R) * rx2 * np.cos(PS2.ravel())
    rcp = np.stack([xs[I2].ravel(), yp, 0.0 * yp], 1)
    pts = np.repeat(rcp[:, None, :], chi.size, 1)
    pts[:, :, 2] = hzp[:, None] * np.sin(chi)[None, :]
    views.append((rcp, (dxs[I2].ravel() * rx2 * np.cos(PS2.ravel()) * hpsi), pts, colw, 2))
    # side view (sway), columns along y
    zs = (c / R) * rx2 * np.sin(PS2.ravel())
    rcs = np.stack([xs[I2].ravel(), 0.0 * zs, zs], 1)
    pts = np.repeat(rcs[:, None, :], chi.size, 1)
    pts[:, :, 1] = (rx2 * np.cos(PS2.ravel()))[:, None] * np.sin(chi)[None, :]
    views.append((rcs, dxs[I2].ravel() * (c / R) * rx2 * np.cos(PS2.ravel()) * hpsi, pts, colw, 1))
    # end view (surge), columns along x: y = R sin(psi), z = c cos(psi) sin(chi)
    PSe, CHe = np.meshgrid(psi, chi, indexing="ij")
    rce = np.stack([0.0 * PSe.ravel(), (R * np.sin(PSe)).ravel(),
                    (c * np.cos(PSe) * np.sin(CHe)).ravel()], 1)
    areae = (R * np.cos(PSe) * hpsi * c * np.cos(PSe) * np.cos(CHe) * hchi).ravel()
    hxe = (a + R * np.cos(PSe) * np.cos(CHe)).ravel()
    s, hs = _mid(200, -1.0, 1.0)
    pts = np.repeat(rce[:, None, :], s.size, 1)
    pts[:, :, 0] = hxe[:, None] * s[None, :]
    views.append((rce, areae, pts, np.full(s.size, 0.5 * hs), 0))
    drag = np.zeros(6)
    for rc, area, cpts, wts, axis in views:
        vw, _ = kin(cpts.reshape(-1, 3))
        vrel = (vw[:, axis].reshape(rc.shape[0], -1) * wts).sum(1)
        if p.relative_velocity:
            vrel = vrel - rigid(rc, nu_rel)[:, axis]
        F = np.zeros((rc.shape[0], 3))
        F[:, axis] = CD[axis] * np.abs(vrel) * vrel * area
        drag += wrench(rc, F)
    return drag, iw, ib


ETA = np.array([3.0, -2.0, 2.0, 0.0, 0.0, 0.0])
NU = np.array([U0 + 0.05, 0.1, -0.08, 0.05, 0.02, -0.03])
NU_DOT = np.array([0.01, 0.02, -0.03, 0.04, -0.02, 0.01])


@pytest.mark.parametrize(
    "kwargs",
    [
        {"encounter_deg": 45.0},
        {"encounter_deg": 120.0, "heading_deg": 30.0, "moment_arms": MomentArms.SEED},
        {"encounter_deg": 70.0, "height": 0.5},
    ],
    ids=["cross-45", "seed-arms-120-heading30", "table1-section-70"],
)
def test_production_agrees_with_brute_force(kwargs: dict[str, object]) -> None:
    """One regular wave (a = 0.5 m, w = 1.1 rad/s), moving and accelerating body at 2 m.

    Each part and the total within 1 % of the reference, for every component that is not
    zero by symmetry; the roll moment of the cross-product arms on the circular hull is
    (nearly) zero and is checked against a small absolute tolerance instead.
    """
    p = general_wave_params(**kwargs)  # type: ignore[arg-type]
    sea = regular_sea(0.5, 1.1, 0.3, math.radians(p.heading_deg + p.encounter_deg))
    model = HullWaveLoads(p, 0.01, sea=sea)
    parts = model.wrench_parts(2.0, ETA, NU, NU_DOT)
    ref = brute_force(p, sea, 2.0, ETA, NU, NU_DOT)
    got = (parts.drag, parts.inertia_wave, parts.inertia_body)
    for name, g, r in zip(("drag", "inertia_wave", "inertia_body"), got, ref):
        scale = np.max(np.abs(r))
        tol = np.maximum(0.01 * np.abs(r), 1e-5 * scale)
        assert np.all(np.abs(g - r) <= tol), (name, g, r)
        assert np.sum(np.abs(r) > 1e-3 * scale) >= 5, name  # nonzero components were tested
    total = model.wrench(2.0, ETA, NU, NU_DOT)
    assert np.allclose(total, sum(ref), rtol=0.01, atol=1e-5 * np.max(np.abs(total)))


def test_long_wave_inertia_tends_to_froude_krylov() -> None:
    """k -> 0: C_M rho int a_W dV -> C_M rho V a_W(centre); here C_M = 1 (pure Froude-Krylov).

    V = pi R^2 (L - 2R) + 4/3 pi R^3 = 3.90081 m^3. The error falls as (k L)^2.
    """
    p = general_wave_params(encounter_deg=45.0, C_M=1.0, C_M_axial=1.0)
    V = math.pi * 0.5**2 * (5.3 - 1.0) + 4.0 / 3.0 * math.pi * 0.5**3
    assert HullGeometry(0.5, 5.3).volume == pytest.approx(V, rel=1e-14)
    errors = []
    for period in (10.0, 20.0, 60.0):  # s; k = 0.040, 0.010, 0.0011 rad/m
        sea = regular_sea(1.0, 2.0 * math.pi / period, 0.25 * math.pi, math.radians(45.0))
        model = HullWaveLoads(p, 0.01, sea=sea)
        eta = np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0])
        iw = model.wrench_parts(0.0, eta, REST, ZERO).inertia_wave
        _, acc = sea.kinematics(0.0, [[0.0, 0.0, 5.0]])
        ratio = iw[:3] / (p.rho * V * acc[0])
        errors.append(np.max(np.abs(ratio - 1.0)))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-5  # T = 60 s (lambda = 5.6 km): ratio 1 within 1e-5
    assert errors[0] < 2e-3  # T = 10 s (lambda = 156 m)


def test_seed_arms_beam_roll_moment_is_exact() -> None:
    """SEED arms, beam sea: K = C_M rho a w^2 e^{-kd} k sin(al) int y^2 dV, exactly.

    e^{-kz} sin(ky) is harmonic in (y, z), so over each circular slice int y f dA keeps only
    the linear term k int y^2 dA. int y^2 dV = (L - 2R) pi R^4/4 + (4/15) pi R^5 = 0.237256 m^5.
    """
    p = general_wave_params(encounter_deg=90.0, moment_arms=MomentArms.SEED)
    iyy = (5.3 - 1.0) * math.pi * 0.5**4 / 4.0 + 4.0 / 15.0 * math.pi * 0.5**5
    for w in (0.6, 1.3, 2.0):
        k = w * w / 9.81
        model = HullWaveLoads(p, 0.01, sea=regular_sea(1.0, w, 0.0, 0.5 * math.pi))
        t = 0.5 * math.pi / w  # al = w t = pi/2
        K = model.wrench_parts(t, [0.0, 0.0, 5.0, 0, 0, 0], REST, ZERO).inertia_wave[3]
        assert K == pytest.approx(p.rho * p.C_M * w * w * math.exp(-5.0 * k) * k * iyy, rel=1e-9)


def test_cross_product_roll_inertia_vanishes_on_a_body_of_revolution() -> None:
    """Pressure on a surface of revolution has no moment about its axis: K_inertia = 0."""
    model = HullWaveLoads(general_wave_params(encounter_deg=90.0), 0.01)
    for t in (0.0, 3.3, 50.0):
        parts = model.wrench_parts(t, [0.0, 0.0, 5.0, 0, 0, 0], REST, ZERO)
        assert abs(parts.inertia_wave[3]) < 1e-9 * abs(parts.inertia_wave[2]) + 1e-9


@pytest.mark.parametrize("arms", list(MomentArms))
@pytest.mark.parametrize("gamma_deg", [0.0, 180.0])
def test_head_and_following_seas_give_no_roll(arms: MomentArms, gamma_deg: float) -> None:
    for height in (None, 0.5):
        p = general_wave_params(encounter_deg=gamma_deg, moment_arms=arms, height=height)
        model = HullWaveLoads(p, 0.01)
        for t in np.linspace(0.0, 100.0, 21):
            w = model.wrench(t, [U0 * t, 0.0, 5.0, 0, 0, 0], [U0, 0, 0.02, 0, 0.01, 0], ZERO)
            assert abs(w[3]) < 1e-9  # N m; |Z| is ~1e3 N
            assert abs(w[1]) < 1e-9 and abs(w[5]) < 1e-9  # no sway, no yaw either
            assert abs(w[2]) > 1.0


def test_beam_seas_give_a_roll_moment() -> None:
    """H13 = 1 m, depth 5 m, beam seas, 600 s: the roll moment's standard deviation.

    Seed arms ~18 N m (heave plan view); cross-product arms on the circular hull ~1.3 N m
    (drag only, the inertia roll cancels); Table I section (height 0.5 m) ~7 N m.
    """
    ts = np.arange(0.0, 600.0, 0.1)

    def roll_std(**kwargs: object) -> float:
        model = HullWaveLoads(general_wave_params(encounter_deg=90.0, **kwargs), 0.01)  # type: ignore[arg-type]
        return float(np.std([model.wrench(t, [U0 * t, 0, 5.0, 0, 0, 0], REST, ZERO)[3]
                             for t in ts]))

    assert roll_std(moment_arms=MomentArms.SEED) > 10.0
    assert roll_std() > 0.3
    assert roll_std(height=0.5) > 3.0


def test_body_moving_with_the_water_feels_no_drag_and_no_inertia() -> None:
    """A long wave (T = 200 s, k L = 5e-4) is uniform over the hull: a body translating with
    the water particle at its centre has zero relative velocity and acceleration. The
    steady surge U0 is not relative motion, so it is added on top."""
    for gamma in (45.0, 90.0):
        p = general_wave_params(encounter_deg=gamma)
        sea = regular_sea(1.0, 2.0 * math.pi / 200.0, 0.4, math.radians(gamma))
        model = HullWaveLoads(p, 0.01, sea=sea)
        eta = np.array([0.0, 0.0, 3.0, 0.0, 0.0, 0.0])
        v, a = sea.kinematics(10.0, [[0.0, 0.0, 3.0]])
        nu = np.concatenate([v[0] + [U0, 0.0, 0.0], np.zeros(3)])
        nu_dot = np.concatenate([a[0], np.zeros(3)])
        moving = model.wrench_parts(10.0, eta, nu, nu_dot)
        still = model.wrench_parts(10.0, eta, REST, ZERO)
        assert np.max(np.abs(still.drag[:3])) > 1.0
        assert np.max(np.abs(moving.drag)) < 1e-6 * np.max(np.abs(still.drag))
        assert np.max(np.abs(moving.inertia)) < 1e-3 * np.max(np.abs(still.inertia))


def test_steady_surge_gives_no_drag_and_flags_switch_off_body_motion() -> None:
    sea = regular_sea(0.0, 1.0, 0.0, 0.0)  # calm water
    model = HullWaveLoads(general_wave_params(), 0.01, sea=sea)
    assert np.max(np.abs(model.wrench(0.0, [0, 0, 5.0, 0, 0, 0], [U0, 0, 0, 0, 0, 0], ZERO))) < 1e-9
    # in calm water a heaving body (w = 0.1 m/s) feels the drag C_D rho/2 |w| w A_plan, upward
    w = model.wrench(0.0, [0, 0, 5.0, 0, 0, 0], [U0, 0, 0.1, 0, 0, 0], ZERO)
    a_plan = 2 * 0.5 * (5.3 - 1.0) + math.pi * 0.5**2
    assert w[2] == pytest.approx(-0.5 * 1025.0 * 1.0 * 0.01 * a_plan, rel=1e-12)
    off = HullWaveLoads(general_wave_params(relative_velocity=False, relative_acceleration=False), 0.01,
                        sea=sea)
    assert np.max(np.abs(off.wrench(0.0, [0, 0, 5.0, 0, 0, 0], NU, NU_DOT))) < 1e-9


def test_body_inertia_matches_analytic_added_mass() -> None:
    """-inertia_body = C_M rho V a for a translation; roll: C_M rho int (y^2 + z^2) dV."""
    model = HullWaveLoads(general_wave_params(), 0.01)
    A = model.added_inertia
    V = model.volume
    assert A[0, 0] == pytest.approx(1025.0 * 1.054 * V, rel=1e-12)
    assert A[2, 2] == pytest.approx(1025.0 * 2.0 * V, rel=1e-12)
    iyy = (5.3 - 1.0) * math.pi * 0.5**4 / 4.0 + 4.0 / 15.0 * math.pi * 0.5**5
    assert A[3, 3] == pytest.approx(1025.0 * 2.0 * 2.0 * iyy, rel=1e-12)
    assert np.allclose(A, A.T, rtol=0.0, atol=1e-9 * A[3, 3])


def test_wrench_is_deterministic_and_matches_its_parts() -> None:
    p = general_wave_params(seed=11, encounter_deg=60.0)
    m1, m2 = HullWaveLoads(p, 0.001), HullWaveLoads(p, 0.001)
    for t in (0.0, 1.234, 987.6):
        w1 = m1.wrench(t, ETA, NU, NU_DOT)
        assert w1.shape == (6,) and w1.dtype == np.float64
        assert np.array_equal(w1, m1.wrench(t, ETA, NU, NU_DOT))
        assert np.array_equal(w1, m2.wrench(t, ETA, NU, NU_DOT))
        total = m1.wrench_parts(t, ETA, NU, NU_DOT).total
        assert np.allclose(total, w1, rtol=1e-12, atol=1e-12 * np.max(np.abs(w1)))


def test_quadratures_are_exact_for_volume_and_areas() -> None:
    for height in (None, 0.5):
        g = HullGeometry(0.5, 5.3, height)
        _, w = volume_quadrature(g, 16, 8, 16)
        assert w.sum() == pytest.approx(g.volume, rel=1e-13)
        plan = column_quadrature(g, View.PLAN, 8, 6, 6)
        side = column_quadrature(g, View.SIDE, 8, 6, 6)
        end = column_quadrature(g, View.END, 8, 6, 6)
        c = g.c
        assert plan.area.sum() == pytest.approx(2 * 0.5 * 4.3 + math.pi * 0.25, rel=1e-13)
        assert side.area.sum() == pytest.approx((2 * 0.5 * 4.3 + math.pi * 0.25) * c / 0.5,
                                                rel=1e-13)
        assert end.area.sum() == pytest.approx(math.pi * 0.5 * c, rel=1e-13)
        for cq in (plan, side, end):  # the seed's column lengths [10] add up to V
            assert cq.volume() == pytest.approx(g.volume, rel=5e-3)
            assert np.all(g.contains(cq.centres))
    assert HullGeometry(0.5, 5.3, 0.5).volume == pytest.approx(HullGeometry().volume / 2, rel=1e-14)


def test_bad_dt_and_params_raise_one_line() -> None:
    with pytest.raises(WaveParamError, match=r"^dt = 0\.0 s is out of range"):
        HullWaveLoads(general_wave_params(), 0.0)
    with pytest.raises(WaveParamError, match=r"^dt = 0\.6 s is out of range: must be < pi/"):
        HullWaveLoads(general_wave_params(), 0.6)  # w_max = 5.94 rad/s, Nyquist needs dt < 0.53 s
    with pytest.raises(WaveParamError, match=r"^R = 0: allowed 0 < R <= 5 \(m\)$"):
        HullWaveLoads(general_wave_params(R=0.0), 0.01)


def test_wrench_and_elevation_share_one_evaluation_of_the_sea():
    """The wave node's combined call: the same wrench bit for bit, the elevation to rounding."""
    from auv_waves.loads import HullWaveLoads

    model = HullWaveLoads(general_wave_params(encounter_deg=45.0, seed=3), 1e-3)
    rng = np.random.default_rng(5)
    for k in range(20):
        t = 0.37 * k
        eta = [1.832 * t, 0.1 * k, 5.0 + 0.01 * k, 0.01, -0.02, 0.0]
        nu = [1.832, *rng.normal(scale=0.05, size=5)]
        nd = rng.normal(scale=0.1, size=6)
        w, zeta = model.wrench_and_elevation(t, eta, nu, nd)
        assert np.array_equal(w, model.wrench(t, eta, nu, nd))
        assert zeta == pytest.approx(float(model.elevation(t, eta[0], eta[1])), abs=1e-12)


# ----------------------------------------------------------------- depth reference
def _random_states(n: int, depth: float, seed: int = 11):
    rng = np.random.default_rng(seed)
    for k in range(n):
        t = 0.53 * k + 0.1
        eta = np.array([U0 * t, rng.normal(scale=0.3), depth, *rng.normal(scale=0.02, size=3)])
        nu = np.array([U0, *rng.normal(scale=0.05, size=5)])
        nd = rng.normal(scale=0.1, size=6)
        yield t, eta, nu, nd


@pytest.mark.parametrize("arms", [MomentArms.SEED, MomentArms.CROSS_PRODUCT])
@pytest.mark.parametrize("gamma_deg,depth", [(45.0, 5.0), (90.0, 10.0), (135.0, 2.25)])
def test_nominal_depth_equals_actual_at_that_depth_bit_for_bit(arms, gamma_deg, depth) -> None:
    """NOMINAL at h_B = d is ACTUAL with eta[2] = d, bit for bit (wrench, parts, elevation)."""
    from auv_waves import DepthReference

    base = general_wave_params(encounter_deg=gamma_deg, seed=2, moment_arms=arms)
    actual = HullWaveLoads(base, 1e-3)
    nominal = HullWaveLoads(general_wave_params(encounter_deg=gamma_deg, seed=2, moment_arms=arms,
                                       depth_reference=DepthReference.NOMINAL,
                                       nominal_depth=depth), 1e-3)
    for t, eta, nu, nd in _random_states(12, depth):
        assert np.array_equal(nominal.wrench(t, eta, nu, nd), actual.wrench(t, eta, nu, nd))
        w_n, z_n = nominal.wrench_and_elevation(t, eta, nu, nd)
        w_a, z_a = actual.wrench_and_elevation(t, eta, nu, nd)
        assert np.array_equal(w_n, w_a) and z_n == z_a
        pn, pa = nominal.wrench_parts(t, eta, nu, nd), actual.wrench_parts(t, eta, nu, nd)
        for name in ("drag", "inertia_wave", "inertia_body"):
            assert np.array_equal(getattr(pn, name), getattr(pa, name)), name
        assert np.array_equal(nominal.column_velocity(t, eta), actual.column_velocity(t, eta))


def test_nominal_depth_ignores_the_actual_depth() -> None:
    """With NOMINAL, eta[2] enters nowhere: the wrench is the same at any actual depth,
    while ACTUAL changes with it (and the body motion still changes both)."""
    from auv_waves import DepthReference

    nominal = HullWaveLoads(general_wave_params(encounter_deg=90.0, seed=4,
                                       depth_reference=DepthReference.NOMINAL, nominal_depth=5.0),
                            1e-3)
    actual = HullWaveLoads(general_wave_params(encounter_deg=90.0, seed=4), 1e-3)
    for t, eta, nu, nd in _random_states(8, 5.0, seed=3):
        ref = nominal.wrench(t, eta, nu, nd)
        for d in (0.6, 3.0, 4.9, 7.5, 40.0):
            moved = eta.copy()
            moved[2] = d
            assert np.array_equal(nominal.wrench(t, moved, nu, nd), ref)
            assert not np.array_equal(actual.wrench(t, moved, nu, nd), actual.wrench(t, eta, nu, nd))
        assert not np.array_equal(nominal.wrench(t, eta, nu * 1.1, nd), ref)  # relative motion kept


def test_depth_reference_parse_mapping_and_validation() -> None:
    from auv_waves import DepthReference

    # the core default is the paper's fixed depth h_B = 5 m (seed section 6; one place: WaveParams)
    assert WaveParams().depth_reference is DepthReference.NOMINAL
    assert WaveParams().nominal_depth == 5.0
    assert DepthReference.parse("Nominal") is DepthReference.NOMINAL
    assert DepthReference.parse("actual") is DepthReference.ACTUAL
    p = WaveParams.from_mapping({"depth_reference": "nominal", "nominal_depth": 10})
    assert p.depth_reference is DepthReference.NOMINAL and p.nominal_depth == 10.0
    assert WaveParams.from_mapping({"depth_reference": "actual", "nominal_depth": None}).nominal_depth is None
    with pytest.raises(WaveParamError, match=r"^depth_reference = 'fixed': allowed nominal, actual$"):
        WaveParams.from_mapping({"depth_reference": "fixed"})
    with pytest.raises(WaveParamError, match=r"^nominal_depth = none: allowed > R = 0\.5 \(m\) when "
                                             r"depth_reference = nominal$"):
        WaveParams(depth_reference=DepthReference.NOMINAL, nominal_depth=None).validate()
    with pytest.raises(WaveParamError, match=r"^nominal_depth = 0\.5: allowed > R = 0\.5 \(m\)$"):
        WaveParams(depth_reference=DepthReference.NOMINAL, nominal_depth=0.5).validate()
    with pytest.raises(WaveParamError, match=r"^nominal_depth = -5: allowed 0 < nominal_depth <= 10000 \(m\)"):
        WaveParams.from_mapping({"depth_reference": "nominal", "nominal_depth": -5})
    with pytest.raises(WaveParamError, match=r"^nominal_depth = nan: allowed 0 < nominal_depth"):
        HullWaveLoads(WaveParams(depth_reference=DepthReference.NOMINAL,
                                 nominal_depth=float("nan")), 1e-3)
    with pytest.raises(WaveParamError, match=r"^nominal_depth = 'deep': allowed 0 < nominal_depth"):
        WaveParams.from_mapping({"depth_reference": "nominal", "nominal_depth": "deep"})
    with pytest.raises(WaveParamError, match=r"^depth_reference = 'nominal': allowed nominal, actual$"):
        WaveParams(depth_reference="nominal", nominal_depth=5.0).validate()  # type: ignore[arg-type]
