"""Training and evaluation on RoverSlopeTraverse-v1 (imports nothing: each command loads what
it needs).

The commands (``python -m train.<name>``): ``train``, ``evaluate``, ``report``, ``record``,
``export_policy``, ``plot_learning_curves``, ``demo``, ``sweep``, ``reproduce_paper``.
Their library: :mod:`train.common` (hyperparameter files, algorithm classes, VecEnvs, progress
bars) and :mod:`train.stats` (the evaluation's statistics). Scale-out helpers:
:mod:`train.scaleout` (Ray backend, RLlib PPO). One-off studies behind the docs' figures:
:mod:`train.studies` (run from a checkout; the wheel leaves them out). Hyperparameters:
``train/hyperparams/`` (superseded experiments in
``train/hyperparams/archive/``).
"""
