"""The project's one command line: ``python -m algos <command> ...``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from algos.core.errors import ConfigError
from algos.core.files import run_subdir
from algos.core.registry import METHODS
from algos.core.tasks import TASKS


def _threads(args) -> None:
    import torch

    torch.set_num_threads(args.threads)


def _preset_experts(args) -> dict:
    """The ``experts`` section of ``--preset`` (changes for a preset's own experts), or {}."""
    from algos.core.config import load_preset

    return dict(load_preset(args.preset).get("experts", {})) if args.preset else {}


def cmd_expert(args) -> None:
    from algos.data.experts import expert_settings, train_expert

    overrides = _preset_experts(args).get("settings", {})
    if args.timesteps:
        overrides["total_timesteps"] = args.timesteps
    if args.chunk:
        overrides["chunk_timesteps"] = args.chunk
    settings = expert_settings(args.task, args.settings, **overrides)
    train_expert(args.task, args.out or Path("experts") / args.task, settings, args.seed, args.threads)


def _refuse_overwrite(path: Path, force: bool) -> None:
    """Refuse to replace an existing output (a committed expert's performance.json or dataset: the runs
    and their PRR read it, and one written again on another kind of CPU differs) unless --force."""
    if path.exists() and not force:
        raise ConfigError(f"{path} exists (the committed one is what the runs read); write elsewhere with "
                          "--out, or replace it with --force")


def cmd_evaluate_expert(args) -> None:
    from algos.data.experts import evaluate_expert, evaluation_settings

    ev = evaluation_settings(args.settings)
    ev["episodes"] = args.episodes or _preset_experts(args).get("episodes", ev["episodes"])
    _threads(args)
    out = args.out or Path("experts") / args.task
    _refuse_overwrite(out / "performance.json", args.force)
    perf = evaluate_expert(args.task, out, ev["episodes"],
                           ev["expert_seed"], ev["random_seed"], ev["deterministic"])
    print(f"[evaluate {args.task}] expert {perf['expert']['mean']:.2f} +- {perf['expert']['std']:.2f}"
          f"  random {perf['random']['mean']:.2f} +- {perf['random']['std']:.2f}"
          f"  (n = {perf['expert']['n']})")


def cmd_demos(args) -> None:
    from algos.core.files import dataset_file
    from algos.data.datasets import sample_dataset
    from algos.data.experts import evaluation_settings

    ev = evaluation_settings(args.settings)
    _threads(args)
    expert_dir = Path(args.expert or Path("experts") / args.task)
    out = Path(args.out or dataset_file(expert_dir, args.mode))
    _refuse_overwrite(out, args.force)
    deterministic = ev["deterministic"] if args.mode == "deterministic" else False
    sample_dataset(args.task, expert_dir, out, args.n, ev["dataset_seed"], deterministic)
    print(f"[demos {args.task}] wrote {out}")


def member_dirs(out: Path | None, members: list[tuple[str, int]]) -> list[Path | None]:
    """Each (algo, seed)'s run directory from ``--out``: a template naming {algo} and {seed}, or for a
    batch the folder of <algo>/seed<K> directories, or for one run its directory (None: the default)."""
    if out is not None and "{" in str(out):
        try:
            dirs = [Path(str(out).format(algo=algo, seed=seed)) for algo, seed in members]
        except (KeyError, IndexError, ValueError) as err:
            raise ConfigError(f"--out {out}: a template may name only {{algo}} and {{seed}} ({err!r})") from None
        if len(set(dirs)) < len(dirs):
            raise ConfigError(f"--out {out}: the template must name {{algo}} and {{seed}} where the batch "
                              "varies them, so that each run has its own directory")
        return dirs
    if len(members) == 1:
        return [out]
    return [out / run_subdir(algo, seed) if out else None for algo, seed in members]


def seed_list(text: str) -> list[int]:
    """``--seed`` of ``run``: a non-negative integer or a comma-separated list of them (argparse names
    the option in its error, and nothing is written)."""
    try:
        seeds = [int(part) for part in text.split(",")]
    except ValueError:
        seeds = []
    if not seeds or min(seeds) < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative integer or a comma-separated list of them "
                                         f"(e.g. 0,1,2), got {text!r}")
    return seeds


def cmd_run(args) -> None:
    from algos.run import run_batch

    algos, seeds = args.algo.split(","), args.seed
    members = [(algo, seed) for algo in algos for seed in seeds]
    run_batch(members, args.task, args.ds, args.preset, member_dirs(args.out, members), threads=args.threads,
              overrides=args.set, experts_root=args.experts)


def cmd_evaluate_run(args) -> None:
    from algos.run import evaluate_run

    _threads(args)
    result = evaluate_run(args.run, args.episodes, args.seed)
    lengths = result["lengths"]
    print(f"[evaluate-run {args.run}] return {result['return_mean']:.2f} over {result['episodes']} episodes "
          f"(seeds {result['seed']}..{result['seed'] + result['episodes'] - 1}), PRR {result['prr']:.3f}; "
          f"last log.csv row: {result['logged_return_mean']:.2f}; episode length {sum(lengths) / len(lengths):.0f} "
          f"(min {min(lengths)}, max {max(lengths)}), {result['terminated']} of {len(lengths)} ended by the task "
          f"(a fall) before the time limit; action coordinates at a bound (within 1% of the range): "
          f"{result['at_bound']:.1%}")


def cmd_probe_reward(args) -> None:
    from algos.methods.dpig.reward_probe import probe_run, render

    _threads(args)
    text = render(args.run, *probe_run(args.run, args.recent, args.seed))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    print(text)


def cmd_export_minari(args) -> None:
    from algos.data.minari_io import export_minari

    name = export_minari(args.task, args.root, args.demos, args.experts)
    print(f"[export-minari] wrote {name} under {args.root}")


def cmd_report(args) -> None:
    """Report ``args.what`` of config/reports.yaml: its function called with the options given, the
    others at their defaults (where the workflow writes and reads its files for the preset)."""
    import importlib

    from algos.core.report_registry import REPORTS, call_arguments, command_options

    report = REPORTS[args.what]
    given = {name: value for name, value in vars(args).items()
             if name in command_options(REPORTS) and value is not None}
    if "algos" in given:
        given["algos"] = given["algos"].split(",")
    kwargs = call_arguments(REPORTS, args.what, given)
    getattr(importlib.import_module(report.module), report.function)(**kwargs)
    print(f"[report] wrote {', '.join(report.files(kwargs))}")


def build_parser() -> argparse.ArgumentParser:
    from algos.core.config import default_preset

    default = default_preset()
    parser = argparse.ArgumentParser(prog="python -m algos", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    def common(p, out_help):
        p.add_argument("--task", required=True, choices=list(TASKS), help="task name")
        p.add_argument("--out", type=Path, default=None, help=out_help)
        p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
        p.add_argument("--settings", type=Path, default=Path("config/experts.yaml"),
                       help="expert settings file (default config/experts.yaml)")
        p.add_argument("--preset", default=None,
                       help="apply this preset's `experts` changes (the smoke preset's tiny experts)")

    p = sub.add_parser("expert", help="train (or resume) a TRPO expert")
    common(p, "expert directory (default experts/<task>)")
    p.add_argument("--seed", type=int, default=0, help="training seed (default 0)")
    p.add_argument("--timesteps", type=int, default=None, help="override total_timesteps")
    p.add_argument("--chunk", type=int, default=None, help="override chunk_timesteps (checkpoint period)")
    p.set_defaults(func=cmd_expert)

    p = sub.add_parser("evaluate-expert", help="write performance.json (expert and random returns)")
    common(p, "expert directory (default experts/<task>)")
    p.add_argument("--episodes", type=int, default=None, help="override the number of episodes")
    p.add_argument("--force", action="store_true", help="replace an existing performance.json")
    p.set_defaults(func=cmd_evaluate_expert)

    p = sub.add_parser("demos", help="sample the expert dataset (largest size; smaller ones nest)")
    common(p, "dataset file (default <expert>/demos.npz, or demos_stochastic.npz with --mode stochastic)")
    p.add_argument("--expert", type=Path, default=None, help="expert directory (default experts/<task>)")
    p.add_argument("--mode", choices=["deterministic", "stochastic"], default="deterministic",
                   help="the expert's mean action (default, the paper's reading) or actions sampled "
                        "from its TRPO policy, as openai/imitation's pipeline samples them")
    p.add_argument("--n", type=int, default=None, help="trajectories (default: the task's largest ds)")
    p.add_argument("--force", action="store_true", help="replace an existing dataset file")
    p.set_defaults(func=cmd_demos)

    p = sub.add_parser("export-minari", help="write a task's expert dataset as a local Minari dataset",
                       description="Write every trajectory of the task's expert dataset, in order, as the "
                                   "local Minari dataset dpig-repro/<task>/expert-v0 (expert-stochastic-v0 "
                                   "with --demos stochastic) under --root; no network. Train on it with "
                                   "MINARI_DATASETS_PATH=ROOT and --set common.demos=minari:<id>.")
    p.add_argument("--task", required=True, choices=list(TASKS))
    p.add_argument("--demos", choices=["deterministic", "stochastic"], default="deterministic",
                   help="which of the task's expert datasets (default deterministic)")
    p.add_argument("--root", type=Path, default=Path("minari_datasets"),
                   help="the local Minari datasets root (default minari_datasets/)")
    p.add_argument("--experts", type=Path, default=Path("experts"), help="experts root (default experts/)")
    p.set_defaults(func=cmd_export_minari)

    p = sub.add_parser("run", help="one training run of an imitation method, or a batch of Ours-family runs",
                       description="One run, or with comma-separated --algo and --seed lists, every (algo, "
                                   "seed) of them trained as one batch in one process (Ours-family runs "
                                   "only; each run keeps its own directory, and its cpu_time_s is its "
                                   "share of the batch's CPU time).")
    p.add_argument("--algo", required=True,
                   help=" | ".join(METHODS) + " (config/methods.yaml); a batch: a comma-separated list of "
                        "Ours-family methods, e.g. ours,ours_nossf,ours_int")
    p.add_argument("--task", required=True, choices=list(TASKS))
    p.add_argument("--ds", type=int, required=True, help="number of expert trajectories")
    p.add_argument("--seed", type=seed_list, default=[0],
                   help="seed, or a comma-separated list for a batch (e.g. 0,1,2)")
    p.add_argument("--preset", default=default, help=f"config preset (config/presets/<name>.yaml; default {default}, "
                                                     "config/config.yaml's)")
    p.add_argument("--out", type=Path, default=None,
                   help="run directory (default results/<preset>/<task>/ds<N>/<algo>/seed<K>); for a "
                        "batch, the folder of its runs' <algo>/seed<K> directories, or a template "
                        "naming {algo} and {seed}, e.g. results/x/{algo}-wide/seed{seed}")
    p.add_argument("--experts", type=Path, default=None, help="experts root (default: the preset's)")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config value of the algorithm, e.g. --set dpig.reward_hidden=[256,256]")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("evaluate-run", help="evaluate a finished run's final policy (policy.pt)")
    p.add_argument("run", type=Path, help="run directory (results/<preset>/<task>/ds<N>/<algo>/seed<K>)")
    p.add_argument("--episodes", type=int, default=None, help="episodes (default: the run's eval_episodes)")
    p.add_argument("--seed", type=int, default=None,
                   help="first episode seed (default: the run's eval_seed, which reproduces its last row on "
                        "the kind of CPU that trained it)")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.set_defaults(func=cmd_evaluate_run)

    p = sub.add_parser("probe-reward", help="does an unfinished Ours-family run's reward net look at actions? "
                                            "(its checkpoint.pt)")
    p.add_argument("run", type=Path, help="run directory with a checkpoint.pt")
    p.add_argument("--recent", type=int, default=20_000, help="the learner's latest buffered states scored (20,000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random actions and the permutation (0)")
    p.add_argument("--out", type=Path, default=None, help="also write the markdown to this file")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.set_defaults(func=cmd_probe_reward)

    from algos.core.report_registry import REPORTS, read_reports

    p = sub.add_parser("report", help="figures and tables from the finished runs of a preset (config/reports.yaml)")
    p.add_argument("what", choices=list(REPORTS))
    p.add_argument("--preset", default=None, help=f"default {default} (config/config.yaml's)")

    def takers(option: str) -> str:
        return ", ".join(name for name, r in REPORTS.items() if option in r.options)

    def written(option: str) -> str:
        return "; ".join(f"{name}: {r.output(option).kind}" for name, r in REPORTS.items() if r.output(option))

    p.add_argument("--out", type=Path, default=None,
                   help="where the report writes (default: where the workflow writes it for the preset): "
                        f"{written('out')}")
    p.add_argument("--figure", type=Path, default=None,
                   help=f"the figure beside the report's --out (default: the workflow's): {written('figure')}")
    for name in read_reports(REPORTS):
        p.add_argument(f"--{name}", type=Path, default=None,
                       help=f"{takers(name)}: the {name} report's output, {REPORTS[name].output('out').kind} "
                            "(default: where it writes it for the preset)")
    p.add_argument("--algos", default=None,
                   help=f"{takers('algos')}: comma-separated methods to draw (default: the report's)")
    p.set_defaults(func=cmd_report)
    return parser


def main(argv: list[str] | None = None) -> int:
    from algos.core.errors import TrainingDiverged

    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except (FileNotFoundError, ValueError, KeyError, TrainingDiverged) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0
