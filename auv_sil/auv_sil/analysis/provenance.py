"""Provenance of a recorded run: the scenario a bag was recorded with, and where it came from.

Each source overrides the ones before it, field by field:

1. the node parameter files ``<bag>.run/{waves,controller,plant}.yaml`` the runner writes
   (all but ``transient_s``);
2. the row of the campaign's ``results.csv`` (or ``<bag>.csv``) whose ``bag`` is this bag;
3. the sidecar ``<bag>.run/scenario.yaml`` (``sil replay`` writes it);
4. the bag's ``metadata.yaml`` ``custom_data["auv_sil.sim.scenario"]`` (:data:`CUSTOM_DATA_KEY`,
   a JSON or YAML mapping of :meth:`Scenario.to_mapping`).

Used by the report (:mod:`auv_sil.analysis.report`) and replay (:mod:`auv_sil.graph.replay`). Errors are
:class:`auv_sil.errors.ReportError` (one line naming the bag).
"""
from __future__ import annotations

import csv
import dataclasses
import pathlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from auv_sil.errors import ReportError
from auv_sil.sim.scenario import Scenario, ScenarioError

__all__ = ['CUSTOM_DATA_KEY', 'ScenarioInfo', 'bag_root', 'bag_scenario']

CUSTOM_DATA_KEY = 'auv_sil.sim.scenario'  # metadata.yaml custom_data key holding the scenario (JSON)


@dataclass
class ScenarioInfo:
    """The scenario of a bag and where it came from (None: nothing found)."""

    scenario: Scenario | None
    sources: list[str]
    transient_known: bool


def bag_root(path: pathlib.Path) -> pathlib.Path:
    """The bag directory of ``path`` (a bag directory, or its .mcap file); a lone .mcap is itself."""
    path = pathlib.Path(path)
    if path.is_file() and (path.parent / 'metadata.yaml').is_file():
        return path.parent
    return path


def _yaml_params(path: pathlib.Path) -> dict[str, Any]:
    import yaml
    try:
        doc = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return {}
    if not isinstance(doc, dict):
        return {}
    for value in doc.values():
        if isinstance(value, dict) and isinstance(value.get('ros__parameters'), dict):
            return dict(value['ros__parameters'])
    return {}


def _from_node_params(side: pathlib.Path) -> dict[str, Any]:
    """Scenario fields the runner's node parameter files hold (all but transient_s)."""
    out: dict[str, Any] = {}
    waves = _yaml_params(side / 'waves.yaml')
    if 'bag' not in waves:  # a replay's wave node has no sea parameters
        for key in ('H13', 'n_components', 'seed', 'encounter_deg', 'moment_arms', 'depth_reference', 'speed'):
            if key in waves:
                out[key] = waves[key]
        if 'T1' in waves:
            out['T1'] = None if float(waves['T1']) == 0.0 else waves['T1']
    ctrl = _yaml_params(side / 'controller.yaml')
    for key in ('mode', 'disturbance', 'model_terms', 'control_rate_hz', 'speed'):
        if key in ctrl:
            out[key] = ctrl[key]
    plant = _yaml_params(side / 'plant.yaml')
    for key in ('depth_m', 'initial_roll_deg', 'initial_pitch_deg', 'duration_s', 'plant_step_s',
                'control_rate_hz', 'speed'):
        if key in plant:
            out[key] = plant[key]
    if 'actuator.mode' in plant:
        out['actuator'] = plant['actuator.mode']
    return out


_CSV_FIELDS = ('depth_m', 'encounter_deg', 'mode', 'disturbance', 'seed', 'H13', 'duration_s', 'transient_s',
               'control_rate_hz', 'actuator', 'moment_arms', 'model_terms', 'depth_reference')

#: What a run stored without these fields (recorded before they existed) ran with: the
#: controller core's and wave core's own defaults, not the Scenario's.
_LEGACY_DEFAULTS = {'model_terms': 'measured', 'depth_reference': 'actual'}


def _from_csv(root: pathlib.Path) -> dict[str, Any]:
    for csv_path in (root.parent / 'results.csv', root.parent / f'{root.name}.csv'):
        if not csv_path.is_file():
            continue
        try:
            with csv_path.open(newline='') as fh:
                rows = list(csv.DictReader(fh))
        except (OSError, csv.Error, UnicodeDecodeError):
            continue
        for row in rows:
            if pathlib.PurePath(row.get('bag') or '').name == root.name:
                return {k: row[k] for k in _CSV_FIELDS if row.get(k) not in (None, '')}
    return {}


def _mapping_text(text: str) -> dict[str, Any]:
    import yaml
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError:
        return {}
    if isinstance(doc, dict) and isinstance(doc.get('scenario'), dict):
        doc = doc['scenario']
    return dict(doc) if isinstance(doc, dict) else {}


def bag_scenario(bag: pathlib.Path | str, *, metadata: Mapping[str, Any] | None = None,
                 transient_s: float | None = None) -> ScenarioInfo:
    """The scenario a bag was recorded with, from what the bench stores beside it.

    ``metadata``: the bag's parsed metadata.yaml (``BagReader.metadata``), for custom_data.
    ``transient_s`` overrides the statistics window start. Raises ReportError if the stored
    fields do not make a valid scenario.
    """
    root = bag_root(pathlib.Path(bag))
    side = root.with_name(root.name + '.run')
    merged: dict[str, Any] = {}
    sources: list[str] = []
    params = _from_node_params(side) if side.is_dir() else {}
    if params:
        merged.update(params)
        sources.append(f'{side.name}/ node parameters')
    row = _from_csv(root)
    if row:
        merged.update(row)
        sources.append('results CSV')
    scen_file = side / 'scenario.yaml'
    if scen_file.is_file():
        try:
            stored = _mapping_text(scen_file.read_text())
        except OSError:
            stored = {}
        if stored:
            merged.update(stored)
            sources.append(f'{side.name}/scenario.yaml')
    custom = (metadata or {}).get('custom_data') or {}
    if isinstance(custom, dict) and isinstance(custom.get(CUSTOM_DATA_KEY), str):
        stored = _mapping_text(custom[CUSTOM_DATA_KEY])
        if stored:
            merged.update(stored)
            sources.append('metadata custom_data')
    if not merged:
        return ScenarioInfo(None, [], transient_s is not None)
    for key, value in _LEGACY_DEFAULTS.items():
        merged.setdefault(key, value)
    known = {f.name for f in dataclasses.fields(Scenario)}
    merged = {k: v for k, v in merged.items() if k in known}
    transient_known = 'transient_s' in merged or transient_s is not None
    if transient_s is not None:
        merged['transient_s'] = transient_s
    elif 'transient_s' not in merged:
        merged['transient_s'] = 0.0
    try:
        scenario = Scenario.from_mapping(merged)
    except ScenarioError as err:
        raise ReportError(f'{root}: the stored scenario ({", ".join(sources)}) is not valid: {err}') from err
    return ScenarioInfo(scenario, sources, transient_known)
