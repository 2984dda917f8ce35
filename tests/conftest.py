"""Shared fixtures: an isolated ROS 2 environment per test, deadlines on every wait."""
from __future__ import annotations

import itertools
import os
import pathlib
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'tests'))

# Domain ids 1..100 are handed out round-robin from a per-process start, so that two test
# sessions on one machine are unlikely to share one, and no two tests of a session do.
_DOMAINS = itertools.count((os.getpid() * 7) % 50)


def next_domain_id() -> int:
    """A ROS_DOMAIN_ID for one test (1..100)."""
    return 1 + next(_DOMAINS) % 100


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    """Environment of one integration test: its own domain, localhost-only discovery.

    Applied to this process (for in-test rclpy contexts) and returned for child processes.
    """
    domain = str(next_domain_id())
    monkeypatch.setenv('ROS_DOMAIN_ID', domain)
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
    monkeypatch.delenv('ROS_STATIC_PEERS', raising=False)
    return dict(os.environ)
