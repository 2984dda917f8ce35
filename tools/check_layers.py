"""Check the bench's layers: which package (and which part of ``auv_sil``) may import what.

The packages are cut by who installs them (``docs/explanation/architecture.md``):

=================  =====================================================================
package            may import (first party)
=================  =====================================================================
``auv_core``       nothing of the bench: the ROS-free vehicle description and utilities
``auv_bag``        ``auv_core``: the ROS-free bag library
``auv_io``         ``auv_core``, ``auv_bag``: the ROS I/O layer (contract, QoS, spinner)
``auv_waves``      ``auv_core``, ``auv_bag``, ``auv_io``
``auv_plant``      ``auv_core``, ``auv_bag``, ``auv_io``, ``auv_waves``
``auv_controller`` ``auv_core``, ``auv_bag``, ``auv_io``: never the plant, the sea or the
                   simulator, so a vehicle installs it alone
``auv_recorder``   ``auv_core``, ``auv_bag``, ``auv_io``: the vehicle-side recorder
``auv_sil``        everything
=================  =====================================================================

Inside ``auv_sil`` the subpackages are layered too: ``sim`` (scenario, engine) imports
no other subpackage; ``analysis`` only ``sim``; ``bounds`` (the best achievable) ``sim``
and ``analysis``; ``sweeps`` those; ``graph`` those and ``sweeps`` (the campaign compares its bags with the
in-process experiment); ``cli`` anything, and nothing imports ``cli``.

Third-party rules: ``rclpy`` (and the ROS message packages) never in a pure core (every
module except the nodes and the I/O layer); ``dask``/``distributed`` only in
``auv_sil.sweeps`` and ``auv_sil.cli``; ``matplotlib`` only in ``auv_sil.analysis``,
``auv_sil.sweeps`` and ``auv_sil.cli``; ``foxglove`` only in ``auv_recorder``.

An import on a line with the comment ``# optional dependency`` (a lazy import in the one
function that needs it) and imports under ``if TYPE_CHECKING:`` are not uses.

Usage: ``python tools/check_layers.py [REPO_ROOT]``: one line per forbidden import and
exit 1, or one line and exit 0. ``tests/unit/test_layers.py`` runs it, and runs it on a
broken copy to show that it fails.
"""

from __future__ import annotations

import ast
import pathlib
import sys
from dataclasses import dataclass

FIRST_PARTY = ('auv_core', 'auv_bag', 'auv_io', 'auv_waves', 'auv_plant', 'auv_controller', 'auv_recorder', 'auv_sil')

#: package -> the first-party packages it may import.
ALLOWED: dict[str, set[str]] = {
    'auv_core': set(),
    'auv_bag': {'auv_core'},
    'auv_io': {'auv_core', 'auv_bag'},
    'auv_waves': {'auv_core', 'auv_bag', 'auv_io'},
    'auv_plant': {'auv_core', 'auv_bag', 'auv_io', 'auv_waves'},
    'auv_controller': {'auv_core', 'auv_bag', 'auv_io'},
    'auv_recorder': {'auv_core', 'auv_bag', 'auv_io'},
    'auv_sil': set(FIRST_PARTY),
}

#: auv_sil subpackage -> the auv_sil subpackages it may import ('' = the top-level modules:
#: ``auv_sil.errors`` and the public API ``auv_sil/__init__``, which anything may import).
SIL_ALLOWED: dict[str, set[str]] = {
    'sim': set(),
    'analysis': {'sim'},
    'bounds': {'sim', 'analysis'},  # the best achievable: perfect-preview and causal bounds
    'sweeps': {'sim', 'analysis', 'bounds'},
    'graph': {'sim', 'analysis', 'bounds', 'sweeps'},  # the campaign's engine check runs the experiment
    'cli': {'sim', 'analysis', 'bounds', 'graph', 'sweeps'},
}

#: Modules that talk to ROS (nodes and the I/O layer); everything else is a pure core.
ROS_MODULES = {
    'auv_io': None,  # the whole package
    'auv_waves': {'wave_node'},
    'auv_plant': {'plant_node'},
    'auv_controller': {'controller_node'},
    'auv_recorder': None,
    'auv_sil': {'graph'},  # the graph subpackage starts and composes nodes
}
ROS_IMPORTS = {
    'rclpy',
    'rcl_interfaces',
    'rosgraph_msgs',
    'sensor_msgs',
    'nav_msgs',
    'geometry_msgs',
    'std_msgs',
    'builtin_interfaces',
    'auv_stab_msgs',
}

#: third-party module -> the (package, subpackage-or-None) places that may import it.
THIRD_PARTY_PLACES: dict[str, set[tuple[str, str | None]]] = {
    'dask': {('auv_sil', 'sweeps'), ('auv_sil', 'cli')},
    'distributed': {('auv_sil', 'sweeps'), ('auv_sil', 'cli')},
    'matplotlib': {('auv_sil', 'analysis'), ('auv_sil', 'sweeps'), ('auv_sil', 'cli')},
    'foxglove': {('auv_recorder', None)},
}


@dataclass(frozen=True)
class Import:
    module: str  # the imported module, dotted
    line: int


def imports_of(text: str) -> list[Import]:
    """Every absolute import of a module's source (also inside functions), except those on a
    ``# optional dependency`` line and those under ``if TYPE_CHECKING:``."""
    tree = ast.parse(text)
    lines = text.splitlines()
    skipped: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            test = node.test
            name = test.attr if isinstance(test, ast.Attribute) else getattr(test, 'id', '')
            if name == 'TYPE_CHECKING':
                for sub in node.body:
                    for inner in ast.walk(sub):
                        skipped.add(id(inner))
    out: list[Import] = []
    for node in ast.walk(tree):
        if id(node) in skipped or not isinstance(node, (ast.Import, ast.ImportFrom)):
            continue
        if '# optional dependency' in lines[node.lineno - 1]:
            continue
        if isinstance(node, ast.Import):
            out.extend(Import(a.name, node.lineno) for a in node.names)
        elif node.level == 0 and node.module:
            out.append(Import(node.module, node.lineno))
            if node.module in FIRST_PARTY:  # from auv_sil import sim -> auv_sil.sim
                out.extend(Import(f'{node.module}.{a.name}', node.lineno) for a in node.names)
    return out


def _place(pkg: str, rel: pathlib.Path) -> str | None:
    """The auv_sil subpackage of a module path relative to the package folder (None: top)."""
    parts = rel.parts
    return parts[0] if pkg == 'auv_sil' and len(parts) > 1 else None


def _is_ros_module(pkg: str, rel: pathlib.Path) -> bool:
    allowed = ROS_MODULES.get(pkg, set())
    if allowed is None:
        return True
    first = rel.parts[0].removesuffix('.py')
    return first in allowed


def check(root: pathlib.Path) -> list[str]:
    """The forbidden imports under ``root`` (one line each)."""
    problems: list[str] = []
    for pkg in FIRST_PARTY:
        src = root / pkg / pkg
        if not src.is_dir():
            problems.append(f'{pkg}: package folder {pkg}/{pkg} is missing')
            continue
        for path in sorted(src.rglob('*.py')):
            rel = path.relative_to(src)
            where = f'{pkg}/{pkg}/{rel.as_posix()}'
            sub = _place(pkg, rel)
            if sub is not None and sub not in SIL_ALLOWED:
                problems.append(
                    f'{where}: auv_sil.{sub} is not a declared layer of auv_sil '
                    f'(tools/check_layers.py SIL_ALLOWED: {", ".join(SIL_ALLOWED)})'
                )
                continue
            for imp in imports_of(path.read_text(encoding='utf-8')):
                top = imp.module.split('.')[0]
                at = f'{where}:{imp.line}'
                if top in FIRST_PARTY and top != pkg and top not in ALLOWED[pkg]:
                    problems.append(
                        f'{at}: {pkg} imports {imp.module}; allowed: '
                        f'{", ".join(sorted(ALLOWED[pkg])) or "no other bench package"}'
                    )
                if pkg == 'auv_sil' and top == 'auv_sil' and sub is not None:
                    parts = imp.module.split('.')
                    target = parts[1] if len(parts) > 1 else ''
                    if target in SIL_ALLOWED and target != sub and target not in SIL_ALLOWED.get(sub, set()):
                        problems.append(
                            f'{at}: auv_sil.{sub} imports {imp.module}; allowed: auv_sil.'
                            + ', auv_sil.'.join(sorted(SIL_ALLOWED.get(sub, set())) or ['errors'])
                        )
                if pkg == 'auv_sil' and top == 'auv_sil' and sub != 'cli' and imp.module.startswith('auv_sil.cli'):
                    problems.append(f'{at}: {imp.module} is the command line: only auv_sil.cli imports it')
                if top in ROS_IMPORTS and not _is_ros_module(pkg, rel):
                    problems.append(
                        f'{at}: {imp.module} in a pure core ({where}); only the nodes and the I/O layer import ROS'
                    )
                places = THIRD_PARTY_PLACES.get(top)
                if places is not None and (pkg, sub) not in places and (pkg, None) not in places:
                    allowed = ', '.join(p if s is None else f'{p}.{s}' for p, s in sorted(places, key=str))
                    problems.append(f'{at}: {top} imported in {pkg}{"." + sub if sub else ""}; allowed in: {allowed}')
    return problems


def main(argv: list[str]) -> int:
    root = pathlib.Path(argv[1] if len(argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    problems = check(root)
    for line in problems:
        print(f'check_layers: {line}')
    if problems:
        return 1
    print(f'check_layers: the imports of {len(FIRST_PARTY)} packages keep their layers')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv))
