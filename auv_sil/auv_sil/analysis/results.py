"""Results of an experiment: one row per run, the CSV file, and the paper's Tables II and III.

Used by the in-process experiment and by the graph campaign (which adds a ``bag`` column),
so both print and write the same layout.
"""
from __future__ import annotations

import csv
import math
import pathlib
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

from auv_sil.sim.scenario import PAPER_DEPTHS_M, PAPER_ENCOUNTER_DEG, Scenario
from auv_sil.sim.stats import RunStats, efficiency_pct

__all__ = ['PAPER_TABLE_II', 'PAPER_TABLE_III', 'ResultRow', 'rows_with_efficiency', 'rows_to_pandas', 'write_csv',
           'read_csv', 'format_tables']

# Seed paper, Table II (roll) and Table III (pitch): (encounter deg, depth m) ->
# (variance off, variance roll-only, efficiency roll-only %, variance integrated,
#  efficiency integrated %). Variances in deg^2 (printed "/deg"). Table III gives no
# roll-only pitch efficiency; None there.
PAPER_TABLE_II = {
    (45.0, 5.0): (32.28, 0.34, 98.94, 0.46, 98.67),
    (45.0, 10.0): (30.30, 0.27, 99.11, 0.40, 98.68),
    (90.0, 5.0): (38.87, 0.71, 98.17, 0.76, 98.04),
    (90.0, 10.0): (35.21, 0.66, 98.13, 0.65, 98.15),
    (135.0, 5.0): (32.97, 0.37, 98.88, 0.43, 98.70),
    (135.0, 10.0): (29.98, 0.26, 99.13, 0.40, 98.67),
}
PAPER_TABLE_III = {
    (45.0, 5.0): (1.06, 1.09, None, 0.10, 90.57),
    (45.0, 10.0): (0.99, 1.00, None, 0.11, 88.89),
    (90.0, 5.0): (1.17, 1.15, None, 0.11, 82.05),
    (90.0, 10.0): (1.05, 1.07, None, 0.10, 90.48),
    (135.0, 5.0): (0.92, 1.05, None, 0.10, 89.13),
    (135.0, 10.0): (0.89, 0.95, None, 0.09, 89.89),
}

CSV_COLUMNS = ['preset', 'law', 'depth_m', 'encounter_deg', 'mode', 'disturbance', 'roll_var_deg2', 'pitch_var_deg2',
               'roll_efficiency_pct', 'pitch_efficiency_pct', 'roll_std_deg', 'pitch_std_deg',
               'roll_sig_amp_deg', 'pitch_sig_amp_deg', 'seed', 'H13', 'duration_s', 'transient_s',
               'control_rate_hz', 'actuator', 'moment_arms', 'model_terms', 'depth_reference', 'n_samples',
               'law_params', 'wall_s', 'status', 'reason']


@dataclass
class ResultRow:
    """One run's line of the results table."""

    scenario: Scenario
    stats: RunStats | None
    wall_s: float = float('nan')
    status: str = 'ok'  # ok or failed
    reason: str = ''
    bag: str | None = None
    roll_efficiency_pct: float = float('nan')
    pitch_efficiency_pct: float = float('nan')
    extra: dict[str, object] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        """The CSV record (scenario fields, statistics, efficiencies)."""
        s = self.scenario.to_mapping()
        out: dict[str, object] = {k: s[k] for k in ('preset', 'law', 'law_params', 'depth_m', 'encounter_deg',
                                                      'mode', 'disturbance',
                                                      'seed', 'H13', 'duration_s', 'control_rate_hz',
                                                      'actuator', 'moment_arms', 'model_terms',
                                                      'depth_reference')}
        out['transient_s'] = self.scenario.statistics_from_s  # the window actually used
        st = asdict(self.stats) if self.stats is not None else {}
        for key in ('roll_var_deg2', 'pitch_var_deg2', 'roll_std_deg', 'pitch_std_deg',
                    'roll_sig_amp_deg', 'pitch_sig_amp_deg', 'n_samples'):
            out[key] = st.get(key, float('nan'))
        out.update(roll_efficiency_pct=self.roll_efficiency_pct,
                   pitch_efficiency_pct=self.pitch_efficiency_pct, wall_s=self.wall_s,
                   status=self.status, reason=self.reason)
        if self.bag is not None:
            out['bag'] = self.bag
        out.update(self.extra)
        return out


def _key(s: Scenario) -> tuple:
    """Rows sharing a key are the same condition and sea, differing only in the mode.

    ``depth_reference`` changes the loads, so the OFF run too; ``model_terms`` does not enter
    (an OFF run is the same whatever terms its idle controller would invert)."""
    return (s.preset, s.depth_m, s.encounter_deg, s.disturbance, s.seed, s.H13, s.T1, s.n_components,
            s.duration_s, s.statistics_from_s, s.control_rate_hz, s.actuator, s.moment_arms,
            s.depth_reference, s.speed)


def rows_with_efficiency(rows: Sequence[ResultRow]) -> list[ResultRow]:
    """Fill each row's efficiencies against the OFF run of the same condition and sea."""
    off = {_key(r.scenario): r for r in rows if r.scenario.mode.name == 'OFF' and r.stats is not None}
    for r in rows:
        base = off.get(_key(r.scenario))
        if base is None or r.stats is None:
            continue
        r.roll_efficiency_pct = efficiency_pct(base.stats.roll_var_deg2, r.stats.roll_var_deg2)
        r.pitch_efficiency_pct = efficiency_pct(base.stats.pitch_var_deg2, r.stats.pitch_var_deg2)
    return list(rows)


def rows_to_pandas(rows: Iterable[ResultRow]) -> Any:
    """Result rows as a ``pandas.DataFrame``, one row per run, the columns of the results CSV
    (:data:`CSV_COLUMNS`, then ``bag`` and extras; units in the names: ``roll_var_deg2``,
    ``roll_efficiency_pct``, ``depth_m``; this table is in degrees, as the paper's). Values
    are the rows' own (floats, enums as lower-case names). pandas is an optional dependency."""
    import pandas as pd  # optional dependency

    records = [r.as_dict() for r in rows]
    columns = list(CSV_COLUMNS)
    for rec in records:
        columns += [k for k in rec if k not in columns]
    return pd.DataFrame.from_records(records, columns=columns)


def write_csv(path: pathlib.Path, rows: Iterable[ResultRow]) -> None:
    """Write the results CSV (one row per run); columns as CSV_COLUMNS (+ bag, extras)."""
    records = [r.as_dict() for r in rows]
    columns = list(CSV_COLUMNS)
    for rec in records:
        for key in rec:
            if key not in columns:
                columns.append(key)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + '.tmp')
    with tmp.open('w', newline='') as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for rec in records:
            writer.writerow({k: _fmt(v) for k, v in rec.items()})
    tmp.replace(path)


def read_csv(path: pathlib.Path) -> list[dict[str, str]]:
    """Read a results CSV back as a list of dicts of strings."""
    with pathlib.Path(path).open(newline='') as fh:
        return list(csv.DictReader(fh))


def _fmt(v: object) -> object:
    if isinstance(v, float):
        return repr(v)
    return v


def _num(v: float | None, width: int, prec: int) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return '-'.rjust(width)
    return f'{v:{width}.{prec}f}'


def _var(v: float | None, width: int) -> str:
    """Variances span 1e-6..1e2 deg^2: 4 significant digits."""
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return '-'.rjust(width)
    return f'{v:{width}.4g}'


def format_tables(rows: Sequence[ResultRow], *, title: str = '') -> str:
    """Tables II (roll) and III (pitch) in the paper's layout, ours beside the paper's."""
    by = {}
    for r in rows:
        if r.stats is not None:
            by[(r.scenario.encounter_deg, r.scenario.depth_m, r.scenario.mode.name)] = r
    disturbances = sorted({r.scenario.disturbance.name.lower() for r in rows})
    lines = []
    if title:
        lines.append(title)
    for table, attr, eff_attr, paper in (('TABLE II  ROLL STABILIZATION EFFECT', 'roll_var_deg2',
                                          'roll_efficiency_pct', PAPER_TABLE_II),
                                         ('TABLE III  PITCH STABILIZATION EFFECT', 'pitch_var_deg2',
                                          'pitch_efficiency_pct', PAPER_TABLE_III)):
        lines.append('')
        lines.append(f'{table}   (variance in deg^2, efficiency in %; ours | paper)'
                     f'   disturbance: {", ".join(disturbances)}')
        lines.append(f'{"gamma":>5} {"depth":>5} | {"var off":>10} {"paper":>7} | {"var roll-only":>13} '
                     f'{"paper":>7} {"eff":>7} {"paper":>6} | {"var integr.":>11} {"paper":>7} '
                     f'{"eff":>7} {"paper":>6}')
        for g in PAPER_ENCOUNTER_DEG:
            for d in PAPER_DEPTHS_M:
                p = paper.get((g, d))
                off = by.get((g, d, 'OFF'))
                ro = by.get((g, d, 'ROLL_ONLY'))
                it = by.get((g, d, 'INTEGRATED'))
                if off is None and ro is None and it is None:
                    continue
                g_ = lambda row: getattr(row.stats, attr) if row is not None else None  # noqa: E731
                e_ = lambda row: getattr(row, eff_attr) if row is not None else None  # noqa: E731
                lines.append(
                    f'{g:5.0f} {d:4.0f}m | {_var(g_(off), 10)} {_num(p[0], 7, 2)} | {_var(g_(ro), 13)} '
                    f'{_num(p[1], 7, 2)} {_num(e_(ro), 7, 2)} {_num(p[2], 6, 2)} | {_var(g_(it), 11)} '
                    f'{_num(p[3], 7, 2)} {_num(e_(it), 7, 2)} {_num(p[4], 6, 2)}')
    return '\n'.join(lines)
