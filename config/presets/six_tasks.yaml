name: six_tasks
description: >-
  The paper's Figure 1 column for ds = 4 (Humanoid 80) on all six tasks at CPU budgets: Ours, Ours\SSF,
  Ours\int, BC (deterministic and stochastic demonstrations), GAIL, DAC (beyond the paper) and MGAIL
  (Hopper, Figure 2), 3 seeds, with inputs standardised by the expert data.
deviations:
  - "Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher, Ant, Humanoid)"
  - "inputs standardised by the expert data's mean and std (obs_norm: expert; a coordinate that is constant in the expert data, as the contact forces Ant's expert never makes, is centred and not scaled, and so is one constant within each trajectory, as Reacher's goal: common.episode_constant: centre, chosen by results/notes/episode_constant/report.md) for Ours, its ablations and BC: the paper does not say how inputs are scaled; the study (results/study/study.md) measured that it decides the result; GAIL's own pipeline (Ho & Ermon) standardises by the expert data"
  - "beyond the paper: an averaged policy (moving average of the policy's weights, decay 0.9999 per update) evaluated beside each Ours-family evaluation (return_mean_avg, prr_avg); the figures draw the paper's policy"
  - "leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights Xavier uniform"
  - "PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's"
  - "reward and screening nets 2x256 instead of 2x1000 (to fit a CPU budget)"
  - "Ours trains for the paper's M = 2000 episodes (Humanoid 10000), capped at 2M interactions, on every task but HalfCheetah, and so does Ours\\SSF on Ant and Humanoid; HalfCheetah's Ours and Ours\\SSF stop at 200k interactions, Ours\\SSF elsewhere and Ours\\int everywhere at 300k (Reacher 20k), before M episodes; runs still at an older, shorter budget are listed in `The grid's runs` below"
  - "GAIL: 5,000 pairs per TRPO iteration (not 50,000), 200 iterations (1M pairs), critic 5 epochs of batch 1000"
  - "MGAIL: 25 iterations of 2,000 real steps (50k interactions)"
  - "DAC is not in the paper: Discriminator-Actor-Critic (Kostrikov et al. 2019) on SB3's TD3 (docs/dac.md), 500k interactions (Reacher 100k)"
  - "DAC on Humanoid stopped before its 500k interactions, at 80k to 190k (`stopped` below; docs/dac.md): Humanoid's tables, claims and Figure 1 panel have no DAC"
experts_root: experts
tasks: [reacher, halfcheetah, hopper, walker2d, ant, humanoid]
ds:  # the paper's ds = 4 column; ds 25 (Humanoid 240) later
  reacher: [4]
  halfcheetah: [4]
  hopper: [4]
  walker2d: [4]
  ant: [4]
  humanoid: [80]
seeds: [0, 1, 2]
batch: cell  # one job trains a (task, ds) cell's Ours-family runs together
algos: [ours, ours_nossf, ours_int, bc, bc_stochastic, gail, dac, mgail]  # mgail: Hopper only
stopped:  # the evaluations so far are committed (partial_log.csv); the workflow does not train these runs
  - task: humanoid
    ds: 80
    algo: dac
    why: >-
      each run's evaluation return is the same from 10k-20k on (PRR 0.02 to 0.04; docs/dac.md); finishing
      them means training them again from the start (checkpoints are not committed), about 12 CPU hours
      on an AMD EPYC with AVX2, and on a dataset sampled there, which differs from the one they read
      (docs/reference.md)
common:
  eval_every: 5000
  eval_episodes: 10
  eval_seed: 900000
  device: cpu
  flush_denormal: true
  precision: float32
  demos: deterministic
  episode_constant: centre  # results/notes/episode_constant/report.md
dpig:
  policy_hidden: [100, 100]
  reward_hidden: [256, 256]
  screening_hidden: [256, 256]
  leaky_slope: 0.01
  optimizer: rmsprop
  lr: 1.0e-4
  rms_decay: 0.99
  rms_eps: 1.0e-10
  batch_size: 64
  buffer_size: 500000
  ssf_eps: 1.0e-2
  action_noise: 0.0
  obs_norm: expert
  reward_grad_penalty: 0.0
  episodes: paper  # the paper's M on each task (the task registry's, algos/core/tasks.py)
  max_interactions: 300000
  checkpoint_every: 10000
  policy_avg_decay: 0.9999
  task_overrides:
    reacher: {max_interactions: 20000}
    halfcheetah: {max_interactions: 200000}
  algo_overrides:  # the paper's budget, M episodes, where it decides a claim (cap 2M; docs/reference.md)
    ours:
      reacher: {max_interactions: 2000000}
      hopper: {max_interactions: 2000000}
      walker2d: {max_interactions: 2000000}
      ant: {max_interactions: 2000000}
      humanoid: {max_interactions: 2000000}
    ours_nossf:
      ant: {max_interactions: 2000000}
      humanoid: {max_interactions: 2000000}
bc:
  policy_hidden: [100, 100]
  leaky_slope: 0.01
  lr: 1.0e-3
  batch_size: 128
  val_fraction: 0.3
  max_epochs: 300
  patience: 20
  eval_every_epochs: 10
  obs_norm: expert
gail:
  policy_hidden: [100, 100]
  disc_hidden: [100, 100]
  steps_per_iter: 5000
  iterations: 200
  max_kl: 0.01
  cg_damping: 0.1
  cg_max_steps: 10
  gamma: 0.995
  gae_lambda: 0.97
  critic_lr: 1.0e-3
  n_critic_updates: 5
  critic_batch_size: 1000
  disc_lr: 0.01
  disc_steps: 1
  disc_entropy: 0.001
  expert_subsample: 20
  obs_norm: expert
  checkpoint_every_iters: 1
  task_overrides:
    reacher: {expert_subsample: 1}
mgail:
  # Our settings (MGAIL's public code is TensorFlow with its own model architecture): horizon 10 as
  # MGAIL, Adam for all three nets, the GAIL reward -log(1 - D) as the differentiable cost.
  policy_hidden: [100, 100]
  model_hidden: [256, 256]
  disc_hidden: [100, 100]
  policy_lr: 1.0e-4
  model_lr: 1.0e-3
  disc_lr: 1.0e-3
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
  max_interactions: 500000     # the six-task grid: 500k
  checkpoint_every: 20000      # [ours]
  task_overrides:
    reacher: {max_interactions: 100000, expert_subsample: 1}  # Reacher: 50 // 50 = 1, not subsampled; as the dac preset
    halfcheetah: {learning_starts: 10000}  # [code] 10k random actions for HalfCheetah and Ant
    ant: {learning_starts: 10000}
