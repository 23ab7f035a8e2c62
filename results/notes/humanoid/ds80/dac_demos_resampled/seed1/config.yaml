algo: dac
task: humanoid
env_id: Humanoid-v5
ds: 80
seed: 1
preset: six_tasks
experts_root: experts
deviations:
- Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher, Ant,
  Humanoid)
- 'inputs standardised by the expert data''s mean and std (obs_norm: expert; a coordinate
  that is constant in the expert data, as the contact forces Ant''s expert never makes,
  is centred and not scaled) for Ours, its ablations and BC: the paper does not say
  how inputs are scaled; the study (results/study/study.md) measured that it decides
  the result; GAIL''s own pipeline (Ho & Ermon) standardises by the expert data'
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
demos: deterministic
dac:
  policy_hidden:
  - 400
  - 300
  disc_hidden:
  - 100
  - 100
  actor_lr: 0.001
  actor_lr_halving: 100000
  actor_delay: 1000
  critic_lr: 0.001
  disc_lr: 0.001
  grad_penalty: 10.0
  batch_size: 100
  buffer_size: 1000000
  learning_starts: 1000
  updates_per_step: 1
  exploration_noise: 0.1
  gamma: 0.99
  tau: 0.005
  policy_delay: 2
  target_noise: 0.2
  target_noise_clip: 0.5
  expert_subsample: 20
  obs_norm: none
  max_interactions: 500000
  checkpoint_every: 20000
threads: 1
