# Residual PPO with authority and the controller's information (agents.residual):
#   action = clip(controller + (0.5 steering, 1.0 wheels) x network, -1, 1): the network can
#   steer up to +-22.5 deg beyond the controller and set the wheel speeds anywhere from the
#   nominal 12 rpm to full speed (the controller drives at full speed);
#   observation = env observation + the controller's action and integrator states + the
#   previous 4 control steps' slip and velocity estimates.
# v5 = v2 with the marginal band oversampled: two envs, the first on the "randomized" condition,
# the second on the same distribution restricted to traction margins 2.0-2.5 (slopes 5-20 deg
# as in "randomized"; "hard" also has 20-30 deg), so about half the episodes are marginal.
# Trained on the benchmark's "randomized" condition; evaluated during training on a
# fixed set of "hard" episodes (seeds from --eval-seed, not the reported seeds).
RoverSlopeTraverse-v1:
  n_timesteps: 2000000
  policy: MlpPolicy
  n_envs: 2
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.99}
  env_kwargs:  # the benchmark's "randomized" condition (the training distribution)
    condition: randomized
  env_kwargs_per_env:  # env i gets entry i % 2
    - {}
    - {traction_margin_range: [2.0, 2.5]}
  eval_env_kwargs:  # the benchmark's "hard" condition
    condition: hard
  env_wrapper:
    agents.residual.ResidualActionWrapper:
      base: closed_loop
      scale: [0.5, 1.0]
      observe_base: true
      history_steps: 4
  n_steps: 1024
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
