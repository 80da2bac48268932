# Residual PPO on the traverse (agents.residual with the path_planner base):
#   action = clip(path follower + (0.5 steering, 1.0 wheels) x network, -1, 1): the path
#   follower steers the slip-compensating controller along the A* path of the privileged map;
#   the network can steer up to +-22.5 deg beyond it and set the wheel speeds anywhere from the
#   nominal 12 rpm to full speed;
#   observation = env observation (proprioception, goal, the 9 x 9 height scan) + the
#   follower's action and integrator states + the previous 4 control steps' slip and velocity
#   estimates.
# Trained on the traverse-hard condition itself (the seeds of training are the run's, never
# the reported ones); evaluated during training on a fixed set of traverse-hard episodes
# (seeds from --eval-seed).
RoverTraverse-v1:
  n_timesteps: 1500000
  policy: MlpPolicy
  n_envs: 2
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.99}
  env_kwargs:
    condition: traverse-hard
  eval_env_kwargs:
    condition: traverse-hard
  env_wrapper:
    agents.residual.ResidualActionWrapper:
      base: path_planner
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
