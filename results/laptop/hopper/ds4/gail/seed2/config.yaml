algo: gail
task: hopper
env_id: Hopper-v5
ds: 4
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
gail:
  policy_hidden:
  - 100
  - 100
  disc_hidden:
  - 100
  - 100
  steps_per_iter: 5000
  iterations: 60
  max_kl: 0.01
  cg_damping: 0.1
  cg_max_steps: 10
  gamma: 0.995
  gae_lambda: 0.97
  critic_lr: 0.001
  n_critic_updates: 5
  critic_batch_size: 1000
  disc_lr: 0.01
  disc_steps: 1
  disc_entropy: 0.001
  expert_subsample: 20
  obs_norm: expert
  checkpoint_every_iters: 1
threads: 1
