"""Many :class:`~rover_env.sim.RoverSim` stepped together: one wheel-soil kernel call per physics
step for all of their wheels (the physics loop of :mod:`rover_env.vector`).

Each simulation keeps its own PyBullet client (DIRECT), terrain, soil and slip states, so each
one's physics is exactly the single simulation's: :meth:`SimBatch.step` does what
:meth:`RoverSim.step` does for every simulation, in the same order per simulation, except that
the contact step of all ``4 N`` wheels is one call of
:func:`rover_env.wheel_contact.wheel_contact` (it takes the soil and numerical parameters per
wheel row, and a row's result does not depend on the other rows), and the terrain under the
wheels of uniform slopes is read for all of them at once. Afterwards every simulation's state (slip states,
telemetry, drive energy, clock, last joint readings) is what its own ``step`` would have left.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pybullet as p

from .sim import RoverSim
from .terrain import SlopeTerrain
from .terramechanics.forces import QUADRATURE_TABLE
from .wheel_contact import _N_TELEMETRY, wheel_contact

__all__ = ["SimBatch"]

#: Wheels of one rover.
WHEELS = 4


def _is_uniform_slope(terrain) -> bool:
    """Whether the terrain's per-step query is SlopeTerrain's (height y tan, constant normal)."""
    return (isinstance(terrain, SlopeTerrain)
            and type(terrain).height_and_normal is SlopeTerrain.height_and_normal)


class SimBatch:
    """``N`` simulations (each its own PyBullet client) stepped with one contact-kernel call per
    physics step for all ``4 N`` wheels.

    The simulations may be reset, get new terrains or soils between :meth:`step` calls (an env
    reset does): the per-row parameters are re-read when a simulation's soil parameters or
    terrain object changed.
    """

    def __init__(self, sims: Sequence[RoverSim]) -> None:
        self.sims = list(sims)
        n = len(self.sims)
        if n < 1:
            raise ValueError("SimBatch needs at least one simulation")
        rows = WHEELS * n
        self._sim_rows = np.empty((rows, 5))
        self._soil_rows = np.empty((rows, 18))
        self._tan_rows = np.zeros(rows)
        self._normal_rows = np.zeros((rows, 3))
        self._slow_terrain: list[int] = []
        self._keys: list[tuple | None] = [None] * n
        self._cache: dict[tuple[int, ...], tuple] = {}

    def _refresh(self) -> None:
        """Re-read each simulation's contact parameters and terrain if they changed."""
        changed = False
        for i, sim in enumerate(self.sims):
            contact = sim.contact
            key = (id(contact._soil_rows), id(contact._sim_rows), id(sim.terrain))
            if key == self._keys[i]:
                continue
            changed = True
            self._keys[i] = key
            rows = slice(WHEELS * i, WHEELS * (i + 1))
            self._sim_rows[rows] = contact._sim_rows
            self._soil_rows[rows] = contact._soil_rows
            if _is_uniform_slope(sim.terrain):
                # y * tan and the constant normal, as SlopeTerrain.height_and_normal gives them
                self._tan_rows[rows] = float(sim.terrain.height_m(0.0, 1.0))
                self._normal_rows[rows] = sim.terrain.normal(0.0, 0.0)
        if changed:
            self._slow_terrain = [i for i, sim in enumerate(self.sims)
                                  if not _is_uniform_slope(sim.terrain)]
            self._cache = {}

    def _rows_of(self, active: tuple[int, ...]) -> tuple:
        """(row index or None for all, sim rows, soil rows, tan rows, normal rows, slow
        terrains as (position in the active set, sim index)) of a set of active simulations."""
        cached = self._cache.get(active)
        if cached is None:
            if len(active) == len(self.sims):
                idx = None
                cached = (None, self._sim_rows, self._soil_rows, self._tan_rows,
                          self._normal_rows, [(i, i) for i in self._slow_terrain])
            else:
                idx = np.concatenate([np.arange(WHEELS * i, WHEELS * (i + 1)) for i in active])
                slow = [(k, i) for k, i in enumerate(active) if i in self._slow_terrain]
                cached = (idx, self._sim_rows[idx], self._soil_rows[idx], self._tan_rows[idx],
                          self._normal_rows[idx], slow)
            self._cache[active] = cached
        return cached

    def step(self, n_steps: Sequence[int]) -> None:
        """Advance simulation ``i`` by ``n_steps[i]`` physics steps (each as
        :meth:`RoverSim.step` does it); a simulation with fewer steps sits out the later ones."""
        sims = self.sims
        if len(n_steps) != len(sims):
            raise ValueError(f"n_steps must have one count per simulation ({len(sims)}), got "
                             f"{len(n_steps)}")
        self._refresh()
        counts = [int(k) for k in n_steps]
        slip = np.concatenate([sim.contact._slip for sim in sims])
        tan_beta = np.concatenate([sim.contact._tan_beta for sim in sims])
        tel_rows = np.concatenate([sim.contact._telemetry_rows for sim in sims], axis=1)
        get_links, apply_force, apply_torque = p.getLinkStates, p.applyExternalForce, \
            p.applyExternalTorque
        step_sim, get_joints, world = p.stepSimulation, p.getJointStates, p.WORLD_FRAME
        handles = [(sim.client_id, sim._body, sim._wheel_links, sim._wheel_joints,
                    sim.config.physics_dt_s) for sim in sims]
        all_active = tuple(range(len(sims)))
        for k in range(max(counts, default=0)):
            active = all_active if all(c > k for c in counts) else tuple(
                i for i in all_active if counts[i] > k)
            if not active:
                break
            idx, sim_rows, soil_rows, tan_rows, normal_rows, slow = self._rows_of(active)
            state = np.array([s[0] + s[1] + s[6] + s[7]
                              for i in active
                              for s in get_links(handles[i][1], handles[i][2],
                                                 computeLinkVelocity=1,
                                                 computeForwardKinematics=1,
                                                 physicsClientId=handles[i][0])])
            ground = state[:, 1] * tan_rows
            normal = normal_rows
            if slow:
                normal = normal_rows.copy()
                for pos, i in slow:
                    r = slice(WHEELS * pos, WHEELS * (pos + 1))
                    g, n = sims[i].terrain.height_and_normal(state[r, 0], state[r, 1])
                    ground[r] = g
                    normal[r] = n
            if idx is None:
                s_prev, tb_prev = slip, tan_beta
            else:
                s_prev, tb_prev = slip[idx], tan_beta[idx]
            force, torque, tel = wheel_contact(state, normal, ground, s_prev, tb_prev, sim_rows,
                                               soil_rows, QUADRATURE_TABLE)
            if idx is None:
                slip, tan_beta = tel[_N_TELEMETRY], tel[_N_TELEMETRY + 1]
                tel_rows = tel[:_N_TELEMETRY]
            else:
                slip = slip.copy()
                tan_beta = tan_beta.copy()
                slip[idx], tan_beta[idx] = tel[_N_TELEMETRY], tel[_N_TELEMETRY + 1]
                tel_rows = tel_rows.copy()
                tel_rows[:, idx] = tel[:_N_TELEMETRY]
            fl, tl, pl = force.tolist(), torque.tolist(), state[:, 0:3].tolist()
            for pos, i in enumerate(active):
                cid, body, links, joints, dt = handles[i]
                base = WHEELS * pos
                for w in range(WHEELS):
                    apply_force(body, links[w], fl[base + w], pl[base + w], world,
                                physicsClientId=cid)
                    apply_torque(body, links[w], tl[base + w], world, physicsClientId=cid)
                step_sim(physicsClientId=cid)
                js = get_joints(body, joints, physicsClientId=cid)
                sim = sims[i]
                sim.energy_j += sum(abs(s[1] * s[3]) for s in js) * dt
                sim.time_s += dt
                sim._last_joints = js
        for i, sim in enumerate(sims):
            rows = slice(WHEELS * i, WHEELS * (i + 1))
            contact = sim.contact
            contact._slip, contact._tan_beta = slip[rows], tan_beta[rows]
            contact._telemetry_rows = tel_rows[:, rows]
