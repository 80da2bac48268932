"""Distil the privileged teacher into a deployable student by DAgger (docs/experiments/student.md).

    python -m train.distill --out runs/student_s1 --seed 1                       # train
    python -m train.distill --out runs/student_s1 --seed 1 --iterations 6 --resume  # 2 more
    python -m train.distill pairs --episodes-csv DIR/episodes.csv --policy P --against A B

**The student** (:mod:`agents.student`) sees the realistic-sensing observation and its own
history (the last ``--window`` observations and executed actions, the controller's action and
integrators) and predicts a residual on the closed-loop controller's action.

**The teacher** (``--teacher``: ``privileged_planner`` or ``privileged_cem``) acts from the env's
true state: it plans in ``env.unwrapped``'s simulator with save/restore. It *labels* every state
the rover visits with the action it would take there: it runs alongside the rover as it does
when it drives (replanning every ``replan_steps`` control steps, from the state the rover is in
then, and at every step applying its current plan with its exact heading hold from the true
yaw), so a label costs what a step of the teacher driving costs, not a replan per state. The
cost of a label in env steps of simulation is measured (``teacher_sim_steps_per_label`` in
``summary.json``).

**DAgger.** Iteration i runs ``--episodes-per-iter`` episodes (seeds from ``--first-seed``,
100000 and up by default: disjoint from the report's 0-199, the selection's 1000-1099 and the
fresh report set 30000-30199; conditions cycled from ``--conditions``). At every step the
teacher's action is executed with probability ``beta_i = --beta-decay ** i`` (so beta_0 = 1:
the teacher drives iteration 0), the student's otherwise (a per-step mixture drawn from a
generator seeded by the run seed and the episode seed); the teacher labels every step either
way. The data of all iterations are aggregated, and after each iteration a student is trained
from scratch on the aggregate: Adam, minibatch MSE between ``base + scale * tanh(net)`` (the
student's action before its final clip to [-1, 1]) and the teacher's action, both on the env's
normalised action scale; the input normalisation is the aggregate's mean and standard
deviation. The episodes of the collection run in parallel on ``--workers`` processes (a
``concurrent.futures`` pool of spawned processes, each with its own env and teacher; 0: in
this process).

**Selection.** With ``--select-episodes N`` each iteration's student (and the controller, once)
is evaluated on ``--select-condition`` seeds 1000 .. 1000 + N - 1; the best is copied to
``OUT/student.zip`` (ties: the later iteration). Without it, the last iteration's student.

**Resume.** ``--resume`` continues the run in ``--out`` to ``--iterations`` (the same
arguments otherwise): the data of its iterations are read back from ``dataset.npz`` and the
next iteration starts from its last student, so a run resumed after ``k`` iterations gives the
same data and students as one run (tested); the run's wall time adds up.

Writes ``OUT/student_iter<i>.zip``, ``OUT/student.zip``, ``OUT/dataset.npz`` (inputs, labels,
executed actions, raw observations, episode and iteration of each step), ``OUT/summary.json``
(the command, per-iteration data sizes, beta, losses, teacher cost, selection scores, wall
times), and prints the data sizes per iteration.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import math
import multiprocessing as mp
import shutil
import sys
import time
from pathlib import Path

import numpy as np

from rover_env.cli import command_prog, int_at_least

__all__ = ["TEACHERS", "collect_episode", "main", "select_success", "train_student",
           "worker_pool"]

TEACHERS = ("privileged_planner", "privileged_cem")
#: Seeds of model selection (never the report's).
SELECT_FIRST_SEED = 1000
#: Seed ranges training episodes must not touch: the report's, the selection's, the fresh set.
RESERVED_SEEDS = ((0, 200), (1000, 1100), (30000, 30200))

_CACHE: dict = {}


def _make_teacher(env, name: str, kwargs: dict):
    if name == "privileged_planner":
        from agents.planner import PrivilegedPlanner

        return PrivilegedPlanner(env, **kwargs)
    if name == "privileged_cem":
        from agents.cem_planner import CEMPlanner

        return CEMPlanner(env, **kwargs)
    raise ValueError(f"teacher={name!r} is invalid: must be one of {TEACHERS}")


def _worker_env(condition: str, env_overrides: dict):
    import gymnasium as gym

    import rover_env  # noqa: F401
    from rover_env import ENV_ID

    key = ("env", condition, json.dumps(env_overrides, sort_keys=True))
    if key not in _CACHE:
        _CACHE[key] = gym.make(ENV_ID, condition=condition, **env_overrides)
    return _CACHE[key]


def _worker_student(path: str | None):
    if path is None:
        return None
    from agents.student import load_student

    key = ("student", path)
    if key not in _CACHE:
        for old in [k for k in _CACHE if k[0] == "student"]:
            del _CACHE[old]  # one student per iteration: keep the newest only
        _CACHE[key] = load_student(path)
    return _CACHE[key]


class _CountingStep:
    """Counts the control steps a simulator is stepped (wraps ``RoverSim.step``)."""

    def __init__(self, step) -> None:
        self.inner, self.calls = step, 0

    def __call__(self, n_steps: int = 1) -> None:
        self.calls += 1
        self.inner(n_steps)


def collect_episode(job: dict) -> dict:
    """Worker: one DAgger episode. ``job``: condition, seed, beta, mix_seed, student (a student
    file or None), teacher, teacher_kwargs, window (the student config for a teacher-only
    iteration), max_steps, env_overrides. Returns the student's inputs, the teacher's labels, the
    executed actions, the raw observations and the episode's outcome and teacher cost."""
    import torch

    from agents.student import StudentConfig, StudentFeatures

    torch.set_num_threads(1)
    env = _worker_env(job["condition"], job.get("env_overrides") or {})
    student = _worker_student(job["student"])
    config = student.config if student is not None else StudentConfig(**job["student_config"])
    features = StudentFeatures(config)
    teacher = _make_teacher(env, job["teacher"], job["teacher_kwargs"])
    rng = np.random.default_rng([int(job["mix_seed"]), int(job["seed"])])
    obs, info = env.reset(seed=int(job["seed"]))
    sim = env.unwrapped.sim
    counter = _CountingStep(sim.step)
    sim.step = counter
    rollout_steps0 = getattr(teacher, "rollout_steps", None)
    xs, labels, executed, observations, by_teacher = [], [], [], [], []
    teacher_calls, steps, start, done = 0, 0, True, False
    t0 = time.perf_counter()
    try:
        while not done and steps < job["max_steps"]:
            x, base_action = features(obs[None, :], np.array([start]))
            before = counter.calls
            label, _ = teacher.predict(obs, episode_start=np.array([start]))
            teacher_calls += counter.calls - before
            label = np.asarray(label, dtype=np.float32)
            use_teacher = student is None or rng.random() < job["beta"]
            action = label if use_teacher else student.act(x, base_action)[0]
            features.push_action(action[None, :])
            xs.append(x[0].astype(np.float32))
            labels.append(label)
            executed.append(np.asarray(action, dtype=np.float32))
            observations.append(np.asarray(obs, dtype=np.float32))
            by_teacher.append(use_teacher)
            obs, reward, terminated, truncated, info = env.step(action)
            steps += 1
            start = False
            done = terminated or truncated
    finally:
        sim.step = counter.inner
        if hasattr(teacher, "close"):  # the planners' clones (agents.candidates)
            teacher.close()
    if rollout_steps0 is not None:  # the planners count their rollouts' control steps
        teacher_calls = teacher.rollout_steps - rollout_steps0
    return {"seed": job["seed"], "condition": job["condition"], "iteration": job["iteration"],
            "x": np.stack(xs), "label": np.stack(labels), "executed": np.stack(executed),
            "obs": np.stack(observations), "by_teacher": np.array(by_teacher),
            "steps": steps, "success": bool(info.get("is_success", False)),
            "termination_reason": info.get("termination_reason") or (
                "time_limit" if done else "max_steps"),
            "teacher_sim_steps": int(teacher_calls), "wall_s": time.perf_counter() - t0}


def _select_episode(job: dict) -> tuple[int, int]:
    """Worker: (seed, success) of one selection episode of a policy (a student file or a name
    of ``agents.make_agent``)."""
    import torch

    from agents.registry import make_agent
    from agents.rollout import run_episode

    torch.set_num_threads(1)
    env = _worker_env(job["condition"], job.get("env_overrides") or {})
    agent = make_agent(job["policy"], env)
    return job["seed"], int(run_episode(agent, env, seed=job["seed"])["success"])


def train_student(x: np.ndarray, label: np.ndarray, episode: np.ndarray, config, seed: int,
                  epochs: int, batch_size: int, lr: float, weight_decay: float = 0.0,
                  val_fraction: float = 0.1):
    """A student trained from scratch on (inputs, teacher actions): the input normalisation
    from the training episodes, Adam on the minibatch MSE of the unclipped action (module
    docstring). ``val_fraction`` of the episodes (by episode id, seeded) are held out for the
    validation loss. Returns (net, {train_loss, val_loss, samples})."""
    import torch

    from agents.student import StudentNet

    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    base = x[:, config.window * (config.obs_size + config.action_size):][:, :config.action_size]
    episodes = np.unique(episode)
    n_val = int(round(val_fraction * len(episodes))) if len(episodes) >= 5 else 0
    val_eps = set(rng.choice(episodes, size=n_val, replace=False).tolist()) if n_val else set()
    is_val = np.array([e in val_eps for e in episode])
    tr, va = ~is_val, is_val
    net = StudentNet(config)
    net.set_normalisation(x[tr].mean(axis=0), x[tr].std(axis=0))
    opt = torch.optim.Adam(net.parameters(), lr=lr, weight_decay=weight_decay)
    xt = torch.as_tensor(x, dtype=torch.float32)
    yt = torch.as_tensor(label, dtype=torch.float32)
    bt = torch.as_tensor(base, dtype=torch.float32)
    idx = np.flatnonzero(tr)

    def loss_of(rows) -> float:
        with torch.no_grad():
            pred = net.unclipped_action(xt[rows], bt[rows])
            return float(torch.mean((pred - yt[rows]) ** 2))

    for _ in range(epochs):
        order = rng.permutation(idx)
        for k in range(0, len(order), batch_size):
            rows = torch.as_tensor(order[k:k + batch_size])
            pred = net.unclipped_action(xt[rows], bt[rows])
            loss = torch.mean((pred - yt[rows]) ** 2)
            opt.zero_grad()
            loss.backward()
            opt.step()
    net.eval()
    out = {"train_loss": loss_of(torch.as_tensor(idx)),
           "val_loss": loss_of(torch.as_tensor(np.flatnonzero(va))) if va.any() else math.nan,
           "controller_train_loss": float(np.mean((np.clip(base[tr], -1, 1) - label[tr]) ** 2)),
           "train_samples": int(tr.sum()), "val_samples": int(va.sum())}
    return net, out


def _check_seeds(first: int, count: int) -> None:
    for lo, hi in RESERVED_SEEDS:
        if first < hi and lo < first + count:
            raise ValueError(f"--first-seed {first} with {count} episodes overlaps the reserved "
                             f"seeds {lo}-{hi - 1}")


def _parse_teacher_kwargs(args) -> dict:
    kwargs = {}
    if args.teacher == "privileged_planner" and args.teacher_crab_deg is not None:
        kwargs["crab_deg"] = tuple(args.teacher_crab_deg)
    if args.teacher_horizon is not None:
        kwargs["horizon_steps"] = args.teacher_horizon
    if args.teacher_replan is not None:
        kwargs["replan_steps"] = args.teacher_replan
    return kwargs


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=command_prog("train.distill"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--seed", type=int_at_least(0), default=1,
                        help="the run's seed: network init, minibatches, the beta mixture")
    parser.add_argument("--teacher", choices=TEACHERS, default="privileged_planner")
    parser.add_argument("--teacher-crab-deg", type=float, nargs="+", default=None,
                        help="privileged_planner's crab angles (default: its 8)")
    parser.add_argument("--teacher-horizon", type=int_at_least(1), default=None)
    parser.add_argument("--teacher-replan", type=int_at_least(1), default=None)
    parser.add_argument("--iterations", type=int_at_least(1), default=4)
    parser.add_argument("--episodes-per-iter", type=int_at_least(1), default=24)
    parser.add_argument("--beta-decay", type=float, default=0.5,
                        help="beta_i = beta_decay ** i (beta_0 = 1: the teacher drives)")
    parser.add_argument("--conditions", nargs="+", default=["randomized", "hard"],
                        help="training conditions, cycled over the episodes")
    parser.add_argument("--first-seed", type=int_at_least(0), default=100000)
    parser.add_argument("--max-steps", type=int_at_least(1), default=600,
                        help="cut a training episode after this many steps")
    parser.add_argument("--window", type=int_at_least(1), default=8)
    parser.add_argument("--hidden", type=int_at_least(1), nargs="+", default=[256, 256])
    parser.add_argument("--scale", type=float, default=2.0)
    parser.add_argument("--epochs", type=int_at_least(1), default=30)
    parser.add_argument("--batch-size", type=int_at_least(1), default=256)
    parser.add_argument("--lr", type=float, default=1e-3)
    parser.add_argument("--weight-decay", type=float, default=0.0)
    parser.add_argument("--workers", type=int_at_least(0), default=2,
                        help="worker processes of the collection (0: in this process)")
    parser.add_argument("--torch-threads", type=int_at_least(1), default=1)
    parser.add_argument("--select-episodes", type=int_at_least(0), default=0,
                        help="evaluate each iteration's student on this many seeds from 1000")
    parser.add_argument("--select-condition", default="hard")
    parser.add_argument("--time-budget-s", type=float, default=None,
                        help="start no new iteration once the run has taken this long")
    parser.add_argument("--resume", action="store_true",
                        help="continue the run in --out (its dataset.npz and summary.json) up "
                             "to --iterations; every other argument but --workers and "
                             "--time-budget-s must be the run's")
    return parser


#: Arguments a resumed run may change.
_RESUMABLE = ("iterations", "workers", "time_budget_s", "resume")


def _resumed(args) -> tuple[dict, list[dict]]:
    """The summary and the per-episode data of the run in ``args.out``, to continue it
    (``--resume``): ValueError naming the argument if it differs from the run's, or if the
    run already has ``--iterations`` iterations."""
    if not (args.out / "summary.json").is_file() or not (args.out / "dataset.npz").is_file():
        raise ValueError(f"--resume: {args.out} holds no run to continue (summary.json and "
                         "dataset.npz of train.distill)")
    summary = json.loads((args.out / "summary.json").read_text())
    now = {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()}
    for key, value in now.items():
        before = summary["args"].get(key)
        if key not in _RESUMABLE and before != value:
            raise ValueError(f"--resume: --{key.replace('_', '-')} is {value!r}, the run's "
                             f"was {before!r}")
    done = len(summary["iterations"])
    if done >= args.iterations:
        raise ValueError(f"--resume: the run has {done} iterations, --iterations is "
                         f"{args.iterations}: nothing to do")
    data = np.load(args.out / "dataset.npz")
    episodes = []
    for meta in summary["episodes"]:
        rows = data["episode"] == meta["episode"]
        episodes.append({**meta, **{k: data[k][rows] for k in
                                    ("x", "label", "executed", "obs", "by_teacher")}})
    summary["args"] = {**summary["args"], **{k: now[k] for k in _RESUMABLE}}
    return summary, episodes


class _InProcess:
    """``--workers 0``: the jobs one after another in this process (tests, debugging)."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def map(self, fn, jobs):
        return [fn(job) for job in jobs]


def worker_pool(workers: int):
    """``workers`` spawned processes (a ``concurrent.futures`` pool), or, for 0, the jobs in
    this process one after another."""
    if workers == 0:
        return _InProcess()
    return cf.ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"))


def select_success(pool, policy: str, condition: str, episodes: int) -> float:
    """Success rate of ``policy`` (a student file or an agent name) on ``condition`` seeds
    1000 .. 1000 + episodes - 1, the episodes mapped over ``pool``."""
    jobs = [{"policy": policy, "condition": condition, "seed": SELECT_FIRST_SEED + k}
            for k in range(episodes)]
    return float(np.mean([s for _, s in pool.map(_select_episode, jobs)]))


def run(args, argv: list[str] | None = None) -> dict:
    import torch

    from agents.student import StudentConfig, save_student

    if not 0.0 <= args.beta_decay <= 1.0:
        raise ValueError(f"--beta-decay {args.beta_decay} is invalid: must be in [0, 1]")
    total_episodes = args.iterations * args.episodes_per_iter
    _check_seeds(args.first_seed, total_episodes)
    if args.select_episodes and SELECT_FIRST_SEED + args.select_episodes > 1100:
        raise ValueError("--select-episodes must be <= 100 (seeds 1000-1099)")
    torch.set_num_threads(args.torch_threads)
    config = StudentConfig(window=args.window, hidden=tuple(args.hidden), scale=args.scale)
    teacher_kwargs = _parse_teacher_kwargs(args)
    command = None if argv is None else " ".join(["python -m train.distill", *argv])
    args.out.mkdir(parents=True, exist_ok=True)
    if args.resume:
        summary, episodes = _resumed(args)
        summary.setdefault("resumed", []).append(
            {"command": command, "from_iteration": len(summary["iterations"])})
    else:
        summary = {"command": command,
                   "args": {k: (str(v) if isinstance(v, Path) else v)
                            for k, v in vars(args).items()},
                   "teacher": args.teacher, "teacher_kwargs": teacher_kwargs,
                   "student_config": config.to_json(), "iterations": []}
        episodes = []
    first_iteration = len(summary["iterations"])
    t_start = time.perf_counter() - summary.get("wall_s", 0.0)
    student_path: str | None = (str(args.out / f"student_iter{first_iteration - 1}.zip")
                                if first_iteration else None)
    scores: dict[int, float] = {row["iteration"]: row["select_success"]
                                for row in summary["iterations"] if "select_success" in row}
    with worker_pool(args.workers) as pool:
        if args.select_episodes and "controller_select_success" not in summary:
            t = time.perf_counter()
            summary["controller_select_success"] = select_success(
                pool, "closed_loop", args.select_condition, args.select_episodes)
            print(f"controller on {args.select_condition} seeds 1000-"
                  f"{999 + args.select_episodes}: {summary['controller_select_success']:.3f} "
                  f"({time.perf_counter() - t:.0f} s)", flush=True)
        for it in range(first_iteration, args.iterations):
            if (it > first_iteration and args.time_budget_s is not None
                    and time.perf_counter() - t_start > args.time_budget_s):
                print(f"time budget {args.time_budget_s:.0f} s spent: stopping after "
                      f"iteration {it - 1}", flush=True)
                summary["stopped_by_time_budget_after"] = it - 1
                break
            beta = 1.0 if it == 0 else args.beta_decay ** it
            t_it = time.perf_counter()
            jobs = []
            for k in range(args.episodes_per_iter):
                e = it * args.episodes_per_iter + k
                jobs.append({"condition": args.conditions[e % len(args.conditions)],
                             "seed": args.first_seed + e, "beta": beta, "mix_seed": args.seed,
                             "student": student_path if it > 0 else None,
                             "student_config": {"window": config.window,
                                                "hidden": config.hidden, "scale": config.scale},
                             "teacher": args.teacher, "teacher_kwargs": teacher_kwargs,
                             "max_steps": args.max_steps, "iteration": it})
            new = list(pool.map(collect_episode, jobs))
            for k, ep in enumerate(new):
                ep["episode"] = len(episodes) + k
            episodes += new
            t_collect = time.perf_counter() - t_it
            x = np.concatenate([ep["x"] for ep in episodes])
            y = np.concatenate([ep["label"] for ep in episodes])
            ep_id = np.concatenate([np.full(ep["steps"], ep["episode"]) for ep in episodes])
            t_fit = time.perf_counter()
            net, fit = train_student(x, y, ep_id, config, seed=args.seed * 1000 + it,
                                     epochs=args.epochs, batch_size=args.batch_size, lr=args.lr,
                                     weight_decay=args.weight_decay)
            t_fit = time.perf_counter() - t_fit
            new_steps = int(sum(ep["steps"] for ep in new))
            teacher_sim = int(sum(ep["teacher_sim_steps"] for ep in new))
            row = {"iteration": it, "beta": beta, "episodes": len(new), "new_steps": new_steps,
                   "aggregate_steps": int(len(x)),
                   "student_driven_steps": int(sum((~ep["by_teacher"]).sum() for ep in new)),
                   "episode_successes": int(sum(ep["success"] for ep in new)),
                   "teacher_sim_steps_per_label": teacher_sim / max(new_steps, 1),
                   "collect_wall_s": t_collect, "fit_wall_s": t_fit, **fit}
            student_path = str(args.out / f"student_iter{it}.zip")
            save_student(net, student_path, summary={"iteration": it, **row})
            if args.select_episodes:
                t = time.perf_counter()
                scores[it] = select_success(pool, student_path, args.select_condition,
                                     args.select_episodes)
                row["select_success"] = scores[it]
                row["select_wall_s"] = time.perf_counter() - t
            summary["iterations"].append(row)
            print(f"iter {it}: beta {beta:.3f}, {len(new)} episodes, {new_steps} new labels "
                  f"({row['student_driven_steps']} student-driven), aggregate {len(x)}; "
                  f"episodes succeeded {row['episode_successes']}/{len(new)}; teacher "
                  f"{row['teacher_sim_steps_per_label']:.1f} sim steps/label; loss train "
                  f"{fit['train_loss']:.4f} val {fit['val_loss']:.4f} (controller "
                  f"{fit['controller_train_loss']:.4f}); collect {t_collect:.0f} s, fit "
                  f"{t_fit:.0f} s" + (f"; select {scores[it]:.3f}" if args.select_episodes
                                      else ""), flush=True)
            _write(args.out, summary, episodes, t_start)
    best = (max(scores, key=lambda i: (scores[i], i)) if scores
            else len(summary["iterations"]) - 1)
    summary["selected_iteration"] = best
    shutil.copy(args.out / f"student_iter{best}.zip", args.out / "student.zip")
    _write(args.out, summary, episodes, t_start)
    print(f"selected iteration {best}: {args.out / 'student.zip'}; "
          f"{summary['wall_s']:.0f} s", flush=True)
    return summary


def _write(out: Path, summary: dict, episodes: list[dict], t_start: float) -> None:
    summary["wall_s"] = time.perf_counter() - t_start
    summary["episodes"] = [{k: ep[k] for k in ("iteration", "episode", "condition", "seed",
                                               "steps", "success", "termination_reason",
                                               "teacher_sim_steps", "wall_s")}
                           for ep in episodes]
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    np.savez_compressed(
        out / "dataset.npz",
        **{k: np.concatenate([ep[k] for ep in episodes])
           for k in ("x", "label", "executed", "obs", "by_teacher")},
        episode=np.concatenate([np.full(ep["steps"], ep["episode"]) for ep in episodes]),
        iteration=np.concatenate([np.full(ep["steps"], ep["iteration"]) for ep in episodes]),
        seed=np.array([ep["seed"] for ep in episodes]))


# ---------------------------------------------------------------------- paired comparisons
def pairs(csv_paths: list[Path], policy: str, against: list[str]) -> list[dict]:
    """``policy`` against each of ``against`` per condition, paired on the seeds both ran:
    success rates (Wilson), difference, won / lost, exact McNemar p."""
    from . import stats
    from .report import read_rows

    rows: dict[tuple[str, str], dict[int, int]] = {}
    for path in csv_paths:
        for r in read_rows(path):
            rows.setdefault((r["policy"], r["condition"]), {})[r["seed"]] = r["success"]
    out = []
    for (p, condition), a in sorted(rows.items()):
        if p != policy:
            continue
        for other in against:
            b = rows.get((other, condition))
            if b is None:
                continue
            c = stats.paired_success(a, b)
            out.append({"condition": condition, "policy": policy, "against": other,
                        "episodes": len(c["seeds"]), "seeds": f"{c['seeds'][0]}-{c['seeds'][-1]}",
                        "policy_success": c["a_success"], "against_success": c["b_success"],
                        "difference": c["difference"][0], "won": c["won"], "lost": c["lost"],
                        "mcnemar_p": c["p"]})
    return out


def _pairs_main(argv) -> list[dict]:
    parser = argparse.ArgumentParser(prog=f"{command_prog('train.distill')} pairs",
                                     description="a policy paired with others, per condition")
    parser.add_argument("--episodes-csv", type=Path, nargs="+", required=True)
    parser.add_argument("--policy", required=True)
    parser.add_argument("--against", nargs="+", required=True)
    args = parser.parse_args(argv)
    out = pairs(args.episodes_csv, args.policy, args.against)
    print("| condition | seeds | policy | against | policy success | against success | "
          "difference | won / lost | McNemar p |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in out:
        ps, qs = r["policy_success"], r["against_success"]
        print(f"| {r['condition']} | {r['seeds']} | {r['policy']} | {r['against']} | "
              f"{ps[0]:.3f} [{ps[1]:.2f}, {ps[2]:.2f}] | {qs[0]:.3f} [{qs[1]:.2f}, {qs[2]:.2f}] "
              f"| {r['difference']:+.3f} | {r['won']} / {r['lost']} | {r['mcnemar_p']:.2g} |")
    return out


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv and argv[0] == "pairs":
        return _pairs_main(argv[1:])
    return run(build_parser().parse_args(argv), argv)


if __name__ == "__main__":
    main()
