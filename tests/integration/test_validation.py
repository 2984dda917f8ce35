"""Bad input: every bad scenario field, graph option and node parameter is refused up front.

Each row asserts: exit code 2, exactly one stderr line ``ERROR: ...`` that names the
parameter, the value and the allowed range, and no traceback.

- Scenario fields and graph options (``sil run --set K=V``, ``--duration``, ...): every row
  through ``auv_sil.cli.commands`` in this process with process creation forbidden, so each row
  also proves that nothing was started and no folder was created (validation runs before
  any bag or process exists); a sample of rows again through a real ``sil run`` process.
- Node parameters (``--ros-args -p K:=V``): every row a real node process, run a few at a
  time by a module fixture (they mostly wait on Python start-up).

Output safety (: existing run, unwritable or full disk) is at the end.
"""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import time
from dataclasses import dataclass

import pytest
from conftest import next_domain_id

from support.procs import Finished, finish, node_argv

ROW_TIMEOUT_S = 30.0  # one row's process, from its start

# (id, extra sil-run arguments, parameter, "<name> = <value>:" as printed, what is allowed as printed):
# every line is the bench's one style "<name> = <value>: allowed <range> (<unit>)" (auv_core.spec)
SCENARIO_ROWS = [
    ('H13_zero', ['--set', 'H13=0'], 'H13', 'H13 = 0:', 'allowed 0 < H13 <= 20 (m)'),
    ('H13_negative', ['--set', 'H13=-1'], 'H13', 'H13 = -1:', 'allowed 0 < H13 <= 20 (m)'),
    ('H13_nan', ['--set', 'H13=nan'], 'H13', 'H13 = nan:', 'allowed 0 < H13 <= 20 (m)'),
    ('T1_zero', ['--set', 'T1=0'], 'T1', 'T1 = 0:', 'allowed 0 < T1 <= 60 (s), or none'),
    ('T1_negative', ['--set', 'T1=-2'], 'T1', 'T1 = -2:', 'allowed 0 < T1 <= 60 (s), or none'),
    ('T1_text', ['--set', 'T1=long'], 'T1', "T1 = 'long':", 'allowed 0 < T1 <= 60 (s), or none'),
    ('n_components_zero', ['--set', 'n_components=0'], 'n_components', 'n_components = 0:',
     'allowed an integer 1 <= n_components <= 100000'),
    ('n_components_fraction', ['--set', 'n_components=1.5'], 'n_components', "n_components = '1.5':",
     'allowed an integer 1 <= n_components <= 100000'),
    ('depth_above_half_height', ['--set', 'depth_m=0.3'], 'depth_m', 'depth_m = 0.3:', 'allowed > 0.5 (m;'),
    ('depth_negative', ['--set', 'depth_m=-2'], 'depth_m', 'depth_m = -2:', 'allowed 0 < depth_m <= 10000 (m)'),
    ('encounter_400', ['--set', 'encounter_deg=400'], 'encounter_deg', 'encounter_deg = 400:',
     'allowed 0 <= encounter_deg <= 360 (deg)'),
    ('encounter_negative', ['--set', 'encounter_deg=-10'], 'encounter_deg', 'encounter_deg = -10:',
     'allowed 0 <= encounter_deg <= 360 (deg)'),
    ('mode_unknown', ['--set', 'mode=bogus'], 'mode', "mode = 'bogus':", 'allowed off, roll_only, integrated'),
    ('disturbance_unknown', ['--set', 'disturbance=sometimes'], 'disturbance', "disturbance = 'sometimes':",
     'allowed none, feedforward'),
    ('actuator_unknown', ['--set', 'actuator=hydraulic'], 'actuator', "actuator = 'hydraulic':",
     'allowed ideal, limited, servo'),
    ('moment_arms_unknown', ['--set', 'moment_arms=guess'], 'moment_arms', "moment_arms = 'guess':",
     'allowed cross_product, seed'),
    ('model_terms_unknown', ['--set', 'model_terms=dvl'], 'model_terms', "model_terms = 'dvl':",
     'allowed measured, paper, full'),
    ('depth_reference_unknown', ['--set', 'depth_reference=fixed'], 'depth_reference',
     "depth_reference = 'fixed':", 'allowed nominal, actual'),
    ('preset_unknown', ['--set', 'preset=harbour'], 'preset', "preset = 'harbour':", 'allowed paper, realistic'),
    ('preset_flag_unknown', ['--preset', 'harbour'], 'preset', "preset = 'harbour':", 'allowed paper, realistic'),
    ('sensor_gyro_noise', ['--preset', 'realistic', '--set', 'gyro_noise_density=1'], 'gyro_noise_density',
     'gyro_noise_density = 1:', 'allowed 0 <= gyro_noise_density <= 0.01 (rad/s/sqrt(Hz))'),
    ('sensor_dvl_rate_not_whole_ticks', ['--preset', 'realistic', '--set', 'dvl_rate_hz=3'], 'DvlParams.rate_hz',
     'DvlParams.rate_hz = 3:', 'allowed rates with 1/(rate h) a whole number of plant steps'),
    ('fin_time_constant_zero', ['--preset', 'realistic', '--set', 'fin_time_constant=0'], 'fin_time_constant',
     'fin_time_constant = 0:', 'allowed 0 < fin_time_constant <= 10 (s)'),
    ('control_rate_not_dividing', ['--set', 'control_rate_hz=300'], 'control_rate_hz', 'control_rate_hz = 300:',
     'allowed 1/(n plant_step_s), n = 1, 2, ... (Hz;'),
    ('control_rate_zero', ['--set', 'control_rate_hz=0'], 'control_rate_hz', 'control_rate_hz = 0:',
     'allowed 0 < control_rate_hz <= 1000 (Hz)'),
    ('control_rate_above_plant', ['--set', 'control_rate_hz=2000'], 'control_rate_hz', 'control_rate_hz = 2000:',
     'allowed 0 < control_rate_hz <= 1000 (Hz)'),
    ('plant_step_s_zero', ['--set', 'plant_step_s=0'], 'plant_step_s', 'plant_step_s = 0:',
     'allowed 0 < plant_step_s <= 0.1 (s)'),
    ('duration_below_transient', ['--duration', '1', '--transient', '2'], 'transient_s', 'transient_s = 2:',
     'allowed 0 <= transient_s < duration_s = 1 (s)'),
    ('duration_zero', ['--duration', '0', '--transient', '0'], 'duration_s', 'duration_s = 0:',
     'allowed 0 < duration_s <= 1e+06 (s)'),
    ('duration_not_whole_periods', ['--duration', '1.0005', '--transient', '0'], 'duration_s',
     'duration_s = 1.0005:', 'allowed n * 0.001, n = 1, 2, ... (s;'),
    ('transient_negative', ['--duration', '1', '--transient', '-1'], 'transient_s', 'transient_s = -1:',
     'allowed 0 <= transient_s < duration_s = 1 (s)'),
    ('speed_negative', ['--set', 'speed=-1'], 'speed', 'speed = -1:', 'allowed 0 <= speed <= 10 (m/s)'),
    ('initial_roll_90', ['--set', 'initial_roll_deg=90'], 'initial_roll_deg', 'initial_roll_deg = 90:',
     'allowed -60 <= initial_roll_deg <= 60 (deg)'),
    ('seed_negative', ['--seed', '-1'], 'seed', 'seed = -1:', 'allowed an integer 0 <= seed <= 9223372036854775807'),
    ('unknown_field', ['--set', 'wave_height=1'], 'wave_height', 'wave_height is not a scenario field:',
     'allowed H13, T1, actuator'),
    # graph options: checked before any folder or process too
    ('lockstep_timeout_zero', ['--lockstep-timeout', '0'], 'lockstep_timeout_s', 'lockstep_timeout_s = 0:',
     'allowed 0.001 <= lockstep_timeout_s <= 3600 (s)'),
    ('domain_id_500', ['--domain-id', '500'], 'domain_id', 'domain_id = 500:',
     'allowed an integer 0 <= domain_id <= 101'),
    ('domain_id_negative', ['--domain-id', '-1'], 'domain_id', 'domain_id = -1:',
     'allowed an integer 0 <= domain_id <= 101'),
]

_PLANT_BOUNDED = ['-p', 'startup_timeout_s:=1.0']  # a plant that wrongly accepts a value gives up soon
# (id, package, executable, -p arguments, parameter, value as printed, allowed range as printed[, marks])
NODE_ROWS = [
    ('plant_gyro_noise', 'auv_plant', 'plant_node', ['imu.gyro_noise_density:=1.0'], 'imu.gyro_noise_density',
     'imu.gyro_noise_density = 1:', 'allowed 0 <= imu.gyro_noise_density <= 0.01 (rad/s/sqrt(Hz))'),
    ('plant_sensors_unknown', 'auv_plant', 'plant_node', ['sensors:=perfect'], 'sensors', "sensors = 'perfect':",
     'allowed ideal, realistic'),
    ('waves_H13_zero', 'auv_waves', 'wave_node', ['H13:=0.0'], 'H13', 'H13 = 0:', 'allowed 0 < H13 <= 20 (m)'),
    ('waves_H13_text', 'auv_waves', 'wave_node', ['H13:=abc'], 'H13', "H13 = 'abc':", 'allowed 0 < H13 <= 20 (m)'),
    ('waves_T1_negative', 'auv_waves', 'wave_node', ['T1:=-1.0'], 'T1', 'T1 = -1:', 'allowed 0 < T1 <= 60 (s)'),
    ('waves_n_components_zero', 'auv_waves', 'wave_node', ['n_components:=0'], 'n_components',
     'n_components = 0:', 'allowed an integer 1 <= n_components <= 100000'),
    ('waves_encounter_400', 'auv_waves', 'wave_node', ['encounter_deg:=400.0'], 'encounter_deg',
     'encounter_deg = 400:', 'allowed 0 <= encounter_deg <= 360 (deg)'),
    ('controller_mode_unknown', 'auv_controller', 'controller_node', ['mode:=bogus'], 'mode', "mode = 'bogus':",
     'allowed off, roll_only, integrated'),
    ('controller_trigger_unknown', 'auv_controller', 'controller_node', ['trigger:=clock'], 'trigger',
     "trigger = 'clock':", 'allowed sample, timer'),
    ('controller_input_timeout_zero', 'auv_controller', 'controller_node', ['input_timeout_s:=0.0'],
     'input_timeout_s', 'input_timeout_s = 0:', 'allowed 0.0001 <= input_timeout_s <= 3600 (s)'),
    ('plant_rate_not_dividing', 'auv_plant', 'plant_node', ['control_rate_hz:=300.0'], 'control_rate_hz',
     'control_rate_hz = 300:', 'allowed 1/(n plant_step_s), n = 1, 2, ... (Hz;'),
    ('plant_depth_above_half_height', 'auv_plant', 'plant_node', ['depth_m:=0.3'], 'depth_m', 'depth_m = 0.3:',
     'allowed > hull_half_height_m = 0.5 (m;'),
    ('plant_on_timeout_unknown', 'auv_plant', 'plant_node', ['on_timeout:=retry'], 'on_timeout',
     "on_timeout = 'retry':", 'allowed stop, hold'),
    ('plant_actuator_unknown', 'auv_plant', 'plant_node', ['actuator.mode:=hydraulic'], 'actuator.mode',
     "actuator.mode = 'hydraulic':", 'allowed ideal, limited'),
    ('plant_lockstep_timeout_zero', 'auv_plant', 'plant_node', ['lockstep_timeout_s:=0.0'], 'lockstep_timeout_s',
     'lockstep_timeout_s = 0:', 'allowed 0.001 <= lockstep_timeout_s <= 3600 (s)'),
    ('recorder_drain_negative', 'auv_recorder', 'recorder_node', ['drain_s:=-1.0'], 'drain_s', 'drain_s = -1:',
     'allowed 0 <= drain_s <= 60 (s)'),
]


PARALLEL = 6  # processes at a time (a shared two-core machine)


@dataclass
class Job:
    argv: list[str]
    env: dict[str, str] | None
    out: pathlib.Path | None  # the folder that must not appear


@pytest.fixture(scope='module')
def node_results(tmp_path_factory) -> dict[str, tuple[Finished, pathlib.Path | None]]:
    """Run every node row's process, ``PARALLEL`` at a time, each with its own deadline."""
    base = tmp_path_factory.mktemp('validation')
    ids = [r[0] for r in NODE_ROWS]
    assert len(set(ids)) == len(ids), 'row ids must be unique'
    jobs: dict[str, Job] = {}
    for rid, pkg, exe, params, *_ in NODE_ROWS:
        ros_args = [a for p in params for a in ('-p', p)]
        if exe == 'plant_node':
            ros_args += _PLANT_BOUNDED
        out = base / rid / 'bag' if exe == 'recorder_node' else None
        if out is not None:
            ros_args += ['-p', f'output:={out}']
        env = {**os.environ, 'ROS_DOMAIN_ID': str(next_domain_id()), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
               'PYTHONUNBUFFERED': '1'}
        env.pop('ROS_STATIC_PEERS', None)
        jobs[rid] = Job(node_argv(pkg, exe, ros_args), env, out)
    # malformed --ros-args (rcl refuses them before any parameter exists)
    jobs['recorder_malformed_args'] = Job(node_argv('auv_recorder', 'recorder_node', ['-p', 'output:=']),
                                          {**os.environ, 'ROS_DOMAIN_ID': str(next_domain_id()),
                                           'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}, None)
    pending = list(jobs)
    running: dict[str, tuple[subprocess.Popen, float]] = {}
    done: dict[str, tuple[Finished, pathlib.Path | None]] = {}
    while pending or running:
        while pending and len(running) < PARALLEL:
            rid = pending.pop(0)
            job = jobs[rid]
            running[rid] = (subprocess.Popen(job.argv, env=job.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                             stdin=subprocess.DEVNULL, text=True), time.monotonic())
        for rid, (proc, t0) in list(running.items()):
            if proc.poll() is not None or time.monotonic() - t0 > ROW_TIMEOUT_S:
                try:
                    res = finish(proc, 5.0)
                except AssertionError as err:  # reported by the row's own test
                    res = Finished(-999, '', str(err))
                done[rid] = (res, jobs[rid].out)
                del running[rid]
        time.sleep(0.02)
    return done


def _assert_one_line(res: Finished, name: str, value: str, allowed: str) -> None:
    assert 'Traceback' not in res.stderr, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, f'expected one stderr line, got: {res.stderr!r}'
    line = lines[0]
    assert line.startswith('ERROR: '), line
    assert name in line, f'parameter {name!r} not named: {line}'
    assert value in line, f'value {value!r} not named: {line}'
    assert allowed in line, f'allowed range {allowed!r} not named: {line}'
    assert res.returncode == 2, f'exit {res.returncode}: {line}'


SCENARIO_ARGS = ['run', '--duration', '2', '--transient', '1']  # a row's own --duration etc. come later


@pytest.mark.parametrize('rid,args,name,value,allowed', SCENARIO_ROWS, ids=[r[0] for r in SCENARIO_ROWS])
def test_bad_scenario_field_or_graph_option(tmp_path, capsys, no_process, rid, args, name, value, allowed):
    from auv_sil import cli
    out = tmp_path / 'bags'
    rc = cli.main([*SCENARIO_ARGS, *args, '--out', str(out)])
    captured = capsys.readouterr()
    _assert_one_line(Finished(rc, captured.out, captured.err), name, value, allowed)
    assert captured.out == '', 'nothing may run (no progress lines) before validation'
    assert not no_process, 'a process was started before validation refused the run'
    assert list(tmp_path.iterdir()) == [], 'a folder was created before validation refused the run'


REAL_PROCESS_ROWS = ['H13_zero', 'preset_flag_unknown', 'sensor_gyro_noise', 'depth_above_half_height', 'control_rate_not_dividing', 'duration_below_transient',
                     'domain_id_500']


def test_bad_scenario_rows_in_a_real_sil_run_process(tmp_path):
    rows = {r[0]: r for r in SCENARIO_ROWS}
    procs = {}
    for rid in REAL_PROCESS_ROWS:
        _, args, *_ = rows[rid]
        procs[rid] = subprocess.Popen([sys.executable, '-m', 'auv_sil.cli', *SCENARIO_ARGS, *args,
                                       '--out', str(tmp_path / rid)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                      stdin=subprocess.DEVNULL, text=True)
    for rid, proc in procs.items():
        _, _, name, value, allowed = rows[rid]
        res = finish(proc, ROW_TIMEOUT_S)
        _assert_one_line(res, name, value, allowed)
        assert res.stdout == ''
    assert list(tmp_path.iterdir()) == [], 'a folder was created before validation refused the run'


def _node_param(row):
    rid, pkg, exe, params, name, value, allowed, *marks = row
    return pytest.param(rid, exe, name, value, allowed, id=rid, marks=marks)


@pytest.mark.parametrize('rid,exe,name,value,allowed', [_node_param(r) for r in NODE_ROWS])
def test_bad_node_parameter(node_results, rid, exe, name, value, allowed):
    res, out = node_results[rid]
    _assert_one_line(res, name, value, allowed)
    if out is not None:
        assert not out.exists(), 'the recorder created its bag before refusing'


def test_malformed_ros_args_exit_2_without_traceback(node_results):
    res, _ = node_results['recorder_malformed_args']
    assert res.returncode == 2 and 'Traceback' not in res.stderr, res.stderr
    ours = [ln for ln in res.stderr.splitlines() if ln.startswith('ERROR: ')]
    assert len(ours) == 1 and "'-p output:='" in ours[0] and 'allowed:' in ours[0], res.stderr


# ---------------------------------------------------------------------- output safety
RUN_ARGS = ['run', '--duration', '1', '--transient', '0.5']


@pytest.fixture
def no_process(monkeypatch):
    """Fail the test if anything tries to start a process."""
    started: list[object] = []

    def refuse(*args, **kwargs):
        started.append(args)
        raise AssertionError(f'a process was started: {args!r}')

    monkeypatch.setattr(subprocess, 'Popen', refuse)
    return started


def _snapshot(folder: pathlib.Path) -> dict[str, tuple[bytes, int]]:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else b'', p.stat().st_mtime_ns)
            for p in sorted(folder.rglob('*'))}


def _cli_error(capsys, argv: list[str]) -> tuple[int, str]:
    from auv_sil import cli
    rc = cli.main(argv)
    captured = capsys.readouterr()
    lines = [ln for ln in captured.err.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith('ERROR: '), captured.err
    assert captured.out == ''
    return rc, lines[0]


@pytest.mark.parametrize('existing', ['bag folder', 'side folder', 'results csv'])
def test_existing_run_is_refused_before_anything_starts(tmp_path, capsys, no_process, existing):
    out = tmp_path / 'bags'
    target = {'bag folder': out / 'r', 'side folder': out / 'r.run', 'results csv': out / 'r.csv'}[existing]
    if existing == 'results csv':
        out.mkdir()
        target.write_text('an earlier result\n')
    else:
        target.mkdir(parents=True)
        (target / 'metadata.yaml').write_text('an earlier run\n')
    before = _snapshot(out)
    rc, line = _cli_error(capsys, [*RUN_ARGS, '--out', str(out), '--name', 'r'])
    assert rc == 2
    assert str(target) in line and 'already exists' in line and 'never overwritten' in line, line
    assert _snapshot(out) == before, 'the existing run was touched'
    assert not no_process


def _unwritable(tmp_path: pathlib.Path) -> pathlib.Path:
    folder = tmp_path / 'read-only'
    folder.mkdir()
    folder.chmod(0o555)
    try:  # root writes anywhere on a normal file system: use one that refuses even root
        (folder / 'probe').touch()
    except OSError:
        return folder
    (folder / 'probe').unlink()
    folder.chmod(0o755)
    return pathlib.Path('/sys')


@pytest.mark.parametrize('case', ['unwritable folder', 'parent is a file'])
def test_unwritable_output_is_refused_before_anything_starts(tmp_path, capsys, no_process, case):
    if case == 'unwritable folder':
        out = _unwritable(tmp_path)
    else:
        (tmp_path / 'file').write_text('not a folder\n')
        out = tmp_path / 'file' / 'bags'
    rc, line = _cli_error(capsys, [*RUN_ARGS, '--out', str(out), '--name', 'r'])
    assert rc == 2
    assert 'is not writable' in line and 'allowed:' in line, line
    assert not (out / 'r').exists() and not (out / 'r.run').exists()
    assert not no_process


def test_nearly_full_disk_is_refused_before_anything_starts(tmp_path, capsys, no_process, monkeypatch):
    import collections
    import shutil
    usage = collections.namedtuple('usage', 'total used free')
    monkeypatch.setattr(shutil, 'disk_usage', lambda path: usage(10**9, 10**9 - 3_000_000, 3_000_000))
    rc, line = _cli_error(capsys, [*RUN_ARGS, '--out', str(tmp_path / 'bags'), '--name', 'r'])
    assert rc == 2
    assert '3.0 MB free' in line and 'needs about' in line, line
    assert not (tmp_path / 'bags' / 'r').exists() and not (tmp_path / 'bags' / 'r.run').exists()
    assert not no_process


def test_output_errors_from_a_real_sil_run_have_no_traceback(tmp_path):
    """The same refusals through a real ``sil run`` process: exit 2, one line, no traceback."""
    (tmp_path / 'bags' / 'r').mkdir(parents=True)
    (tmp_path / 'file').write_text('x\n')
    for out in (tmp_path / 'bags', tmp_path / 'file' / 'bags'):
        res = subprocess.run([sys.executable, '-m', 'auv_sil.cli', *RUN_ARGS, '--out', str(out), '--name', 'r'],
                             capture_output=True, text=True, timeout=60.0, stdin=subprocess.DEVNULL)
        assert res.returncode == 2, res.stderr
        assert 'Traceback' not in res.stderr
        assert len(res.stderr.strip().splitlines()) == 1 and res.stderr.startswith('ERROR: '), res.stderr
    assert sorted(p.name for p in (tmp_path / 'bags').iterdir()) == ['r']


@pytest.mark.parametrize('case', ['folder with a run', 'a file'])
def test_campaign_refuses_an_existing_out_before_anything_starts(tmp_path, capsys, no_process, case):
    out = tmp_path / 'campaign'
    if case == 'a file':
        out.write_text('not a folder\n')
    else:
        (out / 'd05_g045_off_ff_s1').mkdir(parents=True)
    before = _snapshot(tmp_path)
    rc, line = _cli_error(capsys, ['campaign', '--duration', '1', '--transient', '0.5', '--out', str(out)])
    assert rc == 2 and str(out) in line and 'never overwrites' in line, line
    assert _snapshot(tmp_path) == before
    assert not no_process
