"""The paper's experiment through the node graph (``sil campaign``): one graph run per
scenario, N at a time, each run's statistics from its bag, and the comparison of the tables
with the in-process experiment's (``--check-engine``). The library never prints; the CLI
(:mod:`auv_sil.cli.commands`) does."""
from __future__ import annotations

import math
import typing
from dataclasses import dataclass

from auv_bag.errors import BagError
from auv_bag.series import read_attitude
from auv_sil.analysis.results import ResultRow
from auv_sil.errors import SilError
from auv_sil.sim.stats import run_stats

if typing.TYPE_CHECKING:
    from auv_sil.graph.runner import GraphRun

__all__ = ['graph_row', 'run_parallel', 'EngineCheck', 'engine_check', 'ENGINE_CHECK_RTOL', 'ENGINE_CHECK_EFF_ATOL']


def graph_row(run: GraphRun) -> ResultRow:
    """A ResultRow for a graph run, with statistics computed from its bag.

    The statistics take the samples the in-process engine takes: the state at the start of
    each control step, t = statistics_from_s .. duration_s - one control period. The bag
    also holds the state after the last step (t = duration_s); it stays out, so that the
    campaign's tables equal the in-process experiment's (``tests/integration/test_campaign.py``)."""
    s = run.scenario
    row = ResultRow(scenario=s, stats=None, wall_s=run.wall_s, status=run.status,
                    reason=run.reason, bag=str(run.bag), extra={'rtf': run.rtf})
    try:
        att = read_attitude(run.bag)
        keep = att.t < s.duration_s - 0.5 * s.control_period
        t, phi, theta = att.t[keep], att.phi[keep], att.theta[keep]
        if t.size and t[-1] >= s.statistics_from_s:
            row.stats = run_stats(t, phi, theta, s.statistics_from_s)
        if att.truncated and row.status == 'ok':
            row.status, row.reason = 'failed', 'bag truncated'
    except (SilError, BagError, ValueError) as err:
        row.status = 'failed'
        row.reason = (row.reason + '; ' if row.reason else '') + f'bag unreadable: {err}'
    return row



def run_parallel(scenarios, start_run, jobs: int, finished) -> None:
    """N graph runs at a time (``sil campaign --jobs N``), each on a domain of its own, in threads.

    A signal handler can only live in the main thread, so a Ctrl-C (or SIGTERM) here sets
    the event that every ``run_graph`` polls: each stops its nodes and closes its bag as a
    signal would, the runs not yet started are dropped, and KeyboardInterrupt goes on."""
    import signal
    import threading
    from concurrent.futures import ThreadPoolExecutor, as_completed

    stop = threading.Event()

    def one(i: int, s):
        return i, s, start_run(i, s, stop)

    pool = ThreadPoolExecutor(max_workers=jobs, thread_name_prefix='campaign')
    futures = [pool.submit(one, i, s) for i, s in enumerate(scenarios, 1)]
    try:
        for fut in as_completed(futures):
            finished(*fut.result())
    except BaseException:
        stop.set()
        for fut in futures:
            fut.cancel()
        raise
    finally:
        # the running ones stop and close their bags (stop is set on an interrupt); a
        # second signal must not cut that short
        handlers = {sig: signal.signal(sig, signal.SIG_IGN) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            pool.shutdown(wait=True)
        finally:
            for sig, handler in handlers.items():
                signal.signal(sig, handler)


#: ``sil campaign --check-engine``: largest relative difference of a variance, and largest
#: difference of an efficiency (percentage points), between a graph run's statistics (from its
#: bag) and the in-process engine's run of the same scenario. Measured: about 4e-16 and 2e-14
#: (the graph and the engine compute the same samples; only the attitude's round trip
#: through the odometry quaternion differs, in the last bits).
ENGINE_CHECK_RTOL = 1e-9
ENGINE_CHECK_EFF_ATOL = 1e-6


@dataclass
class EngineCheck:
    """The comparison of a campaign's tables (from its bags) with the in-process experiment's."""

    equal: bool
    summary: str  # one line
    problems: list[str]
    wall_s: float


def engine_check(rows, scenarios, jobs: int) -> EngineCheck:
    """Run the in-process experiment of the campaign's scenarios and compare it with the
    campaign's rows: the same samples, variances within ENGINE_CHECK_RTOL (relative),
    efficiencies within ENGINE_CHECK_EFF_ATOL points."""
    from auv_sil.sweeps.experiment import run_experiment

    ref, wall = run_experiment(scenarios, jobs=jobs)
    worst = {'var': (0.0, '-'), 'eff': (0.0, '-')}
    problems: list[str] = []
    for row, eng in zip(rows, ref):
        label = row.scenario.label
        if row.stats is None:
            problems.append(f'{label}: no statistics from the bag')
            continue
        if row.stats.n_samples != eng.stats.n_samples:
            problems.append(f'{label}: {row.stats.n_samples} samples, the engine {eng.stats.n_samples}')
        for name in ('roll_var_deg2', 'pitch_var_deg2'):
            a, b = getattr(row.stats, name), getattr(eng.stats, name)
            d = abs(a - b) / abs(b) if b else abs(a - b)
            if not d <= ENGINE_CHECK_RTOL:
                problems.append(f'{label}: {name} {a!r}, the engine {b!r}')
            if d > worst['var'][0]:
                worst['var'] = (d, f'{label} {name}')
        for name in ('roll_efficiency_pct', 'pitch_efficiency_pct'):
            a, b = getattr(row, name), getattr(eng, name)
            if math.isnan(a) and math.isnan(b):
                continue
            d = abs(a - b)
            if not d <= ENGINE_CHECK_EFF_ATOL:
                problems.append(f'{label}: {name} {a!r}, the engine {b!r}')
            if d > worst['eff'][0]:
                worst['eff'] = (d, f'{label} {name}')
    (dv, wv), (de, we) = worst['var'], worst['eff']
    verdict = 'equal' if not problems else f'DIFFERENT in {len(problems)} value(s)'
    summary = (f'engine check ({wall:.1f} s): the tables from the bags and the in-process ones are {verdict}; '
               f'largest relative difference of a variance {dv:.2g} ({wv}), of an efficiency {de:.2g} points ({we}); '
               f'tolerances {ENGINE_CHECK_RTOL:g} relative, {ENGINE_CHECK_EFF_ATOL:g} points')
    return EngineCheck(equal=not problems, summary=summary, problems=problems, wall_s=wall)


