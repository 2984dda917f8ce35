"""Frame conversions at the ROS edge: cores use NED/FRD (Fossen), topics use ENU/FLU
(REP-103). Pure numpy; no rclpy.

- World: NED (x north, y east, z down) <-> ENU (x east, y north, z up):
  [x, y, z]_ENU = [y, x, -z]_NED. The map is a proper rotation (det +1, a half turn about
  the axis (1, 1, 0)/sqrt 2), so it applies to positions, velocities and angular rates
  alike, and it is its own inverse.
- Body: FRD (x forward, y starboard, z down) <-> FLU (x forward, y port, z up):
  [x, y, z]_FLU = [x, -y, -z]_FRD, a half turn about x; same for linear and angular parts
  of twists and for forces and moments of wrenches; its own inverse.
- Attitude: with R_nb = Rz(psi) Ry(theta) Rx(phi) the ZYX Euler rotation FRD -> NED
  (Fossen 2011, eq. 2.18), the ENU/FLU attitude is R_ENU_FLU = T R_nb Rx(pi) with
  T = [[0,1,0],[1,0,0],[0,0,-1]], which equals Rz(pi/2 - psi) Ry(-theta) Rx(phi). So the
  REP-103 Euler angles are roll phi, pitch -theta, yaw pi/2 - psi: exact sign flips, and
  one subtraction for yaw. Quaternions are [x, y, z, w] (geometry_msgs/Quaternion order),
  unit, with w >= 0.

Every function takes and returns numpy arrays with the shapes in its docstring; the
vector functions also accept a stack of shape (..., 3) or (..., 6).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    'enu_to_ned',
    'euler_enu_to_ned',
    'euler_ned_to_enu',
    'euler_ned_to_quaternion_enu',
    'euler_from_quaternion',
    'euler_zyx_to_quaternion',
    'flu_to_frd',
    'frd_flu3',
    'frd_flu6',
    'ned_enu3',
    'flu_to_frd_twist',
    'flu_to_frd_wrench',
    'frd_to_flu',
    'frd_to_flu_twist',
    'frd_to_flu_wrench',
    'ned_to_enu',
    'quaternion_enu_from_euler_ned',
    'roll_pitch_via_rep103',
    'quaternion_enu_to_euler_ned',
    'quaternion_from_euler',
    'quaternion_to_euler_zyx',
    'quaternion_to_matrix',
    'rotation_zyx',
    'wrap_angle',
]

_HALF_PI = 0.5 * math.pi


def _v3(v: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=float)
    if a.shape[-1:] != (3,):
        raise ValueError(f'expected a vector of shape (..., 3), got {a.shape}')
    return a


def _v6(v: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(v, dtype=float)
    if a.shape[-1:] != (6,):
        raise ValueError(f'expected a twist/wrench of shape (..., 6), got {a.shape}')
    return a


def ned_to_enu(v: ArrayLike) -> NDArray[np.float64]:
    """World vector (3,) NED -> ENU: [y, x, -z]. Positions, velocities, angular rates."""
    a = _v3(v)
    return np.stack([a[..., 1], a[..., 0], -a[..., 2]], axis=-1)


def enu_to_ned(v: ArrayLike) -> NDArray[np.float64]:
    """World vector (3,) ENU -> NED: [y, x, -z] (the same map, its own inverse)."""
    return ned_to_enu(v)


def frd_to_flu(v: ArrayLike) -> NDArray[np.float64]:
    """Body vector (3,) FRD -> FLU: [x, -y, -z]. Velocities, rates, forces, moments."""
    a = _v3(v)
    return np.stack([a[..., 0], -a[..., 1], -a[..., 2]], axis=-1)


def flu_to_frd(v: ArrayLike) -> NDArray[np.float64]:
    """Body vector (3,) FLU -> FRD: [x, -y, -z] (its own inverse)."""
    return frd_to_flu(v)


_BODY6 = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])


def frd_to_flu_twist(t: ArrayLike) -> NDArray[np.float64]:
    """Body twist (6,) [u v w p q r] FRD -> [vx vy vz wx wy wz] FLU (m/s, rad/s)."""
    return cast(NDArray[np.float64], _v6(t) * _BODY6)


def flu_to_frd_twist(t: ArrayLike) -> NDArray[np.float64]:
    """Body twist (6,) FLU -> FRD."""
    return cast(NDArray[np.float64], _v6(t) * _BODY6)


def frd_to_flu_wrench(w: ArrayLike) -> NDArray[np.float64]:
    """Body wrench (6,) [X Y Z K M N] FRD -> [fx fy fz tx ty tz] FLU (N, N m), moments
    about the same origin."""
    return cast(NDArray[np.float64], _v6(w) * _BODY6)


def flu_to_frd_wrench(w: ArrayLike) -> NDArray[np.float64]:
    """Body wrench (6,) FLU -> FRD."""
    return cast(NDArray[np.float64], _v6(w) * _BODY6)


# The same maps on plain floats, for the nodes' 1 kHz message edge (no array per call; the
# numpy forms above cost microseconds each). Each is its own inverse; tests/unit/test_frames.py
# checks them against the numpy forms.
def frd_flu3(v: Sequence[float]) -> tuple[float, float, float]:
    """Body vector (3,) FRD <-> FLU as floats: (x, -y, -z)."""
    return (v[0], -v[1], -v[2])


def frd_flu6(v: Sequence[float]) -> tuple[float, float, float, float, float, float]:
    """Body twist or wrench (6,) FRD <-> FLU as floats: (x, -y, -z, k, -m, -n)."""
    return (v[0], -v[1], -v[2], v[3], -v[4], -v[5])


def ned_enu3(v: Sequence[float]) -> tuple[float, float, float]:
    """World vector (3,) NED <-> ENU as floats: (y, x, -z)."""
    return (v[1], v[0], -v[2])


def wrap_angle(a: float) -> float:
    """Angle (rad) wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def rotation_zyx(phi: float, theta: float, psi: float) -> NDArray[np.float64]:
    """(3, 3) rotation Rz(psi) Ry(theta) Rx(phi), body -> world (Fossen 2011, eq. 2.18)."""
    cph, sph = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cps, sps = math.cos(psi), math.sin(psi)
    return np.array(
        [
            [cps * cth, -sps * cph + cps * sth * sph, sps * sph + cps * cph * sth],
            [sps * cth, cps * cph + sph * sth * sps, -cps * sph + sth * sps * cph],
            [-sth, cth * sph, cth * cph],
        ]
    )


def quaternion_from_euler(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """ZYX Euler angles (rad) -> unit quaternion (x, y, z, w) of Rz Ry Rx, w >= 0 (plain floats).

    The scalar form the nodes and the engine use every step; :func:`euler_zyx_to_quaternion`
    wraps it for arrays.
    """
    cr, sr = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cp, sp = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cy, sy = math.cos(0.5 * psi), math.sin(0.5 * psi)
    x = sr * cp * cy - cr * sp * sy
    y = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    w = cr * cp * cy + sr * sp * sy
    if w < 0.0:
        return -x, -y, -z, -w
    return x, y, z, w


def euler_from_quaternion(x: float, y: float, z: float, w: float) -> tuple[float, float, float]:
    """Quaternion (x, y, z, w) (normalised here) -> ZYX Euler (phi, theta, psi) (rad), plain floats;
    phi, psi in [-pi, pi], theta in [-pi/2, pi/2] (Fossen 2011, eq. 2.65)."""
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    phi = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    theta = math.asin(max(-1.0, min(1.0, s)))
    psi = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return phi, theta, psi


def euler_zyx_to_quaternion(phi: float, theta: float, psi: float) -> NDArray[np.float64]:
    """ZYX Euler angles (rad) -> unit quaternion (4,) [x, y, z, w] of Rz Ry Rx, w >= 0."""
    return np.array(quaternion_from_euler(phi, theta, psi))


def quaternion_to_euler_zyx(q: ArrayLike) -> tuple[float, float, float]:
    """Quaternion (4,) [x, y, z, w] (normalised here) -> ZYX Euler (phi, theta, psi) (rad),
    phi, psi in [-pi, pi], theta in [-pi/2, pi/2] (Fossen 2011, eq. 2.65)."""
    x, y, z, w = (float(c) for c in np.asarray(q, dtype=float))
    return euler_from_quaternion(x, y, z, w)


def quaternion_to_matrix(q: ArrayLike) -> NDArray[np.float64]:
    """(3, 3) rotation matrix of quaternion (4,) [x, y, z, w] (normalised here)."""
    x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def euler_ned_to_enu(phi: float, theta: float, psi: float) -> tuple[float, float, float]:
    """NED/FRD ZYX Euler (phi, theta, psi) -> ENU/FLU ZYX Euler (phi, -theta, pi/2 - psi),
    yaw wrapped to [-pi, pi)."""
    return phi, -theta, wrap_angle(_HALF_PI - psi)


def euler_enu_to_ned(roll: float, pitch: float, yaw: float) -> tuple[float, float, float]:
    """ENU/FLU ZYX Euler -> NED/FRD ZYX Euler (roll, -pitch, pi/2 - yaw), psi wrapped to
    [-pi, pi)."""
    return roll, -pitch, wrap_angle(_HALF_PI - yaw)


def euler_ned_to_quaternion_enu(phi: float, theta: float, psi: float) -> NDArray[np.float64]:
    """Attitude from NED/FRD ZYX Euler angles (rad) -> REP-103 quaternion (4,) [x, y, z, w]
    of FLU in ENU (e.g. nav_msgs/Odometry pose.orientation). NED yaw 90 deg (heading east)
    gives the identity."""
    return np.array(quaternion_enu_from_euler_ned(phi, theta, psi))


def quaternion_enu_from_euler_ned(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """Plain-float form of :func:`euler_ned_to_quaternion_enu`: (x, y, z, w)."""
    return quaternion_from_euler(*euler_ned_to_enu(phi, theta, psi))


def quaternion_enu_to_euler_ned(q: ArrayLike) -> tuple[float, float, float]:
    """REP-103 quaternion (4,) [x, y, z, w] of FLU in ENU -> NED/FRD ZYX Euler
    (phi, theta, psi) (rad)."""
    x, y, z, w = map(float, np.asarray(q, dtype=float))
    return euler_enu_to_ned(*euler_from_quaternion(x, y, z, w))


def roll_pitch_ned_from_quaternions_enu(q: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Roll and pitch (rad, NED/FRD) of many REP-103 quaternions (n, 4) [x, y, z, w]:
    :func:`quaternion_enu_to_euler_ned`'s phi and theta with the same operations in the same
    order, on arrays (numpy's atan2 and asin; equal to the per-sample result to a few ulp,
    ``tests/unit/test_frames.py``)."""
    q = np.asarray(q, dtype=np.float64)
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    n = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    pitch = np.arcsin(np.maximum(-1.0, np.minimum(1.0, s)))
    return roll, -pitch


def roll_pitch_via_rep103(phi: float, theta: float, psi: float) -> tuple[float, float]:
    """Roll and pitch (rad, NED/FRD) as a reader of the REP-103 quaternion gets them back.

    The same floating-point operations, in the same order, as
    ``quaternion_enu_to_euler_ned(quaternion_enu_from_euler_ned(phi, theta, psi))[:2]``
    (the plant node writes the quaternion, the controller node reads it), fused into one
    call for the in-process engine; bit-identical (``tests/unit/test_frames.py``).
    """
    cos, sin = math.cos, math.sin
    yaw = ((_HALF_PI - psi) + math.pi) % (2.0 * math.pi) - math.pi  # euler_ned_to_enu
    pitch = -theta
    cr, sr = cos(0.5 * phi), sin(0.5 * phi)  # quaternion_from_euler
    cp, sp = cos(0.5 * pitch), sin(0.5 * pitch)
    cy, sy = cos(0.5 * yaw), sin(0.5 * yaw)
    x = sr * cp * cy - cr * sp * sy
    y = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    w = cr * cp * cy + sr * sp * sy
    if w < 0.0:
        x, y, z, w = -x, -y, -z, -w
    n = math.sqrt(x * x + y * y + z * z + w * w)  # euler_from_quaternion
    x, y, z, w = x / n, y / n, z / n, w / n
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    s = 2.0 * (w * y - z * x)
    return roll, -math.asin(max(-1.0, min(1.0, s)))  # euler_enu_to_ned
