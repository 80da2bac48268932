# PPO from scratch (no base controller) with the slip and velocity history of agents.history:
#   action = the env action (steering angles and wheel speeds, the zero action drives straight
#   at 12 rpm); observation = env observation + the previous 4 control steps' slip and velocity
#   estimates. The from-scratch counterpart of ppo_residual_v2.yml (issue 10).
# Trained on the benchmark's "randomized" condition; evaluated during training on a
# fixed set of "hard" episodes (seeds from --eval-seed, not the reported seeds).
RoverSlopeTraverse-v1:
  n_timesteps: 1500000
  policy: MlpPolicy
  n_envs: 2
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.99}
  env_kwargs:  # the benchmark's "randomized" condition (the training distribution)
    condition: randomized
  eval_env_kwargs:  # the benchmark's "hard" condition
    condition: hard
  env_wrapper:
    agents.history.HistoryObservationWrapper:
      history_steps: 4
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -1.0
