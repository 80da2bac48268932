# Residual PPO with authority and the controller's information (agents.residual):
#   action = clip(controller + (0.5 steering, 1.0 wheels) x network, -1, 1): the network can
#   steer up to +-22.5 deg beyond the controller and set the wheel speeds anywhere from the
#   nominal 12 rpm to full speed (the controller drives at full speed);
#   observation = env observation + the controller's action and integrator states + the
#   previous 4 control steps' slip and velocity estimates.
# Trained on every feasible condition up to 30 deg (the "randomized" condition with its slope range
# widened from 5-20 to 5-30 deg, the range of "hard"); gamma 0.995 so that the goal (about 250
# steps away) weighs in from the start. Evaluated during training on a
# fixed set of "hard" episodes (seeds from --eval-seed, not the reported seeds).
RoverSlopeTraverse-v1:
  n_timesteps: 500000
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.995}
  env_kwargs:  # "randomized" with the slope range of "hard": every feasible condition to 30 deg
    condition: randomized
    slope_deg_range: [5.0, 30.0]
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
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -1.0
