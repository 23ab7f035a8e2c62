algo: dac
task: hopper
env_id: Hopper-v5
ds: 25
seed: 2
preset: dac
experts_root: experts
deviations:
- Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher)
- 'DAC is not in the paper: Discriminator-Actor-Critic (Kostrikov et al. 2019) on
  SB3''s TD3, settings of the DAC paper and its authors'' code (docs/dac.md)'
- 'evaluation: 10 deterministic episodes every 10k interactions (laptop: 5 every 2k;
  the first 5 seeds are the same)'
eval_every: 10000
eval_episodes: 10
eval_seed: 900000
device: cpu
flush_denormal: true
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
