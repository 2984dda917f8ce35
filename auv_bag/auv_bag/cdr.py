"""CDR (XCDR1, little endian) encoders and decoders for the bench's lockstep messages.

Why: in the 1 kHz lockstep every node handles 2 to 5 messages per millisecond, and rclpy's
typed path builds a Python message object for every take (98 us for an ``Odometry`` on the
bench machine) and converts one back to C for every publish. The nodes read and write only
a few fields, so they take and publish the serialized bytes and decode/encode those fields
here with :mod:`struct` (0.3 to 3 us). docs/explanation/performance.md has the measurements.

The layouts are the standard ROS 2 ones (``rosidl`` + Fast CDR, as ``rclpy.serialization``
produces them): a 4-byte encapsulation header ``00 01 00 00`` (CDR little endian), then the
fields in order, each primitive aligned to its size counted from the end of that header,
strings as ``uint32`` length (with the NUL) + bytes + NUL, sequences as ``uint32`` count +
elements. ``tests/unit/test_cdr.py`` checks every encoder against ``serialize_message`` and
every decoder against ``deserialize_message``, byte for byte and bit for bit.

This is the bench's one CDR codec: the nodes, the report and replay (``auv_bag.series``)
decode with it. The decoders read the little-endian layout every bench bag and node
produces (:func:`is_little_endian` tells), of the type versions in :data:`TYPE_HASHES`.

Pure Python: no rclpy import (the encoders return ``bytes``, which ``Publisher.publish``
sends as a serialized message).
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, TypeVar

from auv_bag.errors import BagError

if TYPE_CHECKING:
    import numpy as np
    from numpy.typing import NDArray

_T = TypeVar('_T')
_Floats = tuple[float, ...]  # a fixed-size float64 group as struct unpacks it

__all__ = [
    'CdrError',
    'stamp_ns',
    'Encoder',
    'odometry_encoder',
    'imu_encoder',
    'joint_state_encoder',
    'wrench_encoder',
    'clock_encoder',
    'fin_rate_encoder',
    'controller_state_encoder',
    'elevation_encoder',
    'twist_covariance_encoder',
    'pose_covariance_encoder',
    'decode_odometry',
    'decode_imu',
    'decode_joint_state',
    'decode_wrench',
    'decode_fin_rate',
    'decode_clock',
    'decode_joint_state_effort',
    'decode_elevation',
    'decode_controller_state',
    'decode_twist_covariance',
    'decode_pose_covariance',
    'is_little_endian',
    'TYPE_HASHES',
]

_HEADER = b'\x00\x01\x00\x00'  # CDR_LE encapsulation, options 0
_u32 = struct.Struct('<I').unpack_from
_stamp = struct.Struct('<iI')
_stamp_be = struct.Struct('>iI')
_d1 = struct.Struct('<d')
_d3 = struct.Struct('<3d')
_d4 = struct.Struct('<4d')
_d6 = struct.Struct('<6d')
_d7 = struct.Struct('<7d')
_d36 = struct.Struct('<36d')
_NSEC = 1_000_000_000
_u8x2 = struct.Struct('<BB')
_u8x3 = struct.Struct('<BBB')

#: RIHS01 type hashes (Jazzy) of the message versions whose layouts this module reads and
#: writes. A bag topic recorded with another hash (a changed ``.msg``) is not this layout.
TYPE_HASHES = {
    'rosgraph_msgs/msg/Clock': 'RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564',
    'sensor_msgs/msg/Imu': 'RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b',
    'nav_msgs/msg/Odometry': 'RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0',
    'sensor_msgs/msg/JointState': 'RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e',
    'auv_stab_msgs/msg/FinRateCommand': 'RIHS01_f1d6fe716fbff82bcc9e3c625295e33a5d3054511d46fbee1d795f17099cc813',
    'geometry_msgs/msg/WrenchStamped': 'RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77',
    'auv_stab_msgs/msg/WaveElevation': 'RIHS01_a14a19ead10ff98660138b29e092bfaa9c5b0185ed04c09f984fa6558905030c',
    'auv_stab_msgs/msg/ControllerState': 'RIHS01_02b06ab496d32f10b087e198bd29dcb2bfdb61f3ba865e27ef069f42338fb544',
    'geometry_msgs/msg/TwistWithCovarianceStamped': 'RIHS01_77b67434531e6529b7a0091357b186b6ebdb17fd9ffd3e0c7ce9d3fb11a44563',  # noqa: E501 (a hash is one token)
    'geometry_msgs/msg/PoseWithCovarianceStamped': 'RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e',  # noqa: E501
}


class CdrError(BagError, ValueError):
    """Serialized bytes do not have the layout of the expected message (one-line message)."""


def _align(off: int, n: int) -> int:
    """Offset ``off`` (from the buffer start) aligned to ``n`` relative to the CDR origin (4)."""
    return 4 + ((off - 4 + n - 1) // n) * n


def stamp_ns(data: bytes) -> int:
    """The leading ``builtin_interfaces/Time`` of a serialized message (``header.stamp``,
    ``Clock.clock``), integer nanoseconds; either CDR byte order (the encapsulation says).
    This is what the recorder and the bag tools key messages by.

    Raises:
        CdrError: fewer bytes than a stamp.
    """
    if len(data) < 12:
        raise CdrError(f'{len(data)} bytes are shorter than a CDR time stamp (12)')
    sec: int
    nsec: int
    sec, nsec = (_stamp if data[1] & 1 else _stamp_be).unpack_from(data, 4)
    return sec * _NSEC + nsec


def is_little_endian(data: bytes) -> bool:
    """True if ``data`` carries the CDR little-endian encapsulation the decoders read."""
    return len(data) >= 4 and data[0] == 0 and data[1] == 1


def _stamp_le(data: bytes) -> int:
    """:func:`stamp_ns` of the little-endian layout the decoders read (no checks)."""
    sec: int
    nsec: int
    sec, nsec = _stamp.unpack_from(data, 4)
    return sec * _NSEC + nsec


# ---------------------------------------------------------------------------- encoders
class _Layout:
    """Builds a message template field by field and remembers where the variable parts go."""

    def __init__(self) -> None:
        self.buf = bytearray(_HEADER)

    def pad(self, n: int) -> int:
        off = _align(len(self.buf), n)
        self.buf.extend(b'\x00' * (off - len(self.buf)))
        return off

    def time(self) -> int:
        off = self.pad(4)
        self.buf.extend(b'\x00' * 8)
        return off

    def string(self, text: str) -> None:
        raw = text.encode() + b'\x00'
        self.pad(4)
        self.buf.extend(struct.pack('<I', len(raw)) + raw)

    def header(self, frame_id: str) -> int:
        off = self.time()
        self.string(frame_id)
        return off

    def doubles(self, n: int, values: Sequence[float] | None = None) -> int:
        off = self.pad(8)
        self.buf.extend(struct.pack(f'<{n}d', *(values if values is not None else [0.0] * n)))
        return off

    def u32(self, value: int) -> None:
        self.pad(4)
        self.buf.extend(struct.pack('<I', value))

    def u8(self, value: int = 0) -> int:
        off = len(self.buf)
        self.buf.append(value)
        return off


class Encoder:
    """A message template: ``encode(t_ns, *groups)`` fills the stamp and the value groups.

    Each group is a fixed run of float64 at a known offset; ``encode`` packs them into a
    copy of the template and returns ``bytes`` ready for ``Publisher.publish``.
    """

    def __init__(
        self, layout: _Layout, stamp_off: int, groups: Sequence[tuple[int, int]], *, extra: dict[str, int] | None = None
    ) -> None:
        self._buf = layout.buf
        self._stamp_off = stamp_off
        self._groups = [(off, struct.Struct(f'<{n}d')) for off, n in groups]
        self.extra = extra or {}

    @property
    def size(self) -> int:
        """Serialized size (bytes, with the encapsulation header)."""
        return len(self._buf)

    def set_byte(self, name: str, value: int) -> None:
        """Set a one-byte field (uint8/bool) of the template, by the name it was built with."""
        self._buf[self.extra[name]] = value & 0xFF

    def encode(self, t_ns: int, *groups: Sequence[float]) -> bytes:
        buf = self._buf
        sec, nsec = divmod(t_ns, _NSEC)
        _stamp.pack_into(buf, self._stamp_off, sec, nsec)
        for (off, st), values in zip(self._groups, groups):
            st.pack_into(buf, off, *values)
        return bytes(buf)


def odometry_encoder(frame_id: str = 'world', child_frame_id: str = 'base_link') -> Encoder:
    """``nav_msgs/Odometry``: groups (position xyz + orientation xyzw) (7,), twist (lin xyz, ang xyz) (6,).
    Covariances are zero (unknown, REP-105 convention of the plant's ground truth)."""
    lay = _Layout()
    st = lay.header(frame_id)
    lay.string(child_frame_id)
    pose = lay.doubles(7, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    lay.doubles(36)
    twist = lay.doubles(6)
    lay.doubles(36)
    return Encoder(lay, st, [(pose, 7), (twist, 6)])


def imu_encoder(frame_id: str = 'base_link') -> Encoder:
    """``sensor_msgs/Imu``: groups orientation xyzw (4,), angular velocity (3,), linear
    acceleration (3,). Covariances zero ("known exactly" is not claimed: 0 = unknown, REP-145)."""
    lay = _Layout()
    st = lay.header(frame_id)
    ori = lay.doubles(4, [0.0, 0.0, 0.0, 1.0])
    lay.doubles(9)
    ang = lay.doubles(3)
    lay.doubles(9)
    lin = lay.doubles(3)
    lay.doubles(9)
    return Encoder(lay, st, [(ori, 4), (ang, 3), (lin, 3)])


def joint_state_encoder(names: Sequence[str], frame_id: str = 'base_link', *, effort: bool = True) -> Encoder:
    """``sensor_msgs/JointState`` with fixed ``names``: groups position (n,), velocity (n,);
    effort is n zeros (or empty with ``effort=False``)."""
    n = len(names)
    lay = _Layout()
    st = lay.header(frame_id)
    lay.u32(n)
    for name in names:
        lay.string(name)
    lay.u32(n)
    pos = lay.doubles(n)  # Fast CDR aligns a float64 sequence to 8 even when it is empty
    lay.u32(n)
    vel = lay.doubles(n)
    lay.u32(n if effort else 0)
    lay.doubles(n if effort else 0)
    return Encoder(lay, st, [(pos, n), (vel, n)])


def wrench_encoder(frame_id: str = 'base_link') -> Encoder:
    """``geometry_msgs/WrenchStamped``: group force xyz + torque xyz (6,)."""
    lay = _Layout()
    st = lay.header(frame_id)
    off = lay.doubles(6)
    return Encoder(lay, st, [(off, 6)])


def clock_encoder() -> Encoder:
    """``rosgraph_msgs/Clock``: no groups, only the stamp."""
    lay = _Layout()
    st = lay.time()
    return Encoder(lay, st, [])


def fin_rate_encoder(frame_id: str = 'base_link') -> Encoder:
    """``auv_stab_msgs/FinRateCommand``: group rate (4,)."""
    lay = _Layout()
    st = lay.header(frame_id)
    off = lay.doubles(4)
    return Encoder(lay, st, [(off, 4)])


def elevation_encoder(frame_id: str = 'world') -> Encoder:
    """``auv_stab_msgs/WaveElevation``: group elevation (1,)."""
    lay = _Layout()
    st = lay.header(frame_id)
    off = lay.doubles(1)
    return Encoder(lay, st, [(off, 1)])


def twist_covariance_encoder(frame_id: str = 'base_link') -> Encoder:
    """``geometry_msgs/TwistWithCovarianceStamped``: groups twist [vx vy vz wx wy wz] (6,),
    covariance (36,) (row-major 6x6 over the same six)."""
    lay = _Layout()
    st = lay.header(frame_id)
    twist = lay.doubles(6)
    cov = lay.doubles(36)
    return Encoder(lay, st, [(twist, 6), (cov, 36)])


def pose_covariance_encoder(frame_id: str = 'world') -> Encoder:
    """``geometry_msgs/PoseWithCovarianceStamped``: groups pose [x y z qx qy qz qw] (7,),
    covariance (36,) (row-major 6x6 over x y z and the rotations about x y z)."""
    lay = _Layout()
    st = lay.header(frame_id)
    pose = lay.doubles(7, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    cov = lay.doubles(36)
    return Encoder(lay, st, [(pose, 7), (cov, 36)])


def controller_state_encoder(frame_id: str = 'base_link') -> Encoder:
    """``auv_stab_msgs/ControllerState``: group [s1, s2, eps1, eps2, M_roll, M_pitch] (6,);
    the bytes ``mode``, ``disturbance``, ``saturated``, ``input_fault``, ``fault`` are set
    with :meth:`Encoder.set_byte`."""
    lay = _Layout()
    st = lay.header(frame_id)
    extra = {'mode': lay.u8(), 'disturbance': lay.u8()}
    off = lay.doubles(6)
    extra.update(saturated=lay.u8(), input_fault=lay.u8(), fault=lay.u8())
    return Encoder(lay, st, [(off, 6)], extra=extra)


# ---------------------------------------------------------------------------- decoders
def _skip_header(data: bytes) -> int:
    """Offset just after ``std_msgs/Header`` (stamp + frame_id)."""
    n: int = _u32(data, 12)[0]
    return 16 + n


def _skip_string(data: bytes, off: int) -> int:
    off = _align(off, 4)
    n: int = _u32(data, off)[0]
    return off + 4 + n


def _f64_seq(data: bytes, off: int) -> tuple[tuple[float, ...], int]:
    off = _align(off, 4)
    n = _u32(data, off)[0]
    if not n:  # Fast CDR aligns the elements, not the count: an empty sequence has no padding
        return (), off + 4
    off = _align(off + 4, 8)
    return struct.unpack_from(f'<{n}d', data, off), off + 8 * n


def _checked(name: str, fn: Callable[[bytes], _T]) -> Callable[[bytes], _T]:
    def wrapper(data: bytes) -> _T:
        try:
            return fn(data)
        except (struct.error, IndexError, TypeError) as err:
            raise CdrError(f'{name}: {len(data)} bytes are not a serialized {name} ({err})') from None

    wrapper.__name__ = fn.__name__
    wrapper.__doc__ = fn.__doc__
    return wrapper


def _odometry(data: bytes) -> tuple[int, _Floats, _Floats]:
    """(t_ns, pose (7,) [x y z qx qy qz qw], twist (6,) [vx vy vz wx wy wz]) of an Odometry."""
    off = _align(_skip_string(data, _skip_header(data)), 8)
    pose = _d7.unpack_from(data, off)
    twist = _d6.unpack_from(data, off + 56 + 288)
    return _stamp_le(data), pose, twist


def odometry_columns(raws: list[bytes]) -> tuple[NDArray[np.int64], NDArray[np.float64]] | None:
    """Stamps (n,) int64 ns and orientations (n, 4) [qx qy qz qw] of many Odometry messages
    at once, read as arrays, when they share one layout: little-endian, the same length, the
    same frame ids (a recorder's bag of one publisher). None otherwise (decode them one by
    one with :func:`decode_odometry`). Reading a 200 s run's 200 001 odometry messages this
    way takes about 0.1 s, against about 2 s one by one."""
    import numpy as np  # here only: the node codecs need none

    if not raws:
        return None
    first = raws[0]
    size = len(first)
    if not is_little_endian(first) or size < 16:
        return None
    try:
        off = _align(_skip_string(first, _skip_header(first)), 8)
    except struct.error:
        return None
    if off + 56 > size:
        return None
    enc, frames = first[:4], first[12:off]  # encapsulation; frame_id, child_frame_id (+ padding)
    for r in raws:
        if len(r) != size or r[12:off] != frames or r[:4] != enc:
            return None
    rows = np.frombuffer(b''.join(raws), dtype=np.uint8).reshape(len(raws), size)
    sec = np.ascontiguousarray(rows[:, 4:8]).view('<i4')[:, 0].astype(np.int64)
    nsec = np.ascontiguousarray(rows[:, 8:12]).view('<u4')[:, 0].astype(np.int64)
    quat = np.ascontiguousarray(rows[:, off + 24 : off + 56]).view('<f8').astype(np.float64)
    return sec * _NSEC + nsec, quat


def _imu(data: bytes) -> tuple[int, _Floats, _Floats, _Floats]:
    """(t_ns, orientation (4,) xyzw, angular velocity (3,), linear acceleration (3,)) of an Imu."""
    off = _align(_skip_header(data), 8)
    return (
        _stamp_le(data),
        _d4.unpack_from(data, off),
        _d3.unpack_from(data, off + 104),
        _d3.unpack_from(data, off + 200),
    )


def _joint_state(data: bytes) -> tuple[int, tuple[str, ...], _Floats, _Floats]:
    """(t_ns, names, position, velocity) of a JointState (tuples; effort is not read)."""
    names, pos, vel, _ = _joint_fields(data)
    return _stamp_le(data), names, pos, vel


def _joint_state_effort(data: bytes) -> tuple[int, tuple[str, ...], _Floats, _Floats, _Floats]:
    """(t_ns, names, position, velocity, effort) of a JointState (tuples)."""
    names, pos, vel, off = _joint_fields(data)
    return _stamp_le(data), names, pos, vel, _f64_seq(data, off)[0]


def _joint_fields(data: bytes) -> tuple[tuple[str, ...], _Floats, _Floats, int]:
    """(names, position, velocity, offset after velocity) of a JointState."""
    off = _align(_skip_header(data), 4)
    count: int = _u32(data, off)[0]
    off += 4
    names: list[str] = []
    for _ in range(count):
        off = _align(off, 4)
        n: int = _u32(data, off)[0]
        names.append(bytes(data[off + 4 : off + 3 + n]).decode())
        off += 4 + n
    pos, off = _f64_seq(data, off)
    vel, off = _f64_seq(data, off)
    return tuple(names), pos, vel, off


def _wrench(data: bytes) -> tuple[int, _Floats]:
    """(t_ns, (fx fy fz tx ty tz)) of a WrenchStamped."""
    return _stamp_le(data), _d6.unpack_from(data, _align(_skip_header(data), 8))


def _fin_rate(data: bytes) -> tuple[int, _Floats]:
    """(t_ns, rate (4,)) of a FinRateCommand."""
    return _stamp_le(data), _d4.unpack_from(data, _align(_skip_header(data), 8))


def _clock(data: bytes) -> int:
    """t_ns of a Clock."""
    return _stamp_le(data)


def _elevation(data: bytes) -> tuple[int, float]:
    """(t_ns, elevation) of a WaveElevation."""
    return _stamp_le(data), _d1.unpack_from(data, _align(_skip_header(data), 8))[0]


def _controller_state(data: bytes) -> tuple[int, _Floats, tuple[int, int, int, int, int]]:
    """(t_ns, [s1, s2, eps1, eps2, M_roll, M_pitch] (6,), (mode, disturbance, saturated,
    input_fault, fault)) of a ControllerState: the groups and bytes of
    :func:`controller_state_encoder`."""
    off = _skip_header(data)
    mode, disturbance = _u8x2.unpack_from(data, off)
    values_off = _align(off + 2, 8)
    values = _d6.unpack_from(data, values_off)
    saturated, input_fault, fault = _u8x3.unpack_from(data, values_off + 48)
    return _stamp_le(data), values, (mode, disturbance, saturated, input_fault, fault)


def _twist_covariance(data: bytes) -> tuple[int, _Floats, _Floats]:
    """(t_ns, twist (6,) [vx vy vz wx wy wz], covariance (36,)) of a TwistWithCovarianceStamped."""
    off = _align(_skip_header(data), 8)
    return _stamp_le(data), _d6.unpack_from(data, off), _d36.unpack_from(data, off + 48)


def _pose_covariance(data: bytes) -> tuple[int, _Floats, _Floats]:
    """(t_ns, pose (7,) [x y z qx qy qz qw], covariance (36,)) of a PoseWithCovarianceStamped."""
    off = _align(_skip_header(data), 8)
    return _stamp_le(data), _d7.unpack_from(data, off), _d36.unpack_from(data, off + 56)


decode_odometry = _checked('nav_msgs/Odometry', _odometry)
decode_imu = _checked('sensor_msgs/Imu', _imu)
decode_joint_state = _checked('sensor_msgs/JointState', _joint_state)
decode_wrench = _checked('geometry_msgs/WrenchStamped', _wrench)
decode_fin_rate = _checked('auv_stab_msgs/FinRateCommand', _fin_rate)
decode_clock = _checked('rosgraph_msgs/Clock', _clock)
decode_joint_state_effort = _checked('sensor_msgs/JointState', _joint_state_effort)
decode_elevation = _checked('auv_stab_msgs/WaveElevation', _elevation)
decode_controller_state = _checked('auv_stab_msgs/ControllerState', _controller_state)
decode_twist_covariance = _checked('geometry_msgs/TwistWithCovarianceStamped', _twist_covariance)
decode_pose_covariance = _checked('geometry_msgs/PoseWithCovarianceStamped', _pose_covariance)
