"""Temporal context: the stack's order and stride, the env's stacked observations and their exact resume,
and the export runtime keeping the same stack as the env (parity on a history policy)."""

from __future__ import annotations

import numpy as np
import torch

from depthnav.rl import checkpoint as ckpt
from depthnav.config.schema import ObservationConfig, RunConfig, StageConfig
from depthnav.runtime.deploy import Navigator
from depthnav.envs.env import DepthNavEnv
from depthnav.rl.export import export
from depthnav.runtime.history import History
from depthnav.rl.policy import ActorCritic, DeterministicActor


def test_stack_is_newest_first_with_stride_and_starts_filled():
    h = History(frames=3, stride=2)
    first = h.reset(np.array([0.0]))
    assert first.tolist() == [0.0, 0.0, 0.0]  # before there is a past, the first observation fills it
    for t in range(1, 6):
        out = h.push(np.array([float(t)]))
    assert out.tolist() == [5.0, 3.0, 1.0]  # steps t, t-2, t-4
    assert History(1).reset(np.array([7.0])).tolist() == [7.0]


def test_ranges_env_stacks_and_resumes_exactly():
    env = DepthNavEnv("maze", observation=ObservationConfig(kind="ranges", history=3, history_stride=2))
    obs, _ = env.reset(seed=3)
    assert obs.shape == (105,) and env.observation_space.contains(obs)
    for _ in range(6):
        obs, *_ = env.step(np.array([0.2, 0.4], np.float32))
    before = [env.step(np.array([0.2, -0.3], np.float32))[0] for _ in range(2)]
    state = env.get_state()
    ahead = [env.step(np.array([0.15, 0.2], np.float32))[0] for _ in range(4)]
    env.set_state(state)
    assert np.array_equal(env.privileged_obs(), before[1])
    again = [env.step(np.array([0.15, 0.2], np.float32))[0] for _ in range(4)]
    assert all(np.array_equal(a, b) for a, b in zip(ahead, again))
    # the slot for step t-2 holds what the newest slot held two steps earlier, not one
    assert np.array_equal(ahead[3][35:70], ahead[1][:35]) and not np.array_equal(ahead[3][35:70], ahead[2][:35])
    env.close()


def test_depth_env_keeps_the_teachers_stack_beside_its_own():
    env = DepthNavEnv("maze", observation=ObservationConfig(history=2, history_stride=3), privileged=True)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (2, 27, 64) and np.array_equal(obs[0], obs[1])
    teacher = [env.privileged_obs()]
    for _ in range(3):
        obs, *_ = env.step(np.array([0.2, 0.5], np.float32))
        teacher.append(env.privileged_obs())
    assert teacher[3].shape == (70,) and np.array_equal(teacher[3][35:], teacher[0][:35])
    env.close()


def test_export_runtime_keeps_the_stack_the_env_built(tmp_path):
    torch.manual_seed(0)
    config = RunConfig(stages=(StageConfig(name="a", world="maze", max_steps=1),),
                       observation=ObservationConfig(history=3, history_stride=2))
    policy = ActorCritic(config.network, (3, 27, 64), 0.22, 0.5)
    with torch.no_grad():
        policy.actor_head.weight.mul_(100)
    ckpt.save(tmp_path / "p.pt", ckpt.policy_payload(policy, config))
    contract = export(tmp_path / "p.pt", tmp_path / "out", frames=8, int8=False)
    assert contract["history"] == {"frames": 3, "stride": 2} and contract["model"]["input_shape"] == [1, 3, 27, 64]
    assert contract["parity"]["passed"]
    # the runtime's stack over recorded frames equals the env's stack over the same frames
    frames = np.load(tmp_path / "out" / "frames.npz")["frames"]
    nav = Navigator.from_export(tmp_path / "out")
    single = [nav.pipeline(f.astype(np.float32) * 1e-3).astype(np.float32) for f in frames]
    nav.reset()
    stacks = [nav.observe(f)[0] for f in frames]
    assert np.array_equal(stacks[5], np.concatenate([single[5], single[3], single[1]]))
    assert np.array_equal(stacks[0], np.concatenate([single[0]] * 3))
    actor = DeterministicActor(policy).eval()
    nav.reset()
    with torch.no_grad():
        for f, s in zip(frames, stacks):
            expected = actor(torch.from_numpy(s[None]))[0].numpy()
            assert np.allclose(nav.act(f), np.clip(expected, nav.low, nav.high), atol=1e-5)
