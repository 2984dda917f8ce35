"""The rosbag2 metadata model: ``metadata.yaml`` and the offered QoS profiles.

What rosbag2 (Jazzy, rosbag2 0.26) stores about a bag besides its messages:

* ``metadata.yaml``: ``rosbag2_bagfile_information`` **version 9** (rosbag2_storage's
  ``BagMetadata``; fields in the order of ``convert<rosbag2_storage::BagMetadata>::encode``
  in ``rosbag2_storage/yaml.hpp``; since ros2/rosbag2#1476 ``offered_qos_profiles`` is a YAML
  list there and QoS policies are names). :func:`bagfile_information` builds the mapping,
  :func:`render_metadata_yaml` its text, :func:`write_metadata_yaml` replaces the file
  atomically. The same text without the top key is the MCAP ``rosbag2`` metadata record.
* ``offered_qos_profiles``: per topic, the QoS profiles its publishers offered
  (:class:`QosProfile`), as the YAML string of ``rosbag2_storage::serialize_rclcpp_qos_vector``
  in the MCAP channel metadata (:func:`offered_qos_yaml`, :func:`parse_offered_qos_yaml`)
  and as a list in ``metadata.yaml``.

The YAML text is ``yaml.safe_dump``'s block style, keys in insertion order; readers
(rosbag2's yaml-cpp, rosbags, PyYAML) read the data, not the layout. Used by the writer
(:mod:`auv_bag.writer`) and by recovery (:mod:`auv_bag.recovery`). Never imports rclpy.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

import yaml

__all__ = [
    'BAGFILE_INFORMATION_VERSION',
    'DURATION_INFINITE',
    'Durability',
    'History',
    'Liveliness',
    'QosProfile',
    'Reliability',
    'SERIALIZATION_FORMAT',
    'STORAGE_IDENTIFIER',
    'TopicSummary',
    'bagfile_information',
    'default_ros_distro',
    'offered_qos_yaml',
    'parse_offered_qos_yaml',
    'render_metadata_yaml',
    'write_metadata_yaml',
]


#: ``rosbag2_storage::BagMetadata::version`` written by rosbag2 on Jazzy.
BAGFILE_INFORMATION_VERSION = 9
#: Storage plugin id recorded in metadata.yaml.
STORAGE_IDENTIFIER = 'mcap'
#: Serialization format of every topic (CDR, as rmw produces it).
SERIALIZATION_FORMAT = 'cdr'


class History(Enum):
    """``rmw_qos_history_policy_t`` as rosbag2 (metadata v9) spells it."""

    SYSTEM_DEFAULT = 'system_default'
    KEEP_LAST = 'keep_last'
    KEEP_ALL = 'keep_all'
    UNKNOWN = 'unknown'


class Reliability(Enum):
    """``rmw_qos_reliability_policy_t`` as rosbag2 (metadata v9) spells it."""

    SYSTEM_DEFAULT = 'system_default'
    RELIABLE = 'reliable'
    BEST_EFFORT = 'best_effort'
    UNKNOWN = 'unknown'
    BEST_AVAILABLE = 'best_available'


class Durability(Enum):
    """``rmw_qos_durability_policy_t`` as rosbag2 (metadata v9) spells it."""

    SYSTEM_DEFAULT = 'system_default'
    TRANSIENT_LOCAL = 'transient_local'
    VOLATILE = 'volatile'
    UNKNOWN = 'unknown'
    BEST_AVAILABLE = 'best_available'


class Liveliness(Enum):
    """``rmw_qos_liveliness_policy_t`` as rosbag2 (metadata v9) spells it."""

    SYSTEM_DEFAULT = 'system_default'
    AUTOMATIC = 'automatic'
    MANUAL_BY_TOPIC = 'manual_by_topic'
    UNKNOWN = 'unknown'
    BEST_AVAILABLE = 'best_available'


#: ``RMW_DURATION_INFINITE`` as (sec, nsec): what rmw reports for an unset duration.
DURATION_INFINITE = (9223372036, 854775807)

# rclpy's integer policy values (rmw enums) -> our enums.
_RMW_HISTORY = {0: History.SYSTEM_DEFAULT, 1: History.KEEP_LAST, 2: History.KEEP_ALL, 3: History.UNKNOWN}
_RMW_RELIABILITY = {
    0: Reliability.SYSTEM_DEFAULT,
    1: Reliability.RELIABLE,
    2: Reliability.BEST_EFFORT,
    3: Reliability.UNKNOWN,
    4: Reliability.BEST_AVAILABLE,
}
_RMW_DURABILITY = {
    0: Durability.SYSTEM_DEFAULT,
    1: Durability.TRANSIENT_LOCAL,
    2: Durability.VOLATILE,
    3: Durability.UNKNOWN,
    4: Durability.BEST_AVAILABLE,
}
_RMW_LIVELINESS = {
    0: Liveliness.SYSTEM_DEFAULT,
    1: Liveliness.AUTOMATIC,
    3: Liveliness.MANUAL_BY_TOPIC,
    4: Liveliness.UNKNOWN,
    5: Liveliness.BEST_AVAILABLE,
}


def _duration_from_ns(nanoseconds: int) -> tuple[int, int]:
    if nanoseconds >= 9223372036854775807:
        return DURATION_INFINITE
    return (nanoseconds // 1_000_000_000, nanoseconds % 1_000_000_000)


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile, as rosbag2 records it per publisher of a topic.

    The defaults are what ``ros2 bag record`` on Jazzy (Fast DDS) stores for a publisher
    with rclpy's default QoS: rmw's endpoint info carries no history, so history is
    ``unknown`` with depth 0, and unset durations come back as ``RMW_DURATION_INFINITE``.
    Durations are ``(sec, nsec)`` pairs.
    """

    history: History = History.UNKNOWN
    depth: int = 0
    reliability: Reliability = Reliability.RELIABLE
    durability: Durability = Durability.VOLATILE
    deadline: tuple[int, int] = DURATION_INFINITE
    lifespan: tuple[int, int] = DURATION_INFINITE
    liveliness: Liveliness = Liveliness.AUTOMATIC
    liveliness_lease_duration: tuple[int, int] = DURATION_INFINITE
    avoid_ros_namespace_conventions: bool = False

    @classmethod
    def from_rclpy(cls, profile: Any) -> QosProfile:
        """Convert an ``rclpy.qos.QoSProfile`` (duck-typed; rclpy is not imported).

        Zero durations (rclpy's "default") become ``RMW_DURATION_INFINITE``, as rmw reports
        them to a recorder.
        """

        def policy(value: Any, table: Mapping[int, Any], default: Any) -> Any:
            return table.get(int(getattr(value, 'value', value)), default)

        def duration(value: Any) -> tuple[int, int]:
            nanoseconds = int(getattr(value, 'nanoseconds', value) or 0)
            return DURATION_INFINITE if nanoseconds == 0 else _duration_from_ns(nanoseconds)

        return cls(
            history=policy(profile.history, _RMW_HISTORY, History.UNKNOWN),
            depth=int(profile.depth),
            reliability=policy(profile.reliability, _RMW_RELIABILITY, Reliability.UNKNOWN),
            durability=policy(profile.durability, _RMW_DURABILITY, Durability.UNKNOWN),
            deadline=duration(profile.deadline),
            lifespan=duration(profile.lifespan),
            liveliness=policy(profile.liveliness, _RMW_LIVELINESS, Liveliness.UNKNOWN),
            liveliness_lease_duration=duration(profile.liveliness_lease_duration),
            avoid_ros_namespace_conventions=bool(profile.avoid_ros_namespace_conventions),
        )

    def as_dict(self) -> dict[str, Any]:
        """The profile as the ordered mapping ``convert<Rosbag2QoS>::encode`` produces."""
        return {
            'history': self.history.value,
            'depth': int(self.depth),
            'reliability': self.reliability.value,
            'durability': self.durability.value,
            'deadline': {'sec': self.deadline[0], 'nsec': self.deadline[1]},
            'lifespan': {'sec': self.lifespan[0], 'nsec': self.lifespan[1]},
            'liveliness': self.liveliness.value,
            'liveliness_lease_duration': {
                'sec': self.liveliness_lease_duration[0],
                'nsec': self.liveliness_lease_duration[1],
            },
            'avoid_ros_namespace_conventions': bool(self.avoid_ros_namespace_conventions),
        }


def _dump(document: Any) -> str:
    """``yaml.safe_dump`` in block style, keys in insertion order, no line folding."""
    return yaml.safe_dump(document, default_flow_style=False, sort_keys=False, allow_unicode=True, width=2**31 - 1)


def offered_qos_yaml(profiles: Sequence[QosProfile | Mapping[str, Any]]) -> str:
    """The ``offered_qos_profiles`` YAML string rosbag2 puts in MCAP channel metadata.

    A block sequence of maps, no trailing newline, as ``YAML::Dump`` of
    ``convert<std::vector<rclcpp::QoS>>::encode`` gives it; ``[]`` for no profile.
    """
    if not profiles:
        return '[]'
    dicts = [p.as_dict() if isinstance(p, QosProfile) else dict(p) for p in profiles]
    return _dump(dicts).rstrip('\n')


def parse_offered_qos_yaml(text: str) -> list[dict[str, Any]]:
    """Parse an ``offered_qos_profiles`` YAML string into a list of profile mappings.

    Raises:
        ValueError: the text is not YAML, or not a list of mappings.
    """
    if text.strip() == '':
        return []
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as err:
        raise ValueError(f'offered_qos_profiles is not YAML: {err}') from err
    if document is None:
        return []
    if not isinstance(document, list) or not all(isinstance(p, dict) for p in document):
        raise ValueError('offered_qos_profiles must be a YAML list of mappings')
    return [dict(p) for p in document]


# --------------------------------------------------------------------------------------
# metadata.yaml
# --------------------------------------------------------------------------------------


@dataclass
class TopicSummary:
    """One topic's entry in ``topics_with_message_count``.

    Attributes:
        name: topic name.
        type_name: ``pkg/msg/Type``.
        offered_qos_profiles: profile mappings (see :meth:`QosProfile.as_dict`).
        type_description_hash: ``RIHS01_...`` or ``""``.
        message_count: messages of this topic in the file(s).
        serialization_format: ``cdr``.
    """

    name: str
    type_name: str
    offered_qos_profiles: list[dict[str, Any]]
    type_description_hash: str
    message_count: int
    serialization_format: str = SERIALIZATION_FORMAT


def bagfile_information(
    *,
    relative_path: str,
    topics: Sequence[TopicSummary],
    starting_time_ns: int,
    duration_ns: int,
    ros_distro: str,
    custom_data: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` mapping (version 9) of a one-file MCAP bag.

    Field order is that of ``convert<rosbag2_storage::BagMetadata>::encode``.
    ``compression_format``/``compression_mode`` stay empty: they describe rosbag2's own
    file/message compression, not MCAP chunk compression.
    """
    message_count = sum(t.message_count for t in topics)
    return {
        'version': BAGFILE_INFORMATION_VERSION,
        'storage_identifier': STORAGE_IDENTIFIER,
        'duration': {'nanoseconds': int(duration_ns)},
        'starting_time': {'nanoseconds_since_epoch': int(starting_time_ns)},
        'message_count': message_count,
        'topics_with_message_count': [
            {
                'topic_metadata': {
                    'name': t.name,
                    'type': t.type_name,
                    'serialization_format': t.serialization_format,
                    'offered_qos_profiles': list(t.offered_qos_profiles),
                    'type_description_hash': t.type_description_hash,
                },
                'message_count': t.message_count,
            }
            for t in topics
        ],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [relative_path],
        'files': [
            {
                'path': relative_path,
                'starting_time': {'nanoseconds_since_epoch': int(starting_time_ns)},
                'duration': {'nanoseconds': int(duration_ns)},
                'message_count': message_count,
            }
        ],
        'custom_data': dict(custom_data) if custom_data else None,
        'ros_distro': ros_distro,
    }


def render_metadata_yaml(information: Mapping[str, Any], *, wrapped: bool = True) -> str:
    """YAML text of a ``rosbag2_bagfile_information`` mapping (``yaml.safe_dump``).

    Args:
        information: from :func:`bagfile_information`.
        wrapped: True for ``metadata.yaml`` (under the ``rosbag2_bagfile_information``
            key), False for the MCAP ``rosbag2`` metadata record's ``serialized_metadata``.
    """
    return _dump({'rosbag2_bagfile_information': dict(information)} if wrapped else dict(information))


def write_metadata_yaml(bag_dir: Path, text: str, *, fsync: bool = False) -> Path:
    """Atomically (re)write ``<bag_dir>/metadata.yaml`` with ``text`` (temp + os.replace)."""
    target = bag_dir / 'metadata.yaml'
    temporary = bag_dir / '.metadata.yaml.tmp'
    with open(temporary, 'w', encoding='utf-8') as handle:
        handle.write(text)
        handle.flush()
        if fsync:
            os.fsync(handle.fileno())
    os.replace(temporary, target)
    return target


def default_ros_distro() -> str:
    """``$ROS_DISTRO``, or ``jazzy`` where it is not set (the PyPI wheels set nothing)."""
    return os.environ.get('ROS_DISTRO') or 'jazzy'
