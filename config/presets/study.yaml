name: study
description: >-
  What matters for Ours on Hopper: the paper's reading against one change at a time (input scaling,
  TensorFlow's RMSProp, stochastic demonstrations, leaky slope), then the best variants run longer.
deviations:
  - "Gymnasium -v5 tasks instead of Gym -v1"
  - "leaky ReLU slope 0.01 (not given in the paper); biases initialised to zero, weights Xavier uniform"
  - "PyTorch RMSProp (mean square starts at 0, eps outside the root) instead of TensorFlow's, unless a variant says rmsprop_tf"
  - "reward and screening nets 2x256 instead of 2x1000, unless a variant says wide"
  - "Ours stops at max_interactions (100k; phase 2: 500k, or 200k at 2x1000) instead of M = 2000 episodes"
experts_root: experts
tasks: [hopper, halfcheetah, walker2d]
ds:
  hopper: [4]
  halfcheetah: [4]
  walker2d: [4]
seeds: [0, 1, 2]
batch: cell  # one job trains a (task, ds) cell's Ours-family runs together
algos: [ours, ours_nossf, ours_int, bc]
common:
  eval_every: 5000
  eval_episodes: 10
  eval_seed: 900000
  device: cpu
  flush_denormal: true
  precision: float32
  demos: deterministic
  episode_constant: data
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
  obs_norm: none
  reward_grad_penalty: 0.0
  episodes: paper  # the paper's M on each task (the task registry's, algos/core/tasks.py)
  max_interactions: 100000
  checkpoint_every: 10000
bc:
  policy_hidden: [100, 100]
  leaky_slope: 0.01
  lr: 1.0e-3
  batch_size: 128
  val_fraction: 0.3
  max_epochs: 300
  patience: 20
  eval_every_epochs: 10
  obs_norm: none
study:
  # A variant is a set of changes (--set KEY=VALUE) to the settings above; its runs live in
  # results/study/<task>/ds<N>/<algo>-<variant>/seed<K>/.
  variants:
    paper: {label: "(1) the paper's reading", set: []}
    obsnorm: {label: "(2) obs_norm: expert", set: [dpig.obs_norm=expert]}
    rmsprop_tf: {label: "(3) TensorFlow RMSProp", set: [dpig.optimizer=rmsprop_tf]}
    stochastic: {label: "(4) stochastic demonstrations", set: [common.demos=stochastic]}
    leaky02: {label: "(5) leaky slope 0.2", set: [dpig.leaky_slope=0.2]}
    tf2017: {label: "(6) (2)-(5) together", set: [dpig.obs_norm=expert, dpig.optimizer=rmsprop_tf,
                                                  common.demos=stochastic, dpig.leaky_slope=0.2]}
    obsnorm_gp: {label: "(7) (2) + gradient penalty 10 on R (beyond the paper)", beyond_paper: true,
                 set: [dpig.obs_norm=expert, dpig.reward_grad_penalty=10.0]}
    obsnorm_bf16: {label: "(2) in bfloat16 products", set: [dpig.obs_norm=expert, common.precision=bfloat16]}
  phase1: {task: hopper, algo: ours, variants: [paper, obsnorm, rmsprop_tf, stochastic, leaky02, tf2017, obsnorm_gp],
           candidates: [paper, obsnorm, rmsprop_tf, stochastic, leaky02, tf2017], ablations: [ours_nossf, ours_int]}
  phase1b: {tasks: [halfcheetah, walker2d], algo: ours, variants: [paper, obsnorm]}
  # (2) again with common.precision: bfloat16, beside (2)'s float32 runs (results/study/precision.md)
  precision: {tasks: [hopper, halfcheetah], algo: ours, base: obsnorm, variant: obsnorm_bf16}
  phase2:
    long: {best: 2, set: [dpig.max_interactions=500000], also_if_better: obsnorm_gp}
    wide: {best: 1, set: ["dpig.reward_hidden=[1000, 1000]", "dpig.screening_hidden=[1000, 1000]",
                          dpig.max_interactions=200000, dpig.checkpoint_every=20000]}
