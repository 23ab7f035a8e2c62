"""DAC's checkpoint: one file, written at an episode end, from which a resumed run repeats an
uninterrupted one."""

from __future__ import annotations

import io
import tempfile
from pathlib import Path

from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv

from algos.harness.context import RandomStreams
from algos.methods.dac.discriminator import DiscriminatorTrainer
from algos.methods.dac.td3 import DACTD3


class CheckpointAtEpisodeEnds(BaseCallback):
    """Calls ``save()`` when a step begins after an episode's end (its transitions stored and trained on,
    the environment reset), once ``every`` interactions have passed since interaction ``last``."""

    def __init__(self, save, every: int, last: int):
        super().__init__()
        self.save, self.every, self.last, self.episode_ended = save, every, last, False

    def _on_step(self) -> bool:
        self.episode_ended = bool(self.locals["dones"][0])
        return True

    def _on_rollout_start(self) -> None:
        if self.episode_ended and self.model.num_timesteps - self.last >= self.every:
            self.save()
            self.last = self.model.num_timesteps


def random_streams(model: DACTD3) -> RandomStreams:
    """The streams a DAC run draws from: torch's global generator (the discriminator's batches, TD3's
    target noise), NumPy's (SB3's replay sampling, the discriminator's learner batches, the exploration
    noise) and the action space's (the uniform actions before ``learning_starts``)."""
    return RandomStreams(model.action_space.np_random, numpy_global=True)


def checkpoint_state(model: DACTD3, trainer: DiscriminatorTrainer) -> dict:
    """A checkpoint's content (one file): the TD3 model (SB3's ``save``) and replay buffer (SB3's
    ``save_replay_buffer``) as bytes, the discriminator and the generators (the run context adds the
    log rows and the clock)."""
    with tempfile.TemporaryDirectory() as tmp:
        zip_path, buffer_path = Path(tmp) / "td3.zip", Path(tmp) / "replay.pkl"
        model.save(zip_path)
        model.save_replay_buffer(buffer_path)
        state = {"model": zip_path.read_bytes(), "replay_buffer": buffer_path.read_bytes()}
    state.update(episodes=model._episode_num, trainer=trainer.state_dict(), rng=random_streams(model).capture())
    return state


def load_checkpoint(state: dict, venv: DummyVecEnv, trainer: DiscriminatorTrainer) -> DACTD3:
    """The model of a checkpoint ``state`` on ``venv``, with its replay buffer; the discriminator and the
    generators as they were."""
    model = DACTD3.load(io.BytesIO(state["model"]), env=venv, device="cpu")  # reseeds the generators ...
    model.load_replay_buffer(io.BytesIO(state["replay_buffer"]))
    trainer.load_state_dict(state["trainer"])
    random_streams(model).restore(state["rng"])  # ... so that theirs are put back afterwards
    return model
