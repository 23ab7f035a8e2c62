name: smoke
description: Every rule of the DAG with tiny budgets and its own tiny experts; for CI.
deviations:
  - "inputs standardised by the expert data's mean and std (obs_norm: expert) for Ours, its ablations and BC: the paper does not say how inputs are scaled; the study (results/study/study.md) measured that it decides the result; GAIL's own pipeline (Ho & Ermon) standardises by the expert data"
  - "beyond the paper: an averaged policy (moving average of the policy's weights, decay 0.9999 per update) evaluated beside each Ours-family evaluation (return_mean_avg, prr_avg); the figures draw the paper's policy"
  - "tiny experts (a few thousand TRPO steps), not experts"
  - "reward and screening nets 2x32, policy 2x16; a few hundred interactions"
  - "DAC (beyond the paper): nets 2x16, 300 interactions"
experts_root: results/smoke/experts
experts:
  settings: {n_steps: 256, batch_size: 64, n_critic_updates: 2, total_timesteps: 2048,
             chunk_timesteps: 1024, net_arch: [16, 16]}
  episodes: 3
tasks: [reacher, hopper]
ds:
  reacher: [4]
  hopper: [4]
seeds: [0]
batch: cell  # one job trains a (task, ds) cell's Ours-family runs together
algos: [ours, ours_nossf, ours_int, bc, gail, mgail, dac]
common:
  eval_every: 100
  eval_episodes: 2
  eval_seed: 900000
  device: cpu
  flush_denormal: true
  precision: float32
  demos: deterministic
  episode_constant: data
dpig:
  policy_hidden: [16, 16]
  reward_hidden: [32, 32]
  screening_hidden: [32, 32]
  leaky_slope: 0.01
  optimizer: rmsprop
  lr: 1.0e-4
  rms_decay: 0.99
  rms_eps: 1.0e-10
  batch_size: 64
  buffer_size: 500000
  ssf_eps: 1.0e-2
  action_noise: 0.0
  obs_norm: expert
  reward_grad_penalty: 0.0
  episodes: paper  # the paper's M on each task (the task registry's, algos/core/tasks.py)
  max_interactions: 300
  checkpoint_every: 100
  policy_avg_decay: 0.9999
bc:
  policy_hidden: [100, 100]
  leaky_slope: 0.01
  lr: 1.0e-3
  batch_size: 128
  val_fraction: 0.3
  max_epochs: 6
  patience: 3
  eval_every_epochs: 2
  obs_norm: expert
gail:
  policy_hidden: [100, 100]
  disc_hidden: [100, 100]
  steps_per_iter: 256
  iterations: 3
  max_kl: 0.01
  cg_damping: 0.1
  cg_max_steps: 10
  gamma: 0.995
  gae_lambda: 0.97
  critic_lr: 1.0e-3
  n_critic_updates: 2
  critic_batch_size: 128
  disc_lr: 0.01
  disc_steps: 1
  disc_entropy: 0.001
  expert_subsample: 20
  obs_norm: expert
  checkpoint_every_iters: 1
  task_overrides:
    reacher: {expert_subsample: 1}
mgail:
  # Our settings (MGAIL's public code is TensorFlow with its own model architecture): horizon 10 as
  # MGAIL, Adam for all three nets, the GAIL reward -log(1 - D) as the differentiable cost.
  policy_hidden: [100, 100]
  model_hidden: [16, 16]
  disc_hidden: [100, 100]
  policy_lr: 1.0e-4
  model_lr: 1.0e-3
  disc_lr: 1.0e-3
  init_log_std: -1.0
  horizon: 3
  gamma: 0.99
  batch_size: 64
  buffer_size: 500000
  steps_per_iter: 100
  iterations: 2
  model_updates: 5
  disc_updates: 2
  policy_updates: 5
  disc_entropy: 0.001
  expert_subsample: 1
  obs_norm: expert
  checkpoint_every_iters: 1
dac:
  # Tiny budgets; the settings and their sources are in config/presets/dac.yaml.
  policy_hidden: [16, 16]
  disc_hidden: [16, 16]
  actor_lr: 1.0e-3
  actor_lr_halving: 100000
  actor_delay: 50
  critic_lr: 1.0e-3
  disc_lr: 1.0e-3
  grad_penalty: 10.0
  batch_size: 32
  buffer_size: 1000000
  learning_starts: 100
  updates_per_step: 1
  exploration_noise: 0.1
  gamma: 0.99
  tau: 0.005
  policy_delay: 2
  target_noise: 0.2
  target_noise_clip: 0.5
  expert_subsample: 20
  obs_norm: none
  max_interactions: 300
  checkpoint_every: 100
  task_overrides:
    reacher: {expert_subsample: 1}
