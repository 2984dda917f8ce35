"""Exceptions of the auv_sil bag library: one base class, specific subclasses.

Every message is one line that names the file (or type) and the problem, so a CLI can
print ``ERROR: <message>`` and exit non-zero without a traceback.
"""

from __future__ import annotations

__all__ = [
    "BagCorruptError",
    "BagError",
    "BagExistsError",
    "BagTruncatedError",
    "BagWriteError",
    "DefinitionNotFoundError",
    "MissingTopicError",
    "NotABagError",
    "TypeNameError",
    "TypeResolutionError",
]


class BagError(Exception):
    """Base class of every error this library raises. Its message is one line."""

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(str(message).split()))


class NotABagError(BagError):
    """The path is missing, not an MCAP file, or a directory that holds no bag."""


class BagTruncatedError(BagError):
    """The file is MCAP but cut so short that not one record can be read."""


class BagCorruptError(BagError):
    """A complete record of the file cannot be decoded (bad compression, CRC, layout)."""


class MissingTopicError(BagError):
    """A topic that was asked for is not in the bag."""


class BagWriteError(BagError):
    """A write was refused: unknown topic, bad timestamp or data, closed writer, I/O."""


class BagExistsError(BagWriteError):
    """The output bag directory already exists and is not empty."""


class TypeNameError(BagError):
    """A ROS type name is not of the form ``pkg/msg/Type``."""


class DefinitionNotFoundError(BagError):
    """No ``.msg`` file for a type (or one of its dependencies) on any prefix."""


class TypeResolutionError(BagError):
    """A type name does not import as a ROS message class (``pkg.msg.Type``)."""
