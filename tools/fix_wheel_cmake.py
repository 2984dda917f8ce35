"""Repair the CMake export files of the ROS 2 Jazzy PyPI message wheels, in this venv only.

The wheels' ``share/*/cmake/export_*__rosidl_generator_pyExport.cmake`` files name the
wheel builder's Python and numpy include directories
(``/opt/python/cp311-cp311/include/python3.11`` and
``/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include``). CMake then
fails with "includes non-existent path" when a package such as ``auv_stab_msgs`` depends
on them. This rewrites both paths to this interpreter's include directory and this
venv's numpy include directory. Running it again changes nothing (idempotent), and it
only ever writes files under ``sys.prefix`` (the venv).

After the rewrite it scans the files again: if any CMake file still names a path of the
wheel builder (``/opt/python/cp311-cp311``, e.g. a new wheel that names another of its
directories), it prints one line naming the file and exits 1, so that the set-up stops here
and not later in a CMake error.

Usage: ``<venv>/bin/python tools/fix_wheel_cmake.py [--prefix DIR]``; prints one line with
the count of files fixed. ``--prefix`` works on another tree (the tests use it); without it
the tree is the running venv, and outside a venv it refuses to run.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import sysconfig

BUILDER_ROOT = '/opt/python/cp311-cp311'
BUILDER_PY_INCLUDE = BUILDER_ROOT + '/include/python3.11'
BUILDER_NUMPY_INCLUDE = BUILDER_ROOT + '/lib/python3.11/site-packages/numpy/_core/include'


def cmake_files(prefix: pathlib.Path) -> list[pathlib.Path]:
    """The CMake files of every package installed under ``prefix``."""
    return sorted(prefix.glob('share/*/cmake/*.cmake'))


def fix_tree(prefix: pathlib.Path, py_include: str, np_include: str) -> tuple[int, list[pathlib.Path]]:
    """Rewrite the two builder paths under ``prefix``; (files rewritten, files still naming the builder)."""
    fixed = 0
    for path in cmake_files(prefix):
        text = path.read_text()
        if BUILDER_ROOT not in text:
            continue
        new = text.replace(BUILDER_NUMPY_INCLUDE, np_include).replace(BUILDER_PY_INCLUDE, py_include)
        if new != text:
            path.write_text(new)
            fixed += 1
    left = [path for path in cmake_files(prefix) if BUILDER_ROOT in path.read_text()]
    return fixed, left


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--prefix', type=pathlib.Path, default=None, help='tree to fix (default: the running venv)')
    args = parser.parse_args(argv)
    if args.prefix is None:
        if sys.prefix == sys.base_prefix:
            print('fix_wheel_cmake: error: refusing to run outside a virtual environment', file=sys.stderr)
            return 2
        prefix = pathlib.Path(sys.prefix)
    else:
        prefix = args.prefix
    import numpy  # the venv's numpy: its include directory replaces the builder's

    py_include = sysconfig.get_paths()['include']
    np_include = numpy.get_include()
    for need, marker in ((py_include, 'Python.h'), (np_include, 'numpy')):
        if not pathlib.Path(need, marker).exists():
            print(f'fix_wheel_cmake: error: include directory {need} is missing', file=sys.stderr)
            return 2
    fixed, left = fix_tree(prefix, py_include, np_include)
    if left:
        more = f' (and {len(left) - 1} more)' if len(left) > 1 else ''
        print(
            f'fix_wheel_cmake: error: {left[0]} still names the wheel builder path {BUILDER_ROOT}{more}',
            file=sys.stderr,
        )
        return 1
    print(f'fix_wheel_cmake: {fixed} CMake export file(s) rewritten under {prefix.name}/share')
    return 0


if __name__ == '__main__':
    sys.exit(main())
