"""The exceptions of ``auv_recorder``: one base, :class:`RecorderError`.

::

    RecorderError
    └── LiveError      a live-view option is out of range, or its server cannot start

Bag errors are the bag library's own (:class:`auv_bag.BagError`).
"""

from __future__ import annotations

__all__ = ['RecorderError', 'LiveError']


class RecorderError(Exception):
    """Base class of every error ``auv_recorder`` raises (one-line message)."""

    def __init__(self, message: object = '') -> None:
        super().__init__(' '.join(str(message).split()))


class LiveError(RecorderError, ValueError):
    """A live-view option is out of range, or the live server cannot start."""
