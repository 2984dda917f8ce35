"""Monte Carlo and envelope studies on Dask: the runs of a sweep spec, resumable, to CSV.

:func:`run_sweep` executes a :class:`~auv_sil.sweeps.spec.Plan` on a ``dask.distributed``
client: by default a ``LocalCluster`` of worker processes, one per core with one thread
each (:func:`connect`), or any cluster given by its scheduler address. A task is one
*batch*: the runs of one condition and sea seed that differ only in the controller mode,
the OFF run first, each a whole in-process engine run (:func:`auv_sil.sim.engine.run`; no DDS
on the workers). The task computes each controlled run's efficiency against that OFF run
(or against the OFF run's variances from an earlier sweep in the same folder).

Results:

- ``DIR/runs.csv``: one row per run, appended by this process (the only writer) as each
  task finishes: one ``write`` of the task's complete lines, then ``fsync``. A crash or a
  kill leaves at most a partial last line, which the next sweep cuts off before it appends.
  Nothing already written is rewritten, except by a whole-file rewrite (a temporary file
  renamed over) in two cases: the columns change (rows unchanged), or a run whose row says
  ``failed`` runs again (its row is replaced, so a run has one row; a file that holds two
  rows of a run is repaired so on opening). Floats are written with ``repr``, so they read
  back bit for bit.
- A run that never finished (the scheduler was lost, the sweep interrupted) gets no row:
  :class:`ClusterLost` says how many remain, and the same command again runs them.
- ``DIR/summary.csv``: one row per condition of the spec (a whole-file rewrite, atomic by
  rename): mean variances, rms, and the mean efficiency with its 95 % confidence interval
  across seeds (Student t, :func:`mean_ci`).

Both files have a ``case`` column: the name of the run's case (a spec's ``cases``,
:mod:`auv_sil.sweeps.spec`), empty for a spec without cases. A condition is a case and a grid
point; a controlled run's OFF partner is always of its own case. ``sil sweep-table DIR``
(:mod:`auv_sil.sweeps.table`) prints a summary as a table, one row per case and grid point.

A run's identity is :func:`~auv_sil.sweeps.spec.run_id`, a hash of its full scenario; a rerun
on the same folder runs only the runs whose identity has no ``ok`` row yet. A worker that
dies mid-task loses nothing: the scheduler reruns its task elsewhere, and a row already
written for a run identity is never written again.
"""
from __future__ import annotations

import contextlib
import csv
import io
import logging
import math
import os
import pathlib
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import CancelledError
from dataclasses import asdict, dataclass, fields
from typing import Any

from auv_sil.sim.scenario import Scenario
from auv_sil.sim.stats import RunStats, efficiency_pct
from auv_sil.sweeps.spec import Batch, Plan, SpecError

__all__ = ['SweepError', 'ClusterLost', 'TLSFiles', 'is_loopback', 'Progress', 'SweepResult', 'RunLog', 'connect',
           'run_sweep', 'run_batch', 'summarise', 'write_summary', 'finish', 'mean_ci', 'read_rows', 'read_sweep',
           'rows_frame', 'STAT_COLUMNS', 'SUMMARY_STATS']

STAT_COLUMNS = ['roll_var_deg2', 'pitch_var_deg2', 'roll_efficiency_pct', 'pitch_efficiency_pct',
                'roll_std_deg', 'pitch_std_deg', 'roll_sig_amp_deg', 'pitch_sig_amp_deg',
                'roll_mean_deg', 'pitch_mean_deg', 'n_samples', 'window_s',
                # the fins over the statistics window (rms over fins and samples; peak of any fin)
                'fin_angle_rms_deg', 'fin_angle_peak_deg', 'fin_rate_rms_deg_s', 'fin_rate_peak_deg_s',
                # fin wear (issue 25, :func:`fin_wear`): per fin, averaged over the four
                'fin_travel_deg_per_min', 'fin_reversals_per_min', 'fin_time_at_stops_pct']
TAIL_COLUMNS = ['wall_s', 'us_per_step', 'worker', 'status', 'reason']
HEAD_COLUMNS = ['run_id', 'case', 'condition_id', 'off_run_id', 'in_grid']
#: Seconds to wait for a scheduler given by address.
CONNECT_TIMEOUT_S = 10.0
CI_LEVEL = 0.95


class SweepError(SpecError):
    """The sweep cannot start or go on (one line): unreachable scheduler, unreadable results."""


class ClusterLost(SweepError):
    """The client lost its scheduler mid-sweep: the runs in flight did not fail, they did
    not finish. Nothing was written for them; ``remaining`` runs are still to do."""

    def __init__(self, message: str, *, remaining: int, written: int) -> None:
        super().__init__(message)
        self.remaining = remaining
        self.written = written


def scenario_columns() -> list[str]:
    """Every scenario field, in the dataclass order."""
    return [f.name for f in fields(Scenario)]


def run_columns() -> list[str]:
    """The columns of ``runs.csv``."""
    return HEAD_COLUMNS + scenario_columns() + STAT_COLUMNS + TAIL_COLUMNS


# ---------------------------------------------------------------------- the task
def _worker_name() -> str:
    return f'{socket.gethostname()}:{os.getpid()}'


def _one(run_id: str, s: Scenario) -> tuple[dict[str, Any], RunStats | None]:
    from auv_sil.sim import core_cache, engine

    t0 = time.perf_counter()
    try:
        with core_cache.disk_cache():  # the seas of earlier sweeps (auv_sil/core_cache.py)
            res = engine.run(s, record=True)
    except Exception as err:  # noqa: BLE001 - a failed run is a row, the sweep goes on
        reason = f'{type(err).__name__}: {err}'.replace('\n', ' ')[:500]
        return {'run_id': run_id, 'wall_s': time.perf_counter() - t0, 'status': 'failed',
                'reason': reason, 'worker': _worker_name()}, None
    rec_ = res.record
    window = rec_.t >= s.statistics_from_s - 1e-12
    deg = math.degrees(1.0)
    fa, fr = rec_.fin_angle[window], rec_.fin_rate[window]
    fins = {'fin_angle_rms_deg': deg * math.sqrt(float((fa * fa).mean())),
            'fin_angle_peak_deg': deg * float(abs(fa).max()),
            'fin_rate_rms_deg_s': deg * math.sqrt(float((fr * fr).mean())),
            'fin_rate_peak_deg_s': deg * float(abs(fr).max())}
    fins.update(fin_wear(rec_.t[window], fa, _angle_max(s)))
    rec = {'run_id': run_id, **asdict(res.stats), **fins, 'wall_s': time.perf_counter() - t0,
           'us_per_step': res.us_per_step, 'status': 'ok', 'reason': '', 'worker': _worker_name()}
    return rec, res.stats


#: A reversal is a change of direction after at least this much travel (deg) from the last
#: turning point: the encoder's count (0.088 deg) and the servo's ripple are not reversals.
REVERSAL_HYSTERESIS_DEG = 0.1
#: A fin is "at the stop" within this much (deg) of its angle limit.
STOP_MARGIN_DEG = 0.1


def _angle_max(s: Scenario) -> float:
    from auv_sil.sim.scenario import core_params

    return float(core_params(s).plant.actuator.angle_max)


def fin_wear(t: Any, angle: Any, angle_max: float) -> dict[str, float]:
    """Fin wear over a record: the travel (sum of abs(d alpha), deg per minute), the reversals
    per minute (changes of direction after more than :data:`REVERSAL_HYSTERESIS_DEG` of travel)
    and the time within :data:`STOP_MARGIN_DEG` of a stop (percent), each per fin, averaged over
    the fins. ``t`` (n,) s, ``angle`` (n, 4) rad; an ideal actuator (angle_max inf) never stops."""
    import numpy as np

    a = np.degrees(np.asarray(angle, dtype=float))
    t = np.asarray(t, dtype=float)
    if a.ndim != 2 or len(a) < 2:
        return {'fin_travel_deg_per_min': float('nan'), 'fin_reversals_per_min': float('nan'),
                'fin_time_at_stops_pct': float('nan')}
    minutes = max(float(t[-1] - t[0]), 1e-9) / 60.0
    travel = float(np.abs(np.diff(a, axis=0)).sum(axis=0).mean()) / minutes
    h = REVERSAL_HYSTERESIS_DEG
    revs = []
    for col in a.T:
        n, ext, direction = 0, col[0], 0
        for v in col[1:]:
            if direction == 0:
                if abs(v - ext) > h:
                    direction, ext = (1 if v > ext else -1), v
            elif direction > 0:
                if v > ext:
                    ext = v
                elif v < ext - h:
                    n, direction, ext = n + 1, -1, v
            else:
                if v < ext:
                    ext = v
                elif v > ext + h:
                    n, direction, ext = n + 1, 1, v
        revs.append(n)
    stops = (100.0 * float((np.abs(a) >= math.degrees(angle_max) - STOP_MARGIN_DEG).mean())
             if math.isfinite(angle_max) else 0.0)
    return {'fin_travel_deg_per_min': travel, 'fin_reversals_per_min': float(np.mean(revs)) / minutes,
            'fin_time_at_stops_pct': stops}


def run_batch(payload: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One task (runs on a worker): the runs of one pairing, OFF first, with efficiencies.

    ``payload``: ``runs``, a list of ``(run_id, scenario, is_off)``; ``off_var``, the OFF
    run's ``(roll_var, pitch_var)`` when it is not among ``runs`` (done earlier), or None.
    Returns one record per run (statistics, efficiencies, wall time, worker, status).
    """
    off_var = payload.get('off_var')
    out = []
    for rid, s, is_off in payload['runs']:
        rec, st = _one(rid, s)
        if is_off:
            off_var = None if st is None else (st.roll_var_deg2, st.pitch_var_deg2)
        if st is not None and off_var is not None:  # the OFF run against itself: 0 (as results.csv)
            rec['roll_efficiency_pct'] = efficiency_pct(off_var[0], st.roll_var_deg2)
            rec['pitch_efficiency_pct'] = efficiency_pct(off_var[1], st.pitch_var_deg2)
        out.append(rec)
    return out


# ---------------------------------------------------------------------- runs.csv
def _fmt(v: Any) -> str:
    if v is None:
        return ''
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, bool):
        return 'true' if v else 'false'
    return str(v)


def _to_float(text: str | None) -> float:
    if text is None or text == '':
        return float('nan')
    try:
        return float(text)
    except ValueError:
        return float('nan')


class RunLog:
    """``runs.csv``: append-only rows, read back tolerant of a crash's partial last line."""

    def __init__(self, path: pathlib.Path, columns: Sequence[str]) -> None:
        self.path = pathlib.Path(path)
        self.columns = list(columns)
        self.cut_bytes = 0  # bytes of a partial last line cut off on opening
        self.rows: dict[str, dict[str, str]] = {}  # run_id -> latest row (an ok row wins)
        self._order: list[str] = []  # run ids in file order (one row each)
        self._open()

    def _open(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if not self.path.exists() or self.path.stat().st_size == 0:
            self._write_whole([])
            return
        raw = self.path.read_bytes()
        end = raw.rfind(b'\n') + 1
        if end < len(raw):  # a partial last line (a crash mid-write): cut it off
            self.cut_bytes = len(raw) - end
            with self.path.open('r+b') as fh:
                fh.truncate(end)
                os.fsync(fh.fileno())
            raw = raw[:end]
        reader = csv.DictReader(io.StringIO(raw.decode()))
        header = list(reader.fieldnames or [])
        if 'run_id' not in header:
            raise SweepError(f'{self.path} is not a sweep runs.csv (no run_id column); '
                             f'choose another --out')
        rows = [r for r in reader if None not in r and r.get('run_id')]
        for r in rows:
            self._keep(r)
        if header != self.columns:
            # Columns changed (a new scenario field): rewrite once with the union, rows unchanged.
            self.columns = self.columns + [c for c in header if c not in self.columns]
            self._write_whole(rows)
        if len(self._order) < len(rows):  # two rows of a run (a failed one rerun): keep one
            self._write_whole([self.rows[rid] for rid in self._order])

    def _keep(self, r: dict[str, str]) -> None:
        old = self.rows.get(r['run_id'])
        if old is None:
            self._order.append(r['run_id'])
        if old is None or old.get('status') != 'ok':  # the first ok row stays the run's row
            self.rows[r['run_id']] = r

    def _write_whole(self, rows: Sequence[Mapping[str, str]]) -> None:
        tmp = self.path.with_name(self.path.name + '.tmp')
        with tmp.open('w', newline='') as fh:
            w = csv.DictWriter(fh, fieldnames=self.columns, extrasaction='ignore')
            w.writeheader()
            for r in rows:
                w.writerow({c: r.get(c, '') for c in self.columns})
            fh.flush()
            os.fsync(fh.fileno())
        tmp.replace(self.path)

    def done(self, run_id: str) -> bool:
        """True if the run has an ``ok`` row."""
        row = self.rows.get(run_id)
        return row is not None and row.get('status') == 'ok'

    def append(self, records: Sequence[Mapping[str, Any]]) -> list[str]:
        """Append records (one ``write`` + ``fsync``), skipping runs that already have an ok row.

        Returns the run ids written."""
        new = [r for r in records if not self.done(str(r['run_id']))]
        if not new:
            return []
        text_rows = [dict(zip(self.columns, (_fmt(r.get(c)) for c in self.columns))) for r in new]
        if any(r['run_id'] in self.rows for r in text_rows):
            # a run that has a (failed) row ran again: its row is replaced, never doubled
            for r in text_rows:
                self._keep(r)
            self._write_whole([self.rows[rid] for rid in self._order])
            return [str(r['run_id']) for r in new]
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator='\n')
        for r in text_rows:
            w.writerow([r[c] for c in self.columns])
        data = buf.getvalue().encode()
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND)
        try:
            view = memoryview(data)
            while view:
                n = os.write(fd, view)
                view = view[n:]
            os.fsync(fd)
        finally:
            os.close(fd)
        for r in text_rows:
            self._keep(r)
        return [str(r['run_id']) for r in new]


def read_rows(path: pathlib.Path | str) -> list[dict[str, str]]:
    """The complete rows of a ``runs.csv`` (a partial last line is left out; the file is untouched)."""
    raw = pathlib.Path(path).read_bytes()
    raw = raw[:raw.rfind(b'\n') + 1]
    return [r for r in csv.DictReader(io.StringIO(raw.decode())) if None not in r]


# ---------------------------------------------------------------------- summary
def mean_ci(values: Sequence[float], level: float = CI_LEVEL) -> tuple[float, float, float, float]:
    """Mean, its two-sided ``level`` Student-t confidence interval, and the sample std.

    NaN values are left out; with fewer than two values the interval is (NaN, NaN)."""
    from scipy.special import stdtrit

    x = [v for v in values if not math.isnan(v)]
    n = len(x)
    if n == 0:
        return (float('nan'),) * 4
    mean = math.fsum(x) / n
    if n < 2:
        return mean, float('nan'), float('nan'), float('nan')
    sd = math.sqrt(math.fsum((v - mean) ** 2 for v in x) / (n - 1))
    half = float(stdtrit(n - 1, 0.5 + level / 2.0)) * sd / math.sqrt(n)
    return mean, mean - half, mean + half, sd


SUMMARY_STATS = ['n_seeds', 'n_ok', 'roll_var_mean_deg2', 'roll_var_lo_deg2', 'roll_var_hi_deg2',
                 'pitch_var_mean_deg2', 'pitch_var_lo_deg2', 'pitch_var_hi_deg2', 'roll_rms_deg', 'pitch_rms_deg',
                 'roll_efficiency_mean_pct', 'roll_efficiency_lo_pct', 'roll_efficiency_hi_pct',
                 'roll_efficiency_sd_pct', 'pitch_efficiency_mean_pct', 'pitch_efficiency_lo_pct',
                 'pitch_efficiency_hi_pct', 'pitch_efficiency_sd_pct', 'roll_efficiency_min_pct',
                 'pitch_efficiency_min_pct', 'fin_angle_rms_deg', 'fin_angle_peak_deg', 'fin_rate_rms_deg_s',
                 'fin_rate_peak_deg_s', 'wall_s_mean']


def summarise(plan: Plan, rows: Mapping[str, Mapping[str, str]]) -> list[dict[str, Any]]:
    """One record per condition of ``plan``: means over its seeds' ok rows, 95 % CIs.

    A condition is a case and a grid point (its ``case`` column: the spec's case name, empty
    without cases; its varied columns: the grid's and zips' fields, the cases' fields, mode).
    ``rows``: run_id -> the row of ``runs.csv`` (strings)."""
    varied = list(plan.spec.varied)
    varied += [f for f in plan.spec.case_fields if f not in varied and f != 'mode']
    if 'mode' not in varied:
        varied.append('mode')
    rest = [c for c in scenario_columns() if c not in varied and c != 'seed']
    by_cond: dict[str, list] = {}
    for r in plan.runs:
        by_cond.setdefault(r.condition_id, []).append(r)
    out = []
    for cid, runs in by_cond.items():
        mapping = runs[0].scenario.to_mapping()
        ok = [rows[r.run_id] for r in runs if r.run_id in rows and rows[r.run_id].get('status') == 'ok']
        rec: dict[str, Any] = {'condition_id': cid, 'case': runs[0].case}
        rec.update({k: runs[0].scenario.value(k) for k in varied})
        rec['in_grid'] = any(r.in_grid for r in runs)
        rec['n_seeds'] = len(runs)
        rec['n_ok'] = len(ok)
        for axis in ('roll', 'pitch'):
            var = [_to_float(r[f'{axis}_var_deg2']) for r in ok]
            m, lo, hi, _ = mean_ci(var)
            rec[f'{axis}_var_mean_deg2'], rec[f'{axis}_var_lo_deg2'], rec[f'{axis}_var_hi_deg2'] = m, lo, hi
            rec[f'{axis}_rms_deg'] = math.sqrt(m) if m >= 0 else float('nan')
        for axis in ('roll', 'pitch'):
            eff = [_to_float(r[f'{axis}_efficiency_pct']) for r in ok]
            m, lo, hi, sd = mean_ci(eff)
            rec.update({f'{axis}_efficiency_mean_pct': m, f'{axis}_efficiency_lo_pct': lo,
                        f'{axis}_efficiency_hi_pct': hi, f'{axis}_efficiency_sd_pct': sd})
            rec[f'{axis}_efficiency_min_pct'] = min(eff) if eff else float('nan')  # the worst seed
        for col, how in (('fin_angle_rms_deg', 'mean'), ('fin_angle_peak_deg', 'max'),
                         ('fin_rate_rms_deg_s', 'mean'), ('fin_rate_peak_deg_s', 'max')):
            vals = [_to_float(r.get(col, '')) for r in ok]
            vals = [v for v in vals if v == v]
            rec[col] = (max(vals) if how == 'max' else math.fsum(vals) / len(vals)) if vals else float('nan')
        walls = [_to_float(r['wall_s']) for r in ok]
        rec['wall_s_mean'] = math.fsum(walls) / len(walls) if walls else float('nan')
        rec.update({k: mapping[k] for k in rest})
        out.append(rec)
    return out


def write_summary(path: pathlib.Path, records: Sequence[Mapping[str, Any]]) -> None:
    """Write ``summary.csv`` whole (temporary file, then rename)."""
    path = pathlib.Path(path)
    if not records:
        return
    columns = list(records[0])
    tmp = path.with_name(path.name + '.tmp')
    with tmp.open('w', newline='') as fh:
        w = csv.DictWriter(fh, fieldnames=columns, lineterminator='\n')
        w.writeheader()
        for r in records:
            w.writerow({k: _fmt(v) for k, v in r.items()})
        fh.flush()
        os.fsync(fh.fileno())
    tmp.replace(path)


# ---------------------------------------------------------------------- DataFrames
def _typed_column(values: Sequence[str]) -> list[Any]:
    """A CSV column of strings as Python values: all ints, all floats (``''`` -> NaN; ``float``
    reads ``repr`` back bit for bit), all ``true``/``false``, or the strings themselves. A
    column with no value at all (``T1`` left to its default, ``none``) is NaN."""
    filled = [v for v in values if v != '']
    if not filled:
        return [float('nan')] * len(values)
    if filled and all(v in ('true', 'false') for v in filled) and len(filled) == len(values):
        return [v == 'true' for v in values]
    try:
        if len(filled) == len(values):
            return [int(v) for v in values]
    except ValueError:
        pass
    try:
        return [float(v) if v != '' else float('nan') for v in values]
    except ValueError:
        return list(values)


def rows_frame(rows: Sequence[Mapping[str, str]], index: str) -> Any:
    """CSV rows (strings, as :func:`read_rows` gives them) as a ``pandas.DataFrame`` indexed
    by the column ``index``, each column typed by :func:`_typed_column`. pandas is an
    optional dependency: imported here only."""
    import pandas as pd  # optional dependency

    columns = list(rows[0]) if rows else [index]
    data = {c: _typed_column([r.get(c) or '' for r in rows]) for c in columns}
    return pd.DataFrame(data, columns=columns).set_index(index)


def read_sweep(folder: pathlib.Path | str, *, summary: bool = False) -> Any:
    """A sweep folder's results as a ``pandas.DataFrame``.

    ``summary`` False (default): ``runs.csv``, one row per run, indexed by ``run_id`` (a
    partial last line left by a crash is left out). True: ``summary.csv``, one row per
    condition, indexed by ``condition_id``. The columns are the files' own, whose names
    carry their units (``roll_var_deg2``, ``roll_efficiency_mean_pct``, ``wall_s``: these
    tables are in degrees, as the paper's); numbers read back bit for bit. Raises
    :class:`SweepError` if the file is missing or is not a sweep's.
    """
    folder = pathlib.Path(folder)
    path = folder / ('summary.csv' if summary else 'runs.csv') if folder.is_dir() else folder
    key = 'condition_id' if summary else 'run_id'
    try:
        text = path.read_text()
    except OSError as err:
        raise SweepError(f'{path}: cannot be read ({err.strerror or err}); is it a sweep folder?') from err
    rows = [r for r in csv.DictReader(io.StringIO(text)) if None not in r]
    if not rows or key not in rows[0]:
        raise SweepError(f'{path} is not a sweep {path.name} (no rows, or no {key} column)')
    return rows_frame(rows, key)


# ---------------------------------------------------------------------- the cluster
@dataclass(frozen=True)
class TLSFiles:
    """The client's side of a TLS cluster (Dask's ``distributed.security.Security``): the CA
    that signed the scheduler's and workers' certificates, and this client's own certificate
    and key, signed by the same CA (the scheduler refuses a client without one: mutual TLS).
    ``tools/make_cluster_certs.sh`` makes a set; ``docs/how-to/secure-a-cluster.md`` says how to use it."""

    ca_file: str
    cert: str
    key: str

    def check(self) -> TLSFiles:
        """SweepError (one line) if a file is missing or unreadable."""
        for option, path in (('--tls-ca-file', self.ca_file), ('--tls-cert', self.cert), ('--tls-key', self.key)):
            try:
                with open(path, 'rb') as fh:
                    head = fh.read(64)
            except OSError as err:
                raise SweepError(f'{option} {path}: {err.strerror or err}') from err
            if b'-----BEGIN' not in head:
                raise SweepError(f'{option} {path}: not a PEM file (no -----BEGIN line); allowed: the PEM files '
                                 f'of tools/make_cluster_certs.sh or your own CA')
        return self

    def security(self) -> Any:
        from distributed.security import Security

        return Security(tls_ca_file=self.ca_file, tls_client_cert=self.cert, tls_client_key=self.key,
                        require_encryption=True)


def _check_address(scheduler: str, tls: TLSFiles | None) -> None:
    """One line for an address whose protocol does not fit the TLS files given (or not)."""
    proto = scheduler.split('://', 1)[0] if '://' in scheduler else 'tcp'
    if tls is not None and proto != 'tls':
        raise SweepError(f'--scheduler {scheduler}: the TLS files (--tls-*) need a tls:// address '
                         f'(tls://HOST:PORT); allowed: tls://..., or no --tls-* options')
    if tls is None and proto == 'tls':
        raise SweepError(f'--scheduler {scheduler}: a TLS scheduler needs this client\'s certificate: '
                         f'--tls-ca-file CA.pem --tls-cert CLIENT.pem --tls-key CLIENT.key '
                         f'(docs/how-to/secure-a-cluster.md)')


def is_loopback(scheduler: str) -> bool:
    """True if the scheduler address names this machine only (127.0.0.0/8, ::1, localhost)."""
    import ipaddress
    from urllib.parse import urlsplit

    host = urlsplit(scheduler if '://' in scheduler else f'tcp://{scheduler}').hostname or ''
    if host == 'localhost':
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


@contextlib.contextmanager
def connect(scheduler: str | None = None, *, n_workers: int | None = None,
            timeout_s: float = CONNECT_TIMEOUT_S, tls: TLSFiles | None = None) -> Iterator[Any]:
    """A ``distributed.Client``: to ``scheduler`` (``tcp://HOST:PORT``, or ``tls://HOST:PORT``
    with ``tls``, this client's certificate), or to a new LocalCluster of ``n_workers`` worker
    processes (default: one per core), one thread each, listening on 127.0.0.1 only.

    Raises :class:`SweepError` (one line) if the scheduler cannot be reached or refuses us."""
    # One BLAS thread per worker (the wave map's matrix-vector product; docs/explanation/performance.md).
    os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
    from distributed import Client, LocalCluster

    if tls is not None and not scheduler:
        raise SweepError('--tls-* options are for a cluster given by --scheduler tls://HOST:PORT; a LocalCluster '
                         'listens on 127.0.0.1 only')
    if scheduler:
        _check_address(scheduler, tls)
        kwargs = {'security': tls.check().security()} if tls is not None else {}
        try:
            client = Client(scheduler, timeout=timeout_s, set_as_default=False, **kwargs)
        except (OSError, TimeoutError, ValueError) as err:
            text = str(err).splitlines()[0] if str(err) else type(err).__name__
            hint = (' (a TLS scheduler also refuses a client whose certificate its CA did not sign)'
                    if tls is not None else '')
            raise SweepError(f'cannot reach the Dask scheduler at {scheduler} within {timeout_s:g} s '
                             f'({text[:200]}){hint}; start one with `dask scheduler` and its workers with '
                             f'`dask worker {scheduler}` (docs/how-to/secure-a-cluster.md)') from err
        try:
            yield client
        finally:
            client.close()
        return
    n = n_workers or os.cpu_count() or 1
    # Localhost only, on free ports (the scheduler's HTTP server always starts: port 0, not 8787).
    # The worker processes start with SIGINT ignored (a disposition that survives exec, and
    # Python then installs no KeyboardInterrupt handler of its own): a Ctrl-C in the terminal
    # reaches the whole process group, and only this process acts on it, closing the cluster
    # in order. Else every worker prints its own KeyboardInterrupt tracebacks (issue 24).
    in_main = threading.current_thread() is threading.main_thread()
    old_int = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main else None
    try:
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host='127.0.0.1',
                               scheduler_port=0, dashboard_address='127.0.0.1:0', silence_logs=logging.ERROR)
    finally:
        if in_main:
            signal.signal(signal.SIGINT, old_int)
    client = Client(cluster, set_as_default=False)
    try:
        yield client
    finally:
        with contextlib.suppress(Exception):
            client.close(timeout=10)
        with contextlib.suppress(Exception):
            cluster.close(timeout=10)


# ---------------------------------------------------------------------- the sweep
@dataclass
class Progress:
    """What :func:`run_sweep` reports after each finished task."""

    done: int  # runs finished in this sweep (ok or failed)
    total: int  # runs to do in this sweep (the skipped ones not counted)
    failed: int
    elapsed_s: float

    @property
    def runs_per_min(self) -> float:
        return 60.0 * self.done / self.elapsed_s if self.elapsed_s > 0 else float('nan')

    @property
    def eta_s(self) -> float:
        rate = self.done / self.elapsed_s if self.elapsed_s > 0 else 0.0
        return (self.total - self.done) / rate if rate > 0 else float('nan')


@dataclass
class SweepResult:
    """What a sweep did."""

    total: int  # runs of the plan
    skipped: int  # already in runs.csv (ok) before this sweep
    ran: int  # runs finished in this sweep
    failed: int
    wall_s: float
    sim_s: float  # simulated seconds of the runs finished in this sweep
    rows: dict[str, dict[str, str]]  # run_id -> row, for the plan's runs
    summary: list[dict[str, Any]]
    cut_bytes: int = 0  # bytes of a partial last line cut from runs.csv on opening

    def to_pandas(self, *, summary: bool = False) -> Any:
        """The plan's runs (``rows``, indexed by ``run_id``), or with ``summary`` its
        conditions (``summary``, indexed by ``condition_id``), as a ``pandas.DataFrame``:
        the columns of ``runs.csv`` / ``summary.csv`` (:func:`read_sweep`)."""
        if summary:
            import pandas as pd  # optional dependency

            frame = pd.DataFrame([dict(r) for r in self.summary])
            return frame.set_index('condition_id') if 'condition_id' in frame else frame
        return rows_frame(list(self.rows.values()), 'run_id')


def _pending(plan: Plan, log: RunLog) -> tuple[list[dict[str, Any]], int]:
    """The payloads of the batches that have runs to do, and how many runs are skipped."""
    payloads = []
    skipped = 0
    for b in plan.batches:
        todo = [r for r in b.runs if not log.done(r.run_id)]
        skipped += len(b.runs) - len(todo)
        if not todo:
            continue
        off_var = None
        if b.off is not None and log.done(b.off.run_id):
            row = log.rows[b.off.run_id]
            off_var = (_to_float(row['roll_var_deg2']), _to_float(row['pitch_var_deg2']))
        payloads.append({'batch': b, 'off_var': off_var,
                         'runs': [(r.run_id, r.scenario, r is b.off) for r in todo]})
    return payloads, skipped


def _record(plan: Plan, batch: Batch, rec: Mapping[str, Any]) -> dict[str, Any]:
    run = plan.by_id[str(rec['run_id'])]
    out: dict[str, Any] = {'run_id': run.run_id, 'case': run.case, 'condition_id': run.condition_id,
                           'off_run_id': batch.off.run_id if batch.off is not None and batch.off is not run else '',
                           'in_grid': run.in_grid}
    out.update(run.scenario.to_mapping())
    out.update({k: v for k, v in rec.items() if k != 'run_id'})
    return out


def finish(plan: Plan, out_dir: pathlib.Path | str, log: RunLog | None = None
           ) -> tuple[dict[str, dict[str, str]], list[dict[str, Any]]]:
    """Write ``summary.csv`` from ``runs.csv`` for the plan's runs; return (rows, summary)."""
    out_dir = pathlib.Path(out_dir)
    if log is None:
        log = RunLog(out_dir / 'runs.csv', run_columns())
    rows = {r.run_id: log.rows[r.run_id] for r in plan.runs if r.run_id in log.rows}
    summary = summarise(plan, rows)
    write_summary(out_dir / 'summary.csv', summary)
    return rows, summary


def _scheduler_lost(client: Any, err: BaseException) -> bool:
    """True if ``err`` says the connection to the scheduler is gone (not that a run failed)."""
    from distributed.comm.core import CommClosedError

    if isinstance(err, (CommClosedError, CancelledError)):
        return True
    return getattr(client, 'status', 'running') not in ('running', 'connecting')


def run_sweep(plan: Plan, out_dir: pathlib.Path | str, client: Any, *,
              progress: Callable[[Progress], None] | None = None,
              stop: threading.Event | None = None) -> SweepResult:
    """Run the plan's missing runs on ``client``; append them to ``out_dir/runs.csv``, write
    ``summary.csv``. ``stop``: set it to end early (the runs in flight are cancelled; the
    finished ones are kept). On KeyboardInterrupt the runs in flight are cancelled and it
    propagates (the written rows stay; :func:`finish` writes the summary of them). If the
    client loses its scheduler, the runs that did not finish are not written (they did not
    fail) and :class:`ClusterLost` is raised after the summary of the finished ones is written."""
    from distributed import as_completed

    lost = False
    out_dir = pathlib.Path(out_dir)
    log = RunLog(out_dir / 'runs.csv', run_columns())
    payloads, skipped = _pending(plan, log)
    total = sum(len(p['runs']) for p in payloads)
    done = failed = 0
    sim = 0.0
    t0 = time.monotonic()
    futures = []
    by_key: dict[str, dict[str, Any]] = {}
    try:
        for p in payloads:
            batch: Batch = p['batch']
            task = {'runs': p['runs'], 'off_var': p['off_var']}
            key = 'sweep-' + batch.pairing_id + '-' + '-'.join(rid[:6] for rid, _, _ in p['runs'])
            fut = client.submit(run_batch, task, key=key, pure=False)
            by_key[fut.key] = p
            futures.append(fut)
        for fut in as_completed(futures, loop=client.loop):
            p = by_key[fut.key]
            batch = p['batch']
            try:
                records = fut.result()
            except CancelledError:
                # This sweep cancels nothing while it waits: a cancelled task means the client
                # lost its scheduler (it cancels every future when it cannot reconnect). Those
                # runs did not fail; they are not written, and a rerun does them.
                lost = True
                break
            except Exception as err:  # noqa: BLE001 - e.g. KilledWorker after repeated deaths
                if _scheduler_lost(client, err):
                    lost = True
                    break
                reason = f'{type(err).__name__}: {err}'.replace('\n', ' ')[:500]
                records = [{'run_id': rid, 'status': 'failed', 'reason': reason} for rid, _, _ in p['runs']]
            written = set(log.append([_record(plan, batch, r) for r in records]))
            for r in records:
                if r['run_id'] in written:
                    done += 1
                    if r.get('status') == 'ok':
                        sim += plan.by_id[str(r['run_id'])].scenario.duration_s
                    else:
                        failed += 1
            if progress is not None:
                progress(Progress(done=done, total=total, failed=failed, elapsed_s=time.monotonic() - t0))
            if stop is not None and stop.is_set():
                break
    finally:
        pending = [f for f in futures if not f.done()]
        if pending:
            with contextlib.suppress(Exception):
                client.cancel(pending)
    rows, summary = finish(plan, out_dir, log)
    if lost:
        remaining = sum(1 for r in plan.runs if not log.done(r.run_id))
        where = getattr(client, 'scheduler', None)
        where = f' at {where.address}' if getattr(where, 'address', None) else ''
        raise ClusterLost(f'lost the Dask scheduler{where} mid-sweep: {remaining} of {len(plan.runs)} runs did not '
                          f'finish and were not written ({len(plan.runs) - remaining} are in {log.path}); the same '
                          f'command again, on a reachable cluster, runs the remaining {remaining}',
                          remaining=remaining, written=len(plan.runs) - remaining)
    return SweepResult(total=len(plan.runs), skipped=skipped, ran=done, failed=failed,
                       wall_s=time.monotonic() - t0, sim_s=sim, rows=rows, summary=summary,
                       cut_bytes=log.cut_bytes)
