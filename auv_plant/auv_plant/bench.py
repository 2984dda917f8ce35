"""Cost of one ``Plant.step`` (1 ms control period = one RK4 step), in microseconds: the
median and the minimum over repeated runs of the process CPU time (CPU time and the
minimum are the figures least disturbed by other load on a shared machine).

Run: ``PYTHONPATH=auv_plant python3 -m auv_plant.bench [--steps N] [--repeats R]``.
Not a test: timing depends on the machine. Commands and wave wrenches are numpy arrays, as
the in-process engine passes them; the fins keep moving (no fast exit at rest).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from auv_core.actuator import ActuatorMode, ActuatorParams
from auv_core.fins import FinParams
from auv_plant.model import Plant, PlantParams


def step_times_us(params: PlantParams, steps: int, repeats: int, seed: int = 0,
                  paired: bool = True) -> list[float]:
    """Mean time per ``step`` (us) over ``steps`` steps, for each of ``repeats`` runs.
    ``paired``: fins 1, 3 and 2, 4 get equal commands (the seed's two fin pairs)."""
    rng = np.random.default_rng(seed)
    # a slowly varying fin-rate command (0.5 Hz, 0.8 rad/s) flaps the fins +-0.25 rad,
    # inside their stops, as a controller would; wave wrench random
    t = np.arange(steps) * 1e-3
    gains = [1.0, -1.0, 1.0, -1.0] if paired else [1.0, -1.0, 0.9, -0.8]
    cmds = [np.full(4, 0.8 * np.cos(2 * np.pi * 0.5 * tk)) * gains for tk in t]
    taus = [rng.normal(size=6) * [50, 500, 500, 80, 300, 100] for _ in range(steps)]
    results = []
    plant = Plant(params)
    for _ in range(repeats):
        plant.reset()
        step = plant.step
        t0 = time.process_time()
        for k in range(steps):
            step(cmds[k], taus[k])
        results.append((time.process_time() - t0) / steps * 1e6)
    return results


def main(argv: list[str] | None = None) -> int:
    """CLI entry: print the median us per step for each actuator mode."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('--steps', type=int, default=5000)
    ap.add_argument('--repeats', type=int, default=21)
    args = ap.parse_args(argv)
    if args.steps < 1 or args.repeats < 1:
        print('ERROR: --steps and --repeats must be >= 1', file=sys.stderr)
        return 2
    cases = {
        'ideal (seed)': PlantParams(actuator=ActuatorParams(mode=ActuatorMode.IDEAL)),
        'limited (default)': PlantParams(),
        'limited + steady lift': PlantParams(fins=FinParams(steady_lift=True)),
    }
    runs = [(name, params, True) for name, params in cases.items()]
    runs.append(('limited, unpaired fins', PlantParams(), False))
    for name, params, paired in runs:
        us = step_times_us(params, args.steps, args.repeats, paired=paired)
        print(f'{name:24s} median {statistics.median(us):6.2f}  min {min(us):6.2f} '
              'us per 1 ms step')
    return 0


if __name__ == '__main__':
    sys.exit(main())
