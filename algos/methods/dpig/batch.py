"""Training a batch of Ours-family runs in one process: each member acts in its own environment, the
batch updates at once, and each member's run context logs, checkpoints and finishes it."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch

from algos.core.errors import TrainingDiverged
from algos.core.performance import prr
from algos.core.settings import RunSettings
from algos.core.tasks import get_task, make_env
from algos.data.datasets import Dataset
from algos.data.experts import rollout_stacked
from algos.harness.context import TRAIN_SEED_OFFSET, RandomStreams, RunContext
from algos.harness.networks import deterministic_policy_state
from algos.methods.dpig.algorithm import DPIG, STAT_NAMES, build_agent, max_interactions
from algos.methods.dpig.settings import DpigSettings
from algos.methods.dpig.stacked import stacked_actor

AVERAGED_POLICY = "policy_avg.pt"
AVG_COLUMNS = ("return_mean_avg", "prr_avg")  # the averaged policy's evaluation (dpig.policy_avg_decay)
# What ended the run, on its last row only (empty on the others): it completed M episodes ("episodes")
# or reached max_interactions first ("max_interactions")
ENDED_BY = "ended_by"


def extra_columns(dpig: DpigSettings) -> tuple[str, ...]:
    """The ``log.csv`` columns of a run with the ``dpig`` section ``dpig`` after the common ones."""
    return (*(AVG_COLUMNS if dpig.policy_avg_decay else ()), *STAT_NAMES, ENDED_BY)


@dataclass
class MemberRun:
    """What belongs to one member's run besides its slice of the batch: its run context (directory,
    log, clock, checkpoint), environment, NumPy stream and counters."""

    ctx: RunContext
    np_rng: np.random.Generator
    counters: dict = field(default_factory=lambda: {"interactions": 0, "episodes": 0, "updates": 0})
    stats_n: int = 0
    env: object = None
    obs: np.ndarray | None = None  # None: the next step starts an episode
    last_ckpt: int = 0

    @property
    def settings(self) -> RunSettings[DpigSettings]:
        return self.ctx.settings

    def ended_by(self) -> str:
        """"episodes" once the run has completed M episodes, else "max_interactions" once it has
        reached its cap, else "" (it goes on)."""
        if self.counters["episodes"] >= self.settings.method.episodes:
            return "episodes"
        return "max_interactions" if self.counters["interactions"] >= max_interactions(self.settings) else ""

    def done(self) -> bool:
        return bool(self.ended_by())

    def diverged(self, what: str) -> str:
        return (f"{self.ctx.tag}: non-finite {what} at interaction {self.counters['interactions']} "
                f"(update {self.counters['updates']}); last good checkpoint {self.ctx.checkpoint_path}")


def evaluate_policies(agent: DPIG, k: int, updates: int, run: RunSettings[DpigSettings]) -> list[list[float]]:
    """Returns of member k's evaluation episodes (``eval_episodes``, seeds from ``eval_seed``): its
    policy's, and its averaged policy's where it has one, their episodes stepped together."""
    acting = [agent.acting_policy(k)] + ([agent.averaged_policy(k, updates)] if agent.avg_decay else [])
    with torch.no_grad():
        act = stacked_actor([a.eval() for a in acting], run.method.leaky_slope, agent.products)
    played = rollout_stacked(run.task, act, len(acting), run.common.eval_episodes, run.common.eval_seed)
    return [[e.ret for e in episodes] for episodes in played]


def start_clocks(runs: Sequence[MemberRun]) -> None:
    for r in runs:
        r.ctx.clock.start()


def stop_clocks(runs: Sequence[MemberRun]) -> None:
    """The stretch since ``start_clocks``: its CPU time shared equally among ``runs``, the members that
    trained in it; its wall time counted in full for each."""
    for r in runs:
        r.ctx.clock.stop(share=1 / len(runs))


def train_batch(settings: Sequence[RunSettings[DpigSettings]], run_dirs: Sequence[Path], dataset: Dataset,
                performance: dict) -> None:
    """Run Algorithm 1 for the runs ``settings`` at once, each into its run directory, each resuming from
    its own checkpoint if it has one.

    A member that diverges (a NaN or inf in a loss or an action) stops, its last good checkpoint
    kept; the others go on, and ``TrainingDiverged`` naming each stopped member is raised once they
    have finished.
    """
    dpig, task = settings[0].method, settings[0].task
    spec, device = get_task(task), torch.device(settings[0].common.device)
    agent = build_agent(settings, dataset)
    runs = [MemberRun(RunContext(run, out, performance, extra_columns(dpig)), np.random.default_rng(run.seed))
            for run, out in zip(settings, run_dirs)]
    stats_sum = torch.zeros(len(runs), len(STAT_NAMES), device=device)

    def streams(k: int, r: MemberRun) -> RandomStreams:
        """Member k's random streams: its NumPy stream (action noise), its torch generator (the update's
        draws) and torch's global one."""
        return RandomStreams(r.np_rng, agent.generators[k])

    for k, r in enumerate(runs):
        ckpt = r.ctx.restore()
        if ckpt:
            agent.load_member_state_dict(k, ckpt["agent"])
            streams(k, r).restore(ckpt["rng"])
            r.counters, stats_sum[k], r.stats_n = ckpt["counters"], ckpt["stats_sum"].to(device), ckpt["stats_n"]
        r.last_ckpt = r.counters["interactions"]
    errors = []

    def log_row(k: int, r: MemberRun) -> None:
        means = (stats_sum[k] / r.stats_n).tolist() if r.stats_n else [float("nan")] * len(STAT_NAMES)
        extra = {**dict(zip(STAT_NAMES, means)), ENDED_BY: ""}
        returns, *averaged = evaluate_policies(agent, k, r.counters["updates"], r.settings)
        if averaged:  # the same episodes as the policy's
            mean = float(np.mean(averaged[0]))
            extra.update(return_mean_avg=mean, prr_avg=prr(mean, performance))
        r.ctx.log_row(r.counters, returns, **extra)
        stats_sum[k], r.stats_n = 0.0, 0

    def checkpoint(k: int, r: MemberRun) -> None:
        r.ctx.checkpoint({"agent": agent.member_state_dict(k), "rng": streams(k, r).capture(),
                          "counters": dict(r.counters), "stats_sum": stats_sum[k].cpu(), "stats_n": r.stats_n})
        r.last_ckpt = r.counters["interactions"]

    def finish(k: int, r: MemberRun) -> None:
        if r.ctx.log.rows[-1]["interactions"] != r.counters["interactions"]:
            log_row(k, r)
        r.ctx.log.rows[-1][ENDED_BY] = r.ended_by()
        r.ctx.save_policy(deterministic_policy_state(agent.acting_policy(k), dpig.policy_hidden, dpig.leaky_slope))
        if agent.avg_decay:
            r.ctx.save_policy(deterministic_policy_state(agent.averaged_policy(k, r.counters["updates"]),
                                                         dpig.policy_hidden, dpig.leaky_slope), AVERAGED_POLICY)
        r.ctx.finish()

    def leave(gone: dict[int, str]) -> None:
        """Take the members ``gone`` (index -> why) out of the batch; a reason is an error."""
        nonlocal runs, stats_sum
        for k, why in gone.items():
            if runs[k].env is not None:
                runs[k].env.close()
            if why:
                errors.append(why)
                print(f"[{runs[k].ctx.tag}] stopped: {why}", file=sys.stderr, flush=True)
        if gone:
            keep = [k for k in range(len(runs)) if k not in gone]
            if keep:
                agent.keep(keep)
            runs, stats_sum = [runs[k] for k in keep], stats_sum[keep]

    for k, r in enumerate(runs):
        if not r.ctx.log.rows:
            log_row(k, r)
    for k, r in enumerate(runs):
        if r.done():  # killed after its last checkpoint, before it finished
            finish(k, r)
    leave({k: "" for k, r in enumerate(runs) if r.done()})
    for r in runs:
        r.env = make_env(task)
    start_clocks(runs)
    while runs:
        for r in runs:
            if r.obs is None:
                r.obs, _ = r.env.reset(seed=r.settings.seed * 1_000_000 + TRAIN_SEED_OFFSET + r.counters["episodes"])
        states, actions = agent.act(np.stack([r.obs for r in runs]))
        if dpig.action_noise > 0:
            noise = np.stack([r.np_rng.normal(0.0, dpig.action_noise, size=spec.act_dim) for r in runs])
            actions = torch.clamp(actions + torch.as_tensor(noise.astype(np.float32), device=device),
                                  -spec.action_bound, spec.action_bound)
        actions_np = actions.cpu().numpy()
        bad = {k: r.diverged("action") for k, r in enumerate(runs) if not np.isfinite(actions_np[k]).all()}
        if bad:
            stop_clocks(runs)
            keep = [k for k in range(len(runs)) if k not in bad]
            states, actions, actions_np = states[keep], actions[keep], actions_np[keep]
            leave(bad)
            start_clocks(runs)
            if not runs:
                break
        ended = []
        for k, r in enumerate(runs):
            r.obs, _, terminated, truncated, _ = r.env.step(actions_np[k])
            ended.append(terminated or truncated)
            r.counters["interactions"] += 1
            r.counters["episodes"] += ended[k]
            if ended[k]:
                r.obs = None
        agent.buffer.add(states, actions)  # Algorithm 1, line 10: the pair (s_t, a_t)
        stats = agent.update()
        stats_sum += stats
        for r in runs:
            r.counters["updates"] += 1
            r.stats_n += 1
        bad = {}
        if not torch.isfinite(stats).all():
            for k, finite in enumerate(torch.isfinite(stats).tolist()):
                if not all(finite):
                    bad[k] = runs[k].diverged(", ".join(n for n, f in zip(STAT_NAMES, finite) if not f))
        due_ckpt = [ended[k] and r.counters["interactions"] - r.last_ckpt >= dpig.checkpoint_every
                    for k, r in enumerate(runs)]
        due_log = [r.ctx.eval_due(r.counters["interactions"] - 1, r.counters["interactions"]) for r in runs]
        if not (bad or any(due_ckpt) or any(due_log) or any(r.done() for r in runs)):
            continue
        stop_clocks(runs)  # evaluation and checkpoints are not training
        for k, r in enumerate(runs):
            if k in bad:
                continue
            if due_log[k]:
                log_row(k, r)
            if due_ckpt[k]:
                checkpoint(k, r)
            if r.done():
                finish(k, r)
        leave({**{k: "" for k, r in enumerate(runs) if r.done() and k not in bad}, **bad})
        start_clocks(runs)
    if errors:
        raise TrainingDiverged("; ".join(errors))
