"""The Gymnasium env: contract, determinism, reward terms, collisions, robot kinematics."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import depthnav  # noqa: F401  (registers the ids)
from depthnav.envs.env import DepthNavEnv

from conftest import ROOM, write_world


@pytest.mark.parametrize("env_id", ["depthnav/Maze-v0", "depthnav/Corridor-v0", "depthnav/Unseen-v0"])
def test_every_world_passes_check_env_without_warnings(env_id):
    env = gym.make(env_id).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (1, 27, 64)
    assert np.allclose(env.action_space.low, [-1, -1]) and np.allclose(env.action_space.high, [1, 1])
    env.close()


def test_rgb_array_render_draws_the_map_and_the_robot():
    env = gym.make("depthnav/Maze-v0", render_mode="rgb_array").unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)  # the render check too
    env.reset(seed=3)
    image = env.render()
    occ = env.world.occupancy
    assert image.dtype == np.uint8 and image.shape == (*occ.shape, 3)
    pose = env.robot.pose
    row, col = int(occ.shape[0] - 1 - pose.y / 0.05), int(pose.x / 0.05)
    assert tuple(image[row, col]) in {(220, 40, 40), (40, 40, 220)}  # the robot is where its pose says
    assert (image == 60).all(axis=2).mean() == pytest.approx((occ > 0).mean(), abs=0.02)  # walls are the map's
    assert DepthNavEnv("maze").render() is None  # no render_mode: nothing drawn
    env.close()


def test_physical_action_space_for_the_projects_trainer():
    env = DepthNavEnv("maze")
    assert np.allclose(env.action_space.low, [0, -0.5]) and np.allclose(env.action_space.high, [0.22, 0.5])
    env.close()


def test_normalized_actions_map_to_the_command_and_pass_sb3s_checker():
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make("depthnav/Procedural-v0").unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check_env(env, warn=True, skip_render_check=True)
    # what is left is about the observation, by design (the paper's float input in [-1, 1], not uint8 pixels):
    # no warning about the action space any more
    messages = [str(w.message) for w in caught]
    assert messages and all("image" in m and "action" not in m for m in messages), messages
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([0.0, -1.0], np.float32))
    assert info["command"] == pytest.approx((0.11, -0.5), abs=1e-6)
    env.close()


def rollout(env, seed, steps=60):
    obs, info = env.reset(seed=seed)
    trace = [info["pose"]]
    for t in range(steps):
        obs, r, term, trunc, info = env.step(np.array([0.2, 0.3 * math.sin(t / 5)], np.float32))
        trace.append((info["pose"], r, float(obs.sum())))
        if term or trunc:
            break
    return trace


def test_same_seed_same_episode_other_seed_other():
    env = DepthNavEnv("corridor", train=True)
    a, b, c = rollout(env, 7), rollout(env, 7), rollout(env, 8)
    assert a == b and a != c
    env.close()


def test_straight_drive_distance_and_reward(tmp_path):
    grid = "\n".join(["#" * 48] + ["#" + "S" * 44 + "GG#"] * 5 + ["#" * 48])
    env = DepthNavEnv(str(write_world(tmp_path / "hall.yaml", grid, name="hall")))
    env.reset(seed=0, options={"pose": (0.5, 0.75, 0.0)})
    for _ in range(100):  # 10 s at 10 Hz
        _, reward, term, trunc, info = env.step(np.array([0.22, 0.0], np.float32))
        assert not term
    assert info["distance_m"] == pytest.approx(2.2, rel=0.02)
    assert info["pose"][0] - 0.5 == pytest.approx(2.2, rel=0.02)
    assert reward == pytest.approx(0.22 / 0.1)
    assert info["reward_terms"] == {"motion": pytest.approx(2.2), "collision": 0.0}
    from depthnav.config.schema import TaskConfig

    scaled = DepthNavEnv(str(write_world(tmp_path / "hall.yaml", grid, name="hall")), task=TaskConfig(motion_reward=0.5))
    scaled.reset(seed=0, options={"pose": (0.5, 0.75, 0.0)})
    assert scaled.step(np.array([0.22, 0.2], np.float32))[4]["reward_terms"]["motion"] == pytest.approx(0.5 * 0.22 / 0.3)
    scaled.close()


def test_collision_terminates_with_penalty_and_class(tmp_path):
    env = DepthNavEnv(str(write_world(tmp_path / "box.yaml", obstacles="[{kind: cabinet, at: [2.0, 1.0]}]")))
    env.reset(seed=0, options={"pose": (0.9, 1.0, 0.0)})
    for _ in range(100):
        _, reward, term, trunc, info = env.step(np.array([0.22, 0.0], np.float32))
        if term:
            break
    assert term and not trunc
    assert reward == -100 and info["reward_terms"]["collision"] == -100
    assert info["collision"] == "depth" and info["hit_class"] == "cabinet"
    assert info["pose"][0] < 2.0 - 0.225  # stopped before the cabinet's face


@pytest.mark.parametrize("sim", ["pybullet", "fast"])
def test_a_collision_names_the_surface_it_hit_on_both_backends(tmp_path, sim):
    """A dark cabinet and a dark wall (a grid's D cells): the surface the D455's depth fails on is reported."""
    dark_east = "\n".join(row[:-1] + "D" if "." in row else row for row in ROOM.strip().splitlines())
    cases = {"cabinet": write_world(tmp_path / "cabinet.yaml", obstacles="[{kind: cabinet, at: [2.0, 1.0], surface: dark}]"),
             "wall": write_world(tmp_path / "wall.yaml", dark_east)}
    for hit_class, world in cases.items():
        env = DepthNavEnv(str(world), sim=sim)
        env.reset(seed=0, options={"pose": (0.9, 1.0, 0.0)})
        for _ in range(200):
            _, _, term, _, info = env.step(np.array([0.22, 0.0], np.float32))
            if term:
                break
        env.close()
        assert term and (info["hit_class"], info["hit_surface"]) == (hit_class, "dark")


def test_physics_contact_catches_what_the_camera_cannot_see(tmp_path):
    # turning right in place, the rear-left corner swings into a brick behind the robot: out of view, so
    # only the physics contact can end the episode
    world = write_world(tmp_path / "brick.yaml", obstacles="[{kind: brick, at: [0.93, 1.175]}]")
    env = DepthNavEnv(str(world))
    _, info = env.reset(seed=0, options={"pose": (1.0, 1.0, 0.0)})
    for _ in range(40):
        before = info["pose"]
        _, reward, term, _, info = env.step(np.array([0.0, -0.5], np.float32))
        if term:
            break
    assert term and info["collision"] == "contact" and info["hit_class"] == "brick" and reward == -100
    assert info["pose"] == before and before[2] < 0  # it had turned, and the step into the brick was undone
    env.close()


def test_a_brick_ahead_ends_by_the_depth_rule_before_contact(tmp_path):
    world = write_world(tmp_path / "brick.yaml", obstacles="[{kind: brick, at: [1.5, 1.0], yaw_deg: 90}]")
    env = DepthNavEnv(str(world))
    env.reset(seed=0, options={"pose": (0.9, 1.0, 0.0)})
    for _ in range(60):
        _, _, term, _, info = env.step(np.array([0.22, 0.0], np.float32))
        if term:
            break
    assert term and info["collision"] == "depth" and info["hit_class"] == "brick"
    assert info["pose"][0] + 0.069 <= 1.5 - 0.075  # stopped short of the brick
    env.close()


def test_truncation_at_max_episode_steps(tmp_path):
    from depthnav.config.schema import TaskConfig

    env = DepthNavEnv(str(write_world(tmp_path / "room.yaml")), task=TaskConfig(max_episode_steps=5))
    env.reset(seed=0)
    for i in range(5):
        _, _, term, trunc, _ = env.step(np.array([0.0, 0.5], np.float32))
    assert trunc and not term


def test_state_round_trip_continues_identically():
    env = DepthNavEnv("corridor", train=True)
    env.reset(seed=3)
    for _ in range(5):
        env.step(np.array([0.2, 0.1], np.float32))
    state = env.get_state()
    after = [env.step(np.array([0.2, -0.1], np.float32))[0] for _ in range(5)]
    env.reset(seed=99)
    env.set_state(state)
    again = [env.step(np.array([0.2, -0.1], np.float32))[0] for _ in range(5)]
    assert all(np.array_equal(a, b) for a, b in zip(after, again))
    env.close()


def test_sensor_randomization_varies_per_training_episode_only_and_resumes_exactly():
    from dataclasses import replace as dc_replace

    from depthnav.config.schema import CameraConfig, RandomizeConfig

    cam = dc_replace(CameraConfig(), randomize=RandomizeConfig(tilt_deg=2, mount_height_m=0.01, hfov_deg=2,
                                                               surface_hole_prob=0.1, noise_scale=0.5))
    env = DepthNavEnv("maze", camera=cam, train=True)
    draws = []
    for seed in range(4):
        env.reset(seed=seed)
        c = env.episode_camera
        draws.append((c.tilt_deg, c.mount_height_m, c.hfov_deg))
        assert 8 <= c.tilt_deg <= 12 and 0.19 <= c.mount_height_m <= 0.21 and 85 <= c.hfov_deg <= 89
        assert 0.5 * 0.004 <= c.artefacts.noise_coeff <= 1.5 * 0.004
    assert len(set(draws)) == 4
    state = env.get_state()
    ahead = [env.step(np.array([0.1, 0.2], np.float32))[0] for _ in range(3)]
    other = DepthNavEnv("maze", camera=cam, train=True)
    other.reset(seed=99)
    other.set_state(state)
    assert other.episode_camera == env.episode_camera
    assert all(np.array_equal(a, b) for a, b in zip(ahead, [other.step(np.array([0.1, 0.2], np.float32))[0] for _ in range(3)]))
    nominal = DepthNavEnv("maze", camera=cam, train=False)
    nominal.reset(seed=0)
    assert nominal.episode_camera.tilt_deg == 10.0 and nominal.episode_camera.hfov_deg == 87.0
    for e in (env, other, nominal):
        e.close()


def test_action_latency_applies_each_command_one_step_late():
    from depthnav.config.schema import TaskConfig

    env = DepthNavEnv("maze", task=TaskConfig(action_latency_steps=1))
    env.reset(seed=0)
    _, _, _, _, first = env.step(np.array([0.2, 0.3], np.float32))
    _, _, _, _, second = env.step(np.array([0.0, 0.0], np.float32))
    assert first["command"] == (0.0, 0.0) and second["command"] == pytest.approx((0.2, 0.3))
    env.close()


def test_progress_reward_pays_for_the_shortest_path_and_ends_at_the_goal(tmp_path):
    from depthnav.config.schema import TaskConfig

    env = DepthNavEnv(str(write_world(tmp_path / "room.yaml")), task=TaskConfig(progress_reward=10.0))
    env.reset(seed=0, options={"pose": (0.5, 1.0, 0.0)})  # facing the goal cells on the east side
    _, reward, _, _, info = env.step(np.array([0.2, 0.0], np.float32))
    assert info["reward_terms"]["progress"] == pytest.approx(10 * 0.02, abs=0.05 * 10)  # 2 cm nearer (0.05 m grid)
    for _ in range(200):
        _, _, term, trunc, info = env.step(np.array([0.2, 0.0], np.float32))
        if term or trunc:
            break
    assert trunc and not term and info["goal_reached"]  # truncated (bootstrapped) at the goal, never a penalty
    turned = DepthNavEnv(str(write_world(tmp_path / "room.yaml")), task=TaskConfig(progress_reward=10.0))
    turned.reset(seed=0, options={"pose": (1.5, 1.0, math.pi)})  # driving away from the goal costs
    total = sum(turned.step(np.array([0.2, 0.0], np.float32))[4]["reward_terms"]["progress"] for _ in range(10))
    assert total == pytest.approx(-10 * 0.2, abs=1.5)  # 0.2 m further, on a 0.1 m grid
    env.close()
    turned.close()


def test_goal_reward_is_paid_once_and_ends_the_episode_as_terminal(tmp_path):
    from depthnav.config.schema import TaskConfig

    env = DepthNavEnv(str(write_world(tmp_path / "room.yaml")), task=TaskConfig(progress_reward=10.0, goal_reward=100.0))
    env.reset(seed=0, options={"pose": (0.5, 1.0, 0.0)})  # facing the goal cells on the east side
    paid = []
    for _ in range(200):
        _, _, term, trunc, info = env.step(np.array([0.2, 0.0], np.float32))
        paid.append(info["reward_terms"].get("goal", 0.0))
        if term or trunc:
            break
    assert term and not trunc and info["goal_reached"] and info["collision"] is None  # not bootstrapped: the bonus is all
    assert paid[-1] == 100.0 and sum(paid) == 100.0
    env.close()


def test_wall_follow_reward_pays_driving_at_the_set_distance_from_a_wall(tmp_path):
    from depthnav.config.schema import TaskConfig

    env = DepthNavEnv(str(write_world(tmp_path / "room.yaml")), task=TaskConfig(wall_follow_reward=1.0, wall_follow_m=0.4))
    paid = {}
    for y, v in ((0.65, 0.22), (0.55, 0.22), (0.65, 0.11), (0.65, 0.0), (1.0, 0.22)):  # floor y 0.25-1.75: y - 0.25 from the wall
        env.reset(seed=0, options={"pose": (1.0, y, 0.0)})  # heading east, along the south wall
        paid[y, v] = env.step(np.array([v, 0.0], np.float32))[4]["reward_terms"]["wall_follow"]
    assert paid[0.65, 0.22] == pytest.approx(1.0, abs=0.15)  # on the set distance, at full speed
    assert paid[0.65, 0.11] == pytest.approx(paid[0.65, 0.22] / 2, abs=0.01)  # in proportion to speed
    assert paid[0.65, 0.0] == 0.0  # parking by a wall is not paid
    assert paid[0.55, 0.22] == pytest.approx(0.5, abs=0.15)  # 0.3 m: halfway down the tent
    assert paid[1.0, 0.22] == 0.0  # 0.75 m: out of the tent
    assert "wall_follow" not in DepthNavEnv(str(write_world(tmp_path / "room.yaml"))).reset(seed=0)[1]["reward_terms"]
    env.close()


def test_wall_follow_towards_goal_pays_only_facing_down_the_shortest_path(tmp_path):
    from depthnav.config.schema import TaskConfig

    def paid(yaw: float, towards: bool) -> float:
        task = TaskConfig(wall_follow_reward=1.0, progress_reward=10.0, wall_follow_towards_goal=towards)
        env = DepthNavEnv(str(write_world(tmp_path / "room.yaml")), task=task)
        env.reset(seed=0, options={"pose": (1.0, 0.65, yaw)})  # 0.4 m off the south wall; the goal cells east
        pay = env.step(np.array([0.22, 0.0], np.float32))[4]["reward_terms"].get("wall_follow", 0.0)
        env.close()
        return pay

    assert paid(0.0, True) == pytest.approx(1.0, abs=0.15)  # east, towards the goal: paid as before
    assert paid(math.pi, False) == pytest.approx(1.0, abs=0.15)  # west along the same wall: paid without the gate
    assert paid(math.pi, True) == 0.0  # and not with it
    assert paid(0.5 * math.pi + 0.3, True) == 0.0  # north-north-west: more than 90 deg off the way to the goal


def test_step_penalty_is_paid_every_step_standing_or_driving(tmp_path):
    from depthnav.config.schema import TaskConfig

    env = DepthNavEnv(str(write_world(tmp_path / "room.yaml")), task=TaskConfig(step_penalty=0.5, motion_reward=0.0))
    env.reset(seed=0, options={"pose": (1.0, 1.0, 0.0)})
    for v in (0.0, 0.22):
        _, reward, _, _, info = env.step(np.array([v, 0.0], np.float32))
        assert info["reward_terms"]["time"] == -0.5 and reward == pytest.approx(-0.5)
    assert "time" not in DepthNavEnv(str(write_world(tmp_path / "room.yaml"))).reset(seed=0)[1]["reward_terms"]
    env.close()


def test_clearance_penalty_grows_as_the_robot_nears_a_wall(tmp_path):
    from depthnav.config.schema import TaskConfig
    from depthnav.sim.robot import RADIUS_M

    task = TaskConfig(clearance_penalty=1.0, clearance_m=0.5)
    env = DepthNavEnv(str(write_world(tmp_path / "room.yaml")), task=task)
    terms = {}
    for y in (1.0, 0.55, 0.45):  # the room's floor spans y 0.25-1.75: 0.75, 0.3 and 0.2 m from the south wall
        env.reset(seed=0, options={"pose": (1.5, y, 0.0)})
        terms[y] = env.step(np.array([0.0, 0.0], np.float32))[4]["reward_terms"]["clearance"]
    assert terms[1.0] == 0.0
    for y in (0.55, 0.45):
        gap = (y - 0.25) - RADIUS_M
        assert terms[y] == pytest.approx(-(1 - gap / 0.5), abs=0.12)  # within a 5 cm pixel of the map
    assert terms[0.45] < terms[0.55] <= 0.0
    assert "clearance" not in DepthNavEnv(str(write_world(tmp_path / "room.yaml"))).reset(seed=0)[1]["reward_terms"]
    env.close()
