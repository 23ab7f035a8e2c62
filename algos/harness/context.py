"""The run context: what every method's run leaves to the harness.

A method is its algorithm and its networks. ``RunContext`` owns the rest of a run directory's life:
resuming from ``checkpoint.pt`` (written atomically), the evaluation schedule, the training clock, and
``log.csv`` (with ``progress.csv`` while the run goes on, superseding a committed ``partial_log.csv``).

A checkpoint is the method's state with the context's own keys added: ``rows`` (the log so far) and
``clock`` (training CPU and wall seconds so far). The method's state holds its random streams as
``RandomStreams`` captures them; its final policy goes to ``policy.pt`` through ``save_policy``, as
atomically as the checkpoint.
"""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn

from algos.core.files import CHECKPOINT, PARTIAL_LOG, atomic_write_text, save_checkpoint
from algos.core.performance import prr
from algos.core.settings import RunSettings
from algos.data.experts import rollout_returns
from algos.harness.networks import module_actor

LOG_COLUMNS = ("interactions", "episodes", "updates", "cpu_time_s", "wall_time_s", "return_mean",
               "return_std", "prr")
TIMING_COLUMNS = ("cpu_time_s", "wall_time_s")
COUNTERS = ("interactions", "episodes", "updates")
TRAIN_SEED_OFFSET = 10_000  # training episode e of seed k resets with seed k * 1_000_000 + offset + e
POLICY = "policy.pt"  # a finished run's final policy, read back by its method's ``load_policy``


class TrainingClock:
    """A run's training time: process CPU time and wall time between ``start()`` and ``stop()``.

    Time outside those stretches (evaluation, checkpoints) is not counted. When K runs train together
    in one process (a batch), each stops its clock with ``share = 1 / K``: it is charged that share of
    the stretch's CPU time and all of its wall time.
    """

    def __init__(self, cpu_s: float = 0.0, wall_s: float = 0.0):
        self.cpu_s, self.wall_s = cpu_s, wall_s
        self._since: tuple[float, float] | None = None

    @property
    def running(self) -> bool:
        return self._since is not None

    def start(self) -> None:
        self._since = (time.process_time(), time.perf_counter())

    def stop(self, share: float = 1.0) -> None:
        if self._since is not None:
            cpu0, wall0 = self._since
            self.cpu_s += share * (time.process_time() - cpu0)
            self.wall_s += time.perf_counter() - wall0
            self._since = None

    def read(self) -> tuple[float, float]:
        """(CPU seconds, wall seconds) so far, the current stretch included at a full share."""
        if self._since is None:
            return self.cpu_s, self.wall_s
        cpu0, wall0 = self._since
        return self.cpu_s + time.process_time() - cpu0, self.wall_s + time.perf_counter() - wall0


class RunLog:
    """Rows of ``log.csv`` (one per evaluation), kept in memory and in the checkpoint.

    ``progress.csv`` mirrors the rows while a run goes on; ``log.csv`` is written once, atomically, at
    the end, so a half-finished run never passes for a finished one. It supersedes the
    ``partial_log.csv`` committed for the run while it was unfinished (``algos.core.files.PARTIAL_LOG``).
    """

    def __init__(self, run_dir: Path, extra_columns: Sequence[str], rows: list[dict] | None = None):
        self.run_dir, self.columns = run_dir, (*LOG_COLUMNS, *extra_columns)
        self.rows: list[dict] = rows or []

    def _csv(self) -> str:
        out = io.StringIO()
        writer = csv.DictWriter(out, fieldnames=self.columns, lineterminator="\n")
        writer.writeheader()
        writer.writerows(self.rows)
        return out.getvalue()

    def append(self, row: dict) -> None:
        missing = set(self.columns) - set(row)
        if missing:
            raise KeyError(f"log row lacks columns {sorted(missing)}")
        self.rows.append({k: row[k] for k in self.columns})
        atomic_write_text(self.run_dir / "progress.csv", self._csv())

    def finish(self) -> None:
        atomic_write_text(self.run_dir / "log.csv", self._csv())
        for stale in ("progress.csv", PARTIAL_LOG):
            (self.run_dir / stale).unlink(missing_ok=True)


class RunContext:
    """One run directory as its method sees it.

    :param settings: the run's settings (of its ``config.yaml``).
    :param extra_columns: the method's ``log.csv`` columns after the shared ``LOG_COLUMNS``.

    A batch of runs in one process stops its members' clocks itself, each with its share of the CPU
    time (the Ours family's batch trainer), before it evaluates or checkpoints them.
    """

    def __init__(self, settings: RunSettings, run_dir: Path, performance: dict, extra_columns: Sequence[str]):
        self.settings, self.run_dir, self.performance = settings, Path(run_dir), performance
        self.tag = f"{settings.algo} {settings.task} ds{settings.ds} seed{settings.seed}"
        self.log, self.clock = RunLog(self.run_dir, extra_columns), TrainingClock()
        self._last = (0, 0.0)  # (interactions or updates, wall seconds) at the last row: the printed rate

    @property
    def checkpoint_path(self) -> Path:
        return self.run_dir / CHECKPOINT

    def restore(self) -> dict | None:
        """The method's state from ``checkpoint.pt``, the log rows and clock put back; None if the run
        starts afresh."""
        if not self.checkpoint_path.exists():
            return None
        state = torch.load(self.checkpoint_path, weights_only=False)
        self.log.rows = state["rows"]
        self.clock = TrainingClock(*state["clock"])
        last = self.log.rows[-1] if self.log.rows else {}
        self._last = (last.get("interactions") or last.get("updates", 0), self.clock.wall_s)
        print(f"[{self.tag}] resuming at {last.get('interactions', 0)} interactions", flush=True)
        return state

    @contextmanager
    def not_training(self) -> Iterator[None]:
        """Inside the block the clock stands still (a clock that was not running is left so)."""
        running = self.clock.running
        self.clock.stop()
        try:
            yield
        finally:
            if running:
                self.clock.start()

    def eval_due(self, before: int, after: int) -> bool:
        """Whether an evaluation falls due between ``before`` and ``after`` interactions: every
        ``eval_every`` interactions."""
        every = self.settings.common.eval_every
        return before // every != after // every

    def next_eval(self, interactions: int, total: int) -> int:
        """The interaction count of the next scheduled evaluation after ``interactions`` (at most ``total``)."""
        every = self.settings.common.eval_every
        return min((interactions // every + 1) * every, total)

    def evaluate(self, act: Callable[[np.ndarray], np.ndarray] | nn.Module,
                 device: torch.device | None = None) -> list[float]:
        """Returns of the run's evaluation episodes (``eval_episodes``, seeds from ``eval_seed``) of ``act``:
        obs -> action, or a torch policy of raw observations (evaluated in eval mode)."""
        task, common = self.settings.task, self.settings.common
        with self.not_training():
            if isinstance(act, nn.Module):
                return evaluate(task, act, common.eval_episodes, common.eval_seed, device)
            return rollout_returns(task, act, common.eval_episodes, common.eval_seed)

    def log_row(self, counters: dict, returns: Sequence[float], **extra) -> None:
        """Append a ``log.csv`` row: ``counters`` (interactions, episodes, updates), the training time so
        far, the returns' mean, std and PRR, and the method's ``extra`` columns."""
        with self.not_training():
            cpu_s, wall_s = self.clock.read()
            mean = float(np.mean(returns))
            self.log.append({**{k: counters[k] for k in COUNTERS}, "cpu_time_s": round(cpu_s, 3),
                             "wall_time_s": round(wall_s, 3), "return_mean": mean,
                             "return_std": float(np.std(returns)), "prr": prr(mean, self.performance), **extra})
        count, unit = ((counters["interactions"], "interactions/s") if counters["interactions"]
                       else (counters["updates"], "updates/s"))
        rate = (count - self._last[0]) / max(wall_s - self._last[1], 1e-9)
        self._last = (count, wall_s)
        print(f"[{self.tag}] interactions {counters['interactions']:>8d}  return {mean:9.2f}  "
              f"PRR {prr(mean, self.performance):6.3f}  {unit} {rate:7.1f}", flush=True)

    def checkpoint(self, state: dict) -> None:
        """Write ``state`` (the method's) with the log rows and the clock, atomically."""
        with self.not_training():
            save_checkpoint({**state, "rows": self.log.rows, "clock": (self.clock.cpu_s, self.clock.wall_s)},
                            self.checkpoint_path)

    def save_policy(self, state: dict, name: str = POLICY) -> None:
        """Write the final policy ``state`` (what the method's ``load_policy`` reads) to ``name`` in the run
        directory, atomically: a kill during the write leaves no half-written policy, and the rerun
        resumes from the checkpoint."""
        with self.not_training():
            save_checkpoint(state, self.run_dir / name)

    def finish(self) -> None:
        """The run is over (its policy written): ``log.csv`` written, the checkpoint removed."""
        self.log.finish()
        self.checkpoint_path.unlink(missing_ok=True)


def evaluate(task: str, policy: nn.Module, episodes: int, seed: int, device: torch.device | None) -> list[float]:
    """Returns of ``episodes`` deterministic episodes of ``policy`` (raw obs in), seeds seed + i."""
    was_training = policy.training
    policy.eval()
    returns = rollout_returns(task, module_actor(policy, device), episodes, seed)
    policy.train(was_training)
    return returns


@contextmanager
def float_mode(flush_denormal: bool) -> Iterator[None]:
    """Inside the block, float values below 1.2e-38 are (or are not) flushed to zero: in torch and,
    since the flag is the CPU thread's, in MuJoCo and NumPy too. Outside it, they are kept."""
    torch.set_flush_denormal(flush_denormal)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


@dataclass(frozen=True)
class RandomStreams:
    """The random streams a run draws from, captured into its checkpoint and put back when it resumes, so
    that the resumed run draws what an uninterrupted one draws.

    Torch's global generator always; where the run has them, its own NumPy generator ``np_rng`` and torch
    ``generator``; NumPy's global (legacy) generator where the libraries it uses draw from it
    (``numpy_global``: SB3's buffers sample with it). A state holds the keys ``torch_global``, and
    ``numpy``, ``torch`` and ``numpy_global`` for the streams the run has.
    """

    np_rng: np.random.Generator | None = None
    generator: torch.Generator | None = None
    numpy_global: bool = False

    def _streams(self) -> dict[str, tuple[Callable[[], object], Callable[[object], None]]]:
        """Each stream's key in a state -> (read its state, set its state)."""
        streams = {"torch_global": (torch.get_rng_state, torch.set_rng_state)}
        if self.np_rng is not None:
            bits = self.np_rng.bit_generator
            streams["numpy"] = (lambda: bits.state, lambda state: setattr(bits, "state", state))
        if self.generator is not None:
            streams["torch"] = (self.generator.get_state, self.generator.set_state)
        if self.numpy_global:
            streams["numpy_global"] = (np.random.get_state, np.random.set_state)
        return streams

    def capture(self) -> dict:
        """The streams' states now (for the method's checkpoint)."""
        return {key: read() for key, (read, _) in self._streams().items()}

    def restore(self, state: dict) -> None:
        """Put back the streams' states that ``capture`` returned (read back from a checkpoint)."""
        streams = self._streams()
        missing = sorted(set(streams) - set(state))
        if missing:
            raise KeyError(f"the checkpoint's random state lacks {missing} (it holds {sorted(state)}): it was "
                           f"written for other random streams than this run draws from")
        for key, (_, put) in streams.items():
            put(state[key])
