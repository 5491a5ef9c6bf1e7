"""Temporal context: the stack's order and stride, the env's stacked observations and their exact resume,
and the export runtime keeping the same stack as the env (parity on a history policy)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from depthnav.rl import checkpoint as ckpt
from depthnav.config.schema import ObservationConfig, RunConfig, StageConfig, TaskConfig
from depthnav.config.strictyaml import Invalid
from depthnav.errors import FrameError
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


def test_action_planes_hold_the_executed_command_and_resume_exactly():
    env = DepthNavEnv("maze", observation=ObservationConfig(action_planes=True), task=TaskConfig(v_max=0.2, w_max=0.5))
    obs, _ = env.reset(seed=2)
    assert obs.shape == (3, 27, 64) and env.observation_space.contains(obs)
    assert not obs[1:].any()  # standing still before the first command
    obs, *_ = env.step(np.array([0.5, -0.25], np.float32))  # v beyond v_max: the plane holds what was executed
    assert np.all(obs[1] == 1.0) and np.all(obs[2] == -0.5) and env.observation_space.contains(obs)
    state = env.get_state()
    ahead = env.step(np.array([0.1, 0.4], np.float32))[0]
    env.set_state(state)
    assert np.array_equal(env._obs, obs)  # the observation a resumed trainer reads back
    assert np.array_equal(env.step(np.array([0.1, 0.4], np.float32))[0], ahead)
    env.close()
    with pytest.raises(Invalid, match="depth input"):
        ObservationConfig(kind="ranges", action_planes=True)


def test_export_runtime_feeds_back_its_own_last_command(tmp_path):
    torch.manual_seed(0)
    config = RunConfig(stages=(StageConfig(name="a", world="maze", max_steps=1),),
                       observation=ObservationConfig(action_planes=True))
    policy = ActorCritic(config.network, (3, 27, 64), 0.22, 0.5)
    with torch.no_grad():
        policy.actor_head.weight.mul_(100)
    ckpt.save(tmp_path / "p.pt", ckpt.policy_payload(policy, config))
    contract = export(tmp_path / "p.pt", tmp_path / "out", frames=8, int8=False)
    assert contract["action_planes"] is True and contract["model"]["input_shape"] == [1, 3, 27, 64]
    assert contract["parity"]["passed"]
    frames = np.load(tmp_path / "out" / "frames.npz")["frames"]
    nav = Navigator.from_export(tmp_path / "out")
    actor = DeterministicActor(policy).eval()
    previous = np.zeros(2, np.float32)
    for f in frames:
        command = nav.act(f)
        planes = nav.last_observation[0, 1:]
        assert np.array_equal(planes[0], np.full((27, 64), previous[0] / np.float32(0.22), np.float32))
        assert np.array_equal(planes[1], np.full((27, 64), previous[1] / np.float32(0.5), np.float32))
        with torch.no_grad():
            expected = actor(torch.from_numpy(nav.last_observation))[0].numpy()
        assert np.allclose(command, np.clip(expected, nav.low, nav.high), atol=1e-5)
        previous = np.array(command, np.float32)
    assert previous.any()  # the commands fed back were not all zero
    nav.reset()
    nav.act(frames[0])
    assert not nav.last_observation[0, 1:].any()  # a new run starts from standing still
    assert nav.command.any()
    with pytest.raises(FrameError):
        nav.act(np.zeros_like(frames[0]))  # all holes: no command, the robot stops
    nav.act(frames[1])
    assert not nav.last_observation[0, 1:].any()


def test_a_students_heading_memory_planes_follow_the_command_planes_in_the_env_and_the_runtime(tmp_path):
    """observation.heading_memory_s on a depth student: one plane per window after the command's two, the turn of
    the executed commands over that window; the Navigator sums the commands it returned, as the env the executed."""
    from depthnav.config.distill import DistillConfig

    obs_cfg = ObservationConfig(action_planes=True, heading_memory_s=(1.0, 5.0))
    env = DepthNavEnv("maze", observation=obs_cfg)
    obs, _ = env.reset(seed=2)
    assert obs.shape == (5, 27, 64) and env.observation_space.contains(obs) and not obs[3:].any()
    for _ in range(20):  # 2 s turning on the spot at 0.5 rad/s
        obs, *_ = env.step(np.array([0.0, 0.5], np.float32))
    assert np.allclose(obs[3], 0.5 / np.pi) and np.allclose(obs[4], 1.0 / np.pi) and env.observation_space.contains(obs)
    state = env.get_state()
    ahead = env.step(np.array([0.1, -0.4], np.float32))[0]
    env.set_state(state)
    assert np.array_equal(env.step(np.array([0.1, -0.4], np.float32))[0], ahead)
    env.close()
    # a heading teacher's student takes its memory (distill's shared observation keys)
    stored = DistillConfig(teacher="x.pt", action_planes=True).student_run_config(
        ObservationConfig(kind="ranges", heading_memory_s=(3.0, 10.0))).observation
    assert stored.kind == "depth" and stored.heading_memory_s == (3.0, 10.0)

    torch.manual_seed(0)
    config = RunConfig(stages=(StageConfig(name="a", world="maze", max_steps=1),), observation=obs_cfg)
    policy = ActorCritic(config.network, (5, 27, 64), 0.22, 0.5)
    with torch.no_grad():
        policy.actor_head.weight.mul_(100)
    ckpt.save(tmp_path / "p.pt", ckpt.policy_payload(policy, config))
    contract = export(tmp_path / "p.pt", tmp_path / "out", frames=12, int8=False)
    assert contract["heading_memory_s"] == [1.0, 5.0] and contract["parity"]["passed"]
    frames = np.load(tmp_path / "out" / "frames.npz")["frames"]
    nav = Navigator.from_export(tmp_path / "out")
    turns: list[float] = []
    for f in frames:
        command = nav.act(f)
        window = [sum(turns[-n:]) * 0.1 / np.pi if turns else 0.0 for n in (10, 50)]
        assert np.allclose(nav.last_observation[0, 3], window[0], atol=1e-6)
        assert np.allclose(nav.last_observation[0, 4], window[1], atol=1e-6)
        turns.append(command[1])
    assert any(turns[:10]) and sum(turns[-10:]) != sum(turns)  # the two windows held different turns
    nav.reset()
    nav.act(frames[0])
    assert not nav.last_observation[0, 1:].any()  # a new run starts with no turn behind it
