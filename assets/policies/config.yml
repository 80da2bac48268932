flags:
  algo: ppo
  env_id: RoverSlopeTraverse-v1
  seed: 1
  total_timesteps: 2000000
  n_envs: 2
  out: runs
  run_name: ppo_residual_v5_s1
  hyperparams: train/hyperparams/ppo_residual_v5.yml
  eval_freq: 50000
  eval_episodes: 20
  eval_seed: 10000
  checkpoint_freq: 100000
  resume: null
  progress_bar: false
  device: cpu
  torch_threads: 1
hyperparams:
  n_timesteps: 2000000
  policy: MlpPolicy
  n_envs: 2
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
  env_kwargs_per_env:
  - {}
  - traction_margin_range:
    - 2.0
    - 2.5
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
  total_timesteps: 2000000
  n_envs: 2
command: python -m train.train --algo ppo --hyperparams train/hyperparams/ppo_residual_v5.yml
  --seed 1 --total-timesteps 2000000 --n-envs 2 --eval-freq 50000 --eval-episodes
  20 --checkpoint-freq 100000 --out runs --run-name ppo_residual_v5_s1 --no-progress-bar
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.2.2
  numpy: 2.4.6
