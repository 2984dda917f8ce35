"""The engine's fused loop for realistic sensors (``auv_sil.sim.engine_realistic_jit``) against
the per-step path through the classes (``engine.run(fused=False)``, what the nodes call).

Claims checked here:

- on the realistic preset, with either law, every control mode, the paper law with coupled
  model terms and the wave feedforward, a stuck fin, the servo's own rate as the encoder's
  rate, a 1 kHz control rate, other seeds and encounter angles: the fused run's record
  (roll, pitch, wave moments, fin angles and rates, commands, velocities) and statistics
  equal the per-step run's bit for bit. The per-step run samples the IMU and the encoder
  through ``Imu.sample`` / ``FinEncoder.report`` (plain floats), and its IMU draws its
  normals one sample at a time, so this is also the closed-loop proof that the compiled
  sensors and the up-front draws are the reference's; it samples the DVL and the depth
  sensor too, which the fused loop leaves out (they feed no engine core);
- ``engine.run`` takes the fused path by default exactly when every core is compiled and the
  sensors are realistic; with the reference cores it steps the classes.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from auv_sil.sim import engine, engine_realistic
from auv_sil.sim.scenario import Scenario

CASES = {
    'observer': {'law': 'observer_smc'},
    'observer_off': {'law': 'observer_smc', 'mode': 'off'},
    'observer_roll_only': {'law': 'observer_smc', 'mode': 'roll_only', 'encounter_deg': 45.0, 'seed': 4},
    'observer_stuck_fin': {'law': 'observer_smc', 'stuck_fin': 2, 'depth_m': 10.0},
    'observer_servo_rate': {'law': 'observer_smc', 'encoder_rate': 'servo', 'seed': 9},
    'observer_1khz': {'law': 'observer_smc', 'control_rate_hz': 1000.0, 'duration_s': 2.0},
    'paper': {},
    'paper_coupled_feedforward': {'model_terms': 'paper', 'disturbance': 'feedforward', 'encounter_deg': 135.0},
    'paper_roll_only_1khz': {'mode': 'roll_only', 'control_rate_hz': 1000.0, 'duration_s': 2.0},
}


def _scenario(over):
    values = {'preset': 'realistic', 'duration_s': 8.0, 'transient_s': 1.0, 'encounter_deg': 90.0,
              **over}
    return Scenario.from_mapping(values)


@pytest.mark.parametrize('name', list(CASES))
def test_fused_realistic_run_equals_the_per_step_run_bit_for_bit(name):
    s = _scenario(CASES[name])
    assert engine_realistic.fusable(engine.build_cores(s))
    fused = engine.run(s, record=True)
    steps = engine.run(s, record=True, fused=False)
    assert fused.steps == steps.steps == s.n_steps
    for f in dataclasses.fields(fused.record):
        a, b = getattr(fused.record, f.name), getattr(steps.record, f.name)
        assert a.tobytes() == b.tobytes(), f.name
    assert fused.stats == steps.stats
    if 'off' not in name:
        assert np.max(np.abs(fused.record.rate_cmd)) > 1e-3  # the law moved the fins


def test_the_fused_path_is_the_default_only_with_compiled_cores():
    s = _scenario({'law': 'observer_smc', 'duration_s': 2.0})
    assert engine_realistic.fusable(engine.build_cores(s))
    assert not engine_realistic.fusable(engine.build_cores(s, compiled=False))
    assert not engine_realistic.fusable(engine.build_cores(Scenario(duration_s=2.0)))  # ideal sensors
    ref = engine.run(s, compiled=False, record=True)  # steps the reference classes
    fast = engine.run(s, record=True)
    # the reference wave wrench (numpy) rounds differently (test_compiled_cores.py): the same
    # run to far below the sensors' noise
    assert np.max(np.abs(ref.record.phi - fast.record.phi)) < 1e-9
    assert np.max(np.abs(ref.record.rate_cmd - fast.record.rate_cmd)) < 1e-6
    with pytest.raises(ValueError, match='compiled'):
        engine_realistic.run_fused(s, engine.build_cores(s, compiled=False), False)


@pytest.mark.parametrize('preset', ['realistic', 'paper'])
def test_reused_wave_loads_give_the_bits_of_new_ones(preset, monkeypatch):
    """``core_cache``: the runs of one sea share one ``HullWaveLoads``; every run, fused or
    per step, after other runs on the same object, equals a run on a newly built one."""
    from auv_sil.sim import core_cache

    core_cache.clear()
    base = {'preset': preset, 'duration_s': 3.0, 'transient_s': 1.0, 'law': 'observer_smc' if preset == 'realistic'
            else 'paper_smc'}
    runs = [Scenario.from_mapping({**base, 'mode': m}) for m in ('off', 'integrated', 'roll_only')]
    assert engine.build_cores(runs[0]).waves is engine.build_cores(runs[1]).waves
    other = Scenario.from_mapping({**base, 'seed': 2})
    assert engine.build_cores(other).waves is not engine.build_cores(runs[0]).waves
    shared = [engine.run(s, record=True, fused=fused) for s in runs for fused in (True, False)]
    shared += [engine.run(runs[0], record=True)]  # the first again, after the others
    monkeypatch.setenv('AUV_SIL_WAVE_CACHE', '0')
    assert engine.build_cores(runs[0]).waves is not engine.build_cores(runs[0]).waves
    fresh = [engine.run(s, record=True, fused=fused) for s in runs for fused in (True, False)]
    fresh += [engine.run(runs[0], record=True)]
    for a, b in zip(shared, fresh):
        for f in dataclasses.fields(a.record):
            assert getattr(a.record, f.name).tobytes() == getattr(b.record, f.name).tobytes(), f.name
    core_cache.clear()


def test_wave_loads_from_the_disk_cache_give_the_bits_of_new_ones(tmp_path, monkeypatch):
    """``core_cache.disk_cache``: the first run stores its sea, a later process (here: the
    memory cache cleared) loads it instead of building it, and the run is the same to the
    bit; a damaged file is rebuilt; other parameters make another file."""
    from auv_sil.sim import core_cache

    monkeypatch.setenv('AUV_SIL_WAVE_CACHE_DIR', str(tmp_path))
    s = _scenario({'law': 'observer_smc', 'duration_s': 3.0})
    core_cache.clear()
    new = engine.run(s, record=True)
    core_cache.clear()
    with core_cache.disk_cache():
        first = engine.run(s, record=True)  # builds and stores
    files = list(tmp_path.glob('*.pkl'))
    assert len(files) == 1
    core_cache.clear()
    built = []
    real = core_cache.HullWaveLoads

    def counting(*a, **kw):
        built.append(1)
        return real(*a, **kw)

    monkeypatch.setattr(core_cache, 'HullWaveLoads', counting)
    with core_cache.disk_cache():
        loaded = engine.run(s, record=True)
    assert built == []  # from the file
    for res in (first, loaded):
        for f in dataclasses.fields(res.record):
            assert getattr(res.record, f.name).tobytes() == getattr(new.record, f.name).tobytes(), f.name
    files[0].write_bytes(b'not a pickle')
    core_cache.clear()
    with core_cache.disk_cache():
        again = engine.run(s, record=True)
    assert built == [1] and again.record.phi.tobytes() == new.record.phi.tobytes()
    core_cache.clear()
    with core_cache.disk_cache():
        engine.run(_scenario({'law': 'observer_smc', 'duration_s': 3.0, 'seed': 5}))
    assert len(list(tmp_path.glob('*.pkl'))) == 2
    assert not list(tmp_path.glob('*.tmp'))
    core_cache.clear()
