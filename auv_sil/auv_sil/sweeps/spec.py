"""The spec of a sweep (``sil sweep SPEC.yaml``): base scenario, grid, sea seeds, and its runs.

A spec is a YAML mapping::

    base: {preset: paper, duration_s: 20, transient_s: 5}    # any scenario fields
    grid: {encounter_deg: [45, 90], mode: [off, integrated]}  # the product of these lists
    zip:                                                      # optional: lists taken together
      - {H13: [0.5, 1.0, 2.0], T1: [3.0, 3.9, 5.5]}           #   (one axis of the product each)
    cases:                                                    # optional: named scenario overlays
      - {name: paper}                                         #   (one more axis of the product)
      - {name: servo, actuator: servo}
    seeds: 2                                                  # sea seeds 1..N, or a list [3, 7, 11]
    description: free text                                    # optional, ignored

Every run is built only through ``Scenario.from_mapping(base | case | grid point | {'seed': s})``,
so any field ``Scenario`` accepts (``preset`` among them) can be in ``base``, a case,
``grid`` or ``zip``, and everything the scenario checks (an unknown field among it) is
checked here before anything runs. A run's identity (:func:`run_id`) is a hash of its full
resolved scenario (``Scenario.to_mapping()``), so a changed spec changes the identity of
exactly the runs it changes.

**Cases** (``cases``, optional): a list of named overlays, each a mapping of a unique
``name`` (a letter, then letters, digits or ``_``; at most 48 characters) and any scenario
fields. The product is cases x grid x zip x seeds, cases outermost. A case's fields go on
top of ``base`` (a case may override a base field; a ``preset`` in a case is applied first,
as always in ``Scenario.from_mapping``, so a field set in ``base`` still wins over that
preset's overlay); a field set by a case and by the grid or a zip is an error, and so is
``seed`` in a case. Two cases that give the same scenario (at any grid point and seed, the
added OFF baselines included: e.g. two cases differing only in ``mode``) are an error: every
run belongs to exactly one case, so the OFF partner of a case's run is always that case's
own scenario with ``mode: off``. The case name is *not* part of a run's identity (the run id
stays the scenario hash): renaming a case reruns nothing, and a case that only names the
base (``{name: paper}``) reuses the runs of an earlier spec without cases in the same folder.
``runs.csv`` keeps the name a run had when it ran; ``summary.csv`` always takes the names
of the spec at hand.

Efficiencies pair each controlled run with the OFF run of the same case, condition and seed
(the same scenario with ``mode: off``). A spec whose grid has no OFF run for a condition gets
it added (``Plan.baselines_added``): an efficiency needs it.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import pathlib
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from auv_sil.sim.scenario import Scenario, ScenarioError

__all__ = ['SpecError', 'SweepSpec', 'Case', 'Run', 'Batch', 'Plan', 'load_spec', 'load_spec_data', 'parse_spec', 'plan',
           'run_id', 'condition_id', 'MAX_RUNS_WITHOUT_YES', 'MAX_SEED_COUNT']

#: A spec of more runs than this is refused unless confirmed (``sil sweep --yes``).
MAX_RUNS_WITHOUT_YES = 2000
#: ``seeds: N`` above this is refused as a typo (a list may name any seeds).
MAX_SEED_COUNT = 10000
#: Top-level keys of a spec.
SPEC_KEYS = ('base', 'grid', 'zip', 'cases', 'seeds', 'description')
#: A case name: a letter, then letters, digits or underscores (a CSV cell, a file-name part).
CASE_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]{0,47}')
#: A controlled run's OFF partner is its scenario with ``mode: off`` (every other field kept).
OFF_MODE = 'off'


class SpecError(ScenarioError):
    """A sweep spec is malformed (one-line message naming the key and what is allowed)."""


def _canonical(mapping: Mapping[str, Any]) -> str:
    # json writes floats with repr (round trip exact), None as null; sorted keys.
    return json.dumps(dict(mapping), sort_keys=True, separators=(',', ':'), default=str)


def run_id(s: Scenario) -> str:
    """The identity of a run: 16 hex digits of the SHA-256 of its full resolved scenario."""
    return hashlib.sha256(_canonical(s.to_mapping()).encode()).hexdigest()[:16]


def condition_id(s: Scenario) -> str:
    """The identity of a run's condition: the hash of its scenario without the seed."""
    m = s.to_mapping()
    m.pop('seed', None)
    return hashlib.sha256(_canonical(m).encode()).hexdigest()[:16]


def pairing_id(s: Scenario) -> str:
    """Runs sharing this are one condition and sea, differing only in the controller mode."""
    m = s.to_mapping()
    m.pop('mode', None)
    return hashlib.sha256(_canonical(m).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Case:
    """One named scenario overlay of a spec's ``cases`` (``name: ''``: the spec has no cases)."""

    name: str
    fields: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class SweepSpec:
    """A parsed spec: base fields, the cases, the axes of the product, the seeds."""

    base: dict[str, Any]
    axes: tuple[tuple[tuple[str, ...], tuple[tuple[Any, ...], ...]], ...]  # (fields, points)
    seeds: tuple[int, ...]
    description: str = ''
    cases: tuple[Case, ...] = ()  # empty: no cases key (one unnamed case, the base itself)

    @property
    def n_cases(self) -> int:
        """Cases of the product (1 without a ``cases`` key)."""
        return len(self.cases) or 1

    @property
    def n_conditions(self) -> int:
        """Conditions of the product: cases x grid points."""
        return self.n_cases * self.n_points

    @property
    def case_fields(self) -> tuple[str, ...]:
        """The fields the cases set, in order of first appearance."""
        seen: dict[str, None] = {}
        for c in self.cases:
            for name in c.fields:
                seen.setdefault(name, None)
        return tuple(seen)

    def case_list(self) -> tuple[Case, ...]:
        """The cases of the product (one unnamed, empty case without a ``cases`` key)."""
        return self.cases or (Case(''),)

    @property
    def varied(self) -> tuple[str, ...]:
        """The fields the grid and zip vary, in spec order."""
        return tuple(name for names, _ in self.axes for name in names)

    @property
    def n_points(self) -> int:
        """Grid points (conditions) of the product."""
        n = 1
        for _, points in self.axes:
            n *= len(points)
        return n

    def points(self) -> list[dict[str, Any]]:
        """Every grid point as a mapping of the varied fields (product order, last axis fastest)."""
        out = []
        for combo in itertools.product(*(points for _, points in self.axes)):
            point: dict[str, Any] = {}
            for (names, _), values in zip(self.axes, combo):
                point.update(zip(names, values))
            out.append(point)
        return out


def _yaml_loader():
    """A safe YAML loader whose booleans are only true/false (YAML 1.2): ``mode: off`` is the
    mode's name, not False as YAML 1.1 reads it."""
    import re

    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag != 'tag:yaml.org,2002:bool']
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
    Loader.add_implicit_resolver('tag:yaml.org,2002:bool', re.compile(r'^(?:true|True|TRUE|false|False|FALSE)$'),
                                 list('tTfF'))
    return Loader


def load_spec_data(path: pathlib.Path | str) -> Any:
    """The YAML of a spec file, as data (booleans only true/false)."""
    import yaml

    path = pathlib.Path(path)
    try:
        return yaml.load(path.read_text(), Loader=_yaml_loader())  # noqa: S506 - a SafeLoader
    except OSError as err:
        raise SpecError(f'cannot read sweep spec {path}: {err.strerror}') from err
    except yaml.YAMLError as err:
        from auv_sil.errors import yaml_error_text

        raise SpecError(f'sweep spec {path} is not valid YAML: {yaml_error_text(err)}') from err


def load_spec(path: pathlib.Path | str) -> SweepSpec:
    """Read and parse a spec file (:class:`SpecError` on any problem)."""
    return parse_spec(load_spec_data(path), source=str(path))


def _scalar(key: str, value: Any) -> Any:
    if isinstance(value, (Mapping, list, tuple, set)):
        raise SpecError(f'{key} = {value!r} is not a single value; allowed: a number, a name or null')
    return value


def _values(key: str, value: Any) -> tuple[Any, ...]:
    if not isinstance(value, (list, tuple)):
        raise SpecError(f'{key} = {value!r} is not a list; allowed: a list of values, e.g. [45, 90]')
    if not value:
        raise SpecError(f'{key} is an empty list; allowed: a list of at least one value')
    seen: list[Any] = []
    for v in value:
        _scalar(key, v)
        if v in seen:
            raise SpecError(f'{key} lists {v!r} twice; allowed: distinct values')
        seen.append(v)
    return tuple(value)


def parse_spec(data: Any, *, source: str = 'spec') -> SweepSpec:
    """Check a spec's structure (not yet the scenario fields: :func:`plan` does that)."""
    if not isinstance(data, Mapping):
        raise SpecError(f'{source} must be a mapping with base, grid and seeds; allowed keys: '
                        f'{", ".join(SPEC_KEYS)}')
    unknown = [k for k in data if k not in SPEC_KEYS]
    if unknown:
        raise SpecError(f'{unknown[0]} is not a sweep spec key; allowed: {", ".join(SPEC_KEYS)}')
    base = data.get('base') or {}
    if not isinstance(base, Mapping):
        raise SpecError(f'base = {base!r} is not a mapping; allowed: scenario fields, e.g. {{duration_s: 20}}')
    base = {str(k): _scalar(f'base.{k}', v) for k, v in base.items()}
    grid = data.get('grid')
    zips = data.get('zip') or []
    has_cases = data.get('cases') is not None
    if grid is None and (zips or has_cases):
        grid = {}
    if grid is None or (isinstance(grid, Mapping) and not grid and not zips and not has_cases):
        raise SpecError('grid is empty; allowed: a mapping of scenario fields to lists, '
                        'e.g. {mode: [off, integrated]}')
    if not isinstance(grid, Mapping):
        raise SpecError(f'grid = {grid!r} is not a mapping; allowed: scenario fields to lists of values')
    axes: list[tuple[tuple[str, ...], tuple[tuple[Any, ...], ...]]] = []
    used: dict[str, str] = {}

    def claim(name: str, where: str) -> None:
        if name == 'seed':
            raise SpecError(f'{where}.seed: the seeds are given by the spec key seeds; allowed there: '
                            f'a count N (seeds 1..N) or a list of seeds')
        if name in used:
            raise SpecError(f'{name} is in both {used[name]} and {where}; allowed: one of them')
        used[name] = where

    for name in base:
        claim(name, 'base')
    for name, value in grid.items():
        name = str(name)
        claim(name, 'grid')
        axes.append(((name,), tuple((v,) for v in _values(f'grid.{name}', value))))
    if not isinstance(zips, list):
        zips = [zips]
    for i, group in enumerate(zips):
        if not isinstance(group, Mapping) or not group:
            raise SpecError(f'zip[{i}] = {group!r} is not a mapping of fields to lists of one length')
        names = tuple(str(n) for n in group)
        lists = [_values(f'zip[{i}].{n}', group[n]) for n in group]
        if len({len(v) for v in lists}) != 1:
            raise SpecError(f'zip[{i}] has lists of lengths {", ".join(str(len(v)) for v in lists)}; '
                            f'allowed: lists of one length (they are taken together)')
        for n in names:
            claim(n, f'zip[{i}]')
        axes.append((names, tuple(zip(*lists))))
    cases = _cases(data.get('cases'), used) if has_cases else ()
    seeds = _seeds(data.get('seeds', 1))
    description = data.get('description') or ''
    return SweepSpec(base=dict(base), axes=tuple(axes), seeds=seeds, description=str(description),
                     cases=cases)


def _cases(value: Any, used: Mapping[str, str]) -> tuple[Case, ...]:
    """The ``cases`` list: named overlays, each a mapping of ``name`` and scenario fields.

    ``used``: where the grid and zips set each field (a case may not set those; it may
    override ``base``)."""
    if not isinstance(value, list) or not value:
        raise SpecError(f'cases = {value!r} is not a non-empty list; allowed: a list of mappings, '
                        f'each a name and scenario fields, e.g. [{{name: paper}}, {{name: servo, actuator: servo}}]')
    out: list[Case] = []
    names: dict[str, int] = {}
    for i, item in enumerate(value):
        if not isinstance(item, Mapping):
            raise SpecError(f'cases[{i}] = {item!r} is not a mapping; allowed: a name and scenario fields, '
                            f'e.g. {{name: servo, actuator: servo}}')
        name = item.get('name')
        if not isinstance(name, str) or not CASE_NAME.fullmatch(name):
            raise SpecError(f'cases[{i}].name = {name!r}: allowed a letter, then letters, digits or _ '
                            f'(at most 48 characters), e.g. ahrs_error')
        if name in names:
            raise SpecError(f'cases[{i}].name = {name!r} is also cases[{names[name]}].name; allowed: distinct names')
        names[name] = i
        overlay: dict[str, Any] = {}
        for key, v in item.items():
            key = str(key)
            if key == 'name':
                continue
            where = f'cases[{i}] ({name})'
            if key == 'seed':
                raise SpecError(f'{where}.seed: the seeds are given by the spec key seeds; allowed there: '
                                f'a count N (seeds 1..N) or a list of seeds')
            if key in used and used[key] != 'base':
                raise SpecError(f'{key} is in both {where} and {used[key]}; allowed: one of them')
            overlay[key] = _scalar(f'cases[{i}].{key}', v)
        out.append(Case(name=name, fields=overlay))
    return tuple(out)


def _seeds(value: Any) -> tuple[int, ...]:
    if isinstance(value, bool):
        raise SpecError(f'seeds = {value!r}: allowed a count 1 <= seeds <= {MAX_SEED_COUNT} (seeds 1..N), '
                        f'or a list of seeds')
    if isinstance(value, int):
        if not 1 <= value <= MAX_SEED_COUNT:
            raise SpecError(f'seeds = {value}: allowed a count 1 <= seeds <= {MAX_SEED_COUNT} (seeds 1..N), '
                            f'or a list of seeds')
        return tuple(range(1, value + 1))
    if isinstance(value, list):
        if not value:
            raise SpecError('seeds is an empty list; allowed: a count N (seeds 1..N) or a non-empty list')
        out: list[int] = []
        for v in value:
            if isinstance(v, bool) or not isinstance(v, int):
                raise SpecError(f'seeds lists {v!r}; allowed: whole numbers')
            if v in out:
                raise SpecError(f'seeds lists {v} twice; allowed: distinct seeds')
            out.append(v)
        return tuple(out)
    raise SpecError(f'seeds = {value!r}: allowed a count 1 <= seeds <= {MAX_SEED_COUNT} (seeds 1..N), '
                    f'or a list of seeds')


@dataclass(frozen=True)
class Run:
    """One run of a sweep."""

    run_id: str
    scenario: Scenario
    point: dict[str, Any]  # the grid point (varied fields as the spec gives them)
    condition_id: str
    in_grid: bool = True  # False: an OFF baseline added for the efficiencies
    case: str = ''  # the case's name ('' without a cases key)


@dataclass(frozen=True)
class Batch:
    """One task: the runs of one condition and sea seed, OFF run first (if it is to run)."""

    pairing_id: str
    off: Run | None  # the OFF partner (None: the pairing has none, e.g. an OFF-only grid)
    runs: tuple[Run, ...]  # every run of the pairing, the OFF one included


@dataclass
class Plan:
    """The runs of a spec, and how they are batched into tasks."""

    spec: SweepSpec
    runs: list[Run]
    batches: list[Batch]
    baselines_added: int = 0
    n_grid_runs: int = 0
    by_id: dict[str, Run] = field(default_factory=dict)

    @property
    def conditions(self) -> list[str]:
        """Condition ids in spec order (one per grid point, plus added OFF conditions)."""
        seen: dict[str, None] = {}
        for r in self.runs:
            seen.setdefault(r.condition_id, None)
        return list(seen)


def _build(values: Mapping[str, Any], where: str) -> Scenario:
    try:
        return Scenario.from_mapping(values)
    except SpecError:
        raise
    except ScenarioError as err:
        raise SpecError(f'{where}: {err}') from err


def _where(case: str, point: Mapping[str, Any], seed: int | None = None) -> str:
    parts = [f'case {case}'] if case else []
    if point:
        parts.append('grid point ' + ', '.join(f'{k}={v}' for k, v in point.items()))
    if seed is not None:
        parts.append(f'seed {seed}')
    return ', '.join(parts) or 'base'


def plan(spec: SweepSpec, *, max_runs: int | None = MAX_RUNS_WITHOUT_YES) -> Plan:
    """Build and validate every run of ``spec`` (:class:`SpecError`, one line, on the first bad one).

    ``max_runs``: refuse a spec of more runs (None: no limit).
    """
    n_total = spec.n_conditions * len(spec.seeds)
    if max_runs is not None and n_total > max_runs:
        shape = (f'{spec.n_cases} cases x {spec.n_points} grid points' if spec.cases
                 else f'{spec.n_points} conditions')
        raise SpecError(f'the spec has {n_total} runs ({shape} x {len(spec.seeds)} seeds), '
                        f'more than {max_runs}; allowed without --yes: at most {max_runs} runs')
    runs: list[Run] = []
    ids: dict[str, Run] = {}
    for case in spec.case_list():
        for point in spec.points():
            for seed in spec.seeds:
                s = _build(spec.base | case.fields | point | {'seed': seed}, _where(case.name, point, seed))
                rid = run_id(s)
                if rid in ids:
                    other = ids[rid]
                    if other.case != case.name:
                        raise SpecError(f'cases {other.case} and {case.name} give the same scenario at '
                                        f'{_where("", point, seed)}; allowed: cases that differ in a scenario field')
                    continue  # two points that resolve to one scenario: one run
                r = Run(run_id=rid, scenario=s, point=dict(point), condition_id=condition_id(s), case=case.name)
                ids[rid] = r
                runs.append(r)
    n_grid = len(runs)
    # A pairing never crosses a case: the key is the case and the scenario without the mode.
    groups: dict[tuple[str, str], list[Run]] = {}
    for r in list(runs):
        groups.setdefault((r.case, pairing_id(r.scenario)), []).append(r)
    added = 0
    batches: list[Batch] = []
    for (case, pid), members in groups.items():
        off = next((r for r in members if r.scenario.mode.name.lower() == OFF_MODE), None)
        if off is None:
            first = members[0]
            s = _build(first.scenario.to_mapping() | {'mode': OFF_MODE},
                       f'OFF baseline of {_where(case, first.point)}')
            point = dict(first.point)
            if 'mode' in point:
                point['mode'] = OFF_MODE
            off = Run(run_id=run_id(s), scenario=s, point=point, condition_id=condition_id(s), in_grid=False,
                      case=case)
            if off.run_id in ids:  # only another case's run can be it (this case's would be a member)
                raise SpecError(f'the OFF partner of case {case} at {_where("", first.point, first.scenario.seed)} '
                                f'is a run of case {ids[off.run_id].case}; allowed: cases that differ in more '
                                f'than the controller mode (put mode in the grid)')
            ids[off.run_id] = off
            runs.append(off)
            members = [off, *members]
            added += 1
        else:
            members = [off, *(r for r in members if r is not off)]
        batches.append(Batch(pairing_id=pid, off=off, runs=tuple(members)))
    return Plan(spec=spec, runs=runs, batches=batches, baselines_added=added, n_grid_runs=n_grid, by_id=ids)
