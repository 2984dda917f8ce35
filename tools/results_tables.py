"""The paper's Tables II and III as Markdown, from a run of the current code (docs/explanation/results.md).

    tools/with-env.sh python tools/results_tables.py [--disturbance feedforward|none] [--jobs N]
                                                     [--set KEY=VALUE ...]

runs the paper's 18-run experiment in-process (``auv_sil.sweeps.experiment``: 2 depths x 3
encounter angles x OFF, ROLL_ONLY, INTEGRATED on the default scenario, 200 s records with
statistics from 50 s, ``--set`` on top) and prints the two tables in the layout of
results.md section 12: ours (the paper's) in each cell, variances in deg^2, efficiencies
in %, then the command line and the commit, so that the page says what produced it.
"""

from __future__ import annotations

import argparse
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _commit() -> str:
    try:
        out = subprocess.run(
            ['git', '-C', str(ROOT), 'describe', '--always', '--dirty'], capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        out = 'unknown'
    return out


def markdown_tables(rows) -> str:
    """Tables II and III of ``rows`` (ResultRows with efficiencies) beside the paper's."""
    from auv_sil.analysis.results import PAPER_TABLE_II, PAPER_TABLE_III

    by = {(r.scenario.encounter_deg, r.scenario.depth_m, r.scenario.mode.name): r for r in rows if r.stats}
    out = []
    for title, attr, eff, paper, ro_head in (
        ('Table II, roll:', 'roll_var_deg2', 'roll_efficiency_pct', PAPER_TABLE_II, 'eff ROLL_ONLY'),
        (
            "Table III, pitch (for ROLL_ONLY, the change of the pitch variance, in the efficiency's sign "
            'convention; the paper prints no percentage there, the one in brackets is from its variances):',
            'pitch_var_deg2',
            'pitch_efficiency_pct',
            PAPER_TABLE_III,
            'change ROLL_ONLY',
        ),
    ):
        out += [
            title,
            '',
            f'| gamma | h_B | var OFF | var ROLL_ONLY | {ro_head} | var INTEGRATED | eff INTEGRATED |',
            '|---|---|---|---|---|---|---|',
        ]
        for (g, d), p in paper.items():
            off, ro, it = (by.get((g, d, m)) for m in ('OFF', 'ROLL_ONLY', 'INTEGRATED'))
            if off is None or ro is None or it is None:
                continue
            if p[2] is None:  # Table III: the paper's roll-only change from its variances
                ro_eff = f'{getattr(ro, eff):+.2f} ({100.0 * (1.0 - p[1] / p[0]):+.1f})'
            else:
                ro_eff = f'{getattr(ro, eff):.2f} ({p[2]:.2f})'
            out.append(
                f'| {g:.0f} | {d:.0f} m | {getattr(off.stats, attr):.4g} ({p[0]:.2f}) | '
                f'{getattr(ro.stats, attr):.4g} ({p[1]:.2f}) | {ro_eff} | '
                f'{getattr(it.stats, attr):.4g} ({p[3]:.2f}) | {getattr(it, eff):.2f} ({p[4]:.2f}) |'
            )
        out.append('')
    return '\n'.join(out)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog='results_tables.py', description=__doc__.splitlines()[0])
    parser.add_argument('--disturbance', choices=['feedforward', 'none'], default='feedforward')
    parser.add_argument('--jobs', type=int, default=None, help='worker processes (default: every core)')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE', help='scenario field on top')
    args = parser.parse_args(argv)

    from auv_sil.errors import USER_ERRORS
    from auv_sil.sim.scenario import Disturbance, Scenario
    from auv_sil.sweeps.experiment import paper_scenarios, run_experiment

    try:
        fields = dict(pair.split('=', 1) for pair in args.set)
        base = Scenario.from_mapping(fields)
        rows, wall = run_experiment(paper_scenarios(base, [Disturbance[args.disturbance.upper()]]), jobs=args.jobs)
    except (USER_ERRORS, ValueError) as err:
        print(f'ERROR: {err}', file=sys.stderr)
        return 2
    command = ' '.join(
        ['tools/with-env.sh python tools/results_tables.py', *(argv if argv is not None else sys.argv[1:])]
    )
    print(markdown_tables(rows))
    print(f'Produced by `{command.strip()}` on commit {_commit()} ({len(rows)} runs in {wall:.1f} s).')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
