"""``sil score`` on a tiny sweep (2 conditions x 2 seeds x short records) writes every column."""
from __future__ import annotations

import csv
import math

import pytest

from auv_sil.sweeps.score import SCORE_COLUMNS, ScoreSetup, leaderboard, run_score, score_plan
from auv_sil.sweeps.sweep import connect, fin_wear


def test_fin_wear_counts_travel_reversals_and_stops():
    import numpy as np

    t = np.arange(0.0, 60.0, 0.01)
    a = np.radians(10.0) * np.sin(2 * math.pi * 0.5 * t)  # 0.5 Hz, 10 deg: 60 reversals per minute
    ang = np.stack([a, a, np.full_like(a, np.radians(20.0)), np.zeros_like(a)], axis=1)
    w = fin_wear(t, ang, math.radians(20.0))
    assert w['fin_reversals_per_min'] == pytest.approx(0.5 * 60, abs=1.0)  # two fins of four
    assert w['fin_travel_deg_per_min'] == pytest.approx(0.5 * 40.0 * 30.0, rel=0.01)
    assert w['fin_time_at_stops_pct'] == pytest.approx(25.0, abs=0.5)


def test_tiny_score_writes_every_column(tmp_path):
    setup = ScoreSetup(law='lqg', seeds=2, duration_s=6.0, transient_s=2.0,
                       conditions=((5.0, 90.0), (10.0, 135.0)), bounds=('preview', 'causal'))
    assert len(score_plan(setup).runs) == 2 * 2 * 3
    with connect(n_workers=1) as client:
        recs = run_score(setup, tmp_path, client)
    assert len(recs) == 2
    rows = list(csv.DictReader((tmp_path / 'score.csv').open()))
    assert list(rows[0]) == SCORE_COLUMNS
    for r in rows:
        for col in SCORE_COLUMNS:
            assert r[col] not in ('', 'nan'), col
    assert (tmp_path / 'score.md').read_text().startswith('# Score: lqg')
    assert (tmp_path / 'score.png').stat().st_size > 1000
    assert len(list((tmp_path / 'bounds').glob('*.json'))) == 4
    assert '| lqg |' in leaderboard([tmp_path])
