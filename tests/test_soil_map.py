"""SoilMap: nearest-node lookup, clamping, read-only storage, checks; drift patches' cover."""

from __future__ import annotations

import numpy as np
import pytest

from rover_env.soil_map import DRIFT_SAND, FIRM_CRUST, SoilMap, drift_soil_map, drifts
from rover_env.terrain_grid import TerrainGrid
from rover_env.terramechanics import SOIL_PRESETS


def _map():
    indices = np.zeros((3, 4), dtype=int)
    indices[1, 2] = 1
    indices[2, 3] = 2
    soils = (FIRM_CRUST, DRIFT_SAND, SOIL_PRESETS["lunar_nominal"])
    return SoilMap(indices, soils, 0.5, origin_m=(1.0, 2.0))  # nodes x 1..2.5, y 2..3


def test_index_at_the_nearest_node_clamped_outside():
    m = _map()
    assert m.index_at(2.0, 2.5) == 1
    assert m.index_at(2.2, 2.7) == 1  # nearest node (2, 1)
    assert m.index_at(2.26, 2.5) == 0  # nearer (3, 1)
    assert m.index_at(99.0, 99.0) == 2 and m.index_at(-99.0, -99.0) == 0
    out = m.index_at(np.array([[2.0, 2.5]]), np.array([[2.5, 3.0]]))
    assert out.shape == (1, 2) and out.tolist() == [[1, 2]]
    assert m.soils_at([2.0, 1.0, 2.5], [2.5, 2.0, 3.0]) == [DRIFT_SAND, FIRM_CRUST,
                                                           SOIL_PRESETS["lunar_nominal"]]


def test_soil_map_is_read_only():
    m = _map()
    assert m.indices.dtype == np.uint8 and not m.indices.flags.writeable
    with pytest.raises(ValueError):
        m.indices[0, 0] = 1
    with pytest.raises(AttributeError):
        m.soils = (FIRM_CRUST,)
    assert m.grid.extent_m == (1.0, 2.5, 2.0, 3.0)


@pytest.mark.parametrize("indices, soils, field", [
    (np.full((2, 2), 2), (FIRM_CRUST, DRIFT_SAND), "indices"),
    (np.full((2, 2), -1), (FIRM_CRUST,), "indices"),
    (np.zeros((2, 2)), (FIRM_CRUST,), "indices"),  # floats
    (np.zeros(4, dtype=int), (FIRM_CRUST,), "indices"),
    (np.zeros((2, 2), dtype=int), (), "soils"),
    (np.zeros((2, 2), dtype=int), ("lete_sand",), r"soils\[0\]"),
])
def test_bad_soil_maps_name_the_field(indices, soils, field):
    with pytest.raises(ValueError, match=f"^{field}="):
        SoilMap(indices, soils, 0.1)


@pytest.mark.parametrize("cover", [0.0, 0.1, 0.35, 0.8, 1.0])
def test_drift_cover_fraction_is_the_requested_one(cover):
    grid = TerrainGrid.from_size(30.0, 0.1)
    m = drift_soil_map(np.random.default_rng(0), grid, cover_fraction=cover, patch_scale_m=1.5)
    assert m.soils == (FIRM_CRUST, DRIFT_SAND)
    assert m.cover_fraction(1) == pytest.approx(cover, abs=1e-3)


def test_drifts_are_patches_deterministic_per_seed():
    grid = TerrainGrid.from_size(30.0, 0.1)
    a = drifts(np.random.default_rng(1), grid, 0, 1, 0.3, 2.0)
    np.testing.assert_array_equal(a, drifts(np.random.default_rng(1), grid, 0, 1, 0.3, 2.0))
    assert (a != drifts(np.random.default_rng(2), grid, 0, 1, 0.3, 2.0)).mean() > 0.1
    # patches, not salt and pepper: few neighbours differ (edges of ~2 m patches at 10 cm)
    assert (a[:, 1:] != a[:, :-1]).mean() < 0.05
    # the crust is the firmer soil: it sinks less under the same plate pressure
    assert FIRM_CRUST.k_phi > DRIFT_SAND.k_phi and FIRM_CRUST.n < DRIFT_SAND.n


@pytest.mark.parametrize("kwargs, field", [
    ({"cover_fraction": 1.5}, "cover_fraction"),
    ({"patch_scale_m": 0.0}, "patch_scale_m"),
    ({"drift_soil_index": 256}, "drift_soil_index"),
    ({"base_soil_index": 1.0}, "base_soil_index"),
])
def test_bad_drift_parameters_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}="):
        drifts(np.random.default_rng(0), TerrainGrid(5, 5, 0.1), **kwargs)
