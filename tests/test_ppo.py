"""GAE against hand-computed values; PPO learns a trivial continuous task."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from depthnav.config.schema import NetworkConfig, PPOConfig
from depthnav.rl.policy import ActorCritic
from depthnav.rl.ppo import RolloutBuffer, compute_gae, make_optimizer, ppo_update


def test_gae_hand_computed_with_truncation_and_termination():
    # step 1 ends by truncation (bootstrap from the final observation's value 10), step 3 by collision
    rewards = np.array([[1.0], [2.0], [3.0], [4.0]])
    values = np.array([[0.5], [1.0], [1.5], [2.0]])
    next_values = np.array([[1.0], [10.0], [2.0], [7.0]])
    terminated = np.array([[0.0], [0.0], [0.0], [1.0]])
    truncated = np.array([[0.0], [1.0], [0.0], [0.0]])
    adv, ret = compute_gae(rewards, values, next_values, terminated, truncated, gamma=0.9, lam=0.8)
    # A3 = 4 - 2 = 2;  A2 = (3 + .9*2 - 1.5) + .72*2 = 4.74;  A1 = 2 + .9*10 - 1 = 10 (episode ends)
    # A0 = (1 + .9*1 - .5) + .72*10 = 8.6
    assert np.allclose(adv[:, 0], [8.6, 10.0, 4.74, 2.0])
    assert np.allclose(ret[:, 0], [9.1, 11.0, 6.24, 4.0])


class FakeEnv:
    """One-step episodes with noise observations; the best action is (v, w) = (0.15, 0.25)."""

    shape = (1, 8, 16)

    def __init__(self, seed: int):
        self.rng = np.random.default_rng(seed)

    def observe(self, n: int) -> np.ndarray:
        return self.rng.standard_normal((n, *self.shape)).astype(np.float32)

    @staticmethod
    def reward(actions: np.ndarray) -> np.ndarray:
        return -(((actions[:, 0] - 0.15) / 0.22) ** 2 + ((actions[:, 1] - 0.25) / 0.5) ** 2)


def test_ppo_learns_a_trivial_continuous_task():
    torch.manual_seed(0)
    env = FakeEnv(0)
    net = NetworkConfig(conv1_channels=2, conv2_channels=2, fc1=32, fc2=32)
    policy = ActorCritic(net, FakeEnv.shape, 0.22, 0.5)
    ppo = PPOConfig(rollout_steps=256, minibatch_size=64, epochs=4, policy_lr=3e-3, value_lr=3e-3, max_grad_norm=0.5)
    optimizer = make_optimizer(policy, ppo)
    test_obs = torch.from_numpy(env.observe(256))

    def greedy_return() -> float:
        return float(env.reward(policy.act(test_obs, deterministic=True)[0].numpy()).mean())

    before = greedy_return()
    envs = 16
    for _ in range(40):
        buf = RolloutBuffer(ppo.rollout_steps // envs, envs, FakeEnv.shape)
        for t in range(buf.rewards.shape[0]):
            obs = env.observe(envs)
            action, u, log_prob, value = policy.act(torch.from_numpy(obs))
            buf.obs[t], buf.u[t], buf.log_prob[t], buf.values[t] = obs, u.numpy(), log_prob.numpy(), value.numpy()
            buf.rewards[t] = env.reward(action.numpy())
            buf.terminated[t] = 1.0
        adv, ret = compute_gae(buf.rewards, buf.values, buf.next_values, buf.terminated, buf.truncated, 0.99, 0.95)
        ppo_update(policy, optimizer, buf.flat(adv, ret), ppo)
    after = greedy_return()
    assert before < -0.2
    assert after > -0.02, (before, after)  # within ~0.02 m/s and ~0.05 rad/s of the best action


def test_the_update_on_two_threads_gives_one_threads_weights_to_the_bit():
    from dataclasses import replace

    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    buf = RolloutBuffer(64, 4, FakeEnv.shape)
    buf.obs[:] = rng.uniform(-1, 1, buf.obs.shape)
    buf.u[:] = rng.normal(size=buf.u.shape)
    buf.log_prob[:] = rng.normal(size=buf.log_prob.shape) - 2
    batch = buf.flat(rng.normal(size=(64, 4)).astype(np.float32), rng.normal(size=(64, 4)).astype(np.float32))
    weights = []
    for threads in (1, 2):
        torch.manual_seed(0)
        policy = ActorCritic(NetworkConfig(), FakeEnv.shape, 0.22, 0.5).to(memory_format=torch.channels_last)
        ppo = PPOConfig(rollout_steps=256, minibatch_size=64, epochs=2, threads=threads, policy_lr=1e-3)
        optimizer = make_optimizer(policy, ppo)
        stats = [ppo_update(policy, optimizer, batch, ppo), ppo_update(policy, optimizer, batch, replace(ppo, threads=threads), False)]
        weights.append(([p.detach().clone() for p in policy.parameters()], stats))
    (ones, one_stats), (twos, two_stats) = weights
    assert all(torch.equal(a, b) for a, b in zip(ones, twos)) and one_stats == two_stats
    assert one_stats[0].approx_kl != 0 and one_stats[1].policy_loss != 0  # the warm-up still reports the actor's figures


def test_collection_bootstraps_a_truncated_episode_from_its_final_observation(tiny_curriculum, tmp_path, monkeypatch):
    """Inside Trainer.collect: at a step-limit truncation next_values holds V(final obs), not V(reset obs)."""
    import torch

    from depthnav.rl import train as training
    from depthnav.config.schema import load_run_config
    from depthnav.envs.vecenv import VecEnv

    config = load_run_config(tiny_curriculum)  # 10-step episodes: every env truncates in a 16-step rollout
    captured, finals = {}, {}
    real_gae, real_step = training.compute_gae, VecEnv.step

    def gae(rewards, values, next_values, terminated, truncated, gamma, lam):
        captured.update(next_values=next_values.copy(), truncated=truncated.copy(), terminated=terminated.copy())
        return real_gae(rewards, values, next_values, terminated, truncated, gamma, lam)

    def step(self, actions):
        results = real_step(self, actions)
        t = len(finals.setdefault("calls", []))
        finals["calls"].append(None)
        for i, r in enumerate(results):
            if r[5] is not None:
                finals[(t, i)] = (r[5], r[0])  # final obs, and the reset obs that replaced it
        return results

    monkeypatch.setattr(training, "compute_gae", gae)
    monkeypatch.setattr(VecEnv, "step", step)
    trainer = training.Trainer(config, tmp_path, training.Progress(max_steps=None), lambda r: None)
    vec = VecEnv(training.env_spec(config, config.stages[0]), trainer.workers, config.ppo.envs_per_worker)
    try:
        obs = vec.reset(training.stage_seeds(config, 0, trainer.n_envs))
        trainer.collect(vec, obs, config.stages[0])
    finally:
        vec.close()
    truncations = [(t, i) for t, i in zip(*np.nonzero(captured["truncated"]))]
    assert truncations, "the tiny curriculum's 10-step episodes must truncate"
    with torch.no_grad():
        for t, i in truncations:
            final, reset = finals[(t, i)]
            v_final = trainer.policy.value(torch.from_numpy(final[None])).item()
            v_reset = trainer.policy.value(torch.from_numpy(reset[None])).item()
            assert captured["next_values"][t, i] == pytest.approx(v_final, abs=1e-5)
            assert v_final != pytest.approx(v_reset, abs=1e-7)


def test_a_rollout_collected_in_the_workers_replays_step_by_step_in_one_env(tiny_curriculum, tmp_path, monkeypatch):
    """The fast backend's rollout (VecEnv.rollout): every env's frames, rewards and episode ends are what stepping
    a fresh env with the recorded actions gives; u, log N(u), V and the bootstrap values are the policy's. With a
    reverse gear (task.v_min < 0), so the workers' copies of the policy must squash onto the trainer's range."""
    from dataclasses import replace

    from depthnav.rl import train as training
    from depthnav.config.schema import load_run_config
    from depthnav.envs.vecenv import VecEnv

    config = load_run_config(tiny_curriculum)
    config = replace(config, task=replace(config.task, v_min=-0.1))
    stage = config.stages[1]
    assert stage.sim == "fast"
    captured = {}
    real_gae = training.compute_gae

    def gae(rewards, values, next_values, terminated, truncated, gamma, lam):
        captured.update(next_values=next_values.copy())
        return real_gae(rewards, values, next_values, terminated, truncated, gamma, lam)

    monkeypatch.setattr(training, "compute_gae", gae)
    torch.manual_seed(0)
    trainer = training.Trainer(config, tmp_path, training.Progress(max_steps=None), lambda r: None)
    spec = training.env_spec(config, stage)
    seeds = training.stage_seeds(config, 1, trainer.n_envs)
    vec = VecEnv(spec, trainer.workers, config.ppo.envs_per_worker)
    try:
        obs = vec.reset(seeds)
        rng_state = torch.get_rng_state()
        batch, last_obs = trainer.collect(vec, obs, stage)
    finally:
        vec.close()
    torch.set_rng_state(rng_state)
    steps, n = config.ppo.rollout_steps // trainer.n_envs, trainer.n_envs
    noise = torch.randn(steps, n, 2)
    flat = lambda key: batch[key].reshape(steps, n, *batch[key].shape[1:])  # noqa: E731
    obs_t, u_t = flat("obs"), flat("u")
    assert trainer.progress.step == steps * n and trainer.progress.episodes > 0
    policy = trainer.policy
    with torch.no_grad():
        dist = policy.distribution(batch["obs"])
        assert torch.allclose(batch["u"], dist.mean + dist.stddev * noise.reshape(-1, 2), atol=1e-5)
        assert torch.allclose(batch["log_prob"], dist.log_prob(batch["u"]).sum(-1), atol=1e-4)
    ends, reversed_ = 0, 0
    for i in range(n):
        env = spec.make()
        frame = env.reset(seed=seeds[i])[0]
        for t in range(steps):
            assert np.array_equal(frame, obs_t[t, i].numpy()), (t, i)
            action = policy.squash(u_t[t, i][None])[0].numpy()
            reversed_ += action[0] < 0
            frame, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                ends += 1
                with torch.no_grad():
                    v_final = policy.value(torch.from_numpy(frame[None])).item()
                assert captured["next_values"][t, i] == pytest.approx(v_final, abs=1e-5)
                frame = env.reset()[0]
        assert np.array_equal(frame, last_obs[i])
        env.close()
    assert ends == trainer.progress.episodes
    assert reversed_ > 0  # the replay covers reversing steps
