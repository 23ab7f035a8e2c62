# The workflow's only setting: which preset of config/presets/ to run (override with --config preset=NAME).
preset: six_tasks
