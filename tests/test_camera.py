"""rover_env.camera: the rgb_array frame shows the task (the slope, the corridor, the goal line,
the ruts), the same frame for the same seeded episode, and drawing it changes no physics."""

from __future__ import annotations

import numpy as np
import pytest

from rover_env.camera import (
    CORRIDOR_RGBA,
    GOAL_LINE_RGBA,
    GRID_LINE_RGB,
    GROUND_RGB,
    RUT_RGBA,
    _runs,
)
from rover_env.envs.slope_traverse import RoverSlopeTraverseEnv

WIDTH, HEIGHT = 320, 240
SKY = np.array([255, 255, 255])
#: Straight ahead at the paper's 12 rpm (the zero action), 6 s.
DRIVE_STEPS = 60


def _frames(steps: int = DRIVE_STEPS, **kwargs) -> tuple[np.ndarray, np.ndarray]:
    """The frame at the reset (seed 0) and after ``steps`` zero actions."""
    env = RoverSlopeTraverseEnv(render_mode="rgb_array", render_width=WIDTH,
                                render_height=HEIGHT, **kwargs)
    try:
        env.reset(seed=0)
        first = env.render()
        for _ in range(steps):
            env.step(np.zeros(8))
        return first, env.render()
    finally:
        env.close()


def _lighting(frame: np.ndarray) -> float:
    """The diffuse factor the plain ground is drawn with: its most common colour over
    ``GROUND_RGB`` (the same in the three channels: one plane, one light)."""
    colours, counts = np.unique(frame.reshape(-1, 3), axis=0, return_counts=True)
    ground = colours[np.argmax(counts)].astype(float)
    factor = ground / np.array(GROUND_RGB)
    assert np.ptp(factor) < 0.02, ground
    return float(factor.mean())


def _share(frame: np.ndarray, rgb, factor: float, tol: float = 8.0) -> float:
    """Share of the frame's pixels of colour ``rgb`` (0-255) lit by ``factor``."""
    lit = np.asarray(rgb, dtype=float) * factor
    return float(np.mean(np.abs(frame.astype(float) - lit).max(axis=-1) <= tol))


def _sky_share(frame: np.ndarray, columns: slice) -> float:
    return float(np.mean(np.all(frame[:, columns] == SKY, axis=-1)))


@pytest.fixture(scope="module")
def nominal():
    return _frames()


def test_the_frame_shows_the_grid_the_corridor_and_the_goal_line(nominal):
    first, _ = nominal
    assert first.shape == (HEIGHT, WIDTH, 3) and first.dtype == np.uint8
    k = _lighting(first)
    assert 0.5 < k <= 1.0
    shares = {name: _share(first, rgb, k) for name, rgb in (
        ("ground", GROUND_RGB), ("grid", GRID_LINE_RGB),
        ("corridor", np.array(CORRIDOR_RGBA[:3]) * 255),
        ("goal line", np.array(GOAL_LINE_RGBA[:3]) * 255))}
    assert shares["ground"] > 0.4, shares
    assert shares["grid"] > 0.03, shares          # lines every 0.5 m
    assert shares["corridor"] > 0.003, shares     # two edges, 5 cm wide, both in view
    assert shares["goal line"] > 0.0005, shares   # 3 m ahead, 8 cm wide
    # the two corridor edges: orange on the left and on the right of the rover
    orange = np.abs(first.astype(float) - np.array(CORRIDOR_RGBA[:3]) * 255 * k).max(-1) <= 8
    columns = np.nonzero(orange[HEIGHT // 2:].any(axis=0))[0]
    assert columns.min() < WIDTH * 0.4 and columns.max() > WIDTH * 0.6, columns


def test_the_frame_shows_the_slope():
    """The camera's up is the world's vertical: a level plane's horizon is level, the slope's
    rises to the uphill side (the left of a rover heading along +x), and the steeper plane is
    lit less (the light comes from above)."""
    level, _ = _frames(steps=0, slope_deg=0.0)
    steep, _ = _frames(steps=0, slope_deg=20.0)
    left, right = slice(0, WIDTH // 4), slice(3 * WIDTH // 4, WIDTH)
    assert _sky_share(level, left) > 0.02  # the horizon is in view
    assert abs(_sky_share(level, left) - _sky_share(level, right)) < 0.01
    assert _sky_share(steep, right) - _sky_share(steep, left) > 0.1
    assert _lighting(level) > _lighting(steep) + 0.05


def test_ruts_are_drawn_where_the_terrain_keeps_them(nominal):
    _, firm = nominal
    deformable_first, deformable = _frames(deformable_terrain=True)
    np.testing.assert_array_equal(deformable_first, nominal[0])  # nothing before the first pass
    k = _lighting(deformable)
    ruts = {name: sum(_share(frame, np.array(rgba[:3]) * 255, k, tol=4.0) for rgba in RUT_RGBA)
            for name, frame in (("firm", firm), ("deformable", deformable))}
    assert ruts["firm"] < 0.001 and ruts["deformable"] > 0.01, ruts


def test_frames_are_deterministic_and_rendering_changes_no_physics():
    """The same seeded episode gives the same frames, and its observations equal those of
    the episode played without rendering (visual-only bodies), ruts redrawn every step."""

    def play(render_mode):
        env = RoverSlopeTraverseEnv(render_mode=render_mode, render_width=96, render_height=72,
                                    condition="hard", deformable_terrain=True)
        try:
            observations, frames = [], []
            for seed in (4, 5):  # a second episode in the rebuilt world
                obs, _ = env.reset(seed=seed)
                env.action_space.seed(seed)
                observations.append(obs)
                for _ in range(15):
                    obs, *_ = env.step(env.action_space.sample())
                    observations.append(obs)
                    if render_mode:
                        frames.append(env.render())
            return np.array(observations), frames
        finally:
            env.close()

    unrendered, _ = play(None)
    rendered, frames = play("rgb_array")
    again, frames_again = play("rgb_array")
    np.testing.assert_array_equal(rendered, unrendered)
    np.testing.assert_array_equal(again, unrendered)
    assert len(frames) == 30
    for a, b in zip(frames, frames_again, strict=True):
        np.testing.assert_array_equal(a, b)


def test_runs_of_a_mask():
    mask = np.array([[0, 1, 1, 0, 1], [1, 1, 1, 1, 1], [0, 0, 0, 0, 0]], dtype=bool)
    rows, starts, ends = _runs(mask)
    assert rows.tolist() == [0, 0, 1] and starts.tolist() == [1, 4, 0]
    assert ends.tolist() == [3, 5, 5]


def _top_down(client_id: int, x_m: float, y_m: float, z_m: float, size: int = 16) -> np.ndarray:
    """A narrow (size x size) view straight down on world (x_m, y_m) from 2 m above z_m."""
    import pybullet as p

    view = p.computeViewMatrix([x_m, y_m, z_m + 2.0], [x_m, y_m, z_m], [0, 1, 0])
    proj = p.computeProjectionMatrixFOV(2.0, 1.0, 0.1, 10.0)
    img = p.getCameraImage(size, size, view, proj, renderer=p.ER_TINY_RENDERER,
                           physicsClientId=client_id)[2]
    return np.reshape(img, (size, size, 4))[:, :, :3].astype(int)


def test_the_height_map_frame_shows_the_goal_where_it_is_and_the_path_driven():
    """On a traverse the map's texture lies the right way round (the goal disc is painted where
    the goal is, not at its mirror images across the map), a goal pole stands on it, the trail
    grows as the rover drives, and rendering changes no physics."""
    import pybullet as p

    from rover_env.envs.traverse import RoverTraverseEnv
    from rover_env.map_markings import GOAL_RGB, TRAIL_SPACING_M

    def play(render_mode):
        env = RoverTraverseEnv(render_mode=render_mode, render_width=96, render_height=72,
                               condition="traverse-drifts")
        obs, _ = env.reset(seed=2)
        observations, bodies = [obs], []
        for _ in range(40):
            obs, *_ = env.step(np.full(8, 0.5))
            observations.append(obs)
            if render_mode:
                env.render()
                bodies.append(p.getNumBodies(physicsClientId=env.sim.client_id))
        return env, np.array(observations), bodies

    plain, unrendered, _ = play(None)
    plain.close()
    env, rendered, bodies = play("rgb_array")
    try:
        np.testing.assert_array_equal(rendered, unrendered)
        u = env.unwrapped
        episode, terrain = u.task.episode, u.sim.terrain
        cos_a = np.cos(np.radians(episode.slope_deg))
        gx, gy = episode.goal_x_m, episode.goal_y_m * cos_a
        x_min, x_max, y_min, y_max = terrain.extent_m

        def seen(x, y):  # the texture 0.15 m beside the point (off the goal pole)
            z = float(terrain.height_m(np.array([x + 0.15]), np.array([y]))[0])
            return _top_down(u.sim.client_id, x + 0.15, y, z)[8, 8]

        green = np.asarray(GOAL_RGB)
        assert np.abs(seen(gx, gy) - green).max() < 60  # TinyRenderer's lighting on the disc
        for mx, my in ((x_min + x_max - gx, gy), (gx, y_min + y_max - gy),
                       (x_min + x_max - gx, y_min + y_max - gy)):
            assert np.abs(seen(mx, my) - green).max() > 60
        dots = bodies[-1] - bodies[0]  # the trail's dots after the first
        travelled = float(np.hypot(*(u.sim.pose().position_m[:2])))  # a straight drive
        assert travelled > 0.5 and 1 <= dots <= travelled / TRAIL_SPACING_M + 1
    finally:
        env.close()
