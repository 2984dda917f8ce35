"""Property-based tests (hypothesis, pinned in tools/requirements.txt) of every parser of user
input, and of the bag reader on truncated and corrupted files (issue 24, deliverable 5).

The property is the same everywhere: never a traceback, never a wrong result. A parser
returns a correct value or raises its package's own error with a one-line message (the
command line prints it as ``ERROR: ...`` and exits 2); a damaged bag gives a correct partial
result that says what it lost, or the bag library's error.

Bounded for CI: each test has a fixed ``max_examples`` and ``deadline``, derandomised (the
same examples every run, no example database written). ``HYPOTHESIS_PROFILE=explore`` runs
random examples, ten times as many, for a search by hand.
"""
from __future__ import annotations

import contextlib
import io
import math
import os
import pathlib
import tempfile

import pytest
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from auv_bag import BagReader, BagWriter
from auv_bag.errors import BagError
from auv_io.errors import ParamError
from auv_io.params import parse_counts, parse_topic_types
from auv_sil.errors import PresetError, ReplayError
from auv_sil.sim.scenario import Scenario, ScenarioError

settings.register_profile('ci', derandomize=True, database=None, deadline=2000,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile('explore', parent=settings.get_profile('ci'), derandomize=False)
settings.load_profile(os.environ.get('HYPOTHESIS_PROFILE', 'ci'))
SCALE = 10 if os.environ.get('HYPOTHESIS_PROFILE') == 'explore' else 1

FIELDS = sorted(f for f in Scenario().to_mapping() if f != 'law_params')
ENUM_WORDS = ['off', 'roll_only', 'integrated', 'feedforward', 'none', 'full', 'paper', 'measured', 'nominal',
              'actual', 'ideal', 'realistic', 'observer_smc', 'paper_smc', 'pd_rate', 'lever', 'centre']
scalars = (st.none() | st.booleans() | st.integers(-10**6, 10**6) | st.integers()
           | st.floats(allow_nan=True, allow_infinity=True) | st.floats(-1e3, 1e3)
           | st.sampled_from(ENUM_WORDS) | st.text(max_size=12))
values = st.recursive(scalars, lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=6), c, max_size=3),
                      max_leaves=6)
field_names = st.sampled_from(FIELDS) | st.sampled_from(['law_params', 'law_params.k1', 'preset']) | st.text(max_size=10)


def one_line(err: BaseException) -> str:
    text = str(err)
    assert text and '\n' not in text and 'Traceback' not in text, repr(text)
    return text


# ---------------------------------------------------------------------- scenario fields
@settings(max_examples=150 * SCALE)
@given(st.dictionaries(field_names, values, max_size=4))
def test_scenario_from_any_mapping_is_a_valid_scenario_or_one_line(mapping):
    try:
        s = Scenario.from_mapping(mapping)
    except ScenarioError as err:
        one_line(err)
        return
    # a correct result: it validates, reads back to itself from its own mapping, and a float
    # given for a numeric field is the field's value (never NaN or infinite)
    assert Scenario.from_mapping(s.to_mapping()) == s
    got = s.to_mapping()
    for key, value in mapping.items():
        if key in FIELDS and isinstance(value, float) and isinstance(got[key], float):
            assert math.isfinite(value) and got[key] == value, (key, value, got[key])


@settings(max_examples=60 * SCALE)
@given(st.sampled_from(FIELDS), st.floats(allow_nan=True, allow_infinity=True) | st.integers() | st.text(max_size=8))
def test_one_field_round_trips_or_is_refused(field, value):
    try:
        s = Scenario.from_mapping({field: value})
    except ScenarioError as err:
        # one line; it names the field, or the combination the value breaks (the sea's
        # shortest waves for a small H13, whose T1 is derived from it)
        one_line(err)
        return
    assert Scenario.from_mapping(s.to_mapping()) == s


def _cli(argv: list[str]) -> tuple[int, str, str]:
    from auv_sil.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's own usage errors: exit 2 with a usage line
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def _assert_cli_one_line(code: int, stdout: str, stderr: str) -> None:
    assert 'Traceback' not in stdout + stderr
    assert code in (0, 2), (code, stdout, stderr)
    if code == 2:
        lines = [ln for ln in stderr.splitlines() if ln.strip()]
        # our one ERROR line, or argparse's own usage error ("sil ...: error: ...")
        assert lines and (lines[-1].startswith('ERROR: ') or ': error: ' in lines[-1]), stderr
        assert sum(1 for ln in lines if ln.startswith('ERROR: ')) <= 1, stderr


@settings(max_examples=60 * SCALE)
@given(st.lists(st.text(max_size=30) | st.builds(lambda k, v: f'{k}={v}', st.sampled_from(FIELDS),
                                                   st.text(max_size=12) | st.sampled_from(ENUM_WORDS)),
                min_size=1, max_size=3))
def test_sil_params_set_pairs_are_one_line_and_exit_2_or_a_file(pairs):
    with tempfile.TemporaryDirectory() as tmp:
        argv = ['params', '--out', f'{tmp}/g.yaml']
        for pair in pairs:
            argv += ['--set', pair]
        code, out, err = _cli(argv)
        _assert_cli_one_line(code, out, err)
        if code == 0:
            assert yaml.safe_load(pathlib.Path(tmp, 'g.yaml').read_text())


@settings(max_examples=60 * SCALE)
@given(st.text(max_size=80) | st.builds(yaml.safe_dump, st.dictionaries(field_names, values, max_size=3)))
def test_a_scenario_file_of_any_text_is_one_line_and_exit_2_or_a_file(text):
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp, 's.yaml')
        path.write_text(text)
        code, out, err = _cli(['params', '--scenario', str(path), '--out', f'{tmp}/g.yaml'])
        _assert_cli_one_line(code, out, err)


# ---------------------------------------------------------------------- presets
@settings(max_examples=40 * SCALE)
@given(st.text(max_size=12) | st.sampled_from(['paper', 'realistic', 'Paper', 'paper ', '../paper']))
def test_a_preset_name_is_a_preset_or_one_line(name):
    from auv_sil.sim.presets import available, load

    try:
        p = load(name)
    except PresetError as err:
        assert name not in available() or name != name.strip()
        one_line(err)
        return
    assert p.name == name and name in available()


@settings(max_examples=60 * SCALE)
@given(st.text(max_size=60) | st.builds(yaml.safe_dump, values)
       | st.builds(lambda d, s: yaml.safe_dump({'description': d, 'scenario': s}), values,
                   st.dictionaries(field_names, values, max_size=3)))
def test_a_preset_file_of_any_content_is_a_preset_or_one_line(text):
    from auv_sil.sim.presets import _load

    with tempfile.TemporaryDirectory() as tmp:
        pathlib.Path(tmp, 'mine.yaml').write_text(text)
        try:
            p = _load('mine', pathlib.Path(tmp))
        except PresetError as err:
            one_line(err)
            return
        assert isinstance(p.overlay, dict) and 'preset' not in p.overlay
        assert p.overlay == (yaml.safe_load(text).get('scenario') or {})  # the file's overlay, as it is


# ---------------------------------------------------------------------- sweep specs
spec_data = st.fixed_dictionaries({}, optional={
    'base': st.dictionaries(st.sampled_from(FIELDS), values, max_size=2) | values,
    'grid': st.dictionaries(st.sampled_from(['mode', 'encounter_deg', 'H13', 'seed']) | st.text(max_size=6),
                            st.lists(scalars, max_size=3) | values, max_size=2) | values,
    'zip': st.lists(st.dictionaries(st.sampled_from(['H13', 'T1']), st.lists(scalars, max_size=3), max_size=2),
                    max_size=2) | values,
    'cases': st.lists(st.dictionaries(st.sampled_from(['name', 'mode', 'law', 'seed']), scalars, max_size=3),
                      max_size=2) | values,
    'seeds': st.integers(-2, 5) | st.lists(st.integers(-3, 3), max_size=3) | values,
}) | values


@settings(max_examples=150 * SCALE)
@given(spec_data)
def test_a_sweep_spec_of_any_data_is_a_plan_or_one_line(data):
    from auv_sil.sweeps.spec import SpecError, parse_spec, plan

    try:
        p = plan(parse_spec(data), max_runs=200)
    except SpecError as err:
        one_line(err)
        return
    assert p.runs and len({r.run_id for r in p.runs}) == len(p.runs)
    for r in p.runs:  # every run is a valid scenario that reads back to itself
        assert Scenario.from_mapping(r.scenario.to_mapping()) == r.scenario


@settings(max_examples=40 * SCALE)
@given(st.text(max_size=80) | st.builds(yaml.safe_dump, spec_data))
def test_a_spec_file_of_any_text_is_one_line_and_exit_2(text):
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp, 'spec.yaml')
        path.write_text(text)
        code, out, err = _cli(['sweep', str(path), '--out', f'{tmp}/o', '--dry-run'])
        _assert_cli_one_line(code, out, err)


# ---------------------------------------------------------------------- node parameters
topic = st.builds(lambda s: '/' + s, st.from_regex(r'[a-z][a-z0-9_/]{0,10}', fullmatch=True))


@settings(max_examples=80 * SCALE)
@given(st.lists(st.text(max_size=16) | st.builds(lambda t, n: f'{t}={n}', topic, st.integers(-3, 9) | st.text(max_size=3)),
                max_size=4))
def test_required_subscribers_entries_parse_or_one_line(entries):
    try:
        out = parse_counts(entries, 'required_subscribers')
    except ParamError as err:
        one_line(err)
        return
    for e in entries:  # a correct result: each entry's count (a topic listed twice is refused)
        if e:
            t, sep, n = e.partition('=')
            assert t in out and (out[t] == int(n) if sep else True)
    assert all(t.startswith('/') and n >= 0 for t, n in out.items())


@settings(max_examples=60 * SCALE)
@given(st.lists(st.text(max_size=20) | st.builds(lambda t, p, m: f'{t}={p}/msg/{m}', topic,
                                                  st.text(max_size=5), st.text(max_size=5)), max_size=3))
def test_recorder_topic_entries_parse_or_one_line(entries):
    try:
        out = parse_topic_types(entries)
    except ParamError as err:
        one_line(err)
        return
    for e in entries:
        name, _, type_name = e.partition('=')
        assert name in out and type_name.count('/') == 2


@settings(max_examples=60 * SCALE)
@given(st.lists(st.text(max_size=24) | st.builds(lambda r, n, v: f'{r}.{n}={v}',
                                                  st.sampled_from(['controller', 'plant', 'waves', 'recorder', 'x']),
                                                  st.text(min_size=1, max_size=8), st.text(max_size=8)), max_size=3))
def test_replay_node_params_parse_or_one_line(pairs):
    from auv_sil.graph.replay import parse_node_params

    try:
        out = parse_node_params(pairs)
    except ReplayError as err:
        one_line(err)
        return
    assert set(out) <= {'controller', 'plant', 'waves', 'recorder'}


@pytest.fixture(scope='module')
def rcl_context():
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=0)
    yield ctx
    rclpy.try_shutdown(context=ctx)


ros_values = (st.booleans() | st.integers(-2**63, 2**63 - 1) | st.floats(allow_nan=True, allow_infinity=True)
              | st.floats(-10.0, 2000.0) | st.text(max_size=8) | st.lists(st.floats(-5, 5), max_size=2))


@settings(max_examples=60 * SCALE)
@given(ros_values, st.sampled_from([(10.0, 0.0, 1000.0, 'Hz'), (1, 0, 100, ''), ('stamps', None, None, '')]))
def test_a_declared_node_parameter_is_its_value_or_one_line(rcl_context, value, decl):
    """``auv_io.params.declare`` on a real rclpy node, overridden with any value (what
    ``-p name:=value`` gives): the value, in range and of the declared type, or ParamError."""
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    from auv_io.params import declare

    default, low, high, unit = decl
    try:
        override = Parameter('x', value=value)
    except (TypeError, ValueError):
        assume(False)
    node = Node('props', context=rcl_context, parameter_overrides=[override], start_parameter_services=False,
                enable_rosout=False)
    try:
        choices = ['topic', 'stamps'] if isinstance(default, str) else None
        got = declare(node, 'x', default, 'a test parameter', unit=unit, low=low, high=high, choices=choices)
    except ParamError as err:
        assert one_line(err).startswith('x = ')
        return
    finally:
        node.destroy_node()
    assert type(got) is type(default) and got == value
    if low is not None:
        assert low <= got <= high
    if choices:
        assert got in choices


# ---------------------------------------------------------------------- the bag reader
N_MSGS = 240


@pytest.fixture(scope='module')
def bag_file(tmp_path_factory):
    """An uncompressed and a zstd bag of N_MSGS raw messages on two topics in many small
    chunks; the truth: (topic, log time, bytes) in log-time order."""
    root = tmp_path_factory.mktemp('props')
    truth = [('/a' if k % 3 else '/b', 1000 * k, bytes([k % 256]) * (8 + k % 17)) for k in range(N_MSGS)]
    out = {}
    from auv_bag.writer import Compression

    for comp in (Compression.NONE, Compression.ZSTD):
        bag = root / comp.name.lower()
        with BagWriter(bag, compression=comp, chunk_size=600) as w:
            w.add_topic('/a', 'std_msgs/msg/String')
            w.add_topic('/b', 'std_msgs/msg/String')
            for t, ns, data in truth:
                w.write(t, data, ns)
        out[comp.name.lower()] = next(bag.glob('*.mcap'))
    return out, truth


def _read(path: pathlib.Path):
    reader = BagReader(path)
    msgs = [(m.topic, m.log_time_ns, bytes(m.data)) for m in reader.messages()]
    return reader, msgs


def _is_subsequence(part, whole) -> bool:
    it = iter(whole)
    return all(any(x == y for y in it) for x in part)


@settings(max_examples=60 * SCALE, deadline=5000)
@given(st.sampled_from(['none', 'zstd']), st.floats(0.0, 1.0, exclude_max=True))
def test_a_truncated_bag_reads_a_correct_prefix_and_says_what_it_lost(bag_file, comp, where):
    files, truth = bag_file
    src = files[comp]
    raw = src.read_bytes()
    cut = int(where * len(raw))
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp, 'cut.mcap')
        path.write_bytes(raw[:cut])
        try:
            reader, msgs = _read(path)
        except BagError as err:
            one_line(err)
            return
        # a correct partial result: the first messages, in order, exactly as written ...
        assert msgs == truth[:len(msgs)]
        # ... and it says what it lost: truncated, and the bytes after the last complete record
        assert reader.truncated
        assert reader.valid_bytes + reader.lost_bytes == cut and reader.lost_bytes >= 0
        assert sum(i.message_count for i in reader.topics().values()) == len(msgs)


@settings(max_examples=80 * SCALE, deadline=5000)
@given(st.sampled_from(['none', 'zstd']), st.lists(st.tuples(st.floats(0.0, 1.0, exclude_max=True),
                                                             st.integers(1, 255)), min_size=1, max_size=4))
def test_a_corrupted_bag_is_refused_or_reads_only_true_messages(bag_file, comp, flips):
    files, truth = bag_file
    raw = bytearray(files[comp].read_bytes())
    for where, xor in flips:
        raw[int(where * len(raw))] ^= xor
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp, 'bad.mcap')
        path.write_bytes(bytes(raw))
        try:
            reader, msgs = _read(path)
            counts = reader.topics()
        except BagError as err:
            one_line(err)
            return
        # never a wrong message: whatever is read is the truth, in order (a message that
        # changed would not be in it); a complete read is the whole truth
        assert _is_subsequence(msgs, truth), 'a corrupted bag read as messages that were never written'
        if not reader.truncated and len(msgs) == len(truth):
            assert msgs == truth
        assert all(n >= 0 for n in (i.message_count for i in counts.values()))


@pytest.fixture(scope='module')
def sine_bag(tmp_path_factory):
    """A bag of phi = 2 deg sin(pi t), theta = 1 deg sin(pi t), 8.99 s at 100 Hz, its
    scenario in the metadata (tests/support/sine_bags.py), in small chunks."""
    from support.sine_bags import write_sine_bag

    bag = tmp_path_factory.mktemp('report') / 'sine'
    s = Scenario.from_mapping({'duration_s': 9.0, 'transient_s': 1.0})
    write_sine_bag(bag, roll_amp_deg=2.0, pitch_amp_deg=1.0, scenario=s, chunk_size=16 * 1024)
    return next(bag.glob('*.mcap'))


@settings(max_examples=12 * SCALE, deadline=20000)
@given(st.floats(0.0, 1.0, exclude_max=True))
def test_sil_report_on_a_truncated_bag_is_one_line_or_says_what_it_covers(sine_bag, where):
    """`sil report` on the bag cut at any byte: exit 2 with ERROR lines only (no traceback),
    and a report, when there is one, says the bag is truncated and which span it covers."""
    raw = sine_bag.read_bytes()
    cut = int(where * len(raw))
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp, 'cut.mcap')
        path.write_bytes(raw[:cut])
        code, out, err = _cli(['report', str(path), '--no-plots'])
    assert 'Traceback' not in out + err
    assert code == 2, (code, out, err)  # a cut bag is never reported as a whole one
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert lines and all(ln.startswith('ERROR: ') for ln in lines), err
    if out.strip():  # a partial report: it says what it lost and what it covers
        assert any('bag is truncated' in ln and 'the report covers t = 0 .. ' in ln for ln in lines), err
