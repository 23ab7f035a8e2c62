"""The ``dpig`` section: the settings of Ours and its ablations (config/schema.yaml)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Literal


@dataclass(frozen=True)
class DpigSettings:
    """Algorithm 1's networks, optimiser and budget, shared by the runs of a batch but for
    ``obs_norm``, ``max_interactions`` and ``episodes``."""

    # keys added since runs were first written, as those runs had them (RunSettings.from_saved)
    LATER_KEYS: ClassVar[dict[str, Any]] = {"optimizer": "rmsprop", "reward_grad_penalty": 0.0}

    policy_hidden: tuple[int, ...]  # the policy's (DPN's) hidden widths
    reward_hidden: tuple[int, ...]  # the reward net's (RN's) hidden widths
    screening_hidden: tuple[int, ...]  # the screening net's (SSN's) hidden widths
    leaky_slope: float  # the leaky ReLUs' negative slope, in [0, 1)
    # rmsprop: PyTorch's RMSProp; rmsprop_tf: TensorFlow 1's, which the paper's code used
    optimizer: Literal["rmsprop", "rmsprop_tf"]
    lr: float  # the three nets' learning rate
    rms_decay: float  # RMSProp's decay of the mean square, in (0, 1)
    rms_eps: float  # RMSProp's epsilon
    batch_size: int  # N: expert and learner pairs per update
    buffer_size: int  # capacity of the learner's replay buffer B_beta
    ssf_eps: float  # eps of the SSF weight v(s) = 1 / (-log V(s) + eps)
    action_noise: float  # std of Gaussian noise on the acting action (paper: none)
    # none: raw observations; expert: standardised by the dataset's mean and std; expert_masked: as
    # expert, the coordinates constant in the dataset set to 0
    obs_norm: Literal["none", "expert", "expert_masked"]
    # beyond the paper: coefficient of the gradient penalty (||grad_x logit R(x)|| - 1)^2 on R; 0: none
    reward_grad_penalty: float
    episodes: int  # M, the paper's number of training episodes
    max_interactions: int | None  # stop at this many interactions (None: at M episodes)
    checkpoint_every: int  # interactions between checkpoints (taken at episode ends)
    # beyond the paper: decay per update of the policy's averaged weights, evaluated beside it; None: none
    policy_avg_decay: float | None = None
