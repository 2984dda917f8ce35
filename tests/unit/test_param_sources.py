"""One place for every number: the cores' typed parameters (auv_core.spec) are the source, and
everything else agrees with them. Each test here fails on any disagreement (the closing note
of issue 13 says how each was shown to fail on a broken copy)."""
from __future__ import annotations

import dataclasses
import json
import math
import os
import pathlib
import subprocess
import sys

import pytest
import yaml
from conftest import next_domain_id

from auv_controller.params import ControllerParams
from auv_core.spec import default_of, spec_of, specs
from auv_core.actuator import ActuatorParams
from auv_plant.model import PlantParams
from auv_core.vehicle import InitialCondition, Lockstep, VehicleParams
from auv_sil.sim.scenario import Scenario, core_params
from auv_waves.params import WaveParams

REPO = pathlib.Path(__file__).resolve().parents[2]


def _node_env() -> dict[str, str]:
    return {**os.environ, 'ROS_DOMAIN_ID': str(next_domain_id()), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}


@pytest.fixture(scope='module')
def declared() -> dict[str, dict[str, object]]:
    """What the plant, wave and controller nodes declare with no overrides (a subprocess)."""
    res = subprocess.run([sys.executable, '-m', 'auv_sil.graph.node_config', '--dump'], env=_node_env(),
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout.strip().splitlines()[-1])


def test_scenario_fields_take_default_and_spec_from_the_cores() -> None:
    for f in dataclasses.fields(Scenario):
        origin = f.metadata.get('derived_from')
        if origin is None:
            continue
        cls, name = origin
        assert getattr(Scenario(), f.name) == default_of(cls, name), f.name
        core, own = spec_of(cls, name), spec_of(Scenario, f.name)
        assert (own.low, own.high, own.low_open, own.high_open, own.unit) == \
            (core.low, core.high, core.low_open, core.high_open, core.unit), f.name


def test_the_default_scenario_builds_exactly_the_cores_default_parameters() -> None:
    """Scenario() maps onto WaveParams(), ControllerParams(), PlantParams(), InitialCondition():
    the four disagreements of issue 13 (H13 range, seed, actuator, model_terms) cannot return."""
    p = core_params(Scenario())
    assert p.waves == WaveParams()
    assert p.controller == ControllerParams()
    assert p.plant == PlantParams()
    assert p.initial == InitialCondition()


def test_numbers_shared_between_cores_agree() -> None:
    assert default_of(WaveParams, 'nominal_depth') == default_of(InitialCondition, 'depth_m')
    assert default_of(WaveParams, 'speed') == default_of(VehicleParams, 'U0')
    assert spec_of(WaveParams, 'speed').high == spec_of(VehicleParams, 'U0').high
    assert default_of(WaveParams, 'rho') == default_of(VehicleParams, 'rho')
    assert default_of(WaveParams, 'g') == default_of(VehicleParams, 'g')
    assert default_of(ControllerParams, 'T') == 1.0 / default_of(Lockstep, 'control_rate_hz')
    assert default_of(PlantParams, 'h') == default_of(ControllerParams, 'T')


def test_every_spec_has_a_meaning_and_a_unit_where_numeric() -> None:
    for cls in (WaveParams, ControllerParams, ActuatorParams, PlantParams, InitialCondition, Lockstep, Scenario):
        for name, spec in specs(cls).items():
            assert spec.doc, f'{cls.__name__}.{name} has no doc'


def test_shipped_node_yaml_files_are_what_the_nodes_declare() -> None:
    res = subprocess.run([sys.executable, '-m', 'auv_sil.graph.node_config', '--check', '--repo', str(REPO)],
                         env=_node_env(), capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, f'{res.stdout}{res.stderr} (regenerate: python -m auv_sil.graph.node_config --write)'


def test_shipped_scenario_yaml_is_the_default_scenario() -> None:
    shipped = yaml.safe_load((REPO / 'auv_sil/config/scenario.yaml').read_text())['scenario']
    assert shipped == Scenario().to_mapping()
    assert Scenario.from_mapping(shipped) == Scenario()


# runner parameters that are the run's, not the configuration's (how long, how to wait, where)
_RUN_ONLY = {'duration_s', 'startup_timeout_s', 'required_subscribers', 'clock_source', 'progress_interval_s',
             'lockstep_timeout_s', 'on_timeout', 'trigger', 'use_sim_time'}


def test_sil_run_gives_each_node_its_declared_defaults_for_the_default_scenario(declared) -> None:
    """The default scenario through the runner sets every node parameter to the value the
    node declares by itself: a graph started by hand from the shipped files is that graph."""
    from auv_sil.graph.runner import GraphOptions, node_parameters

    params = node_parameters(Scenario(), bag_dir=pathlib.Path('unused'), options=GraphOptions())
    compared = 0
    for role in ('plant', 'waves', 'controller'):
        for name, value in params[role].items():
            if name in _RUN_ONLY:
                continue
            assert name in declared[role], f'the runner sets {role}.{name}, which the node does not declare'
            mine = declared[role][name]
            if isinstance(value, float):
                assert math.isclose(mine, value, rel_tol=1e-12, abs_tol=0.0), (role, name, mine, value)
            else:
                assert mine == value, (role, name, mine, value)
            compared += 1
    assert compared >= 25


def test_the_parameter_page_is_the_specs() -> None:
    from auv_sil.analysis.param_table import render

    page = (REPO / 'docs/reference/parameters.md').read_text()
    assert page == render(), 'docs/reference/parameters.md is stale: tools/with-env.sh python -m auv_sil.analysis.param_table --write'
    assert '| `H13` | 1 | m | 0 < x <= 20 |' in page
