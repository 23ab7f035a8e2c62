# JSON schema of a preset (config/presets/<name>.yaml). Read by algos.core.config and by the Snakefile.
$schema: "https://json-schema.org/draft/2020-12/schema"
type: object
additionalProperties: false
required: [name, description, deviations, experts_root, tasks, ds, seeds, algos, common]
definitions:
  task:
    type: string
    description: a task of the task registry (algos/core/tasks.py); algos.core.config fills in their names as its enum
  widths: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
  posint: {type: integer, minimum: 1}
  posnum: {type: number, exclusiveMinimum: 0}
properties:
  name: {type: string}
  description: {type: string}
  deviations:
    description: every setting that differs from the paper's, in words; printed in figures and tables
    type: array
    items: {type: string}
  experts_root: {type: string, description: "folder of the experts this preset uses"}
  experts:
    description: changes to config/experts.yaml for this preset's own experts (smoke only)
    type: object
    additionalProperties: false
    properties:
      settings: {type: object, description: "TRPO keys of config/experts.yaml defaults"}
      episodes: {$ref: "#/definitions/posint", description: "episodes of performance.json"}
  tasks:
    type: array
    minItems: 1
    items: {$ref: "#/definitions/task"}
  ds:
    description: dataset sizes per task (each must be one of the task's paper sizes)
    type: object
    additionalProperties: {type: array, items: {$ref: "#/definitions/posint"}, minItems: 1}
  seeds: {type: array, items: {type: integer, minimum: 0}, minItems: 1}
  batch:
    enum: [cell]
    description: >-
      cell: the workflow trains every Ours-family run (ours, ours_nossf, ours_int x seeds) of a (task,
      ds) cell as one batch in one job (algos.methods.dpig.train_batch; same run directories, each run's
      cpu_time_s its share of the batch's); absent: one job per run
  algos:
    type: array
    minItems: 1
    items: {enum: [ours, ours_nossf, ours_int, bc, bc_stochastic, gail, mgail, dac]}
  stopped:
    description: >-
      cells of the grid whose runs were stopped before their budget, and why: their evaluations so far
      are committed as partial_log.csv, the workflow does not train them, and the reports list them
      with the reason (the tables and claims use finished runs only)
    type: array
    items:
      type: object
      additionalProperties: false
      required: [task, ds, algo, why]
      properties:
        task: {$ref: "#/definitions/task"}
        ds: {$ref: "#/definitions/posint"}
        algo: {enum: [ours, ours_nossf, ours_int, bc, bc_stochastic, gail, mgail, dac]}
        why: {type: string}
  compare_with:
    description: >-
      another preset's runs of the same experts and datasets drawn and tabulated beside this preset's
      (`snakemake comparison`: <results>/comparison.md and <figures>/comparison.{png,pdf})
    type: object
    additionalProperties: false
    required: [preset, algos]
    properties:
      preset: {type: string}
      algos:
        type: array
        minItems: 1
        items: {enum: [ours, ours_nossf, ours_int, bc, bc_stochastic, gail, mgail, dac]}
  common:
    type: object
    additionalProperties: false
    required: [eval_every, eval_episodes, eval_seed, device, flush_denormal, demos, precision, episode_constant]
    properties:
      eval_every: {$ref: "#/definitions/posint", description: "interactions between evaluations"}
      eval_episodes: {$ref: "#/definitions/posint"}
      eval_seed: {type: integer, minimum: 0, description: "evaluation episode i resets with eval_seed + i"}
      device: {enum: [cpu, cuda]}
      flush_denormal:
        type: boolean
        description: >-
          treat float32 values below 1.2e-38 as 0 in training (torch.set_flush_denormal); on CPUs,
          arithmetic on such values is many times slower, and DPIG's nets produce them
      precision:
        enum: [float32, bfloat16]
        description: >-
          the Ours family's matrix products (forward and backward of R, V and the policy, and the
          policy's acting and evaluation): float32, or bfloat16 operands with float32 accumulation
          (weights, optimiser state, losses, sigmoids and the SSF weight stay float32). bfloat16 needs
          native bfloat16 products (x86: AVX512_BF16 or AMX-BF16; Arm: BF16; CUDA: compute capability 8)
      demos:
        oneOf: [{enum: [deterministic, stochastic]}, {type: string, pattern: "^minari:.+"}]
        description: >-
          which expert dataset the runs read: the deterministic expert's (demos.npz, the paper's
          reading) or trajectories sampled from the stochastic TRPO policy (demos_stochastic.npz, as
          openai/imitation's pipeline samples them), or minari:<dataset id>, a local Minari dataset of
          the task's environment (the root in MINARI_DATASETS_PATH; its hash goes into config.yaml)
      episode_constant:
        enum: [data, centre, reset]
        description: >-
          how a method that standardises its inputs (obs_norm expert or expert_masked) scales a coordinate
          that is constant within every expert trajectory but differs between them (Reacher's goal):
          data: by the dataset's std; centre: centred, not scaled; reset: by that coordinate's std over
          2,000 resets of the environment (algos/data/inputs.py)
  dpig:
    type: object
    additionalProperties: false
    required: [policy_hidden, reward_hidden, screening_hidden, leaky_slope, optimizer, lr, rms_decay,
               rms_eps, batch_size, buffer_size, ssf_eps, action_noise, obs_norm, reward_grad_penalty,
               episodes, max_interactions, checkpoint_every]
    properties:
      policy_hidden: {$ref: "#/definitions/widths"}
      reward_hidden: {$ref: "#/definitions/widths"}
      screening_hidden: {$ref: "#/definitions/widths"}
      leaky_slope: {type: number, minimum: 0, exclusiveMaximum: 1}
      optimizer:
        enum: [rmsprop, rmsprop_tf]
        description: >-
          rmsprop: PyTorch's (mean square starts at 0, eps outside the root); rmsprop_tf: TensorFlow 1's
          RMSPropOptimizer, which the paper's code used (mean square starts at 1, eps inside the root)
      lr: {$ref: "#/definitions/posnum"}
      rms_decay: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      rms_eps: {$ref: "#/definitions/posnum"}
      batch_size: {$ref: "#/definitions/posint"}
      buffer_size: {$ref: "#/definitions/posint"}
      ssf_eps: {$ref: "#/definitions/posnum"}
      action_noise: {type: number, minimum: 0, description: "std of Gaussian noise on the acting action (paper: none)"}
      obs_norm: {enum: [none, expert, expert_masked], description: "none: raw observations; expert: standardise by the dataset's mean and std; expert_masked: as expert, with the coordinates constant in the dataset set to 0 (dropped)"}
      reward_grad_penalty:
        type: number
        minimum: 0
        description: >-
          beyond the paper: coefficient of a gradient penalty (||grad_x logit R(x)|| - 1)^2 on R at random
          interpolates x of expert and learner pairs (DAC and WGAN-GP use 10); 0 is the paper
      episodes:
        oneOf: [{const: paper}, {$ref: "#/definitions/posint"}]
        description: >-
          M, the episodes an Ours-family run trains for; paper: the task's M in the paper (Appendix B; the
          task registry's paper_episodes)
      max_interactions: {oneOf: [{type: "null"}, {$ref: "#/definitions/posint"}], description: "stop early at this many interactions"}
      checkpoint_every: {$ref: "#/definitions/posint"}
      policy_avg_decay:
        oneOf: [{type: "null"}, {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}]
        description: >-
          beyond the paper: decay per update of an exponential moving average of the policy's weights
          (bias-corrected), evaluated beside the policy on the same episodes (log.csv: return_mean_avg,
          prr_avg; policy_avg.pt) and never acted on; null or absent: none
      task_overrides:
        type: object
        description: per-task values of the keys above
        additionalProperties: {type: object}
      algo_overrides:
        type: object
        description: >-
          per-method, per-task values of the keys above (<algo>: {<task>: {key: value}}), applied after
          task_overrides; the runs of a batch may differ in max_interactions and episodes
        propertyNames: {enum: [ours, ours_nossf, ours_int]}
        additionalProperties: {type: object, additionalProperties: {type: object}}
  study:
    description: the study preset's variants and phases (algos/core/study_plan.py)
    type: object
    additionalProperties: false
    required: [variants, phase1, phase1b, phase2]
    properties:
      variants:
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          required: [label, set]
          properties:
            label: {type: string}
            set: {type: array, items: {type: string, pattern: "^[a-z_]+\\.[a-z_]+=.+$"}}
            beyond_paper: {type: boolean}
      phase1:
        type: object
        additionalProperties: false
        required: [task, algo, variants, candidates, ablations]
        properties:
          task: {type: string}
          algo: {enum: [ours]}
          variants: {type: array, items: {type: string}, minItems: 1}
          candidates: {type: array, items: {type: string}, minItems: 1}
          ablations: {type: array, items: {enum: [ours_nossf, ours_int]}}
      phase1b:
        type: object
        additionalProperties: false
        required: [tasks, algo, variants]
        properties:
          tasks: {type: array, items: {type: string}}
          algo: {enum: [ours]}
          variants: {type: array, items: {type: string}}
      phase2:
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          required: [best, set]
          properties:
            best: {$ref: "#/definitions/posint", description: "how many of phase 1's best candidates"}
            set: {type: array, items: {type: string}}
            also_if_better: {type: string, description: "a variant added when it beats the best candidate"}
      precision:
        type: object
        description: a variant in bfloat16 products beside its float32 base, seed for seed (algos/analysis/precision.py)
        additionalProperties: false
        required: [tasks, algo, base, variant]
        properties:
          tasks: {type: array, items: {type: string}, minItems: 1}
          algo: {enum: [ours]}
          base: {type: string}
          variant: {type: string}
  bc:
    type: object
    additionalProperties: false
    required: [policy_hidden, leaky_slope, lr, batch_size, val_fraction, max_epochs, patience,
               eval_every_epochs, obs_norm]
    properties:
      policy_hidden: {$ref: "#/definitions/widths"}
      leaky_slope: {type: number, minimum: 0, exclusiveMaximum: 1}
      lr: {$ref: "#/definitions/posnum"}
      batch_size: {$ref: "#/definitions/posint"}
      val_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      max_epochs: {$ref: "#/definitions/posint"}
      patience: {$ref: "#/definitions/posint", description: "epochs without a better validation loss before stopping"}
      eval_every_epochs: {$ref: "#/definitions/posint"}
      obs_norm: {enum: [none, expert]}
      task_overrides: {type: object, additionalProperties: {type: object}}
  gail:
    type: object
    additionalProperties: false
    required: [policy_hidden, disc_hidden, steps_per_iter, iterations, max_kl, cg_damping, cg_max_steps,
               gamma, gae_lambda, critic_lr, n_critic_updates, critic_batch_size, disc_lr,
               disc_steps, disc_entropy, expert_subsample, obs_norm, checkpoint_every_iters]
    properties:
      policy_hidden: {$ref: "#/definitions/widths", description: "TRPO policy and value nets (tanh)"}
      disc_hidden: {$ref: "#/definitions/widths", description: "discriminator (tanh)"}
      steps_per_iter: {$ref: "#/definitions/posint", description: "state-action pairs per TRPO iteration"}
      iterations: {$ref: "#/definitions/posint"}
      max_kl: {$ref: "#/definitions/posnum"}
      cg_damping: {$ref: "#/definitions/posnum"}
      cg_max_steps: {$ref: "#/definitions/posint"}
      gamma: {type: number, exclusiveMinimum: 0, maximum: 1}
      gae_lambda: {type: number, minimum: 0, maximum: 1}
      critic_lr: {$ref: "#/definitions/posnum"}
      n_critic_updates: {$ref: "#/definitions/posint"}
      critic_batch_size: {$ref: "#/definitions/posint"}
      disc_lr: {$ref: "#/definitions/posnum"}
      disc_steps: {$ref: "#/definitions/posint", description: "full-batch Adam steps per iteration"}
      disc_entropy: {type: number, minimum: 0}
      expert_subsample: {$ref: "#/definitions/posint", description: "keep every k-th expert pair"}
      obs_norm: {enum: [none, expert]}
      checkpoint_every_iters: {$ref: "#/definitions/posint"}
      task_overrides: {type: object, additionalProperties: {type: object}}
  mgail:
    type: object
    additionalProperties: false
    required: [policy_hidden, model_hidden, disc_hidden, policy_lr, model_lr, disc_lr, init_log_std,
               horizon, gamma, batch_size, buffer_size, steps_per_iter, iterations, model_updates,
               disc_updates, policy_updates, disc_entropy, expert_subsample, obs_norm,
               checkpoint_every_iters]
    properties:
      policy_hidden: {$ref: "#/definitions/widths", description: "stochastic policy (tanh), as the other methods' size"}
      model_hidden: {$ref: "#/definitions/widths", description: "forward model (tanh, residual)"}
      disc_hidden: {$ref: "#/definitions/widths"}
      policy_lr: {$ref: "#/definitions/posnum"}
      model_lr: {$ref: "#/definitions/posnum"}
      disc_lr: {$ref: "#/definitions/posnum"}
      init_log_std: {type: number}
      horizon: {$ref: "#/definitions/posint", description: "imagined rollout length (MGAIL used about 10)"}
      gamma: {type: number, exclusiveMinimum: 0, maximum: 1}
      batch_size: {$ref: "#/definitions/posint"}
      buffer_size: {$ref: "#/definitions/posint"}
      steps_per_iter: {$ref: "#/definitions/posint", description: "real steps per iteration (whole episodes)"}
      iterations: {$ref: "#/definitions/posint"}
      model_updates: {$ref: "#/definitions/posint"}
      disc_updates: {$ref: "#/definitions/posint"}
      policy_updates: {$ref: "#/definitions/posint"}
      disc_entropy: {type: number, minimum: 0}
      expert_subsample: {$ref: "#/definitions/posint"}
      obs_norm: {enum: [none, expert]}
      checkpoint_every_iters: {$ref: "#/definitions/posint"}
      task_overrides: {type: object, additionalProperties: {type: object}}
  dac:
    description: DAC (Kostrikov et al. 2019) on SB3's TD3, beyond the paper (algos/methods/dac/, docs/dac.md)
    type: object
    additionalProperties: false
    required: [policy_hidden, disc_hidden, actor_lr, actor_lr_halving, actor_delay, critic_lr, disc_lr,
               grad_penalty, batch_size, buffer_size, learning_starts, updates_per_step, exploration_noise,
               gamma, tau, policy_delay, target_noise, target_noise_clip, expert_subsample, obs_norm,
               max_interactions, checkpoint_every]
    properties:
      policy_hidden: {$ref: "#/definitions/widths", description: "TD3 actor and twin critics (ReLU)"}
      disc_hidden: {$ref: "#/definitions/widths", description: "discriminator (tanh)"}
      actor_lr: {$ref: "#/definitions/posnum", description: "Adam, before its halvings"}
      actor_lr_halving: {$ref: "#/definitions/posint", description: "interactions between halvings of actor_lr"}
      actor_delay: {type: integer, minimum: 0, description: "critic updates before the actor's learning rate leaves 0"}
      critic_lr: {$ref: "#/definitions/posnum"}
      disc_lr: {$ref: "#/definitions/posnum"}
      grad_penalty: {type: number, minimum: 0, description: "coefficient of (||grad_x logit|| - 1)^2 at interpolates"}
      batch_size: {$ref: "#/definitions/posint", description: "learner and expert pairs per discriminator and TD3 step"}
      buffer_size: {$ref: "#/definitions/posint", description: "replay capacity (transitions, absorbing ones included)"}
      learning_starts: {type: integer, minimum: 0, description: "uniform random actions before the first update"}
      updates_per_step: {$ref: "#/definitions/posint", description: "discriminator + TD3 steps per interaction"}
      exploration_noise: {type: number, minimum: 0, description: "std of Gaussian noise on the actor's action in [-1, 1]"}
      gamma: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      tau: {type: number, exclusiveMinimum: 0, maximum: 1, description: "target networks' Polyak coefficient"}
      policy_delay: {$ref: "#/definitions/posint", description: "critic updates per actor update"}
      target_noise: {type: number, minimum: 0, description: "std of TD3's target policy smoothing noise"}
      target_noise_clip: {type: number, minimum: 0}
      expert_subsample: {$ref: "#/definitions/posint", description: "keep every k-th expert pair"}
      obs_norm: {enum: [none, expert], description: "none: raw observations; expert: standardise by the dataset's mean and std"}
      max_interactions: {$ref: "#/definitions/posint"}
      checkpoint_every: {$ref: "#/definitions/posint", description: "interactions between checkpoints (taken at episode ends)"}
      task_overrides: {type: object, additionalProperties: {type: object}}
