"""``sil sweep-table DIR``: a sweep's ``summary.csv`` as a table, ready to paste into the docs.

One row per case, grid point and controlled mode (the grid's OFF rows are the partners, not
rows of their own), in the summary's order (the spec's: cases outermost):

- the case's name, and every grid field that varies within a case (e.g. ``encounter_deg``;
  the cases' own fields are summed up by the name); ``mode`` only when the summary holds more
  than one controlled mode;
- the OFF partner's mean roll and pitch variance across seeds (deg^2), the controlled run's;
- the mean roll and pitch efficiency across seeds (%) with its 95 % Student-t interval
  across seeds, ``mean [lo, hi]`` (the mean alone with one seed: no interval);
- ``seeds``: the controlled condition's ok runs, of its seeds.

Rows are not averaged over the grid: an interval across encounter angles would mix the
spread between seas with the heading's effect, which is no sampling error. The OFF partner
of a controlled row is the summary row of the same case whose scenario fields are all equal
but ``mode`` (``off``), the same pairing as the efficiencies (:mod:`auv_sil.sweeps.spec`).

``--markdown`` prints a Markdown table (numbers right-aligned), else aligned plain text.
"""
from __future__ import annotations

import csv
import math
import pathlib
from collections.abc import Mapping, Sequence
from typing import Any

from auv_sil.errors import SilError

__all__ = ['TableError', 'read_summary', 'table_rows', 'format_table', 'COLUMNS']


class TableError(SilError, ValueError):
    """The folder holds no usable summary.csv (one line)."""


#: The quantity columns of a table row: (key, header).
COLUMNS = (
    ('off_roll_var', 'OFF roll var (deg²)'),
    ('off_pitch_var', 'OFF pitch var (deg²)'),
    ('roll_var', 'roll var (deg²)'),
    ('pitch_var', 'pitch var (deg²)'),
    ('roll_eff', 'roll eff. (%) [95 % CI]'),
    ('pitch_eff', 'pitch eff. (%) [95 % CI]'),
    ('worst', 'worst seed roll / pitch (%)'),
    ('fins', 'fin angle rms / peak (deg)'),
    ('fin_rates', 'fin rate rms / peak (deg/s)'),
    ('seeds', 'seeds'),
)
#: Summary columns that are not scenario fields (statistics and bookkeeping).
_NOT_FIELDS = {'condition_id', 'case', 'in_grid'}


def read_summary(path: pathlib.Path | str) -> list[dict[str, str]]:
    """The rows of a ``summary.csv`` (or of ``DIR/summary.csv``); :class:`TableError` if none."""
    path = pathlib.Path(path)
    if path.is_dir():
        path = path / 'summary.csv'
    try:
        text = path.read_text()
    except OSError as err:
        raise TableError(f'cannot read {path}: {err.strerror}; allowed: a sweep folder (sil sweep --out DIR) '
                         f'or its summary.csv') from err
    rows = list(csv.DictReader(text.splitlines()))
    if not rows or 'mode' not in rows[0] or 'roll_var_mean_deg2' not in rows[0]:
        raise TableError(f'{path} is not a sweep summary.csv (no rows, or no mode / roll_var_mean_deg2 column)')
    return rows


def _float(text: Any) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        return math.nan


def _int(text: Any) -> int:
    v = _float(text)
    return int(v) if math.isfinite(v) else 0


def _fields(row: Mapping[str, str]) -> list[str]:
    """The scenario-field columns of a summary row (the statistics and bookkeeping left out)."""
    from auv_sil.sweeps.sweep import SUMMARY_STATS

    return [k for k in row if k not in _NOT_FIELDS and k not in SUMMARY_STATS]


def table_rows(summary: Sequence[Mapping[str, str]]) -> tuple[list[str], list[dict[str, Any]]]:
    """(the key columns shown, one record per controlled summary row: the key columns' values
    and the :data:`COLUMNS` quantities as floats or ints)."""
    if not summary:
        return [], []
    fields = _fields(summary[0])
    rest = [f for f in fields if f != 'mode']

    def key(r: Mapping[str, str]) -> tuple:
        return (r.get('case', ''), *(r.get(f, '') for f in rest))

    offs = {key(r): r for r in summary if r['mode'] == 'off'}
    controlled = [r for r in summary if r['mode'] != 'off']
    # The grid's fields: those whose value differs between two rows of one case.
    by_case: dict[str, list[Mapping[str, str]]] = {}
    for r in summary:
        by_case.setdefault(r.get('case', ''), []).append(r)
    shown_fields = [f for f in rest if any(len({r.get(f, '') for r in rows}) > 1 for rows in by_case.values())]
    keys = (['case'] if any(r.get('case') for r in summary) else []) + shown_fields
    if len({r['mode'] for r in controlled}) > 1:
        keys.append('mode')
    out = []
    for r in controlled:
        off = offs.get(key(r), {})
        rec: dict[str, Any] = {k: r.get(k, '') for k in keys}
        rec.update({
            'off_roll_var': _float(off.get('roll_var_mean_deg2')),
            'off_pitch_var': _float(off.get('pitch_var_mean_deg2')),
            'roll_var': _float(r.get('roll_var_mean_deg2')),
            'pitch_var': _float(r.get('pitch_var_mean_deg2')),
            'seeds': (_int(r.get('n_ok')), _int(r.get('n_seeds'))),
            'worst': (_float(r.get('roll_efficiency_min_pct')), _float(r.get('pitch_efficiency_min_pct')), '.1f'),
            'fins': (_float(r.get('fin_angle_rms_deg')), _float(r.get('fin_angle_peak_deg')), '.2f'),
            'fin_rates': (_float(r.get('fin_rate_rms_deg_s')), _float(r.get('fin_rate_peak_deg_s')), '.1f'),
        })
        for axis in ('roll', 'pitch'):
            rec[f'{axis}_eff'] = tuple(_float(r.get(f'{axis}_efficiency_{s}_pct')) for s in ('mean', 'lo', 'hi'))
        out.append(rec)
    return keys, out


def _num(v: float) -> str:
    if not math.isfinite(v):
        return '—'
    return f'{v:.4g}'


def _eff(v: tuple[float, float, float]) -> str:
    m, lo, hi = v
    if not math.isfinite(m):
        return '—'
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return f'{m:.1f}'
    return f'{m:.1f} [{lo:.1f}, {hi:.1f}]'


def _key_text(v: Any) -> str:
    f = _float(v)
    return f'{f:g}' if v != '' and math.isfinite(f) else str(v)


def format_table(keys: Sequence[str], records: Sequence[Mapping[str, Any]], *, markdown: bool = False) -> str:
    """The table as text: Markdown (``markdown``) or aligned plain columns."""
    head = list(keys) + [h for _, h in COLUMNS]
    cells = []
    for r in records:
        row = [_key_text(r[k]) for k in keys]
        for name, _ in COLUMNS:
            v = r[name]
            if name == 'seeds':
                row.append(f'{v[0]}/{v[1]}')
            elif name in ('worst', 'fins', 'fin_rates'):
                a, b, fmt = v
                row.append('—' if not (math.isfinite(a) and math.isfinite(b)) else f'{a:{fmt}} / {b:{fmt}}')
            elif name.endswith('_eff'):
                row.append(_eff(v))
            else:
                row.append(_num(v))
        cells.append(row)
    numeric = [False] * len(keys) + [True] * len(COLUMNS)
    for i in range(len(keys)):  # a key column of numbers (encounter_deg) is right-aligned too
        numeric[i] = bool(cells) and all(math.isfinite(_float(c[i])) for c in cells)
    if markdown:
        lines = ['| ' + ' | '.join(head) + ' |',
                 '|' + '|'.join('---:' if n else '---' for n in numeric) + '|']
        lines += ['| ' + ' | '.join(row) + ' |' for row in cells]
        return '\n'.join(lines) + '\n'
    widths = [max(len(h), *(len(c[i]) for c in cells)) if cells else len(h) for i, h in enumerate(head)]

    def line(row: Sequence[str]) -> str:
        return '  '.join(c.rjust(w) if n else c.ljust(w) for c, w, n in zip(row, widths, numeric)).rstrip()

    return '\n'.join([line(head), line(['-' * w for w in widths]), *(line(r) for r in cells)]) + '\n'
