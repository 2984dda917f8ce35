"""mkdocs hooks of the documentation site (``mkdocs.yml``, ``hooks:``).

``<!-- sil-cli-reference -->`` on a page is replaced, at build time, by the help of every
``sil`` command as the argparse parser itself prints it (``auv_sil.cli.commands.build_parser``),
so the CLI reference cannot disagree with the code. The build needs the bench's packages
importable: run mkdocs inside ``tools/with-env.sh`` (the test does).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys

MARKER = '<!-- sil-cli-reference -->'
WIDTH = '100'  # argparse wraps help text at $COLUMNS

_ROOT = pathlib.Path(__file__).resolve().parents[1]


def _import_parser() -> argparse.ArgumentParser:
    for pkg in ('auv_core', 'auv_bag', 'auv_io', 'auv_waves', 'auv_plant', 'auv_controller', 'auv_recorder', 'auv_sil'):
        src = str(_ROOT / pkg)
        if src not in sys.path:
            sys.path.append(src)  # after the installed workspace, which wins when present
    from auv_sil.cli.commands import build_parser

    return build_parser()


def _subcommands(parser: argparse.ArgumentParser) -> list[tuple[str, str, argparse.ArgumentParser]]:
    out = []
    for action in parser._actions:  # argparse exposes sub-parsers only through its actions
        if isinstance(action, argparse._SubParsersAction):
            helps = {a.dest: a.help or '' for a in action._choices_actions}
            for name, sub in action.choices.items():
                out.append((name, helps.get(name, ''), sub))
    return out


def cli_reference() -> str:
    """The Markdown of every ``sil`` command's help, in the parser's order."""
    old = os.environ.get('COLUMNS')
    os.environ['COLUMNS'] = WIDTH
    try:
        parser = _import_parser()
        lines = ['## `sil`', '', '```text', parser.format_help().rstrip(), '```', '']
        for name, help_text, sub in _subcommands(parser):
            lines += [f'## `sil {name}`', '']
            if help_text:
                lines += [help_text.replace('%%', '%')[0].upper() + help_text.replace('%%', '%')[1:] + '.', '']
            lines += ['```text', sub.format_help().rstrip(), '```', '']
        return '\n'.join(lines)
    finally:
        if old is None:
            os.environ.pop('COLUMNS', None)
        else:
            os.environ['COLUMNS'] = old


def on_page_markdown(markdown: str, page, config, files) -> str:  # noqa: ARG001 (mkdocs hook signature)
    if MARKER in markdown:
        markdown = markdown.replace(MARKER, cli_reference())
    return markdown
