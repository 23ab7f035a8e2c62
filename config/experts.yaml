# TRPO expert settings (sb3-contrib TRPO + VecNormalize), the paper's Section 4.1.
# Source of `defaults`: rl-baselines3-zoo, hyperparams/trpo.yml, its tuned MuJoCo entry
# (HalfCheetah/Hopper/Walker2d/Ant share it). Per-task keys override it and say why.
defaults:
  n_envs: 2
  n_steps: 1024
  batch_size: 128
  gamma: 0.99
  gae_lambda: 0.95
  cg_max_steps: 25
  cg_damping: 0.1
  n_critic_updates: 20
  learning_rate: 1.0e-3
  target_kl: 0.01            # sb3-contrib's default; the zoo sets it only for HalfCheetah
  total_timesteps: 1000000
  net_arch: [64, 64]         # SB3's MlpPolicy default for on-policy algorithms (tanh)
  log_std_init: 0.0          # SB3's default: the Gaussian policy starts with std 1
  chunk_timesteps: 102400    # checkpoint every this many steps (a multiple of n_envs * n_steps)
  # Model selection (ours, not the zoo's tuned settings): after each chunk the policy is scored over
  # select_episodes deterministic episodes (seeds select_seed + i, apart from performance.json's) and
  # the best-scoring chunk becomes the expert. TRPO on Hopper peaked at ~400k steps and then declined
  # (seed 0: deterministic 2114 at 1M), hence this. 0 turns it off (the last chunk is the expert).
  select_episodes: 5
  select_seed: 50000
tasks:
  reacher:
    # No zoo entry. We kept the MuJoCo defaults and the same 1M-step budget (Reacher's 50-step
    # episodes make that ~20k episodes): one run, seed 0, no sweep; it reached -4.28 (paper -3.93),
    # within the target, so no model selection was needed.
    select_episodes: 0
  halfcheetah:
    target_kl: 0.04          # zoo
    # 2M steps (the zoo's 1M gave 2960.5, 72% of the paper's, its best chunk the last one); the
    # training goes on from the 1M expert, which stays a candidate, and the best chunk is kept.
    total_timesteps: 2000000
  hopper:
    # 4 chunks (409,600 steps) instead of the zoo's 1M: with seed 0 the deterministic return peaked
    # near 400k steps (3600) and fell to 2114 by 1M in our first run (its log:
    # experts/hopper/training_log_first_1M_run.csv); the shorter budget saves the decline's CPU time.
    total_timesteps: 409600
  walker2d:
    # 2M steps (the zoo's 1M gave 4184.3, 76% of the paper's, its best chunk the last one); the best
    # chunk is kept.
    total_timesteps: 2000000
  ant:
    # Our change (not the zoo's): with std 1, Ant's control cost (0.5 |a|^2, about 2 a step with
    # clipped N(0, 1) actions) outweighs its healthy reward (1 a step), and our first run (zoo
    # settings, seed 0) learned to fall over at once: 50-65-step episodes with returns near 0 after
    # 450k steps (results/notes/ant_expert_attempt/). std e^-1 = 0.37 costs about 0.5 a step.
    log_std_init: -1.0
    # 2M steps (the zoo's 1M gave 3917.6, 81% of the paper's, with returns still rising; the best
    # chunk is kept, so the extra budget can only help the selection score).
    total_timesteps: 2000000
  humanoid:
    # 3M steps (the zoo's 2M gave 4883.2, 47% of the paper's, with the selection scores still
    # climbing: 2569 at 1.43M, 5133 at 1.95M); training goes on from the 2M expert, which stays a
    # candidate, and the best chunk is kept. Outcome: the scores levelled off near 5000 after 2M,
    # and the kept chunk (2,252,800) scores 4884.9, as the 2M expert did.
    total_timesteps: 3000000
# How experts are evaluated and how datasets are sampled (same mode for both).
evaluation:
  deterministic: true        # the expert acts with its mean action, for performance.json and datasets
  episodes: 50               # expert and random-policy episodes in performance.json
  expert_seed: 100000        # episode i is reset with seed expert_seed + i
  random_seed: 200000
  dataset_seed: 300000
