"""The exceptions of the bag library: one base, :class:`BagError`, and a subclass per kind.

::

    BagError
    ├── NotABagError, BagTruncatedError, BagCorruptError, MissingTopicError
    ├── TypeNameError, DefinitionNotFoundError, TypeResolutionError
    ├── SeriesError    the messages of a topic do not form one time series
    └── BagWriteError
        └── BagExistsError

Every message is one line (white space, newlines included, is folded to single spaces).
"""

from __future__ import annotations

__all__ = [
    'BagError',
    'NotABagError',
    'BagTruncatedError',
    'BagCorruptError',
    'MissingTopicError',
    'BagWriteError',
    'BagExistsError',
    'TypeNameError',
    'DefinitionNotFoundError',
    'TypeResolutionError',
    'SeriesError',
]


class BagError(Exception):
    """Base class of every error of the bag library (``auv_bag``)."""

    def __init__(self, message: object = '') -> None:
        super().__init__(' '.join(str(message).split()))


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


class SeriesError(BagError):
    """The messages of a topic cannot be read as one time series (a sequence field changes
    length within the bag, or a topic the series needs holds no message)."""
