name: paper
description: The paper's full grid with its settings (Appendix B; NOTES.md for GAIL). For a cluster or a GPU.
deviations:
  - "inputs standardised by the expert data's mean and std (obs_norm: expert; a coordinate that is constant in the expert data, as the contact forces Ant's expert never makes, is centred and not scaled, and so is one constant within each trajectory, as Reacher's goal: common.episode_constant: centre, chosen by results/notes/episode_constant/report.md) for Ours, its ablations and BC: the paper does not say how inputs are scaled; the study (results/study/study.md) measured that it decides the result; GAIL's own pipeline (Ho & Ermon) standardises by the expert data"
  - "beyond the paper: an averaged policy (moving average of the policy's weights, decay 0.9999 per update) evaluated beside each Ours-family evaluation (return_mean_avg, prr_avg); the figures draw the paper's policy"
  - "Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher, Ant, Humanoid)"
  - "leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights Xavier uniform"
  - "PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's"
experts_root: experts
tasks: [reacher, halfcheetah, hopper, walker2d, ant, humanoid]
ds:
  reacher: [4, 11, 18, 25]
  halfcheetah: [4, 11, 18, 25]
  hopper: [4, 11, 18, 25]
  walker2d: [4, 11, 18, 25]
  ant: [4, 11, 18, 25]
  humanoid: [80, 160, 240]
seeds: [0, 1, 2]
batch: cell  # one job trains a (task, ds) cell's Ours-family runs together
algos: [ours, ours_nossf, ours_int, bc, gail, mgail]
common:
  eval_every: 5000
  eval_episodes: 10
  eval_seed: 900000
  device: cpu
  flush_denormal: true
  precision: float32
  demos: deterministic
  episode_constant: centre  # results/notes/episode_constant/report.md
dpig:
  policy_hidden: [100, 100]
  reward_hidden: [1000, 1000]
  screening_hidden: [1000, 1000]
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
  max_interactions: null
  checkpoint_every: 50000
  policy_avg_decay: 0.9999
bc:
  policy_hidden: [100, 100]
  leaky_slope: 0.01
  lr: 1.0e-3
  batch_size: 128
  val_fraction: 0.3
  max_epochs: 1000
  patience: 20
  eval_every_epochs: 10
  obs_norm: expert
gail:
  policy_hidden: [100, 100]
  disc_hidden: [100, 100]
  steps_per_iter: 50000
  iterations: 500
  max_kl: 0.01
  cg_damping: 0.1
  cg_max_steps: 10
  gamma: 0.995
  gae_lambda: 0.97
  critic_lr: 1.0e-3
  n_critic_updates: 5
  critic_batch_size: 5000
  disc_lr: 0.01
  disc_steps: 1
  disc_entropy: 0.001
  expert_subsample: 20
  obs_norm: expert
  checkpoint_every_iters: 1
  task_overrides:
    reacher: {iterations: 200, expert_subsample: 1}
    humanoid: {iterations: 1500}
mgail:
  # Our settings (MGAIL's public code is TensorFlow with its own model architecture): horizon 10 as
  # MGAIL, Adam for all three nets, the GAIL reward -log(1 - D) as the differentiable cost.
  policy_hidden: [100, 100]
  model_hidden: [256, 256]
  disc_hidden: [100, 100]
  policy_lr: 1.0e-4
  model_lr: 1.0e-3
  disc_lr: 1.0e-3
  init_log_std: -1.0
  horizon: 10
  gamma: 0.99
  batch_size: 64
  buffer_size: 500000
  steps_per_iter: 5000
  iterations: 200
  model_updates: 500
  disc_updates: 50
  policy_updates: 500
  disc_entropy: 0.001
  expert_subsample: 1
  obs_norm: expert
  checkpoint_every_iters: 1
