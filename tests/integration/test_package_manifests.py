"""Every package.xml declares what its package imports and nothing else (tools/check_package_manifests.py).

The checker runs on the real workspace, and on broken copies of it in tmp_path to show that each
kind of mistake is reported: a missing declaration, an unused one, an undeclared test import,
a library without a rosdep key, and a build dependency of the interface package. The last test
builds one package with `colcon build --packages-up-to` into a temporary base, to show that the
declarations are enough for colcon to build what the package needs.
"""
from __future__ import annotations

import importlib.util
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location('check_package_manifests', ROOT / 'tools' / 'check_package_manifests.py')
cpm = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = cpm  # (dataclasses look their module up there)
_spec.loader.exec_module(cpm)

PACKAGES = sorted(cpm.workspace_packages(ROOT))


def test_the_workspace_has_its_nine_packages() -> None:
    assert PACKAGES == sorted(['auv_stab_msgs', 'auv_core', 'auv_bag', 'auv_io', 'auv_waves', 'auv_plant',
                               'auv_controller', 'auv_recorder', 'auv_sil'])


def test_every_package_xml_matches_the_imports_of_its_package() -> None:
    problems = cpm.check_workspace(ROOT)
    assert problems == [], '\n' + '\n'.join(problems)


@pytest.mark.parametrize('pkg', PACKAGES)
def test_catkin_pkg_accepts_the_package_xml(pkg: str) -> None:
    from catkin_pkg.package import parse_package

    warnings: list[str] = []
    package = parse_package(str(ROOT / pkg / 'package.xml'), warnings=warnings)
    package.validate(warnings=warnings)
    assert package.name == pkg and warnings == []


@pytest.fixture
def ws(tmp_path: pathlib.Path) -> pathlib.Path:
    """A copy of the workspace's packages (sources and manifests) to break."""
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns('__pycache__'))
    assert cpm.check_workspace(tmp_path) == []
    return tmp_path


def edit(path: pathlib.Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, f'{old!r} not in {path}'
    path.write_text(text.replace(old, new, 1))


def test_a_missing_declaration_is_reported(ws: pathlib.Path) -> None:
    edit(ws / 'auv_controller' / 'package.xml', '  <exec_depend>nav_msgs</exec_depend>\n', '')
    problems = cpm.check_workspace(ws)
    assert len(problems) == 1 and 'auv_controller uses nav_msgs (auv_controller/' in problems[0], problems


def test_a_missing_python_library_is_reported_with_its_rosdep_key(ws: pathlib.Path) -> None:
    edit(ws / 'auv_sil' / 'package.xml', '  <exec_depend>python3-matplotlib</exec_depend>\n', '')
    problems = cpm.check_workspace(ws)
    assert len(problems) == 1 and 'auv_sil uses python3-matplotlib (auv_sil/analysis/plots.py' in problems[0], problems


def test_an_unused_declaration_is_reported(ws: pathlib.Path) -> None:
    edit(ws / 'auv_plant' / 'package.xml', '  <exec_depend>python3-numpy</exec_depend>\n',
         '  <exec_depend>python3-numpy</exec_depend>\n  <exec_depend>python3-scipy</exec_depend>\n')
    problems = cpm.check_workspace(ws)
    assert problems == ['auv_plant/package.xml: auv_plant declares <exec_depend>python3-scipy</exec_depend> '
                        'but nothing in it uses python3-scipy'], problems


def test_a_test_import_needs_a_test_depend_and_an_unused_test_depend_is_reported(ws: pathlib.Path) -> None:
    test_dir = ws / 'auv_waves' / 'test'
    test_dir.mkdir()
    (test_dir / 'test_sea.py').write_text('import pytest\n\nfrom auv_waves import sea\n')
    problems = cpm.check_workspace(ws)
    assert len(problems) == 1 and 'auv_waves tests use python3-pytest (test/test_sea.py:1)' in problems[0], problems
    edit(ws / 'auv_waves' / 'package.xml', '  <export>', '  <test_depend>python3-pytest</test_depend>\n\n  <export>')
    assert cpm.check_workspace(ws) == []
    (test_dir / 'test_sea.py').unlink()
    problems = cpm.check_workspace(ws)
    assert len(problems) == 1 and '<test_depend>python3-pytest</test_depend> but no test' in problems[0], problems


def test_a_library_without_a_rosdep_key_is_reported(ws: pathlib.Path) -> None:
    edit(ws / 'auv_waves' / 'auv_waves' / 'sea.py', 'import numpy', 'import some_new_library\nimport numpy')
    problems = cpm.check_workspace(ws)
    assert len(problems) == 1 and "imports 'some_new_library'" in problems[0] and 'IMPORT_KEYS' in problems[0]


def test_a_type_named_in_code_counts_but_one_in_a_docstring_does_not(ws: pathlib.Path) -> None:
    path = ws / 'auv_waves' / 'auv_waves' / 'sea.py'
    path.write_text(path.read_text() + '\n\ndef _f():\n    """Returns a ``diagnostic_msgs/msg/KeyValue``."""\n')
    assert cpm.check_workspace(ws) == []
    path.write_text(path.read_text() + "\n\nTYPE = 'diagnostic_msgs/msg/KeyValue'\n")
    problems = cpm.check_workspace(ws)
    assert len(problems) == 1 and 'auv_waves uses diagnostic_msgs' in problems[0], problems


def test_the_interface_package_needs_its_build_and_run_dependencies(ws: pathlib.Path) -> None:
    edit(ws / 'auv_stab_msgs' / 'package.xml', '  <depend>std_msgs</depend>\n', '')
    problems = cpm.check_workspace(ws)
    assert len(problems) == 2, problems
    assert 'auv_stab_msgs uses std_msgs' in problems[0] and 'needs std_msgs to build' in problems[1], problems
    edit(ws / 'auv_stab_msgs' / 'package.xml', '  <buildtool_depend>rosidl_default_generators</buildtool_depend>\n',
         '  <buildtool_depend>rosidl_default_generators</buildtool_depend>\n  <depend>std_msgs</depend>\n'
         '  <build_depend>geometry_msgs</build_depend>\n')
    problems = cpm.check_workspace(ws)
    assert problems == ['auv_stab_msgs/package.xml: auv_stab_msgs declares <build_depend>geometry_msgs</build_depend> '
                        'but nothing in it builds with geometry_msgs'], problems


def test_the_command_line_exits_nonzero_with_one_line_per_problem(ws: pathlib.Path) -> None:
    edit(ws / 'auv_controller' / 'package.xml', '  <exec_depend>nav_msgs</exec_depend>\n', '')
    edit(ws / 'auv_controller' / 'package.xml', '  <exec_depend>sensor_msgs</exec_depend>\n', '')
    res = subprocess.run([sys.executable, str(ROOT / 'tools' / 'check_package_manifests.py'), str(ws)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 1
    assert len(res.stderr.splitlines()) == 2, res.stderr
    res = subprocess.run([sys.executable, str(ROOT / 'tools' / 'check_package_manifests.py'), str(ROOT)],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr


@pytest.mark.skipif(sys.prefix == sys.base_prefix, reason='needs the project venv (colcon, the ROS wheels)')
def test_colcon_builds_what_auv_controller_needs_from_a_clean_base(tmp_path: pathlib.Path) -> None:
    """`colcon build --packages-up-to auv_controller` on a clean build/install base builds exactly the
    packages auv_controller needs: the interface package with CMake, auv_core, auv_bag and auv_io, and
    no plant, sea, recorder or simulator (a vehicle installs the controller alone).

    About 50 s of CPU, most of it the interface package's CMake build (70-90 s of wall time on the
    shared 2-core machine at load 4-8)."""
    venv = pathlib.Path(sys.prefix)
    env = dict(os.environ, AMENT_PREFIX_PATH=str(venv), CMAKE_PREFIX_PATH=str(venv),
               PATH=f'{venv / "bin"}{os.pathsep}{os.environ.get("PATH", "")}')
    base = tmp_path / 'colcon'
    cmd = [sys.executable, '-m', 'colcon', '--log-base', str(base / 'log'), 'build',
           '--base-paths', *[str(ROOT / p) for p in PACKAGES],
           '--build-base', str(base / 'build'), '--install-base', str(base / 'install'),
           '--packages-up-to', 'auv_controller', '--event-handlers', 'console_direct-', 'summary+',
           '--cmake-args', f'-DPython3_EXECUTABLE={sys.executable}', '-DBUILD_TESTING=OFF']
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    built = sorted(p.name for p in (base / 'install').iterdir() if p.is_dir())
    assert built == ['auv_bag', 'auv_controller', 'auv_core', 'auv_io', 'auv_stab_msgs'], built
