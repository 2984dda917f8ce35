"""auv_core.frames: NED/FRD (cores) <-> ENU/FLU (REP-103 topics)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_core.frames import (
    enu_to_ned,
    euler_ned_to_quaternion_enu,
    euler_zyx_to_quaternion,
    flu_to_frd,
    flu_to_frd_twist,
    flu_to_frd_wrench,
    frd_to_flu,
    frd_to_flu_twist,
    frd_to_flu_wrench,
    ned_to_enu,
    quaternion_enu_to_euler_ned,
    quaternion_to_euler_zyx,
    quaternion_to_matrix,
    rotation_zyx,
)

from auv_core import frames

T_ENU_NED = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
T_FRD_FLU = np.diag([1.0, -1.0, -1.0])
RNG = np.random.default_rng(7)


def _angles(n: int) -> np.ndarray:
    """n random (phi, theta, psi) away from the pitch singularity."""
    return np.column_stack([
        RNG.uniform(-math.pi, math.pi, n),
        RNG.uniform(-1.4, 1.4, n),
        RNG.uniform(-math.pi, math.pi, n),
    ])


def test_vector_maps_are_exact_and_involutive() -> None:
    v = RNG.normal(size=(50, 3))
    np.testing.assert_array_equal(ned_to_enu(v), v[:, [1, 0, 2]] * [1, 1, -1])
    np.testing.assert_array_equal(frd_to_flu(v), v * [1, -1, -1])
    np.testing.assert_array_equal(enu_to_ned(ned_to_enu(v)), v)
    np.testing.assert_array_equal(flu_to_frd(frd_to_flu(v)), v)
    # north-east-down (1, 2, 3) is east 2, north 1, up -3
    np.testing.assert_array_equal(ned_to_enu([1.0, 2.0, 3.0]), [2.0, 1.0, -3.0])


def test_twist_and_wrench_round_trip() -> None:
    t = RNG.normal(size=6)
    np.testing.assert_array_equal(frd_to_flu_twist(t), t * [1, -1, -1, 1, -1, -1])
    np.testing.assert_array_equal(flu_to_frd_twist(frd_to_flu_twist(t)), t)
    np.testing.assert_array_equal(flu_to_frd_wrench(frd_to_flu_wrench(t)), t)
    # positive FRD roll rate (starboard down) is positive FLU roll rate (same x axis);
    # positive FRD pitch rate (nose up) is negative about FLU's y (port) axis.
    np.testing.assert_array_equal(frd_to_flu_twist([0, 0, 0, 1, 1, 1])[3:], [1, -1, -1])


def test_wrench_map_preserves_power_and_moment_arm() -> None:
    """A force F at r gives moment r x F in both frames (proper rotation)."""
    r, force = RNG.normal(size=3), RNG.normal(size=3)
    w_frd = np.concatenate([force, np.cross(r, force)])
    w_flu = frd_to_flu_wrench(w_frd)
    np.testing.assert_allclose(w_flu[3:], np.cross(frd_to_flu(r), w_flu[:3]), atol=1e-12)


def test_quaternion_euler_round_trip() -> None:
    for phi, theta, psi in _angles(200):
        q = euler_zyx_to_quaternion(phi, theta, psi)
        assert abs(np.linalg.norm(q) - 1.0) < 1e-12
        np.testing.assert_allclose(quaternion_to_matrix(q), rotation_zyx(phi, theta, psi),
                                   atol=1e-12)
        back = quaternion_to_euler_zyx(q)
        np.testing.assert_allclose(back, (phi, theta, psi), atol=1e-12)


def test_ned_quaternion_matches_frame_change_of_rotation_matrix() -> None:
    """R_ENU_FLU = T R_NED_FRD Rx(pi), and the ENU->NED Euler round trip is exact."""
    for phi, theta, psi in _angles(200):
        q = euler_ned_to_quaternion_enu(phi, theta, psi)
        expected = T_ENU_NED @ rotation_zyx(phi, theta, psi) @ T_FRD_FLU
        np.testing.assert_allclose(quaternion_to_matrix(q), expected, atol=1e-12)
        back = quaternion_enu_to_euler_ned(q)
        np.testing.assert_allclose(back[:2], (phi, theta), atol=1e-12)
        assert abs(frames.wrap_angle(back[2] - psi)) < 1e-12


@pytest.mark.parametrize(('psi_deg', 'q_expected'), [
    (90.0, [0.0, 0.0, 0.0, 1.0]),  # heading east: ENU yaw 0, identity
    (0.0, [0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)]),  # north: ENU yaw +90 deg
    (180.0, [0.0, 0.0, -math.sqrt(0.5), math.sqrt(0.5)]),  # south: ENU yaw -90 deg
    (-90.0, [0.0, 0.0, 1.0, 0.0]),  # west: ENU yaw 180 deg
])
def test_known_headings(psi_deg: float, q_expected: list[float]) -> None:
    q = euler_ned_to_quaternion_enu(0.0, 0.0, math.radians(psi_deg))
    # q and -q are the same attitude; compare up to sign
    err = min(np.max(np.abs(q - q_expected)), np.max(np.abs(q + q_expected)))
    assert err < 1e-12


def test_known_roll_and_pitch() -> None:
    """Heading east (ENU yaw 0): FRD roll +phi is FLU roll +phi about x; FRD pitch +theta
    (nose up) is FLU pitch -theta (REP-103 pitch is positive nose down)."""
    a = math.radians(10.0)
    q_roll = euler_ned_to_quaternion_enu(a, 0.0, math.radians(90.0))
    np.testing.assert_allclose(q_roll, [math.sin(a / 2), 0.0, 0.0, math.cos(a / 2)],
                               atol=1e-12)
    q_pitch = euler_ned_to_quaternion_enu(0.0, a, math.radians(90.0))
    np.testing.assert_allclose(q_pitch, [0.0, -math.sin(a / 2), 0.0, math.cos(a / 2)],
                               atol=1e-12)
    # nose up in NED: the FLU x axis points up in ENU
    x_world = quaternion_to_matrix(q_pitch) @ [1.0, 0.0, 0.0]
    assert x_world[2] > 0.0


def test_fused_roll_pitch_equals_the_quaternion_round_trip_bit_for_bit():
    """The engine's fused attitude read-back is the nodes' two-call path, to the last bit."""
    import random

    from auv_core.frames import (quaternion_enu_from_euler_ned, quaternion_enu_to_euler_ned,
                                  roll_pitch_via_rep103)
    rng = random.Random(3)
    cases = [(0.0, 0.0, 0.0), (0.1, -0.2, 3.1), (-1.0, 1.2, -3.14159), (0.3, 1.5707963, 0.0)]
    cases += [(rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-7, 7)) for _ in range(20000)]
    for phi, theta, psi in cases:
        ref = quaternion_enu_to_euler_ned(quaternion_enu_from_euler_ned(phi, theta, psi))[:2]
        assert roll_pitch_via_rep103(phi, theta, psi) == ref, (phi, theta, psi)


def test_float_edge_maps_equal_the_numpy_maps() -> None:
    """The nodes' plain-float maps (frd_flu3/6, ned_enu3) are the numpy maps, bit for bit."""
    from auv_core.frames import frd_flu3, frd_flu6, frd_to_flu, frd_to_flu_wrench, ned_enu3, ned_to_enu

    rng = np.random.default_rng(5)
    for _ in range(50):
        v3, v6 = rng.normal(size=3) * 10.0, rng.normal(size=6) * 100.0
        assert np.array_equal(np.array(frd_flu3(v3.tolist())), frd_to_flu(v3))
        assert np.array_equal(np.array(frd_flu6(v6.tolist())), frd_to_flu_wrench(v6))
        assert np.array_equal(np.array(ned_enu3(v3.tolist())), ned_to_enu(v3))
        assert frd_flu6(frd_flu6(v6.tolist())) == tuple(v6.tolist())  # its own inverse
        assert ned_enu3(ned_enu3(v3.tolist())) == tuple(v3.tolist())


def test_array_roll_pitch_equals_the_per_sample_read_back():
    """The bag reader's array path (``roll_pitch_ned_from_quaternions_enu``) against the
    per-sample ``quaternion_enu_to_euler_ned``: within 2 ulp of pi (numpy's atan2 and asin
    may differ from libm's in the last bit), on unnormalised quaternions of every attitude
    and the gimbal edge."""
    from auv_core.frames import quaternion_enu_to_euler_ned, roll_pitch_ned_from_quaternions_enu

    rng = np.random.default_rng(5)
    q = rng.normal(size=(20000, 4)) * rng.uniform(0.5, 2.0, size=(20000, 1))
    q[:4] = [[0.0, 0.0, 0.0, 1.0], [0.0, 0.7071067811865476, 0.0, 0.7071067811865476],
             [0.5, 0.5, 0.5, 0.5], [1.0, 0.0, 0.0, 0.0]]
    phi, theta = roll_pitch_ned_from_quaternions_enu(q)
    ref = np.array([quaternion_enu_to_euler_ned(row)[:2] for row in q])
    tol = 2 * np.spacing(np.pi)
    assert np.max(np.abs(phi - ref[:, 0])) <= tol
    assert np.max(np.abs(theta - ref[:, 1])) <= tol
