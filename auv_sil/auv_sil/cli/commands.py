"""Command line of the SIL bench: ``sil experiment | campaign | run | params | presets | report | replay | play | sweep | score | leaderboard``.

Run it as ``tools/ros2run auv_sil sil <command> ...`` (or ``ros2 run auv_sil sil ...`` on a
full ROS 2 install, or ``python -m auv_sil.cli ...`` inside ``tools/with-env.sh``). Every
error in the input gets one line ``ERROR: ...`` and exit code 2; a failed run exits 1.
:func:`main` is the one place that turns an :class:`auv_sil.errors.SilError` into that line.
"""
from __future__ import annotations

import argparse
import contextlib
import math
import pathlib
import sys
from collections.abc import Sequence

from auv_sil.errors import USER_ERRORS, yaml_error_text
from auv_sil.sim.scenario import Disturbance, Scenario, ScenarioError, core_params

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
            raise ScenarioError(f'scenario file {path} is not valid YAML: {yaml_error_text(err)}') from err
        if not isinstance(loaded, dict):
            raise ScenarioError(f'scenario file {path} must hold a mapping of scenario fields')
        values.update(loaded.get('scenario', loaded))
    if getattr(args, 'preset', None) is not None:
        values['preset'] = args.preset
    for name in ('duration_s', 'transient_s', 'seed'):
        if getattr(args, name, None) is not None:
            values[name] = getattr(args, name)
    values.update(_scenario_overrides(getattr(args, 'set', []) or []))
    return Scenario.from_mapping(values)


def cmd_params(args: argparse.Namespace) -> int:
    """The node parameter file of a scenario, for a graph started by hand."""
    from auv_sil.graph.node_config import scenario_parameter_file

    base = _base_scenario(args)
    out = pathlib.Path(args.out)
    if out.exists() and not args.force:
        raise ScenarioError(f'{out} exists; allowed: a new file, or --force to overwrite it')
    scenario_parameter_file(base.to_mapping(), out)
    print(f'wrote {out}: node parameters of {base.label} (preset {base.preset}); start each node with '
          f'--ros-args --params-file {out}')
    return 0


def _float_list(option: str, text: str) -> list[float]:
    try:
        values = [float(v) for v in text.split(',') if v.strip()]
    except ValueError:
        values = []
    if not values:
        raise ScenarioError(f'{option} {text!r}: allowed a comma-separated list of numbers, e.g. 1.832,0.5')
    return values


def cmd_authority(args: argparse.Namespace) -> int:
    """The fin-authority bound against the moments the fins must cancel (OFF runs)."""
    from auv_sil.analysis.authority import authority_rows, format_authority

    base = _base_scenario(args)
    speeds = _float_list('--speeds', args.speeds) if args.speeds else [base.speed]
    depths = _float_list('--depths', args.depths)
    encounters = _float_list('--encounters', args.encounters)
    for u in speeds:  # every condition is checked before anything runs
        for h in depths:
            for g in encounters:
                base.replace(speed=u, depth_m=h, encounter_deg=g)
    n = len(speeds) * len(depths) * len(encounters)
    print(f'authority: {n} OFF runs of {base.duration_s:g} s (one per speed, depth and encounter angle) ...',
          flush=True)

    def progress(i: int, row) -> None:
        print(f'authority: [{i}/{n}] U0 {row.speed:g} m/s, depth {row.depth_m:g} m, gamma {row.encounter_deg:g} deg '
              f'done', flush=True)

    rows = authority_rows(base, depths=depths, encounters=encounters, speeds=speeds, progress=progress)
    table = format_authority(rows)
    print(f'Fin authority (steady lift within +-{math.degrees(core_params(base).plant.actuator.angle_max):g} deg) '
          f'against the roll and pitch moments to cancel, N m; OFF runs of {base.duration_s:g} s, statistics '
          f'from {base.statistics_from_s:g} s, H13 {base.H13:g} m, seed {base.seed}\n')
    print(table)
    if args.out:
        out = pathlib.Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(table + '\n')
        print(f'\nwritten: {out}')
    return 0


def cmd_presets(args: argparse.Namespace) -> int:
    """List the presets and what each sets."""
    from auv_sil.sim.presets import available, load

    for name in available():
        preset = load(name)
        fields = ', '.join(f'{k}={v}' for k, v in preset.overlay.items()) or '(the defaults)'
        print(f'{name}: {preset.description}\n    {fields}')
    return 0


def cmd_laws(args: argparse.Namespace) -> int:
    """List the registered control laws (built-in and installed plug-ins) and their parameters."""
    from auv_controller import registry

    from auv_sil.errors import LawError

    names = registry.names() if not args.name else [args.name]
    for name in names:
        try:
            print(registry.describe(name))
        except registry.LawNotFoundError as err:
            raise LawError(str(err)) from err
    return 0


def _disturbances(text: str | None, base: Scenario | None = None) -> list[Disturbance]:
    """The disturbance modes to run: ``--disturbance``; unset, the one a preset (or --set)
    fixes (the realistic vehicle has no wave knowledge), else both."""
    if text is None:
        from auv_sil.sim.presets import load as load_preset

        fixed = base is not None and 'disturbance' in load_preset(base.preset).overlay
        text = base.disturbance.name.lower() if fixed else 'both'
    if text == 'both':
        return [Disturbance.FEEDFORWARD, Disturbance.NONE]
    return [Disturbance[text.upper()]]


def cmd_experiment(args: argparse.Namespace) -> int:
    """The paper's experiment in-process (no DDS)."""
    from auv_sil.sweeps.experiment import paper_scenarios, run_experiment
    from auv_sil.analysis.results import format_tables, write_csv

    base = _base_scenario(args)
    dists = _disturbances(args.disturbance, base)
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
                                        f'record {base.duration_s:g} s, statistics from {base.statistics_from_s:g} s, '
                                        f'seed {base.seed}, model terms {base.model_terms.name.lower()}, '
                                        f'depth reference {base.depth_reference.name.lower()}'))
    write_csv(out / 'results.csv', rows)
    steps = sum(r.scenario.n_steps for r in rows)
    cpu = sum(r.wall_s for r in rows)
    print(f'\n{len(rows)} runs, {steps} control steps in {wall:.1f} s wall '
          f'({1e6 * cpu / steps:.1f} us per step per worker); results: {out / "results.csv"}')
    return 0


def _graph_options(args: argparse.Namespace):
    from auv_sil.graph.runner import GraphOptions
    from auv_recorder.live import LiveError, check_live_options
    from auv_sil.graph.runner import RunFailed

    live = {}
    if getattr(args, 'live', False):
        try:  # --live-port 0 would mean "off" to the runner: refuse it here
            check_live_options(args.live_port, args.live_decimate)
        except LiveError as err:
            raise RunFailed(str(err)) from err
        live = {'live_port': args.live_port, 'live_host': args.live_host, 'live_decimate': args.live_decimate}
    return GraphOptions(domain_id=args.domain_id, network=args.network,
                        lockstep_timeout_s=args.lockstep_timeout, on_timeout=args.on_timeout,
                        layout=args.layout, intra_process=not args.no_intra_process,
                        controller=getattr(args, 'controller', 'bench'), **live)


def _print_progress(prefix: str):
    last = [0.0]

    def progress(sim: float, wall: float, rtf: float) -> None:
        import time as _t
        now = _t.monotonic()
        if now - last[0] >= 1.0:
            last[0] = now
            print(f'{prefix} sim {sim:7.2f} s  wall {wall:7.2f} s  RTF {rtf:5.2f}', flush=True)
    return progress


def run_summary_line(run) -> str:
    """The last line of ``sil run`` and ``sil replay``: the RTF is the lockstep's (simulated
    time over the wall time of the stepping alone); the whole wall time, start-up and
    shut-down included, is said apart (issue 24: one line gave the one with the RTF of the other)."""
    return (f'{run.status}: {run.sim_s:.2f} s simulated in {run.lockstep_wall_s:.2f} s of lockstep '
            f'(RTF {run.rtf:.2f}); {run.wall_s:.1f} s wall with start-up and shut-down; bag {run.bag}'
            + (f'; {run.reason}' if run.reason else ''))


def _run_outputs(out: pathlib.Path, name: str) -> list[pathlib.Path]:
    """What a run named ``name`` writes in ``out``: its bag, its side folder, its CSV row."""
    return [out / name, out / f'{name}.run', out / f'{name}.csv']


def _claim_run_name(out: pathlib.Path, name: str, *, force: bool) -> None:
    """Refuse a run name already used in ``out`` (one line naming a free one), or, with
    ``force``, remove that run's bag, side folder and CSV first."""
    import shutil

    from auv_sil.graph.runner import RunFailed

    existing = [p for p in _run_outputs(out, name) if p.exists() or p.is_symlink()]
    if not existing:
        return
    if force:
        for path in existing:
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            else:
                path.unlink()
        return
    k = 2
    while any(p.exists() for p in _run_outputs(out, f'{name}_{k}')):
        k += 1
    raise RunFailed(f'{existing[0]} already exists; a recorded run is never overwritten: --name {name}_{k} is '
                    f'free, or --force replaces that run (its bag, logs and CSV)')


def cmd_run(args: argparse.Namespace) -> int:
    """One scenario through the node graph."""
    from auv_sil.analysis.results import write_csv
    from auv_sil.graph.campaign import graph_row
    from auv_sil.graph.runner import run_graph

    s = _base_scenario(args)
    out = pathlib.Path(args.out)
    bag = out / (args.name or s.label)
    options = _graph_options(args)
    _claim_run_name(out, bag.name, force=args.force)
    if options.live_port:
        print(f'live view: ws://{options.live_host}:{options.live_port} (Foxglove: Open connection, '
              f'Foxglove WebSocket; layout auv_sil/layouts/auv_stabilisation.json)', flush=True)
    try:
        run = run_graph(s, bag, options, progress=_print_progress('run 1/1'))
    except KeyboardInterrupt:
        where = (f'the partial bag is {bag} (closed at the stop; `sil report {bag}` reads it)' if bag.exists()
                 else 'no bag was written (stopped before the recorder started)')
        print(f'ERROR: interrupted; {where}; the nodes\' logs are in {bag.with_name(bag.name + ".run")}',
              file=sys.stderr)
        return 130
    row = graph_row(run)
    write_csv(out / f'{bag.name}.csv', [row])
    if row.stats is not None:
        st = row.stats
        print(f'roll var {st.roll_var_deg2:.6g} deg^2 (std {st.roll_std_deg:.4g} deg), pitch var '
              f'{st.pitch_var_deg2:.6g} deg^2 (std {st.pitch_std_deg:.4g} deg) over t >= {s.statistics_from_s:g} s')
    print(run_summary_line(run))
    return 0 if run.status == 'ok' else 1


@contextlib.contextmanager
def _interrupt_on_signals():
    """SIGINT and SIGTERM raise KeyboardInterrupt while a campaign runs. Set explicitly: a
    process started in the background inherits SIGINT ignored, and Python then installs no
    handler of its own (``run_graph`` does the same for the run it supervises)."""
    import signal

    def on_signal(*_a) -> None:
        raise KeyboardInterrupt
    old = {sig: signal.signal(sig, on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)


def cmd_campaign(args: argparse.Namespace) -> int:
    """The paper's 18 runs through the node graph, one bag each, tables from the bags."""
    from auv_sil.sweeps.experiment import paper_scenarios
    from auv_sil.analysis.results import format_tables, rows_with_efficiency, write_csv
    from auv_sil.graph.campaign import engine_check, graph_row, run_parallel
    from auv_sil.graph.runner import RunFailed, run_graph

    base = _base_scenario(args)
    # unset: the scenario's own (the paper: feedforward; the realistic preset: none)
    dists = _disturbances(args.disturbance or base.disturbance.name.lower(), base)
    scenarios = paper_scenarios(base, dists)
    out = pathlib.Path(args.out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise RunFailed(f'{out} already exists and is not an empty folder; a campaign never overwrites a run '
                        f'(choose another --out)')
    jobs = args.jobs
    if isinstance(jobs, bool) or not 1 <= jobs <= 16:
        raise RunFailed(f'--jobs {jobs} is out of range; allowed: 1 .. 16 runs at a time')
    options = _graph_options(args)
    done: dict[int, object] = {}  # scenario index -> ResultRow
    import time as _t
    t0 = _t.monotonic()

    def prefix(i: int, s) -> str:
        return f'run {i:2d}/{len(scenarios)} {s.label}'

    def start_run(i: int, s, stop=None):
        return run_graph(s, out / s.label, options, progress=_print_progress(prefix(i, s)), stop=stop)

    def finished(i: int, s, run) -> None:
        done[i] = graph_row(run)
        print(f'{prefix(i, s)} {run.status}: {run.sim_s:.1f} s sim in {run.lockstep_wall_s:.1f} s of lockstep, '
              f'RTF {run.rtf:.2f} ({run.wall_s:.1f} s wall with start-up)'
              + (f' ({run.reason})' if run.reason else ''), flush=True)
        part = [done[k] for k in sorted(done)]
        rows_with_efficiency(part)
        write_csv(out / 'results.csv', part)

    with _interrupt_on_signals():
        if jobs == 1:
            for i, s in enumerate(scenarios, 1):
                finished(i, s, start_run(i, s))
        else:
            run_parallel(scenarios, start_run, jobs, finished)
    rows = [done[k] for k in sorted(done)]
    rows = rows_with_efficiency(rows)
    for dist in dists:
        part = [r for r in rows if r.scenario.disturbance is dist]
        print(format_tables(part, title=f'\nNode-graph campaign (from the bags), disturbance = {dist.name.lower()}, '
                                        f'record {base.duration_s:g} s, statistics from {base.statistics_from_s:g} s, '
                                        f'seed {base.seed}'))
    write_csv(out / 'results.csv', rows)
    failed = [r for r in rows if r.status != 'ok']
    print(f'\n{len(rows)} runs ({len(failed)} failed) in {_t.monotonic() - t0:.1f} s; results: {out / "results.csv"}',
          flush=True)
    equal = True
    if args.check_engine and not failed:
        with _interrupt_on_signals():
            print(f'\nengine check: the in-process experiment of the same {len(scenarios)} scenarios '
                  f'(sil experiment), {jobs} worker(s) ...', flush=True)
            check = engine_check(rows, scenarios, jobs)
            print(check.summary, flush=True)
            for line in check.problems[:10]:
                print(f'  {line}', flush=True)
            equal = check.equal
    return 1 if failed or not equal else 0


# ---------------------------------------------------------------------- report, replay, play (issue 5)
def cmd_report(args: argparse.Namespace) -> int:
    """Statistics, efficiencies and Tables II/III with 95 % CIs of recorded bags; plots beside them."""
    from auv_sil.analysis.plots import PLOT_TOPICS, report_plots
    from auv_sil.analysis.report import build_report, format_runs, format_tables_ci, write_report_csv

    rep = build_report(args.paths, transient_s=args.transient_s,
                       optional_topics=() if args.no_plots else PLOT_TOPICS)
    if rep.runs:
        print(format_runs(rep))
        tables = format_tables_ci(rep)
        if tables:
            print(tables)
        if args.csv:
            write_report_csv(pathlib.Path(args.csv), rep)
            print(f'\nreport CSV: {args.csv}')
        if not args.no_plots:
            plots, notes = report_plots(rep, args.plot_dir)
            for note in notes:
                print(f'note: {note}')
            print(f'\n{len(plots)} plots: ' + ', '.join(str(p.path) for p in plots))
    sys.stdout.flush()
    for line in rep.errors:
        print(f'ERROR: {line}', file=sys.stderr)
    for r in rep.truncated:
        print(f'ERROR: {r.bag}: bag is truncated (not closed by the recorder, {r.lost_bytes} B lost at the cut); '
              f'the report covers t = 0 .. {r.t_end:.3f} s of it', file=sys.stderr)
    return 0 if rep.ok and rep.runs else 2


def cmd_replay(args: argparse.Namespace) -> int:
    """A recorded bag's sea against the (changed) controller, through the node graph, to a new bag."""
    from auv_sil.graph.replay import parse_node_params, run_replay
    from auv_sil.analysis.provenance import bag_root
    from auv_sil.analysis.results import write_csv
    from auv_sil.graph.campaign import graph_row
    from auv_sil.graph.runner import RunFailed

    out = pathlib.Path(args.out)
    name = args.name or f'{bag_root(pathlib.Path(args.bag)).name}_replay'
    if (out / f'{name}.csv').exists():
        raise RunFailed(f'{out / (name + ".csv")} already exists; a recorded run is never overwritten '
                        f'(choose another --out or --name)')
    res = run_replay(args.bag, out / name, overrides=_scenario_overrides(args.set or []),
                     node_params=parse_node_params(args.param or []), options=_graph_options(args),
                     progress=_print_progress('replay'))
    run = res.run
    row = graph_row(run)
    row.extra['replay_of'] = str(res.source)
    write_csv(out / f'{name}.csv', [row])
    if row.stats is not None:
        st = row.stats
        print(f'roll var {st.roll_var_deg2:.6g} deg^2 (std {st.roll_std_deg:.4g} deg), pitch var '
              f'{st.pitch_var_deg2:.6g} deg^2 (std {st.pitch_std_deg:.4g} deg) '
              f'over t >= {res.scenario.statistics_from_s:g} s')
    w = res.wrench
    identical = w is not None and w.n_common == w.n_b and w.n_equal == w.n_common and w.n_b > 0
    if w is not None:
        print(f'/waves/wrench: {w.n_equal} of {w.n_b} replayed payloads identical to the recorded ones'
              + ('' if w.first_difference_s is None else f'; first difference at t = {w.first_difference_s:.3f} s'))
    print(run_summary_line(run))
    if run.status != 'ok':
        print(f'ERROR: replay failed: {run.reason}', file=sys.stderr)
        return 1
    if not identical:
        print('ERROR: the replayed wave loads differ from the recorded ones', file=sys.stderr)
        return 1
    return 0


def cmd_play(args: argparse.Namespace) -> int:
    """Play a bag onto live topics (this shell's ROS domain), paced by log time at --rate."""
    if args.live:
        return _play_live(args)
    from auv_sil.graph.replay import play

    res = play(args.bag, rate=args.rate, topics=args.topics, delay_s=args.delay,
               wait_subscribers=args.wait_subscribers, wait_timeout_s=args.wait_timeout)
    print(f'played {res.messages} messages on {len(res.topics)} topics, {res.bag_span_s:.3f} s of the bag in '
          f'{res.wall_s:.2f} s wall (rate {args.rate:g})')
    for note in res.notes:
        print(f'note: {note}')
    return 0


def _live_args(p: argparse.ArgumentParser, when: str) -> None:
    """--live, --live-port, --live-host, --live-decimate (auv_recorder.live)."""
    p.add_argument('--live', action='store_true',
                   help=f'serve every topic to Foxglove on ws://127.0.0.1:PORT {when} (auv_recorder.live)')
    p.add_argument('--live-port', type=int, default=8765, metavar='PORT', help='live view port (default 8765)')
    p.add_argument('--live-host', default='127.0.0.1',
                   help='address the live view listens on (default 127.0.0.1, this machine only)')
    p.add_argument('--live-decimate', type=int, default=1, metavar='N',
                   help='live view: every N-th message of each topic (default 1: all; a bag keeps all)')


def _play_live(args: argparse.Namespace) -> int:
    """``sil play BAG --live``: the bag through the live view's server, paced at --rate."""
    from auv_recorder.live import LiveServer, check_live_options
    from auv_sil.graph.replay import serve_bag

    from auv_bag import BagReader

    try:
        check_live_options(args.live_port, args.live_decimate)
        BagReader(args.bag)  # a missing or unreadable bag: one line before a server starts
        with LiveServer(host=args.live_host, port=args.live_port, decimate=args.live_decimate,
                        name='auv_sil play') as server:
            print(f'live view: {server.url} (Foxglove: Open connection, Foxglove WebSocket)', flush=True)
            res = serve_bag(args.bag, server, rate=args.rate, topics=args.topics, delay_s=args.delay,
                            wait_subscribers=args.wait_subscribers, wait_timeout_s=args.wait_timeout)
    except USER_ERRORS as err:  # LiveError is a RecorderError; a bad bag a BagError
        print(f'ERROR: {err}', file=sys.stderr)
        return 2
    print(f'served {res.messages} messages on {len(res.sent)} topics, {res.bag_span_s:.3f} s of the bag in '
          f'{res.wall_s:.2f} s wall (rate {args.rate:g}); sent to subscribers: {sum(res.sent.values())}')
    return 0


def _add_bag_commands(sub, scenario_args, graph_args) -> None:
    """The report, replay and play subcommands."""
    p = sub.add_parser('report', help='statistics, efficiency and Tables II/III with 95 %% CIs of recorded bags')
    p.add_argument('paths', nargs='+', metavar='BAG|FOLDER', help='bag directories, .mcap files or campaign folders')
    p.add_argument('--transient', dest='transient_s', type=float, default=None,
                   help='start of the statistics window, s (default: the run\'s, from its results CSV)')
    p.add_argument('--csv', default=None, help='also write one row per run to this CSV file')
    p.add_argument('--no-plots', action='store_true', help='no PNG plots')
    p.add_argument('--plot-dir', default=None, help='folder for the PNGs (default: beside the bags)')
    p.set_defaults(func=cmd_report)

    p = sub.add_parser('replay', help="a bag's recorded sea against the (changed) controller, to a new bag")
    p.add_argument('bag', help='the recorded bag')
    p.add_argument('--set', action='append', metavar='KEY=VALUE',
                   help='change a scenario field (not the sea: H13, T1, n_components, seed, encounter_deg, '
                        'moment_arms, depth_reference)')
    p.add_argument('--param', action='append', metavar='ROLE.NAME=VALUE',
                   help='extra ROS parameter of a node, e.g. controller.gains.k1=2.0')
    p.add_argument('--out', default='bags', help='folder that receives the new bag')
    p.add_argument('--name', help='new bag folder name (default: <bag>_replay)')
    graph_args(p)
    p.set_defaults(func=cmd_replay)

    p = sub.add_parser('play', help='play a bag onto live topics at a chosen rate (for other tools)')
    p.add_argument('bag', help='the bag to play')
    p.add_argument('--rate', type=float, default=1.0, help='playback speed, x real time of the log times')
    p.add_argument('--topics', nargs='+', default=None, help='topics to play (default: all)')
    p.add_argument('--delay', type=float, default=0.0, help='wait this long before the first message, s')
    p.add_argument('--wait-subscribers', type=int, default=0, metavar='N',
                   help='before playing, wait until every topic has N subscribers')
    p.add_argument('--wait-timeout', type=float, default=10.0, help='deadline of --wait-subscribers, s')
    _live_args(p, 'instead of onto ROS topics (--wait-subscribers then counts live subscriptions)')
    p.set_defaults(func=cmd_play)


def build_parser() -> argparse.ArgumentParser:
    from auv_sil.graph.campaign import ENGINE_CHECK_EFF_ATOL, ENGINE_CHECK_RTOL

    parser = argparse.ArgumentParser(prog='sil', description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest='command', required=True)

    def scenario_args(p: argparse.ArgumentParser) -> None:
        p.add_argument('--preset', default=None,
                       help='named scenario overlay applied first (auv_sil/config/presets/; default paper); '
                            '--scenario, --duration, --set ... go on top')
        p.add_argument('--scenario', help='YAML file of scenario fields (see auv_sil/config/scenario.yaml)')
        p.add_argument('--duration', dest='duration_s', type=float, help='record length, s')
        p.add_argument('--transient', dest='transient_s', type=float, help='start of the statistics window, s')
        p.add_argument('--seed', type=int, help='sea realisation seed')
        p.add_argument('--set', action='append', metavar='KEY=VALUE',
                       help='override any scenario field (auv_sil/config/scenario.yaml lists them), e.g. '
                            'model_terms=measured (full, paper, measured) or depth_reference=actual '
                            '(nominal, actual)')

    p = sub.add_parser('experiment', help="the paper's 18-run experiment in-process, per disturbance mode")
    scenario_args(p)
    p.add_argument('--disturbance', choices=['both', 'feedforward', 'none'], default=None,
                   help="wave feedforward modes to run (default: the preset's if it sets one, else both)")
    p.add_argument('--jobs', type=int, default=None, help='worker processes (default: all cores)')
    p.add_argument('--out', default='results/experiment', help='output folder for results.csv')
    p.set_defaults(func=cmd_experiment)

    def graph_args(p: argparse.ArgumentParser) -> None:
        p.add_argument('--domain-id', type=int, default=None, help='ROS domain (default: claim a free one)')
        p.add_argument('--network', action='store_true',
                       help='discover peers on the subnet instead of localhost only (deliberate opt-in)')
        p.add_argument('--lockstep-timeout', type=float, default=5.0, help='plant wait for an input, s')
        p.add_argument('--on-timeout', choices=['stop', 'hold'], default='stop')
        p.add_argument('--layout', choices=['processes', 'composed'], default='composed',
                       help='composed (default): the nodes in one process (auv_sil graph_container), the same '
                            'nodes, topics and bag, about 3 times faster: RTF 5.2 against 1.75 on a 2-core '
                            'machine, and processes fell to RTF 0.5-0.75 on a loaded one, so a first run '
                            'finishes soon; processes: each node its own process, as ros2 run starts them on a '
                            "vehicle (choose it to test the deployment's layout)")
        p.add_argument('--no-intra-process', action='store_true',
                       help='composed layout: send the messages between its nodes through DDS too (default: '
                            'handed over inside the process, as rclcpp intra-process comms; the same bag)')

    p = sub.add_parser('run', help='one scenario through the node graph, recorded to a bag')
    scenario_args(p)
    graph_args(p)
    p.add_argument('--controller', choices=['bench', 'external'], default='bench',
                   help="bench: the bench's controller node runs the scenario's law (default); external: no bench "
                        "controller: the lockstep waits for your own node on the same ROS domain (give --domain-id) "
                        "that reads /auv/imu and /auv/fins/state and publishes /auv/fins/cmd (docs/reference/graph.md)")
    p.add_argument('--out', default='bags', help='folder that receives the bag')
    p.add_argument('--name', help='bag folder name (default: the scenario label)')
    p.add_argument('--force', action='store_true',
                   help='replace a run of the same name in --out (its bag, logs and CSV); without it such a '
                        'run is refused and a free --name is offered')
    _live_args(p, 'while the run goes')
    p.set_defaults(func=cmd_run)

    p = sub.add_parser('campaign', help="the paper's 18 runs through the node graph, one bag each")
    scenario_args(p)
    graph_args(p)
    p.add_argument('--disturbance', choices=['both', 'feedforward', 'none'], default=None,
                   help="wave feedforward modes to run (default: the scenario's: feedforward in the paper "
                        "preset, none in the realistic one)")
    p.add_argument('--out', default=None, help='campaign folder (default: bags/campaign-<time>)')
    p.add_argument('--jobs', type=int, default=1,
                   help='runs at a time (default 1); with --layout composed, 2 on a 2-core machine give about '
                        '1.6 times the runs per hour (each run is one single-threaded process)')
    p.add_argument('--check-engine', action='store_true',
                   help='afterwards, run the same scenarios in-process (sil experiment, --jobs workers) and '
                        f'check that the tables equal the ones from the bags (variances to {ENGINE_CHECK_RTOL:g} '
                        f'relative, efficiencies to {ENGINE_CHECK_EFF_ATOL:g} points); exit 1 if not')
    p.set_defaults(func=cmd_campaign)
    p = sub.add_parser('params', help='write the node parameter file of a scenario (a graph started by hand)')
    scenario_args(p)
    p.add_argument('--out', default='graph.yaml', help='the parameter file to write (default graph.yaml)')
    p.add_argument('--force', action='store_true', help='overwrite an existing file')
    p.set_defaults(func=cmd_params)

    p = sub.add_parser('authority', help='the fin-authority bound against the wave and coupling moments (OFF runs)')
    scenario_args(p)
    p.add_argument('--speeds', default=None, help='surge speeds, m/s, comma-separated (default: the scenario\'s)')
    p.add_argument('--depths', default='5,10', help='depths, m, comma-separated (default 5,10)')
    p.add_argument('--encounters', default='45,90,135', help='encounter angles, deg (default 45,90,135)')
    p.add_argument('--out', default=None, help='also write the Markdown table to this file')
    p.set_defaults(func=cmd_authority)

    p = sub.add_parser('presets', help='list the presets (named scenario overlays)')
    p.set_defaults(func=cmd_presets)
    p = sub.add_parser('laws', help='list the control laws (built-in and installed plug-ins) with their law_params')
    p.add_argument('name', nargs='?', default=None, help='one law only')
    p.set_defaults(func=cmd_laws)
    _add_bag_commands(sub, scenario_args, graph_args)
    from auv_sil.cli.sweep import add_parser as add_sweep_parser
    add_sweep_parser(sub)
    from auv_sil.cli.score import add_parser as add_score_parser
    add_score_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, 'out', '') is None and args.command == 'campaign':
        import time as _t
        args.out = f'bags/campaign-{_t.strftime("%Y%m%d-%H%M%S")}'
    try:
        return args.func(args)
    except USER_ERRORS as err:  # bad input of any command: scenario, options, bags, report, replay
        print(f'ERROR: {err}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('ERROR: interrupted', file=sys.stderr)
        return 130


if __name__ == '__main__':
    sys.exit(main())
