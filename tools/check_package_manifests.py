"""Check that every package.xml of the workspace declares what its package uses, and only that.

A package *uses*:

* for an ``ament_python`` package, every top-level module its Python files import (``import
  x``, ``from x import y``, ``importlib.import_module('x...')``), other than the standard
  library, the package itself and relative imports, plus every ROS interface package whose
  type it names in code (a string such as ``'sensor_msgs/msg/Imu'`` or
  ``'nav_msgs/Odometry'``, outside docstrings: the type is resolved by name at run time).
  An import on a line that carries the comment ``# optional dependency`` (a lazy import
  inside the one function that needs it, e.g. the bag reader's rclpy decoding) is left out.
  ``setup.py`` is left out: its ``setuptools`` comes with the ``ament_python`` build type.
  Files under ``<pkg>/test/`` give the test uses;
* for an ``ament_cmake`` package, every ``find_package(X)`` of its ``CMakeLists.txt`` and every
  package named in a field type of its ``msg/*.msg`` files (build uses), and every
  ``ament_export_dependencies(X)`` and those field packages again (run uses).

It then compares them with the declarations, failing both ways:

* ``depend`` and ``exec_depend`` must cover the run uses, ``depend``, ``build_depend`` and
  ``buildtool_depend`` the build uses, ``test_depend`` (or a run declaration) the test uses;
* a declaration that nothing uses is reported as unused.

A Python import maps to a rosdep key: a ROS package (one of the workspace or one in the ament
index of ``AMENT_PREFIX_PATH``) is its own key; a Python library is looked up in
:data:`IMPORT_KEYS`. An import of a library missing from that table is reported too, so a new
library gets its key chosen deliberately. Keys that the ROS rosdep database lacks are defined in
``tools/rosdep.yaml``.

Usage: ``python tools/check_package_manifests.py [REPO_ROOT]``: one line per problem, exit 1 if
there is any, else one line and exit 0.
"""

from __future__ import annotations

import ast
import functools
import os
import pathlib
import re
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

#: Python import name -> rosdep key. The keys are those of ros/rosdistro's rosdep/python.yaml
#: where one exists; ``tools/rosdep.yaml`` defines the others (python3-zstandard, python3-lz4,
#: python3-mcap-pip, python3-foxglove-sdk-pip, python3-dask-distributed-pip, python3-osqp-pip), as a stock ROS 2 Jazzy
#: rosdep database has no key for them.
IMPORT_KEYS: dict[str, str] = {
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib',
    'pytest': 'python3-pytest',
    'zstandard': 'python3-zstandard',
    'lz4': 'python3-lz4',
    'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'mcap-ros2-support',
    'numba': 'python3-numba',
    'websockets': 'python3-websockets',
    'foxglove': 'python3-foxglove-sdk-pip',
    'dask': 'python3-dask-distributed-pip',
    'distributed': 'python3-dask-distributed-pip',
    'osqp': 'python3-osqp-pip',
}

#: The workspace's packages: the directories of the repository root that hold a package.xml.
RUN_TAGS = ('depend', 'exec_depend')
BUILD_TAGS = ('depend', 'build_depend', 'buildtool_depend')
ALL_TAGS = (
    'depend',
    'build_depend',
    'buildtool_depend',
    'build_export_depend',
    'exec_depend',
    'test_depend',
    'doc_depend',
)

_TYPE_STRING = re.compile(r'^([a-z][a-z0-9_]*)/(?:(?:msg|srv|action)/)?[A-Z][A-Za-z0-9]*$')
_CMAKE_CALL = re.compile(r'\b(find_package|ament_export_dependencies)\s*\(([^)]*)\)', re.S)
_CMAKE_KEYWORDS = {'REQUIRED', 'QUIET', 'COMPONENTS', 'CONFIG', 'MODULE', 'EXACT', 'NO_MODULE'}


@dataclass
class Uses:
    """What a package's sources need, each name with one place that needs it (for the message)."""

    run: dict[str, str] = field(default_factory=dict)
    build: dict[str, str] = field(default_factory=dict)
    test: dict[str, str] = field(default_factory=dict)


def workspace_packages(root: pathlib.Path) -> dict[str, pathlib.Path]:
    """Package name -> directory, for each ``<root>/<dir>/package.xml``."""
    out = {}
    for xml in sorted(root.glob('*/package.xml')):
        name = ET.parse(xml).getroot().findtext('name', '').strip()
        out[name] = xml.parent
    return out


def ament_index_packages(prefixes: list[str]) -> set[str]:
    """Names registered in the ament index of each prefix (``share/ament_index/.../packages``)."""
    names: set[str] = set()
    for prefix in prefixes:
        index = pathlib.Path(prefix, 'share', 'ament_index', 'resource_index', 'packages')
        if index.is_dir():
            names.update(p.name for p in index.iterdir())
    return names


def python_uses(path: pathlib.Path, ros_packages: set[str]) -> dict[str, str]:
    """Top-level module or ROS package -> ``file:line`` of its first use in one Python file."""
    found = _python_uses(path.read_text(encoding='utf-8'), frozenset(ros_packages))
    return {module: f'{path.name}:{line}' for module, line in found.items()}


@functools.lru_cache(maxsize=512)
def _python_uses(text: str, ros_packages: frozenset[str]) -> dict[str, int]:
    tree = ast.parse(text)
    docstrings: set[int] = set()
    found: dict[str, int] = {}

    lines = text.splitlines()

    def add(name: str, node: ast.AST) -> None:
        if '# optional dependency' in lines[node.lineno - 1]:
            return  # a lazy import for an optional feature, not a run use
        found.setdefault(name.split('.')[0], node.lineno)

    for node in ast.walk(tree):  # breadth first: a docstring's owner comes before the docstring
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docstrings.add(id(body[0].value))
        elif isinstance(node, ast.Import):
            for alias in node.names:
                add(alias.name, node)
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0 and node.module:
                add(node.module, node)
        elif isinstance(node, ast.Call):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, 'id', '')
            if (
                name == 'import_module'
                and node.args
                and isinstance(node.args[0], ast.Constant)
                and isinstance(node.args[0].value, str)
            ):
                add(node.args[0].value, node)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
            match = _TYPE_STRING.match(node.value)
            if match and match.group(1) in ros_packages:
                add(match.group(1), node)
    return found


def _cmake_names(text: str, command: str) -> list[str]:
    text = re.sub(r'#.*', '', text)
    names = []
    for cmd, args in _CMAKE_CALL.findall(text):
        if cmd == command:
            words = args.split()
            if command == 'find_package':
                words = words[:1]
            names += [w for w in words if w not in _CMAKE_KEYWORDS and not w.startswith('$')]
    return names


def msg_field_packages(pkg_dir: pathlib.Path) -> dict[str, str]:
    """Packages named in the field types of ``msg/*.msg`` (``std_msgs/Header header``)."""
    out: dict[str, str] = {}
    for msg in sorted(pkg_dir.glob('msg/*.msg')):
        for lineno, line in enumerate(msg.read_text(encoding='utf-8').splitlines(), 1):
            words = line.split('#', 1)[0].split()
            if words and '/' in words[0]:
                out.setdefault(words[0].split('/')[0], f'{msg.name}:{lineno}')
    return out


def package_uses(name: str, pkg_dir: pathlib.Path, ros_packages: set[str]) -> Uses:
    """What the sources of one package use (see the module docstring)."""
    uses = Uses()
    cmake = pkg_dir / 'CMakeLists.txt'
    if cmake.is_file():
        text = cmake.read_text(encoding='utf-8')
        fields = msg_field_packages(pkg_dir)
        for dep in _cmake_names(text, 'find_package'):
            uses.build.setdefault(dep, 'CMakeLists.txt find_package')
        for dep in _cmake_names(text, 'ament_export_dependencies'):
            uses.run.setdefault(dep, 'CMakeLists.txt ament_export_dependencies')
        for dep, where in fields.items():
            uses.build.setdefault(dep, where)
            uses.run.setdefault(dep, where)
    std = set(sys.stdlib_module_names)
    for path in sorted(pkg_dir.rglob('*.py')):
        rel = path.relative_to(pkg_dir)
        if rel == pathlib.Path('setup.py') or '__pycache__' in rel.parts:
            continue
        target = uses.test if rel.parts[0] == 'test' else uses.run
        for module, where in python_uses(path, ros_packages).items():
            if module in std or module == name:
                continue
            target.setdefault(module, f'{rel.parent / where}' if len(rel.parts) > 1 else where)
    return uses


def declarations(pkg_dir: pathlib.Path) -> dict[str, set[str]]:
    """Tag -> declared keys, for each dependency tag of package.xml."""
    root = ET.parse(pkg_dir / 'package.xml').getroot()
    return {tag: {(e.text or '').strip() for e in root.findall(tag)} for tag in ALL_TAGS}


def check_package(name: str, pkg_dir: pathlib.Path, ros_packages: set[str]) -> list[str]:
    """One line per problem of one package's package.xml."""
    problems: list[str] = []
    decl = declarations(pkg_dir)
    uses = package_uses(name, pkg_dir, ros_packages)
    xml = f'{pkg_dir.name}/package.xml'

    def key(module: str, where: str) -> str | None:
        if module in ros_packages:
            return module
        if module in IMPORT_KEYS:
            return IMPORT_KEYS[module]
        problems.append(
            f'{xml}: {name} imports {module!r} ({where}), a library with no rosdep key in '
            f'IMPORT_KEYS of tools/check_package_manifests.py: add its key there and declare it'
        )
        return None

    def keyed(used: dict[str, str]) -> dict[str, str]:
        out = {}
        for module, where in used.items():
            k = key(module, where)
            if k is not None:
                out.setdefault(k, where)
        return out

    run, build, test = keyed(uses.run), keyed(uses.build), keyed(uses.test)
    declared_run = decl['depend'] | decl['exec_depend'] | decl['build_export_depend']
    declared_build = decl['depend'] | decl['build_depend'] | decl['buildtool_depend']
    for k, where in sorted(run.items()):
        if k not in declared_run:
            problems.append(
                f'{xml}: {name} uses {k} ({where}) but does not declare it (<exec_depend>{k}</exec_depend>)'
            )
    for k, where in sorted(build.items()):
        if k not in declared_build:
            problems.append(
                f'{xml}: {name} needs {k} to build ({where}) but does not declare it '
                f'(<depend>, <build_depend> or <buildtool_depend>)'
            )
    for k, where in sorted(test.items()):
        if k not in declared_run and k not in decl['test_depend']:
            problems.append(
                f'{xml}: {name} tests use {k} ({where}) but it is not declared (<test_depend>{k}</test_depend>)'
            )
    for tag in ('exec_depend', 'build_export_depend'):
        for k in sorted(decl[tag] - set(run)):
            problems.append(f'{xml}: {name} declares <{tag}>{k}</{tag}> but nothing in it uses {k}')
    for tag in ('build_depend', 'buildtool_depend'):
        for k in sorted(decl[tag] - set(build)):
            problems.append(f'{xml}: {name} declares <{tag}>{k}</{tag}> but nothing in it builds with {k}')
    for k in sorted(decl['depend'] - set(run) - set(build)):
        problems.append(f'{xml}: {name} declares <depend>{k}</depend> but nothing in it uses {k}')
    for k in sorted(decl['test_depend'] - set(test)):
        problems.append(
            f'{xml}: {name} declares <test_depend>{k}</test_depend> but no test of it ({pkg_dir.name}/test/) uses {k}'
        )
    return problems


def check_workspace(root: pathlib.Path, prefixes: list[str] | None = None) -> list[str]:
    """One line per problem over every package of the workspace at ``root``."""
    packages = workspace_packages(root)
    if prefixes is None:
        prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p] or [sys.prefix]
    ros_packages = ament_index_packages(prefixes) | set(packages)
    problems: list[str] = []
    for name, pkg_dir in packages.items():
        problems += check_package(name, pkg_dir, ros_packages)
    return problems


def main(argv: list[str]) -> int:
    root = pathlib.Path(argv[1] if len(argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    problems = check_workspace(root)
    for line in problems:
        print(f'check_package_manifests: {line}', file=sys.stderr)
    if problems:
        return 1
    print(f'check_package_manifests: {len(workspace_packages(root))} package.xml files match their imports')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
