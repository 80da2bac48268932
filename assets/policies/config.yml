flags:
  algo: ppo
  env_id: RoverSlopeTraverse-v0
  seed: 3
  total_timesteps: 400000
  n_envs: 1
  out: runs
  run_name: ppo_residual_v2_s3
  hyperparams: train/hyperparams/ppo_residual_v2.yml
  eval_freq: 30000
  eval_episodes: 20
  eval_seed: 10000
  checkpoint_freq: 50000
  resume: null
  progress_bar: false
  device: cpu
hyperparams:
  n_timesteps: 400000
  policy: MlpPolicy
  n_envs: 1
  normalize:
    norm_obs: true
    norm_reward: true
    gamma: 0.99
  env_kwargs:
    randomize: true
    sensing: realistic
    traction_margin_range:
    - 2.0
    - .inf
  eval_env_kwargs:
    randomize: true
    sensing: realistic
    slope_deg_range:
    - 5.0
    - 30.0
    traction_margin_range:
    - 2.0
    - 2.5
  env_wrapper:
    agents.residual.ResidualActionWrapper:
      base: closed_loop
      scale:
      - 0.5
      - 1.0
      observe_base: true
      history_steps: 4
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch:
    - 128
    - 128
    log_std_init: -1.0
resolved:
  total_timesteps: 400000
  n_envs: 1
command: python -m train.train --algo ppo --hyperparams train/hyperparams/ppo_residual_v2.yml
  --seed 3 --total-timesteps 400000 --n-envs 1 --eval-freq 30000 --eval-episodes 20
  --checkpoint-freq 50000 --out runs --run-name ppo_residual_v2_s3 --no-progress-bar
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.2.2
  numpy: 2.4.6
