"""rosbag2 (Jazzy) compatible MCAP bags in pure Python: write, read, recover (no ROS needed).

The public surface is small, as in rosbags: :class:`Writer`, :class:`Reader` (and
:func:`read_bag`), :func:`recover`, :func:`load_run` for a run's time series, and one
error base, :class:`BagError`, with a subclass per kind (:mod:`auv_bag.errors`).

The rest is in the modules; ``docs/reference/bags.md`` describes the format. Each
module does one job:

- :mod:`auv_bag.writer`: :class:`BagWriter` (chunks, indexes, summary, robust to a kill);
- :mod:`auv_bag.reader`: :class:`BagReader`, :func:`read_bag` (complete or cut short);
- :mod:`auv_bag.recovery`: :func:`recover` (rebuild metadata.yaml, close a cut file);
- :mod:`auv_bag.metadata`: the ``metadata.yaml`` model and the offered QoS profiles;
- :mod:`auv_bag.records`: the MCAP record layouts the three above share;
- :mod:`auv_bag.msgdefs`: message definitions (schema text) and type hashes;
- :mod:`auv_sil.errors`: :class:`BagError` and its subclasses (under ``SilError``).

Writing (the recorder passes sim time)::

    from rclpy.serialization import serialize_message
    from auv_bag import BagWriter

    with BagWriter("bags/run1") as writer:
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        writer.write("/clock", serialize_message(clock), log_time_ns=t_ns)

Reading, also a bag whose recorder was killed::

    from auv_bag import BagReader, read_bag

    reader = BagReader("bags/run1")
    reader.topics()          # {"/clock": TopicInfo("rosgraph_msgs/msg/Clock", 1000)}
    reader.truncated         # True if the recorder never closed the file
    for msg in reader.messages(["/clock"], decode=True):
        msg.topic, msg.type_name, msg.log_time_ns, msg.data, msg.publish_time_ns, msg.sequence
    for topic, type_name, log_time_ns, raw in read_bag("bags/run1"):
        ...

Repairing a cut-short bag (rebuild metadata.yaml, optionally close the MCAP file)::

    from auv_bag import recover
    report = recover("bags/run1", repair_mcap=True)
    report.lost_bytes, report.message_count

Importing this module does not import rclpy; only ``messages(decode=True)`` does.
"""

from __future__ import annotations

from .errors import (
    BagCorruptError,
    BagError,
    BagExistsError,
    BagTruncatedError,
    BagWriteError,
    DefinitionNotFoundError,
    MissingTopicError,
    NotABagError,
    SeriesError,
    TypeNameError,
    TypeResolutionError,
)
from .metadata import QosProfile
from .reader import BagMessage, BagReader, TopicInfo, read_bag
from .recovery import RecoveryReport, recover
from .writer import BagWriter, Compression

#: The names of rosbags' high-level API.
Reader = BagReader
Writer = BagWriter


def load_run(path, **kwargs):  # type: ignore[no-untyped-def]
    """A run's time series (:func:`auv_bag.series.load_run`): imported on use, so reading
    or writing a bag does not import numpy's decoders."""
    from .series import load_run as _load_run

    return _load_run(path, **kwargs)


__all__ = [
    'BagCorruptError',
    'BagError',
    'BagExistsError',
    'BagMessage',
    'BagReader',
    'BagTruncatedError',
    'BagWriteError',
    'BagWriter',
    'Compression',
    'DefinitionNotFoundError',
    'MissingTopicError',
    'NotABagError',
    'QosProfile',
    'Reader',
    'RecoveryReport',
    'SeriesError',
    'TopicInfo',
    'TypeNameError',
    'TypeResolutionError',
    'Writer',
    'load_run',
    'read_bag',
    'recover',
]
