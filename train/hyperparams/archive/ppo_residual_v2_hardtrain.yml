# Diagnostic twin of archive/ppo_residual_v2.yml trained on the "hard" condition itself (slopes
# 5-30 deg, traction margin 2.0-2.5) instead of "randomized": does the training distribution
# limit the residual's gain on hard? (Issue 10 asks for training on randomized; this run only
# answers that question and is not a candidate for shipping.) Training episodes come from the
# training seed stream, evaluation during training from --eval-seed, the report from 0..199.
RoverSlopeTraverse-v1:
  n_timesteps: 400000
  policy: MlpPolicy
  n_envs: 1
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.99}
  env_kwargs:  # the benchmark's "hard" condition
    condition: hard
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
