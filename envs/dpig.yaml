# Conda environment of every rule (`snakemake --use-conda`); the pins are pyproject.toml's
# (tests/test_workflow.py checks that they agree). Without --use-conda the active environment is used.
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - torch==2.13.0
      - stable-baselines3==2.9.2
      - sb3-contrib==2.9.2
      - gymnasium[mujoco]==1.4.0
      - mujoco==4.0.0
      - numpy==2.4.6
      - scipy==1.17.1
      - pandas==3.1.1
      - matplotlib==3.11.2
      - pyyaml==6.0.3
      - jsonschema==4.26.0
      - snakemake==9.27.1
      - snakemake-executor-plugin-slurm==2.8.0
      - minari[hdf5]==0.5.4
      - h5py==3.16.0
