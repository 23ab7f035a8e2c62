"""``common.precision: bfloat16`` for the Ours family: an update's step against float32's, a member's
bits independent of its batch, where it is refused, and a run's policy evaluating as it trained."""

import pandas as pd
import pytest
import torch
import yaml

from algos.core.errors import ConfigError
from algos.methods.dpig import Member
from algos.run import run
from tests.dpig_helpers import VARIANTS, make_agent, run_smoke


LAPTOP = {"reward_hidden": [256, 256], "screening_hidden": [256, 256], "policy_hidden": [100, 100], "batch_size": 64}


def _bfloat16_agent(members, **dpig):
    """``make_agent``'s batch with bfloat16 products (the same networks, buffers and draws)."""
    agent = make_agent(members=members, **dpig)
    agent.products = torch.bfloat16
    for net in (agent.policy.net, agent.reward_net, agent.screening_net):
        net.products = torch.bfloat16
        net.refresh()
    return agent


def test_a_bfloat16_update_takes_the_float32_updates_step():
    """One update from the same state and draws at the laptop widths. bfloat16 keeps 8 significant
    bits, so each product is off by up to 2^-8 (0.4%) relative before float32 accumulation: the losses
    agree to 2%. PyTorch's RMSProp's first step is lr g / sqrt(0.01 g^2) = 10 lr sign(g) wherever
    |g| >> eps, so the steps differ only where rounding flips the sign of a gradient within about 1%
    of 0: per net, at least 98% of the steps have the same sign and the steps differ by under 3% (L1)."""
    fp32, bf16 = make_agent(members=VARIANTS, **LAPTOP), _bfloat16_agent(VARIANTS, **LAPTOP)
    nets = ("policy", "reward_net", "screening_net")
    before = {n: torch.cat([p.detach().flatten() for p in getattr(fp32, n).parameters()]) for n in nets}
    torch.testing.assert_close(bf16.update(), fp32.update(), rtol=2e-2, atol=1e-4)
    for n in nets:
        steps = [torch.cat([p.detach().flatten() for p in getattr(a, n).parameters()]) - before[n] for a in (fp32, bf16)]
        assert (torch.sign(steps[0]) == torch.sign(steps[1])).float().mean() >= 0.98, n
        assert (steps[0] - steps[1]).abs().sum() / steps[0].abs().sum() < 0.03, n
    assert bf16.reward_net.lowp[0][0].dtype == torch.bfloat16 and bf16.reward_net.params[0].dtype == torch.float32


def test_a_bfloat16_members_bits_do_not_depend_on_its_batch():
    members = [Member(a, s, "expert") for a in ("ours", "ours_nossf", "ours_int") for s in (0, 1, 2)]
    agents = [_bfloat16_agent(members[:k], **LAPTOP) for k in (1, 3, 9)]
    for _ in range(100):
        stats = [a.update()[0] for a in agents]
    assert all(torch.equal(stats[0], s) for s in stats[1:])
    for p1, p3, p9 in zip(*(a.policy.parameters() for a in agents)):
        assert torch.equal(p1[0], p3[0]) and torch.equal(p1[0], p9[0])


@pytest.mark.parametrize("algo, overrides, message", [
    ("bc", [], r"implemented only for the methods config/methods.yaml marks bfloat16 \(ours, ours_nossf, "
               r"ours_int\), not bc"),
    ("ours", ["dpig.reward_grad_penalty=10.0"], "penalty's double backward is float32 only"),
    ("ours", [], r"this CPU \(x86_64\) has none of the instruction sets AVX512_BF16 or AMX_BF16; use --set "
                 r"common.precision=float32"),
])
def test_bfloat16_where_it_cannot_run_is_refused(algo, overrides, message, experts_root, tmp_path, monkeypatch):
    import algos.harness.precision
    import algos.harness.run

    monkeypatch.setattr(algos.harness.run, "bfloat16_missing",
                        lambda device: algos.harness.precision.bfloat16_missing(device, cpuinfo="flags : fpu avx2 avx512f"))
    monkeypatch.setattr("platform.machine", lambda: "x86_64")
    with pytest.raises(ConfigError, match=message):
        run(algo, "reacher", 4, 0, "smoke", tmp_path / "r", overrides=["common.precision=bfloat16", *overrides],
            experts_root=experts_root)
    assert algos.harness.precision.bfloat16_missing("cpu", cpuinfo="flags : fpu avx512f amx_bf16") is None


def test_a_bfloat16_run_records_its_precision_and_its_policy_evaluates_as_it_trained(experts_root, tmp_path,
                                                                                      monkeypatch):
    """On a CPU without native bfloat16 products (refused there for speed alone) torch emulates them,
    so that the test runs on every CPU."""
    import algos.harness.run
    from algos.run import evaluate_run

    monkeypatch.setattr(algos.harness.run, "bfloat16_missing", lambda device: None)
    out = run_smoke(experts_root, tmp_path, "bf16", extra=["common.precision=bfloat16"])
    assert yaml.safe_load((out / "config.yaml").read_text())["precision"] == "bfloat16"
    replay = evaluate_run(out)  # policy.pt, acting with bfloat16 products as the training's evaluations did
    assert replay["return_mean"] == replay["logged_return_mean"]
    assert not pd.read_csv(out / "log.csv").equals(pd.read_csv(run_smoke(experts_root, tmp_path, "fp32") / "log.csv"))

