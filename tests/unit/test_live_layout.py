"""The Foxglove layout (auv_sil/layouts/auv_stabilisation.json) against the contract and the
message definitions.

Every panel of the layout tree has a config and every config is in the tree; every message
path names a contract topic, and every field, index and function after it exists in the
topic's message definition (the ``ros2msg`` text the bag and the live view carry, parsed
here) with a type the function accepts. The issue's content is there (roll and pitch,
truth and sensed; four fin angles, rates and commands; sliding surfaces, adaptive gains;
wave elevation and moments). Finally the attitude and moment paths are evaluated on
messages built from known paper-frame (NED/FRD) values, with Foxglove's ``@rpy``
(roll/pitch/yaw of the quaternion, the ROS Z-Y-X convention) and the scalar functions: they
show the paper's phi, theta, K and M, signs included.
"""
from __future__ import annotations

import json
import math
import pathlib
import re
from types import SimpleNamespace

import pytest

from auv_io.contract import CONTRACT, FIN_NAMES, TOPIC_TYPES
from auv_core.frames import frd_to_flu_wrench, quaternion_enu_from_euler_ned
from auv_bag.msgdefs import SEPARATOR, full_definition

LAYOUT = pathlib.Path(__file__).resolve().parents[2] / 'auv_sil' / 'layouts' / 'auv_stabilisation.json'
PRIMITIVES = {'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32',
              'int64', 'uint64', 'string', 'wstring'}
NUMERIC = PRIMITIVES - {'string', 'wstring', 'bool'}
SCALAR_FUNCTIONS = {'degrees', 'negative', 'abs', 'radians'}  # the ones a bench layout may use
_FIELD = re.compile(r'^\s*([A-Za-z0-9_/]+)(\[(<=)?(\d*)\])?\s+([a-z][a-z0-9_]*)\s*(=)?')
_STEP = re.compile(r'^(@?[A-Za-z_][A-Za-z0-9_]*)(?:\[(\d+)\])?$')


def parse_definition(type_name: str) -> dict[str, dict[str, tuple[str, int | None]]]:
    """The full ros2msg text of ``type_name`` -> {type: {field: (field type, array size or
    -1 for unbounded, None for not an array)}}, every nested type keyed ``pkg/Type``."""
    pkg, _, name = type_name.split('/')
    sections = full_definition(type_name).split('\n' + SEPARATOR + '\n')
    types: dict[str, dict[str, tuple[str, int | None]]] = {}
    for i, text in enumerate(sections):
        if i == 0:
            key, body = f'{pkg}/{name}', text
        else:
            head, _, body = text.partition('\n')
            assert head.startswith('MSG: ')
            key = head[5:]
        fields = {}
        for line in body.splitlines():
            line = line.split('#', 1)[0]
            m = _FIELD.match(line)
            if not m or m.group(6):  # blank, comment or a constant (NAME=value)
                continue
            ftype = m.group(1)
            if ftype not in PRIMITIVES and '/' not in ftype:
                ftype = f'{key.split("/")[0]}/{ftype}'  # same-package name
            size = None if m.group(2) is None else (int(m.group(4)) if m.group(4) and not m.group(3) else -1)
            fields[m.group(5)] = (ftype, size)
        types[key] = fields
    return types


def split_path(path: str) -> tuple[str, list[tuple[str, int | None]]]:
    """``/auv/imu.orientation.@rpy.roll`` -> ('/auv/imu', [('orientation', None), ('@rpy', None), ...])."""
    topics = sorted((t.name for t in CONTRACT), key=len, reverse=True)
    topic = next((t for t in topics if path.startswith(t + '.')), None)
    assert topic is not None, f'{path}: no contract topic ({", ".join(TOPIC_TYPES)})'
    steps = []
    for part in path[len(topic) + 1:].split('.'):
        m = _STEP.match(part)
        assert m, f'{path}: cannot read {part!r}'
        steps.append((m.group(1), None if m.group(2) is None else int(m.group(2))))
    return topic, steps


def check_path(path: str) -> str:
    """Resolve a message path against the definitions; the kind it ends on ('number')."""
    topic, steps = split_path(path)
    root = TOPIC_TYPES[topic]
    types = parse_definition(root)
    current = '/'.join(root.split('/')[::2])  # pkg/msg/Type -> pkg/Type
    kind = 'message'
    for name, index in steps:
        if name == '@rpy':
            assert current == 'geometry_msgs/Quaternion', f'{path}: @rpy of {current}, not a quaternion'
            current, kind = '@rpy', 'struct'
            continue
        if name.startswith('@'):
            assert name[1:] in SCALAR_FUNCTIONS, f'{path}: unknown function {name}'
            assert kind == 'number', f'{path}: {name} of a {kind}'
            continue
        if current == '@rpy':
            assert name in ('roll', 'pitch', 'yaw') and index is None, f'{path}: @rpy has roll, pitch, yaw'
            current, kind = 'float64', 'number'
            continue
        assert kind == 'message', f'{path}: {name} below a {kind}'
        fields = types[current]
        assert name in fields, f'{path}: {current} has no field {name} (it has {", ".join(fields)})'
        ftype, size = fields[name]
        if size is not None:
            assert index is not None, f'{path}: {name} is an array; the plot needs one element'
            # fixed arrays by their size; the fin state's sequences hold the four fins
            bound = size if size >= 0 else (len(FIN_NAMES) if topic == '/auv/fins/state' else 0)
            assert 0 <= index < bound, f'{path}: index {index} outside {name} ({bound} elements)'
        else:
            assert index is None, f'{path}: {name} is not an array'
        current = ftype
        kind = 'number' if ftype in NUMERIC else 'message' if ftype in types else ftype
    assert kind == 'number', f'{path}: ends on a {kind}, not a number'
    return kind


@pytest.fixture(scope='module')
def layout():
    return json.loads(LAYOUT.read_text())


def _leaves(node, configs):
    if isinstance(node, str):
        yield node
        for tab in configs.get(node, {}).get('tabs', []):
            yield from _leaves(tab['layout'], configs)
    else:
        assert set(node) >= {'first', 'second', 'direction'}
        yield from _leaves(node['first'], configs)
        yield from _leaves(node['second'], configs)


def _paths(layout) -> list[str]:
    return [p['value'] for cfg in layout['configById'].values() for p in cfg.get('paths', [])]


def test_layout_is_a_foxglove_layout_whose_tree_and_configs_agree(layout):
    assert set(layout) >= {'configById', 'layout', 'globalVariables', 'userNodes', 'playbackConfig'}
    configs = layout['configById']
    leaves = list(_leaves(layout['layout'], configs))
    assert len(leaves) == len(set(leaves)), 'a panel appears twice'
    assert set(leaves) == set(configs)
    for pid, cfg in configs.items():
        kind = pid.split('!')[0]
        assert kind in ('Plot', 'Tab'), pid
        if kind == 'Plot':
            assert cfg['paths'] and cfg['xAxisVal'] == 'timestamp'
            # log time: sim time in the bag and in the live view alike
            assert all(p['timestampMethod'] == 'receiveTime' for p in cfg['paths'])


def test_every_topic_and_field_path_exists_in_the_contract_and_definitions(layout):
    paths = _paths(layout)
    assert len(paths) >= 20
    for path in paths:
        check_path(path)


@pytest.mark.parametrize('bad', ['/auv/imu.orientation.roll', '/auv/imu.orientation.@rpy.bank',
                                 '/auv/fins/cmd.rate[4]', '/auv/fins/cmd.rate', '/auv/fins/state.position[4]',
                                 '/controller/state.sliding_surface_yaw', '/auv/odom.pose.pose.orientation.@degrees',
                                 '/waves/elevation.elevation.@sqrt', '/auv/dvl.velocity', '/auv/imu.header.frame_id'])
def test_the_path_check_refuses_wrong_paths(bad):
    with pytest.raises(AssertionError):
        check_path(bad)


def test_the_layout_shows_what_the_issue_asks_for(layout):
    paths = set(_paths(layout))
    for i in range(4):
        assert {f'/auv/fins/state.position[{i}].@degrees', f'/auv/fins/state.velocity[{i}].@degrees',
                f'/auv/fins/cmd.rate[{i}].@degrees'} <= paths
    for topic in ('/auv/odom.pose.pose', '/auv/imu'):  # truth, and sensed where it exists
        assert f'{topic}.orientation.@rpy.roll.@degrees' in paths
        assert f'{topic}.orientation.@rpy.pitch.@negative.@degrees' in paths
    for field in ('sliding_surface_roll', 'sliding_surface_pitch', 'reaching_gain_roll', 'reaching_gain_pitch'):
        assert f'/controller/state.{field}' in paths
    assert {'/waves/elevation.elevation', '/waves/wrench.wrench.torque.x',
            '/waves/wrench.wrench.torque.y.@negative'} <= paths


def evaluate(path: str, msg) -> float:
    """Foxglove's value of ``path`` on message object ``msg`` (fields, indices, @rpy, scalars)."""
    _, steps = split_path(path)
    value = msg
    for name, index in steps:
        if name == '@rpy':
            x, y, z, w = value.x, value.y, value.z, value.w
            value = SimpleNamespace(roll=math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
                                    pitch=math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x)))),
                                    yaw=math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))
        elif name == '@degrees':
            value = math.degrees(value)
        elif name == '@negative':
            value = -value
        else:
            value = getattr(value, name)
            if index is not None:
                value = value[index]
    return float(value)


@pytest.mark.parametrize('phi_deg, theta_deg, psi_deg', [(7.0, -4.0, 30.0), (-12.0, 9.0, 135.0), (3.0, 2.0, -80.0)])
def test_attitude_and_moment_panels_show_the_papers_angles_and_moments(layout, phi_deg, theta_deg, psi_deg):
    phi, theta, psi = (math.radians(a) for a in (phi_deg, theta_deg, psi_deg))
    x, y, z, w = quaternion_enu_from_euler_ned(phi, theta, psi)  # what the plant publishes (FLU in ENU)
    q = SimpleNamespace(x=x, y=y, z=z, w=w)
    odom = SimpleNamespace(pose=SimpleNamespace(pose=SimpleNamespace(orientation=q)))
    imu = SimpleNamespace(orientation=q)
    K, M = 120.0, -45.0  # wave roll and pitch moments, N m, FRD (the paper's)
    f = frd_to_flu_wrench([0.0, 0.0, 0.0, K, M, 0.0])  # what the wave node publishes (FLU)
    wrench = SimpleNamespace(wrench=SimpleNamespace(torque=SimpleNamespace(x=f[3], y=f[4], z=f[5])))
    by_panel = {cfg['foxglovePanelTitle']: cfg['paths'] for cfg in layout['configById'].values() if 'paths' in cfg}
    roll = next(p for t, p in by_panel.items() if t.startswith('Roll'))
    pitch = next(p for t, p in by_panel.items() if t.startswith('Pitch'))
    for series in roll:
        msg = odom if series['value'].startswith('/auv/odom') else imu
        assert evaluate(series['value'], msg) == pytest.approx(phi_deg, abs=1e-9)
    for series in pitch:
        msg = odom if series['value'].startswith('/auv/odom') else imu
        assert evaluate(series['value'], msg) == pytest.approx(theta_deg, abs=1e-9)  # bow up +
    assert evaluate('/waves/wrench.wrench.torque.x', wrench) == pytest.approx(K)
    assert evaluate('/waves/wrench.wrench.torque.y.@negative', wrench) == pytest.approx(M)
