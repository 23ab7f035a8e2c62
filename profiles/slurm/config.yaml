# The paper preset on a Slurm cluster:
#   snakemake --workflow-profile profiles/slurm --config preset=paper all
executor: slurm
jobs: 200
keep-going: true
rerun-incomplete: true
latency-wait: 60
rerun-triggers: [input, params, software-env, code]
default-resources:
  runtime: 120
  mem_mb: 4000
  cpus_per_task: 1
# Runs of a preset with `device: cuda` ask for one GPU through the run rule's `gpu` resource, which
# the Slurm plugin turns into --gpus. Set a partition with `slurm_partition: NAME` here if needed.
