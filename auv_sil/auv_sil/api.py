"""The bench's public Python API, re-exported by :mod:`auv_sil` (``import auv_sil``).

Each function is a thin layer over the library function named in its docstring; the command
line (``sil``) calls the same functions. Units: SI in the time series (:meth:`to_pandas`
columns ``phi_rad``, ``fin1_angle_rad``, ``wave_roll_moment_N_m``, time ``t_s``); degrees in
the scenario's angle fields (``encounter_deg``) and in the results tables (``roll_var_deg2``),
as in the paper.

::

    import auv_sil

    res = auv_sil.simulate(duration_s=20.0, encounter_deg=90.0, mode="integrated")
    res.stats.roll_var_deg2          # the statistics of the window
    df = res.to_pandas()             # index t_s; phi_rad, theta_rad, fin1_angle_rad, ...
    table = auv_sil.experiment(duration_s=20.0, jobs=2).to_pandas()
"""
from __future__ import annotations

import pathlib
import threading
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the imports below are the heavy ones: made on use
    from auv_bag.series import RunData

    from auv_sil.analysis.results import ResultRow
    from auv_sil.sim.engine import RunResult
    from auv_sil.sim.scenario import Disturbance, Scenario
    from auv_sil.sweeps.spec import Plan, SweepSpec
    from auv_sil.sweeps.sweep import Progress, SweepResult

__all__ = ['ExperimentResult', 'experiment', 'load_bag', 'presets', 'read_sweep', 'simulate', 'sweep']


def _scenario(base: Scenario | None = None, **fields: Any) -> Scenario:
    """A validated :class:`~auv_sil.sim.scenario.Scenario`: ``base`` (default: the ``paper``
    preset, ``Scenario()``) with ``fields`` on top.

    Field values are parsed as from YAML or ``--set``: enum fields take their lower-case
    names (``mode="roll_only"``), a ``preset`` key applies that preset first. Raises
    :class:`~auv_sil.errors.ScenarioError` (one line) for an unknown field or a value out of
    range.
    """
    from auv_sil.sim.scenario import Scenario

    if base is None:
        return Scenario.from_mapping(fields) if fields else Scenario().validate()
    return base.replace(**fields) if fields else base.validate()


def simulate(scenario: Scenario | None = None, *, law: str | None = None,
             law_params: Mapping[str, Any] | None = None, record: bool = True, **fields: Any) -> RunResult:
    """One run in-process (no DDS): :func:`auv_sil.sim.engine.run` of a scenario.

    Args:
        scenario: the run (default: the ``paper`` preset); ``fields`` go on top of it
            (``Scenario.replace``), e.g. ``duration_s=20.0, encounter_deg=135.0``.
        law: the control law: a registered name (the scenario field ``law``; the built-ins
            ``"paper_smc"`` and ``"observer_smc"``, and every installed plug-in of the entry-point
            group ``auv_stab.laws``: ``auv_controller.registry.names()``); None keeps the scenario's.
        law_params: the law's own parameters that differ from its defaults, ``{name: value}``
            (the scenario field ``law_params``, checked against the law's typed ``Params``).
        record: keep the time series (``RunResult.record``, one row per control step, and
            ``RunResult.to_pandas()``); False keeps only the statistics (faster, less memory).

    Returns:
        a :class:`~auv_sil.sim.engine.RunResult`: ``stats`` (variances in deg^2 over the
        statistics window), ``record`` with arrays of n = ``scenario.n_steps`` rows (t (n,) s,
        phi and theta (n,) rad, fin_angle (n, 4) rad, ...), ``wall_s``.

    The result is bit for bit that of ``auv_sil.sim.engine.run(s, record=record)``.
    """
    from auv_sil.sim import engine

    if law is not None:
        fields['law'] = law
    if law_params is not None:
        fields['law_params'] = dict(law_params)
    s = _scenario(scenario, **fields)
    return engine.run(s, record=record)


@dataclass
class ExperimentResult:
    """The paper's experiment: one :class:`~auv_sil.analysis.results.ResultRow` per run
    (efficiencies filled against each condition's OFF run) and the wall-clock time (s)."""

    rows: list[ResultRow]
    wall_s: float

    def to_pandas(self) -> Any:
        """One row per run, the results CSV's columns (``depth_m``, ``encounter_deg``,
        ``mode``, ``roll_var_deg2``, ``roll_efficiency_pct``, ...; degrees, as the paper's
        tables): :func:`auv_sil.analysis.results.rows_to_pandas`."""
        from auv_sil.analysis.results import rows_to_pandas

        return rows_to_pandas(self.rows)

    def tables(self) -> str:
        """The paper's Tables II and III as text, ours beside the paper's
        (:func:`auv_sil.analysis.results.format_tables`)."""
        from auv_sil.analysis.results import format_tables

        return format_tables(self.rows)


def experiment(base: Scenario | None = None, *,
               disturbances: Iterable[Disturbance | str] | None = None, jobs: int | None = None,
               progress: Callable[[int, int, ResultRow], None] | None = None, **fields: Any) -> ExperimentResult:
    """The paper's experiment in-process: 2 depths x 3 encounter angles x 3 modes (off,
    roll-only, integrated) per disturbance mode, 18 runs each
    (:func:`auv_sil.sweeps.experiment.run_experiment`).

    Args:
        base: the scenario the grid is laid over (default: the ``paper`` preset), with
            ``fields`` on top (``Scenario.replace``), e.g. ``duration_s=20.0``.
        disturbances: ``feedforward`` and/or ``none`` (names or
            :class:`~auv_sil.sim.scenario.Disturbance`); default: the base's own.
        jobs: worker processes (default: every core).
        progress: called after each run with (runs done, runs in all, its row).

    Returns:
        an :class:`ExperimentResult`: one row per run (roll and pitch variances in deg^2 over
        the statistics window, efficiencies in % against the condition's OFF run) and the
        wall-clock time in s; ``to_pandas()`` gives the table.
    """
    from auv_sil.sim.scenario import Disturbance
    from auv_sil.sweeps.experiment import paper_scenarios, run_experiment

    s = _scenario(base, **fields)
    if disturbances is None:
        dists = [s.disturbance]
    else:
        dists = [d if isinstance(d, Disturbance) else s.replace(disturbance=d).disturbance for d in disturbances]
    rows, wall = run_experiment(paper_scenarios(s, dists), jobs=jobs, progress=progress)
    return ExperimentResult(rows=rows, wall_s=wall)


def sweep(spec: SweepSpec | Plan | Mapping[str, Any] | str | pathlib.Path, out_dir: str | pathlib.Path, *,
          client: Any = None, scheduler: str | None = None, workers: int | None = None,
          max_runs: int | None = None, progress: Callable[[Progress], None] | None = None,
          stop: threading.Event | None = None) -> SweepResult:
    """A sweep on Dask (:func:`auv_sil.sweeps.sweep.run_sweep`): the spec's missing runs,
    appended to ``out_dir/runs.csv``, and ``out_dir/summary.csv`` (a rerun on the same
    folder runs only what is missing).

    Args:
        spec: a spec file (YAML path), its mapping (``{"base": ..., "grid": ..., "seeds": 2}``,
            :mod:`auv_sil.sweeps.spec`), a parsed :class:`~auv_sil.sweeps.spec.SweepSpec`
            or a :class:`~auv_sil.sweeps.spec.Plan`.
        client: a ``distributed.Client`` to run on; default: one made here, to
            ``scheduler`` (``tcp://HOST:PORT``) or to a new LocalCluster of ``workers``
            processes (default: one per core), closed at the end.
        max_runs: refuse a plan of more runs (default: no limit; the CLI's is
            :data:`~auv_sil.sweeps.spec.MAX_RUNS_WITHOUT_YES` unless ``--yes``).

    Returns:
        a :class:`~auv_sil.sweeps.sweep.SweepResult`: runs done, ``wall_s`` and ``sim_s`` (s),
        ``to_pandas()`` one row per run (variances in deg^2, efficiencies in %).
        Raises :class:`~auv_sil.sweeps.spec.SpecError` for a bad spec,
        :class:`~auv_sil.sweeps.sweep.SweepError` for an unreachable scheduler.

    A LocalCluster's workers are new processes that import the calling script: in a script,
    call ``sweep`` under ``if __name__ == "__main__":`` (as for ``multiprocessing``).
    """
    from auv_sil.sweeps.spec import Plan, SweepSpec, load_spec, parse_spec
    from auv_sil.sweeps.spec import plan as make_plan
    from auv_sil.sweeps.sweep import connect, run_sweep

    if isinstance(spec, Plan):
        the_plan = spec
    else:
        if isinstance(spec, (str, pathlib.Path)):
            spec = load_spec(spec)
        elif not isinstance(spec, SweepSpec):
            spec = parse_spec(spec)
        the_plan = make_plan(spec, max_runs=max_runs)
    if client is not None:
        return run_sweep(the_plan, out_dir, client, progress=progress, stop=stop)
    with connect(scheduler, n_workers=workers) as own:
        return run_sweep(the_plan, out_dir, own, progress=progress, stop=stop)


def read_sweep(folder: str | pathlib.Path, *, summary: bool = False) -> Any:
    """A sweep folder's ``runs.csv`` (or with ``summary`` its ``summary.csv``) as a
    ``pandas.DataFrame`` (:func:`auv_sil.sweeps.sweep.read_sweep`)."""
    from auv_sil.sweeps.sweep import read_sweep as _read_sweep

    return _read_sweep(folder, summary=summary)


def load_bag(path: str | pathlib.Path, topics: Sequence[str] = ('/auv/odom',), *,
             optional: Iterable[str] = ()) -> RunData:
    """A recorded run's time series (:func:`auv_bag.series.load_run`), also from a bag cut
    short (``truncated`` set).

    ``topics`` are required (a :class:`~auv_bag.MissingTopicError` otherwise), ``optional``
    read when the bag holds them. The result has ``t`` (n,) s and ``phi``, ``theta`` (n,) rad
    (NED/FRD) from ``/auv/odom``, ``series[topic]`` per topic read, and ``to_pandas()``
    (``to_pandas(topic)`` for one topic).
    """
    from auv_bag.series import load_run

    return load_run(path, topics, optional=optional)


def presets() -> dict[str, str]:
    """The presets (named scenario overlays, ``auv_sil/config/presets/``): name -> its
    one-line description, sorted by name. ``Scenario.from_mapping({'preset': name})`` or ``simulate(preset=name)`` applies one."""
    from auv_sil.sim import presets as _presets

    return {name: _presets.load(name).description for name in _presets.available()}
