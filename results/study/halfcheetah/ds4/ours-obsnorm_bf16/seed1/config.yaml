algo: ours
task: halfcheetah
env_id: HalfCheetah-v5
ds: 4
seed: 1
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
precision: bfloat16
demos: deterministic
dpig:
  policy_hidden:
  - 100
  - 100
  reward_hidden:
  - 256
  - 256
  screening_hidden:
  - 256
  - 256
  leaky_slope: 0.01
  optimizer: rmsprop
  lr: 0.0001
  rms_decay: 0.99
  rms_eps: 1.0e-10
  batch_size: 64
  buffer_size: 500000
  ssf_eps: 0.01
  action_noise: 0.0
  obs_norm: expert
  reward_grad_penalty: 0.0
  episodes: 2000
  max_interactions: 100000
  checkpoint_every: 10000
threads: 1
batch:
  size: 3
  members:
  - ours seed0
  - ours seed1
  - ours seed2
