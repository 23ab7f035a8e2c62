"""The measurement that chooses ``common.episode_constant``, the scale of the input coordinates that are
constant within every expert trajectory but differ between them (Reacher's goal; algos/data/inputs.py).

Reacher ds 4, ``six_tasks`` settings (20k interactions): Ours and Ours\\int (one batch per rule) and BC,
seeds 0-2, under each rule; the runs go to ``results/notes/episode_constant/<rule>/<algo>/seed<k>/``
and the report, with its figure, to ``results/notes/episode_constant/report.md``.

    python tools/episode_constant_study.py run       # trains what is missing (about 25 CPU minutes)
    python tools/episode_constant_study.py report    # report.md and figure.png from the logs
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from algos.core.files import run_subdir
from algos.data.inputs import EPISODE_CONSTANT_RULES

ROOT = Path("results/notes/episode_constant")
TASK, DS, PRESET, SEEDS = "reacher", 4, "six_tasks", (0, 1, 2)
TODAY = "data"  # the rule the presets used before this measurement
BATCHED, ALGOS = ("ours", "ours_int"), ("ours", "ours_int", "bc")
DECISION = (
    "The rule with the highest mean final PRR of Ours over seeds 0-2 replaces today's (`data`) if its mean is "
    "ahead of `data`'s by more than the seed-to-seed spread (max - min) of `data`'s final PRR of Ours; "
    "otherwise `data` stays. The rule was fixed before any of these runs was trained.")


def run_path(rule: str, algo: str, seed: int) -> Path:
    return ROOT / rule / run_subdir(algo, seed)


def train() -> None:
    from algos.run import run, run_batch

    for rule in EPISODE_CONSTANT_RULES:
        setting = [f"common.episode_constant={rule}"]
        members = [(algo, seed) for algo in BATCHED for seed in SEEDS]
        run_batch(members, TASK, DS, PRESET, [run_path(rule, a, s) for a, s in members], overrides=setting)
        for seed in SEEDS:
            run("bc", TASK, DS, seed, PRESET, run_path(rule, "bc", seed), overrides=setting)


def summary() -> pd.DataFrame:
    """One row per run: final and best PRR, area under the PRR curve (mean PRR over its evaluations),
    and for the Ours family the mean reward loss and screening weight over the run's evaluations."""
    rows = []
    for rule in EPISODE_CONSTANT_RULES:
        for algo in ALGOS:
            for seed in SEEDS:
                log = pd.read_csv(run_path(rule, algo, seed) / "log.csv")
                row = {"rule": rule, "algo": algo, "seed": seed, "final_prr": log["prr"].iloc[-1],
                       "best_prr": log["prr"].max(), "auc_prr": log["prr"].mean()}
                if algo != "bc":
                    row.update(reward_loss=log["reward_loss"].mean(), v_mean=log["v_mean"].mean())
                rows.append(row)
    return pd.DataFrame(rows)


def decide(table: pd.DataFrame) -> tuple[str, str]:
    """The rule ``DECISION`` picks, and the sentence that says why."""
    ours = table[table["algo"] == "ours"].groupby("rule")["final_prr"]
    means, today = ours.mean(), ours.get_group(TODAY)
    spread = today.max() - today.min()
    best = means.idxmax()
    lead = means[best] - means[TODAY]
    chosen = best if best != TODAY and lead > spread else TODAY
    why = (f"Ours' mean final PRR: {', '.join(f'{r} {means[r]:.3f}' for r in EPISODE_CONSTANT_RULES)}; the best, "
           f"`{best}`, is {lead:+.3f} from `{TODAY}`, whose seed-to-seed spread is {spread:.3f}: "
           f"**`{chosen}`** {'replaces' if chosen != TODAY else 'stays as'} the rule.")
    return chosen, why


def figure(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(ALGOS), figsize=(4 * len(ALGOS), 3.2), sharey=True)
    for ax, algo in zip(axes, ALGOS):
        for rule, color in zip(EPISODE_CONSTANT_RULES, ("tab:gray", "tab:blue", "tab:red")):
            logs = [pd.read_csv(run_path(rule, algo, s) / "log.csv") for s in SEEDS]
            x = "epoch" if algo == "bc" else "interactions"
            n = min(len(log) for log in logs)
            prr = np.stack([log["prr"].to_numpy()[:n] for log in logs])
            steps = logs[0][x].to_numpy()[:n]
            ax.plot(steps, prr.mean(0), color=color, label=rule)
            ax.fill_between(steps, prr.min(0), prr.max(0), color=color, alpha=0.2)
        ax.set_title({"ours": "Ours", "ours_int": "Ours\\int", "bc": "BC"}[algo])
        ax.set_xlabel(x)
        ax.axhline(1.0, color="k", lw=0.5, ls=":")
    axes[0].set_ylabel("PRR (mean, min-max over 3 seeds)")
    fig.legend(*axes[0].get_legend_handles_labels(), title="episode_constant", loc="center right")
    fig.tight_layout(rect=(0, 0, 0.88, 1))
    fig.savefig(out, dpi=110, metadata={"Software": None})
    plt.close(fig)


def report() -> None:
    table = summary()
    chosen, why = decide(table)
    means = table.groupby(["rule", "algo"]).agg(
        final_prr=("final_prr", "mean"), final_min=("final_prr", "min"), final_max=("final_prr", "max"),
        best_prr=("best_prr", "mean"), auc_prr=("auc_prr", "mean"), reward_loss=("reward_loss", "mean"),
        v_mean=("v_mean", "mean")).reset_index()
    figure(ROOT / "figure.png")
    lines = [
        "# Coordinates constant within each expert trajectory: the rule, measured",
        "",
        "Generated by `python tools/episode_constant_study.py report` from the logs under this folder.",
        f"Reacher ds {DS}, preset `{PRESET}` (20k interactions for the Ours family; BC to its early stop), seeds "
        f"{', '.join(map(str, SEEDS))}, `--set common.episode_constant=<rule>`: Reacher's two goal coordinates are "
        "constant within each trajectory; under `data` they are scaled by the std of their 4 values, under "
        "`centre` not scaled, under `reset` by their std over 2,000 resets of Reacher-v5 (0.100 each). "
        "Every other coordinate is scaled as before.",
        "",
        f"**Decision rule (stated before the runs):** {DECISION}",
        "",
        f"**Outcome:** {why}",
        "",
        "Per rule and method, means over the seeds (final PRR with its min and max; best PRR; area under the "
        "curve as the mean PRR over the run's evaluations; mean reward loss and mean screening weight over "
        "the evaluations, Ours family):",
        "",
        "| rule | method | final PRR | min | max | best PRR | AUC (mean PRR) | reward loss | v_mean |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in means.itertuples():
        extra = "- | -" if r.algo == "bc" else f"{r.reward_loss:.3f} | {r.v_mean:.3f}"
        lines.append(f"| {r.rule} | {r.algo} | {r.final_prr:.3f} | {r.final_min:.3f} | {r.final_max:.3f} | "
                     f"{r.best_prr:.3f} | {r.auc_prr:.3f} | {extra} |")
    lines += ["", "Per run:", "", "| rule | method | seed | final PRR | best PRR | AUC | reward loss | v_mean |",
              "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r.rule} | {r.algo} | {r.seed} | {r.final_prr:.3f} | {r.best_prr:.3f} | {r.auc_prr:.3f} | "
              f"{r.reward_loss:.3f} | {r.v_mean:.3f} |".replace("| nan ", "| - ") for r in table.itertuples()]
    lines += ["", "![PRR per rule](figure.png)", ""]
    (ROOT / "report.md").write_text("\n".join(lines))
    print(why)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=["run", "report"])
    args = parser.parse_args()
    train() if args.what == "run" else report()


if __name__ == "__main__":
    main()
