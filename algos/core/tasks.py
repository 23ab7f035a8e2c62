"""The one task registry: every other module reads task facts from here.

Paper numbers are from Table 2 (Appendix A) of the DPIG paper, measured on Gym ``-v1`` tasks; we run
Gymnasium's ``-v5`` tasks, whose observation sizes differ for Reacher, Ant and Humanoid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Task:
    """Facts of one MuJoCo task.

    :param name: our short name (``hopper``).
    :param paper_name: the name the paper uses (``Hopper-v1``).
    :param env_id: the Gymnasium id we run.
    :param obs_dim: observation size of ``env_id``.
    :param act_dim: action size of ``env_id``.
    :param paper_obs_dim: observation size in the paper's Table 2.
    :param paper_act_dim: action size in the paper's Table 2.
    :param max_episode_steps: Gymnasium's time limit of ``env_id``.
    :param action_bound: actions lie in [-action_bound, action_bound]^act_dim.
    :param paper_random: the paper's random-policy return (mean, std).
    :param paper_expert: the paper's expert return (mean, std).
    :param dataset_sizes: numbers of expert trajectories the paper trains with (its ``ds``).
    :param paper_cpu_ratio: the paper's Table 1, GAIL's CPU time over Ours' to reach the expert's
        performance, one per dataset size.
    :param paper_episodes: the episodes M that the paper trains Ours for (Appendix B); a preset's
        ``dpig.episodes: paper`` means this.
    """

    name: str
    paper_name: str
    env_id: str
    obs_dim: int
    act_dim: int
    paper_obs_dim: int
    paper_act_dim: int
    max_episode_steps: int
    action_bound: float
    paper_random: tuple[float, float]
    paper_expert: tuple[float, float]
    dataset_sizes: tuple[int, ...]
    paper_cpu_ratio: tuple[float, ...]
    paper_episodes: int = 2000

    def __post_init__(self) -> None:
        if len(self.paper_cpu_ratio) != len(self.dataset_sizes):
            raise ValueError(f"task {self.name!r}: paper_cpu_ratio has {len(self.paper_cpu_ratio)} values, "
                             f"one per dataset size {list(self.dataset_sizes)} expected")

    def paper_ratio(self, ds: int) -> float:
        """The paper's Table 1 ratio (GAIL's CPU time over Ours') at dataset size ``ds``."""
        return self.paper_cpu_ratio[self.dataset_sizes.index(ds)]

    @property
    def max_dataset_size(self) -> int:
        return max(self.dataset_sizes)

    @property
    def action_low(self) -> np.ndarray:
        return np.full(self.act_dim, -self.action_bound, dtype=np.float32)

    @property
    def action_high(self) -> np.ndarray:
        return np.full(self.act_dim, self.action_bound, dtype=np.float32)


_MUJOCO_DS = (4, 11, 18, 25)

TASKS: dict[str, Task] = {
    t.name: t
    for t in (
        Task("reacher", "Reacher-v1", "Reacher-v5", 10, 2, 11, 2, 50, 1.0,
             (-43.21, 4.32), (-3.93, 1.58), _MUJOCO_DS, (28.95, 10.13, 11.31, 28.47)),
        Task("halfcheetah", "HalfCheetah-v1", "HalfCheetah-v5", 17, 6, 17, 6, 1000, 1.0,
             (-282.43, 79.53), (4130.22, 75.51), _MUJOCO_DS, (4.40, 6.71, 4.65, 3.74)),
        Task("hopper", "Hopper-v1", "Hopper-v5", 11, 3, 11, 3, 1000, 1.0,
             (14.47, 7.96), (3778.05, 3.34), _MUJOCO_DS, (4.29, 1.93, 3.05, 2.21)),
        Task("walker2d", "Walker2d-v1", "Walker2d-v5", 17, 6, 17, 6, 1000, 1.0,
             (0.57, 4.59), (5510.67, 74.44), _MUJOCO_DS, (9.88, 6.39, 14.17, 8.21)),
        Task("ant", "Ant-v1", "Ant-v5", 105, 8, 111, 8, 1000, 1.0,
             (-69.68, 111.10), (4812.93, 122.26), _MUJOCO_DS, (5.47, 11.81, 6.41, 11.34)),
        Task("humanoid", "Humanoid-v1", "Humanoid-v5", 348, 17, 376, 17, 1000, 0.4,
             (122.87, 35.11), (10395.51, 205.81), (80, 160, 240), (4.78, 2.97, 6.55), 10_000),
    )
}


class UnknownTaskError(KeyError):
    """A task name that is not in the registry."""

    def __str__(self) -> str:
        return str(self.args[0])


def get_task(name: str) -> Task:
    """Return the registry entry of ``name``; refuse unknown names with the list of known ones."""
    try:
        return TASKS[name]
    except KeyError:
        raise UnknownTaskError(
            f"unknown task {name!r}; known tasks: {', '.join(TASKS)}"
        ) from None


def make_env(name: str, **kwargs):
    """A fresh Gymnasium environment of task ``name`` (its ``-v5`` id, default time limit)."""
    import gymnasium as gym

    return gym.make(get_task(name).env_id, **kwargs)
