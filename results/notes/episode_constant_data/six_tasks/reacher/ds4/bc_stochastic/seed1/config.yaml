algo: bc_stochastic
task: reacher
env_id: Reacher-v5
ds: 4
seed: 1
preset: six_tasks
experts_root: experts
deviations:
- Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher, Ant,
  Humanoid)
- 'inputs standardised by the expert data''s mean and std (obs_norm: expert) for Ours,
  its ablations and BC: the paper does not say how inputs are scaled; the study (results/study/study.md)
  measured that it decides the result; GAIL''s own pipeline (Ho & Ermon) standardises
  by the expert data'
- 'beyond the paper: an averaged policy (moving average of the policy''s weights,
  decay 0.9999 per update) evaluated beside each Ours-family evaluation (return_mean_avg,
  prr_avg); the figures draw the paper''s policy'
- leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights
  Xavier uniform
- PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's
- reward and screening nets 2x256 instead of 2x1000 (to fit a CPU budget)
- Ours stops at max_interactions (Reacher 20k, HalfCheetah 200k, the others 300k)
  instead of M = 2000 episodes (Humanoid 10000)
- 'GAIL: 5,000 pairs per TRPO iteration (not 50,000), 200 iterations (1M pairs), critic
  5 epochs of batch 1000'
- 'MGAIL: 25 iterations of 2,000 real steps (50k interactions)'
- 'DAC is not in the paper: Discriminator-Actor-Critic (Kostrikov et al. 2019) on
  SB3''s TD3 (docs/dac.md), 500k interactions (Reacher 100k)'
eval_every: 5000
eval_episodes: 10
eval_seed: 900000
device: cpu
flush_denormal: true
precision: float32
demos: stochastic
bc:
  policy_hidden:
  - 100
  - 100
  leaky_slope: 0.01
  lr: 0.001
  batch_size: 128
  val_fraction: 0.3
  max_epochs: 300
  patience: 20
  eval_every_epochs: 10
  obs_norm: expert
threads: 1
