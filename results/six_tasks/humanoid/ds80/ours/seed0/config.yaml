algo: ours
task: humanoid
env_id: Humanoid-v5
ds: 80
seed: 0
preset: six_tasks
experts_root: experts
deviations:
- Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher, Ant,
  Humanoid)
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
- leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights
  Xavier uniform
- PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's
- reward and screening nets 2x256 instead of 2x1000 (to fit a CPU budget)
- Ours trains for the paper's M = 2000 episodes (Humanoid 10000), capped at 2M interactions,
  on every task but HalfCheetah, and so does Ours\SSF on Ant and Humanoid; HalfCheetah's
  Ours and Ours\SSF stop at 200k interactions, Ours\SSF elsewhere and Ours\int everywhere
  at 300k (Reacher 20k), before M episodes; runs still at an older, shorter budget
  are listed in `The grid's runs` below
- 'GAIL: 5,000 pairs per TRPO iteration (not 50,000), 200 iterations (1M pairs), critic
  5 epochs of batch 1000'
- 'MGAIL: 25 iterations of 2,000 real steps (50k interactions)'
- 'DAC is not in the paper: Discriminator-Actor-Critic (Kostrikov et al. 2019) on
  SB3''s TD3 (docs/dac.md), 500k interactions (Reacher 100k)'
- 'DAC on Humanoid stopped before its 500k interactions, at 80k to 190k (`stopped`
  below; docs/dac.md): Humanoid''s tables, claims and Figure 1 panel have no DAC'
eval_every: 5000
eval_episodes: 10
eval_seed: 900000
device: cpu
flush_denormal: true
precision: float32
demos: deterministic
episode_constant: centre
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
  episodes: 10000
  max_interactions: 2000000
  checkpoint_every: 10000
  policy_avg_decay: 0.9999
threads: 1
demos_sha256: 902f9fd1819c7a55a44226f5be6ac81da4cb2fe9385e9acbb826eece9c48797e
machines:
- AMD EPYC, AVX2
batch:
  size: 1
  members:
  - ours seed0
