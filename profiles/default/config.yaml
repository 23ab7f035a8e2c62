# Local runs: `snakemake --cores 2 figure1` picks this profile up by default
# (set with --workflow-profile profiles/default or SNAKEMAKE_PROFILE).
keep-going: true
rerun-incomplete: true
printshellcmds: true
# Committed experts and results are kept on a fresh clone: git does not keep file times, so the
# workflow gives all committed files one time on a checkout's first use (rules/common.smk), and
# the mtime trigger is off. Force a recomputation with --forceall or --forcerun RULE.
rerun-triggers: [input, params, software-env, code]
