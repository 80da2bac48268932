"""Speed of :func:`contact_forces`: one call for four wheels, and a batch of 4096.

    python -m train.benchmarks.contact_forces [--repeats 5000]

Prints JSON with the median wall time per call [us] for the default path (numba when installed)
and the pure-numpy path. The physics step calls ``contact_forces`` once for four wheels at
240 Hz, so the four-wheel figure is the one that matters (target <= 15 us).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from rover_env.cli import command_prog
from rover_env.terramechanics.forces import HAVE_NUMBA, contact_forces, contact_forces_numpy
from rover_env.terramechanics.soil import SOIL_PRESETS, WheelGeometry


def median_us(fn, args, repeats: int) -> float:
    fn(*args)  # warm up (and compile)
    times = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        fn(*args)
        times[i] = time.perf_counter() - t0
    return float(np.median(times) * 1e6)


def run(repeats: int = 5000) -> dict:
    soil = SOIL_PRESETS["ishigami_lunar_simulant"]
    wheel = WheelGeometry(0.09, 0.11)
    rng = np.random.default_rng(0)
    four = (soil, wheel, np.full(4, 0.028), np.array([0.1, 0.2, 0.15, 0.3]),
            np.array([0.05, -0.1, 0.2, 0.0]))
    batch = (soil, wheel, rng.uniform(0.001, 0.04, 4096), rng.uniform(-0.9, 0.9, 4096),
             rng.uniform(-0.7, 0.7, 4096))
    return {
        "numba": HAVE_NUMBA,
        "four_wheels_us": median_us(contact_forces, four, repeats),
        "four_wheels_numpy_us": median_us(contact_forces_numpy, four, repeats),
        "batch_4096_us": median_us(contact_forces, batch, max(repeats // 50, 20)),
        "batch_4096_numpy_us": median_us(contact_forces_numpy, batch, max(repeats // 50, 20)),
    }


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.benchmarks.contact_forces"),
                                     description="median cost of contact_forces")
    parser.add_argument("--repeats", type=int, default=5000)
    args = parser.parse_args(argv)
    result = run(args.repeats)
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
