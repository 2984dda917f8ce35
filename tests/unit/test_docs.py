"""The documentation cannot rot: the site builds with ``mkdocs build --strict``, the Python
blocks of the README, the tutorials and the how-to guides run, and their ``sil`` command
lines parse.

Which blocks run is steered by the last ``<!-- docs-test: ... -->`` comment between a block
and the block before it (``docs/reference/index.md``, "How the docs are tested"):

- ``skip (why)``: neither run nor parsed;
- ``continues``: a Python block run after the page's previous Python block, in one process;
- ``run``: a bash block executed too, from the repository root.

Each Python block runs in a fresh interpreter of the project environment, in a temporary
working folder, with a deadline. Also checked: the LICENSE is the one every package.xml names.
"""
from __future__ import annotations

import dataclasses
import os
import pathlib
import re
import shlex
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
DOCS = REPO / 'docs'
EXECUTED = [REPO / 'README.md', *sorted([*DOCS.glob('tutorials/*.md'), *DOCS.glob('how-to/*.md')])]
PY_DEADLINE_S = 120.0
BASH_DEADLINE_S = 120.0
BUILD_DEADLINE_S = 300.0

FENCE = re.compile(r'^(?P<indent>[ \t]*)```(?P<lang>[A-Za-z0-9_+-]*)[^\n]*\n(?P<body>.*?)^(?P=indent)```[ \t]*$',
                   re.M | re.S)
MARKER = re.compile(r'<!--\s*docs-test:\s*(?P<kind>[a-z]+)\b(?P<why>[^>]*)-->')
MARKERS = {'skip', 'continues', 'run'}


@dataclasses.dataclass(frozen=True)
class Block:
    page: pathlib.Path
    line: int  # 1-based line of the opening fence
    lang: str
    code: str
    marker: str  # '' or one of MARKERS

    @property
    def id(self) -> str:
        return f'{self.page.relative_to(REPO)}:{self.line}'


def blocks_of(page: pathlib.Path) -> list[Block]:
    """The fenced blocks of a page, each with its marker (the last one since the previous block)."""
    text = page.read_text()
    out: list[Block] = []
    prev_end = 0
    for m in FENCE.finditer(text):
        between = text[prev_end:m.start()]
        markers = list(MARKER.finditer(between))
        marker = markers[-1]['kind'] if markers else ''
        if marker and marker not in MARKERS:
            raise ValueError(f'{page}: unknown docs-test marker {marker!r} (allowed: {sorted(MARKERS)})')
        indent = m['indent']
        body = ''.join(line[len(indent):] if line.startswith(indent) else line
                       for line in m['body'].splitlines(keepends=True))
        out.append(Block(page, text.count('\n', 0, m.start()) + 1, m['lang'].lower(), body, marker))
        prev_end = m.end()
    return out


ALL_BLOCKS = [b for page in EXECUTED for b in blocks_of(page)]


def _python_programs() -> list[tuple[str, str]]:
    """(id, source) of every Python program to run: a block, with the blocks it continues."""
    out: list[tuple[str, str]] = []
    previous: dict[pathlib.Path, str] = {}
    for b in ALL_BLOCKS:
        if b.lang != 'python' or b.marker == 'skip':
            continue
        source = (previous.get(b.page, '') + '\n' + b.code) if b.marker == 'continues' else b.code
        previous[b.page] = source
        out.append((b.id, source))
    return out


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env['MPLBACKEND'] = 'Agg'
    env.setdefault('PYTHONHASHSEED', '0')
    env['NO_MKDOCS_2_WARNING'] = '1'  # mkdocs-material's banner about its successor
    return env


# ---------------------------------------------------------------------- the site
def test_the_site_builds_strictly(tmp_path: pathlib.Path) -> None:
    """``mkdocs build --strict``: no broken link, no page left out of the nav, every API
    object of ``docs/reference/api.md`` resolves, the CLI reference generates."""
    proc = subprocess.run([sys.executable, '-m', 'mkdocs', 'build', '--strict', '--config-file',
                           str(REPO / 'mkdocs.yml'), '--site-dir', str(tmp_path / 'site')],
                          cwd=REPO, capture_output=True, text=True, timeout=BUILD_DEADLINE_S, env=_env())
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log[-6000:]
    assert 'WARNING' not in log, log[-6000:]
    cli = (tmp_path / 'site' / 'reference' / 'cli.html').read_text()
    assert 'sil run' in cli and '--duration' in cli, 'the CLI reference was not generated'
    api = (tmp_path / 'site' / 'reference' / 'api.html').read_text()
    assert 'simulate' in api and 'Scenario' in api


def test_the_markers_are_known_and_every_page_has_blocks() -> None:
    assert EXECUTED, 'no tutorial or how-to page found'
    for page in EXECUTED:
        blocks_of(page)  # raises on an unknown marker
        if page.name != 'index.md':
            assert any(b.lang in ('python', 'bash') for b in blocks_of(page)), page


# ---------------------------------------------------------------------- Python blocks
@pytest.mark.parametrize('block_id, source', _python_programs(), ids=[i for i, _ in _python_programs()])
def test_python_block_runs(block_id: str, source: str, tmp_path: pathlib.Path) -> None:
    try:
        proc = subprocess.run([sys.executable, '-c', source], cwd=tmp_path, capture_output=True, text=True,
                              timeout=PY_DEADLINE_S, env=_env())
    except subprocess.TimeoutExpired:
        pytest.fail(f'{block_id}: still running after {PY_DEADLINE_S:g} s (make the example shorter)')
    assert proc.returncode == 0, f'{block_id} failed:\n{proc.stderr[-4000:]}'


# ---------------------------------------------------------------------- bash blocks
def _sil_commands() -> list[tuple[str, list[str]]]:
    """(id, argv after ``sil``) of every ``sil`` command line of the unskipped bash blocks."""
    out = []
    for b in ALL_BLOCKS:
        if b.lang not in ('bash', 'sh', 'console') or b.marker == 'skip':
            continue
        for n, line in enumerate(b.code.replace('\\\n', ' ').splitlines()):
            words = shlex.split(line, comments=True)
            if 'sil' in words and words[0] != 'cat':
                out.append((f'{b.id}+{n}', words[words.index('sil') + 1:]))
    return out


@pytest.mark.parametrize('line_id, argv', _sil_commands(), ids=[i for i, _ in _sil_commands()])
def test_sil_command_line_parses(line_id: str, argv: list[str]) -> None:
    from auv_sil.cli.commands import build_parser

    try:
        build_parser().parse_args(argv)
    except SystemExit as err:  # argparse's way of refusing
        pytest.fail(f'{line_id}: `sil {shlex.join(argv)}` does not parse (exit {err.code})')


@pytest.mark.parametrize('block', [b for b in ALL_BLOCKS if b.marker == 'run'], ids=lambda b: b.id)
def test_bash_block_marked_run_runs(block: Block) -> None:
    assert block.lang in ('bash', 'sh'), f'{block.id}: only bash blocks take the run marker'
    try:
        proc = subprocess.run(['bash', '-euo', 'pipefail', '-c', block.code], cwd=REPO, capture_output=True,
                              text=True, timeout=BASH_DEADLINE_S, env=_env())
    except subprocess.TimeoutExpired:
        pytest.fail(f'{block.id}: still running after {BASH_DEADLINE_S:g} s')
    assert proc.returncode == 0, f'{block.id} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}'


# ---------------------------------------------------------------------- the parser itself
def test_the_block_parser_reads_markers_and_indented_fences(tmp_path: pathlib.Path) -> None:
    page = tmp_path / 'page.md'
    page.write_text('# t\n\n```python\nx = 1\n```\n\n<!-- docs-test: continues -->\ntext\n\n```python\n'
                    'print(x)\n```\n\n1. item\n\n    <!-- docs-test: skip (a vehicle) -->\n    ```bash\n'
                    '    sil run --duration 5\n    ```\n')
    blocks = blocks_of(page)
    assert [(b.lang, b.marker, b.code) for b in blocks] == [
        ('python', '', 'x = 1\n'), ('python', 'continues', 'print(x)\n'), ('bash', 'skip', 'sil run --duration 5\n')]


# ---------------------------------------------------------------------- licence
def test_the_license_is_the_one_every_manifest_names() -> None:
    text = (REPO / 'LICENSE').read_text()
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
    manifests = sorted(REPO.glob('*/package.xml'))
    assert manifests
    for manifest in manifests:
        assert re.findall(r'<license>([^<]+)</license>', manifest.read_text()) == ['Apache-2.0'], manifest
