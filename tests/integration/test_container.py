"""The composed layout (``auv_sil graph_container``): the same nodes in one process, the same bag.

Real processes throughout: the runner's ``layout: composed`` against its four-process
layout and the in-process engine, a container that hosts the responders beside a plant
process of its own (the way a vehicle driver takes the plant's place), and the container's
bad-input lines. Every wait has a deadline; hand-started processes use the test's own
claimed ROS domain (``ros_env``).
"""
from __future__ import annotations

import signal
import subprocess
import sys
import threading

import numpy as np
import pytest
import yaml
from support.rostest_utils import wait_for

from auv_sil.sim import engine
from auv_bag import BagReader
from auv_sil.graph.runner import GraphOptions, find_executable, node_parameters, run_graph
from auv_sil.sim.scenario import Scenario
from support.procs import finish

TOPICS = ['/clock', '/auv/imu', '/auv/odom', '/auv/fins/state', '/auv/fins/cmd', '/waves/wrench',
          '/controller/state', '/waves/elevation']


def _payloads(bag) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    for m in BagReader(bag).messages():
        out.setdefault(m.topic, []).append((m.log_time_ns, bytes(m.data)))
    return out


def _run(tmp, name: str, layout: str, s: Scenario, **options):
    run = run_graph(s, tmp / name, GraphOptions(startup_timeout_s=60.0, lockstep_timeout_s=20.0, layout=layout,
                                                **options))
    assert run.status == 'ok', run.reason
    assert run.missing == 0, 'the recorder says published samples are not in the bag'
    return run


def test_composed_bag_equals_the_four_process_bag_and_the_engine(tmp_path):
    """Same scenario, both layouts: every topic's messages (log time and CDR bytes) are identical,
    and the fin commands equal the engine's bit for bit."""
    s = Scenario.from_mapping({'duration_s': 3.0, 'transient_s': 0.5, 'seed': 7})
    composed = _run(tmp_path, 'composed', 'composed', s)
    separate = _run(tmp_path, 'processes', 'processes', s)
    assert set(composed.exit_codes) == {'graph'} and composed.exit_codes['graph'] == 0
    assert set(separate.exit_codes) == {'recorder', 'waves', 'controller', 'plant'}
    a, b = _payloads(composed.bag), _payloads(separate.bag)
    assert sorted(a) == sorted(TOPICS)
    n = s.n_steps
    for topic in TOPICS:
        assert [t for t, _ in a[topic]] == [k * 1_000_000 for k in range(n + 1)], topic
        assert [t for t, _ in b[topic]] == [t for t, _ in a[topic]], topic
        for (t, x), (_, y) in zip(a[topic], b[topic]):
            # Across processes Fast DDS pads a serialized payload to a multiple of 4 bytes
            # (/controller/state: 79 -> 80 B); inside one process it hands the 79 B over as
            # published. Everything else is byte for byte the same.
            assert y[:len(x)] == x and y[len(x):] == b'\0' * (len(y) - len(x)), (topic, t)
            assert len(y) == len(x) or (len(y) % 4 == 0 and len(y) - len(x) < 4), (topic, t, len(x), len(y))
    res = engine.run(s, record=True)
    cmd = np.array([list(m.data.rate) for m in BagReader(composed.bag).messages(topics=['/auv/fins/cmd'],
                                                                                  decode=True)])
    assert np.array_equal(cmd[:n], res.record.rate_cmd)
    assert np.max(np.abs(res.record.rate_cmd)) > 1e-4, 'the controller must actually move the fins'
    meta = yaml.safe_load((composed.bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert {t['topic_metadata']['name']: t['message_count'] for t in meta['topics_with_message_count']} == \
        dict.fromkeys(TOPICS, n + 1)
    log = (composed.bag.with_name(composed.bag.name + '.run') / 'graph.log').read_text()
    # every lockstep topic goes from its publisher to the container's readers without DDS
    assert ('READY graph_container recorder waves controller plant intra_process=' + ','.join(sorted(TOPICS))) in log
    assert 'Traceback' not in log


def test_intra_process_delivery_gives_the_bag_of_the_dds_path(tmp_path):
    """The composed layout with its intra-process delivery (default) and with every message
    through DDS (``intra_process=False``): the same messages, log times and CDR bytes."""
    s = Scenario.from_mapping({'duration_s': 2.0, 'transient_s': 0.5, 'seed': 11, 'encounter_deg': 135.0})
    intra = _run(tmp_path, 'intra', 'composed', s)
    dds = _run(tmp_path, 'dds', 'composed', s, intra_process=False)
    a, b = _payloads(intra.bag), _payloads(dds.bag)
    assert sorted(a) == sorted(b) == sorted(TOPICS)
    for topic in TOPICS:
        assert a[topic] == b[topic], topic
        assert len(a[topic]) == s.n_steps + 1, topic
    log = (dds.bag.with_name(dds.bag.name + '.run') / 'graph.log').read_text()
    assert 'READY graph_container recorder waves controller plant\n' in log  # nothing wired


def _bumped(required: list[str]) -> list[str]:
    """TOPIC=N -> TOPIC=N+1: one more reader (another process) to wait for."""
    return [f'{t}={int(n) + 1}' for t, _, n in (r.partition('=') for r in required)]


def test_a_reader_in_another_process_gets_every_message_of_an_intra_process_graph(ros_env, tmp_path):
    """A second recorder in its own process, beside a composed graph whose nodes deliver to each
    other inside their process: the publishers still publish on DDS while it is matched, and
    its bag has every message of the container's own bag."""
    s = Scenario.from_mapping({'duration_s': 2.0, 'transient_s': 0.5, 'seed': 5})
    params = node_parameters(s, bag_dir=tmp_path / 'inside', options=GraphOptions(progress_interval_s=0.0))
    for role in ('waves', 'controller', 'plant'):  # each publisher waits for the outside reader too
        params[role]['required_subscribers'] = _bumped(params[role]['required_subscribers'])
    cfile = tmp_path / 'graph.yaml'
    cfile.write_text(yaml.safe_dump({r: {'ros__parameters': v} for r, v in params.items()}))
    outside = dict(params['recorder'], output=str(tmp_path / 'outside'))
    rfile = tmp_path / 'outside.yaml'
    rfile.write_text(yaml.safe_dump({'/**': {'ros__parameters': outside}}))
    env = {**ros_env, 'PYTHONUNBUFFERED': '1'}
    rec = subprocess.Popen([sys.executable, str(find_executable('auv_recorder', 'recorder_node')), '--ros-args',
                            '--params-file', str(rfile)], env=env, text=True, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
    box = None
    try:
        box = subprocess.Popen(_container_argv([], cfile), env=env, text=True, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
        done = finish(box, 120.0)
        assert done.returncode == 0, done.stderr
        assert f'DONE steps={s.n_steps}' in done.stdout, done.stdout
        assert 'intra_process=' + ','.join(sorted(TOPICS)) in done.stdout, done.stdout
        rec.send_signal(signal.SIGINT)
        out = finish(rec, 30.0)
    finally:
        for p in (box, rec):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait(timeout=10.0)
    assert out.returncode == 0, out.stderr
    closed = [ln for ln in out.stdout.splitlines() if ln.startswith('CLOSED recorder')]
    assert len(closed) == 1 and ' missing=0 ' in closed[0], out.stdout
    inside, other = _payloads(tmp_path / 'inside'), _payloads(tmp_path / 'outside')
    assert sorted(other) == sorted(inside) == sorted(TOPICS)
    for topic in TOPICS:
        assert len(inside[topic]) == s.n_steps + 1, topic
        assert [t for t, _ in other[topic]] == [t for t, _ in inside[topic]], topic
        for (t, x), (_, y) in zip(inside[topic], other[topic]):  # across processes: padded to 4 B
            assert y[:len(x)] == x and y[len(x):] == b'\0' * (len(y) - len(x)), (topic, t)


def _container_argv(roles: list[str], params) -> list[str]:
    return [sys.executable, str(find_executable('auv_sil', 'graph_container')), *roles, '--ros-args',
            '--params-file', str(params)]


def test_container_of_responders_serves_a_plant_in_another_process(ros_env, tmp_path):
    """The container hosts recorder, waves and controller; the plant runs as its own process
    (where a vehicle driver would be). The lockstep crosses the process boundary and the bag
    is whole; the fin commands equal the engine's."""
    s = Scenario.from_mapping({'duration_s': 2.0, 'transient_s': 0.5, 'seed': 3})
    params = node_parameters(s, bag_dir=tmp_path / 'bag', options=GraphOptions(progress_interval_s=0.0))
    cfile = tmp_path / 'graph.yaml'
    cfile.write_text(yaml.safe_dump({r: {'ros__parameters': params[r]} for r in ('recorder', 'waves', 'controller')}))
    pfile = tmp_path / 'plant.yaml'
    pfile.write_text(yaml.safe_dump({'/**': {'ros__parameters': params['plant']}}))
    env = {**ros_env, 'PYTHONUNBUFFERED': '1'}
    errfile = (tmp_path / 'container.err').open('w')
    box = subprocess.Popen(_container_argv(['recorder', 'waves', 'controller'], cfile), env=env, text=True,
                           stdout=subprocess.PIPE, stderr=errfile, stdin=subprocess.DEVNULL)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(box.stdout), daemon=True)
    reader.start()
    plant = None
    try:
        wait_for(lambda: any(ln.startswith('READY graph_container') for ln in lines) or box.poll() is not None,
                 60.0, what='the container to be ready')
        assert box.poll() is None, lines
        plant = subprocess.Popen([sys.executable, str(find_executable('auv_plant', 'plant_node')), '--ros-args',
                                  '--params-file', str(pfile)], env=env, text=True, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
        done = finish(plant, 120.0)
        assert done.returncode == 0, done.stderr
        assert 'DONE steps=2000' in done.stdout, done.stdout
        box.send_signal(signal.SIGINT)
        box.wait(timeout=30.0)
        reader.join(timeout=10.0)
    finally:
        for p in (plant, box):
            if p is not None and p.poll() is None:
                p.kill()
                p.wait(timeout=10.0)
        errfile.close()
    err = (tmp_path / 'container.err').read_text()
    assert box.returncode == 0, err
    assert 'Traceback' not in err, err
    closed = [ln for ln in lines if ln.startswith('CLOSED recorder')]
    assert len(closed) == 1 and ' missing=0 ' in closed[0], lines
    payloads = _payloads(tmp_path / 'bag')
    n = s.n_steps
    for topic in TOPICS:
        assert [t for t, _ in payloads[topic]] == [k * 1_000_000 for k in range(n + 1)], topic
    res = engine.run(s, record=True)
    cmd = np.array([list(m.data.rate) for m in BagReader(tmp_path / 'bag').messages(topics=['/auv/fins/cmd'],
                                                                                       decode=True)])
    assert np.array_equal(cmd[:n], res.record.rate_cmd)


@pytest.mark.parametrize('roles,expected', [
    (['recorder', 'bogus'], "unknown role 'bogus'; allowed: recorder, waves, wave_replay, controller, plant"),
    (['plant', 'plant'], 'a role is named twice'),
    (['waves', 'wave_replay'], 'waves and wave_replay both publish /waves/wrench; allowed: one of them'),
])
def test_container_names_a_bad_role_list_in_one_line(tmp_path, roles, expected):
    params = tmp_path / 'empty.yaml'
    params.write_text('{}\n')
    res = finish(subprocess.Popen(_container_argv(roles, params), text=True, stdout=subprocess.PIPE,
                                  stderr=subprocess.PIPE, stdin=subprocess.DEVNULL), 60.0)
    assert res.returncode == 2
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith('ERROR: graph_container: ') and expected in lines[0], res.stderr


def test_container_refuses_a_timer_controller_in_one_line(ros_env, tmp_path):
    """The container's one lean spinner serves no timers: ``trigger: timer`` is named, exit 2."""
    params = tmp_path / 'ctrl.yaml'
    params.write_text(yaml.safe_dump({'controller': {'ros__parameters': {'trigger': 'timer',
                                                                          'model_terms': 'measured'}}}))
    res = finish(subprocess.Popen(_container_argv(['controller'], params), env=ros_env, text=True,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL), 60.0)
    assert res.returncode == 2, res.stderr
    errors = [ln for ln in res.stderr.splitlines() if ln.startswith('ERROR')]
    assert errors == ['ERROR: controller parameter trigger = timer is not served in graph_container (one lean '
                      'spinner, no timers); allowed: trigger sample, or run controller_node on its own'], res.stderr
    assert 'Traceback' not in res.stderr


def test_a_bad_parameter_fails_a_composed_run_in_one_line(tmp_path):
    """The container's one ERROR line becomes the run's reason; nothing is left running."""
    s = Scenario.from_mapping({'duration_s': 1.0, 'transient_s': 0.5})
    run = run_graph(s, tmp_path / 'bad', GraphOptions(layout='composed', startup_timeout_s=60.0,
                                                      extra_params={'plant': {'initial_roll_deg': 75.0}}))
    assert run.status == 'failed'
    assert run.reason.startswith('graph container exited with 2 before it was ready: ERROR: '
                                 'initial_roll_deg = 75:'), run.reason
    assert 'allowed -60 <= initial_roll_deg <= 60 (deg)' in run.reason, run.reason
    assert run.exit_codes == {'graph': 2}
