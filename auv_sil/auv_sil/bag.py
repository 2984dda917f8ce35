"""rosbag2 (Jazzy) compatible MCAP bags in pure Python: write, read, recover.

This is the public face of the bag library; the work is done in
:mod:`auv_sil.bag_writer`, :mod:`auv_sil.bag_reader` and :mod:`auv_sil.msgdefs`, and the
format is described in ``docs/bags.md``.

Writing (the recorder passes sim time)::

    from rclpy.serialization import serialize_message
    from auv_sil.bag import BagWriter

    with BagWriter("bags/run1") as writer:
        writer.add_topic("/clock", "rosgraph_msgs/msg/Clock")
        writer.write("/clock", serialize_message(clock), log_time_ns=t_ns)

Reading, also a bag whose recorder was killed::

    from auv_sil.bag import BagReader, read_bag

    reader = BagReader("bags/run1")
    reader.topics()          # {"/clock": TopicInfo("rosgraph_msgs/msg/Clock", 1000)}
    reader.truncated         # True if the recorder never closed the file
    for msg in reader.messages(["/clock"], decode=True):
        msg.topic, msg.type_name, msg.log_time_ns, msg.data, msg.publish_time_ns, msg.sequence
    for topic, type_name, log_time_ns, raw in read_bag("bags/run1"):
        ...

Repairing a cut-short bag (rebuild metadata.yaml, optionally close the MCAP file)::

    from auv_sil.bag import recover
    report = recover("bags/run1", repair_mcap=True)
    report.lost_bytes, report.message_count

Importing this module does not import rclpy; only ``messages(decode=True)`` does.
"""

from __future__ import annotations

from .bag_errors import (
    BagCorruptError,
    BagError,
    BagExistsError,
    BagTruncatedError,
    BagWriteError,
    DefinitionNotFoundError,
    MissingTopicError,
    NotABagError,
    TypeNameError,
    TypeResolutionError,
)
from .bag_reader import (
    BagMessage,
    BagReader,
    McapFileReport,
    RecoveryReport,
    TopicInfo,
    read_bag,
    recover,
)
from .bag_writer import (
    BAGFILE_INFORMATION_VERSION,
    DURATION_INFINITE,
    BagWriter,
    Compression,
    Durability,
    History,
    Liveliness,
    QosProfile,
    Reliability,
    offered_qos_yaml,
    parse_offered_qos_yaml,
)
from .msgdefs import (
    MessageDefinition,
    full_definition,
    message_definition,
    type_description_hash,
)

__all__ = [
    "BAGFILE_INFORMATION_VERSION",
    "DURATION_INFINITE",
    "BagCorruptError",
    "BagError",
    "BagExistsError",
    "BagMessage",
    "BagReader",
    "BagTruncatedError",
    "BagWriteError",
    "BagWriter",
    "Compression",
    "DefinitionNotFoundError",
    "Durability",
    "History",
    "Liveliness",
    "McapFileReport",
    "MessageDefinition",
    "MissingTopicError",
    "NotABagError",
    "QosProfile",
    "RecoveryReport",
    "Reliability",
    "TopicInfo",
    "TypeNameError",
    "TypeResolutionError",
    "full_definition",
    "message_definition",
    "offered_qos_yaml",
    "parse_offered_qos_yaml",
    "read_bag",
    "recover",
    "type_description_hash",
]
