"""TRPO experts (the paper's Section 4.1): resumable training, loading, and evaluation.

An expert directory ``experts/<task>/`` holds

- ``model.zip``: the sb3-contrib TRPO model;
- ``vecnormalize.pkl``: its VecNormalize statistics (the policy acts on normalised observations);
- ``training_log.csv``: one row per TRPO rollout (timesteps, episode return, steps/s);
- ``selection_log.csv``: the deterministic return after each chunk; with ``select_episodes`` > 0 the
  chunk that scored best is the expert (model selection as rl-baselines3-zoo's EvalCallback does);
- ``train_config.yaml``: the settings it was trained with;
- ``performance.json``: expert and uniform-random returns (mean, std, n, seeds): our Table 2.

While training, ``checkpoint/`` holds the model and statistics of the last finished chunk.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import torch
import yaml

from algos.core.files import atomic_write_text
from algos.core.performance import MODEL_FILE, PERF_FILE, STATS_FILE, ExpertFileError, expert_hash
from algos.core.tasks import get_task, make_env

LOG_FILE = "training_log.csv"
SELECTION_FILE = "selection_log.csv"
LOG_COLUMNS = ("timesteps", "episodes", "ep_return_mean", "ep_len_mean", "steps_per_s", "wall_time_s")


def expert_settings(task: str, path: Path | str = "config/experts.yaml", **overrides: Any) -> dict:
    """The TRPO settings of ``task``: the file's defaults, its per-task keys, then ``overrides``."""
    spec = yaml.safe_load(Path(path).read_text())
    get_task(task)
    settings = {**spec["defaults"], **(spec["tasks"].get(task) or {}), **overrides}
    unknown = set(settings) - set(spec["defaults"])
    if unknown:
        raise ValueError(f"{path}: unknown expert setting(s) {sorted(unknown)} for task {task!r}")
    return settings


def evaluation_settings(path: Path | str = "config/experts.yaml") -> dict:
    return dict(yaml.safe_load(Path(path).read_text())["evaluation"])


def _vec_env(task: str, n_envs: int, seed: int):
    from stable_baselines3.common.env_util import make_vec_env

    return make_vec_env(get_task(task).env_id, n_envs=n_envs, seed=seed)


class _ProgressLog:
    """Append one CSV row per TRPO rollout and print a progress line."""

    def __init__(self, path: Path, task: str):
        self.path, self.task = path, task
        self.t0, self.steps0, self.episodes = time.perf_counter(), None, 0
        if not path.exists():
            path.write_text(",".join(LOG_COLUMNS) + "\n")

    def truncate_after(self, timesteps: int) -> None:
        """Drop rows logged after ``timesteps`` (a run killed mid-chunk logs rows it will redo)."""
        lines = self.path.read_text().splitlines()
        kept = [lines[0]] + [ln for ln in lines[1:] if int(ln.split(",")[0]) <= timesteps]
        self.path.write_text("\n".join(kept) + "\n")
        self.episodes = int(kept[-1].split(",")[1]) if len(kept) > 1 else 0

    def callback(self):
        from stable_baselines3.common.callbacks import BaseCallback

        log = self

        class _Callback(BaseCallback):
            def _on_step(self) -> bool:
                log.episodes += int(np.sum(self.locals["dones"]))
                return True

            def _on_rollout_end(self) -> None:
                log.write(self.model)

        return _Callback()

    def write(self, model) -> None:
        now = time.perf_counter()
        if self.steps0 is None:
            self.steps0 = model.num_timesteps - model.n_steps * model.n_envs
        rate = (model.num_timesteps - self.steps0) / max(now - self.t0, 1e-9)
        infos = list(model.ep_info_buffer)
        ret = float(np.mean([e["r"] for e in infos])) if infos else float("nan")
        length = float(np.mean([e["l"] for e in infos])) if infos else float("nan")
        row = (model.num_timesteps, self.episodes, f"{ret:.4f}", f"{length:.1f}", f"{rate:.1f}",
               f"{now - self.t0:.1f}")
        with self.path.open("a") as f:
            f.write(",".join(map(str, row)) + "\n")
        print(f"[expert {self.task}] steps {model.num_timesteps:>8d}  return {ret:9.2f}  "
              f"steps/s {rate:7.1f}", flush=True)


def train_expert(task: str, out: Path | str, settings: dict, seed: int = 0, threads: int = 1) -> Path:
    """Train (or resume training) a TRPO expert of ``task`` into ``out``; return ``out``.

    Training runs in chunks of ``settings['chunk_timesteps']``; after each chunk the model and its
    VecNormalize statistics are saved to ``out/checkpoint``. Rerunning after a kill continues from the
    last chunk (the environments restart from a seeded reset there, so a resumed expert is not bitwise
    the one an uninterrupted run gives; an uninterrupted run with the same seed and threads is). A
    finished expert is left alone unless ``total_timesteps`` was raised, in which case it trains on
    from the kept expert (with model selection: the best chunk, rescored so that it competes with the
    new chunks).
    """
    from sb3_contrib import TRPO
    from stable_baselines3.common.logger import Logger
    from stable_baselines3.common.vec_env import VecNormalize

    out = Path(out)
    ckpt = out / "checkpoint"
    out.mkdir(parents=True, exist_ok=True)
    torch.set_num_threads(threads)
    total, chunk = int(settings["total_timesteps"]), int(settings["chunk_timesteps"])
    rollout = settings["n_envs"] * settings["n_steps"]
    if chunk % rollout:
        raise ValueError(f"chunk_timesteps {chunk} is not a multiple of n_envs * n_steps = {rollout}")
    log = _ProgressLog(out / LOG_FILE, task)
    hyper = {k: settings[k] for k in ("n_steps", "batch_size", "gamma", "gae_lambda", "cg_max_steps",
                                      "cg_damping", "n_critic_updates", "learning_rate", "target_kl")}
    # Resume from the last chunk, or extend a finished expert whose budget was raised.
    source = ckpt if (ckpt / MODEL_FILE).exists() else out if (out / MODEL_FILE).exists() else None
    if source is not None:
        venv = VecNormalize.load(str(source / STATS_FILE), _vec_env(task, settings["n_envs"], seed))
        model = TRPO.load(source / MODEL_FILE, env=venv, device="cpu")
        if source == out and model.num_timesteps >= total:
            print(f"[expert {task}] {out / MODEL_FILE} has {model.num_timesteps} steps; nothing to do")
            return out
        log.truncate_after(model.num_timesteps)
        print(f"[expert {task}] resuming at {model.num_timesteps} steps")
        if source == out and settings["select_episodes"]:  # the kept expert competes with the new chunks
            _keep_if_best(task, model, venv, ckpt, settings, out / SELECTION_FILE)
    else:
        log.truncate_after(0)
        venv = VecNormalize(_vec_env(task, settings["n_envs"], seed))
        model = TRPO("MlpPolicy", venv, seed=seed, device="cpu",
                     policy_kwargs={"net_arch": list(settings["net_arch"]),
                                    "log_std_init": settings["log_std_init"]}, **hyper)
    atomic_write_text(out / "train_config.yaml",
                      yaml.safe_dump({"task": task, "seed": seed, "threads": threads, **settings}))
    model.set_logger(Logger(folder=None, output_formats=[]))
    while model.num_timesteps < total:
        model.learn(min(chunk, total - model.num_timesteps), reset_num_timesteps=False,
                    callback=log.callback())
        ckpt.mkdir(exist_ok=True)
        model.save(ckpt / MODEL_FILE)
        venv.save(str(ckpt / STATS_FILE))
        if settings["select_episodes"]:
            _keep_if_best(task, model, venv, ckpt, settings, out / SELECTION_FILE)
    if settings["select_episodes"]:  # the chunk with the best deterministic return is the expert
        shutil.copy(ckpt / f"best_{MODEL_FILE}", out / MODEL_FILE)
        shutil.copy(ckpt / f"best_{STATS_FILE}", out / STATS_FILE)
    else:
        model.save(out / MODEL_FILE)
        venv.save(str(out / STATS_FILE))
    shutil.rmtree(ckpt, ignore_errors=True)
    return out


def _keep_if_best(task: str, model, venv, ckpt: Path, settings: dict, selection_log: Path) -> None:
    """Score the policy after a chunk (deterministic, ``select_episodes`` episodes with their own seeds)
    and keep it in ``ckpt`` if it beats the best so far; one row per chunk in ``selection_log``."""
    rms = venv.obs_rms
    expert = Expert(model, rms.mean.copy(), rms.var.copy(), float(venv.clip_obs), float(venv.epsilon))
    score = float(np.mean(rollout_returns(task, expert.act, settings["select_episodes"],
                                          settings["select_seed"])))
    best_file = ckpt / "best.json"
    best = json.loads(best_file.read_text()) if best_file.exists() else None
    if selection_log.exists():  # drop rows a killed run logged after its last checkpoint
        rows = [r for r in selection_log.read_text().splitlines()[1:] if int(r.split(",")[0]) < model.num_timesteps]
    else:
        rows = []
    rows.append(f"{model.num_timesteps},{score:.4f}")
    atomic_write_text(selection_log, "timesteps,deterministic_return\n" + "\n".join(rows) + "\n")
    if best is None or score > best["return"]:
        model.save(ckpt / f"best_{MODEL_FILE}")
        venv.save(str(ckpt / f"best_{STATS_FILE}"))
        atomic_write_text(best_file, json.dumps({"timesteps": model.num_timesteps, "return": score}))
    print(f"[expert {task}] steps {model.num_timesteps:>8d}  deterministic return {score:9.2f}  "
          f"(best {max(score, best['return']) if best else score:.2f})", flush=True)


@dataclass
class Expert:
    """A trained expert acting on raw observations.

    :param model: the TRPO model.
    :param obs_mean: VecNormalize observation mean, shape (obs_dim,).
    :param obs_var: VecNormalize observation variance, shape (obs_dim,).
    :param clip_obs: VecNormalize's clipping bound.
    :param epsilon: VecNormalize's epsilon.
    """

    model: Any
    obs_mean: np.ndarray
    obs_var: np.ndarray
    clip_obs: float
    epsilon: float

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        z = (obs - self.obs_mean) / np.sqrt(self.obs_var + self.epsilon)
        return np.clip(z, -self.clip_obs, self.clip_obs).astype(np.float32)

    def act(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        """Action for raw observation(s) ``obs`` (obs_dim,) or (n, obs_dim), clipped to the bounds."""
        action, _ = self.model.predict(self.normalize(obs), deterministic=deterministic)
        space = self.model.action_space
        return np.clip(action, space.low, space.high)


def load_expert(path: Path | str) -> Expert:
    """Load ``path/model.zip`` and ``path/vecnormalize.pkl``; a missing file is a clear error."""
    import pickle

    from sb3_contrib import TRPO

    path = Path(path)
    for name in (MODEL_FILE, STATS_FILE):
        if not (path / name).is_file():
            raise ExpertFileError(f"expert file {path / name} is missing; train it with "
                                  f"`python -m algos expert --task <task> --out {path}`")
    model = TRPO.load(path / MODEL_FILE, device="cpu")
    with (path / STATS_FILE).open("rb") as f:
        stats = pickle.load(f)
    return Expert(model, stats.obs_rms.mean.copy(), stats.obs_rms.var.copy(),
                  float(stats.clip_obs), float(stats.epsilon))


class Episode(NamedTuple):
    """One evaluation episode: its return, its length, whether the task ended it (``terminated``:
    the agent fell or left the healthy range) rather than the time limit, and the fraction of its
    action coordinates at a bound of the action space (``at_bound``, as ``at_bound_fraction``)."""

    ret: float
    length: int
    terminated: bool
    at_bound: float


def at_bound_fraction(actions: np.ndarray, low: np.ndarray, high: np.ndarray) -> float:
    """The fraction of the coordinates of ``actions`` (n, act_dim) within 1% of the range from a bound."""
    margin = 0.01 * (high - low)
    return float(((actions <= low + margin) | (actions >= high - margin)).mean())


def rollout_episodes(task: str, act, episodes: int, seed: int) -> list[Episode]:
    """``episodes`` episodes of ``act(obs) -> action``; episode i is reset with seed + i."""
    env = make_env(task)
    low, high = env.action_space.low, env.action_space.high
    out = []
    for i in range(episodes):
        obs, _ = env.reset(seed=seed + i)
        total, actions, terminated, truncated = 0.0, [], False, False
        while not (terminated or truncated):
            actions.append(act(obs))
            obs, reward, terminated, truncated, _ = env.step(actions[-1])
            total += float(reward)
        out.append(Episode(total, len(actions), bool(terminated), at_bound_fraction(np.array(actions), low, high)))
    env.close()
    return out


def rollout_stacked(task: str, act, policies: int, episodes: int, seed: int) -> list[list[Episode]]:
    """``episodes`` episodes of each of ``policies`` policies, all stepped together: ``act`` maps the
    observations (policies, episodes, obs_dim), float32, to the actions (policies, episodes, act_dim),
    one call per step for all of them; episode i of every policy is reset with seed + i, as in
    ``rollout_episodes``. An episode that has ended keeps its last observation in ``act``'s input
    (its action is not used), so each call sees the same shape. Returns each policy's episodes."""
    envs = [[make_env(task) for _ in range(episodes)] for _ in range(policies)]
    low, high = envs[0][0].action_space.low, envs[0][0].action_space.high
    obs = np.stack([[env.reset(seed=seed + i)[0] for i, env in enumerate(row)] for row in envs])
    totals = [[0.0] * episodes for _ in range(policies)]
    actions = [[[] for _ in range(episodes)] for _ in range(policies)]
    ended = np.zeros((policies, episodes), dtype=bool)
    terminated = np.zeros((policies, episodes), dtype=bool)
    while not ended.all():
        acts = act(obs.astype(np.float32))
        for p, i in zip(*np.nonzero(~ended)):
            actions[p][i].append(acts[p, i])
            obs[p, i], reward, terminated[p, i], truncated, _ = envs[p][i].step(acts[p, i])
            totals[p][i] += float(reward)
            ended[p, i] = terminated[p, i] or truncated
    for row in envs:
        for env in row:
            env.close()
    return [[Episode(totals[p][i], len(actions[p][i]), bool(terminated[p, i]),
                     at_bound_fraction(np.array(actions[p][i]), low, high)) for i in range(episodes)]
            for p in range(policies)]


def rollout_returns(task: str, act, episodes: int, seed: int) -> list[float]:
    """Returns of ``rollout_episodes``."""
    return [episode.ret for episode in rollout_episodes(task, act, episodes, seed)]


def _summary(returns: list[float], seed: int) -> dict:
    return {"mean": float(np.mean(returns)), "std": float(np.std(returns)), "n": len(returns),
            "seeds": [seed, seed + len(returns) - 1], "returns": [round(r, 4) for r in returns]}


def evaluate_expert(task: str, path: Path | str, episodes: int, expert_seed: int, random_seed: int,
                    deterministic: bool = True) -> dict:
    """Write ``path/performance.json`` (expert and uniform-random returns) and return its content."""
    path = Path(path)
    expert = load_expert(path)
    env = make_env(task)
    space = env.action_space
    space.seed(random_seed)
    perf = {
        "task": task,
        "env_id": get_task(task).env_id,
        "expert_mode": "deterministic" if deterministic else "stochastic",
        "expert": _summary(rollout_returns(task, lambda o: expert.act(o, deterministic), episodes,
                                           expert_seed), expert_seed),
        "random": _summary(rollout_returns(task, lambda o: space.sample(), episodes, random_seed),
                           random_seed),
        "random_action_seed": random_seed,
        "expert_sha256": expert_hash(path),  # of the files evaluated (a later model makes it stale)
    }
    atomic_write_text(path / PERF_FILE, json.dumps(perf, indent=1) + "\n")
    return perf
