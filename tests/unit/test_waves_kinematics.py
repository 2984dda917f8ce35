"""Airy deep-water kinematics [5]-[7], depth attenuation and encounter frequency (auv_waves)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_waves import HullWaveLoads, PhaseReference, encounter_frequency, regular_sea
from auv_waves.sea import depth_attenuation, sea_from_params, wave_number
from support.core_defaults import general_wave_params

G = 9.81  # m/s^2


def test_depth_attenuation_hand_values() -> None:
    # w = 1 rad/s: k = w^2/g = 1/9.81 = 0.1019368 rad/m
    #   h = 5 m:  exp(-0.509684) = 0.6006854;  h = 10 m: exp(-1.019368) = 0.3608229
    k = float(wave_number(1.0))
    assert k == pytest.approx(0.1019368, rel=1e-6)
    assert float(depth_attenuation(k, 5.0)) == pytest.approx(0.6006854, rel=1e-6)
    assert float(depth_attenuation(k, 10.0)) == pytest.approx(0.3608229, rel=1e-6)


def test_particle_kinematics_hand_values() -> None:
    # a = 0.5 m, w = 1.2 rad/s, waves travelling north (beta = 0), point at 5 m depth.
    # k = 1.44/9.81 = 0.1467890 rad/m; exp(-5 k) = exp(-0.7339450) = 0.4800116.
    # At t = 0, x = 0 and eps = 0 the phase is 0 (crest above):
    #   u_N = a w e^{-kz} = 0.5 * 1.2 * 0.4800116 = 0.2880070 m/s, w_D = 0,
    #   du_N/dt = 0, dw_D/dt = a w^2 e^{-kz} = 0.5 * 1.44 * 0.4800116 = 0.3456084 m/s^2
    # (crest: the particle moves with the wave, and accelerates downwards).
    sea = regular_sea(0.5, 1.2, 0.0, 0.0)
    v, a = sea.kinematics(0.0, [[0.0, 0.0, 5.0]])
    assert v[0] == pytest.approx([0.2880070, 0.0, 0.0], rel=1e-6, abs=1e-12)
    assert a[0] == pytest.approx([0.0, 0.0, 0.3456084], rel=1e-6, abs=1e-12)
    # a quarter period later (phase pi/2): w_D = a w e^{-kz} (down), du_N = -a w^2 e^{-kz}
    v, a = sea.kinematics(0.5 * math.pi / 1.2, [[0.0, 0.0, 5.0]])
    assert v[0] == pytest.approx([0.0, 0.0, 0.2880070], rel=1e-6, abs=1e-12)
    assert a[0] == pytest.approx([-0.3456084, 0.0, 0.0], rel=1e-6, abs=1e-12)
    assert float(sea.elevation(0.0)) == pytest.approx(0.5, rel=1e-15)


def test_kinematics_are_consistent() -> None:
    """Acceleration = d/dt velocity, w_D(z=0) = -d zeta/dt, div v = 0, direction beta."""
    sea = sea_from_params(general_wave_params(encounter_deg=30.0, heading_deg=20.0, seed=4))
    beta = math.radians(50.0)
    assert sea.direction == pytest.approx(beta, rel=1e-15)
    rng = np.random.default_rng(0)
    pts = rng.uniform([-20.0, -20.0, 0.0], [20.0, 20.0, 8.0], size=(20, 3))
    t, h = 13.7, 1e-4
    v, a = sea.kinematics(t, pts)
    dvdt = (sea.velocity(t + h, pts) - sea.velocity(t - h, pts)) / (2 * h)
    assert np.allclose(a, dvdt, rtol=0.0, atol=1e-7)
    # horizontal velocity lies along beta
    assert np.allclose(v[:, 1] * math.cos(beta), v[:, 0] * math.sin(beta), atol=1e-14)
    # at the surface the downward velocity is minus the rate of rise of the elevation
    surf = pts.copy()
    surf[:, 2] = 0.0
    dzdt = (sea.elevation(t + h, surf[:, 0], surf[:, 1])
            - sea.elevation(t - h, surf[:, 0], surf[:, 1])) / (2 * h)
    assert np.allclose(sea.velocity(t, surf)[:, 2], -dzdt, rtol=0.0, atol=1e-7)
    # incompressible: du/dx + dv/dy + dw/dz = 0 (central differences, step 1 mm)
    div = np.zeros(len(pts))
    for axis in range(3):
        e = np.zeros(3)
        e[axis] = 1e-3
        div += (sea.velocity(t, pts + e)[:, axis] - sea.velocity(t, pts - e)[:, axis]) / 2e-3
    assert np.allclose(div, 0.0, atol=1e-6)
    # deep water: k = w^2/g, attenuation e^{-kz}
    assert np.allclose(sea.k, sea.omega**2 / G, rtol=1e-15)


def test_encounter_frequency_hand_values() -> None:
    # w_e = w - (w^2/g) U cos(gamma)
    # w = 1 rad/s, U = 2 m/s: head (180): 1 + 2/9.81 = 1.2038736; following (0): 0.7961264;
    # beam (90): 1; 45 deg: 1 - (2/9.81) 0.7071068 = 0.8558396
    # w = 0.8 rad/s, U = 1.832 m/s, 135 deg: 0.8 + 0.0652406 * 1.832 * 0.7071068 = 0.8845126
    assert float(encounter_frequency(1.0, 2.0, math.pi)) == pytest.approx(1.2038736, rel=1e-7)
    assert float(encounter_frequency(1.0, 2.0, 0.0)) == pytest.approx(0.7961264, rel=1e-7)
    assert float(encounter_frequency(1.0, 2.0, 0.5 * math.pi)) == pytest.approx(1.0, rel=1e-12)
    assert float(encounter_frequency(1.0, 2.0, math.radians(45))) == pytest.approx(0.8558396, rel=1e-7)
    assert float(encounter_frequency(0.8, 1.832, math.radians(135))) == pytest.approx(0.8845126,
                                                                                     rel=1e-7)


@pytest.mark.parametrize("gamma_deg", [0.0, 45.0, 135.0, 180.0])
def test_moving_vehicle_sees_encounter_frequency(gamma_deg: float) -> None:
    """On the track n = U t (heading north) the elevation is a cos(w_e t + eps)."""
    U, w, a, eps = 1.832, 1.1, 0.4, 0.3
    gamma = math.radians(gamma_deg)
    sea = regular_sea(a, w, eps, gamma)  # heading 0: beta = gamma
    t = np.linspace(0.0, 300.0, 3001)
    we = float(encounter_frequency(w, U, gamma))
    assert np.allclose(sea.elevation(t, U * t, 0.0), a * np.cos(we * t + eps), atol=1e-10)


def test_nominal_track_equals_odometry_on_the_track() -> None:
    common = dict(encounter_deg=135.0, heading_deg=25.0, seed=2)
    odo = HullWaveLoads(general_wave_params(**common), 0.01)
    track = HullWaveLoads(general_wave_params(phase_reference=PhaseReference.NOMINAL_TRACK, **common), 0.01)
    U, psi0 = 1.832, math.radians(25.0)
    nu = np.array([U, 0.01, -0.02, 0.0, 0.01, 0.0])
    for t in (0.0, 10.0, 123.4):
        eta_track = np.array([U * t * math.cos(psi0), U * t * math.sin(psi0), 5.0, 0.0, 0.0, psi0])
        eta_else = np.array([-40.0, 7.0, 5.0, 0.0, 0.0, psi0])
        w_odo = odo.wrench(t, eta_track, nu, np.zeros(6))
        assert np.allclose(track.wrench(t, eta_else, nu, np.zeros(6)), w_odo, rtol=1e-9,
                           atol=1e-9 * np.max(np.abs(w_odo)))
