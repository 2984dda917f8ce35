"""``sil sweep SPEC.yaml --out DIR``: the command line of a sweep (the only part that prints),
and ``sil sweep-table DIR [--markdown]``: its summary as a table (:mod:`auv_sil.sweeps.table`).

Bad input (the spec, a scenario field, too many runs without ``--yes``, an unreachable
scheduler, a folder that is not a sweep's) gets one line ``ERROR: ...`` and exit code 2
before any run starts. Ctrl-C (or SIGTERM) stops the sweep with exit code 130; the rows
written so far stay, and the same command again runs only the rest. A scheduler lost
mid-sweep is one line and exit code 3: the runs that did not finish are not written (they
did not fail), and the same command again runs them. Dask's own log records go to
``DIR/dask.log``.
"""
from __future__ import annotations

import argparse
import contextlib
import math
import pathlib
import signal
import sys
import time
from collections.abc import Iterator

__all__ = ['add_parser', 'cmd_sweep', 'cmd_sweep_table']


def add_parser(sub) -> None:
    """Add the ``sweep`` subcommand to the ``sil`` parser's subparsers."""
    from auv_sil.sweeps.spec import MAX_RUNS_WITHOUT_YES

    p = sub.add_parser('sweep', help='Monte Carlo / envelope study of a spec (base, grid, seeds) on Dask')
    p.add_argument('spec', help='sweep spec YAML (auv_sil/config/sweeps/*.yaml)')
    p.add_argument('--out', required=True, help='results folder (runs.csv, summary.csv, plots); a rerun resumes')
    p.add_argument('--scheduler', default=None, metavar='tcp://HOST:PORT',
                   help='an existing Dask scheduler (default: a LocalCluster, one worker process per core)')
    p.add_argument('--workers', type=int, default=None,
                   help='LocalCluster worker processes (default: one per core; one thread each)')
    p.add_argument('--timeout', type=float, default=10.0, help='seconds to wait for --scheduler (default 10)')
    tls = p.add_argument_group('TLS (a cluster given by --scheduler tls://HOST:PORT; docs/how-to/secure-a-cluster.md)')
    tls.add_argument('--tls-ca-file', default=None, metavar='CA.pem',
                     help="the CA that signed the scheduler's and workers' certificates")
    tls.add_argument('--tls-cert', default=None, metavar='CLIENT.pem', help="this client's certificate (same CA)")
    tls.add_argument('--tls-key', default=None, metavar='CLIENT.key', help="this client's private key")
    p.add_argument('--yes', action='store_true', help=f'run a spec of more than {MAX_RUNS_WITHOUT_YES} runs')
    p.add_argument('--dry-run', action='store_true', help='check the spec, say what would run, run nothing')
    p.add_argument('--no-plots', action='store_true', help='no PNG plots')
    p.set_defaults(func=cmd_sweep)

    t = sub.add_parser('sweep-table', help="a sweep's summary.csv as a table: per case and grid point, OFF and "
                                           'controlled variances, efficiencies with the 95 %% CI')
    t.add_argument('dir', help='a sweep results folder (sil sweep --out DIR) or its summary.csv')
    t.add_argument('--markdown', action='store_true', help='a Markdown table (default: aligned plain text)')
    t.set_defaults(func=cmd_sweep_table)


def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return '?'
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f'{h}h{m:02d}m' if h else (f'{m}m{s:02d}s' if m else f'{s}s')


class _Printer:
    """A bar on a terminal, plain lines (at most one each ``every_s``) otherwise."""

    def __init__(self, stream=None, every_s: float = 5.0) -> None:
        self.stream = stream if stream is not None else sys.stdout
        self.tty = self.stream.isatty()
        self.every_s = every_s
        self.last = -math.inf
        self.open_bar = False

    def __call__(self, p) -> None:
        text = (f'{p.done}/{p.total} runs  {p.runs_per_min:.1f} runs/min  ETA {_duration(p.eta_s)}'
                + (f'  {p.failed} failed' if p.failed else ''))
        if self.tty:
            width = 30
            filled = int(width * p.done / p.total) if p.total else width
            self.stream.write(f'\r[{"#" * filled}{"." * (width - filled)}] {text}   ')
            self.stream.flush()
            self.open_bar = True
            return
        now = time.monotonic()
        if now - self.last >= self.every_s or p.done == p.total:
            self.last = now
            print(f'sweep: {text}', file=self.stream, flush=True)

    def close(self) -> None:
        if self.open_bar:
            self.stream.write('\n')
            self.stream.flush()
            self.open_bar = False


@contextlib.contextmanager
def _interruptible() -> Iterator[None]:
    """Ctrl-C and SIGTERM raise KeyboardInterrupt here, also in a background job (which
    inherits SIGINT ignored)."""
    def on_term(signum, frame):  # noqa: ARG001
        raise KeyboardInterrupt

    old_int = signal.signal(signal.SIGINT, signal.default_int_handler)
    old_term = signal.signal(signal.SIGTERM, on_term)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)


@contextlib.contextmanager
def _dask_logs_to(path: pathlib.Path) -> Iterator[None]:
    """Dask's own log records (a lost scheduler's reconnect attempts and their tracebacks, a
    worker's restart) go to ``path``, not to the terminal: the sweep says what happened in
    one line of its own, and the details stay in the file."""
    import logging

    path.parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(path)
    handler.setFormatter(logging.Formatter('%(asctime)s %(name)s %(levelname)s %(message)s'))
    import distributed  # noqa: F401 - its import configures its loggers (a handler each)

    saved = {}
    names = {'distributed', 'tornado', 'asyncio'} | {
        n for n in logging.root.manager.loggerDict if n.split('.')[0] in ('distributed', 'tornado')}
    for name in sorted(names):
        logger = logging.getLogger(name)
        saved[name] = (logger.handlers[:], logger.propagate)
        logger.handlers = [handler]
        logger.propagate = False
    try:
        yield
    finally:
        for name, (handlers, propagate) in saved.items():
            logger = logging.getLogger(name)
            logger.handlers, logger.propagate = handlers, propagate
        handler.close()


def _tls_files(args: argparse.Namespace):
    """The TLS files of ``--tls-ca-file``, ``--tls-cert``, ``--tls-key``: all three, or none."""
    from auv_sil.sweeps.sweep import SweepError, TLSFiles

    given = {'--tls-ca-file': args.tls_ca_file, '--tls-cert': args.tls_cert, '--tls-key': args.tls_key}
    if not any(given.values()):
        return None
    missing = [k for k, v in given.items() if not v]
    if missing:
        raise SweepError(f'{", ".join(missing)} missing: a TLS client needs all three of --tls-ca-file, '
                         f'--tls-cert and --tls-key')
    if not args.scheduler:
        raise SweepError('--tls-* options are for a cluster given by --scheduler tls://HOST:PORT; a LocalCluster '
                         'listens on 127.0.0.1 only')
    tls = TLSFiles(args.tls_ca_file, args.tls_cert, args.tls_key).check()
    if not args.scheduler.startswith('tls://'):
        raise SweepError(f'--scheduler {args.scheduler}: the TLS files (--tls-*) need a tls:// address '
                         f'(tls://HOST:PORT)')
    return tls


def cmd_sweep(args: argparse.Namespace) -> int:
    """Run a sweep spec; print the plan, progress and where the results are."""
    from auv_sil.sim.scenario import ScenarioError
    from auv_sil.sweeps.sweep import ClusterLost, RunLog, connect, finish, is_loopback, run_columns, run_sweep
    from auv_sil.sweeps.spec import MAX_RUNS_WITHOUT_YES, load_spec, plan as make_plan

    out = pathlib.Path(args.out)
    try:
        spec = load_spec(args.spec)
        plan = make_plan(spec, max_runs=None if args.yes else MAX_RUNS_WITHOUT_YES)
        if args.workers is not None and args.workers < 1:
            raise ScenarioError(f'--workers = {args.workers} is out of range; allowed: >= 1')
        if args.workers is not None and args.scheduler:
            raise ScenarioError('--workers sizes a LocalCluster; with --scheduler the cluster has its own workers')
        if not args.timeout > 0:
            raise ScenarioError(f'--timeout = {args.timeout:g} s is out of range; allowed: > 0')
        tls = _tls_files(args)
        # An existing runs.csv is read (and a torn last line cut); none is created before a run starts.
        log = RunLog(out / 'runs.csv', run_columns()) if (out / 'runs.csv').exists() else None
    except (ScenarioError, OSError) as err:
        print(f'ERROR: {err}', file=sys.stderr)
        return 2
    if args.scheduler and tls is None and not is_loopback(args.scheduler):
        print(f'note: {args.scheduler} is reached unencrypted and unauthenticated (tcp://): anyone who can reach '
              f'the scheduler can run code on its workers; see docs/how-to/secure-a-cluster.md for TLS', flush=True)
    todo = sum(1 for r in plan.runs if log is None or not log.done(r.run_id))
    skipped = len(plan.runs) - todo
    extra = f', {plan.baselines_added} OFF baselines added for the efficiencies' if plan.baselines_added else ''
    shape = (f'{spec.n_cases} cases x {spec.n_points} grid points' if spec.cases
             else f'{spec.n_points} conditions')
    print(f'sweep: {len(plan.runs)} runs ({shape} x {len(spec.seeds)} seeds{extra}); '
          f'skipped {skipped} already in {out / "runs.csv"}; {todo} to run', flush=True)
    if spec.cases:
        print(f'cases: {", ".join(c.name for c in spec.cases)}', flush=True)
    if log is not None and log.cut_bytes:
        print(f'note: cut a partial last line ({log.cut_bytes} bytes) from {out / "runs.csv"} '
              f'(an interrupted write); its run runs again', flush=True)
    if args.dry_run:
        return 0
    del log
    printer = _Printer()
    result = None
    if todo:
        try:
            with _interruptible(), contextlib.ExitStack() as stack:
                stack.callback(printer.close)
                stack.enter_context(_dask_logs_to(out / 'dask.log'))
                try:
                    client = stack.enter_context(connect(args.scheduler, n_workers=args.workers,
                                                         timeout_s=args.timeout, tls=tls))
                except ScenarioError as err:
                    print(f'ERROR: {err}', file=sys.stderr)
                    return 2
                workers = len(client.scheduler_info().get('workers', {}))
                print(f'sweep: {workers} workers on {args.scheduler or "a LocalCluster"}', flush=True)
                result = run_sweep(plan, out, client, progress=printer)
        except ClusterLost as err:
            printer.close()
            print(f'ERROR: {err}', file=sys.stderr)
            return 3
        except KeyboardInterrupt:
            printer.close()
            rows, _ = finish(plan, out)
            ok = sum(1 for r in rows.values() if r.get('status') == 'ok')
            print(f'ERROR: interrupted; {ok} of {len(plan.runs)} runs are in {out / "runs.csv"} '
                  f'(summary of those in {out / "summary.csv"}); the same command again runs the other '
                  f'{len(plan.runs) - ok}', file=sys.stderr)
            return 130
    rows, summary = (result.rows, result.summary) if result is not None else finish(plan, out)
    if not args.no_plots:
        from auv_sil.analysis.plots import save_figure
        from auv_sil.sweeps.plots import sweep_figures
        for name, fig in sweep_figures(plan, summary):
            print(f'plot: {save_figure(fig, out / name)}')
    failed = sum(1 for r in rows.values() if r.get('status') != 'ok')
    if result is not None:
        rate = result.sim_s / result.wall_s if result.wall_s > 0 else float('nan')
        print(f'sweep: {result.ran} runs in {result.wall_s:.1f} s wall ({rate:.1f} simulated s per wall s), '
              f'{result.skipped} skipped; {failed} failed')
    else:
        print(f'sweep: nothing to run, all {len(plan.runs)} runs skipped')
    print(f'results: {out / "runs.csv"}, {out / "summary.csv"}')
    return 1 if failed else 0



def cmd_sweep_table(args: argparse.Namespace) -> int:
    """Print a sweep's summary as a table (exit 2, one line, if the folder has no summary)."""
    from auv_sil.sweeps.table import TableError, format_table, read_summary, table_rows

    try:
        keys, records = table_rows(read_summary(args.dir))
        if not records:
            raise TableError(f'{args.dir}: the summary has no controlled condition (only mode off); '
                             f'allowed: a sweep with a controlled mode')
    except TableError as err:
        print(f'ERROR: {err}', file=sys.stderr)
        return 2
    sys.stdout.write(format_table(keys, records, markdown=args.markdown))
    return 0
