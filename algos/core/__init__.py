"""The bottom layer: tasks, the method registry, presets, file names, errors and PRR. No torch: the
workflow (Snakefile) imports this layer only."""
