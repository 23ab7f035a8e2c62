# The imitation methods the suite can run, one entry each (docs/adding-a-method.md).
#   <name>: the --algo name and the <algo> of a run directory
#     display: its name in figures and tables
#     section: the preset section holding its settings (declared in config/schema.yaml)
#     module:  the module with Settings (its section's frozen dataclass), train(settings, run_dir, dataset,
#              performance) and load_policy(run_dir, settings)
#     color:   its colour in the figures (a matplotlib colour)
#     beyond_paper: true for a method the paper does not compare with (optional; figures and tables say so)
#     batched: true for a method whose module trains several runs in one process (optional): it defines
#              train_batch(settings, run_dirs, dataset, performance) in place of train, and a batch's runs
#              may differ in algo and seed
#     batch_may_differ: the keys of its section in which a batch's runs may differ too (optional, with
#              batched)
#     bfloat16: true for a method that trains with common.precision: bfloat16 (optional); its module may
#              define check_bfloat16(settings), which refuses the settings it cannot train so
#     demos:   the expert dataset it always reads, whatever the preset's common.demos (optional): a
#              method run again on other data, drawn and tabulated as a row of its own
ours: {display: Ours, section: dpig, module: algos.methods.dpig, batched: true,
       batch_may_differ: [obs_norm, max_interactions, episodes], bfloat16: true, color: tab:red}
ours_nossf: {display: Ours\SSF, section: dpig, module: algos.methods.dpig, batched: true,
       batch_may_differ: [obs_norm, max_interactions, episodes], bfloat16: true, color: tab:orange}
ours_int: {display: Ours\int, section: dpig, module: algos.methods.dpig, batched: true,
       batch_may_differ: [obs_norm, max_interactions, episodes], bfloat16: true, color: tab:purple}
bc: {display: BC, section: bc, module: algos.methods.bc, color: tab:gray}
bc_stochastic: {display: BC (stochastic demos), section: bc, module: algos.methods.bc, color: tab:olive, demos: stochastic}
gail: {display: GAIL, section: gail, module: algos.methods.gail, color: tab:blue}
mgail: {display: MGAIL, section: mgail, module: algos.methods.mgail, color: tab:green}
dac: {display: DAC, section: dac, module: algos.methods.dac, color: tab:cyan, beyond_paper: true}
