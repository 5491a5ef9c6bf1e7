"""The actor-critic: shapes, action ranges, the squashed log-density, save/load."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from depthnav.rl import checkpoint as ckpt
from depthnav.config.schema import NetworkConfig, RunConfig, StageConfig, TaskConfig
from depthnav.rl.policy import ActorCritic


def make_policy(seed: int = 0) -> ActorCritic:
    torch.manual_seed(seed)
    return ActorCritic(NetworkConfig(), (1, 27, 64), 0.22, 0.5)


def test_architecture_and_flatten_size():
    policy = make_policy()
    assert policy.flatten_size == 16 * 3 * 8
    assert policy.actor_head.out_features == 4 and policy.critic_head.out_features == 1
    convs = [m for m in policy.actor_trunk.modules() if isinstance(m, torch.nn.Conv2d)]
    assert len(convs) == 2
    assert not set(map(id, policy.actor_parameters())) & set(map(id, policy.critic_parameters()))


def test_pooling_before_the_relu_gives_the_papers_order_values_and_gradients_to_the_bit():
    torch.manual_seed(3)
    for channels in (1, 3):
        policy = ActorCritic(NetworkConfig(), (channels, 27, 64), 0.22, 0.5).to(memory_format=torch.channels_last)
        convs = policy.actor_trunk[0]
        paper = torch.nn.Sequential(convs[0], torch.nn.ReLU(), torch.nn.MaxPool2d(2), convs[3], torch.nn.ReLU(),
                                    torch.nn.MaxPool2d(2), torch.nn.Flatten())  # the same conv layers, conv -> ReLU -> pool
        obs = torch.randn(64, channels, 27, 64).contiguous(memory_format=torch.channels_last)
        weights = torch.randn(policy.flatten_size)
        answers = []
        for net in (convs, paper):
            policy.zero_grad(set_to_none=True)
            out = net(obs)
            (out * weights).sum().backward()
            answers.append((out.detach(), [p.grad.clone() for p in convs.parameters()]))
        (ours, our_grads), (theirs, their_grads) = answers
        assert torch.equal(ours, theirs)
        assert all(torch.equal(a, b) for a, b in zip(our_grads, their_grads))
        assert (ours == 0).any() and (ours > 0).any()  # the ReLU cut some values: the comparison covers it


def test_sampled_actions_stay_in_the_robots_ranges():
    policy = make_policy()
    obs = torch.randn(512, 1, 27, 64) * 3
    action, u, _, value = policy.act(obs)
    assert action[:, 0].min() >= 0 and action[:, 0].max() <= 0.22
    assert action[:, 1].abs().max() <= 0.5 and value.shape == (512,)


def test_act_one_gives_the_batch_paths_actions_exactly():
    """The single-frame shortcut (no Normal built for the mean) drives as `act` does, to the last bit."""
    policy = make_policy()
    with torch.no_grad():
        policy.actor_head.weight.mul_(100)  # means away from zero, so a wrong column or squash would show
    frames = torch.randn(16, 1, 27, 64)
    means = [policy.act(f[None], deterministic=True)[0][0].numpy() for f in frames]  # batch 1 against batch 1:
    for frame, mean in zip(frames, means):  # a larger batch may round the last bit differently
        assert np.array_equal(policy.act_one(frame.numpy()), mean)
    assert np.std(means, axis=0).min() > 1e-4  # the frames drive differently: a constant would not test much
    torch.manual_seed(5)
    sampled = policy.act_one(frames[0].numpy(), deterministic=False)
    torch.manual_seed(5)
    assert np.array_equal(sampled, policy.act(frames[:1])[0][0].numpy())


def test_log_prob_of_squashed_action_matches_sampling():
    """P(action in a box) from 200k samples equals the integral of exp(log_prob_action) over the box."""
    policy = make_policy()
    with torch.no_grad():
        policy.actor_head.bias[:2] = torch.tensor([0.4, -0.3])
    obs = torch.zeros(1, 1, 27, 64)
    dist = policy.distribution(obs)
    samples = policy.squash(dist.sample((200_000,)).squeeze(1)).numpy()
    v0, v1, w0, w1 = 0.10, 0.20, -0.30, 0.10
    inside = ((samples[:, 0] > v0) & (samples[:, 0] < v1) & (samples[:, 1] > w0) & (samples[:, 1] < w1)).mean()
    n = 200
    vs, ws = np.linspace(v0, v1, n + 1), np.linspace(w0, w1, n + 1)
    vc, wc = (vs[1:] + vs[:-1]) / 2, (ws[1:] + ws[:-1]) / 2
    V, W = np.meshgrid(vc, wc, indexing="ij")
    a = torch.tensor(np.stack([V.ravel(), W.ravel()], 1), dtype=torch.float32)
    u = torch.stack([torch.atanh(a[:, 0] / 0.11 - 1), torch.atanh(a[:, 1] / 0.5)], 1)
    with torch.no_grad():
        density = policy.log_prob_action(obs.expand(len(u), -1, -1, -1), u).exp().numpy()
    integral = density.sum() * (vs[1] - vs[0]) * (ws[1] - ws[0])
    assert inside > 0.1
    assert abs(integral - inside) < 0.01


def test_save_load_gives_the_same_deterministic_action(tmp_path):
    policy = make_policy(3)
    config = RunConfig(stages=(StageConfig(name="a", world="maze", max_steps=10),))
    path = tmp_path / "p.pt"
    ckpt.save(path, ckpt.policy_payload(policy, config))
    loaded, loaded_config, _ = ckpt.load_policy(path)
    obs = torch.randn(8, 1, 27, 64)
    assert torch.equal(policy.act(obs, deterministic=True)[0], loaded.act(obs, deterministic=True)[0])
    assert loaded_config == config


def test_a_reverse_gear_widens_the_speed_range_with_the_true_density_and_comes_back_from_the_file(tmp_path):
    """task.v_min < 0: v spans [v_min, v_max]; log|da/du| is the squash's own Jacobian; the range is the stored
    config's, not the weights' (files from before the gear load unchanged)."""
    torch.manual_seed(0)
    policy = ActorCritic(NetworkConfig(), (1, 27, 64), 0.22, 0.5, v_min=-0.1)
    ends = policy.squash(torch.tensor([[-30.0, 0.0], [30.0, 0.0], [0.0, 0.0]]))
    assert ends[:, 0].tolist() == pytest.approx([-0.1, 0.22, 0.06])
    u = torch.tensor([0.3, -0.7])
    jacobian = torch.autograd.functional.jacobian(lambda x: policy.squash(x[None])[0], u)
    assert policy.log_abs_det_jacobian(u[None]).item() == pytest.approx(torch.logdet(jacobian).item(), abs=1e-5)
    assert "v_min" not in policy.state_dict()
    config = RunConfig(stages=(StageConfig(name="a", world="maze", max_steps=10),), task=TaskConfig(v_min=-0.1))
    ckpt.save(tmp_path / "p.pt", ckpt.policy_payload(policy, config))
    loaded = ckpt.load_policy(tmp_path / "p.pt")[0]
    assert loaded.squash(torch.tensor([[-30.0, 0.0]]))[0, 0].item() == pytest.approx(-0.1)
