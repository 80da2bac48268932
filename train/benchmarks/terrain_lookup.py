"""Cost of the per-step terrain query ``height_and_normal`` for a rover's wheel centres.

    python -m train.benchmarks.terrain_lookup [--repeats 20000]

Times :meth:`SlopeTerrain.height_and_normal` (a constant normal, the cheapest terrain) against
:meth:`HeightMapTerrain.height_and_normal` on a generated 40 m x 40 m crater map at 5 cm cells,
on 4 and 6 points (the four- and six-wheeler's wheel centres, moved every call so that no
cache helps). Each is timed in 5 interleaved blocks (so that machine noise hits both alike);
prints JSON with the median cost per call [us] of each and their ratio per point count, and
the memory one 201 x 201 heightfield body adds to the process (per node).
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from rover_env.cli import command_prog, int_at_least
from rover_env.height_map import HAVE_NUMBA
from rover_env.terrain import SlopeTerrain
from rover_env.terrain_generators import CraterField, TerrainRecipe
from rover_env.terrain_grid import TerrainGrid

BLOCKS = 5


def _median_us(terrain, xs: np.ndarray, ys: np.ndarray) -> float:
    times = np.empty(len(xs))
    for k in range(len(xs)):
        x, y = xs[k], ys[k]
        t0 = time.perf_counter()
        terrain.height_and_normal(x, y)
        times[k] = time.perf_counter() - t0
    return float(np.median(times) * 1e6)


def crater_map():
    """The benchmark's height map: craters of 0.5-8 m on a 5 deg slope."""
    grid = TerrainGrid.from_size(40.0, 0.05)
    recipe = TerrainRecipe(grid, slope_deg=5.0, craters=CraterField(0.02, (0.5, 8.0)))
    return recipe.build(np.random.default_rng(0))


def run(repeats: int = 20000) -> dict:
    terrains = {"slope": SlopeTerrain(math.radians(5.0)), "height_map": crater_map()}
    rng = np.random.default_rng(1)
    result: dict = {"numba": HAVE_NUMBA}
    for n_points in (4, 6):
        xs = rng.uniform(-15.0, 15.0, (repeats, 1)) + rng.uniform(-0.4, 0.4, (repeats, n_points))
        ys = rng.uniform(-15.0, 15.0, (repeats, 1)) + rng.uniform(-0.4, 0.4, (repeats, n_points))
        for terrain in terrains.values():  # warm up (numba compiles on the first call)
            terrain.height_and_normal(xs[0], ys[0])
        medians: dict[str, list[float]] = {name: [] for name in terrains}
        block = max(1, repeats // BLOCKS)
        for b in range(BLOCKS):
            rows = slice(b * block, (b + 1) * block)
            for name, terrain in terrains.items():
                medians[name].append(_median_us(terrain, xs[rows], ys[rows]))
        slope_us = float(np.median(medians["slope"]))
        map_us = float(np.median(medians["height_map"]))
        result[f"{n_points}_points"] = {"slope_us": slope_us, "height_map_us": map_us,
                                        "height_map_to_slope_ratio": map_us / slope_us}
    return result


def _rss_bytes() -> int:
    """Resident set size of this process [bytes] (Linux ``/proc/self/statm``)."""
    import os

    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def heightfield_memory(nodes_per_side: int = 201) -> dict:
    """RSS added by one map's PyBullet heightfield body (``add_to_pybullet`` in a DIRECT client,
    its collision grid at the map's own cell), per node: what ``MAX_COLLISION_NODES`` bounds."""
    import pybullet as p

    from rover_env.height_map import HeightMapTerrain

    heights = np.random.default_rng(2).normal(0.0, 0.02, (nodes_per_side, nodes_per_side))
    terrain = HeightMapTerrain(heights, 0.05, collision_cell_size_m=0.05)
    client = p.connect(p.DIRECT)
    try:
        before = _rss_bytes()
        terrain.add_to_pybullet(client)
        added = _rss_bytes() - before
    finally:
        p.disconnect(client)
    nodes = nodes_per_side * nodes_per_side
    return {"heightfield_nodes": nodes, "heightfield_rss_added_mb": added / 1e6,
            "heightfield_bytes_per_node": added / nodes}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.benchmarks.terrain_lookup"),
                                     description="height_and_normal: slope vs height map")
    parser.add_argument("--repeats", type=int_at_least(BLOCKS), default=20000,
                        help="calls timed per terrain and point count")
    args = parser.parse_args(argv)
    result = {**run(args.repeats), **heightfield_memory()}
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
