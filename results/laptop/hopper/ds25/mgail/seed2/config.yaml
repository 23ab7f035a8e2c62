algo: mgail
task: hopper
env_id: Hopper-v5
ds: 25
seed: 2
preset: laptop
experts_root: experts
deviations:
- Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher)
- leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights
  Xavier uniform
- PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's
- reward and screening nets 2x256 instead of 2x1000 (to fit a 2-core budget)
- Ours stops at max_interactions (Reacher 20k, Hopper 30k) instead of M = 2000 episodes
- 'GAIL: 5,000 pairs per TRPO iteration (not 50,000), 60 iterations (300k pairs),
  critic 5 epochs of batch 1000'
- 'MGAIL: 25 iterations of 2,000 real steps (50k interactions)'
eval_every: 2000
eval_episodes: 5
eval_seed: 900000
device: cpu
mgail:
  policy_hidden:
  - 100
  - 100
  model_hidden:
  - 256
  - 256
  disc_hidden:
  - 100
  - 100
  policy_lr: 0.0001
  model_lr: 0.001
  disc_lr: 0.001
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
threads: 1
