"""HeightMapTerrain: continuity of height and normal, accuracy of the normal, the map's edges,
files, the PyBullet body (ray tests) and input checks."""

from __future__ import annotations

import math

import numpy as np
import pybullet as p
import pytest

from rover_env.height_map import (
    MAX_COLLISION_NODES,
    HeightMapTerrain,
    _height_and_normal_loops,
    _height_and_normal_numpy,
)

CELL_M = 0.05


def _sinusoids(x, y):
    """A smooth analytic field [m] and its gradient."""
    z = 0.10 * np.sin(2 * np.pi * x / 2.0) + 0.05 * np.cos(2 * np.pi * y / 1.5 + 0.3)
    gx = 0.10 * 2 * np.pi / 2.0 * np.cos(2 * np.pi * x / 2.0)
    gy = -0.05 * 2 * np.pi / 1.5 * np.sin(2 * np.pi * y / 1.5 + 0.3)
    return z, gx, gy


def _smooth_terrain(origin_m=None, cell_m=CELL_M, nx=121, ny=81):
    t = HeightMapTerrain(np.zeros((ny, nx)), cell_m, origin_m)
    x = t.grid.node_x_m()[None, :]
    y = t.grid.node_y_m()[:, None]
    return HeightMapTerrain(_sinusoids(x, y)[0], cell_m, origin_m)


@pytest.fixture(scope="module")
def rough():
    rng = np.random.default_rng(7)
    return HeightMapTerrain(rng.normal(0.0, 0.05, (40, 50)), 0.1, origin_m=(2.0, -3.0))


def test_height_equals_the_nodes_at_nodes(rough):
    ys, xs = np.meshgrid(rough.grid.node_y_m(), rough.grid.node_x_m(), indexing="ij")
    np.testing.assert_allclose(rough.height_m(xs, ys), rough.heights_m, atol=1e-12)
    assert rough.heights_m.dtype == np.float32 and not rough.heights_m.flags.writeable


@pytest.mark.parametrize("axis", ["x", "y"])
def test_height_and_normal_are_continuous_across_cell_edges(rough, axis):
    rng = np.random.default_rng(1)
    x0, y0 = rough.origin_m
    k = rng.integers(1, 38, 50)  # interior edges
    along = rng.uniform(0.0, 38.0, 50)
    eps = 1e-9
    if axis == "x":  # edges x = const
        xa, ya = x0 + k * 0.1 - eps, y0 + along * 0.1
        xb, yb = x0 + k * 0.1 + eps, ya
    else:
        xa, ya = x0 + along * 0.1, y0 + k * 0.1 - eps
        xb, yb = xa, y0 + k * 0.1 + eps
    ha, na = rough.height_and_normal(xa, ya)
    hb, nb = rough.height_and_normal(xb, yb)
    # the heights' gradient is O(1), so 2e-9 apart they differ by ~1e-8; the normal likewise
    assert np.abs(ha - hb).max() < 1e-7
    assert np.abs(na - nb).max() < 1e-7
    # the bilinear gradient itself jumps there: the test would see a rough map's kinks
    gx_a = (rough.height_m(xa + 1e-6, ya) - rough.height_m(xa - 1e-6, ya)) / 2e-6
    gx_b = (rough.height_m(xb + 1e-6, yb) - rough.height_m(xb - 1e-6, yb)) / 2e-6
    if axis == "x":
        assert np.abs(gx_a - gx_b).max() > 1e-3


def test_normal_matches_the_analytic_gradient_and_finite_differences():
    """Sinusoids of 2 m and 1.5 m wavelength at 5 cm cells: the interpolated normal agrees with
    the exact normal to 3e-3 (0.17 deg) and with central differences of our height over one cell
    to 3e-3: both errors are O(cell^2), (k c)^2 / 6 of the gradient for the central differences
    and c^2 / 8 of its second derivative for the interpolation, 2.7e-3 together here."""
    t = _smooth_terrain()
    rng = np.random.default_rng(3)
    x_min, x_max, y_min, y_max = t.extent_m
    x = rng.uniform(x_min + 0.2, x_max - 0.2, 500)
    y = rng.uniform(y_min + 0.2, y_max - 0.2, 500)
    _, gx, gy = _sinusoids(x, y)
    exact = np.stack([-gx, -gy, np.ones_like(gx)], -1)
    exact /= np.linalg.norm(exact, axis=-1, keepdims=True)
    n = t.normal(x, y)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-12)
    assert np.abs(n - exact).max() < 3e-3
    d = CELL_M
    fgx = (t.height_m(x + d, y) - t.height_m(x - d, y)) / (2 * d)
    fgy = (t.height_m(x, y + d) - t.height_m(x, y - d)) / (2 * d)
    fd = np.stack([-fgx, -fgy, np.ones_like(fgx)], -1)
    fd /= np.linalg.norm(fd, axis=-1, keepdims=True)
    assert np.abs(n - fd).max() < 3e-3


def test_compiled_loop_numpy_twin_and_shapes_agree(rough):
    rng = np.random.default_rng(5)
    x = rng.uniform(0.0, 8.0, 300)  # partly off the map (x in [2, 6.9], y in [-3, 0.9])
    y = rng.uniform(-5.0, 2.0, 300)
    h, n = rough.height_and_normal(x, y)
    hn, nn = _height_and_normal_numpy(x, y, rough.heights_m, 2.0, -3.0, 10.0)
    hl, nl = np.empty(300), np.empty((300, 3))
    _height_and_normal_loops(x, y, rough.heights_m, 2.0, -3.0, 10.0, hl, nl)
    np.testing.assert_allclose(h, hn, atol=1e-14)
    np.testing.assert_allclose(n, nn, atol=1e-14)
    np.testing.assert_allclose(hl, hn, atol=1e-14)
    np.testing.assert_allclose(nl, nn, atol=1e-14)
    h2, n2 = rough.height_and_normal(x.reshape(3, 100), y.reshape(3, 100))
    assert h2.shape == (3, 100) and n2.shape == (3, 100, 3)
    hs, ns = rough.height_and_normal(3.0, -1.0)
    assert hs.shape == () and ns.shape == (3,)
    assert rough.height_m(x[:4], 0.5).shape == (4,)


def test_outside_the_map_edge_values_extend_and_contains(rough):
    x_min, x_max, y_min, y_max = rough.extent_m
    assert (x_min, y_min) == (2.0, -3.0)
    assert x_max == pytest.approx(2.0 + 49 * 0.1) and y_max == pytest.approx(-3.0 + 39 * 0.1)
    y = np.linspace(y_min, y_max, 7)
    np.testing.assert_allclose(rough.height_m(x_min - 5.0, y), rough.height_m(x_min, y))
    np.testing.assert_allclose(rough.height_m(x_max + 5.0, y), rough.height_m(x_max, y))
    assert rough.height_m(x_min - 1.0, y_min - 1.0) == pytest.approx(rough.heights_m[0, 0])
    n = rough.normal(x_min - 1.0, y)  # no tilt along the outward x
    assert np.all(n[:, 0] == 0.0) and np.all(n[:, 2] > 0.0)
    inside = rough.contains([x_min, x_max, x_min - 1e-9, 3.0, 3.0], [y_min, y_max, 0.0, 0.0,
                                                                    y_max + 0.01])
    assert inside.tolist() == [True, True, False, True, False]


def test_default_grid_is_centred_and_slope_is_the_least_squares_plane():
    ys, xs = np.mgrid[0:31, 0:41] * 0.1
    rng = np.random.default_rng(2)
    h = 0.2 * xs - 0.1 * ys + rng.normal(0.0, 0.01, xs.shape)
    t = HeightMapTerrain(h, 0.1)
    assert t.extent_m == pytest.approx((-2.0, 2.0, -1.5, 1.5))
    a = np.column_stack([xs.ravel(), ys.ravel(), np.ones(xs.size)])
    gx, gy, _ = np.linalg.lstsq(a, h.ravel(), rcond=None)[0]
    assert t.slope_rad == pytest.approx(math.atan(math.hypot(gx, gy)), rel=1e-6)


def test_npy_and_png16_round_trips(tmp_path, rough):
    rough.save_npy(tmp_path / "m.npy")
    back = HeightMapTerrain.from_file(tmp_path / "m.npy", 0.1, origin_m=(2.0, -3.0))
    np.testing.assert_array_equal(back.heights_m, rough.heights_m)
    z_range = rough.save_png16(tmp_path / "m.png")
    png = HeightMapTerrain.from_file(tmp_path / "m.png", 0.1, origin_m=(2.0, -3.0),
                                     height_range_m=z_range)
    span = z_range[1] - z_range[0]
    assert np.abs(png.heights_m - rough.heights_m).max() <= span / 65535 + 1e-6
    # the image's top row is the map's last row (north up)
    from PIL import Image

    with Image.open(tmp_path / "m.png") as image:
        assert image.mode.startswith("I;16")
        top = np.asarray(image)[0]
    np.testing.assert_allclose(z_range[0] + top / 65535 * span, rough.heights_m[-1],
                               atol=span / 65535)


def test_file_inputs_are_checked(tmp_path, rough):
    from PIL import Image

    Image.fromarray(np.zeros((4, 4), dtype=np.uint8)).save(tmp_path / "eight.png")
    with pytest.raises(ValueError, match="16-bit grayscale PNG.*'L'"):
        HeightMapTerrain.from_file(tmp_path / "eight.png", 0.1, height_range_m=(0.0, 1.0))
    rough.save_png16(tmp_path / "m.png")
    with pytest.raises(ValueError, match="height_range_m=None is invalid: is required"):
        HeightMapTerrain.from_file(tmp_path / "m.png", 0.1)
    np.save(tmp_path / "flat.npy", np.zeros(10))
    with pytest.raises(ValueError, match="heights_m=.*shape \\(10,\\).*2-D"):
        HeightMapTerrain.from_file(tmp_path / "flat.npy", 0.1)
    np.save(tmp_path / "int.npy", np.zeros((3, 3), dtype=np.int16))
    with pytest.raises(ValueError, match="heights_m=.*int16.*floating"):
        HeightMapTerrain.from_file(tmp_path / "int.npy", 0.1)
    rough.save_npy(tmp_path / "m.npy")
    with pytest.raises(ValueError, match="height_range_m=.*only for PNG"):
        HeightMapTerrain.from_file(tmp_path / "m.npy", 0.1, height_range_m=(0.0, 1.0))
    with pytest.raises(ValueError, match="path=.*must end in .npy or .png"):
        HeightMapTerrain.from_file(tmp_path / "m.tif", 0.1)
    with pytest.raises(ValueError, match="height_range_m=.*must contain"):
        rough.save_png16(tmp_path / "x.png", height_range_m=(0.0, 0.01))


@pytest.mark.parametrize("kwargs, field", [
    ({"heights_m": np.zeros((1, 5))}, "heights_m"),
    ({"heights_m": np.zeros((2, 2, 2))}, "heights_m"),
    ({"heights_m": np.array([[0.0, np.nan], [0.0, 0.0]])}, "heights_m"),
    ({"heights_m": np.full((2, 2), 1e39)}, "heights_m"),
    ({"cell_size_m": 0.0}, "cell_size_m"),
    ({"cell_size_m": math.inf}, "cell_size_m"),
    ({"origin_m": (0.0,)}, "origin_m"),
    ({"origin_m": (0.0, math.nan)}, "origin_m"),
    ({"collision_cell_size_m": 0.01}, "collision_cell_size_m"),
    ({"collision_cell_size_m": -1.0}, "collision_cell_size_m"),
])
def test_bad_inputs_name_the_field(kwargs, field):
    args = {"heights_m": np.zeros((3, 3)), "cell_size_m": 0.1, **kwargs}
    with pytest.raises(ValueError, match=f"^{field}="):
        HeightMapTerrain(**args)


def _ray_heights(terrain, x, y):
    cid = p.connect(p.DIRECT)
    try:
        terrain.add_to_pybullet(cid)
        top, bottom = float(terrain.heights_m.max()) + 1.0, float(terrain.heights_m.min()) - 1.0
        hits = p.rayTestBatch([[a, b, top] for a, b in zip(x, y)],
                              [[a, b, bottom] for a, b in zip(x, y)], physicsClientId=cid)
    finally:
        p.disconnect(cid)
    assert all(hit[0] >= 0 for hit in hits)
    return np.array([hit[3][2] for hit in hits])


@pytest.mark.parametrize("origin_m", [None, (3.0, -7.5)])
def test_pybullet_body_matches_our_height(origin_m):
    """At nodes (exact) and at random points, within a quarter of the largest cell twist
    (Bullet's two triangles against our bilinear patch)."""
    t = _smooth_terrain(origin_m, cell_m=0.1, nx=61, ny=41)
    h = t.heights_m.astype(float)
    twist = np.abs(h[:-1, :-1] - h[:-1, 1:] - h[1:, :-1] + h[1:, 1:]).max()
    rng = np.random.default_rng(11)
    x_min, x_max, y_min, y_max = t.extent_m
    i, j = rng.integers(1, 60, 10), rng.integers(1, 40, 10)  # a ray along the edge may miss
    xn, yn = t.grid.node_x_m()[i], t.grid.node_y_m()[j]
    xr, yr = rng.uniform(x_min, x_max, 30), rng.uniform(y_min, y_max, 30)
    x, y = np.concatenate([xn, xr]), np.concatenate([yn, yr])
    z = _ray_heights(t, x, y)
    assert np.abs(z[:10] - h[j, i]).max() < 1e-5
    assert np.abs(z - t.height_m(x, y)).max() <= twist / 4 + 1e-5


def test_a_coarser_collision_grid_spans_the_map():
    t = _smooth_terrain((1.0, 2.0), cell_m=0.05, nx=121, ny=81)  # 6 m x 4 m
    coarse = HeightMapTerrain(t.heights_m, 0.05, (1.0, 2.0), collision_cell_size_m=0.2)
    heights, cx, cy = coarse.collision_grid()
    assert heights.shape == (21, 31) and cx == pytest.approx(0.2) and cy == pytest.approx(0.2)
    np.testing.assert_allclose(heights, t.heights_m[::4, ::4], atol=1e-6)
    rng = np.random.default_rng(4)
    x, y = rng.uniform(1.0, 7.0, 20), rng.uniform(2.0, 6.0, 20)
    # the coarse body follows the 1.5 m / 2 m sinusoids to a few mm
    assert np.abs(_ray_heights(coarse, x, y) - t.height_m(x, y)).max() < 0.01
    big = HeightMapTerrain(np.zeros((1001, 1001), dtype=np.float32), 0.05)
    assert big.collision_cell_size_m == pytest.approx(0.30)  # stride 6: 167 x 167 nodes
    nyc, nxc = big.collision_grid()[0].shape
    assert nxc * nyc <= MAX_COLLISION_NODES


def test_memory_of_a_100_m_map_at_5_cm():
    """100 m x 100 m at 5 cm: 2001 x 2001 float32 heights and uint8 soil indices <= 50 MB."""
    from rover_env.soil_map import FIRM_CRUST, SoilMap
    from rover_env.terrain_grid import TerrainGrid

    grid = TerrainGrid.from_size(100.0, 0.05)
    t = HeightMapTerrain(np.zeros(grid.shape, dtype=np.float32), grid.cell_size_m)
    soil = SoilMap.uniform(FIRM_CRUST, grid)
    assert t.heights_m.shape == (2001, 2001)
    assert t.heights_m.nbytes + soil.indices.nbytes <= 50e6


def test_the_physics_body_is_not_drawn_and_carries_contacts():
    """The contact body's visual is an invisible speck (the renderer's mesh of a heightfield
    costs memory; rendering draws a visual-only mesh, rover_env.map_markings); a ball rests on
    it."""
    client = p.connect(p.DIRECT)
    try:
        terrain = HeightMapTerrain(np.zeros((11, 11)), 0.1)
        body = terrain.add_to_pybullet(client)
        (visual,) = p.getVisualShapeData(body, physicsClientId=client)
        assert visual[2] == p.GEOM_SPHERE and visual[7][3] == 0.0  # geometry, rgba alpha
        p.setGravity(0, 0, -9.81, physicsClientId=client)
        ball = p.createMultiBody(1.0, p.createCollisionShape(p.GEOM_SPHERE, radius=0.05,
                                                             physicsClientId=client),
                                 basePosition=[0.0, 0.0, 0.2], physicsClientId=client)
        for _ in range(120):
            p.stepSimulation(physicsClientId=client)
        assert p.getContactPoints(ball, body, physicsClientId=client)
        assert abs(p.getBasePositionAndOrientation(ball, physicsClientId=client)[0][2]
                   - 0.05) < 0.01  # resting on the map
    finally:
        p.disconnect(client)
