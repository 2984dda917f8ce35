"""Shared fixtures: an isolated ROS 2 environment per test, deadlines on every wait."""
from __future__ import annotations

import itertools
import os
import pathlib
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'tests'))

from auv_io.dds_profile import use_bench_dds_profile  # noqa: E402

# In-test rclpy contexts and the processes the tests start use the bench's DDS profile
# (50 ms reliable heartbeats), as the nodes and the runner do.
use_bench_dds_profile()

_DOMAINS = itertools.count((os.getpid() * 7) % 50)


def next_domain_id() -> int:
    """A ROS_DOMAIN_ID (1..100) for a process that exits at once (no lock held): bad-input
    tests whose nodes never join the graph. Tests whose nodes talk use ``ros_env``."""
    return 1 + next(_DOMAINS) % 100


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch):
    """Environment of one integration test: its own domain, localhost-only discovery.

    The domain id is claimed with the runner's lock files (``auv_sil.graph.runner.claim_domain``),
    so no other test, run or test session on this machine uses it at the same time. Applied
    to this process (for in-test rclpy contexts) and returned for child processes.
    """
    from auv_sil.graph.runner import claim_domain

    with claim_domain() as domain:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
        monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
        monkeypatch.delenv('ROS_STATIC_PEERS', raising=False)
        yield dict(os.environ)
