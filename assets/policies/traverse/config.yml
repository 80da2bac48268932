flags:
  algo: ppo
  env_id: RoverTraverse-v1
  seed: 1
  total_timesteps: null
  n_envs: null
  vec_env: sb3
  native_processes: 1
  out: runs
  run_name: traverse_residual_s1
  hyperparams: train/hyperparams/ppo_residual_traverse.yml
  eval_freq: 100000
  eval_episodes: 10
  eval_seed: 10000
  checkpoint_freq: 100000
  resume: null
  progress_bar: false
  device: cpu
  torch_threads: 1
hyperparams:
  n_timesteps: 1500000
  policy: MlpPolicy
  n_envs: 2
  normalize:
    norm_obs: true
    norm_reward: true
    gamma: 0.99
  env_kwargs:
    condition: traverse-hard
  eval_env_kwargs:
    condition: traverse-hard
  env_wrapper:
    agents.residual.ResidualActionWrapper:
      base: path_planner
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
  total_timesteps: 1500000
  n_envs: 2
command: python -m train.train --env-id RoverTraverse-v1 --hyperparams train/hyperparams/ppo_residual_traverse.yml
  --seed 1 --eval-freq 100000 --eval-episodes 10 --checkpoint-freq 100000 --run-name
  traverse_residual_s1 --out runs --no-progress-bar
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.2.2
  numpy: 2.4.6
