"""A Ray Tune sweep of ``train.train`` runs over seeds and hyperparameters, from a YAML file.

    python -m train.sweep --config train/sweeps/example.yml                 # a local Ray
    python -m train.sweep --config FILE --address HEAD_IP:6379 --storage-path /shared/sweeps

Each trial is one SB3 run (``train.train.main`` called in-process in a Ray worker, one trial
per ``cpus_per_trial`` CPUs) written to its own folder ``<trial dir>/run/`` (the usual run
folder: config.yml, model.zip, evaluations.npz, ...). A trial reports, from its run's
``evaluations.npz``: ``last_mean_reward`` and ``last_success_rate`` (the last evaluation),
``best_mean_reward`` (the best one), ``num_timesteps``. All trials' results and configs go
into one table (Tune's ``ResultGrid.get_dataframe()``) written as CSV, and the best trial's
config by the config's ``metric`` is printed.

The config file (see ``train/sweeps/example.yml``)::

    name: example                 # experiment folder under the storage path
    algo: ppo                     # train.train --algo
    hyperparams: null             # base YAML (default train/hyperparams/<algo>.yml)
    metric: last_success_rate     # one of the reported metrics above
    mode: max                     # max or min
    num_samples: 1                # repeats of the grid; draws of the sampled entries
    sampler_seed: 0               # seed of Tune's draws of the sampled entries
    cpus_per_trial: 1
    max_concurrent_trials: null   # default: as many as the CPUs allow
    storage_path: runs/sweeps     # default of --storage-path
    fixed: {total_timesteps: 128, n_steps: 64, ...}
    search:
      seed: {grid: [0, 1]}
      learning_rate: {loguniform: [1.0e-4, 1.0e-3]}

In ``fixed`` and ``search`` a key that is a ``train.train`` flag (a ``TrainConfig`` field:
``seed``, ``total_timesteps``, ``n_envs``, ``eval_freq`` ...) is passed as that flag; any other
key replaces that hyperparameter of the base YAML's entry (``learning_rate``, ``n_steps``,
``policy_kwargs`` ...), and each trial writes its merged hyperparameters to
``<trial dir>/hyperparams.yml``. A ``search`` entry is one of ``{grid: [values]}`` (every value,
crossed with the other grids), ``{choice: [values]}``, ``{uniform: [low, high]}``,
``{loguniform: [low, high]}``, ``{randint: [low, high]}`` (high excluded).

Why Tune: the same file runs on one machine or on a cluster (``--address``); with
``--storage-path`` on a file system every node mounts, the run folders and Tune's experiment
state land in one place (and an interrupted sweep can be looked at or restored from there).
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from rover_env.cli import command_prog, int_at_least

from . import common
from . import train as train_mod
from .scaleout import ray_backend

log = logging.getLogger(__name__)

#: The metrics each trial reports.
METRICS = ("last_mean_reward", "last_success_rate", "best_mean_reward", "num_timesteps")
#: The sampling specs of a ``search`` entry and the number of arguments each takes.
SEARCH_SPECS = {"grid": None, "choice": None, "uniform": 2, "loguniform": 2, "randint": 2}
CONFIG_KEYS = ("name", "algo", "env_id", "hyperparams", "metric", "mode", "num_samples",
               "sampler_seed", "cpus_per_trial", "max_concurrent_trials", "storage_path",
               "fixed", "search")
DEFAULT_STORAGE_PATH = "runs/sweeps"
#: train.train flags a sweep sets itself (per trial) and so may not be given.
_OWN_FLAGS = ("out", "run_name", "hyperparams", "resume", "progress_bar", "algo", "env_id")
_FLAG_NAMES = {f.name for f in dataclasses.fields(train_mod.TrainConfig)}


@dataclasses.dataclass
class SweepConfig:
    """A validated sweep config file (see the module docstring)."""

    name: str
    algo: str = "ppo"
    env_id: str = train_mod.DEFAULT_ENV_ID
    hyperparams: str | None = None
    metric: str = "last_success_rate"
    mode: str = "max"
    num_samples: int = 1
    sampler_seed: int = 0
    cpus_per_trial: float = 1
    max_concurrent_trials: int | None = None
    storage_path: str = DEFAULT_STORAGE_PATH
    fixed: dict[str, Any] = dataclasses.field(default_factory=dict)
    search: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)


def _positive_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 1


def load_config(path: Path) -> SweepConfig:
    """Read and check a sweep config; ValueError naming the file, the key and the value."""
    raw = yaml.safe_load(Path(path).read_text())
    if not isinstance(raw, dict):
        raise ValueError(f"{path}: must be a mapping of {CONFIG_KEYS}")
    unknown = sorted(set(raw) - set(CONFIG_KEYS))
    if unknown:
        raise ValueError(f"{path}: unknown keys {unknown} (known: {list(CONFIG_KEYS)})")
    if not isinstance(raw.get("name"), str) or not raw["name"] or "/" in raw["name"]:
        raise ValueError(f"{path}: name={raw.get('name')!r} is invalid: must be a folder name")
    raw = {k: v for k, v in raw.items() if v is not None or k in ("hyperparams",
                                                                   "max_concurrent_trials")}
    cfg = SweepConfig(**raw)

    def bad(key: str, must: str):
        return ValueError(f"{path}: {key}={getattr(cfg, key)!r} is invalid: must be {must}")

    if cfg.algo not in ("ppo", "sac"):
        raise bad("algo", "'ppo' or 'sac'")
    if cfg.metric not in METRICS:
        raise bad("metric", f"one of {list(METRICS)}")
    if cfg.mode not in ("max", "min"):
        raise bad("mode", "'max' or 'min'")
    if not _positive_int(cfg.num_samples):
        raise bad("num_samples", "an integer >= 1")
    if isinstance(cfg.sampler_seed, bool) or not isinstance(cfg.sampler_seed, int) \
            or cfg.sampler_seed < 0:
        raise bad("sampler_seed", "an integer >= 0")
    if isinstance(cfg.cpus_per_trial, bool) or not isinstance(cfg.cpus_per_trial, (int, float)) \
            or not cfg.cpus_per_trial > 0:
        raise bad("cpus_per_trial", "a number > 0")
    if cfg.max_concurrent_trials is not None and not _positive_int(cfg.max_concurrent_trials):
        raise bad("max_concurrent_trials", "null or an integer >= 1")
    if cfg.hyperparams is not None:
        if not Path(cfg.hyperparams).is_file():
            raise bad("hyperparams", "null or an existing YAML file")
        cfg.hyperparams = str(Path(cfg.hyperparams).resolve())
    for section in ("fixed", "search"):
        table = getattr(cfg, section)
        if not isinstance(table, dict):
            raise bad(section, "a mapping")
        own = sorted(set(table) & set(_OWN_FLAGS))
        if own:
            raise ValueError(f"{path}: {section} may not set {own}: the sweep sets them itself "
                             "(algo, env_id and hyperparams are top-level keys)")
    both = sorted(set(cfg.fixed) & set(cfg.search))
    if both:
        raise ValueError(f"{path}: {both} are both in fixed and in search")
    for key, spec in cfg.search.items():
        if not (isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in SEARCH_SPECS):
            raise ValueError(f"{path}: search.{key}={spec!r} is invalid: must be one of "
                             + ", ".join(f"{{{k}: [...]}}" for k in SEARCH_SPECS))
        (kind, args), = spec.items()
        n_args = SEARCH_SPECS[kind]
        if not isinstance(args, list) or not args or (n_args is not None and len(args) != n_args):
            need = f"a list of {n_args} values" if n_args else "a non-empty list"
            raise ValueError(f"{path}: search.{key}.{kind}={args!r} is invalid: must be {need}")
        if n_args and not (all(isinstance(a, (int, float)) and not isinstance(a, bool)
                               for a in args) and args[0] < args[1]):
            raise ValueError(f"{path}: search.{key}.{kind}={args!r} is invalid: must be "
                             "[low, high] numbers with low < high")
        if kind == "loguniform" and args[0] <= 0:
            raise ValueError(f"{path}: search.{key}.loguniform={args!r} is invalid: low must "
                             "be > 0")
    # hyperparameter names: a typo would otherwise fail every trial, in the algorithm's init
    known = hyperparameter_names(cfg.algo)
    for section in ("fixed", "search"):
        _, hyper = split_flags(getattr(cfg, section))
        wrong = sorted(set(hyper) - known)
        if wrong:
            raise ValueError(f"{path}: {section} has {wrong}, neither train.train flags "
                             f"({sorted(_FLAG_NAMES - set(_OWN_FLAGS))}) nor hyperparameters "
                             f"of {cfg.algo} ({sorted(known)})")
    # the flags every trial shares are checked by train.train's own parser, before Ray starts
    flags, _ = split_flags(cfg.fixed)
    base = cfg.hyperparams or str(common.default_hyperparams_path(cfg.algo))
    common.load_hyperparams(cfg.algo, cfg.env_id, base)  # ValueError naming the file
    try:
        train_mod.parse_args(trial_argv(cfg, flags, Path("check"), base))
    except SystemExit as exc:
        raise ValueError(f"{path}: fixed={cfg.fixed!r}: train.train rejected these flags "
                         "(its error is above)") from exc
    return cfg


def hyperparameter_names(algo: str) -> set[str]:
    """What a hyperparameters entry may set for ``algo``: train.train's own keys (policy,
    n_envs, normalize, env_kwargs ...) and the SB3 algorithm's keyword arguments."""
    import inspect

    cls = common.algo_class(algo)
    own = set(inspect.signature(cls.__init__).parameters) - {"self", "env", "seed", "device",
                                                              "tensorboard_log", "verbose",
                                                              "_init_setup_model"}
    return own | set(common.SPECIAL_KEYS)


def param_space(cfg: SweepConfig) -> dict[str, Any]:
    """Tune's param_space: each ``search`` entry as its Tune sampler or grid."""
    from ray import tune

    makers = {"grid": tune.grid_search, "choice": tune.choice,
              "uniform": lambda a: tune.uniform(*a), "loguniform": lambda a: tune.loguniform(*a),
              "randint": lambda a: tune.randint(*a)}
    return {key: makers[kind](args) for key, spec in cfg.search.items()
            for kind, args in spec.items()}


def split_flags(values: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """(train.train flags, hyperparameters of the YAML entry) of a mapping of both."""
    flags = {k: v for k, v in values.items() if k in _FLAG_NAMES}
    return flags, {k: v for k, v in values.items() if k not in _FLAG_NAMES}


def trial_argv(cfg: SweepConfig, flags: dict[str, Any], out: Path, hyperparams: str) -> list[str]:
    """train.train's command line of one trial: its run folder is ``out/run``."""
    argv = ["--algo", cfg.algo, "--env-id", cfg.env_id, "--out", str(out), "--run-name", "run",
            "--hyperparams", hyperparams, "--no-progress-bar"]
    for key, value in flags.items():
        flag = f"--{key.replace('_', '-')}"
        if isinstance(value, bool):
            argv.append(flag if value else f"--no-{key.replace('_', '-')}")
        else:
            argv += [flag, str(value)]
    return argv


def run_metrics(run_dir: Path) -> dict[str, float]:
    """The metrics of a finished run from its ``evaluations.npz`` (NaN without an evaluation:
    a budget under ``eval_freq``)."""
    out = dict.fromkeys(METRICS, math.nan)
    path = run_dir / "evaluations.npz"
    if path.is_file():
        with np.load(path) as ev:
            if ev["timesteps"].size:
                means = ev["results"].mean(axis=1)
                out["last_mean_reward"] = float(means[-1])
                out["best_mean_reward"] = float(means.max())
                out["num_timesteps"] = float(ev["timesteps"][-1])
                if "successes" in ev.files and ev["successes"].size:
                    out["last_success_rate"] = float(np.mean(ev["successes"][-1]))
    summary = run_dir / "train_summary.json"
    if summary.is_file():
        import json

        out["num_timesteps"] = float(json.loads(summary.read_text())["num_timesteps"])
    return out


def trainable(config: dict[str, Any], sweep: SweepConfig) -> None:
    """One trial: ``train.train`` with the sweep's fixed values and the trial's ``config``, in
    the trial's folder; reports (and returns) the run's metrics."""
    from ray import tune

    context = tune.get_context()
    # the trial's folder under the storage path (Tune's get_trial_dir() is a staging folder on
    # the driver's node); Tune writes its params.json and result.json there too
    trial_dir = (Path(sweep.storage_path) / context.get_experiment_name()
                 / Path(context.get_trial_dir()).name)
    trial_dir.mkdir(parents=True, exist_ok=True)
    flags, hyper = split_flags({**sweep.fixed, **config})
    hp = common.load_hyperparams(sweep.algo, sweep.env_id, sweep.hyperparams)
    hp.update(hyper)
    hp_path = trial_dir / "hyperparams.yml"
    hp_path.write_text(yaml.safe_dump({sweep.env_id: hp}, sort_keys=False))
    run_dir = train_mod.main(trial_argv(sweep, flags, trial_dir, str(hp_path)))
    tune.report({**run_metrics(run_dir), "run_dir": str(run_dir)})


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog=command_prog("train.sweep"),
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", type=Path, required=True, help="the sweep's YAML file")
    parser.add_argument("--address", default=None,
                        help="Ray cluster to join (e.g. HEAD_IP:6379, as printed by `ray start "
                             "--head`); default: start a local Ray with this machine's cores")
    parser.add_argument("--storage-path", default=None,
                        help="folder of the experiment <storage path>/<name>/ (for a cluster on "
                             "a file system every node mounts); default: the config's "
                             f"storage_path, else {DEFAULT_STORAGE_PATH}")
    parser.add_argument("--out", type=Path, default=None,
                        help="CSV of the results (default: <storage path>/<name>/results.csv)")
    parser.add_argument("--num-samples", type=int_at_least(1), default=None,
                        help="override the config's num_samples")
    return parser


def main(argv=None) -> dict[str, Any]:
    """Run the sweep; returns {"best_config", "best_metrics", "csv", "dataframe"}."""
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.config.is_file():
        parser.error(f"argument --config: {str(args.config)!r} is not a file")
    if args.address is not None and not args.address.strip():
        parser.error("argument --address: must not be empty")
    if not ray_backend.ray_available():
        parser.error("Ray is not installed: python -m train.sweep needs the ray extra "
                     f"({ray_backend.INSTALL_HINT})")
    try:
        cfg = load_config(args.config)
    except ValueError as exc:
        parser.error(f"argument --config: {exc}")
    if args.num_samples is not None:
        cfg.num_samples = args.num_samples
    storage = args.storage_path or cfg.storage_path
    if not storage.strip():
        parser.error("argument --storage-path: must not be empty")
    if "://" in storage:
        parser.error(f"argument --storage-path: {storage!r} is a URI: must be a folder (on a "
                     "file system every node mounts, for a cluster), where the trials write "
                     "their run folders")
    cfg.storage_path = storage = str(Path(storage).expanduser().resolve())  # Tune: absolute

    from ray import tune
    from ray.tune.search.basic_variant import BasicVariantGenerator

    started = ray_backend.init(args.address)
    try:
        tuner = tune.Tuner(
            tune.with_resources(tune.with_parameters(trainable, sweep=cfg),
                                {"cpu": cfg.cpus_per_trial}),
            param_space=param_space(cfg),
            tune_config=tune.TuneConfig(
                metric=cfg.metric, mode=cfg.mode, num_samples=cfg.num_samples,
                max_concurrent_trials=cfg.max_concurrent_trials,
                search_alg=BasicVariantGenerator(random_state=cfg.sampler_seed)),
            run_config=tune.RunConfig(name=cfg.name, storage_path=storage, verbose=1),
        )
        results = tuner.fit()
    finally:
        if started:
            import ray

            ray.shutdown()
    frame = results.get_dataframe()
    csv_path = args.out if args.out is not None else Path(storage) / cfg.name / "results.csv"
    csv_path.parent.mkdir(parents=True, exist_ok=True)
    frame.to_csv(csv_path, index=False)
    print(f"{len(frame)} trials: results in {csv_path}")
    if results.errors:
        for err in results.errors:
            print(f"trial failed: {err}", file=sys.stderr)
        raise SystemExit(f"{len(results.errors)} of {len(results)} trials failed "
                         f"(see {csv_path} and the trial folders under {storage}/{cfg.name})")
    try:
        best = results.get_best_result(metric=cfg.metric, mode=cfg.mode)
    except RuntimeError:
        raise SystemExit(f"no trial reported a finite {cfg.metric} (did any run reach an "
                         f"evaluation? eval_freq <= total_timesteps): see {csv_path}") from None
    best_metrics = {k: best.metrics.get(k) for k in (*METRICS, "run_dir")}
    print(f"best config by {cfg.metric} ({cfg.mode}): {best.config}")
    print(f"its metrics: {best_metrics}")
    return {"best_config": best.config, "best_metrics": best_metrics, "csv": csv_path,
            "dataframe": frame}


if __name__ == "__main__":
    main()
