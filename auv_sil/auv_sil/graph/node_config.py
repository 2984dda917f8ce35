"""The nodes' parameter files, generated from what the nodes declare.

Every number a node declares comes from a core's typed parameters (``auv_core.spec``), so the
shipped YAML files (``auv_plant/config/plant.yaml``, ``auv_waves/config/waves.yaml``,
``auv_controller/config/controller.yaml``) are not written by hand: this module builds each
node with no overrides, reads back every parameter it declared with its descriptor, and
writes the file. ``tests/unit/test_param_sources.py`` fails when a shipped file differs from
what the nodes declare, so a default changed in a core shows up there at once.

It also writes a parameter file for a whole scenario (``sil params``): one section per node,
keyed by node name, with what ``sil run`` would give each node (``auv_sil.graph.runner``
``node_parameters``). A graph started by hand with that file (or, for the default
scenario, with the shipped files) runs the configuration ``sil run`` runs.

Run ``python -m auv_sil.graph.node_config --write`` (inside ``tools/with-env.sh``) after changing
a node's declarations; ``--check`` exits 1 naming the files that differ.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
from collections.abc import Sequence
from typing import Any

import yaml

__all__ = ['ROLES', 'shipped_path', 'declared', 'render', 'check', 'scenario_parameter_file']

#: role -> (package, module, class, shipped file relative to the repository)
ROLES = {
    'plant': ('auv_plant', 'auv_plant.plant_node', 'PlantNode', 'auv_plant/config/plant.yaml'),
    'waves': ('auv_waves', 'auv_waves.wave_node', 'WaveNode', 'auv_waves/config/waves.yaml'),
    'controller': ('auv_controller', 'auv_controller.controller_node', 'ControllerNode',
                   'auv_controller/config/controller.yaml'),
}

#: rclpy's own parameters that are not the bench's (use_sim_time is written explicitly)
_RCLPY_OWN = {'use_sim_time', 'start_type_description_service'}

_HEADER = ('# {role} node parameters: every parameter {cls} declares, with its default.\n'
           '# Generated from the declarations (the numbers come from the cores\' typed parameters,\n'
           '# auv_core.spec): tools/with-env.sh python -m auv_sil.graph.node_config --write. Do not edit by hand;\n'
           '# tests/unit/test_param_sources.py fails when this file and the node disagree.\n'
           '# Use: tools/ros2run {pkg} {exe} --ros-args --params-file {path}\n')


def shipped_path(role: str, repo: pathlib.Path) -> pathlib.Path:
    """The shipped parameter file of ``role`` in the repository ``repo``."""
    return repo / ROLES[role][3]


def declared(roles: Sequence[str] = tuple(ROLES)) -> dict[str, list[tuple[str, Any, str]]]:
    """Build each node with no overrides (in this process's default rclpy context, which
    this function starts and shuts down) and return, per role, its declared parameters as
    ``(name, value, description)`` in declaration order."""
    import importlib

    import rclpy

    rclpy.init(args=['--ros-args'])
    out: dict[str, list[tuple[str, Any, str]]] = {}
    try:
        for role in roles:
            _, module, cls, _ = ROLES[role]
            app = getattr(importlib.import_module(module), cls)()
            node = app.node
            rows = []
            for name, param in node._parameters.items():  # noqa: SLF001 - declaration order
                if name in _RCLPY_OWN:
                    continue
                desc = node.describe_parameter(name)
                text = desc.description
                if desc.additional_constraints:
                    text += f'; {desc.additional_constraints}'
                rows.append((name, param.value, text))
            out[role] = rows
            node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return out


def _scalar(value: Any) -> str:
    text = yaml.safe_dump(value, default_flow_style=True, width=10_000).strip()
    return text[:-4].strip() if text.endswith('\n...') else text.removesuffix('...').strip()


def render(role: str, rows: list[tuple[str, Any, str]]) -> str:
    """The YAML text of ``role``'s parameter file."""
    pkg, _, cls, path = ROLES[role]
    exe = {'plant': 'plant_node', 'waves': 'wave_node', 'controller': 'controller_node'}[role]
    lines = [_HEADER.format(role=role.capitalize(), cls=cls, pkg=pkg, exe=exe, path=path), '/**:',
             '  ros__parameters:', '    use_sim_time: true  # the bench runs on the plant\'s sim clock']
    for name, value, text in rows:
        lines.append(f'    {name}: {_scalar(list(value) if isinstance(value, (list, tuple)) else value)}'
                     f'  # {" ".join(text.split())}')
    return '\n'.join(lines) + '\n'


SCENARIO_FILE = 'auv_sil/config/scenario.yaml'
_SCENARIO_HEADER = """# A scenario for `sil run --scenario FILE` / `sil experiment --scenario FILE` (auv_sil.sim.scenario.Scenario):
# the default scenario, i.e. the paper preset. Every default comes from the cores' typed parameters
# (auv_core.spec); generated by `python -m auv_sil.graph.node_config --write`, and
# tests/unit/test_param_sources.py fails if this file and Scenario() disagree."""


def render_scenario() -> str:
    """The text of the shipped default scenario file: every field, its default and meaning."""
    import dataclasses as _dc

    from auv_core.spec import spec_of
    from auv_sil.sim.scenario import Scenario

    lines = [_SCENARIO_HEADER, 'scenario:']
    values = Scenario().to_mapping()
    for f in _dc.fields(Scenario):
        sp = spec_of(Scenario, f.name)
        doc = ' '.join((sp.doc or f.name).split()) + (f' ({sp.unit})' if sp.unit else '')
        lines.append(f'  {f.name}: {_scalar(values[f.name])}  # {doc}')
    return '\n'.join(lines) + '\n'


def check(repo: pathlib.Path, *, write: bool = False) -> list[str]:
    """The shipped files that differ from the nodes' declarations and the default scenario
    (rewritten with ``write``)."""
    differ = []
    path = repo / SCENARIO_FILE
    text = render_scenario()
    if not path.is_file() or path.read_text() != text:
        differ.append(SCENARIO_FILE)
        if write:
            path.write_text(text)
    for role, rows in declared().items():
        path = shipped_path(role, repo)
        text = render(role, rows)
        if not path.is_file() or path.read_text() != text:
            differ.append(str(path.relative_to(repo)))
            if write:
                path.write_text(text)
    return differ


def scenario_parameter_file(values: dict[str, Any], out: pathlib.Path) -> pathlib.Path:
    """Write the parameter file of a scenario (mapping of scenario fields, ``preset`` key
    allowed) for a graph started by hand: one section per node name, as ``sil run`` sets
    them (``auv_sil.graph.runner.node_parameters``; the recorder's ``output`` is left for the user)."""
    from auv_sil.graph.runner import GraphOptions, node_parameters
    from auv_sil.sim.scenario import Scenario

    s = Scenario.from_mapping(values)
    params = node_parameters(s, bag_dir=pathlib.Path('bags', s.label), options=GraphOptions())
    doc = {name: {'ros__parameters': {k: v for k, v in p.items() if k != 'required_subscribers'}}
           for name, p in params.items()}
    out = pathlib.Path(out)
    out.write_text(f'# Node parameters of the scenario {s.label} (preset {s.preset}), keyed by node name:\n'
                   f'# tools/ros2run <pkg> <exe> --ros-args --params-file {out.name}\n'
                   + yaml.safe_dump(doc, sort_keys=False))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m auv_sil.graph.node_config --check | --write [--repo DIR]``."""
    parser = argparse.ArgumentParser(prog='auv_sil.graph.node_config', description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument('--check', action='store_true', help='exit 1 if a shipped file differs')
    group.add_argument('--write', action='store_true', help='rewrite the shipped files')
    group.add_argument('--dump', action='store_true', help='print every declared parameter as JSON')
    parser.add_argument('--repo', default=os.environ.get('AUV_SIL_REPO', str(pathlib.Path.cwd())))
    args = parser.parse_args(argv)
    if args.dump:
        import json
        print(json.dumps({role: {name: value for name, value, _ in rows} for role, rows in declared().items()}))
        return 0
    differ = check(pathlib.Path(args.repo), write=args.write)
    for path in differ:
        print(f'{"rewritten" if args.write else "differs from the node declarations"}: {path}')
    return 1 if differ and args.check else 0


if __name__ == '__main__':
    sys.exit(main())
