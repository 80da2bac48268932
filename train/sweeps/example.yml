# A tiny Ray Tune sweep of train.train (python -m train.sweep --config train/sweeps/example.yml):
# 2 seeds x 2 learning rates drawn log-uniformly = 4 trials of 128 env steps each, one CPU each.
# Keys: see train/sweep.py. A real sweep raises total_timesteps (the YAML's is 1.5M), eval_freq,
# eval_episodes and drops the n_steps/batch_size overrides.
name: example
algo: ppo
hyperparams: null            # train/hyperparams/ppo.yml
metric: last_success_rate    # or last_mean_reward, best_mean_reward
mode: max
num_samples: 2               # the seed grid is repeated twice, each with its own learning rate
sampler_seed: 0
cpus_per_trial: 1
max_concurrent_trials: null  # as many as the CPUs allow
storage_path: runs/sweeps    # --storage-path overrides (a shared file system on a cluster)
fixed:
  total_timesteps: 128       # train.train flags ...
  n_envs: 1
  eval_freq: 128
  eval_episodes: 1
  checkpoint_freq: 100000
  n_steps: 64                # ... and hyperparameters of train/hyperparams/ppo.yml
  batch_size: 32
search:
  seed: {grid: [0, 1]}
  learning_rate: {loguniform: [1.0e-4, 1.0e-3]}
