"""What every imitation method shares: networks, the replay buffer, evaluation and the run log."""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from algos.experts import rollout_returns
from algos.io import PARTIAL_LOG, atomic_write_text

LOG_COLUMNS = ("interactions", "episodes", "updates", "cpu_time_s", "wall_time_s", "return_mean",
               "return_std", "prr")
TIMING_COLUMNS = ("cpu_time_s", "wall_time_s")


def mlp(in_dim: int, hidden: Sequence[int], out_dim: int, leaky_slope: float) -> nn.Sequential:
    """Leaky-ReLU perceptron, Xavier (Glorot) uniform weights and zero biases (Appendix B)."""
    layers: list[nn.Module] = []
    for width in hidden:
        layers += [nn.Linear(in_dim, width), nn.LeakyReLU(leaky_slope, inplace=leaky_slope > 0)]
        in_dim = width
    layers.append(nn.Linear(in_dim, out_dim))
    for layer in layers:
        if isinstance(layer, nn.Linear):
            nn.init.xavier_uniform_(layer.weight)
            nn.init.zeros_(layer.bias)
    return nn.Sequential(*layers)


def tanh_mlp(in_dim: int, hidden: Sequence[int], out_dim: int) -> nn.Sequential:
    """tanh perceptron with PyTorch's default initialisation (the GAIL and MGAIL networks)."""
    layers: list[nn.Module] = []
    for width in hidden:
        layers += [nn.Linear(in_dim, width), nn.Tanh()]
        in_dim = width
    return nn.Sequential(*layers, nn.Linear(in_dim, out_dim))


class BoundedPolicy(nn.Module):
    """A policy whose mean action is tanh(net(s)) scaled to the box [low, high] (act_dim,)."""

    def __init__(self, low: np.ndarray, high: np.ndarray):
        super().__init__()
        low_t, high_t = torch.as_tensor(low, dtype=torch.float32), torch.as_tensor(high, dtype=torch.float32)
        self.register_buffer("act_center", (high_t + low_t) / 2)
        self.register_buffer("act_scale", (high_t - low_t) / 2)

    def squash(self, x: torch.Tensor) -> torch.Tensor:
        """(B, act_dim) pre-activations -> actions inside the box."""
        return self.act_center + self.act_scale * torch.tanh(x)


class DeterministicPolicy(BoundedPolicy):
    """The paper's DPN: state (B, obs_dim) -> action (B, act_dim), tanh scaled to the action bounds."""

    def __init__(self, obs_dim: int, act_dim: int, hidden: Sequence[int], leaky_slope: float,
                 low: np.ndarray, high: np.ndarray):
        super().__init__(low, high)
        self.net = mlp(obs_dim, hidden, act_dim, leaky_slope)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.squash(self.net(obs))


def obs_stats(mode: str, expert_states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(mean, std) of an ``obs_norm`` mode: ``none`` gives (0, 1); ``expert`` the expert data's mean and
    std (std floored at 1e-6). ``expert_states``: (n, obs_dim)."""
    dim = expert_states.shape[1]
    if mode == "none":
        return np.zeros(dim), np.ones(dim)
    return expert_states.mean(0), np.maximum(expert_states.std(0), 1e-6)


def expert_pairs(dataset, subsample: int) -> tuple[np.ndarray, np.ndarray]:
    """Expert pairs, every ``subsample``-th step of each trajectory (Ho & Ermon's pipeline)."""
    states = np.concatenate([t.obs[:-1][::subsample] for t in dataset.trajectories])
    actions = np.concatenate([t.acts[::subsample] for t in dataset.trajectories])
    return states, actions


class ObsNormalizer(nn.Module):
    """Fixed standardisation s -> (s - mean) / std; identity for raw observations."""

    def __init__(self, mean: np.ndarray, std: np.ndarray):
        super().__init__()
        self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(std, dtype=torch.float32))

    @classmethod
    def from_config(cls, mode: str, expert_states: np.ndarray) -> ObsNormalizer:
        return cls(*obs_stats(mode, expert_states))

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return (obs - self.mean) / self.std


BF16_FLAGS = {"x86_64": ("avx512_bf16", "amx_bf16"), "aarch64": ("bf16",)}  # /proc/cpuinfo flags


def bfloat16_missing(device: str, cpuinfo: str | None = None) -> str | None:
    """None where ``device`` multiplies bfloat16 matrices natively, else what it lacks, in words.

    CPU: an x86 CPU needs AVX512_BF16 or AMX-BF16, an Arm CPU the BF16 extension (the flags of
    ``/proc/cpuinfo``, or ``cpuinfo``'s text); CUDA: compute capability 8 or newer.
    """
    if device == "cuda":
        return None if torch.cuda.is_bf16_supported(including_emulation=False) else "this GPU has none (compute capability below 8)"
    import platform

    machine = platform.machine()
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text()
        except OSError:
            cpuinfo = ""
    flags = set(cpuinfo.replace(":", " ").split())
    wanted = BF16_FLAGS.get(machine, BF16_FLAGS["x86_64"])
    if flags & set(wanted):
        return None
    return f"this CPU ({machine}) has none of the instruction sets {' or '.join(w.upper() for w in wanted)}"


PRODUCTS = {"float32": torch.float32, "bfloat16": torch.bfloat16}  # common.precision -> the products' dtype


class LowpLinear(nn.Linear):
    """A linear layer whose product takes bfloat16 (or another dtype's) operands and gives float32,
    the bias added in float32: how a ``common.precision: bfloat16`` run's policy acts."""

    products: torch.dtype = torch.bfloat16

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.linear(x.to(self.products), self.weight.to(self.products)).float() + self.bias


def lowp_products(module: nn.Module, products: torch.dtype) -> nn.Module:
    """``module`` with its linear layers' products in ``products`` (unchanged for float32)."""
    if products == torch.float32:
        return module
    for layer in module.modules():
        if type(layer) is nn.Linear:
            layer.__class__ = LowpLinear
            layer.products = products
    return module


def save_deterministic_policy(path: Path, acting: nn.Sequential, hidden: Sequence[int],
                              leaky_slope: float) -> None:
    """Write ``policy.pt`` for an ``ObsNormalizer`` + ``DeterministicPolicy`` pair (DPIG and BC)."""
    policy = acting[1]
    torch.save({"policy": acting.state_dict(), "obs_dim": policy.net[0].in_features,
                "act_dim": policy.net[-1].out_features, "hidden": list(hidden), "leaky_slope": leaky_slope},
               path)


def load_deterministic_policy(run_dir: Path, cfg: dict | None = None):
    """obs -> action (NumPy) of the ``policy.pt`` that a DPIG or BC run wrote, as evaluation acts."""
    saved = torch.load(run_dir / "policy.pt", weights_only=False)
    obs_dim, act_dim = saved["obs_dim"], saved["act_dim"]
    placeholder = np.zeros(act_dim, dtype=np.float32)  # the state dict holds the normaliser and the bounds
    acting = nn.Sequential(ObsNormalizer(np.zeros(obs_dim), np.ones(obs_dim)),
                           DeterministicPolicy(obs_dim, act_dim, saved["hidden"], saved["leaky_slope"],
                                               placeholder, placeholder))
    acting.load_state_dict(saved["policy"])
    precision = (cfg or {}).get("precision", "float32")
    return module_actor(lowp_products(acting, PRODUCTS[precision]).eval())


def module_actor(policy: nn.Module, device: torch.device | None = None):
    """obs (obs_dim,) -> action (act_dim,) as NumPy, by a torch ``policy`` of raw observations."""

    @torch.no_grad()
    def act(obs: np.ndarray) -> np.ndarray:
        return policy(torch.as_tensor(obs, dtype=torch.float32, device=device)).cpu().numpy()

    return act


class ReplayBuffer:
    """The FIFO buffers of state-action pairs of K runs trained as a batch (``algos.dpig``):
    (K, capacity, dim) tensors on ``device``; run k's filled part is its first ``sizes[k]`` rows, and
    its oldest pair is overwritten first."""

    def __init__(self, members: int, capacity: int, obs_dim: int, act_dim: int, device: torch.device):
        self.capacity, self.sizes, self.nexts = capacity, [0] * members, [0] * members
        self.states = torch.zeros(members, capacity, obs_dim, device=device)
        self.actions = torch.zeros(members, capacity, act_dim, device=device)

    def add(self, states: torch.Tensor, actions: torch.Tensor) -> None:
        """One pair per member: ``states`` (K, obs_dim), ``actions`` (K, act_dim)."""
        rows = torch.arange(len(self.sizes), device=states.device)
        at = torch.tensor(self.nexts, device=states.device)
        self.states[rows, at], self.actions[rows, at] = states, actions
        self.nexts = [(i + 1) % self.capacity for i in self.nexts]
        self.sizes = [min(s + 1, self.capacity) for s in self.sizes]

    def keep(self, members: list[int]) -> None:
        self.states, self.actions = self.states[members], self.actions[members]
        self.sizes, self.nexts = [self.sizes[k] for k in members], [self.nexts[k] for k in members]

    def member_state_dict(self, k: int) -> dict:
        size = self.sizes[k]
        return {"states": self.states[k, :size].cpu(), "actions": self.actions[k, :size].cpu(),
                "size": size, "next": self.nexts[k]}

    def load_member(self, k: int, state: dict) -> None:
        self.sizes[k], self.nexts[k] = state["size"], state["next"]
        self.states[k, :state["size"]] = state["states"].to(self.states.device)
        self.actions[k, :state["size"]] = state["actions"].to(self.actions.device)


class TrainingClock:
    """Process CPU time and wall time spent training; time between ``pause()`` and ``resume()``
    (evaluation, checkpoints) is not counted."""

    def __init__(self, cpu_s: float = 0.0, wall_s: float = 0.0):
        self.cpu_s, self.wall_s, self._paused = cpu_s, wall_s, False
        self._cpu0, self._wall0 = time.process_time(), time.perf_counter()

    def read(self) -> tuple[float, float]:
        if self._paused:
            return self.cpu_s, self.wall_s
        return (self.cpu_s + time.process_time() - self._cpu0,
                self.wall_s + time.perf_counter() - self._wall0)

    def pause(self) -> None:
        self.cpu_s, self.wall_s = self.read()
        self._paused = True

    def resume(self) -> None:
        self._paused = False
        self._cpu0, self._wall0 = time.process_time(), time.perf_counter()


def evaluate(task: str, policy: nn.Module, episodes: int, seed: int, device: torch.device) -> list[float]:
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


def prr(return_mean: float, performance: dict) -> float:
    """Performance recovery rate (C - C_random) / (C_expert - C_random) from ``performance.json``."""
    random_mean, expert_mean = performance["random"]["mean"], performance["expert"]["mean"]
    return (return_mean - random_mean) / (expert_mean - random_mean)


class RunLog:
    """Rows of ``log.csv`` (one per evaluation), kept in memory and in the checkpoint.

    ``progress.csv`` mirrors the rows while a run goes on; ``log.csv`` is written once, atomically, at
    the end, so a half-finished run never passes for a finished one. It supersedes the
    ``partial_log.csv`` that an earlier stop may have left (``algos.io.PARTIAL_LOG``).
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

    def append(self, row: dict, tag: str, rate: float, rate_name: str = "updates/s") -> None:
        missing = set(self.columns) - set(row)
        if missing:
            raise KeyError(f"log row lacks columns {sorted(missing)}")
        self.rows.append({k: row[k] for k in self.columns})
        atomic_write_text(self.run_dir / "progress.csv", self._csv())
        print(f"[{tag}] interactions {row['interactions']:>8d}  return {row['return_mean']:9.2f}  "
              f"PRR {row['prr']:6.3f}  {rate_name} {rate:7.1f}", flush=True)

    def finish(self) -> None:
        atomic_write_text(self.run_dir / "log.csv", self._csv())
        for stale in ("progress.csv", PARTIAL_LOG):
            (self.run_dir / stale).unlink(missing_ok=True)


def rng_state(np_rng: np.random.Generator, generator: torch.Generator) -> dict:
    return {"numpy": np_rng.bit_generator.state, "torch": generator.get_state(),
            "torch_global": torch.get_rng_state()}


def set_rng_state(state: dict, np_rng: np.random.Generator, generator: torch.Generator) -> None:
    np_rng.bit_generator.state = state["numpy"]
    generator.set_state(state["torch"])
    torch.set_rng_state(state["torch_global"])
