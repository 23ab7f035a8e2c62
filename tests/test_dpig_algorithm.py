"""The DPIG update against the literal Algorithm 1 (tests/plain_dpig.py), its optimisers (TensorFlow's
RMSProp, the public fallbacks of the private kernels) and the averaged policy."""

import pytest
import torch

from algos.methods.dpig import Member
from tests.dpig_helpers import VARIANTS, make_agent


@pytest.mark.parametrize("members", [[Member("ours", 0, "none")], [Member("ours_nossf", 0, "none")],
                                     [Member("ours_int", 0, "none")], VARIANTS], ids=["ours", "ours_nossf", "ours_int",
                                                                                     "batch_of_all_three"])
def test_fast_update_matches_the_plain_algorithm(members):
    """Each member of a batch (of one, or of all three variants) follows the literal Algorithm 1."""
    from tests.plain_dpig import plain_copy, plain_update

    fast = make_agent(members=members)
    plains = [plain_copy(fast, k) for k in range(len(members))]  # also checks the fused RMSprop
    for _ in range(20):
        fast.update()
        for plain in plains:
            plain_update(plain)
    for k, plain in enumerate(plains):
        for name in ("policy", "reward_net", "screening_net"):
            for a, b in zip(getattr(fast, name).member(k).parameters(), getattr(plain, name).parameters()):
                torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-6)


def test_tf_rmsprop_follows_tensorflows_update_rule():
    """rmsprop_tf: ms starts at 1, eps inside the root; two steps written out by hand."""
    from algos.methods.dpig import TFRMSprop

    theta = torch.tensor([0.5, -1.0, 2.0], requires_grad=True)
    opt = TFRMSprop([theta], lr=0.1, alpha=0.9, eps=1e-3)
    ref, ms = theta.detach().clone(), torch.ones(3)
    for g in (torch.tensor([1.0, -2.0, 0.5]), torch.tensor([0.3, 0.0, -4.0])):
        theta.grad = g.clone()
        opt.step()
        ms = 0.9 * ms + 0.1 * g ** 2
        ref = ref - 0.1 * g / torch.sqrt(ms + 1e-3)
        torch.testing.assert_close(theta.detach(), ref)
    torch.testing.assert_close(opt.state[theta]["ms"], ms)
    # PyTorch's RMSProp (the paper preset's reading) takes a different first step
    agent_tf, agent_pt = make_agent(optimizer="rmsprop_tf"), make_agent()
    agent_tf.update(), agent_pt.update()
    a, b = agent_tf.reward_net.params[0], agent_pt.reward_net.params[0]
    assert not torch.allclose(a, b)


@pytest.mark.parametrize("optimizer", ["rmsprop", "rmsprop_tf"])
def test_the_public_fallbacks_of_the_private_kernels_compute_the_same_update(optimizer, monkeypatch):
    """With none of the private kernels (``algos.methods.dpig.FAST``: the fused Adam step, the foreach
    operations, the leaky ReLU backward) the update goes through public operations: TensorFlow's
    RMSProp and the backward give the same bits, PyTorch's RMSProp the same parameters to float
    rounding (the fused kernel orders its arithmetic otherwise) after 50 updates."""
    from algos.methods.dpig.optim import FAST

    kernels, public_only = dict(FAST), dict.fromkeys(FAST)
    assert all(k is not None and k is not False for k in kernels.values())  # this torch has them all
    fast, public = make_agent(members=VARIANTS, optimizer=optimizer), make_agent(members=VARIANTS, optimizer=optimizer)
    for _ in range(50):
        for agent, chosen in ((fast, kernels), (public, public_only)):
            for key, kernel in chosen.items():  # the one table that optim.py and stacked.py read
                monkeypatch.setitem(FAST, key, kernel)
            agent.update()
    for name in ("policy", "reward_net", "screening_net"):
        for a, b in zip(getattr(fast, name).parameters(), getattr(public, name).parameters()):
            if optimizer == "rmsprop_tf":
                assert torch.equal(a, b), name
            else:
                torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-6)


def test_the_averaged_policy_is_the_bias_corrected_moving_average_of_the_weights():
    """After t updates the averaged policy's weights are sum_i (1 - d) d^(t - i) theta_i / (1 - d^t)
    over the policy's weights theta_1..theta_t after each update; it is never acted on."""
    decay = 0.9
    agent = make_agent(members=VARIANTS, policy_avg_decay=decay)
    history = []
    for _ in range(5):
        agent.update()
        history.append([p.detach().clone() for p in agent.policy.parameters()])
    t = len(history)
    weights = [(1 - decay) * decay ** (t - i) / (1 - decay ** t) for i in range(1, t + 1)]
    for k in range(len(VARIANTS)):
        averaged = agent.averaged_policy(k, t)[1].net.state_dict()
        for j, key in enumerate(averaged):
            expected = sum(w * h[j][k, 0] if j % 2 else w * h[j][k] for w, h in zip(weights, history))
            torch.testing.assert_close(averaged[key], expected, rtol=1e-5, atol=1e-7)
    acting = agent.acting_policy(0)[1].net.state_dict()
    assert not torch.equal(acting["0.weight"], agent.averaged_policy(0, t)[1].net.state_dict()["0.weight"])
    assert agent.averaged_policy(0, 0)[1].net.state_dict()["0.weight"].equal(acting["0.weight"])  # no update yet

