# RL-Zoo-style hyperparameters: one entry per env id; env_kwargs go to gym.make.
RoverSlopeTraverse-v1:
  n_timesteps: 300000
  policy: MlpPolicy
  n_envs: 2
  normalize: {norm_obs: true, norm_reward: false}
  env_kwargs:  # the benchmark's "randomized" condition (the training distribution)
    condition: randomized
  learning_rate: 3.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.01
  train_freq: 1
  gradient_steps: 1
  policy_kwargs:
    net_arch: [128, 128]
