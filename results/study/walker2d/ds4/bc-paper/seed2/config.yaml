algo: bc
task: walker2d
env_id: Walker2d-v5
ds: 4
seed: 2
preset: study
experts_root: experts
deviations:
- Gymnasium -v5 tasks instead of Gym -v1
- leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights
  Xavier uniform
- PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's,
  unless a variant says rmsprop_tf
- reward and screening nets 2x256 instead of 2x1000, unless a variant says wide
- 'Ours stops at max_interactions (100k; phase 2: 500k, or 200k at 2x1000) instead
  of M = 2000 episodes'
eval_every: 5000
eval_episodes: 10
eval_seed: 900000
device: cpu
flush_denormal: true
demos: deterministic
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
  obs_norm: none
threads: 1
