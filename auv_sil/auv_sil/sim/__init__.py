"""Simulation in-process: the scenario and its presets, the engine that couples the wave,
plant, sensor and controller cores without DDS, and a run's statistics."""
