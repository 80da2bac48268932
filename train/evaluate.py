"""Evaluate policies and baselines on the same seeded conditions; write a CSV, a report, plots.

    python -m train.evaluate --episodes 100 --out DIR                # shipped policy + baselines
    python -m train.evaluate --policy runs/ppo_s1/best_model.zip closed_loop --episodes 20 --out DIR
    python -m train.evaluate ... --backend ray [--address HEAD:6379]  # Ray tasks (train.scaleout.ray_backend)
    python -m train.evaluate --env rover_env:RoverTraverse-v1 --episodes 100 --out DIR  # the traverse

A policy is a name of ``agents.AGENT_NAMES`` (the baselines, ``shipped``, ``path_planner`` and
``shipped_traverse`` for the traverse, and the privileged
planners ``privileged_planner``, the upper bound, about 30x the cost of an episode, and
``privileged_cem``, twice that: both only by name, not in the default set; see
:mod:`agents.registry`) or a trained model (a ``.zip`` path; its VecNormalize
pickle is found beside it). The conditions are the benchmark's (:mod:`rover_env.conditions`):
seed s of a condition is ``gym.make(ENV_ID, condition=c).reset(seed=s)``, the same episode for
every policy.

Writes ``DIR/episodes.csv`` (``policy,condition,seed,success,termination_reason,
traction_margin,slope_deg,time_s,cross_track_error_m,energy_j,mean_slip_ratio,max_sinkage_m``;
the error is the mean |y - y_goal| over the episode), ``DIR/report.md`` (per condition: success
rates with Wilson 95% intervals, error/time/energy over successful episodes, end reasons;
paired comparisons with the best baseline of the condition: success difference with its 95%
interval, episodes won/lost, the exact McNemar p-value, paired differences of error, time and
energy over the episodes both finish; success by traction-margin band and, for ``held-out``,
by family),
``DIR/trajectories.json`` (the first ``TRAJECTORIES_PER_POLICY`` nominal episodes of each
policy: x, y and goal per control step; :func:`write_trajectories`),
``DIR/trajectories_nominal.png`` and ``DIR/success_and_error.png``.

Work is split into jobs of (policy, condition, at most ``--chunk-episodes`` consecutive seeds),
run by a process pool of ``--workers`` or as Ray tasks; a seed's row does not depend on the
split. Within a job, ``--lockstep`` envs (8 by default; the privileged planners 1) play its
seeds together with one batched physics step for all (:func:`agents.rollout.run_episodes`),
with the rows one env playing them in turn writes. A progress bar per condition counts its
episodes done (``--no-progress-bar``, or stdout not a terminal: none). ``python -m
train.report`` merges the ``episodes.csv`` of several runs into one report.
"""

from __future__ import annotations

import argparse
import csv
import json
import logging
import math
import multiprocessing as mp
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np

from agents.registry import (
    BASELINES,
    CEM_PLANNER,
    PATH_PLANNER,
    PLANNER,
    SHIPPED,
    SHIPPED_TRAVERSE,
    check_policy_spec,
    policy_label,
)
from rover_env import ENV_ID, TRAVERSE_ENV_ID
from rover_env.cli import command_prog, counted, int_at_least
from rover_env.conditions import (
    CONDITION_NAMES,
    EXTRA_CONDITIONS,
    MARGIN_BANDS,
    TRAVERSE_CONDITIONS,
    get_condition,
)
from rover_env.config import EnvConfig
from rover_env.progress import ProgressBars, add_progress_bar_flag, progress_enabled
from rover_env.rovers import ROVERS
from rover_env.sensing import SENSOR_PRESETS
from rover_env.terramechanics import CONTACT_MODELS

from . import stats

log = logging.getLogger(__name__)

COLUMNS = ("policy", "condition", "seed", "success", "termination_reason", "traction_margin",
           "slope_deg", "time_s", "cross_track_error_m", "energy_j", "mean_slip_ratio",
           "max_sinkage_m")
#: Episodes per policy whose nominal-condition trajectories are drawn.
TRAJECTORIES_PER_POLICY = 10
#: Envs per worker job playing its seeds together (``--lockstep``): 8 took 0.81-0.83x the wall
#: time of 1 (docs/performance.md, "Evaluation in lock-step").
DEFAULT_LOCKSTEP = 8


def _evaluate_one(job: tuple) -> list[dict]:
    """Worker: one policy on one condition for the given seeds; ``job`` is (policy spec,
    condition, seeds, label, recorded, env_overrides[, lockstep[, env id]]): the trajectories of the first
    ``recorded`` seeds are kept (nominal condition only); ``env_overrides`` (e.g.
    ``{"physics_dt_s": 1/120}``, or ``{}``) are applied to every env of the condition;
    ``lockstep`` (default 1) envs, each with its own agent, play the seeds together
    (:func:`agents.rollout.run_episodes`: one batched physics step for all) instead of one env
    playing them one after another, with the same rows. The label is computed by the caller
    from the spec as given, and a model path is absolute, so that a worker whose working folder
    is another (a Ray worker) loads the same file and writes the same rows. Every episode is
    ``reset(seed=s)`` on the env of its seed, so a seed's row does not depend on which job ran
    it."""
    import gymnasium as gym
    import torch

    import rover_env  # noqa: F401
    from agents.registry import make_agent
    from agents.rollout import run_episode, run_episodes

    torch.set_num_threads(1)
    spec, condition, seeds, label, recorded, overrides, *rest = job
    env_id = rest[1] if len(rest) > 1 else ENV_ID
    # the privileged planners play in turn: their cost is their candidates', which run in
    # clones of their env (agents.candidates), 16 or 17 per planner
    lockstep = 1 if spec in (PLANNER, CEM_PLANNER) else min(int(rest[0]) if rest else 1,
                                                            len(seeds))
    envs = [gym.make(env_id, condition=condition, **overrides) for _ in range(max(lockstep, 1))]
    agents: list = []
    try:
        agents.extend(make_agent(spec, env) for env in envs)

        def record(k: int) -> bool:
            return condition == "nominal" and k < recorded

        if len(envs) > 1:
            outcomes = run_episodes(agents, envs, seeds, record_trajectory=record)
        else:
            outcomes = [run_episode(agents[0], envs[0], seed=seed, record_trajectory=record(k))
                        for k, seed in enumerate(seeds)]
        rows = []
        for k, (seed, out) in enumerate(zip(seeds, outcomes, strict=True)):
            row = {"policy": label, "condition": condition, "seed": seed,
                   "success": int(out["success"]),
                   "termination_reason": out["termination_reason"],
                   "traction_margin": out["episode_traction_margin"],
                   "slope_deg": out["episode_slope_deg"], "time_s": out["time_s"],
                   "cross_track_error_m": out["mean_cross_track_error_m"],
                   "energy_j": out["energy_j"], "mean_slip_ratio": out["mean_slip_ratio"],
                   "max_sinkage_m": out["max_sinkage_m"]}
            if record(k):
                row["trajectory"] = (out["x_m"].tolist(), out["y_m"].tolist())
                row["goal_m"] = (out["goal_x_m"], out["goal_y_m"])
            rows.append(row)
    finally:
        for agent in agents:
            if hasattr(agent, "close"):  # the planners' clones (agents.candidates)
                agent.close()
        for env in envs:
            env.close()
    return rows


def write_csv(rows: list[dict], path: Path) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        for r in rows:
            writer.writerow([r[c] if not isinstance(r[c], float) else f"{r[c]:.6g}"
                             for c in COLUMNS])


def _mean(values) -> float:
    return float(np.mean(values)) if len(values) else math.nan


def summarize(rows: list[dict]) -> dict[tuple[str, str], dict]:
    """Per (policy, condition): success rate with its Wilson interval; error, time and energy
    means over the successful episodes; slip and sinkage over all; end reasons; success by
    margin band; success by family for a condition of several (``held-out``: seed s plays
    family s % 6); the rows by seed (for the paired comparisons)."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for r in rows:
        groups[(r["policy"], r["condition"])].append(r)
    out = {}
    for key, rs in groups.items():
        won = [r for r in rs if r["success"]]
        bands = {}
        for lo, hi in MARGIN_BANDS:
            sel = [r["success"] for r in rs if lo <= r["traction_margin"] < hi]
            if sel:
                bands[(lo, hi)] = (float(np.mean(sel)), len(sel))
        out[key] = {
            "episodes": len(rs),
            "success": stats.wilson([r["success"] for r in rs]),
            "cross_track_error_m": _mean([r["cross_track_error_m"] for r in won]),
            "time_s": _mean([r["time_s"] for r in won]),
            "energy_j": _mean([r["energy_j"] for r in won]),
            "mean_slip_ratio": _mean([r["mean_slip_ratio"] for r in rs]),
            "max_sinkage_m": _mean([r["max_sinkage_m"] for r in rs]),
            "reasons": Counter(r["termination_reason"] for r in rs),
            "bands": bands,
            "families": _success_by_family(key[1], rs),
            "by_seed": {r["seed"]: r for r in rs},
        }
    return out


def _success_by_family(condition: str, rows: list[dict]) -> dict[str, tuple[float, int]]:
    """Success rate and episode count per family of ``condition`` (name -> (rate, n)), in the
    condition's family order; empty for a condition of one family or one not in the
    benchmark (a merged report may carry any name)."""
    try:
        cond = get_condition(condition)
    except ValueError:
        return {}
    if len(cond.families) < 2:
        return {}
    groups: dict[str, list[bool]] = {name: [] for name in cond.family_names}
    for r in rows:
        groups[cond.family_names[cond.family_of_seed(r["seed"])]].append(r["success"])
    return {name: (float(np.mean(v)), len(v)) for name, v in groups.items() if v}


def best_baseline(summary, condition: str, policies: list[str]) -> str | None:
    """The baseline (not learned, not privileged) with the highest success rate on
    ``condition``, ties broken by the lower error over successes."""
    candidates = [p for p in policies if (p in BASELINES or p == PATH_PLANNER)
                  and (p, condition) in summary]
    if not candidates:
        return None

    def key(p):
        s = summary[(p, condition)]
        error = s["cross_track_error_m"]
        return (-s["success"][0], math.inf if math.isnan(error) else error)

    return min(candidates, key=key)


def paired_comparison(summary, policy: str, baseline: str, condition: str) -> dict:
    """``policy`` against ``baseline`` on the seeds both ran: success difference (95%
    bootstrap interval of the paired differences), episodes won/lost, exact McNemar p, and
    mean paired differences of error, time and energy over the episodes both finished."""
    a, b = summary[(policy, condition)]["by_seed"], summary[(baseline, condition)]["by_seed"]
    seeds = sorted(set(a) & set(b))
    sa = np.array([a[s]["success"] for s in seeds])
    sb = np.array([b[s]["success"] for s in seeds])
    won, lost, p = stats.mcnemar_exact(sa, sb)
    both = [s for s in seeds if a[s]["success"] and b[s]["success"]]
    out = {"episodes": len(seeds), "success_difference": stats.paired_rate_difference(sa, sb),
           "won": won, "lost": lost, "mcnemar_p": p, "both_finished": len(both)}
    for key in ("cross_track_error_m", "time_s", "energy_j"):
        out[key] = stats.paired_mean_difference([a[s][key] for s in both],
                                                [b[s][key] for s in both])
    return out


def _ci(ci, digits: int = 2) -> str:
    m, lo, hi = ci
    if math.isnan(m):
        return "-"
    if math.isnan(lo):
        return f"{m:+.{digits}f}"
    return f"{m:+.{digits}f} [{lo:+.{digits}f}, {hi:+.{digits}f}]"


def _num(v: float, digits: int) -> str:
    return "-" if math.isnan(v) else f"{v:.{digits}f}"


def _ranked(summary, condition: str, policies: list[str]) -> list[str]:
    present = [p for p in policies if (p, condition) in summary]

    def key(p):
        s = summary[(p, condition)]
        error = s["cross_track_error_m"]
        return (-s["success"][0], math.inf if math.isnan(error) else error)

    return sorted(present, key=key)


def report_lines(summary, policies: list[str], condition: str) -> list[str]:
    """The report section of one condition: rates, paired comparisons, margin bands."""
    ranked = _ranked(summary, condition, policies)
    lines = [f"## {condition}", "",
             "| policy | success rate [Wilson 95%] | error [m] | time [s] | energy [J] | "
             "mean slip | max sinkage [mm] | end reasons |",
             "|---|---|---|---|---|---|---|---|"]
    for p in ranked:
        s = summary[(p, condition)]
        rate, lo, hi = s["success"]
        reasons = ", ".join(f"{k} {v}" for k, v in s["reasons"].most_common())
        lines.append(
            f"| {p} | {rate:.2f} [{lo:.2f}, {hi:.2f}] | {_num(s['cross_track_error_m'], 3)} | "
            f"{_num(s['time_s'], 1)} | {_num(s['energy_j'], 0)} | "
            f"{_num(s['mean_slip_ratio'], 2)} | {_num(1000 * s['max_sinkage_m'], 1)} | "
            f"{reasons} |")
    base = best_baseline(summary, condition, ranked)
    if base is not None and len(ranked) > 1:
        upper = summary.get((PLANNER, condition))
        header = f"Paired with the best baseline, **{base}**"
        if upper:
            header += f"; upper bound ({PLANNER}) success {upper['success'][0]:.2f}"
        lines += ["", header + ":", "",
                  "| policy | success difference [95%] | won / lost | exact McNemar p | "
                  "both finished | error diff [m] | time diff [s] | energy diff [J] |"
                  + (" gap to upper bound |" if upper else ""),
                  "|---|---|---|---|---|---|---|---|" + ("---|" if upper else "")]
        for p in ranked:
            if p == base:
                continue
            c = paired_comparison(summary, p, base, condition)
            row = (f"| {p} | {_ci(c['success_difference'])} | {c['won']} / {c['lost']} | "
                   f"{c['mcnemar_p']:.3g} | {c['both_finished']} | "
                   f"{_ci(c['cross_track_error_m'], 3)} | {_ci(c['time_s'], 1)} | "
                   f"{_ci(c['energy_j'], 0)} |")
            if upper:
                row += f" {upper['success'][0] - summary[(p, condition)]['success'][0]:+.2f} |"
            lines.append(row)
    band_keys = sorted({b for p in ranked for b in summary[(p, condition)]["bands"]})
    if band_keys:
        lines += ["", "Success by traction-margin band (rate (episodes)):", "",
                  "| policy | " + " | ".join(f"{lo:g}-{hi:g}" for lo, hi in band_keys) + " |",
                  "|---|" + "---|" * len(band_keys)]
        for p in ranked:
            bands = summary[(p, condition)]["bands"]
            cells = [f"{bands[b][0]:.2f} ({bands[b][1]})" if b in bands else "-"
                     for b in band_keys]
            lines.append(f"| {p} | " + " | ".join(cells) + " |")
    family_names = list(dict.fromkeys(
        f for p in ranked for f in summary[(p, condition)]["families"]))
    if family_names:
        lines += ["", "Success by family (rate (episodes); seed s plays family s % "
                  f"{len(get_condition(condition).families)}):", "",
                  "| policy | " + " | ".join(family_names) + " |",
                  "|---|" + "---|" * len(family_names)]
        for p in ranked:
            fam = summary[(p, condition)]["families"]
            cells = [f"{fam[f][0]:.2f} ({fam[f][1]})" if f in fam else "-" for f in family_names]
            lines.append(f"| {p} | " + " | ".join(cells) + " |")
    return lines + [""]


def write_report(summary, policies: list[str], conditions: list[str], seeds: list[int],
                 path: Path, provenance: str,
                 figures: tuple[str, ...] = ("trajectories_nominal.png", "success_and_error.png"),
                 ) -> None:
    """``report.md``: one section per condition (:func:`report_lines`); ``provenance`` (the
    command and wall time, or the CSVs a merged report was built from) ends the header."""
    lines = [
        "# Evaluation report", "",
        f"{counted(len(seeds), 'episode')} per policy and condition, the same seeds "
        f"({seeds[0]}..{seeds[-1]}) for every policy. Success rates with Wilson score 95% "
        "intervals. Cross-track error "
        "(mean |y - y_goal| over an episode), time and energy are means over the policy's "
        "successful episodes. Paired comparisons with the condition's best baseline: success "
        "difference with a percentile-bootstrap 95% interval of the paired differences, "
        "episodes won / lost against it, the exact (binomial) McNemar p-value, and mean paired "
        "differences (t interval) of error, time and energy over the episodes both finished. "
        f"Conditions: `rover_env/conditions.py`. {provenance}",
        "",
    ]
    for condition in conditions:
        lines += report_lines(summary, policies, condition)
    for name in figures:
        lines += [f"![{Path(name).stem.replace('_', ' ')}]({name})", ""]
    path.write_text("\n".join(lines))


def plot(rows, summary, policies: list[str], conditions: list[str], out: Path) -> None:
    """``trajectories_nominal.png`` (when nominal episodes were recorded) and
    ``success_and_error.png`` in ``out``."""
    if any("trajectory" in r for r in rows):
        plot_trajectories(rows, policies, out)
    plot_success_and_error(summary, policies, conditions, out)


#: The recorded episodes of a run, beside its episodes.csv (train.report reads them).
TRAJECTORIES_JSON = "trajectories.json"


def write_trajectories(rows: list[dict], path: Path) -> None:
    """The rows with a recorded trajectory: policy, condition, seed, success, goal and the
    (x, y) of every control step, as JSON."""
    keep = [{"policy": r["policy"], "condition": r["condition"], "seed": r["seed"],
             "success": r["success"], "goal_m": list(r["goal_m"]),
             "x_m": r["trajectory"][0], "y_m": r["trajectory"][1]}
            for r in rows if "trajectory" in r]
    path.write_text(json.dumps(keep))


def read_trajectories(path: Path) -> list[dict]:
    """The rows of :func:`write_trajectories`, with ``trajectory`` and ``goal_m`` as
    :func:`plot_trajectories` reads them."""
    return [{**r, "trajectory": (r["x_m"], r["y_m"]), "goal_m": tuple(r["goal_m"])}
            for r in json.loads(Path(path).read_text())]


def plot_trajectories(rows, policies: list[str], out: Path) -> None:
    """The recorded nominal trajectories of each policy (rows with a ``trajectory``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = min(4, len(policies))
    n_rows = math.ceil(len(policies) / cols)
    fig, axes = plt.subplots(n_rows, cols, figsize=(4 * cols, 2.6 * n_rows), sharex=True,
                             sharey=True, squeeze=False)
    for ax, p in zip(axes.ravel(), policies):
        for r in rows:
            if r["policy"] == p and "trajectory" in r:
                x, y = r["trajectory"]
                color = "tab:green" if r["success"] else "tab:red"
                ax.plot(x, y, color=color, lw=1)
                ax.plot(*r["goal_m"], marker="x", color=color, ms=5)
                ax.axvline(r["goal_m"][0], color="k", lw=0.5, ls="--")
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(p, fontsize=9)
        ax.grid(True, alpha=0.3)
    for ax in axes.ravel()[len(policies):]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("x along contour [m]")
    for ax in axes[:, 0]:
        ax.set_ylabel("y uphill [m]")
    fig.suptitle(f"Nominal condition (10 deg, Table-1 soil): first {TRAJECTORIES_PER_POLICY} "
                 "seeds; green = success, red = failure; x: each episode's goal", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "trajectories_nominal.png", dpi=100)
    plt.close(fig)


def plot_success_and_error(summary, policies: list[str], conditions: list[str],
                           out: Path) -> None:
    """Success rates (Wilson intervals) and error over successes per policy and condition."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 0.45 * len(policies) + 2.0))
    width = 0.8 / len(conditions)
    ypos = np.arange(len(policies))
    for k, condition in enumerate(conditions):
        offset = ypos + (k - (len(conditions) - 1) / 2) * width
        missing = {"success": (math.nan,) * 3, "cross_track_error_m": math.nan}
        rows_c = [summary.get((p, condition), missing) for p in policies]
        rates = np.array([s["success"] for s in rows_c])
        m, lo, hi = rates.T
        ax1.barh(offset, m, height=width, xerr=[m - lo, hi - m], label=condition, capsize=2)
        errors = np.array([s["cross_track_error_m"] for s in rows_c])
        ax2.barh(offset, np.nan_to_num(errors), height=width, label=condition)
    for ax, label in ((ax1, "success rate (Wilson 95% interval)"),
                      (ax2, "mean cross-track error over successes [m]")):
        ax.set_yticks(ypos)
        ax.set_yticklabels(policies, fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel(label)
        ax.grid(True, axis="x", alpha=0.3)
    ax1.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "success_and_error.png", dpi=100)
    plt.close(fig)


def make_jobs(specs: list[str], conditions: list[str], seeds: list[int],
              chunk_episodes: int, env_overrides: dict | None = None,
              lockstep: int = 1, env_id: str = ENV_ID) -> list[tuple]:
    """The worker jobs: each (policy, condition) split into runs of at most ``chunk_episodes``
    consecutive seeds, in (policy, condition, seed) order, so that the concatenated rows are
    the same whatever the chunk size (and a slow policy, the planner, spreads over the workers);
    each job played by ``lockstep`` envs together (:func:`_evaluate_one`) of ``env_id``.
    """
    jobs = []
    for spec in specs:
        path = str(Path(spec).resolve()) if Path(spec).suffix == ".zip" else spec
        for condition in conditions:
            for start in range(0, len(seeds), chunk_episodes):
                jobs.append((path, condition, seeds[start:start + chunk_episodes],
                             policy_label(spec), max(0, TRAJECTORIES_PER_POLICY - start),
                             dict(env_overrides or {}), int(lockstep), env_id))
    return jobs


def _evaluate_indexed(item: tuple[int, tuple]) -> tuple[int, list[dict]]:
    """Worker: (job index, the job's rows), so that results may come back in any order."""
    index, job = item
    return index, _evaluate_one(job)


def run_jobs(jobs: list[tuple], backend: str = "local", workers: int = 1,
             address: str | None = None, on_done=None) -> list[list[dict]]:
    """Each job's rows (:func:`_evaluate_one`), in the order of ``jobs`` whatever the order
    they finish in; ``on_done(job, rows)`` is called as each job finishes (the progress bars).
    ``backend``: "local" (a process pool of ``workers``, or this process for one) or "ray"
    (each job a Ray task, :mod:`train.scaleout.ray_backend`)."""
    results: list[list[dict] | None] = [None] * len(jobs)

    def done(index: int, rows: list[dict]) -> None:
        results[index] = rows
        if on_done is not None:
            on_done(jobs[index], rows)

    if backend == "ray":
        from .scaleout import ray_backend

        ray_backend.map_jobs(_evaluate_one, jobs, address=address, on_done=done)
    elif workers > 1:
        with mp.get_context("forkserver").Pool(workers) as pool:
            for index, rows in pool.imap_unordered(_evaluate_indexed, enumerate(jobs),
                                                   chunksize=1):
                done(index, rows)
    else:
        for index, job in enumerate(jobs):
            done(index, _evaluate_one(job))
    return results


def build_parser() -> argparse.ArgumentParser:
    """The command line; every value is checked here, before any episode runs."""
    parser = argparse.ArgumentParser(prog=command_prog("train.evaluate"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--policy", nargs="+", default=None,
                        help="model .zip paths and/or agent names (default: shipped + all the "
                             "baselines; the traverse: shipped_traverse, path_planner, "
                             "closed_loop; privileged_planner and privileged_cem only by name)")
    parser.add_argument("--episodes", type=int_at_least(1), default=100,
                        help="episodes per condition")
    parser.add_argument("--env", choices=(ENV_ID, TRAVERSE_ENV_ID), default=ENV_ID,
                        help="the task (default %(default)s); the traverse plays its own "
                             "conditions (rover_env.conditions.TRAVERSE_CONDITIONS)")
    parser.add_argument("--conditions", nargs="+", default=None,
                        choices=[*CONDITION_NAMES, *EXTRA_CONDITIONS, *TRAVERSE_CONDITIONS],
                        help="default: the report's four (the traverse: its three); also the "
                             "extra conditions by name (rover_env.conditions.EXTRA_CONDITIONS, "
                             "e.g. held-out-deformable)")
    parser.add_argument("--workers", type=int_at_least(1), default=2,
                        help="parallel processes of the local backend")
    parser.add_argument("--backend", choices=("local", "ray"), default="local",
                        help="local: a process pool of --workers; ray: each job (policy, "
                             "condition, seed chunk) a Ray task with one CPU (needs the ray "
                             "extra)")
    parser.add_argument("--address", default=None,
                        help="with --backend ray: the Ray cluster to join (e.g. HEAD_IP:6379, "
                             "as printed by `ray start --head`); default: start a local Ray "
                             "with this machine's cores")
    parser.add_argument("--first-seed", type=int_at_least(0), default=0,
                        help="seeds are first_seed .. first_seed + episodes - 1 (use another range "
                             "than the report's to select among trained models)")
    parser.add_argument("--chunk-episodes", type=int_at_least(1), default=50,
                        help="episodes per worker job: each (policy, condition) runs as jobs of "
                             "at most this many consecutive seeds (the rows do not depend on it)")
    parser.add_argument("--lockstep", type=int_at_least(1), default=DEFAULT_LOCKSTEP,
                        metavar="N",
                        help="envs per worker job playing its seeds together, one batched "
                             "physics step for all (agents.rollout.run_episodes; the rows are "
                             "the same as with 1, one env playing them in turn; default "
                             "%(default)s)")
    parser.add_argument("--physics-dt", type=float, default=None, metavar="SECONDS",
                        help="override every condition's physics step (physics_dt_s; default: "
                             "the env's 1/120 s), e.g. 0.004166666666666667 to pair the "
                             "outcomes at 1/240 s with the default's on the same seeds")
    parser.add_argument("--slip-damping-scheme", choices=("explicit", "implicit"), default=None,
                        help="override the simulation's slip_damping_scheme (default: the "
                             "env's implicit); --physics-dt 0.004166666666666667 "
                             "--slip-damping-scheme explicit is the physics before the speed "
                             "round")
    parser.add_argument("--deformable-terrain", action="store_true",
                        help="every condition with deformable_terrain=True (ruts the wheels "
                             "leave and the wheels behind them feel; docs/experiments/"
                             "deformable_terrain.md), to pair with a run without it")
    parser.add_argument("--contact-model", choices=sorted(CONTACT_MODELS), default=None,
                        help="every condition with this wheel-soil contact model (default: the "
                             "paper's; calibrated_cmu: docs/experiments/single_wheel_data.md); "
                             "a seed draws the same episode under every model")
    parser.add_argument("--sensing-noise-scale", type=float, default=None, metavar="K",
                        help="every condition with sensing = the realistic preset's noise and "
                             "delay times K (0: ideal, 2: the strong preset), replacing each "
                             "family's own (held-out's strong-sensing family included)")
    parser.add_argument("--rover", choices=sorted(ROVERS), default=None,
                        help="every condition with this rover (rover_env.rovers.ROVERS; "
                             "default: the env's, ishigami_4wheel); a seed draws the same "
                             "slope, soil and start for every rover")
    parser.add_argument("--out", type=Path, required=True)
    add_progress_bar_flag(parser)
    return parser


def main(argv=None) -> dict:
    parser = build_parser()
    args = parser.parse_args(argv)
    traverse = args.env == TRAVERSE_ENV_ID
    if args.conditions is None:
        args.conditions = list(TRAVERSE_CONDITIONS if traverse else CONDITION_NAMES)
    wrong = [c for c in args.conditions if (c in TRAVERSE_CONDITIONS) != traverse]
    if wrong:
        parser.error(f"argument --conditions: {', '.join(wrong)} not a condition of "
                     f"--env {args.env}")
    default_specs = ([SHIPPED_TRAVERSE, PATH_PLANNER, "closed_loop"] if traverse
                     else [SHIPPED, *BASELINES])
    specs = args.policy if args.policy is not None else default_specs
    for flag, values in (("--policy", [policy_label(s) for s in specs]),
                         ("--conditions", args.conditions)):
        repeated = sorted({v for v in values if values.count(v) > 1})
        if repeated:
            parser.error(f"argument {flag}: {', '.join(repeated)} given more than once")
    if args.address is not None and args.backend != "ray":
        parser.error(f"argument --address: {args.address!r} needs --backend ray "
                     f"(got --backend {args.backend})")
    if args.address is not None and not args.address.strip():
        parser.error("argument --address: must not be empty")
    if args.backend == "ray":
        from .scaleout import ray_backend

        if not ray_backend.ray_available():
            parser.error("argument --backend: 'ray' needs Ray, which is not installed "
                         f"(install the ray extra: {ray_backend.INSTALL_HINT})")
    overrides = {} if args.physics_dt is None else {"physics_dt_s": args.physics_dt}
    if args.slip_damping_scheme is not None:
        overrides["sim_config"] = {"slip_damping_scheme": args.slip_damping_scheme}
    if overrides:  # fail here, not in a worker, on a step the env rejects
        try:
            EnvConfig.from_kwargs(**overrides)
        except ValueError as exc:
            parser.error(f"argument --physics-dt: {exc}")
    if args.deformable_terrain:
        overrides["deformable_terrain"] = True
    if args.contact_model is not None:
        overrides["contact_model"] = args.contact_model
    if args.rover is not None:
        overrides["rover"] = args.rover
    if args.sensing_noise_scale is not None:
        try:
            overrides["sensing"] = SENSOR_PRESETS["realistic"].scaled(args.sensing_noise_scale)
            EnvConfig.from_kwargs(sensing=overrides["sensing"])
        except ValueError as exc:
            parser.error(f"argument --sensing-noise-scale: {exc}")
    for spec in specs:  # fail early on a bad name or path
        check_policy_spec(spec)
    args.out.mkdir(parents=True, exist_ok=True)
    seeds = list(range(args.first_seed, args.first_seed + args.episodes))
    jobs = make_jobs(specs, args.conditions, seeds, args.chunk_episodes, overrides,
                     args.lockstep, args.env)
    t0 = time.perf_counter()
    totals = {c: len(specs) * len(seeds) for c in args.conditions}
    with ProgressBars(totals, unit="episode", enabled=progress_enabled(args.progress_bar),
                      desc="{key}") as bars:
        results = run_jobs(jobs, args.backend, args.workers, args.address,
                           on_done=lambda job, rows: bars.update(job[1], len(job[2])))
    rows = [r for rs in results for r in rs]
    wall_s = time.perf_counter() - t0
    policies = [policy_label(s) for s in specs]
    summary = summarize(rows)
    write_csv(rows, args.out / "episodes.csv")
    write_trajectories(rows, args.out / TRAJECTORIES_JSON)
    command = "python -m train.evaluate " + " ".join(
        str(a) for a in (argv if argv is not None else sys.argv[1:]))
    recorded = any("trajectory" in r for r in rows)  # only nominal episodes are recorded
    figures = ("trajectories_nominal.png",) * recorded + ("success_and_error.png",)
    write_report(summary, policies, args.conditions, seeds, args.out / "report.md",
                 f"Command: `{command}`; wall time {wall_s:.0f} s.", figures=figures)
    plot(rows, summary, policies, args.conditions, args.out)
    print(f"evaluated {counted(len(policies), 'policy', 'policies')} x "
          f"{counted(len(args.conditions), 'condition')} x {counted(args.episodes, 'episode')} "
          f"in {wall_s:.0f} s; report: {args.out / 'report.md'}")
    return summary


if __name__ == "__main__":
    main()
