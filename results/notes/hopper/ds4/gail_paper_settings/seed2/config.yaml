algo: gail
task: hopper
env_id: Hopper-v5
ds: 4
seed: 2
preset: paper
experts_root: experts
deviations:
- 'inputs standardised by the expert data''s mean and std (obs_norm: expert; a coordinate
  that is constant in the expert data, as the contact forces Ant''s expert never makes,
  is centred and not scaled, and so is one constant within each trajectory, as Reacher''s
  goal: common.episode_constant: centre, chosen by results/notes/episode_constant/report.md)
  for Ours, its ablations and BC: the paper does not say how inputs are scaled; the
  study (results/study/study.md) measured that it decides the result; GAIL''s own
  pipeline (Ho & Ermon) standardises by the expert data'
- 'beyond the paper: an averaged policy (moving average of the policy''s weights,
  decay 0.9999 per update) evaluated beside each Ours-family evaluation (return_mean_avg,
  prr_avg); the figures draw the paper''s policy'
- Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher, Ant,
  Humanoid)
- leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights
  Xavier uniform
- PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's
eval_every: 5000
eval_episodes: 10
eval_seed: 900000
device: cpu
flush_denormal: true
precision: float32
demos: deterministic
episode_constant: centre
gail:
  policy_hidden:
  - 100
  - 100
  disc_hidden:
  - 100
  - 100
  steps_per_iter: 50000
  iterations: 500
  max_kl: 0.01
  cg_damping: 0.1
  cg_max_steps: 10
  gamma: 0.995
  gae_lambda: 0.97
  critic_lr: 0.001
  n_critic_updates: 5
  critic_batch_size: 5000
  disc_lr: 0.01
  disc_steps: 1
  disc_entropy: 0.001
  expert_subsample: 20
  obs_norm: expert
  checkpoint_every_iters: 1
threads: 1
demos_sha256: be24796f5ed366eb8d4dda7372d4ac6607296b927d8f78f93a1f724c2adb1c2a
machines:
- AMD EPYC, AVX2
