# Residual PPO: the action is a correction on the classical controller's action
# (agents.residual). RL-Zoo style: one entry per env id; env_kwargs go to gym.make.
RoverSlopeTraverse-v1:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 4
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.99}
  env_kwargs:  # the benchmark's "randomized" condition (the training distribution)
    condition: randomized
  env_wrapper:
    agents.residual.ResidualActionWrapper: {base: closed_loop, scale: 0.3}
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
