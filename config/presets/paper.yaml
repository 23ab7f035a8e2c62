name: paper
description: The paper's full grid with its settings (Appendix B; NOTES.md for GAIL). For a cluster or a GPU.
deviations:
  - "Gymnasium -v5 tasks instead of Gym -v1 (observation sizes differ for Reacher, Ant, Humanoid)"
  - "leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights Xavier uniform"
  - "PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's"
experts_root: experts
tasks: [reacher, halfcheetah, hopper, walker2d, ant, humanoid]
ds:
  reacher: [4, 11, 18, 25]
  halfcheetah: [4, 11, 18, 25]
  hopper: [4, 11, 18, 25]
  walker2d: [4, 11, 18, 25]
  ant: [4, 11, 18, 25]
  humanoid: [80, 160, 240]
seeds: [0, 1, 2]
algos: [ours, ours_nossf, ours_int, bc, gail, mgail]
common:
  eval_every: 5000
  eval_episodes: 10
  eval_seed: 900000
  device: cpu
dpig:
  policy_hidden: [100, 100]
  reward_hidden: [1000, 1000]
  screening_hidden: [1000, 1000]
  leaky_slope: 0.01
  lr: 1.0e-4
  rms_decay: 0.99
  rms_eps: 1.0e-10
  batch_size: 64
  buffer_size: 500000
  ssf_eps: 1.0e-2
  action_noise: 0.0
  obs_norm: none
  episodes: 2000
  max_interactions: null
  checkpoint_every: 50000
  task_overrides:
    humanoid: {episodes: 10000}
