"""Cost of the per-step terrain query ``height_and_normal`` for a rover's wheel centres.

    python -m train.benchmarks.terrain_lookup [--repeats 20000]

Times :meth:`SlopeTerrain.height_and_normal` (a constant normal, the cheapest terrain) against
:meth:`HeightMapTerrain.height_and_normal` on a generated 40 m x 40 m crater map at 5 cm cells,
on 4 and 6 points (the four- and six-wheeler's wheel centres, moved every call so that no
cache helps). Each is timed in 5 interleaved blocks (so that machine noise hits both alike);
prints JSON with the median cost per call [us] of each and their ratio per point count, the
memory one 201 x 201 heightfield adds to the process per node (the contact body, and the
same heightfield drawn by PyBullet's renderer), and a 100 m x 100 m map at 5 cm in full: its heights, its
soil indices and its physics body (``map_100m_mb``, the target being 50 MB per env).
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


def _heap_bytes() -> int | None:
    """Bytes the C heap holds in use (glibc's ``mallinfo2``: small blocks plus mmapped ones),
    or None without it. Unlike RSS it does not count the pages of freed construction
    temporaries that the heap keeps resident."""
    import ctypes
    import ctypes.util

    class _MallInfo2(ctypes.Structure):
        _fields_ = [(name, ctypes.c_size_t) for name in (
            "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
            "fordblks", "keepcost")]

    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c"))
        libc.mallinfo2.restype = _MallInfo2
    except (OSError, AttributeError, TypeError):
        return None
    info = libc.mallinfo2()
    return int(info.uordblks + info.hblkhd)


def _added(action) -> tuple[float, float | None]:
    """(RSS, heap in use) [bytes] that ``action()`` adds."""
    rss, heap = _rss_bytes(), _heap_bytes()
    action()
    heap_after = _heap_bytes()
    return (float(_rss_bytes() - rss),
            None if heap is None or heap_after is None else float(heap_after - heap))


def _in_fresh_process(fn, *args) -> dict:
    """``fn(*args)`` in a new interpreter (spawned): RSS differences measured after other
    allocations and frees of this process would reuse their freed pages."""
    import concurrent.futures
    import multiprocessing

    with concurrent.futures.ProcessPoolExecutor(
            1, mp_context=multiprocessing.get_context("spawn")) as pool:
        return pool.submit(fn, *args).result()


def _warm_up(terrain) -> None:
    """Compile the lookup (numba) and make PyBullet's first heightfield, whose one-off
    allocations are not the map's."""
    import pybullet as p

    from rover_env.height_map import HeightMapTerrain

    terrain.height_m(np.zeros(4), np.zeros(4))
    client = p.connect(p.DIRECT)
    HeightMapTerrain(np.zeros((3, 3)), 0.05).add_to_pybullet(client)
    p.disconnect(client)


def _heightfield_rss(nodes_per_side: int, drawn: bool) -> tuple[float, float | None]:
    """(RSS, heap in use) [bytes] added by a map's heightfield body at its own collision cell:
    the env's contact body (``add_to_pybullet``, not drawn) or, ``drawn``, the same shape in a
    body without a visual, which PyBullet's renderer draws from a mesh it makes of it."""
    import pybullet as p

    from rover_env.height_map import HeightMapTerrain

    heights = np.random.default_rng(2).normal(0.0, 0.02, (nodes_per_side, nodes_per_side))
    terrain = HeightMapTerrain(heights, 0.05, collision_cell_size_m=0.05)
    _warm_up(terrain)
    client = p.connect(p.DIRECT)

    def drawn_body() -> None:
        col, position = terrain.heightfield_shape(client)
        p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col, basePosition=position,
                          physicsClientId=client)

    return _added(drawn_body if drawn else lambda: terrain.add_to_pybullet(client))


def heightfield_memory(nodes_per_side: int = 201) -> dict:
    """RSS and heap added by one map's PyBullet heightfield in a DIRECT client (each in a fresh
    process), its collision grid at the map's own cell, per node: the env's contact body
    (``heightfield_*``, what ``MAX_COLLISION_NODES`` bounds) and the same heightfield drawn by
    PyBullet's renderer (``drawing_*``: why the contact body is not drawn)."""
    nodes = nodes_per_side * nodes_per_side
    result: dict = {"heightfield_nodes": nodes}
    for key, drawn in (("heightfield", False), ("drawing", True)):
        rss, heap = _in_fresh_process(_heightfield_rss, nodes_per_side, drawn)
        result[f"{key}_rss_added_mb"] = rss / 1e6
        result[f"{key}_bytes_per_node"] = rss / nodes
        result[f"{key}_heap_bytes_per_node"] = None if heap is None else heap / nodes
    return result


def _map_memory(size_m: float, cell_m: float) -> dict:
    """:func:`map_memory` in this process."""
    import pybullet as p

    from rover_env.height_map import HeightMapTerrain
    from rover_env.soil_map import SoilMap
    from rover_env.terramechanics import SOIL_PRESETS

    n = round(size_m / cell_m) + 1
    heights = np.random.default_rng(3).normal(0.0, 0.05, (n, n)).astype(np.float32)
    terrain = HeightMapTerrain(heights, cell_m)
    del heights
    soils = (SOIL_PRESETS["lete_sand"], SOIL_PRESETS["dry_sand_lll"])
    soil_map = SoilMap(np.zeros((n, n), np.uint8), soils, cell_m)
    _warm_up(terrain)
    client = p.connect(p.DIRECT)
    rss, heap = _added(lambda: terrain.add_to_pybullet(client))
    arrays_mb = (terrain.heights_m.nbytes + soil_map.indices.nbytes) / 1e6
    return {"map_100m_nodes": n * n,
            "map_100m_collision_cell_m": round(terrain.collision_cell_size_m, 6),
            "map_100m_arrays_mb": arrays_mb, "map_100m_body_rss_mb": rss / 1e6,
            "map_100m_body_heap_mb": None if heap is None else heap / 1e6,
            "map_100m_mb": arrays_mb + rss / 1e6,
            "map_100m_held_mb": None if heap is None else arrays_mb + heap / 1e6}


def map_memory(size_m: float = 100.0, cell_m: float = 0.05) -> dict:
    """What a ``size_m`` square map at ``cell_m`` costs per env [MB] (in a fresh process): its
    float32 heights and a uint8 soil map over the same grid (``arrays``), plus the RSS its
    physics body adds at the default collision cap (``map_100m_mb``) or the heap it holds
    (``map_100m_held_mb``)."""
    return _in_fresh_process(_map_memory, size_m, cell_m)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog=command_prog("train.benchmarks.terrain_lookup"),
                                     description="height_and_normal: slope vs height map")
    parser.add_argument("--repeats", type=int_at_least(BLOCKS), default=20000,
                        help="calls timed per terrain and point count")
    args = parser.parse_args(argv)
    result = {**run(args.repeats), **heightfield_memory(), **map_memory()}
    print(json.dumps(result, indent=2))
    return result


if __name__ == "__main__":
    main()
