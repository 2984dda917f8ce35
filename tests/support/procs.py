"""Test helpers for real processes: find children in /proc, read their environment, run a node.

Linux only (reads ``/proc``). Nothing here waits without a deadline.
"""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys
from collections.abc import Sequence
from dataclasses import dataclass

from auv_sil.graph.runner import find_executable


def children_of(pid: int) -> dict[int, str]:
    """Live (not zombie) direct children of ``pid``: pid -> command line."""
    out: dict[int, str] = {}
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            stat = pathlib.Path('/proc', entry, 'stat').read_text()
            cmdline = pathlib.Path('/proc', entry, 'cmdline').read_bytes()
        except OSError:
            continue
        fields = stat.rsplit(')', 1)[1].split()
        state, ppid = fields[0], int(fields[1])
        if ppid == pid and state != 'Z':
            out[int(entry)] = cmdline.replace(b'\0', b' ').decode(errors='replace').strip()
    return out


def alive(pid: int) -> bool:
    """True if ``pid`` exists and is not a zombie."""
    try:
        stat = pathlib.Path('/proc', str(pid), 'stat').read_text()
    except OSError:
        return False
    return stat.rsplit(')', 1)[1].split()[0] != 'Z'


def processes_mentioning(text: str) -> dict[int, str]:
    """Every live process whose command line contains ``text`` (pid -> command line)."""
    out: dict[int, str] = {}
    for entry in os.listdir('/proc'):
        if not entry.isdigit() or int(entry) == os.getpid():
            continue
        try:
            cmdline = pathlib.Path('/proc', entry, 'cmdline').read_bytes().replace(b'\0', b' ').decode(
                errors='replace')
        except OSError:
            continue
        if text in cmdline and alive(int(entry)):
            out[int(entry)] = cmdline.strip()
    return out


def environ_of(pid: int) -> dict[str, str]:
    """The environment ``pid`` was started with."""
    raw = pathlib.Path('/proc', str(pid), 'environ').read_bytes()
    return dict(item.split('=', 1) for item in raw.decode(errors='replace').split('\0') if '=' in item)


@dataclass
class Finished:
    """What a process printed and how it ended."""

    returncode: int
    stdout: str
    stderr: str


def node_argv(package: str, executable: str, ros_args: Sequence[str]) -> list[str]:
    """argv of a node executable as ``ros2 run`` would start it, with ``--ros-args ...``."""
    return [sys.executable, str(find_executable(package, executable)), '--ros-args', *ros_args]


def start_node(package: str, executable: str, ros_args: Sequence[str], env: dict[str, str]) -> subprocess.Popen:
    """Start a node process with its output captured (text)."""
    env = {**env, 'PYTHONUNBUFFERED': '1', 'RCUTILS_COLORIZED_OUTPUT': '0'}
    return subprocess.Popen(node_argv(package, executable, ros_args), env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)


def finish(proc: subprocess.Popen, timeout: float) -> Finished:
    """Wait up to ``timeout`` s for ``proc``; kill it if it is still running then (and fail)."""
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate(timeout=10.0)
        raise AssertionError(f'process {proc.args!r} still running after {timeout} s; killed.\n'
                             f'stdout: {out}\nstderr: {err}') from None
    return Finished(proc.returncode, out, err)
