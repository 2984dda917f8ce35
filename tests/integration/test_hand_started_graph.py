"""A graph started by hand, each node from its shipped YAML (what `ros2 run <pkg> <exe>
--params-file <pkg>/config/<node>.yaml` does), runs the configuration `sil run` runs with the
default scenario: same seed, the same fin commands as the engine, bit for bit.

Only the run's own knobs are given on top of the files: the record length (the plant's
``duration_s``), the recorder's output folder, and the start-up counts of readers each
publisher waits for (``required_subscribers``, what the runner passes too, so that no
sample is published before its reader is matched). Every number of the configuration is
the shipped file's.
"""
from __future__ import annotations

import signal

import numpy as np

from auv_sil.sim import engine
from auv_bag import BagReader
from auv_sil.sim.scenario import Scenario
from conftest import REPO
from support.procs import finish, start_node

DURATION_S = 1.0


def test_nodes_from_their_shipped_yaml_equal_the_default_scenario(ros_env, tmp_path) -> None:
    bag = tmp_path / 'bag'
    files = {role: str(REPO / path) for role, path in (
        ('recorder', 'auv_recorder/config/recorder.yaml'), ('waves', 'auv_waves/config/waves.yaml'),
        ('controller', 'auv_controller/config/controller.yaml'), ('plant', 'auv_plant/config/plant.yaml'))}
    starts = [
        ('auv_recorder', 'recorder_node', ['--params-file', files['recorder'], '-p', f'output:={bag}']),
        ('auv_waves', 'wave_node', ['--params-file', files['waves'],
                                    '-p', 'required_subscribers:=[/waves/wrench=3, /waves/elevation=1]']),
        ('auv_controller', 'controller_node', ['--params-file', files['controller'],
                                               '-p', 'required_subscribers:=[/auv/fins/cmd=2, /controller/state=1]']),
        ('auv_plant', 'plant_node', ['--params-file', files['plant'], '-p', f'duration_s:={DURATION_S}',
                                     '-p', 'required_subscribers:=[/auv/odom=3, /auv/imu=2, /auv/fins/state=2, '
                                           '/clock=1]']),
    ]
    procs = [start_node(pkg, exe, args, ros_env) for pkg, exe, args in starts]
    try:
        plant = finish(procs[-1], 120.0)
        assert plant.returncode == 0 and 'DONE steps=1000' in plant.stdout, plant.stdout + plant.stderr
    finally:
        for proc in procs[:-1]:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        results = [finish(p, 30.0) for p in procs[:-1]]
    for res in results:
        assert res.returncode == 0 and 'Traceback' not in res.stderr, res.stderr
    s = Scenario(duration_s=DURATION_S)  # the default scenario, i.e. sil run's
    ref = engine.run(s, record=True)
    cmd = np.array([list(m.data.rate) for m in BagReader(bag).messages(topics=['/auv/fins/cmd'], decode=True)])
    n = s.n_steps
    assert cmd.shape[0] >= n
    assert np.array_equal(cmd[:n], ref.record.rate_cmd), 'the hand-started graph is not the default scenario'
    assert np.max(np.abs(ref.record.rate_cmd)) > 0.0
