"""Repair the CMake export files of the ROS 2 Jazzy PyPI message wheels, in this venv only.

The wheels' ``share/*/cmake/export_*__rosidl_generator_pyExport.cmake`` files name the
wheel builder's Python and numpy include directories
(``/opt/python/cp311-cp311/include/python3.11`` and
``/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include``). CMake then
fails with "includes non-existent path" when a package such as ``auv_stab_msgs`` depends
on them. This rewrites both paths to this interpreter's include directory and this
venv's numpy include directory. Running it again changes nothing (idempotent), and it
only ever writes files under ``sys.prefix`` (the venv).

Usage: ``<venv>/bin/python tools/fix_wheel_cmake.py``; prints one line with the count of
files fixed.
"""
from __future__ import annotations

import pathlib
import sys
import sysconfig

import numpy

BUILDER_PY_INCLUDE = '/opt/python/cp311-cp311/include/python3.11'
BUILDER_NUMPY_INCLUDE = '/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include'


def main() -> int:
    prefix = pathlib.Path(sys.prefix)
    if sys.prefix == sys.base_prefix:
        print('fix_wheel_cmake: refusing to run outside a virtual environment', file=sys.stderr)
        return 2
    py_include = sysconfig.get_paths()['include']
    np_include = numpy.get_include()
    for need in (py_include, np_include):
        if not pathlib.Path(need, 'Python.h' if need == py_include else 'numpy').exists():
            print(f'fix_wheel_cmake: include directory {need} is missing', file=sys.stderr)
            return 2
    fixed = 0
    for path in sorted(prefix.glob('share/*/cmake/*.cmake')):
        text = path.read_text()
        if '/opt/python/cp311-cp311' not in text:
            continue
        new = text.replace(BUILDER_NUMPY_INCLUDE, np_include).replace(BUILDER_PY_INCLUDE, py_include)
        if new != text:
            path.write_text(new)
            fixed += 1
    print(f'fix_wheel_cmake: {fixed} CMake export file(s) rewritten under {prefix.name}/share')
    return 0


if __name__ == '__main__':
    sys.exit(main())
