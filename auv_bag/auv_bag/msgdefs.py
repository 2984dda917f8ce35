"""ROS 2 message definitions as rosbag2 (Jazzy) stores them in an MCAP schema.

rosbag2's recorder stores, for each topic type, one MCAP Schema record with encoding
``ros2msg`` whose data is the *concatenated* message definition built by
``rosbag2_cpp::LocalMessageDefinitionSource::get_full_text``
(``rosbag2_cpp/src/rosbag2_cpp/message_definitions/local_message_definition_source.cpp``):

1. the root type's ``.msg`` file, byte for byte;
2. then, depth first, for every dependency not seen before (the dependencies of one
   ``.msg`` text visited in sorted order, as they come out of a ``std::set``)::

       "\\n" + "=" * 80 + "\\n" + "MSG: " + <dependency as written> + "\\n" + <its .msg text>

   where <dependency as written> is the field type as it appears in the ``.msg`` file
   (``geometry_msgs/Vector3``), or ``<package of the referring file>/<Type>`` for a
   same-package relative name (``Header header`` inside ``std_msgs`` gives
   ``std_msgs/Header``).

Field types are found with rosbag2's own regular expression
``(?:^|\\n)\\s*([a-zA-Z0-9_/]+)(?:\\[[^\\]]*\\])?\\s+`` and its list of primitive types.
Comment lines, constant lines (``uint8 FOO=1``), arrays (``T[]``, ``T[3]``, ``T[<=3]``) and
bounded strings (``string<=8``) need no special case there. This module differs from
rosbag2 only where rosbag2 would fail: ``wstring`` is a primitive, and the ROS 1 style
builtins ``time`` / ``duration`` resolve to ``builtin_interfaces/Time`` /
``builtin_interfaces/Duration``.

``.msg`` files are looked up as ``<prefix>/share/<pkg>/msg/<Type>.msg`` for every prefix on
``AMENT_PREFIX_PATH`` (as ``ament_index_cpp::get_package_share_directory`` does), then in
``sys.prefix`` (a venv with ROS wheels is a prefix), then in the prefix of the installed
Python package ``<pkg>`` (found without importing it). Texts and full definitions are
cached per process.

This module never imports rclpy.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from .errors import DefinitionNotFoundError, TypeNameError

__all__ = [
    'MessageDefinition',
    'SEPARATOR',
    'clear_caches',
    'find_interface_file',
    'full_definition',
    'message_definition',
    'parse_type_name',
    'type_description_hash',
]

#: The line rosbag2 puts between two definitions (80 '=' characters).
SEPARATOR = '=' * 80

#: Schema encoding of a ``.msg`` based definition (MCAP well-known schema encoding).
SCHEMA_ENCODING_ROS2MSG = 'ros2msg'

# rosbag2's MSG_FIELD_TYPE_REGEX, verbatim.
_MSG_FIELD_TYPE_RE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')

# rosbag2's PRIMITIVE_TYPES plus wstring (rosbag2 would look for "<pkg>/wstring").
_PRIMITIVE_TYPES = frozenset(
    {
        'bool',
        'byte',
        'char',
        'float32',
        'float64',
        'int8',
        'uint8',
        'int16',
        'uint16',
        'int32',
        'uint32',
        'int64',
        'uint64',
        'string',
        'wstring',
    }
)

# ROS 1 builtins, still accepted by rosidl's .msg parser on some paths.
_BUILTIN_ALIASES = {
    'time': 'builtin_interfaces/Time',
    'duration': 'builtin_interfaces/Duration',
}

_ROS_NAME = r'[a-zA-Z][a-zA-Z0-9_]*'
_TWO_PART_RE = re.compile(rf'^({_ROS_NAME})/({_ROS_NAME})$')
_THREE_PART_RE = re.compile(rf'^({_ROS_NAME})/({_ROS_NAME})/({_ROS_NAME})$')

_MAX_DEPTH = 50  # rosbag2's ROSBAG2_CPP_LOCAL_MESSAGE_DEFINITION_SOURCE_MAX_RECURSION_DEPTH


@dataclass(frozen=True)
class MessageDefinition:
    """The schema rosbag2 writes for one topic type.

    Attributes:
        type_name: the full type name, ``pkg/msg/Type``.
        schema_name: the MCAP schema name rosbag2 uses (the type name, ``pkg/msg/Type``).
        encoding: the MCAP schema encoding, ``ros2msg``.
        text: the concatenated definition (see the module docstring).
        dependencies: the dependency names in the order their ``MSG:`` sections appear.
        type_description_hash: the ``RIHS01_...`` hash from the type's ``.json`` type
            description next to the ``.msg`` file, or ``""`` where there is none.
    """

    type_name: str
    schema_name: str
    encoding: str
    text: str
    dependencies: tuple[str, ...]
    type_description_hash: str


def parse_type_name(type_name: str) -> tuple[str, str, str]:
    """Split ``pkg/msg/Type`` or ``pkg/Type`` into ``(pkg, namespace, Type)``.

    Raises:
        TypeNameError: the name is not of either form.
    """
    match = _TWO_PART_RE.match(type_name)
    if match:
        return match.group(1), 'msg', match.group(2)
    match = _THREE_PART_RE.match(type_name)
    if match:
        return match.group(1), match.group(2), match.group(3)
    raise TypeNameError(f"type name {type_name!r} is not of the form 'pkg/msg/Type' or 'pkg/Type'")


def _package_prefix_from_python(pkg: str) -> Path | None:
    """The install prefix of the Python package ``pkg``, found without importing it."""
    try:
        spec = importlib.util.find_spec(pkg)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    for location in spec.submodule_search_locations:
        path = Path(location).resolve()
        # <prefix>/lib/pythonX.Y/site-packages/<pkg>  (or local/lib/..., dist-packages)
        for parent in path.parents:
            if parent.name in ('lib', 'lib64'):
                return parent.parent
    return None


def _candidate_prefixes(pkg: str) -> list[Path]:
    prefixes: list[Path] = []
    for entry in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if entry:
            prefixes.append(Path(entry))
    prefixes.append(Path(sys.prefix))
    from_python = _package_prefix_from_python(pkg)
    if from_python is not None:
        prefixes.append(from_python)
    seen: set[Path] = set()
    unique: list[Path] = []
    for prefix in prefixes:
        if prefix not in seen:
            seen.add(prefix)
            unique.append(prefix)
    return unique


def find_interface_file(type_name: str, *, extension: str = '.msg') -> Path:
    """The path of the interface file of ``type_name`` (``pkg/msg/Type`` or ``pkg/Type``).

    Raises:
        TypeNameError: the name is malformed.
        DefinitionNotFoundError: no prefix holds ``share/<pkg>/<ns>/<Type><extension>``.
    """
    pkg, namespace, name = parse_type_name(type_name)
    prefixes = _candidate_prefixes(pkg)
    for prefix in prefixes:
        path = prefix / 'share' / pkg / namespace / f'{name}{extension}'
        if path.is_file():
            return path
    searched = os.pathsep.join(str(p) for p in prefixes)
    raise DefinitionNotFoundError(
        f'no share/{pkg}/{namespace}/{name}{extension} for type {type_name!r} '
        f'under any prefix ({searched}); source the workspace or set AMENT_PREFIX_PATH'
    )


_TEXT_CACHE: dict[str, tuple[str, tuple[str, ...]]] = {}
_FULL_CACHE: dict[str, MessageDefinition] = {}
_HASH_CACHE: dict[str, str] = {}


def clear_caches() -> None:
    """Forget every cached ``.msg`` text, definition and hash (for tests)."""
    _TEXT_CACHE.clear()
    _FULL_CACHE.clear()
    _HASH_CACHE.clear()


def _parse_dependencies(text: str, package: str) -> tuple[str, ...]:
    """The dependency type names of one ``.msg`` text, sorted as a ``std::set`` is."""
    deps: set[str] = set()
    for match in _MSG_FIELD_TYPE_RE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVE_TYPES:
            continue
        if field_type in _BUILTIN_ALIASES:
            deps.add(_BUILTIN_ALIASES[field_type])
        elif '/' in field_type:
            deps.add(field_type)
        else:
            deps.add(f'{package}/{field_type}')
    # std::set<std::string> orders by byte value; Python's str order agrees for ASCII.
    return tuple(sorted(deps))


def _load(type_name: str) -> tuple[str, tuple[str, ...]]:
    """The ``.msg`` text of ``type_name`` and its sorted dependencies (cached)."""
    cached = _TEXT_CACHE.get(type_name)
    if cached is not None:
        return cached
    path = find_interface_file(type_name)
    pkg, _, _ = parse_type_name(type_name)
    # newline="" keeps the file's bytes as rosbag2's std::ifstream reads them.
    with open(path, encoding='utf-8', newline='') as handle:
        text = handle.read()
    entry = (text, _parse_dependencies(text, pkg))
    _TEXT_CACHE[type_name] = entry
    return entry


def full_definition(type_name: str) -> str:
    """The concatenated ``ros2msg`` definition of ``type_name``, exactly as rosbag2 writes it.

    Args:
        type_name: ``pkg/msg/Type`` (or ``pkg/Type``).

    Raises:
        TypeNameError, DefinitionNotFoundError: the type or one of its dependencies has
            no ``.msg`` file.
    """
    return message_definition(type_name).text


def message_definition(type_name: str) -> MessageDefinition:
    """The full :class:`MessageDefinition` of ``type_name`` (cached per type).

    Raises:
        TypeNameError, DefinitionNotFoundError: as :func:`full_definition`.
    """
    cached = _FULL_CACHE.get(type_name)
    if cached is not None:
        return cached
    seen: set[str] = set()
    order: list[str] = []
    parts: list[str] = []

    def append_recursive(name: str, depth: int) -> None:
        if depth <= 0:
            raise DefinitionNotFoundError(f'reached the maximum depth resolving the definition of {type_name!r}')
        text, deps = _load(name)
        parts.append(text)
        for dep in deps:
            if dep not in seen:
                seen.add(dep)
                order.append(dep)
                parts.append(f'\n{SEPARATOR}\nMSG: {dep}\n')
                append_recursive(dep, depth - 1)

    try:
        append_recursive(type_name, _MAX_DEPTH)
    except DefinitionNotFoundError as err:
        if str(err).startswith('reached'):
            raise
        raise DefinitionNotFoundError(f'cannot build the definition of {type_name!r}: {err}') from err
    definition = MessageDefinition(
        type_name=type_name,
        schema_name=type_name,
        encoding=SCHEMA_ENCODING_ROS2MSG,
        text=''.join(parts),
        dependencies=tuple(order),
        type_description_hash=type_description_hash(type_name),
    )
    _FULL_CACHE[type_name] = definition
    return definition


def type_description_hash(type_name: str) -> str:
    """The RIHS01 type hash of ``type_name`` from its generated ``.json`` type description.

    rosidl writes ``share/<pkg>/msg/<Type>.json`` next to the ``.msg`` file; its
    ``type_hashes`` list holds the hash that a publisher of this type advertises and that
    rosbag2 records as ``type_description_hash``. Returns ``""`` where no such file exists
    (what rosbag2 records when it does not know the hash).
    """
    cached = _HASH_CACHE.get(type_name)
    if cached is not None:
        return cached
    result = ''
    try:
        path = find_interface_file(type_name, extension='.json')
        pkg, namespace, name = parse_type_name(type_name)
        full_name = f'{pkg}/{namespace}/{name}'
        with open(path, encoding='utf-8') as handle:
            document = json.load(handle)
        for entry in document.get('type_hashes', []):
            if entry.get('type_name') == full_name:
                result = str(entry.get('hash_string', ''))
                break
    except (DefinitionNotFoundError, TypeNameError, OSError, ValueError, AttributeError):
        result = ''
    _HASH_CACHE[type_name] = result
    return result
