"""Time series out of a recorded bag: what the statistics, the report and the plots need.

Messages are decoded with the bench's one CDR codec, :mod:`auv_bag.cdr` (about 30 times
faster than ``rclpy`` deserialisation; ``tests/unit/test_cdr.py`` checks it against rclpy). A
topic recorded with another type hash than :data:`auv_bag.cdr.TYPE_HASHES` names (a changed
``.msg``), or in big-endian CDR, is decoded with ``rclpy`` instead, into the same arrays.

The attitude comes from ``/auv/odom`` (ground truth, REP-103 quaternion) converted back to
the paper's NED/FRD Euler angles by :func:`auv_core.frames.quaternion_enu_to_euler_ned`.
Times are the header stamps (the recorder logs each message at its stamp, so they are the
log times too). Works on a bag cut short: it returns what the bag holds up to the cut,
with ``truncated`` set.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from auv_bag import cdr
from auv_bag.errors import BagCorruptError, MissingTopicError, SeriesError
from auv_bag.reader import BagReader
from auv_core.frames import quaternion_enu_to_euler_ned, roll_pitch_ned_from_quaternions_enu

__all__ = ['ODOM', 'Series', 'series_columns', 'read_series', 'RunData', 'load_run', 'Attitude', 'read_attitude']

ODOM = '/auv/odom'

# ---------------------------------------------------------------------- decoding
# Per type: the auv_bag.cdr decoder, the same tuple built from an rclpy message (the
# fallback), and the named fields of a Series: (name, index in the tuple, part, dtype);
# part None: the element itself, an int: one component (a scalar per message), a slice:
# components (an array per message). Element 0 of every tuple is the stamp (ns).
_Field = tuple[str, int, 'int | slice | None', type]
_ALL = slice(None)
_F8, _U8 = np.float64, np.uint8


def _ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _xyz(v: Any) -> tuple[float, float, float]:
    return (v.x, v.y, v.z)


def _xyzw(q: Any) -> tuple[float, float, float, float]:
    return (q.x, q.y, q.z, q.w)


def _odometry_msg(m: Any) -> tuple[Any, ...]:
    pose, twist = m.pose.pose, m.twist.twist
    return (
        _ns(m.header.stamp),
        _xyz(pose.position) + _xyzw(pose.orientation),
        _xyz(twist.linear) + _xyz(twist.angular),
    )


def _twist_covariance_msg(m: Any) -> tuple[Any, ...]:
    twist = m.twist.twist
    return (_ns(m.header.stamp), _xyz(twist.linear) + _xyz(twist.angular), tuple(m.twist.covariance))


def _pose_covariance_msg(m: Any) -> tuple[Any, ...]:
    pose = m.pose.pose
    return (_ns(m.header.stamp), _xyz(pose.position) + _xyzw(pose.orientation), tuple(m.pose.covariance))


def _controller_state_msg(m: Any) -> tuple[Any, ...]:
    return (
        _ns(m.header.stamp),
        (
            m.sliding_surface_roll,
            m.sliding_surface_pitch,
            m.reaching_gain_roll,
            m.reaching_gain_pitch,
            m.righting_moment_roll,
            m.righting_moment_pitch,
        ),
        (int(m.mode), int(m.disturbance), int(m.saturated), int(m.input_fault), int(m.fault)),
    )


_CODECS: dict[str, tuple[Callable[[bytes], Any], Callable[[Any], tuple[Any, ...]], tuple[_Field, ...]]] = {
    'rosgraph_msgs/msg/Clock': (lambda d: (cdr.decode_clock(d),), lambda m: (_ns(m.clock),), ()),
    'nav_msgs/msg/Odometry': (
        cdr.decode_odometry,
        _odometry_msg,
        (
            ('position', 1, slice(0, 3), _F8),
            ('orientation', 1, slice(3, 7), _F8),
            ('linear', 2, slice(0, 3), _F8),
            ('angular', 2, slice(3, 6), _F8),
        ),
    ),
    'sensor_msgs/msg/Imu': (
        cdr.decode_imu,
        lambda m: (_ns(m.header.stamp), _xyzw(m.orientation), _xyz(m.angular_velocity), _xyz(m.linear_acceleration)),
        (('orientation', 1, _ALL, _F8), ('angular_velocity', 2, _ALL, _F8), ('linear_acceleration', 3, _ALL, _F8)),
    ),
    'sensor_msgs/msg/JointState': (
        cdr.decode_joint_state_effort,
        lambda m: (_ns(m.header.stamp), tuple(m.name), tuple(m.position), tuple(m.velocity), tuple(m.effort)),
        (('position', 2, _ALL, _F8), ('velocity', 3, _ALL, _F8), ('effort', 4, _ALL, _F8)),
    ),
    'auv_stab_msgs/msg/FinRateCommand': (
        cdr.decode_fin_rate,
        lambda m: (_ns(m.header.stamp), tuple(m.rate)),
        (('rate', 1, _ALL, _F8),),
    ),
    'geometry_msgs/msg/WrenchStamped': (
        cdr.decode_wrench,
        lambda m: (_ns(m.header.stamp), _xyz(m.wrench.force) + _xyz(m.wrench.torque)),
        (('force', 1, slice(0, 3), _F8), ('torque', 1, slice(3, 6), _F8)),
    ),
    'auv_stab_msgs/msg/WaveElevation': (
        cdr.decode_elevation,
        lambda m: (_ns(m.header.stamp), m.elevation),
        (('elevation', 1, None, _F8),),
    ),
    'auv_stab_msgs/msg/ControllerState': (
        cdr.decode_controller_state,
        _controller_state_msg,
        (
            ('mode', 2, 0, _U8),
            ('disturbance', 2, 1, _U8),
            ('sliding_surface_roll', 1, 0, _F8),
            ('sliding_surface_pitch', 1, 1, _F8),
            ('reaching_gain_roll', 1, 2, _F8),
            ('reaching_gain_pitch', 1, 3, _F8),
            ('righting_moment_roll', 1, 4, _F8),
            ('righting_moment_pitch', 1, 5, _F8),
            ('saturated', 2, 2, _U8),
            ('input_fault', 2, 3, _U8),
            ('fault', 2, 4, _U8),
        ),
    ),
    # /auv/dvl: linear (n, 3) m/s and angular (n, 3) base_link FLU, covariance (n, 36)
    'geometry_msgs/msg/TwistWithCovarianceStamped': (
        cdr.decode_twist_covariance,
        _twist_covariance_msg,
        (('linear', 1, slice(0, 3), _F8), ('angular', 1, slice(3, 6), _F8), ('covariance', 2, _ALL, _F8)),
    ),
    # /auv/depth: position (n, 3) world ENU (z = -depth), orientation (n, 4) xyzw, covariance (n, 36)
    'geometry_msgs/msg/PoseWithCovarianceStamped': (
        cdr.decode_pose_covariance,
        _pose_covariance_msg,
        (('position', 1, slice(0, 3), _F8), ('orientation', 1, slice(3, 7), _F8), ('covariance', 2, _ALL, _F8)),
    ),
}

#: Components of the fixed-size array fields that ``_ALL`` takes whole, for the (0, k)
#: arrays of a topic without messages (a JointState's sequences have no fixed size: 0).
_WIDTHS = {
    ('sensor_msgs/msg/Imu', 'orientation'): 4,
    ('sensor_msgs/msg/Imu', 'angular_velocity'): 3,
    ('sensor_msgs/msg/Imu', 'linear_acceleration'): 3,
    ('auv_stab_msgs/msg/FinRateCommand', 'rate'): 4,
    ('geometry_msgs/msg/TwistWithCovarianceStamped', 'covariance'): 36,
    ('geometry_msgs/msg/PoseWithCovarianceStamped', 'covariance'): 36,
}


def _empty_fields(type_name: str) -> dict[str, NDArray[Any]]:
    """The named fields of a topic without messages: (0,) for scalars, (0, k) for arrays."""
    out: dict[str, NDArray[Any]] = {}
    for name, _, part, dtype in _CODECS[type_name][2]:
        if part is None or isinstance(part, int):
            out[name] = np.zeros(0, dtype=dtype)
        elif part == _ALL:
            out[name] = np.zeros((0, _WIDTHS.get((type_name, name), 0)), dtype=dtype)
        else:
            out[name] = np.zeros((0, len(range(*part.indices(1 << 16)))), dtype=dtype)
    return out


# ---------------------------------------------------------------------- DataFrame columns
#: Per type and field: (unit suffix of the column names, component names). The unit is SI,
#: as in the message (``rad``, ``rad_s``, ``m_s``, ``m_s2``, ``N``, ``N_m``, ``m``); ``''`` for a
#: dimensionless value (a quaternion component, a flag, a mode). Components None: a scalar
#: field (column ``<field>_<unit>``); ``'fin'``: one column per fin, ``fin<i>_<field>_<unit>``
#: (i = 1.., the fin numbering of FinRateCommand.msg); a tuple: ``<field>_<component>_<unit>``.
_XYZ, _QUAT = ('x', 'y', 'z'), ('x', 'y', 'z', 'w')
_UNITS: dict[str, dict[str, tuple[str, tuple[str, ...] | str | None]]] = {
    'nav_msgs/msg/Odometry': {
        'position': ('m', _XYZ),
        'orientation': ('', _QUAT),
        'linear': ('m_s', _XYZ),
        'angular': ('rad_s', _XYZ),
    },
    'sensor_msgs/msg/Imu': {
        'orientation': ('', _QUAT),
        'angular_velocity': ('rad_s', _XYZ),
        'linear_acceleration': ('m_s2', _XYZ),
    },
    'sensor_msgs/msg/JointState': {'position': ('rad', 'fin'), 'velocity': ('rad_s', 'fin'), 'effort': ('N_m', 'fin')},
    'auv_stab_msgs/msg/FinRateCommand': {'rate': ('rad_s', 'fin')},
    'geometry_msgs/msg/WrenchStamped': {'force': ('N', _XYZ), 'torque': ('N_m', _XYZ)},
    'auv_stab_msgs/msg/WaveElevation': {'elevation': ('m', None)},
    'auv_stab_msgs/msg/ControllerState': {
        'mode': ('', None),
        'disturbance': ('', None),
        'sliding_surface_roll': ('rad_s', None),
        'sliding_surface_pitch': ('rad_s', None),
        'reaching_gain_roll': ('rad_s2', None),
        'reaching_gain_pitch': ('rad_s2', None),
        'righting_moment_roll': ('N_m', None),
        'righting_moment_pitch': ('N_m', None),
        'saturated': ('', None),
        'input_fault': ('', None),
        'fault': ('', None),
    },
    'geometry_msgs/msg/TwistWithCovarianceStamped': {
        'linear': ('m_s', _XYZ),
        'angular': ('rad_s', _XYZ),
        'covariance': ('', tuple(str(i) for i in range(36))),
    },
    'geometry_msgs/msg/PoseWithCovarianceStamped': {
        'position': ('m', _XYZ),
        'orientation': ('', _QUAT),
        'covariance': ('', tuple(str(i) for i in range(36))),
    },
}


def _column(name: str, unit: str) -> str:
    return f'{name}_{unit}' if unit else name


def series_columns(series: Series) -> dict[str, NDArray[Any]]:
    """The columns of :meth:`Series.to_pandas`: name (with its unit) -> (n,) array."""
    table = _UNITS.get(series.type_name, {})
    out: dict[str, NDArray[Any]] = {}
    for name, values in series.fields.items():
        unit, parts = table.get(name, ('', None))
        if values.ndim == 1:
            out[_column(name, unit)] = values
        elif parts == 'fin' or parts is None:
            for i in range(values.shape[1]):
                out[_column(f'fin{i + 1}_{name}' if parts == 'fin' else f'{name}_{i}', unit)] = values[:, i]
        else:
            for i in range(values.shape[1]):
                part = parts[i] if i < len(parts) else str(i)
                out[_column(f'{name}_{part}', unit)] = values[:, i]
    return out


@dataclass
class Series:
    """One topic's messages as arrays, in log-time order.

    ``t`` (n,) is the header stamp (s, sim time); ``fields[name]`` is (n,) for scalars and
    (n, k) for arrays, float64 (uint8 for the uint8/bool fields of ControllerState). A topic
    without messages (a contract topic the run did not publish) has n = 0 and every field,
    shaped (0,) or (0, k).
    """

    topic: str
    type_name: str
    t: NDArray[np.float64]
    fields: dict[str, NDArray[Any]]

    def __len__(self) -> int:
        return int(self.t.size)

    def to_pandas(self) -> Any:
        """The topic as a ``pandas.DataFrame``, one row per message, indexed by its stamp.

        The index is ``t_s`` (s, sim time). Each field becomes one column per component,
        with its SI unit in the name: ``linear_x_m_s`` (a vector, frames as in the message),
        ``fin1_position_rad`` (one column per fin of a JointState or FinRateCommand),
        ``elevation_m``, ``righting_moment_roll_N_m``; dimensionless values have no unit
        suffix (``orientation_w``, ``mode``, ``saturated``). pandas is an optional
        dependency: imported here only.
        """
        import pandas as pd  # optional dependency

        return pd.DataFrame(series_columns(self), index=pd.Index(self.t, name='t_s'))


def _columns(
    bag: pathlib.Path, topic: str, type_name: str, rows: list[tuple[Any, ...]]
) -> tuple[NDArray[np.int64], dict[str, NDArray[Any]]]:
    """Stamps (ns) and named field arrays of decoded rows."""
    fields: dict[str, NDArray[Any]] = {}
    groups: dict[tuple[int, type], NDArray[Any]] = {}
    for name, index, part, dtype in _CODECS[type_name][2]:
        if (index, dtype) not in groups:
            try:
                groups[index, dtype] = np.asarray([r[index] for r in rows], dtype=dtype)
            except ValueError as err:  # a sequence field changes length between messages
                raise SeriesError(f'{bag}: {type_name}.{name} on {topic} changes length within the bag') from err
        column = groups[index, dtype]
        fields[name] = column if part is None else column[:, part]
    return np.asarray([r[0] for r in rows], dtype=np.int64), fields


def _decode(
    reader: BagReader, topic: str, type_name: str, raws: list[bytes], codec: bool
) -> tuple[NDArray[np.int64], dict[str, NDArray[Any]]]:
    decoder, from_msg, _ = _CODECS[type_name]
    if codec and all(cdr.is_little_endian(r) for r in raws):
        try:
            rows = [decoder(r) for r in raws]
        except cdr.CdrError as err:
            raise BagCorruptError(f'{reader.path}: a {type_name} message on {topic} does not decode: {err}') from err
    else:
        from rclpy.serialization import deserialize_message  # optional dependency (the fallback)

        from auv_bag.reader import message_class

        cls = message_class(type_name, reader.path)
        rows = [from_msg(deserialize_message(r, cls)) for r in raws]
    return _columns(reader.path, topic, type_name, rows)


def _types_and_hashes(reader: BagReader) -> dict[str, tuple[str, str]]:
    """Topic -> (type, recorded type hash), from the Channel records the scan found (no chunk
    is read); from ``topic_details()`` (reads every chunk) if channels live inside chunks."""
    out = {
        topic: (type_name, channel.metadata.get('topic_type_hash', ''))
        for topic, (type_name, channel) in reader.channel_topics().items()
    }
    if set(out) != set(reader.topics()):
        out = {t: (d['type'], d['type_description_hash']) for t, d in reader.topic_details().items()}
    return out


def read_series(reader: BagReader, topics: Iterable[str], *, batch: int = 8192) -> dict[str, Series]:
    """Decode the bench topics ``topics`` of an open bag into :class:`Series`.

    Topics of a type with no codec here are skipped. Decodes ``batch`` messages of a topic
    at a time (bounded memory). Raises MissingTopicError if a topic is not in the bag,
    BagCorruptError for a message that does not decode, SeriesError for a sequence field
    whose length changes within the bag.
    """
    topics = list(topics)
    details = _types_and_hashes(reader)
    missing = [t for t in topics if t not in details]
    if missing:
        raise MissingTopicError(
            f'{reader.path}: topic(s) {", ".join(missing)} not in the bag '
            f'(it has {", ".join(sorted(details)) or "no topics"})'
        )
    wanted = [t for t in topics if details[t][0] in _CODECS]
    codec = {t: details[t][1] == cdr.TYPE_HASHES.get(details[t][0]) for t in wanted}
    pending: dict[str, list[bytes]] = {t: [] for t in wanted}
    parts: dict[str, list[tuple[NDArray[np.int64], dict[str, NDArray[Any]]]]] = {t: [] for t in wanted}

    def flush(topic: str) -> None:
        if pending[topic]:
            parts[topic].append(_decode(reader, topic, details[topic][0], pending[topic], codec[topic]))
            pending[topic] = []

    if wanted:
        for m in reader.messages(wanted):
            box = pending[m.topic]
            box.append(m.data)
            if len(box) >= batch:
                flush(m.topic)
    out: dict[str, Series] = {}
    for topic in wanted:
        flush(topic)
        chunks = parts[topic]
        if chunks:
            stamps = np.concatenate([c[0] for c in chunks])
            try:
                fields = {n: np.concatenate([c[1][n] for c in chunks]) for n in chunks[0][1]}
            except ValueError as err:
                raise SeriesError(f'{reader.path}: a sequence field of {topic} changes length within the bag') from err
        else:
            stamps, fields = np.zeros(0, dtype=np.int64), _empty_fields(details[topic][0])
        out[topic] = Series(topic, details[topic][0], stamps * 1e-9, fields)
    return out


def _roll_pitch(odom: Series) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Roll and pitch (rad, NED/FRD) of each /auv/odom sample."""
    if len(odom) == 0:
        return np.zeros(0), np.zeros(0)
    angles = np.array([quaternion_enu_to_euler_ned(row) for row in odom.fields['orientation']])
    return angles[:, 0], angles[:, 1]


# ---------------------------------------------------------------------- a run
@dataclass
class RunData:
    """What a bag holds of one run, as arrays (angles in rad, NED/FRD, as the cores use)."""

    bag: pathlib.Path
    truncated: bool
    lost_bytes: int
    topics: dict[str, str]  # topic -> type, everything the bag holds
    metadata: dict[str, Any] | None  # the parsed rosbag2_bagfile_information (metadata.yaml)
    series: dict[str, Series]
    t: NDArray[np.float64]  # (n,) s, /auv/odom stamps
    phi: NDArray[np.float64]  # (n,) roll, rad
    theta: NDArray[np.float64]  # (n,) pitch, rad

    @property
    def t_end(self) -> float:
        """Last odometry stamp (s); 0 without samples."""
        return float(self.t[-1]) if self.t.size else 0.0

    def to_pandas(self, topic: str | None = None) -> Any:
        """The run as a ``pandas.DataFrame``, indexed by time ``t_s`` (s, sim time).

        ``topic`` None (default): the attitude, one row per ``/auv/odom`` message, the
        columns ``phi_rad`` and ``theta_rad`` (roll and pitch, NED/FRD, as :attr:`phi` and
        :attr:`theta`). A topic name: that topic's :meth:`Series.to_pandas` (the topic must
        have been read: :func:`load_run`'s ``topics`` or ``optional``), else
        :class:`MissingTopicError`. pandas is an optional dependency: imported here only.
        """
        if topic is not None:
            if topic not in self.series:
                raise MissingTopicError(
                    f'{self.bag}: topic {topic} was not read (read: '
                    f'{", ".join(sorted(self.series))}); pass it to load_run(topics=...)'
                )
            return self.series[topic].to_pandas()
        import pandas as pd  # optional dependency

        return pd.DataFrame({'phi_rad': self.phi, 'theta_rad': self.theta}, index=pd.Index(self.t, name='t_s'))


def load_run(bag: pathlib.Path | str, topics: Iterable[str] = (ODOM,), *, optional: Iterable[str] = ()) -> RunData:
    """Read a run's series from a bag: ``topics`` are required, ``optional`` read if present.

    An optional topic the bag does not hold is left out of ``series``; one it holds without
    messages gives an empty :class:`Series` (the sensor topics of a run that did not publish
    them: ``auv_io.contract.OPTIONAL_TOPICS``).

    Raises BagError subclasses (not a bag, cut before its first record, missing topic) and
    SeriesError (no odometry sample).
    """
    path = pathlib.Path(bag)
    reader = BagReader(path)
    have = {t: i.type_name for t, i in reader.topics().items()}
    need = list(dict.fromkeys([ODOM, *topics]))
    missing = [t for t in need if t not in have]
    if missing:
        raise MissingTopicError(
            f'{path}: topic {", ".join(missing)} is missing; the report needs it '
            f'(the bag has {", ".join(sorted(have)) or "no topics"})'
        )
    extra = [t for t in optional if t in have and t not in need]
    series = read_series(reader, need + extra)
    odom = series[ODOM]
    if len(odom) == 0:
        cut = ' (the bag is cut short before its first complete chunk)' if reader.truncated else ''
        raise SeriesError(f'{path}: topic /auv/odom holds no message{cut}')
    phi, theta = _roll_pitch(odom)
    return RunData(
        bag=path,
        truncated=bool(reader.truncated),
        lost_bytes=int(reader.lost_bytes),
        topics=have,
        metadata=reader.metadata,
        series=series,
        t=odom.t,
        phi=phi,
        theta=theta,
    )


@dataclass
class Attitude:
    """Roll and pitch of a run (rad, NED/FRD), one sample per /auv/odom message."""

    t: NDArray[np.float64]  # (n,) s, sim time
    phi: NDArray[np.float64]  # (n,) rad
    theta: NDArray[np.float64]  # (n,) rad
    truncated: bool


def read_attitude(bag: pathlib.Path | str) -> Attitude:
    """Roll and pitch time series from a bag's ``/auv/odom`` (empty arrays if it holds none:
    the campaign rows tell a failed run by that)."""
    reader = BagReader(pathlib.Path(bag))
    if ODOM not in reader.topics():
        raise MissingTopicError(f'{bag}: topic /auv/odom is missing; the statistics need it')
    type_name, type_hash = _types_and_hashes(reader)[ODOM]
    if type_name == 'nav_msgs/msg/Odometry' and type_hash == cdr.TYPE_HASHES.get(type_name):
        # the usual bag (one publisher, one layout): the columns as arrays, not message by message
        columns = cdr.odometry_columns([m.data for m in reader.messages([ODOM])])
        if columns is not None:
            stamps, quat = columns
            phi, theta = roll_pitch_ned_from_quaternions_enu(quat)
            return Attitude(cast(NDArray[np.float64], stamps * 1e-9), phi, theta, bool(reader.truncated))
    odom = read_series(reader, [ODOM])[ODOM]
    phi, theta = _roll_pitch(odom)
    return Attitude(odom.t, phi, theta, bool(reader.truncated))
