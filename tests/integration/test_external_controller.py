"""``sil run --controller external``: the lockstep graph without the bench's controller.

A controller node in its own process (tests/support/external_controller.py: rclpy and the
message types only, none of the bench's controller code) completes a lockstep run; its bag
is complete (every per-step topic at every step, its commands included), and a rerun gives
the same message bytes. The plug-in laws (the example package) run by name through the graph.
"""
from __future__ import annotations

import pathlib
import subprocess
import sys
import time

import pytest

from auv_bag import BagReader
from auv_sil.graph.runner import GraphOptions, claim_domain, graph_env, run_graph
from auv_sil.sim.scenario import Scenario

HERE = pathlib.Path(__file__).resolve().parent
EXTERNAL = HERE.parent / 'support' / 'external_controller.py'
DURATION = 2.0  # s at 100 Hz: 200 steps


def _free_domain() -> int:
    with claim_domain() as dom:
        return dom


def _messages(bag: pathlib.Path) -> dict[str, list[tuple[int, bytes]]]:
    out: dict[str, list[tuple[int, bytes]]] = {}
    for m in BagReader(bag).messages():
        out.setdefault(m.topic, []).append((m.log_time_ns, bytes(m.data)))
    return out


def _run_external(tmp_path: pathlib.Path, name: str, layout: str) -> tuple[object, str]:
    s = Scenario.from_mapping({'preset': 'realistic', 'duration_s': DURATION, 'transient_s': 0.5,
                               'encounter_deg': 90.0})
    dom = _free_domain()
    ext = subprocess.Popen([sys.executable, str(EXTERNAL), '3.0'], env=graph_env(dom, False),
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert ext.stdout.readline().startswith('READY'), 'external controller did not start'
        run = run_graph(s, tmp_path / name, GraphOptions(domain_id=dom, controller='external', layout=layout,
                                                          startup_timeout_s=60.0))
    finally:
        ext.terminate()
        try:
            out, _ = ext.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            ext.kill()
            out, _ = ext.communicate(timeout=5)
    return run, out


@pytest.mark.parametrize('layout', ['processes', 'composed'])
def test_an_external_controller_completes_a_lockstep_run(tmp_path, layout):
    t0 = time.monotonic()
    run, out = _run_external(tmp_path, 'a', layout)
    assert run.status == 'ok', run.reason
    steps = int(round(DURATION * 100))
    assert f'SENT {steps + 1}' in out or f'SENT {steps}' in out, out
    msgs = _messages(run.bag)
    # every per-step topic at every step t = 0 .. steps Tc; the commands are the external node's
    for topic in ('/auv/imu', '/auv/fins/state', '/auv/odom', '/auv/fins/cmd', '/waves/wrench', '/clock'):
        assert len(msgs[topic]) == steps + 1, (topic, len(msgs[topic]))
    assert '/controller/state' not in msgs  # the bench's controller did not run
    assert time.monotonic() - t0 < 300
    if layout == 'processes':
        again, _ = _run_external(tmp_path, 'b', layout)
        assert again.status == 'ok', again.reason
        assert _messages(again.bag) == msgs  # the same bytes at the same stamps


def test_the_example_law_runs_by_name_through_the_graph(tmp_path):
    """The installed plug-in, selected by name, in the composed graph: graph == engine."""
    import numpy as np

    from auv_sil.sim import engine

    s = Scenario.from_mapping({'preset': 'realistic', 'law': 'pd_rate', 'law_params.k_rate_roll': 5.0,
                               'duration_s': DURATION, 'transient_s': 0.5, 'encounter_deg': 90.0})
    run = run_graph(s, tmp_path / 'pd', GraphOptions(layout='composed'))
    assert run.status == 'ok', run.reason
    ref = engine.run(s, record=True).record
    cmd = np.array([list(m.data.rate) for m in BagReader(run.bag).messages(topics=['/auv/fins/cmd'], decode=True)])
    np.testing.assert_array_equal(cmd[: ref.rate_cmd.shape[0]], ref.rate_cmd)
    assert np.abs(ref.rate_cmd).max() > 0.0
