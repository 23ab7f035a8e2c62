"""Every method checkpoints and writes its policy.pt through the one run context
(``algos.harness.context``), atomically: a write torn by a kill leaves the previous checkpoint whole (and
no policy.pt), and the rerun resumes from it to the log an uninterrupted run writes."""

import pandas as pd
import pytest
import torch

from algos.core import files as algos_io
from algos.harness import context
from algos.harness.context import TIMING_COLUMNS
from algos.run import evaluate_run, run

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


@pytest.mark.parametrize("algo", list(RUNS))
def test_a_torn_policy_write_leaves_no_policy_and_the_rerun_finishes_the_run(algo, experts_root, tmp_path,
                                                                             monkeypatch):
    """Every method writes policy.pt through the run context's one atomic writer: a kill while it is
    written leaves no policy.pt (half a policy beside a log would pass for a finished run) and no log.csv,
    the last checkpoint whole; the rerun resumes from it to the log an uninterrupted run writes, and its
    policy.pt replays the last row."""
    task, overrides = RUNS[algo]
    ds = 25 if algo == "bc" else 4
    go = lambda out: run(algo, task, ds, 0, "smoke", out, overrides=overrides, experts_root=experts_root)  # noqa: E731
    whole = go(tmp_path / "whole")
    written = []

    def torn(state, path):  # the policy: half its bytes reach the temporary file, then the kill
        if path.name != "policy.pt":
            return algos_io.save_checkpoint(state, path)
        written.append(path)
        algos_io.save_checkpoint(state, path.with_name("full.pt"))
        data = path.with_name("full.pt").read_bytes()
        path.with_name(f".{path.name}.tmp").write_bytes(data[: len(data) // 2])
        raise Killed

    monkeypatch.setattr(context, "save_checkpoint", torn)
    out = tmp_path / "torn"
    with pytest.raises(Killed):
        go(out)
    assert written == [out / "policy.pt"]
    assert not (out / "policy.pt").exists() and not (out / "log.csv").exists()
    assert torch.load(out / "checkpoint.pt", weights_only=False)["rows"]
    monkeypatch.setattr(context, "save_checkpoint", algos_io.save_checkpoint)
    (out / "full.pt").unlink()
    go(out)
    done, expected = (pd.read_csv(d / "log.csv").drop(columns=list(TIMING_COLUMNS)) for d in (out, whole))
    if algo == "gail":  # resumes at an iteration with a freshly seeded environment: the rows, not their values
        pd.testing.assert_frame_equal(done[["interactions", "iteration"]], expected[["interactions", "iteration"]])
    else:
        pd.testing.assert_frame_equal(done, expected)
    replay = evaluate_run(out)
    assert replay["return_mean"] == pytest.approx(replay["logged_return_mean"])
    assert not (out / "checkpoint.pt").exists()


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
