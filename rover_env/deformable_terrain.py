"""Deformable terrain: the ruts the wheels leave, and what the wheels behind them feel.

One job: the deformation grid. :class:`DeformationGrid` is a regular grid of square cells over
the arena in the world's horizontal (x, y) plane; each cell remembers

* ``z_max``: the largest sinkage below the undisturbed surface it has been pressed to [m];
* ``p_max``: the largest normal pressure it has carried [Pa];
* ``plastic``: its plastic sinkage [m], the rut floor left once the wheel has gone: the
  largest sinkage less the elastic rebound of Wong's unloading line (below).

Sinkages are measured along the terrain normal, like every sinkage of the wheel model, so the
grid works on slopes and on the undulating slope: a cell is the column of soil under the point
(x, y) of the surface, whatever its height.

**Cell size: 1 cm.** The ruts are 0.11 m wide (the wheel) and a few centimetres deep; the
quantity the wheels read, a rut floor averaged over their contact patch (about 7 cm x 11 cm at
the static sinkage), is resolved by 7 x 11 cells, and a lateral offset of the rear track of a
centimetre (crab steering at 1.3 deg) shows. Finer cells cost memory (the default arena is
0.2 M cells, 4.8 MB) and reset time without changing what the patch average sees.

**Extent** (:func:`grid_bounds_m`): x from 1 m behind the furthest start to 1 m past the goal,
y over the corridor around the farthest goal offset plus 0.5 m (a wheel reaches at most 0.29 m
beside the rover's centre, side strip included), i.e. everything a wheel can touch before the
episode ends by leaving the corridor or crossing the goal line. **A wheel outside the grid
meets fresh soil**: cells outside read as never loaded and its pass is not recorded (only a
rover reversing more than 1 m behind its start gets there). Larger arenas than
``MAX_GRID_CELLS`` cells are a ``ValueError`` at configuration time.

Reading (per wheel and physics step, :meth:`DeformationGrid.read`): in the wheel's contact
frame of the inclined surface (heading ``e_x = normalize(axle x n)``, lateral ``e_y = n x e_x``,
from the foot of the wheel centre on the surface), the cells under the front of the contact
patch, ``1.5 cells <= d <= max(x_f, 3 cells)`` ahead of the lowest rim point (``x_f = sqrt(2 r z
- z^2)``, the entry point at the sinkage z below the undisturbed surface) and across the wheel
width, are sampled every half cell and averaged: the rut floor ``z_floor`` and the reloading
slope ``k_u = p_max / (z_max - plastic)`` of the soil the wheel is about to meet; and the strips
of ``SIDE_STRIP_M`` beside each face, whose mean plastic sinkage gives the soil surface the face
ploughs into. These four numbers extend the wheel's kernel row
(:data:`rover_env.terramechanics.forces.RUT_FLOOR_COLUMN`): the sinkage is then measured below
the rut floor, the normal stress follows the reloading line up to the Bekker curve and the
bulldozing uses the side surface (``docs/model.md``, "Multi-pass: ruts"). Fresh soil reads four
zeros, for which the kernel is the single-pass model operation for operation.

Writing (:meth:`DeformationGrid.write`): the cells under the lowest rim point,
``-1 cell <= d <= 0``, across the width, get the wheel's sinkage below the undisturbed surface
``z`` if it exceeds theirs, with the pressure ``p = k z^(n + n1 |s|)`` (the Bekker curve the
soil was loaded on) and the plastic sinkage ``z - p_max / k_u(z)``. Reading starts 1.5 cells
ahead of where the wheel writes, so a wheel never reads its own current pass (a rover that
reverses or turns over its own track does, as it should).

Reloading law: Wong's repetitive loading (J. Y. Wong, *Theory of Ground Vehicles*, 3rd ed.,
Wiley 2001, sec. 2.4, "response to repetitive normal loading"): unloading and reloading follow
the line ``p = p_u - k_u (z_u - z)`` with ``k_u = k_0 + A_u z_u`` (z_u, p_u the sinkage and
pressure where unloading began); past p_u the soil follows the Bekker curve again. Wong gives
``k_0 = 0``, ``A_u = 503,000 kN/m^4`` for a sandy terrain (:data:`WONG_SANDY_TERRAIN`, the
default for every soil here: there is no published A_u for the lunar simulants; the
sensitivity of the multi-pass results to it is in ``docs/experiments/deformable_terrain.md``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .rovers import DEFAULT_ROVER
from .terramechanics.forces import RUT_FLOOR_COLUMN, SKID_SINKAGE_COLUMN, SLIP_ANGLE_SINKAGE_COLUMN
from .validation import finite, invalid, is_int, non_negative, positive

__all__ = ["DeformationGrid", "ReloadParameters", "WONG_SANDY_TERRAIN", "CELL_SIZE_M",
           "SIDE_STRIP_M", "MAX_GRID_CELLS", "GRID_MARGIN_X_M", "GRID_MARGIN_Y_M",
           "grid_bounds_m", "grid_for_config", "check_grid_size"]

try:
    import numba as _numba

    def _jit(fn):
        return _numba.njit(cache=True)(fn)
except ImportError:  # pragma: no cover - only without the "fast" extra
    def _jit(fn):
        return fn

#: Cell size of the grid [m] (module docstring: why 1 cm).
CELL_SIZE_M = 0.01
#: Spacing of the points sampled under a contact patch, in cells (one sample per cell).
SAMPLE_SPACING_CELLS = 1.0
#: Width of the strip beside each wheel face whose soil surface the bulldozing sees [m]: the
#: soil the face pushes first (two cells).
SIDE_STRIP_M = 0.02
#: Most cells of a grid (3 float64 arrays: 96 MB); a larger arena is a ValueError.
MAX_GRID_CELLS = 4_000_000
#: Margin of the grid behind the furthest start and past the goal along x [m].
GRID_MARGIN_X_M = 1.0
#: Margin of the grid beyond the corridor around the farthest goal offset [m].
GRID_MARGIN_Y_M = 0.5


@dataclasses.dataclass(frozen=True)
class ReloadParameters:
    """Wong's unloading/reloading slope ``k_u = k0_pa_m + a_u_pa_m2 * z_u`` [Pa/m] (module
    docstring). Both finite and >= 0, not both 0."""

    k0_pa_m: float = 0.0
    a_u_pa_m2: float = 5.03e8

    def __post_init__(self) -> None:
        object.__setattr__(self, "k0_pa_m", non_negative("k0_pa_m", self.k0_pa_m))
        object.__setattr__(self, "a_u_pa_m2", non_negative("a_u_pa_m2", self.a_u_pa_m2))
        if self.k0_pa_m == 0.0 and self.a_u_pa_m2 == 0.0:
            raise invalid("a_u_pa_m2", self.a_u_pa_m2, "must be > 0 when k0_pa_m is 0")

    def slope_pa_m(self, z_u_m: float) -> float:
        """The unloading/reloading slope k_u at the sinkage z_u [Pa/m]."""
        return self.k0_pa_m + self.a_u_pa_m2 * z_u_m


#: Wong's sandy terrain: k_0 = 0, A_u = 503,000 kN/m^4 (Theory of Ground Vehicles, sec. 2.4).
WONG_SANDY_TERRAIN = ReloadParameters(0.0, 5.03e8)


# ---------------------------------------------------------------------- compiled loops
@_jit
def _wheel_frame(state, normal, ground, i):
    """Foot of wheel i's centre on the surface (x, y), the horizontal components of its heading
    e_x and lateral e_y, and its sinkage below the undisturbed surface (the contact step's)."""
    qx, qy, qz, qw = state[i, 3], state[i, 4], state[i, 5], state[i, 6]
    ax = 2.0 * (qx * qy - qw * qz)
    ay = 1.0 - 2.0 * (qx * qx + qz * qz)
    az = 2.0 * (qy * qz + qw * qx)
    nx, ny, nz = normal[i, 0], normal[i, 1], normal[i, 2]
    a_dot_n = ax * nx + ay * ny + az * nz
    ex = ay * nz - az * ny
    ey = az * nx - ax * nz
    ez = ax * ny - ay * nx
    norm = max(math.sqrt(ex * ex + ey * ey + ez * ez), 1e-12)
    ex, ey, ez = ex / norm, ey / norm, ez / norm
    lx = ny * ez - nz * ey
    ly = nz * ex - nx * ez
    height = (state[i, 2] - ground[i]) * nz
    return (state[i, 0] - nx * height, state[i, 1] - ny * height, ex, ey, lx, ly,
            math.sqrt(max(1.0 - a_dot_n * a_dot_n, 0.0)), height)


@_jit
def _cell(x, y, x0, y0, inv_cell, nx, ny):
    """Flat index of the cell holding (x, y), or -1 outside the grid."""
    i = int(math.floor((x - x0) * inv_cell))
    j = int(math.floor((y - y0) * inv_cell))
    if i < 0 or j < 0 or i >= nx or j >= ny:
        return -1
    return j * nx + i


@_jit
def _read(cells, geometry, state, normal, ground, rows, start, floor_out):
    """Rows ``start .. start + len(floor_out)`` of ``rows`` get their rut columns (rut floor,
    reloading slope, left and right side offsets); ``floor_out`` the rut floors."""
    ny, nx = cells.shape[1], cells.shape[2]
    flat_p, flat_z, flat_q = cells[0].ravel(), cells[1].ravel(), cells[2].ravel()
    x0, y0, cell = geometry[0], geometry[1], geometry[2]
    inv = 1.0 / cell
    step = cell * SAMPLE_SPACING_CELLS
    for w in range(floor_out.shape[0]):
        i = start + w
        r, b = rows[i, 0], rows[i, 1]
        fx, fy, ex, ey, lx, ly, tilt, height = _wheel_frame(state, normal, ground, i)
        z = r * tilt - height
        x_f = math.sqrt(max(2.0 * r * z - z * z, 0.0)) if z > 0.0 else 0.0
        d_max = min(max(x_f, 3.0 * cell), r)
        n_d = int((d_max - 1.5 * cell) / step) + 1
        n_l = int(b / step) + 1
        n_s = max(int(round(SIDE_STRIP_M / step)), 1)
        floor = zu = pu = left = right = 0.0
        for k in range(n_d):
            d = 1.5 * cell + k * step
            px, py = fx + d * ex, fy + d * ey
            for m in range(n_l):
                lat = -0.5 * b + m * b / (n_l - 1)
                c = _cell(px + lat * lx, py + lat * ly, x0, y0, inv, nx, ny)
                if c >= 0:
                    floor += flat_p[c]
                    zu += flat_z[c]
                    pu += flat_q[c]
            for m in range(1, n_s + 1):
                lat = 0.5 * b + m * step
                c = _cell(px + lat * lx, py + lat * ly, x0, y0, inv, nx, ny)
                if c >= 0:
                    left += flat_p[c]
                c = _cell(px - lat * lx, py - lat * ly, x0, y0, inv, nx, ny)
                if c >= 0:
                    right += flat_p[c]
        floor /= n_d * n_l
        zu /= n_d * n_l
        pu /= n_d * n_l
        left /= n_d * n_s
        right /= n_d * n_s
        rows[i, RUT_FLOOR_COLUMN] = floor
        rows[i, RUT_FLOOR_COLUMN + 1] = pu / max(zu - floor, 1e-9) if zu > 0.0 else 0.0
        rows[i, RUT_FLOOR_COLUMN + 2] = floor - left
        rows[i, RUT_FLOOR_COLUMN + 3] = floor - right
        floor_out[w] = floor


@_jit
def _write(cells, geometry, state, normal, ground, rows, start, n_wheels, telemetry):
    """Record the pass of wheels ``start .. start + n_wheels`` in the cells under their lowest
    rim point (module docstring); their sinkage below the rut floor ``rows[:,
    RUT_FLOOR_COLUMN]``, slip and slip angle are the contact step's telemetry rows 2, 0, 1."""
    ny, nx = cells.shape[1], cells.shape[2]
    flat_p, flat_z, flat_q = cells[0].ravel(), cells[1].ravel(), cells[2].ravel()
    x0, y0, cell, k0, a_u = geometry[0], geometry[1], geometry[2], geometry[3], geometry[4]
    inv = 1.0 / cell
    half = 0.5 * cell
    wrote = False
    for i in range(start, start + n_wheels):
        sinkage, slip = telemetry[2, i], telemetry[0, i]
        if sinkage <= 0.0:
            continue
        r, b, k_mod, n, n1 = rows[i, 0], rows[i, 1], rows[i, 4], rows[i, 5], rows[i, 15]
        z = min(sinkage + rows[i, RUT_FLOOR_COLUMN], r)
        n_eff = n + n1 * abs(slip)  # the kernel's exponent, the contact model's terms too
        n_beta, n_skid = rows[i, SLIP_ANGLE_SINKAGE_COLUMN], rows[i, SKID_SINKAGE_COLUMN]
        if n_beta != 0.0 or n_skid != 0.0:
            n_eff = n_eff + n_beta * abs(math.sin(telemetry[1, i])) + n_skid * max(-slip, 0.0)
        pressure = k_mod * z ** n_eff
        k_u = k0 + a_u * z
        fx, fy, ex, ey, lx, ly, _, _ = _wheel_frame(state, normal, ground, i)
        n_l = int(b / half) + 1
        for k in range(3):
            d = -k * half
            px, py = fx + d * ex, fy + d * ey
            for m in range(n_l):
                lat = -0.5 * b + m * b / (n_l - 1)
                c = _cell(px + lat * lx, py + lat * ly, x0, y0, inv, nx, ny)
                if c >= 0 and z > flat_z[c]:
                    flat_z[c] = z
                    flat_q[c] = max(flat_q[c], pressure)
                    set_to = z - flat_q[c] / k_u if k_u > 0.0 else 0.0
                    flat_p[c] = max(flat_p[c], set_to, 0.0)
                    wrote = True
    return wrote


# ---------------------------------------------------------------------- the grid
def grid_bounds_m(goal_distance_m: float, corridor_half_width_m: float,
                  goal_offset_range_m: float, start_xy_noise_m: float
                  ) -> tuple[float, float, float, float]:
    """(x_min, x_max, y_min, y_max) [m] of the grid of an episode of these settings (module
    docstring, "Extent")."""
    x_min = -(start_xy_noise_m + GRID_MARGIN_X_M)
    x_max = goal_distance_m + GRID_MARGIN_X_M
    y_half = goal_offset_range_m + corridor_half_width_m + GRID_MARGIN_Y_M
    return x_min, x_max, -y_half, y_half


def _cells(x_min_m, x_max_m, y_min_m, y_max_m, cell_size_m) -> tuple[int, int]:
    return (max(1, math.ceil((y_max_m - y_min_m) / cell_size_m - 1e-9)),
            max(1, math.ceil((x_max_m - x_min_m) / cell_size_m - 1e-9)))


def check_grid_size(x_min_m, x_max_m, y_min_m, y_max_m, cell_size_m=CELL_SIZE_M,
                    name: str = "deformable_terrain", value=True) -> tuple[int, int]:
    """The grid's (ny, nx); ValueError naming ``name`` if it exceeds ``MAX_GRID_CELLS``."""
    ny, nx = _cells(x_min_m, x_max_m, y_min_m, y_max_m, cell_size_m)
    if ny * nx > MAX_GRID_CELLS:
        raise invalid(name, value,
                      f"its grid over x [{x_min_m:g}, {x_max_m:g}] m, y [{y_min_m:g}, "
                      f"{y_max_m:g}] m at {cell_size_m * 100:g} cm cells has {ny * nx} cells, "
                      f"more than MAX_GRID_CELLS={MAX_GRID_CELLS} (shorten goal_distance_m or "
                      "corridor_half_width_m)")
    return ny, nx


class DeformationGrid:
    """The deformation grid over x in [x_min_m, x_max_m], y in [y_min_m, y_max_m] (world, m),
    cells of ``cell_size_m``; row j, column i is the cell at
    ``x_min_m + (i + 1/2) cell, y_min_m + (j + 1/2) cell`` (module docstring).

    Args:
        x_min_m, x_max_m, y_min_m, y_max_m: extent (finite, min < max).
        cell_size_m: cell side, in (0, 0.01] m.
        reload: Wong's unloading/reloading parameters.
        n_wheels: wheels of the rover the grid records (its spec's ``n_wheels``).
    """

    def __init__(self, x_min_m: float, x_max_m: float, y_min_m: float, y_max_m: float,
                 cell_size_m: float = CELL_SIZE_M,
                 reload: ReloadParameters = WONG_SANDY_TERRAIN,
                 n_wheels: int = DEFAULT_ROVER.n_wheels) -> None:
        for name, value in (("x_min_m", x_min_m), ("x_max_m", x_max_m), ("y_min_m", y_min_m),
                            ("y_max_m", y_max_m)):
            finite(name, value)
        if not x_min_m < x_max_m:
            raise invalid("x_max_m", x_max_m, f"must be > x_min_m={x_min_m!r}")
        if not y_min_m < y_max_m:
            raise invalid("y_max_m", y_max_m, f"must be > y_min_m={y_min_m!r}")
        cell = positive("cell_size_m", cell_size_m)
        if cell > CELL_SIZE_M:
            raise invalid("cell_size_m", cell_size_m, f"must be <= {CELL_SIZE_M} m")
        if not isinstance(reload, ReloadParameters):
            raise invalid("reload", reload, "must be ReloadParameters")
        if not is_int(n_wheels) or n_wheels < 1:
            raise invalid("n_wheels", n_wheels, "must be an int >= 1")
        ny, nx = check_grid_size(x_min_m, x_max_m, y_min_m, y_max_m, cell, "cell_size_m", cell)
        self.x_min_m, self.y_min_m = float(x_min_m), float(y_min_m)
        self.x_max_m, self.y_max_m = self.x_min_m + nx * cell, self.y_min_m + ny * cell
        self.cell_size_m = cell
        self.reload = reload
        #: The cells: plastic sinkage [m], largest sinkage [m], largest pressure [Pa].
        self._cells = np.zeros((3, ny, nx))
        self.plastic, self.z_max, self.p_max = self._cells
        self._geometry = np.array([self.x_min_m, self.y_min_m, cell, reload.k0_pa_m,
                                   reload.a_u_pa_m2])
        #: Each wheel's rut floor at the last :meth:`read` [m].
        self.last_floor_m = np.zeros(int(n_wheels))
        self._dirty = False

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx): rows along y, columns along x."""
        return self.plastic.shape

    @property
    def extent_m(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the grid's outer edges [m] (matplotlib's extent)."""
        return self.x_min_m, self.x_max_m, self.y_min_m, self.y_max_m

    def reset(self) -> None:
        """Fresh soil everywhere."""
        if self._dirty:
            self._cells.fill(0.0)
            self._dirty = False
        self.last_floor_m[:] = 0.0

    def rut_map(self) -> np.ndarray:
        """A copy of the plastic sinkage [m], shape (ny, nx) (rows along y)."""
        return self.plastic.copy()

    def get_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """Copies of the three arrays (None on fresh soil), for snapshots."""
        if not self._dirty:
            return None
        return self._cells.copy()

    def set_state(self, state) -> None:
        """Restore a :meth:`get_state` snapshot."""
        if state is None:
            self.reset()
            return
        self._cells[...] = state
        self._dirty = True

    def read(self, state: np.ndarray, normal: np.ndarray, ground: np.ndarray,
             rows: np.ndarray, start: int = 0) -> None:
        """Fill the rut columns ``rows[i, RUT_FLOOR_COLUMN:]`` of the four wheels ``i = start
        .. start + 3``, from their link states (N, 13), terrain normals (N, 3) and heights (N,)
        (module docstring); their rut floors go to :attr:`last_floor_m`."""
        _read(self._cells, self._geometry, state, normal, ground, rows, start,
              self.last_floor_m)

    def write(self, state: np.ndarray, normal: np.ndarray, ground: np.ndarray,
              rows: np.ndarray, telemetry: np.ndarray, start: int = 0) -> None:
        """Record the pass of the four wheels ``start .. start + 3`` (their sinkage below the
        rut floor, slip and slip angle: rows 2, 0 and 1 of the contact step's ``telemetry``, the
        step that read ``rows``)."""
        if _write(self._cells, self._geometry, state, normal, ground, rows, start,
                  self.last_floor_m.shape[0], telemetry):
            self._dirty = True


def grid_for_config(config) -> DeformationGrid:
    """The grid of an :class:`rover_env.config.EnvConfig`'s episodes (:func:`grid_bounds_m`)."""
    task = config.task
    return DeformationGrid(*grid_bounds_m(task.goal_distance_m, task.corridor_half_width_m,
                                          task.goal_offset_range_m, task.start_pose_noise[0]),
                           n_wheels=config.rover.spec.n_wheels)

