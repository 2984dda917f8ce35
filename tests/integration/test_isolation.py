"""Network isolation: every run on a ROS domain of its own, localhost-only unless opted in.

Two ``sil run`` processes started together must not see each other's topics: each bag's
``/clock`` is one strictly increasing sequence t_k = k Tc covering exactly its own
duration (a second publisher on the same domain would interleave or duplicate stamps),
and the node processes of the two runs were started on different domains with
localhost-only discovery. The opt-in to a real network (``sil run --network``) is checked
on the environment the runner builds for its children, without starting anything.
"""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import time

import pytest
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock

from auv_sil.cli import commands as cli
from auv_bag import BagReader
from auv_sil.graph.runner import graph_env
from support.procs import children_of, environ_of

TC_NS = 1_000_000


def test_parallel_runs_do_not_see_each_other(tmp_path):
    runs = {'a': ('1', '1'), 'b': ('0.7', '2')}  # name: (duration s, seed)
    procs = {name: subprocess.Popen([sys.executable, '-m', 'auv_sil.cli', 'run', '--layout', 'processes', '--duration', dur,
                                     '--transient', '0.2', '--seed', seed, '--out', str(tmp_path), '--name', name],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                    stdin=subprocess.DEVNULL)
             for name, (dur, seed) in runs.items()}
    envs: dict[str, dict[int, dict[str, str]]] = {name: {} for name in runs}
    try:
        # While both run, read the environment each node process was started with.
        end = time.monotonic() + 90.0
        while any(len(envs[n]) < 4 for n in runs) and time.monotonic() < end:
            for name, proc in procs.items():
                for pid, cmd in children_of(proc.pid).items():
                    if pid not in envs[name] and '--params-file' in cmd:  # exec'd (a fork still has our env)
                        try:
                            envs[name][pid] = environ_of(pid)
                        except OSError:
                            pass
            if all(p.poll() is not None for p in procs.values()):
                break
            time.sleep(0.05)
        results = {name: proc.communicate(timeout=120.0) for name, proc in procs.items()}
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=10)
    for name, proc in procs.items():
        assert proc.returncode == 0, results[name]
        assert len(envs[name]) == 4, f'run {name}: saw {len(envs[name])} of 4 node processes'
    domains = {}
    for name, by_pid in envs.items():
        ids = {env['ROS_DOMAIN_ID'] for env in by_pid.values()}
        assert len(ids) == 1, f'run {name}: its nodes are on domains {ids}'
        domains[name] = ids.pop()
        for env in by_pid.values():
            assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
            assert 'ROS_STATIC_PEERS' not in env and 'ROS_LOCALHOST_ONLY' not in env
    assert domains['a'] != domains['b'], domains
    for name, (dur, _) in runs.items():
        n = round(float(dur) * 1e9 / TC_NS)
        reader = BagReader(tmp_path / name)
        clock = [(m.log_time_ns, deserialize_message(m.data, Clock).clock) for m in reader.messages(['/clock'])]
        expected = [k * TC_NS for k in range(n + 1)]
        assert [t for t, _ in clock] == expected, f'run {name}: /clock is not its own 0 .. {dur} s sequence'
        assert [c.sec * 1_000_000_000 + c.nanosec for _, c in clock] == expected
        odom = [m.log_time_ns for m in reader.messages(['/auv/odom'])]
        assert odom == expected, f'run {name}: /auv/odom has foreign or missing samples'


def test_localhost_only_by_default_and_network_only_when_asked(monkeypatch):
    monkeypatch.setenv('ROS_LOCALHOST_ONLY', '1')  # deprecated in Jazzy; the runner must not pass it on
    monkeypatch.setenv('ROS_STATIC_PEERS', '192.168.1.50')
    monkeypatch.setenv('ROS_DOMAIN_ID', '0')
    env = graph_env(17, network=False)
    assert env['ROS_DOMAIN_ID'] == '17'
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert 'ROS_STATIC_PEERS' not in env and 'ROS_LOCALHOST_ONLY' not in env
    env = graph_env(17, network=True)
    assert env['ROS_DOMAIN_ID'] == '17'
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
    assert env['ROS_STATIC_PEERS'] == '192.168.1.50'  # a deliberate opt-in keeps its peers
    assert os.environ['ROS_DOMAIN_ID'] == '0', 'the runner must not change its own environment'


def test_nodes_get_one_blas_thread_unless_the_user_chose(monkeypatch):
    monkeypatch.delenv('OPENBLAS_NUM_THREADS', raising=False)
    assert graph_env(17, network=False)['OPENBLAS_NUM_THREADS'] == '1'
    monkeypatch.setenv('OPENBLAS_NUM_THREADS', '4')
    assert graph_env(17, network=False)['OPENBLAS_NUM_THREADS'] == '4'


@pytest.mark.parametrize('argv,network', [(['run'], False), (['run', '--network'], True),
                                          (['campaign'], False), (['campaign', '--network'], True)])
def test_cli_network_flag_is_the_only_way_to_a_real_network(argv, network):
    from auv_sil.cli.commands import _graph_options  # (the commands live in auv_sil.cli.commands)

    args = cli.build_parser().parse_args(argv)
    assert _graph_options(args).network is network


def test_the_docs_say_how_to_opt_in_to_a_real_network():
    readme = (pathlib.Path(__file__).resolve().parents[2] / 'docs/how-to/drive-a-real-vehicle.md').read_text()
    assert 'sil run --network' in readme.replace('\n', ' ')
    assert 'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST' in readme and 'SUBNET' in readme
