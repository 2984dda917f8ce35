"""Status lines of a node (``READY``, ``PROGRESS``, ``DONE``, ``STOPPED``, ``CLOSED``) on a
channel that logs cannot reach.

A node's stdout and stderr carry its logs, and anything a library prints (the live view's
server, rclpy, numba) lands there too, at any time and from any thread: a supervisor that
parsed its results out of stdout could read a line torn by a log line
(``rtf=2.533Dropping client ...``, issue 24). So a supervisor that wants the status lines
(:mod:`auv_sil.graph.runner`) opens a pipe, passes its write end to the child and names it
in the environment variable :data:`STATUS_FD_ENV`; :func:`status` writes each line there
with one ``os.write`` (a pipe write of at most ``PIPE_BUF`` bytes is atomic, so lines from
several threads never interleave). Nothing else in the process knows that descriptor.

Each line also goes to stdout, as before, for a person and for a node started by hand.
"""
from __future__ import annotations

import os
import sys
import threading

__all__ = ['STATUS_FD_ENV', 'status', 'parse_fields']

#: Environment variable naming the inherited file descriptor that receives status lines.
STATUS_FD_ENV = 'AUV_SIL_STATUS_FD'
#: Longest status line written in one piece (Linux PIPE_BUF).
MAX_LINE_BYTES = 4096

_lock = threading.Lock()


def _status_fd() -> int | None:
    text = os.environ.get(STATUS_FD_ENV, '')
    return int(text) if text.isdigit() else None


def status(line: str) -> None:
    """Print ``line`` to stdout and write it, whole, to the status descriptor (if one was passed)."""
    line = ' '.join(line.split())  # one line, always
    print(line, flush=True)
    fd = _status_fd()
    if fd is None:
        return
    data = (line + '\n').encode()
    if len(data) > MAX_LINE_BYTES:  # never sent torn: the reader would take a part for the whole
        data = (line.split(' ', 1)[0] + ' truncated=1\n').encode()
    with _lock:
        try:
            os.write(fd, data)
        except OSError:  # the supervisor has gone: stdout still has the line
            pass


def parse_fields(text: str) -> dict[str, str]:
    """The ``key=value`` fields of a status line (``DONE steps=10 sim_s=0.010 ...``)."""
    return dict(kv.split('=', 1) for kv in text.split()[1:] if '=' in kv)
