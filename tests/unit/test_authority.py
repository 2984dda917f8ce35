"""The fin-authority bound and the moments the fins must cancel (auv_sil.analysis.authority)."""
from __future__ import annotations

import numpy as np
import pytest

from auv_core.fin_lift import FinLiftParams, fin_authority
from auv_sil.analysis.authority import authority_row, format_authority
from auv_sil.sim.engine import run
from auv_sil.sim.scenario import Scenario, core_params


def test_moments_to_cancel_equal_the_roll_and_pitch_equations_left_side() -> None:
    """Second route to D_K, D_M in an OFF run (fins still, no fin moment): the roll and pitch
    rows of the plant's equations give D_K = a22 p_dot - U0 b22 p + zG W cos(theta) sin(phi)
    and D_M = c22 q_dot - U0 d22 q + zG W sin(theta); the two routes agree to 1 % of the std
    (central differences of a 1 ms record)."""
    s = Scenario.from_mapping({'duration_s': 20.0, 'transient_s': 5.0, 'mode': 'off', 'encounter_deg': 45.0})
    row = authority_row(s)
    rec = run(s, record=True).record
    vp = core_params(s).plant.vehicle
    a, b = vp.lateral_matrices()
    c, d = vp.vertical_matrices()
    acc = np.gradient(rec.nu, s.control_period, axis=0)
    window = rec.t >= s.statistics_from_s
    dk = a[1][1] * acc[:, 3] - vp.U0 * b[1][1] * rec.nu[:, 3] + vp.zG * vp.W * np.cos(rec.theta) * np.sin(rec.phi)
    dm = c[1][1] * acc[:, 4] - vp.U0 * d[1][1] * rec.nu[:, 4] + vp.zG * vp.W * np.sin(rec.theta)
    assert np.std(dk[window]) == pytest.approx(row.roll_total_std, rel=0.01)
    assert np.std(dm[window]) == pytest.approx(row.pitch_total_std, rel=0.01)
    assert np.max(np.abs(dk[window])) == pytest.approx(row.roll_total_peak, rel=0.01)
    assert row.roll_total_std > 1.0 and row.pitch_total_std > 10.0, 'the sea must load the hull'


def test_authority_is_the_fin_lift_bound_at_the_speed() -> None:
    s = Scenario.from_mapping({'preset': 'realistic', 'duration_s': 2.0, 'transient_s': 0.5, 'speed': 0.5,
                               'H13': 0.01, 'T1': 3.86})
    row = authority_row(s)
    auth = fin_authority(FinLiftParams.seed_fins(), 0.5, np.radians(20.0))
    assert row.roll_authority == auth.roll_max and row.pitch_authority == auth.pitch_max
    # the lift scales with U^2: 1.832 m/s gives (1.832 / 0.5)^2 times the moment
    fast = fin_authority(FinLiftParams.seed_fins(), 1.832, np.radians(20.0))
    assert fast.roll_max == pytest.approx(auth.roll_max * (1.832 / 0.5) ** 2, rel=1e-12)
    assert row.roll_ratio == pytest.approx(row.roll_total_peak / row.roll_authority)
    table = format_authority([row])
    assert table.count('\n') == 2 and '| 0.5 | 5 | 90 |' in table
