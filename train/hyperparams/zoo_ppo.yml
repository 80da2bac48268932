# PPO for rl-zoo3 (the zoo's ExperimentManager format), the same settings as train/hyperparams/ppo.yml:
#   python -m rl_zoo3.train --algo ppo --env RoverSlopeTraverse-v1 --gym-packages rover_env \
#       -conf train/hyperparams/zoo_ppo.yml -f logs/
# The zoo looks the entry up by the plain env id (it checks the id against Gymnasium's registry
# itself, so "rover_env:RoverSlopeTraverse-v1" is refused: --gym-packages registers the env).
# Without -conf it would use its own hyperparams/ppo.yml, which has no entry for this env.
# Not read by train.train (its ppo.yml also has eval_env_kwargs, which the zoo would pass to PPO).
RoverSlopeTraverse-v1:
  n_timesteps: !!float 1.5e6
  policy: MlpPolicy
  n_envs: 4
  normalize: {norm_obs: true, norm_reward: true}  # the zoo sets VecNormalize's gamma to PPO's
  env_kwargs:  # the benchmark's "randomized" condition (the training distribution)
    condition: randomized
  n_steps: 512
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  max_grad_norm: 0.5
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -1.0
