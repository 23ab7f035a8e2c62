name: laptop
description: Reacher and Hopper, ds 4 and 25, 3 seeds, on a 2-core laptop with the shipped experts.
deviations:
  - "inputs standardised by the expert data's mean and std (obs_norm: expert; Reacher's goal, constant within each trajectory, scaled by its std over the trajectories: common.episode_constant: data, the rule its committed runs were trained under; the default preset centres it instead, results/notes/episode_constant/report.md) for Ours, its ablations and BC: the paper does not say how inputs are scaled; the study (results/study/study.md) measured that it decides the result; GAIL's own pipeline (Ho & Ermon) standardises by the expert data"
  - "beyond the paper: an averaged policy (moving average of the policy's weights, decay 0.9999 per update) evaluated beside each Ours-family evaluation (return_mean_avg, prr_avg); the figures draw the paper's policy"
  - "Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher)"
  - "leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights Xavier uniform"
  - "PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's"
  - "reward and screening nets 2x256 instead of 2x1000 (to fit a 2-core budget)"
  - "Ours stops at max_interactions (Reacher 20k, Hopper 30k) instead of M = 2000 episodes"
  - "GAIL: 5,000 pairs per TRPO iteration (not 50,000), 60 iterations (300k pairs), critic 5 epochs of batch 1000"
  - "MGAIL: 25 iterations of 2,000 real steps (50k interactions)"
experts_root: experts
tasks: [reacher, hopper]
ds:
  reacher: [4, 25]
  hopper: [4, 25]
seeds: [0, 1, 2]
batch: cell  # one job trains a (task, ds) cell's Ours-family runs together
algos: [ours, ours_nossf, ours_int, bc, gail, mgail]
common:
  eval_every: 2000
  eval_episodes: 5
  eval_seed: 900000
  device: cpu
  flush_denormal: true
  precision: float32
  demos: deterministic
  episode_constant: data
dpig:
  policy_hidden: [100, 100]
  reward_hidden: [256, 256]
  screening_hidden: [256, 256]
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
  max_interactions: 20000
  checkpoint_every: 10000
  policy_avg_decay: 0.9999
  task_overrides:
    hopper: {max_interactions: 30000}
bc:
  policy_hidden: [100, 100]
  leaky_slope: 0.01
  lr: 1.0e-3
  batch_size: 128
  val_fraction: 0.3
  max_epochs: 300
  patience: 20
  eval_every_epochs: 10
  obs_norm: expert
gail:
  policy_hidden: [100, 100]
  disc_hidden: [100, 100]
  steps_per_iter: 5000
  iterations: 60
  max_kl: 0.01
  cg_damping: 0.1
  cg_max_steps: 10
  gamma: 0.995
  gae_lambda: 0.97
  critic_lr: 1.0e-3
  n_critic_updates: 5
  critic_batch_size: 1000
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
  steps_per_iter: 2000
  iterations: 25
  model_updates: 200
  disc_updates: 20
  policy_updates: 200
  disc_entropy: 0.001
  expert_subsample: 1
  obs_norm: expert
  checkpoint_every_iters: 1
