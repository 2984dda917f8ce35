"""``sil sweep-table DIR``: a sweep's summary.csv as a table, from a synthetic summary
(made-up rows through the real ``summarise`` and ``write_summary``; no engine, no Dask).
"""
from __future__ import annotations

import math

import pytest

from auv_sil.cli import main as sil_main
from auv_sil.sweeps.sweep import mean_ci, summarise, write_summary
from auv_sil.sweeps.spec import parse_spec, plan
from auv_sil.sweeps.table import format_table, read_summary, table_rows
from support.sweep_rows import synthetic_rows

SHORT = {'duration_s': 2.0, 'transient_s': 0.5, 'control_rate_hz': 200.0}
CASES = [{'name': 'paper'}, {'name': 'servo', 'actuator': 'servo'},
         {'name': 'lift', 'steady_lift': True, 'H13': 1.5}]
SPEC = {'base': SHORT, 'grid': {'encounter_deg': [45.0, 90.0], 'mode': ['off', 'integrated']},
        'cases': CASES, 'seeds': 3}


def test_sweep_table_of_a_synthetic_summary(tmp_path, capsys):
    p = plan(parse_spec(SPEC))
    rows = synthetic_rows(p)
    summary = summarise(p, rows)
    write_summary(tmp_path / 'summary.csv', summary)
    keys, recs = table_rows(read_summary(tmp_path))
    assert keys == ['case', 'encounter_deg']  # the cases' own fields are summed up by the name
    assert [(r['case'], r['encounter_deg']) for r in recs] == [
        (c, g) for c in ('paper', 'servo', 'lift') for g in ('45.0', '90.0')]
    by_run = {(r.case, r.scenario.encounter_deg, r.scenario.mode.name.lower(), r.scenario.seed): rows[r.run_id]
              for r in p.runs}
    for rec in recs:
        g = float(rec['encounter_deg'])

        def mean(mode, column, rec=rec, g=g):
            return math.fsum(float(by_run[(rec['case'], g, mode, s)][column]) for s in (1, 2, 3)) / 3

        assert rec['off_roll_var'] == pytest.approx(mean('off', 'roll_var_deg2'), rel=1e-15)
        assert rec['off_pitch_var'] == pytest.approx(mean('off', 'pitch_var_deg2'), rel=1e-15)
        assert rec['roll_var'] == pytest.approx(mean('integrated', 'roll_var_deg2'), rel=1e-15)
        assert rec['pitch_var'] == pytest.approx(mean('integrated', 'pitch_var_deg2'), rel=1e-15)
        effs = [float(by_run[(rec['case'], g, 'integrated', s)]['roll_efficiency_pct']) for s in (1, 2, 3)]
        m, lo, hi, _ = mean_ci(effs)
        assert rec['roll_eff'] == pytest.approx((m, lo, hi), rel=1e-12) and lo < m < hi
        assert rec['seeds'] == (3, 3)
    assert sil_main(['sweep-table', str(tmp_path), '--markdown']) == 0
    md = capsys.readouterr().out.splitlines()
    assert md[0] == ('| case | encounter_deg | OFF roll var (deg²) | OFF pitch var (deg²) | roll var (deg²) | '
                     'pitch var (deg²) | roll eff. (%) [95 % CI] | pitch eff. (%) [95 % CI] | '
                     'worst seed roll / pitch (%) | fin angle rms / peak (deg) | fin rate rms / peak (deg/s) | seeds |')
    assert md[1] == '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|'
    assert len(md) == 2 + 6
    # paper, 45 deg: OFF 10.45 + 0.1 s (s = 1, 2, 3) -> 10.65; controlled 10 %; eff 90 + s -> 92 [89.5, 94.5]
    cells = [c.strip() for c in md[2].strip('|').split('|')]
    half = 2.0 * 4.302652729911275 / math.sqrt(3) / 2.0  # t(0.975, 2) * sd 1 / sqrt 3
    assert cells[:6] == ['paper', '45', '10.65', '5.325', '1.065', '0.5325']
    assert cells[6] == f'92.0 [{92 - half:.1f}, {92 + half:.1f}]' and cells[11] == '3/3'
    assert cells[8] == '91.0 / ' + cells[8].split(' / ')[1]  # the worst of 91, 92, 93
    # plain text: the same cells, aligned
    assert sil_main(['sweep-table', str(tmp_path / 'summary.csv')]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0].split()[:2] == ['case', 'encounter_deg'] and set(text[1]) <= {'-', ' '} and len(text) == 8
    assert text[2].split()[:6] == ['paper', '45', '10.65', '5.325', '1.065', '0.5325']


def test_sweep_table_one_seed_several_modes_and_no_cases(tmp_path, capsys):
    p = plan(parse_spec({'base': SHORT, 'grid': {'mode': ['off', 'roll_only', 'integrated']}}))
    write_summary(tmp_path / 'summary.csv', summarise(p, synthetic_rows(p)))
    keys, recs = table_rows(read_summary(tmp_path))
    assert keys == ['mode'] and [r['mode'] for r in recs] == ['roll_only', 'integrated']
    text = format_table(keys, recs, markdown=True).splitlines()
    assert text[2].split('|')[-7].strip() == '91.0'  # one seed: the mean, no interval


def test_sweep_table_of_no_summary_is_one_line_and_exit_2(tmp_path, capsys):
    assert sil_main(['sweep-table', str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith('ERROR: cannot read ') and 'summary.csv' in err[0]
    (tmp_path / 'summary.csv').write_text('a,b\n1,2\n')
    assert sil_main(['sweep-table', str(tmp_path)]) == 2
    assert 'is not a sweep summary.csv' in capsys.readouterr().err
    p = plan(parse_spec({'base': SHORT, 'grid': {'mode': ['off']}}))
    write_summary(tmp_path / 'summary.csv', summarise(p, synthetic_rows(p)))
    assert sil_main(['sweep-table', str(tmp_path)]) == 2
    assert 'no controlled condition' in capsys.readouterr().err
