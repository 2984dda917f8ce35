"""The paper's experiment in-process: 2 depths x 3 encounter angles x 3 modes, per disturbance.

Runs are independent, so they are spread over worker processes (``jobs``, default: every
core). Results are deterministic: each run depends only on its scenario (seeded sea), not on
which worker ran it or in which order.
"""
from __future__ import annotations

import dataclasses
import multiprocessing
import os
import time
from collections.abc import Callable, Sequence

from auv_sil.sim import engine
from auv_sil.analysis.results import ResultRow, rows_with_efficiency
from auv_sil.sim.scenario import Disturbance, Scenario, paper_grid

__all__ = ['paper_scenarios', 'run_experiment']


def paper_scenarios(base: Scenario, disturbances: Sequence[Disturbance]) -> list[Scenario]:
    """The 18 runs of the paper for each disturbance mode, from ``base``."""
    out: list[Scenario] = []
    for dist in disturbances:
        out.extend(paper_grid(dataclasses.replace(base, disturbance=dist)))
    return out


def _run_one(s: Scenario) -> ResultRow:
    res = engine.run(s)
    return ResultRow(scenario=s, stats=res.stats, wall_s=res.wall_s,
                     extra={'us_per_step': res.us_per_step})


def run_experiment(scenarios: Sequence[Scenario], *, jobs: int | None = None,
                   progress: Callable[[int, int, ResultRow], None] | None = None) -> tuple[list[ResultRow], float]:
    """Run every scenario in-process on ``jobs`` workers; return (rows with efficiencies, wall s)."""
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(scenarios)))
    rows: list[ResultRow | None] = [None] * len(scenarios)
    t0 = time.perf_counter()
    if jobs == 1:
        for i, s in enumerate(scenarios):
            rows[i] = _run_one(s)
            if progress:
                progress(i + 1, len(scenarios), rows[i])
    else:
        # Longest first is not needed: all runs have the same length.
        # One BLAS thread per worker (the spawned workers read this when they import numpy):
        # OpenBLAS would split the wave map's 210 x 212 matrix-vector product over two
        # threads whose spin-waits take the other worker's core (docs/explanation/performance.md).
        os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
        with _pool(jobs, scenarios[0]) as pool:
            done = 0
            for i, row in pool.imap_unordered(_indexed, list(enumerate(scenarios))):
                rows[i] = row
                done += 1
                if progress:
                    progress(done, len(scenarios), row)
    wall = time.perf_counter() - t0
    return rows_with_efficiency([r for r in rows if r is not None]), wall


def _pool(jobs: int, sample: Scenario):
    """The worker pool. Where the platform can fork (Linux), the workers are forked from this
    process after it has loaded the compiled cores once (a 1-step run of ``sample``): a
    spawned worker would import them again and load every numba kernel from the cache, about
    1.5 s of each worker's start (docs/explanation/performance.md). Elsewhere: spawned workers. Either
    way a run depends only on its scenario."""
    if 'fork' not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context('spawn').Pool(jobs)
    engine.run(dataclasses.replace(sample, duration_s=sample.control_period, transient_s=0.0))
    return multiprocessing.get_context('fork').Pool(jobs)


def _indexed(item: tuple[int, Scenario]) -> tuple[int, ResultRow]:
    i, s = item
    return i, _run_one(s)
