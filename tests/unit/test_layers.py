"""The packages' layers (tools/check_layers.py) and the controller's install closure.

The controller is what a vehicle installs: its closure (``colcon build --packages-up-to
auv_controller``) must hold no plant, sea, simulator, dask, foxglove or matplotlib.
"""
from __future__ import annotations

import importlib.util
import pathlib
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _checker():
    spec = importlib.util.spec_from_file_location('check_layers', ROOT / 'tools' / 'check_layers.py')
    module = importlib.util.module_from_spec(spec)
    sys.modules['check_layers'] = module
    spec.loader.exec_module(module)
    return module


check_layers = _checker()


def test_the_repository_keeps_its_layers():
    assert check_layers.check(ROOT) == []


def _copy(tmp_path: pathlib.Path) -> pathlib.Path:
    for pkg in check_layers.FIRST_PARTY:
        shutil.copytree(ROOT / pkg / pkg, tmp_path / pkg / pkg, ignore=shutil.ignore_patterns('__pycache__'))
    return tmp_path


def _append(path: pathlib.Path, text: str) -> None:
    path.write_text(path.read_text() + text)


@pytest.mark.parametrize('module, line, expected', [
    # the controller importing the plant: a vehicle would install the simulator
    ('auv_controller/auv_controller/laws.py', 'from auv_plant.model import Plant\n', 'auv_controller imports auv_plant.model'),
    # a pure core importing rclpy
    ('auv_controller/auv_controller/smc.py', 'import rclpy\n', 'rclpy in a pure core'),
    ('auv_core/auv_core/frames.py', 'from geometry_msgs.msg import Twist\n', 'geometry_msgs.msg in a pure core'),
    # the bag library importing the simulator
    ('auv_bag/auv_bag/reader.py', 'import auv_sil.sim.engine\n', 'auv_bag imports auv_sil.sim.engine'),
    # the simulation layer importing the graph, and anything importing the CLI
    ('auv_sil/auv_sil/sim/engine.py', 'from auv_sil.graph import runner\n', 'auv_sil.sim imports auv_sil.graph'),
    ('auv_sil/auv_sil/analysis/report.py', 'from auv_sil.cli.commands import main\n', 'only auv_sil.cli imports it'),
    # dask outside the sweeps, matplotlib in the recorder
    ('auv_sil/auv_sil/sim/scenario.py', 'import dask\n', 'dask imported in auv_sil.sim'),
    ('auv_recorder/auv_recorder/live.py', 'import matplotlib\n', 'matplotlib imported in auv_recorder'),
])
def test_a_forbidden_import_fails_the_check(tmp_path, module, line, expected):
    root = _copy(tmp_path)
    assert check_layers.check(root) == []
    _append(root / module, line)
    problems = check_layers.check(root)
    assert problems and all(p.startswith(module + ':') for p in problems), problems
    assert any(expected in p for p in problems), problems


def test_optional_and_type_checking_imports_are_not_uses(tmp_path):
    root = _copy(tmp_path)
    _append(root / 'auv_core/auv_core/frames.py',
            'import typing\nif typing.TYPE_CHECKING:\n    import rclpy\n'
            'def _f():\n    import rclpy  # optional dependency (a test)\n')
    assert check_layers.check(root) == []


def test_the_command_line_exits_1_on_a_broken_copy(tmp_path):
    root = _copy(tmp_path)
    _append(root / 'auv_controller/auv_controller/laws.py', 'import auv_waves\n')
    res = subprocess.run([sys.executable, str(ROOT / 'tools' / 'check_layers.py'), str(root)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 1
    assert res.stdout.count('\n') == 1 and 'auv_controller imports auv_waves' in res.stdout


# ---------------------------------------------------------------------- install closure
FORBIDDEN_IN_CONTROLLER_CLOSURE = {'auv_plant', 'auv_waves', 'auv_sil', 'auv_recorder', 'python3-matplotlib',
                                   'python3-dask-distributed-pip', 'python3-foxglove-sdk-pip'}


def _exec_depends(pkg: str) -> set[str]:
    tree = ET.parse(ROOT / pkg / 'package.xml')
    return {e.text.strip() for tag in ('depend', 'exec_depend') for e in tree.getroot().iter(tag)}


def manifest_closure(pkg: str) -> set[str]:
    """Every key reached from ``pkg``'s run dependencies through the workspace's manifests."""
    workspace = {p.name for p in ROOT.iterdir() if (p / 'package.xml').is_file()}
    seen: set[str] = set()
    todo = [pkg]
    while todo:
        name = todo.pop()
        for dep in _exec_depends(name):
            if dep not in seen:
                seen.add(dep)
                if dep in workspace:
                    todo.append(dep)
    return seen


def test_the_controller_closure_holds_no_simulator():
    closure = manifest_closure('auv_controller')
    assert {'auv_core', 'auv_io', 'auv_bag', 'rclpy'} <= closure
    assert not closure & FORBIDDEN_IN_CONTROLLER_CLOSURE, closure & FORBIDDEN_IN_CONTROLLER_CLOSURE


def test_the_recorder_closure_holds_no_simulator_dask_or_matplotlib():
    closure = manifest_closure('auv_recorder')
    assert 'python3-foxglove-sdk-pip' in closure
    assert not closure & (FORBIDDEN_IN_CONTROLLER_CLOSURE - {'python3-foxglove-sdk-pip'})


def test_colcon_packages_up_to_the_controller(tmp_path):
    """colcon itself resolves the same closure from the workspace (``--packages-up-to``);
    tests/integration/test_package_manifests.py builds it."""
    res = subprocess.run([sys.executable, '-m', 'colcon', '--log-base', str(tmp_path / 'log'), 'list', '--names-only', '--base-paths', str(ROOT / 'ros2_ws' / 'src'),
                          '--packages-up-to', 'auv_controller'], capture_output=True, text=True, timeout=120,
                         cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    names = set(res.stdout.split())
    assert names == {'auv_controller', 'auv_core', 'auv_io', 'auv_bag', 'auv_stab_msgs'}, names
