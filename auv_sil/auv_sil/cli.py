"""Command line of the SIL bench: ``sil experiment | campaign | run | report | replay``.

Run it as ``tools/ros2run auv_sil sil <command> ...`` (or ``ros2 run auv_sil sil ...`` on a
full ROS 2 install, or ``python -m auv_sil.cli ...`` inside ``tools/with-env.sh``). Every
error in the input gets one line ``ERROR: ...`` and exit code 2; a failed run exits 1.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
from collections.abc import Sequence

from auv_sil.scenario import Disturbance, Scenario, ScenarioError

__all__ = ['main']


def _scenario_overrides(pairs: Sequence[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for pair in pairs:
        if '=' not in pair:
            raise ScenarioError(f'--set {pair!r} is not KEY=VALUE')
        key, value = pair.split('=', 1)
        out[key.strip()] = value.strip()
    return out


def _base_scenario(args: argparse.Namespace) -> Scenario:
    values: dict[str, object] = {}
    if getattr(args, 'scenario', None):
        import yaml  # local: only needed with a file
        path = pathlib.Path(args.scenario)
        try:
            loaded = yaml.safe_load(path.read_text())
        except OSError as err:
            raise ScenarioError(f'cannot read scenario file {path}: {err.strerror}') from err
        except yaml.YAMLError as err:
            raise ScenarioError(f'scenario file {path} is not valid YAML: {str(err).splitlines()[0]}') from err
        if not isinstance(loaded, dict):
            raise ScenarioError(f'scenario file {path} must hold a mapping of scenario fields')
        values.update(loaded.get('scenario', loaded))
    for name in ('duration_s', 'transient_s', 'seed'):
        if getattr(args, name, None) is not None:
            values[name] = getattr(args, name)
    values.update(_scenario_overrides(getattr(args, 'set', []) or []))
    return Scenario.from_mapping(values)


def _disturbances(text: str) -> list[Disturbance]:
    if text == 'both':
        return [Disturbance.FEEDFORWARD, Disturbance.NONE]
    return [Disturbance[text.upper()]]


def cmd_experiment(args: argparse.Namespace) -> int:
    """The paper's experiment in-process (no DDS)."""
    from auv_sil.experiment import paper_scenarios, run_experiment
    from auv_sil.results import format_tables, write_csv

    base = _base_scenario(args)
    dists = _disturbances(args.disturbance)
    scenarios = paper_scenarios(base, dists)
    out = pathlib.Path(args.out)

    def progress(i: int, n: int, row) -> None:
        s = row.scenario
        print(f'[{i:2d}/{n}] depth {s.depth_m:g} m  gamma {s.encounter_deg:g} deg  {s.mode.name.lower():10s} '
              f'{s.disturbance.name.lower():11s} {row.extra["us_per_step"]:.1f} us/step', flush=True)

    rows, wall = run_experiment(scenarios, jobs=args.jobs, progress=progress)
    for dist in dists:
        part = [r for r in rows if r.scenario.disturbance is dist]
        print(format_tables(part, title=f'\nIn-process experiment, disturbance = {dist.name.lower()}, '
                                        f'record {base.duration_s:g} s, statistics from {base.transient_s:g} s, '
                                        f'seed {base.seed}'))
    write_csv(out / 'results.csv', rows)
    steps = sum(r.scenario.n_steps for r in rows)
    cpu = sum(r.wall_s for r in rows)
    print(f'\n{len(rows)} runs, {steps} control steps in {wall:.1f} s wall '
          f'({1e6 * cpu / steps:.1f} us per step per worker); results: {out / "results.csv"}')
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='sil', description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest='command', required=True)

    def scenario_args(p: argparse.ArgumentParser) -> None:
        p.add_argument('--scenario', help='YAML file of scenario fields (see auv_sil/config/scenario.yaml)')
        p.add_argument('--duration', dest='duration_s', type=float, help='record length, s')
        p.add_argument('--transient', dest='transient_s', type=float, help='start of the statistics window, s')
        p.add_argument('--seed', type=int, help='sea realisation seed')
        p.add_argument('--set', action='append', metavar='KEY=VALUE', help='override any scenario field')

    p = sub.add_parser('experiment', help="the paper's 18-run experiment in-process, per disturbance mode")
    scenario_args(p)
    p.add_argument('--disturbance', choices=['both', 'feedforward', 'none'], default='both')
    p.add_argument('--jobs', type=int, default=None, help='worker processes (default: all cores)')
    p.add_argument('--out', default='results/experiment', help='output folder for results.csv')
    p.set_defaults(func=cmd_experiment)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ScenarioError as err:
        print(f'ERROR: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('ERROR: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
