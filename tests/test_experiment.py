"""The paper's experiment in-process: what the grid must show, and that it is deterministic.

One module-scoped run of the 18-run grid (2 depths x 3 encounter angles x 3 modes) at a
shortened record (60 s, statistics from 20 s) in the paper's feedforward mode feeds the
assertions; the documented full-length figures are in docs/model.md.
"""
from __future__ import annotations

import dataclasses

import pytest

from auv_sil import engine
from auv_sil.experiment import paper_scenarios, run_experiment
from auv_sil.results import format_tables
from auv_sil.scenario import Disturbance, Scenario

BASE = Scenario.from_mapping({'duration_s': 60.0, 'transient_s': 20.0, 'seed': 1})


@pytest.fixture(scope='module')
def grid():
    rows, _ = run_experiment(paper_scenarios(BASE, [Disturbance.FEEDFORWARD]), jobs=2)
    by = {(r.scenario.depth_m, r.scenario.encounter_deg, r.scenario.mode.name): r for r in rows}
    assert len(by) == 18
    return rows, by


def test_roll_only_leaves_pitch_within_10_percent(grid):
    _, by = grid
    for d in (5.0, 10.0):
        for g in (45.0, 90.0, 135.0):
            off = by[(d, g, 'OFF')].stats.pitch_var_deg2
            ro = by[(d, g, 'ROLL_ONLY')].stats.pitch_var_deg2
            assert abs(ro / off - 1.0) <= 0.10, (d, g, ro, off)


def test_efficiencies_are_filled_against_the_matching_off_run(grid):
    rows, by = grid
    for r in rows:
        off = by[(r.scenario.depth_m, r.scenario.encounter_deg, 'OFF')]
        expected = 100.0 * (off.stats.roll_var_deg2 - r.stats.roll_var_deg2) / off.stats.roll_var_deg2
        assert r.roll_efficiency_pct == pytest.approx(expected, rel=1e-12)
    text = format_tables(rows)
    assert 'TABLE II' in text and 'TABLE III' in text and '98.94' in text  # the paper's column


def test_same_seed_gives_bit_identical_results(grid):
    """Re-running a scenario, alone and in another worker layout, reproduces every number."""
    _, by = grid
    for key in ((5.0, 90.0, 'INTEGRATED'), (10.0, 45.0, 'ROLL_ONLY')):
        first = by[key]
        again = engine.run(first.scenario)
        assert again.stats == first.stats  # dataclass equality: every float bit-identical
    rows1, _ = run_experiment([by[(5.0, 135.0, 'OFF')].scenario, by[(5.0, 135.0, 'INTEGRATED')].scenario], jobs=1)
    assert [r.stats for r in rows1] == [by[(5.0, 135.0, 'OFF')].stats, by[(5.0, 135.0, 'INTEGRATED')].stats]


def test_different_seeds_give_different_seas():
    a = engine.run(dataclasses.replace(BASE, duration_s=20.0, transient_s=5.0, mode=BASE.mode.OFF))
    b = engine.run(dataclasses.replace(BASE, duration_s=20.0, transient_s=5.0, mode=BASE.mode.OFF, seed=2))
    assert a.stats.roll_var_deg2 != b.stats.roll_var_deg2
