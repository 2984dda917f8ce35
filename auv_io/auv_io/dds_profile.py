"""The bench's DDS configuration, without rclpy: importable by the runner and the tests
before any participant exists.
"""
from __future__ import annotations

import os
import pathlib
from collections.abc import MutableMapping

__all__ = ['DDS_PROFILE', 'use_bench_dds_profile']

#: The bench's Fast DDS profile: reliable writers send a HEARTBEAT every 50 ms instead of
#: every 3 s, so a sample the transport dropped is repaired within about 60 ms (the file
#: says why and what was measured; docs/reference/graph.md, "Reliable repair").
DDS_PROFILE = pathlib.Path(__file__).with_name('fastdds_profiles.xml')

#: Where Fast DDS reads a default XML profile file from: 2.x (Jazzy's 2.14) and 3.x.
_PROFILE_VARS = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')


def use_bench_dds_profile(env: MutableMapping[str, str] | None = None) -> str:
    """Point Fast DDS at :data:`DDS_PROFILE` in ``env`` (default: this process, which must
    not have created its DDS participant yet) unless a profile file is already chosen there.

    Returns the profile file in effect. Every bench process calls this before
    ``rclpy.init``: the nodes (``auv_io.run_node``), the runner for its children,
    the tests and the benchmarks. A user's own profile file wins; it
    should then carry the same heartbeat period (the file shows how).
    """
    env = os.environ if env is None else env
    for var in _PROFILE_VARS:
        if env.get(var):
            return env[var]
    env[_PROFILE_VARS[0]] = str(DDS_PROFILE)  # the one Jazzy's Fast DDS 2.14 reads
    return str(DDS_PROFILE)
