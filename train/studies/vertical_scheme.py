"""The time integration of the vertical soil force against the physics step (issue "Speed round
2", part 2; docs/experiments/vertical_scheme.md has the table this prints).

    python -m train.studies.vertical_scheme [--json PATH]
    python -m train.studies.vertical_scheme --episodes 30     # the env-level check

For each scheme (``SimConfig.vertical_scheme`` and its mass/sub-steps, plus one diagnostic
configuration) and each physics step (1/240, 1/120, 1/80, 1/60 s): the paper's five cases
(:mod:`train.reproduce_paper`, 15 s, 12 rpm) against the same five at 1/240 s with the default
explicit scheme: the largest position gap [mm] and heading gap [deg] over the five cases (the
measure of :func:`train.reproduce_paper.convergence_gaps`; one cell is
``convergence_gaps(1/240, dt, coarse_config=SimConfig(vertical_scheme=...))``), the flat-a
yaw and mean speed and the slope-A / slope-C yaw; and the wall time of a control step (0.1 s,
flat-a after 1 s) as a ratio to the explicit scheme at 1/240 s measured in the same run.
"""

from __future__ import annotations

import argparse
import json
import math
import time

import numpy as np

from rover_env.cli import command_prog
from rover_env.sim import RoverSim, SimConfig
from rover_env.terrain import FlatTerrain
from rover_env.units import PAPER_WHEEL_RPM, rpm_to_rad_s
from train.reproduce_paper import PAPER_CASES, TABLE1, run_case, summarize

#: Physics steps measured [s].
STEPS_S = (1 / 240, 1 / 120, 1 / 80, 1 / 60)
#: The configurations measured: name -> SimConfig fields (physics_dt_s set per step).
SCHEMES: dict[str, dict] = {
    "explicit": {},
    "semi_implicit m=9": {"vertical_scheme": "semi_implicit", "vertical_mass_kg": 9.0},
    "semi_implicit m=3": {"vertical_scheme": "semi_implicit", "vertical_mass_kg": 3.0},
    "substep k=4 m=9": {"vertical_scheme": "substep", "vertical_mass_kg": 9.0,
                        "vertical_substeps": 4},
    # diagnostic, not a scheme: without the slip-rate damping term (slip_damping_time_s)
    "explicit, slip damping 0 (diagnostic)": {"slip_damping_time_s": 0.0},
    # the slip-rate damper taken at the step's end (SimConfig.slip_damping_scheme)
    "implicit slip damping m=1": {"slip_damping_scheme": "implicit", "slip_damping_mass_kg": 1.0},
    "implicit slip damping m=3": {"slip_damping_scheme": "implicit", "slip_damping_mass_kg": 3.0},
}
#: The env-level check (``--episodes``): the settings that pass the paper-case bounds, at the
#: steps where they do, against the default; name -> env kwargs.
ENV_SETTINGS: dict[str, dict] = {
    "explicit 1/120 s": {"physics_dt_s": 1 / 120},
    "implicit slip damping m=1, 1/120 s": {
        "physics_dt_s": 1 / 120, "sim_config": {"slip_damping_scheme": "implicit"}},
    "implicit slip damping m=3, 1/80 s": {
        "physics_dt_s": 1 / 80,
        "sim_config": {"slip_damping_scheme": "implicit", "slip_damping_mass_kg": 3.0}},
    "implicit slip damping m=1, 1/60 s": {
        "physics_dt_s": 1 / 60, "sim_config": {"slip_damping_scheme": "implicit"}},
}
#: Seeds of the env-level check: model-selection seeds, not the report's 0-199.
ENV_FIRST_SEED = 1000
#: The bounds of the question: within 1 mm and 0.1 deg of the 1/240 s explicit reference.
POSITION_BOUND_MM = 1.0
HEADING_BOUND_DEG = 0.1
CONTROL_PERIOD_S = 0.1


def gaps(reference: dict[str, np.ndarray], run: dict[str, np.ndarray]) -> tuple[float, float]:
    """(position gap [mm], heading gap [deg]) of two runs of a case: convergence_gaps's measure."""
    pos = 1000 * float(np.hypot(reference["x_m"] - run["x_m"], reference["y_m"] - run["y_m"]).max())
    yaw = math.degrees(float(np.abs(reference["yaw_rad"] - run["yaw_rad"]).max()))
    return pos, yaw


def control_step_seconds(config: SimConfig, n_steps: int = 20, repeats: int = 3) -> float:
    """Best-of-``repeats`` mean wall time of one control step (0.1 s) of flat-a after 1 s."""
    sim = RoverSim(FlatTerrain(), TABLE1, config)
    try:
        case = PAPER_CASES["flat-a"]
        steer = np.radians([case.front_deg, case.front_deg, case.rear_deg, case.rear_deg])
        sim.reset(steering_rad=steer)
        sim.set_commands(steer, np.full(4, rpm_to_rad_s(PAPER_WHEEL_RPM)))
        per_control = round(CONTROL_PERIOD_S / config.physics_dt_s)
        sim.step(10 * per_control)  # 1 s: compiled, rolling
        best = math.inf
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(n_steps):
                sim.step(per_control)
            best = min(best, (time.perf_counter() - t0) / n_steps)
        return best
    finally:
        sim.close()


def measure(schemes: dict[str, dict] = SCHEMES, steps_s=STEPS_S) -> list[dict]:
    """One row per (scheme, step): gaps to the explicit 1/240 s reference, outcomes, cost."""
    reference = {name: run_case(case, 1 / 240) for name, case in PAPER_CASES.items()}
    # compile every scheme's kernel path before any timing
    for fields in schemes.values():
        control_step_seconds(SimConfig(**fields), n_steps=1, repeats=1)
    base_s = control_step_seconds(SimConfig())
    rows = []
    for scheme, fields in schemes.items():
        for dt in steps_s:
            config = SimConfig(**{**fields, "physics_dt_s": dt})
            pos, yaw, outcome = 0.0, 0.0, {}
            for name, case in PAPER_CASES.items():
                run = run_case(case, dt, sim_config=config)
                p_mm, y_deg = gaps(reference[name], run)
                pos, yaw = max(pos, p_mm), max(yaw, y_deg)
                outcome[name] = summarize(run)
            rows.append({
                "scheme": scheme, "physics_dt_s": dt, "steps_per_s": round(1 / dt),
                "position_gap_mm": pos, "heading_gap_deg": yaw,
                "within_bounds": pos <= POSITION_BOUND_MM and yaw <= HEADING_BOUND_DEG,
                "flat_a_yaw_deg": outcome["flat-a"]["yaw_change_deg"],
                "flat_a_speed_m_s": outcome["flat-a"]["mean_speed_m_s"],
                "slope_A_yaw_deg": outcome["slope-A"]["yaw_change_deg"],
                "slope_C_yaw_deg": outcome["slope-C"]["yaw_change_deg"],
                "control_step_cost_ratio": control_step_seconds(config) / base_s,
            })
            print(_format(rows[-1]), flush=True)
    return rows


HEADER = ("| scheme | step | position gap [mm] | heading gap [deg] | within 1 mm / 0.1 deg | "
          "flat-a yaw [deg] | flat-a speed [m/s] | slope-A yaw [deg] | slope-C yaw [deg] | "
          "control step cost / explicit 1/240 |")


def _format(row: dict) -> str:
    return (f"| {row['scheme']} | 1/{row['steps_per_s']} s | {row['position_gap_mm']:.3g} | "
            f"{row['heading_gap_deg']:.3g} | {'yes' if row['within_bounds'] else 'no'} | "
            f"{row['flat_a_yaw_deg']:+.2f} | {row['flat_a_speed_m_s']:.4f} | "
            f"{row['slope_A_yaw_deg']:+.2f} | {row['slope_C_yaw_deg']:+.2f} | "
            f"{row['control_step_cost_ratio']:.2f} |")


def env_check(episodes: int, settings: dict[str, dict] = ENV_SETTINGS,
              condition: str = "held-out", first_seed: int = ENV_FIRST_SEED) -> list[dict]:
    """The controller on ``episodes`` seeds of ``condition`` (every held-out family: the paper
    cases are one soil) under each setting against the default 1/240 s: successes, episodes
    ending for another reason, and the time change over the episodes both reach the goal."""
    import gymnasium as gym

    from agents.registry import make_agent
    from agents.rollout import run_episode
    from rover_env import ENV_ID

    def play(kwargs):
        env = gym.make(ENV_ID, condition=condition, **kwargs)
        try:
            agent = make_agent("closed_loop", env)
            return [run_episode(agent, env, seed=first_seed + i) for i in range(episodes)]
        finally:
            env.close()

    reference = play({})
    rows = []
    for name, kwargs in settings.items():
        runs = play(kwargs)
        both = [(a["time_s"], b["time_s"]) for a, b in zip(reference, runs)
                if a["success"] and b["success"]]
        change = [abs(b / a - 1.0) for a, b in both]
        rows.append({
            "setting": name, "episodes": episodes,
            "success": sum(r["success"] for r in runs),
            "reference_success": sum(r["success"] for r in reference),
            "other_reason": sum(a["termination_reason"] != b["termination_reason"]
                                for a, b in zip(reference, runs)),
            "tipped_over": sum(r["termination_reason"] == "tipped_over" for r in runs),
            "time_change_max": max(change, default=0.0),
            "time_change_median": float(np.median(change)) if change else 0.0,
        })
        r = rows[-1]
        print(f"| {name} | {r['success']} / {r['reference_success']} | {r['other_reason']} | "
              f"{r['tipped_over']} | {100 * r['time_change_median']:.1f} % | "
              f"{100 * r['time_change_max']:.1f} % |", flush=True)
    return rows


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(prog=command_prog("train.studies.vertical_scheme"),
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="also write the rows to this JSON file")
    parser.add_argument("--episodes", type=int, default=0,
                        help="instead of the paper-case table: the env-level check on this many "
                             f"held-out seeds from {ENV_FIRST_SEED} (ENV_SETTINGS)")
    args = parser.parse_args(argv)
    if args.episodes:
        print("| setting | successes / at 1/240 s | other end | tipped over | "
              "time change, median | max |")
        print("|---|---|---|---|---|---|")
        rows = env_check(args.episodes)
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(rows, fh, indent=2)
        return rows
    print(HEADER)
    print("|" + "---|" * HEADER.count(" | ") + "---|")
    rows = measure()
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=2)
    return rows


if __name__ == "__main__":
    main()
