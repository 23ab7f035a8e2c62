"""Every method checkpoints through the one run context (``algos.harness.context``), atomically: a
write torn by a kill leaves the previous checkpoint whole, and the rerun resumes from it to the log
an uninterrupted run writes."""

import pandas as pd
import pytest
import torch

from algos.core import files as algos_io
from algos.harness import context
from algos.harness.context import TIMING_COLUMNS
from algos.harness.run import run

# (algo, task, overrides): smoke runs that write at least three checkpoints
RUNS = {
    "ours": ("reacher", ["dpig.max_interactions=300", "dpig.checkpoint_every=50", "common.eval_every=100"]),
    "bc": ("reacher", ["bc.max_epochs=40", "bc.patience=100", "bc.eval_every_epochs=10"]),
    "gail": ("reacher", ["gail.iterations=4", "gail.steps_per_iter=256", "common.eval_every=256"]),
    "mgail": ("hopper", ["mgail.iterations=4", "common.eval_every=100"]),
    "dac": ("hopper", ["dac.max_interactions=400", "dac.checkpoint_every=100", "common.eval_every=100"]),
}


class Killed(BaseException):
    """The process dying in the middle of a write (not an Exception: nothing catches it)."""


@pytest.mark.parametrize("algo", list(RUNS))
def test_a_torn_checkpoint_write_resumes_from_the_previous_checkpoint(algo, experts_root, tmp_path, monkeypatch):
    task, overrides = RUNS[algo]
    ds = 25 if algo == "bc" else 4
    go = lambda out: run(algo, task, ds, 0, "smoke", out, overrides=overrides, experts_root=experts_root)  # noqa: E731
    whole = go(tmp_path / "whole")

    calls = []

    def torn(state, path):  # the second checkpoint: half its bytes reach the temporary file, then the kill
        calls.append(path)
        if len(calls) < 2:
            return algos_io.save_checkpoint(state, path)
        algos_io.save_checkpoint(state, path.with_name("full.pt"))
        data = path.with_name("full.pt").read_bytes()
        path.with_name(f".{path.name}.tmp").write_bytes(data[: len(data) // 2])
        raise Killed

    monkeypatch.setattr(context, "save_checkpoint", torn)  # the one writer every method's checkpoint goes through
    with pytest.raises(Killed):
        go(tmp_path / "torn")
    ckpt = tmp_path / "torn" / "checkpoint.pt"
    first = torch.load(ckpt, weights_only=False)  # the previous checkpoint, whole
    assert first["rows"] and not (tmp_path / "torn" / "log.csv").exists()
    monkeypatch.setattr(context, "save_checkpoint", algos_io.save_checkpoint)
    (tmp_path / "torn" / "full.pt").unlink()
    go(tmp_path / "torn")
    done, expected = (pd.read_csv(d / "log.csv").drop(columns=list(TIMING_COLUMNS)) for d in (tmp_path / "torn", whole))
    if algo == "gail":  # resumes at an iteration with a freshly seeded environment: the rows, not their values
        pd.testing.assert_frame_equal(done[["interactions", "iteration"]], expected[["interactions", "iteration"]])
    else:
        pd.testing.assert_frame_equal(done, expected)
    assert not ckpt.exists()


def test_random_streams_put_back_draw_what_was_drawn_and_a_state_for_other_streams_is_refused():
    """``RandomStreams`` puts back each stream a run has (torch's global generator, the run's own NumPy
    and torch generators, NumPy's global one) so that the draws after it repeat; a state captured for
    fewer streams is a clear error, not a silently unseeded resume."""
    import numpy as np

    from algos.harness.context import RandomStreams

    streams = RandomStreams(np.random.default_rng(1), torch.Generator().manual_seed(2), numpy_global=True)

    def draws():
        return (torch.rand(3).tolist(), streams.np_rng.random(3).tolist(),
                torch.rand(3, generator=streams.generator).tolist(), np.random.random(3).tolist())

    state = streams.capture()
    first = draws()
    streams.restore(state)
    assert draws() == first
    assert RandomStreams().capture().keys() == {"torch_global"}
    with pytest.raises(KeyError, match=r"lacks \['numpy', 'numpy_global', 'torch'\] \(it holds \['torch_global'\]\)"):
        streams.restore(RandomStreams().capture())
