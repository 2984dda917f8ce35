"""``sil sweep``: spec checks, results, resume, equality with the experiment, and reliability.

The sweeps here are short runs (2-10 s of simulated time at 200 Hz control, the lowest rate
the default ``model_terms: full`` allows) on a LocalCluster of two worker processes.
"""
from __future__ import annotations

import csv
import math
import os
import pathlib
import signal
import socket
import subprocess
import sys
import time

import pytest
import yaml

from auv_sil.sim import engine
from auv_sil.cli import main as sil_main
from auv_sil.sim.scenario import Scenario
from auv_sil.sweeps.sweep import RunLog, connect, read_rows, run_columns, run_sweep
from auv_sil.sweeps.spec import SpecError, load_spec_data, parse_spec, plan, run_id

REPO = pathlib.Path(__file__).resolve().parents[2]
SHORT = {'duration_s': 2.0, 'transient_s': 0.5, 'control_rate_hz': 200.0}
SMALL = {'base': SHORT, 'grid': {'encounter_deg': [45.0, 90.0], 'mode': ['off', 'integrated']}, 'seeds': 2}
STAT_FIELDS = ('roll_var_deg2', 'pitch_var_deg2', 'roll_std_deg', 'pitch_std_deg', 'roll_sig_amp_deg',
               'pitch_sig_amp_deg', 'roll_efficiency_pct', 'pitch_efficiency_pct')


@pytest.fixture(scope='module')
def client():
    with connect(n_workers=2) as c:
        assert len(c.scheduler_info()['workers']) == 2
        yield c


def _write(path: pathlib.Path, spec: dict) -> pathlib.Path:
    path.write_text(yaml.safe_dump(spec))
    return path


def _data_lines(path: pathlib.Path) -> list[str]:
    return path.read_text().splitlines()[1:] if path.exists() else []


# ---------------------------------------------------------------------- the spec
def test_spec_product_zip_seed_list_and_added_off_baselines():
    spec = parse_spec({'base': SHORT, 'grid': {'encounter_deg': [45, 90]},
                       'zip': [{'H13': [0.5, 1.0, 2.0], 'T1': [3.0, 4.0, 5.5]}], 'seeds': [3, 7]})
    assert spec.n_points == 6 and spec.seeds == (3, 7)
    p = plan(spec)
    # the grid has no mode: every run is integrated (the default) and gets its OFF run added
    assert p.n_grid_runs == 12 and p.baselines_added == 12 and len(p.runs) == 24
    assert {(r.scenario.H13, r.scenario.T1) for r in p.runs} == {(0.5, 3.0), (1.0, 4.0), (2.0, 5.5)}
    for b in p.batches:
        assert b.off is b.runs[0] and b.off.scenario.mode.name == 'OFF' and not b.off.in_grid
        for r in b.runs[1:]:
            assert r.scenario.replace(mode='off') == b.off.scenario
    # the identity is the hash of the whole resolved scenario
    r = p.runs[0]
    assert r.run_id == run_id(Scenario.from_mapping(r.scenario.to_mapping()))
    assert r.run_id != run_id(r.scenario.replace(n_components=99))


@pytest.mark.parametrize('spec, message', [
    ({'base': SHORT, 'grid': {'depthx_m': [5.0]}}, 'depthx_m is not a scenario field'),
    ({'base': SHORT, 'grid': {'encounter_deg': []}}, 'grid.encounter_deg is an empty list'),
    ({'base': SHORT, 'grid': {}}, 'grid is empty'),
    ({'base': SHORT, 'grid': {'H13': [1.0, -1.0]}}, 'H13 = -1: allowed 0 < H13 <= 20 (m)'),
    ({'base': SHORT, 'grid': {'mode': ['off', 'sideways']}}, "mode = 'sideways': allowed off, roll_only, integrated"),
    ({'base': SHORT, 'grid': {'mode': ['off']}, 'seeds': 2001}, 'more than 2000'),
    ({'base': SHORT, 'grid': {'mode': ['off']}, 'seeds': 0}, 'seeds = 0: allowed a count 1 <= seeds <= '),
    ({'base': SHORT | {'seed': 3}, 'grid': {'mode': ['off']}}, 'seeds are given by the spec key seeds'),
    ({'base': SHORT, 'grid': {'mode': ['off']}, 'sedes': 2}, 'sedes is not a sweep spec key'),
    ({'base': SHORT, 'grid': {'mode': ['off']}, 'zip': [{'H13': [1.0, 2.0], 'T1': [4.0]}]}, 'lengths 2, 1'),
])
def test_bad_spec_gets_one_line_and_exit_2_before_anything_runs(tmp_path, capsys, spec, message):
    out = tmp_path / 'out'
    rc = sil_main(['sweep', str(_write(tmp_path / 'spec.yaml', spec)), '--out', str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and err[0].startswith('ERROR: ') and message in err[0], err
    assert not out.exists()


def test_more_runs_than_the_limit_need_yes(tmp_path, capsys):
    spec = _write(tmp_path / 'spec.yaml', {'base': SHORT, 'grid': {'mode': ['off']}, 'seeds': 2001})
    assert sil_main(['sweep', str(spec), '--out', str(tmp_path / 'o'), '--dry-run', '--yes']) == 0
    assert 'sweep: 2001 runs' in capsys.readouterr().out


def test_unreachable_scheduler_is_one_line_and_exit_2(tmp_path, capsys):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(('127.0.0.1', 0))
        port = s.getsockname()[1]
    out = tmp_path / 'out'
    t0 = time.monotonic()
    rc = sil_main(['sweep', str(_write(tmp_path / 'spec.yaml', SMALL)), '--out', str(out),
                   '--scheduler', f'tcp://127.0.0.1:{port}', '--timeout', '2'])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and f'cannot reach the Dask scheduler at tcp://127.0.0.1:{port}' in err[0]
    assert time.monotonic() - t0 < 30 and not (out / 'runs.csv').exists()


def test_shipped_specs_expand():
    """The example specs give the paper's grid x 10 seeds and the envelope. (``preset`` is
    dropped while Scenario has no such field: presets come from another branch.)"""
    has_preset = 'preset' in {f for f in Scenario().to_mapping()}
    sizes = {}
    for name in ('paper_grid_10seeds', 'operability_envelope', 'envelope_demo'):
        data = load_spec_data(REPO / 'auv_sil/config/sweeps' / f'{name}.yaml')
        if not has_preset:
            data['base'].pop('preset', None)
        sizes[name] = len(plan(parse_spec(data), max_runs=None).runs)
    assert sizes == {'paper_grid_10seeds': 180, 'operability_envelope': 5 * 13 * 4 * 3 * 2 * 3,
                     'envelope_demo': 3 * 7 * 2 * 2}
    envelope = load_spec_data(REPO / 'auv_sil/config/sweeps/operability_envelope.yaml')
    if not has_preset:
        envelope['base'].pop('preset', None)
    with pytest.raises(SpecError, match='more than 2000'):
        plan(parse_spec(envelope))


# ---------------------------------------------------------------------- results and resume
def _t_interval(values: list[float]) -> tuple[float, float, float]:
    from scipy import stats

    n = len(values)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    half = stats.t.ppf(0.975, n - 1) * sd / math.sqrt(n)
    return mean, mean - half, mean + half


def test_small_sweep_rows_summary_resume_and_changed_field(client, tmp_path):
    out = tmp_path / 'sweep'
    p = plan(parse_spec(SMALL))
    res = run_sweep(p, out, client)
    rows = read_rows(out / 'runs.csv')
    assert res.ran == len(rows) == 2 * 2 * 2 and res.skipped == 0 and res.failed == 0
    assert len({r['run_id'] for r in rows}) == len(rows)
    assert all(r['status'] == 'ok' for r in rows)
    for r in rows:  # the identity is the hash of the row's own scenario fields
        mapping = {k: r[k] for k in Scenario().to_mapping()}
        mapping['T1'] = mapping['T1'] or None
        assert run_id(Scenario.from_mapping(mapping)) == r['run_id']
    # efficiencies: against the OFF run of the same condition and seed
    by = {(float(r['encounter_deg']), r['mode'], int(r['seed'])): r for r in rows}
    for (g, mode, seed), r in by.items():
        off = by[(g, 'off', seed)]
        assert r['off_run_id'] == ('' if mode == 'off' else off['run_id'])
        assert float(r['roll_efficiency_pct']) == 100.0 * (float(off['roll_var_deg2']) - float(r['roll_var_deg2'])) \
            / float(off['roll_var_deg2'])
    # summary: one row per condition, the CIs recomputed here from the rows
    with (out / 'summary.csv').open() as fh:
        summary = list(csv.DictReader(fh))
    assert len(summary) == 4
    for s in summary:
        mine = [r for r in rows if r['condition_id'] == s['condition_id']]
        assert len(mine) == int(s['n_ok']) == 2
        for axis in ('roll', 'pitch'):
            var = [float(r[f'{axis}_var_deg2']) for r in mine]
            m, lo, hi = _t_interval(var)
            assert float(s[f'{axis}_var_mean_deg2']) == pytest.approx(m, rel=1e-12)
            assert float(s[f'{axis}_var_lo_deg2']) == pytest.approx(lo, rel=1e-9, abs=1e-15)
            assert float(s[f'{axis}_rms_deg']) == pytest.approx(math.sqrt(m), rel=1e-12)
            if s['mode'] == 'integrated':
                eff = [float(r[f'{axis}_efficiency_pct']) for r in mine]
                m, lo, hi = _t_interval(eff)
                assert float(s[f'{axis}_efficiency_mean_pct']) == pytest.approx(m, rel=1e-12)
                assert float(s[f'{axis}_efficiency_lo_pct']) == pytest.approx(lo, rel=1e-9)
                assert float(s[f'{axis}_efficiency_hi_pct']) == pytest.approx(hi, rel=1e-9)
                assert float(s[f'{axis}_efficiency_lo_pct']) < m < float(s[f'{axis}_efficiency_hi_pct'])
    before = (out / 'runs.csv').read_bytes()
    # the same spec again: everything skipped, nothing written
    res = run_sweep(p, out, client)
    assert (res.ran, res.skipped) == (0, 8) and (out / 'runs.csv').read_bytes() == before
    # a changed grid value: only the runs of the changed condition run, the rest are skipped
    changed = SMALL | {'grid': {'encounter_deg': [45.0, 135.0], 'mode': ['off', 'integrated']}}
    res = run_sweep(plan(parse_spec(changed)), out, client)
    assert (res.ran, res.skipped) == (4, 4)
    after = read_rows(out / 'runs.csv')
    assert len(after) == 12 and (out / 'runs.csv').read_bytes().startswith(before)
    assert {float(r['encounter_deg']) for r in after[8:]} == {135.0}
    assert len(res.summary) == 4  # the summary covers the spec's conditions only


def test_a_sweep_of_cases_names_them_pairs_within_them_and_a_rename_reruns_nothing(client, tmp_path):
    out = tmp_path / 'sweep'
    spec = {'base': SHORT, 'grid': {'mode': ['off', 'integrated']}, 'seeds': 1,
            'cases': [{'name': 'paper'}, {'name': 'servo', 'actuator': 'servo'}]}
    res = run_sweep(plan(parse_spec(spec)), out, client)
    rows = read_rows(out / 'runs.csv')
    assert res.ran == len(rows) == 4 and res.failed == 0 and list(rows[0])[:2] == ['run_id', 'case']
    by = {(r['case'], r['mode']): r for r in rows}
    assert by[('servo', 'integrated')]['actuator'] == 'servo' and by[('paper', 'integrated')]['actuator'] == 'ideal'
    for case in ('paper', 'servo'):
        off, ctl = by[(case, 'off')], by[(case, 'integrated')]
        assert ctl['off_run_id'] == off['run_id'] and off['actuator'] == ctl['actuator']
        assert float(ctl['roll_efficiency_pct']) == 100.0 * (float(off['roll_var_deg2']) - float(ctl['roll_var_deg2'])) \
            / float(off['roll_var_deg2'])
    # the servo's lag changes the controlled run, not the OFF run (fins at rest)
    assert by[('servo', 'integrated')]['roll_var_deg2'] != by[('paper', 'integrated')]['roll_var_deg2']
    assert by[('servo', 'off')]['roll_var_deg2'] == by[('paper', 'off')]['roll_var_deg2']
    with (out / 'summary.csv').open() as fh:
        summary = list(csv.DictReader(fh))
    assert [(s['case'], s['mode']) for s in summary] == [('paper', 'off'), ('paper', 'integrated'),
                                                        ('servo', 'off'), ('servo', 'integrated')]
    # a renamed case: the same scenarios, so the same run ids: nothing runs, the summary takes the new name
    spec['cases'][1]['name'] = 'lagged'
    before = (out / 'runs.csv').read_bytes()
    res = run_sweep(plan(parse_spec(spec)), out, client)
    assert (res.ran, res.skipped) == (0, 4) and (out / 'runs.csv').read_bytes() == before
    assert [s['case'] for s in res.summary] == ['paper', 'paper', 'lagged', 'lagged']


def test_a_torn_last_line_is_cut_and_its_run_runs_again(client, tmp_path):
    out = tmp_path / 'sweep'
    spec = SMALL | {'grid': {'mode': ['off', 'integrated']}, 'seeds': 1}
    p = plan(parse_spec(spec))
    run_sweep(p, out, client)
    text = (out / 'runs.csv').read_bytes()
    lines = text.splitlines(keepends=True)
    torn = b''.join(lines[:-1]) + lines[-1][:25]  # a write cut short by a crash
    (out / 'runs.csv').write_bytes(torn)
    assert len(read_rows(out / 'runs.csv')) == 1
    log = RunLog(out / 'runs.csv', run_columns())
    assert log.cut_bytes == 25 and (out / 'runs.csv').read_bytes() == b''.join(lines[:-1])
    res = run_sweep(p, out, client)
    assert (res.ran, res.skipped) == (1, 1)
    assert (out / 'runs.csv').read_bytes().splitlines()[:-1] == text.splitlines()[:-1]
    rerun = read_rows(out / 'runs.csv')[-1]
    first = list(csv.DictReader(text.decode().splitlines()))[-1]
    assert {k: rerun[k] for k in STAT_FIELDS} == {k: first[k] for k in STAT_FIELDS}


# ---------------------------------------------------------------------- equality
def test_a_sweep_run_equals_the_experiment_and_the_engine_to_the_last_bit(client, tmp_path):
    """The paper's grid (1 seed) in a sweep against `sil experiment` with the same fields."""
    exp_dir = tmp_path / 'experiment'
    assert sil_main(['experiment', '--duration', '2', '--transient', '0.5', '--set', 'control_rate_hz=200',
                     '--disturbance', 'feedforward', '--jobs', '1', '--out', str(exp_dir)]) == 0
    with (exp_dir / 'results.csv').open() as fh:
        expected = list(csv.DictReader(fh))
    spec = {'base': SHORT, 'seeds': [1], 'grid': {'depth_m': [5.0, 10.0], 'encounter_deg': [45.0, 90.0, 135.0],
                                                  'mode': ['off', 'roll_only', 'integrated']}}
    res = run_sweep(plan(parse_spec(spec)), tmp_path / 'sweep', client)
    got = {(float(r['depth_m']), float(r['encounter_deg']), r['mode']): r for r in res.rows.values()}
    assert len(expected) == len(got) == 18
    for e in expected:
        g = got[(float(e['depth_m']), float(e['encounter_deg']), e['mode'])]
        for k in STAT_FIELDS:  # repr of the same double: equal text is equal bits
            assert g[k] == e[k], (k, g[k], e[k])
    # and one run alone through the engine
    row = got[(10.0, 135.0, 'integrated')]
    alone = engine.run(Scenario.from_mapping(SHORT | {'depth_m': 10.0, 'encounter_deg': 135.0, 'seed': 1}))
    assert float(row['roll_var_deg2']) == alone.stats.roll_var_deg2
    assert float(row['pitch_var_deg2']) == alone.stats.pitch_var_deg2


# ---------------------------------------------------------------------- reliability
LONGER = {'duration_s': 10.0, 'transient_s': 2.0, 'control_rate_hz': 200.0}


def test_a_worker_killed_mid_sweep_loses_no_result_and_duplicates_none(tmp_path):
    spec = {'base': LONGER, 'grid': {'encounter_deg': [30.0, 60.0, 90.0, 120.0, 150.0],
                                     'mode': ['off', 'integrated']}, 'seeds': 1}
    p = plan(parse_spec(spec))
    killed: dict = {}
    with connect(n_workers=2) as c:
        def kill_a_busy_worker(progress) -> None:
            if killed:
                return
            busy = {w: keys for w, keys in c.processing().items() if keys}
            if not busy:
                return
            addr, keys = next(iter(busy.items()))
            pid = c.run(os.getpid, workers=[addr])[addr]
            os.kill(pid, signal.SIGKILL)
            killed.update(pid=pid, keys=list(keys), done=progress.done)

        res = run_sweep(p, tmp_path / 'sweep', c, progress=kill_a_busy_worker)
    assert killed and killed['keys'], 'no worker was busy when a task finished'
    rows = read_rows(tmp_path / 'sweep' / 'runs.csv')
    assert len(rows) == len(p.runs) == 10 and res.ran == 10 and res.failed == 0
    assert len({r['run_id'] for r in rows}) == 10 and all(r['status'] == 'ok' for r in rows)
    assert {r['run_id'] for r in rows} == {r.run_id for r in p.runs}
    # the killed worker's task ran again on another worker, and gives what the engine gives
    pids = {int(r['worker'].rsplit(':', 1)[1]) for r in rows}
    rerun = [r for r in rows if r['off_run_id'] == '' and
             any(k.startswith(f'sweep-{_pairing(p, r["run_id"])}') for k in killed['keys'])]
    assert rerun and all(int(r['worker'].rsplit(':', 1)[1]) != killed['pid'] for r in rerun)
    # (the killed worker may have finished rows before it died, or none, if it was killed on its
    # first task: then every row is the other workers'; either way none is lost or doubled)
    assert pids and all(pid > 0 for pid in pids)
    s = p.by_id[rerun[0]['run_id']].scenario
    assert float(rerun[0]['roll_var_deg2']) == engine.run(s).stats.roll_var_deg2


def _pairing(p, rid: str) -> str:
    return next(b.pairing_id for b in p.batches if any(r.run_id == rid for r in b.runs))


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def test_ctrl_c_keeps_the_finished_rows_and_a_rerun_completes_the_sweep(tmp_path):
    spec = _write(tmp_path / 'spec.yaml', {'base': LONGER, 'seeds': 2, 'grid': {
        'encounter_deg': [30.0, 60.0, 90.0, 120.0, 150.0], 'mode': ['off', 'integrated']}})
    out = tmp_path / 'sweep'
    cmd = [sys.executable, '-m', 'auv_sil.cli', 'sweep', str(spec), '--out', str(out), '--no-plots']
    # its own session, so that the signal reaches the sweep and its workers as a terminal's Ctrl-C does
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while len(_data_lines(out / 'runs.csv')) < 2:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, 'no row written in 120 s'
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 130, (stdout, stderr)
    # one line only: no worker's KeyboardInterrupt traceback (issue 24, bug 4: 73 lines)
    assert stderr.strip().splitlines() == [stderr.strip()] and stderr.startswith('ERROR: interrupted'), stderr
    assert 'the same command again runs the other' in stderr
    kept = read_rows(out / 'runs.csv')
    assert 2 <= len(kept) < 20 and len(_data_lines(out / 'runs.csv')) == len(kept)
    assert len({r['run_id'] for r in kept}) == len(kept) and all(r['status'] == 'ok' for r in kept)
    workers = {int(r['worker'].rsplit(':', 1)[1]) for r in kept}
    deadline = time.monotonic() + 10
    while any(_pid_alive(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(_pid_alive(w) for w in workers), 'a worker outlived the interrupted sweep'
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f'skipped {len(kept)} already in' in again.stdout
    rows = read_rows(out / 'runs.csv')
    assert len(rows) == 20 and len({r['run_id'] for r in rows}) == 20
    assert [r['run_id'] for r in rows[:len(kept)]] == [r['run_id'] for r in kept]


def test_plots_of_an_envelope(client, tmp_path):
    from auv_sil.analysis.plots import png_size
    from auv_sil.sweeps.plots import make_plots

    spec = {'base': SHORT, 'grid': {'H13': [0.5, 1.5], 'encounter_deg': [0.0, 90.0, 180.0],
                                    'mode': ['off', 'integrated']}, 'seeds': 2}
    p = plan(parse_spec(spec))
    res = run_sweep(p, tmp_path / 'env', client)
    paths = make_plots(p, res.summary, tmp_path / 'env')
    names = {x.name for x in paths}
    assert {'polar_roll_rms_off.png', 'polar_roll_rms_integrated.png', 'polar_roll_efficiency_integrated.png',
            'efficiency_vs_hs_roll_integrated.png', 'efficiency_vs_hs_pitch_integrated.png'} <= names
    assert 'polar_roll_efficiency_off.png' not in names
    for x in paths:
        w, h = png_size(x)
        assert w > 300 and h > 300


def test_a_sweep_on_dask_scheduler_and_worker_processes(tmp_path):
    """`dask scheduler` and `dask worker` from the project environment (docs/how-to/sweep-on-a-cluster.md),
    and `sil sweep --scheduler` pointed at them."""
    import json

    dask_cli = pathlib.Path(sys.executable).with_name('dask')
    sched_file = tmp_path / 'scheduler.json'
    procs = [subprocess.Popen([str(dask_cli), 'scheduler', '--host', '127.0.0.1', '--port', '0', '--no-dashboard',
                               '--scheduler-file', str(sched_file)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists() or not sched_file.read_text().strip():
            assert procs[0].poll() is None and time.monotonic() < deadline, 'dask scheduler did not start'
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())['address']
        procs.append(subprocess.Popen([str(dask_cli), 'worker', address, '--nworkers', '1', '--nthreads', '1',
                                       '--no-dashboard'], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        spec = _write(tmp_path / 'spec.yaml', SMALL | {'seeds': 1})
        done = subprocess.run([sys.executable, '-m', 'auv_sil.cli', 'sweep', str(spec), '--out', str(tmp_path / 'o'),
                               '--scheduler', address, '--no-plots'], capture_output=True, text=True, timeout=180)
        assert done.returncode == 0, done.stderr
        assert f'on {address}' in done.stdout
        rows = read_rows(tmp_path / 'o' / 'runs.csv')
        assert len(rows) == 4 and all(r['status'] == 'ok' for r in rows)
        # the runs ran in the worker process that this `dask worker` (its nanny) started
        pids = {int(r['worker'].rsplit(':', 1)[1]) for r in rows}
        assert len(pids) == 1
        ppid = int(pathlib.Path(f'/proc/{pids.pop()}/stat').read_text().rsplit(')', 1)[1].split()[1])
        assert ppid == procs[1].pid
    finally:
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


# ---------------------------------------------------------------------- plug-in laws in a sweep
def test_a_sweep_runs_an_installed_law_by_name_and_grids_over_its_law_params(client, tmp_path):
    """The example plug-in (examples/pd_rate_law, installed by the set-up): selected by name,
    its gain a grid axis; each row equals the in-process run of its scenario, and the OFF
    baseline is the bench's (the same for every gain)."""
    spec = {'base': {'preset': 'realistic', 'law': 'pd_rate', 'duration_s': 4.0, 'transient_s': 1.0,
                     'encounter_deg': 90.0},
            'grid': {'law_params.k_rate_roll': [2.0, 6.0], 'mode': ['off', 'integrated']}, 'seeds': 1}
    p = plan(parse_spec(spec))
    res = run_sweep(p, tmp_path / 'o', client)
    assert res.failed == 0
    rows = {r['run_id']: r for r in read_rows(tmp_path / 'o' / 'runs.csv')}
    assert len(rows) == 4 and {r['law'] for r in rows.values()} == {'pd_rate'}
    by = {}
    for run in p.runs:
        row = rows[run.run_id]
        ref = engine.run(run.scenario)
        assert float(row['roll_var_deg2']) == pytest.approx(ref.stats.roll_var_deg2, rel=1e-12)
        by[(run.scenario.law_params_dict().get('k_rate_roll'), run.scenario.mode.name)] = float(row['roll_var_deg2'])
    assert by[(2.0, 'OFF')] == by[(6.0, 'OFF')]  # the bench's OFF: the gain does not matter
    assert by[(6.0, 'INTEGRATED')] != by[(2.0, 'INTEGRATED')]
    summary = (tmp_path / 'o' / 'summary.csv').read_text().splitlines()[0]
    assert 'law_params.k_rate_roll' in summary


# ---------------------------------------------------------------------- a lost scheduler (issue 24, bug 5)
def _start_dask_cluster(tmp_path: pathlib.Path, *extra: str) -> tuple[list[subprocess.Popen], str]:
    """`dask scheduler` (127.0.0.1, a free port) and one `dask worker` process of one thread."""
    import json

    dask_cli = pathlib.Path(sys.executable).with_name('dask')
    sched_file = tmp_path / 'scheduler.json'
    procs = [subprocess.Popen([str(dask_cli), 'scheduler', '--host', '127.0.0.1', '--port', '0', '--no-dashboard',
                               '--scheduler-file', str(sched_file), *extra], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    deadline = time.monotonic() + 60
    while not sched_file.exists() or not sched_file.read_text().strip():
        assert procs[0].poll() is None and time.monotonic() < deadline, 'dask scheduler did not start'
        time.sleep(0.1)
    address = json.loads(sched_file.read_text())['address']
    procs.append(subprocess.Popen([str(dask_cli), 'worker', address, '--nworkers', '1', '--nthreads', '1',
                                   '--no-dashboard', *extra], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    return procs, address


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in reversed(procs):
        if p.poll() is None:
            p.terminate()
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def test_a_lost_scheduler_is_not_failed_runs_and_the_resume_duplicates_none(tmp_path):
    """The scheduler is killed after the first row: one line saying the cluster was lost and
    how many runs remain, exit 3, no row for a run that did not finish; the resume on a
    LocalCluster completes the sweep with one row per run (it wrote 14 `failed` rows, two
    tracebacks and exit 1; the resume then appended the 14 again: 32 rows for 18 runs)."""
    spec = _write(tmp_path / 'spec.yaml', {'base': LONGER, 'seeds': 1, 'grid': {
        'encounter_deg': [30.0, 60.0, 90.0, 120.0, 150.0], 'mode': ['off', 'integrated']}})
    out = tmp_path / 'sweep'
    procs, address = _start_dask_cluster(tmp_path)
    try:
        cmd = [sys.executable, '-m', 'auv_sil.cli', 'sweep', str(spec), '--out', str(out), '--no-plots']
        proc = subprocess.Popen(cmd + ['--scheduler', address, '--timeout', '5'], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 120
            while len(_data_lines(out / 'runs.csv')) < 1:
                assert proc.poll() is None, proc.communicate()
                assert time.monotonic() < deadline, 'no row written in 120 s'
                time.sleep(0.05)
            procs[0].kill()  # the scheduler
            procs[0].wait(timeout=10)
            stdout, stderr = proc.communicate(timeout=120)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    finally:
        _stop(procs)
    assert proc.returncode == 3, (stdout, stderr)
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('ERROR: lost the Dask scheduler'), stderr
    kept = read_rows(out / 'runs.csv')
    assert kept and all(r['status'] == 'ok' for r in kept), [r['reason'] for r in kept]
    assert f'{10 - len(kept)} of 10 runs did not finish' in lines[0] and 'Traceback' not in stdout
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f'skipped {len(kept)} already in' in again.stdout
    rows = read_rows(out / 'runs.csv')
    assert len(rows) == 10 and len({r['run_id'] for r in rows}) == 10 and all(r['status'] == 'ok' for r in rows)


def test_a_failed_run_that_runs_again_replaces_its_row(tmp_path):
    """A run's failed row and its later ok row: one row, the ok one (the resume appended it,
    so a run had two rows); a file that holds two rows of a run is repaired on opening."""
    cols = run_columns()
    log = RunLog(tmp_path / 'runs.csv', cols)
    log.append([{'run_id': 'a', 'status': 'ok', 'wall_s': 1.0}, {'run_id': 'b', 'status': 'failed', 'reason': 'x'}])
    log.append([{'run_id': 'b', 'status': 'ok', 'wall_s': 2.0}])
    rows = read_rows(tmp_path / 'runs.csv')
    assert [(r['run_id'], r['status']) for r in rows] == [('a', 'ok'), ('b', 'ok')]
    with (tmp_path / 'runs.csv').open('a') as fh:  # an old file: a run's failed and ok rows
        fh.write(','.join('c' if c == 'run_id' else ('failed' if c == 'status' else '') for c in cols) + '\n')
        fh.write(','.join('c' if c == 'run_id' else ('ok' if c == 'status' else '') for c in cols) + '\n')
    assert len(read_rows(tmp_path / 'runs.csv')) == 4
    RunLog(tmp_path / 'runs.csv', cols)
    rows = read_rows(tmp_path / 'runs.csv')
    assert [(r['run_id'], r['status']) for r in rows] == [('a', 'ok'), ('b', 'ok'), ('c', 'ok')]
