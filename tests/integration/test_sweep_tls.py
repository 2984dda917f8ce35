"""A sweep on a TLS Dask cluster on localhost (issue 24, deliverable 4; docs/how-to/secure-a-cluster.md).

``tools/make_cluster_certs.sh`` makes a CA and the scheduler's, the worker's and the client's
certificates; `dask scheduler` and `dask worker` start with theirs on 127.0.0.1, and
``sil sweep --scheduler tls://... --tls-*`` runs a small sweep on them. A client without a
certificate, one whose certificate another CA signed, and a plain tcp:// client are refused:
one line, exit 2, nothing run.
"""
from __future__ import annotations

import json
import pathlib
import subprocess
import sys
import time

import pytest
import yaml

from auv_sil.sweeps.sweep import is_loopback, read_rows

REPO = pathlib.Path(__file__).resolve().parents[2]
SPEC = {'base': {'duration_s': 2.0, 'transient_s': 0.5, 'control_rate_hz': 200.0},
        'grid': {'encounter_deg': [90.0], 'mode': ['off', 'integrated']}, 'seeds': 1}


def _certs(where: pathlib.Path) -> pathlib.Path:
    res = subprocess.run(['bash', str(REPO / 'tools' / 'make_cluster_certs.sh'), str(where)], capture_output=True,
                         text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    return where


def _tls(d: pathlib.Path, role: str) -> list[str]:
    return ['--tls-ca-file', str(d / 'ca.pem'), '--tls-cert', str(d / f'{role}.pem'), '--tls-key', str(d / f'{role}.key')]


@pytest.fixture(scope='module')
def tls_cluster(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('tls')
    certs = _certs(tmp / 'certs')
    dask_cli = pathlib.Path(sys.executable).with_name('dask')
    sched_file = tmp / 'scheduler.json'
    procs = [subprocess.Popen([str(dask_cli), 'scheduler', '--protocol', 'tls', '--host', '127.0.0.1', '--port', '0',
                               '--no-dashboard', '--scheduler-file', str(sched_file), *_tls(certs, 'scheduler')],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not sched_file.exists() or not sched_file.read_text().strip():
            assert procs[0].poll() is None and time.monotonic() < deadline, 'dask scheduler did not start'
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())['address']
        assert address.startswith('tls://127.0.0.1:'), address
        procs.append(subprocess.Popen([str(dask_cli), 'worker', address, '--nworkers', '1', '--nthreads', '1',
                                       '--no-dashboard', *_tls(certs, 'worker')],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        yield address, certs, tmp
    finally:
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def _sweep(tmp: pathlib.Path, name: str, *args: str, timeout: float = 180) -> subprocess.CompletedProcess:
    spec = tmp / 'spec.yaml'
    spec.write_text(yaml.safe_dump(SPEC))
    return subprocess.run([sys.executable, '-m', 'auv_sil.cli', 'sweep', str(spec), '--out', str(tmp / name),
                           '--no-plots', *args], capture_output=True, text=True, timeout=timeout)


def test_a_sweep_on_a_tls_cluster_completes(tls_cluster):
    address, certs, tmp = tls_cluster
    done = _sweep(tmp, 'ok', '--scheduler', address, '--timeout', '30', *_tls(certs, 'client'))
    assert done.returncode == 0, done.stdout + done.stderr
    assert f'on {address}' in done.stdout and 'unencrypted' not in done.stdout
    rows = read_rows(tmp / 'ok' / 'runs.csv')
    assert len(rows) == 2 and all(r['status'] == 'ok' for r in rows)


def test_a_client_without_the_certificate_is_refused(tls_cluster):
    address, certs, tmp = tls_cluster
    other = _certs(tmp / 'other-ca')
    cases = {
        'none': [],  # a tls:// address and no certificate
        'foreign': _tls(other, 'client'),  # a certificate the cluster's CA did not sign
        'plain': [],  # tcp:// to the TLS scheduler
    }
    for name, extra in cases.items():
        where = address.replace('tls://', 'tcp://') if name == 'plain' else address
        res = _sweep(tmp, name, '--scheduler', where, '--timeout', '3', *extra, timeout=120)
        assert res.returncode == 2, (name, res.stdout, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith('ERROR: '), (name, res.stderr)
        assert 'Traceback' not in res.stdout + res.stderr
        assert not (tmp / name / 'runs.csv').exists() or not read_rows(tmp / name / 'runs.csv'), name
    assert 'needs this client' in _sweep(tmp, 'n2', '--scheduler', address, '--timeout', '3').stderr


def test_tls_options_are_checked_before_anything_runs(tmp_path):
    certs = _certs(tmp_path / 'certs')
    for args, message in (
            (['--scheduler', 'tls://127.0.0.1:1', '--tls-ca-file', str(certs / 'ca.pem')], '--tls-cert, --tls-key missing'),
            (['--scheduler', 'tcp://127.0.0.1:1', *_tls(certs, 'client')], 'need a tls:// address'),
            ([*_tls(certs, 'client')], 'a LocalCluster listens on 127.0.0.1 only'),
            (['--scheduler', 'tls://127.0.0.1:1', '--tls-ca-file', str(tmp_path / 'nope.pem'),
              '--tls-cert', str(certs / 'client.pem'), '--tls-key', str(certs / 'client.key')], 'nope.pem'),
            (['--scheduler', 'tls://127.0.0.1:1', '--tls-ca-file', str(tmp_path / 'spec.yaml'),
              '--tls-cert', str(certs / 'client.pem'), '--tls-key', str(certs / 'client.key')], 'not a PEM file')):
        res = _sweep(tmp_path, 'x', *args, timeout=60)
        assert res.returncode == 2 and res.stderr.count('\n') == 1 and message in res.stderr, (args, res.stderr)


def test_loopback_addresses():
    assert is_loopback('tcp://127.0.0.1:8786') and is_loopback('tls://localhost:1') and is_loopback('tcp://[::1]:5')
    assert not is_loopback('tcp://10.0.0.5:8786') and not is_loopback('tls://head:8786')
