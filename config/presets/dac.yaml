name: dac
description: >-
  DAC (Kostrikov et al., ICLR 2019), beyond the paper, on the laptop grid's experts and datasets:
  Hopper (to 500k interactions) and Reacher (to 100k), ds 4 and 25, 3 seeds, evaluated every 10k.
  Compare with the laptop preset's GAIL and Ours (same experts, datasets, evaluation seeds).
deviations:
  - "Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher)"
  - "DAC is not in the paper: Discriminator-Actor-Critic (Kostrikov et al. 2019) on SB3's TD3, settings of the DAC paper and its authors' code (docs/dac.md)"
  - "evaluation: 10 deterministic episodes every 10k interactions (laptop: 5 every 2k; the first 5 seeds are the same)"
experts_root: experts
tasks: [reacher, hopper]
ds:
  reacher: [4, 25]
  hopper: [4, 25]
seeds: [0, 1, 2]
algos: [dac]
compare_with: {preset: laptop, algos: [ours, gail, bc]}  # the same experts, datasets and evaluation seeds
common:
  eval_every: 10000
  eval_episodes: 10
  eval_seed: 900000
  device: cpu
  flush_denormal: true
  precision: float32
  demos: deterministic
  episode_constant: data
dac:
  # Sources: [paper] Kostrikov et al. 2019; [code] the authors' public code (google-research, dac/:
  # lfd_training_worker.py, ddpg_td3.py, common.py, gail.py, utils.py); [ours] our choice where neither says.
  policy_hidden: [400, 300]    # [code] common.py: actor and critics 400-300 ReLU (TD3's, Fujimoto et al.)
  disc_hidden: [100, 100]      # [paper] a small tanh MLP (our reading: 2x100, as GAIL's); [code] uses 2x256 tanh
  actor_lr: 1.0e-3             # [code] flag actor_lr, Adam
  actor_lr_halving: 100000     # [code] actor lr * 0.5^(steps // 100k) ("decay helps to make the model more stable")
  actor_delay: 1000            # [code] policy_updates_delay: actor updates start after 1000 critic updates
  critic_lr: 1.0e-3            # [code] ddpg_td3.py default critic_lr, Adam
  disc_lr: 1.0e-3              # [code] gail.py: tf.train.AdamOptimizer() defaults
  grad_penalty: 10.0           # [paper] and [code] gail.py lambd = 10, target norm 1, at random interpolates
  batch_size: 100              # [code] flag batch_size (TD3 and discriminator batches alike)
  buffer_size: 1000000         # [ours] [code] keeps every transition; 1M holds a 500k run with its absorbing states
  learning_starts: 1000        # [code] 1000 uniform random actions (10k for HalfCheetah and Ant), min_samples_to_start 1000
  updates_per_step: 1          # [code] updates_per_step = 1; one discriminator step per environment step
  exploration_noise: 0.1       # [code] flag exploration_noise (Gaussian, actions clipped to [-1, 1])
  gamma: 0.99                  # [code] ddpg_td3.py default discount
  tau: 0.005                   # [code] ddpg_td3.py default tau
  policy_delay: 2              # [code] policy_update_freq = 2 for TD3
  target_noise: 0.2            # [code] policy_noise
  target_noise_clip: 0.5       # [code] policy_noise_clip
  expert_subsample: 20         # [code] trajectory_size 50: rate 1000 // 50 = 20 (as GAIL's pipeline); Reacher below
  obs_norm: none               # [code] raw observations
  max_interactions: 500000     # the issue: Hopper to 500k
  checkpoint_every: 20000      # [ours]
  task_overrides:
    reacher: {max_interactions: 100000, expert_subsample: 1}  # Reacher: 50 // 50 = 1, not subsampled
