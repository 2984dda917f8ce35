"""``sil score LAW [--preset P] [--seeds N] [--out DIR]``: a law's scorecard against the
preview and causal bounds (:mod:`auv_sil.sweeps.score`), on the sweep's Dask machinery; and
``sil leaderboard DIR...``: several scores' ``score.csv`` as one Markdown table.

Bad input gets one line ``ERROR: ...`` and exit code 2. A rerun on the same ``--out`` resumes
(the runs in ``runs.csv`` and the cached bounds are not run again).
"""
from __future__ import annotations

import argparse
import contextlib
import pathlib
import sys

__all__ = ['add_parser', 'cmd_score', 'cmd_leaderboard']


def add_parser(sub) -> None:
    """Add ``score`` and ``leaderboard`` to the ``sil`` parser's subparsers."""
    p = sub.add_parser('score', help="a law's scorecard: efficiency with 95 %% CI, the gap to the preview and "
                                     'causal bounds, fin wear, mean attitude, worst seed, per condition')
    p.add_argument('law', help='a registered law (sil laws), or off for the OFF baseline')
    p.add_argument('--preset', default='realistic', help='scenario preset (default realistic)')
    p.add_argument('--seeds', type=int, default=10, help='sea seeds 1..N per condition (default 10)')
    p.add_argument('--out', default=None, help='results folder (default results/score-LAW-PRESET)')
    p.add_argument('--duration', type=float, default=200.0, help='record length (s, default 200)')
    p.add_argument('--transient', type=float, default=50.0, help='statistics from (s, default 50)')
    p.add_argument('--conditions', default=None, metavar='D:G,D:G',
                   help='depth_m:encounter_deg pairs (default the paper\'s six: 5 and 10 m x 45, 90, 135 deg)')
    p.add_argument('--bounds', default='preview,causal', help='bounds to compute: preview,causal (default), or none')
    p.add_argument('--bound-seeds', type=int, default=None, help='compute the bounds on the first N seeds only')
    p.add_argument('--bounds-dir', default=None, help='bounds cache folder (default OUT/bounds; law-independent, '
                                                      'so scores may share one)')
    p.add_argument('--no-roll-only', action='store_true', help='no roll-only runs')
    p.add_argument('--set', action='append', default=[], metavar='law_params.NAME=VALUE', help='a law parameter')
    p.add_argument('--scheduler', default=None, metavar='tcp://HOST:PORT', help='an existing Dask scheduler')
    p.add_argument('--workers', type=int, default=None, help='LocalCluster worker processes (default one per core)')
    p.add_argument('--no-plots', action='store_true', help='no score.png')
    p.set_defaults(func=cmd_score)
    b = sub.add_parser('leaderboard', help="several scores' score.csv as one Markdown table")
    b.add_argument('dirs', nargs='+', help='score folders (sil score --out DIR), DIR=LABEL to name the rows')
    b.set_defaults(func=cmd_leaderboard)


def _setup(args: argparse.Namespace):
    from auv_controller.registry import check_name
    from auv_sil.sweeps.score import PAPER_CONDITIONS, ScoreSetup

    if args.law != 'off':
        check_name(args.law)
    if args.seeds < 1:
        raise ValueError(f'--seeds = {args.seeds}: allowed >= 1')
    conds = PAPER_CONDITIONS
    if args.conditions:
        try:
            conds = tuple((float(d), float(g)) for d, g in (c.split(':') for c in args.conditions.split(',')))
        except ValueError as err:
            raise ValueError(f'--conditions = {args.conditions!r}: allowed D:G,D:G (depth m, encounter deg)') from err
    kinds = () if args.bounds == 'none' else tuple(k for k in args.bounds.split(',') if k)
    bad = [k for k in kinds if k not in ('preview', 'causal')]
    if bad:
        raise ValueError(f'--bounds = {args.bounds!r}: allowed preview, causal, preview,causal or none')
    lp = {}
    for item in args.set:
        key, sep, value = item.partition('=')
        if not sep or not key.startswith('law_params.'):
            raise ValueError(f'--set {item!r}: allowed law_params.NAME=VALUE')
        lp[key[len('law_params.'):]] = value
    return ScoreSetup(law=args.law, preset=args.preset, seeds=args.seeds, duration_s=args.duration,
                      transient_s=args.transient, conditions=conds, roll_only=not args.no_roll_only, bounds=kinds,
                      law_params=lp or None, bound_seeds=args.bound_seeds)


def cmd_score(args: argparse.Namespace) -> int:
    from auv_sil.cli.sweep import _interruptible, _Printer
    from auv_sil.sweeps.score import run_score, score_plan
    from auv_sil.sweeps.sweep import connect

    try:
        setup = _setup(args)
        score_plan(setup)  # checks every scenario before anything runs
    except Exception as err:  # noqa: BLE001 - one line for any bad input
        print(f'ERROR: {" ".join(str(err).split())}', file=sys.stderr)
        return 2
    out = pathlib.Path(args.out or f'results/score-{args.law}-{args.preset}')
    printer = _Printer()
    try:
        with _interruptible(), contextlib.ExitStack() as stack:
            stack.callback(printer.close)
            client = stack.enter_context(connect(args.scheduler, n_workers=args.workers))
            records = run_score(setup, out, client, bounds_dir=args.bounds_dir, progress=printer,
                                plot=not args.no_plots)
    except KeyboardInterrupt:
        print(f'ERROR: interrupted; the finished runs are in {out / "runs.csv"}; the same command resumes',
              file=sys.stderr)
        return 130
    from auv_sil.sweeps.score import markdown

    sys.stdout.write(markdown(records))
    print(f'results: {out / "score.csv"}, {out / "score.md"}' + ('' if args.no_plots else f', {out / "score.png"}'))
    return 0


def cmd_leaderboard(args: argparse.Namespace) -> int:
    from auv_sil.sweeps.score import leaderboard

    try:
        sys.stdout.write(leaderboard(args.dirs))
    except (OSError, KeyError) as err:
        print(f'ERROR: {err}', file=sys.stderr)
        return 2
    return 0
