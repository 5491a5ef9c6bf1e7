"""The privileged range sensor and the ranges observation of the teacher."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from depthnav.config.schema import CameraConfig, ObservationConfig
from depthnav.envs.env import DepthNavEnv
from depthnav.sim.ranges import RangeSensor
from depthnav.sim.robot import Pose

from conftest import write_world


def test_ranges_to_a_wall_ahead_follow_the_ray_angle():
    occ = np.zeros((100, 100), np.uint8)
    occ[:, 60:] = 1  # a wall at x = 3.0 m
    sensor = RangeSensor(ObservationConfig(rays=5, fov_deg=80), CameraConfig(mount_forward_m=0.0))
    ranges = sensor.read(occ, Pose(1.0, 2.5, 0.0))
    expected = 2.0 / np.cos(np.radians([40, 20, 0, -20, -40]))
    assert np.allclose(ranges, expected, atol=0.03)
    assert np.allclose(sensor.planar(ranges), 2.0, atol=0.03)


def test_ranges_are_capped_and_ray_zero_is_on_the_left():
    occ = np.zeros((200, 200), np.uint8)
    occ[150:, :] = 1  # a wall north (y >= 7.5 m), nothing else near
    sensor = RangeSensor(ObservationConfig(rays=3, fov_deg=90, max_range_m=4.0), CameraConfig(mount_forward_m=0.0))
    left, ahead, right = sensor.read(occ, Pose(5.0, 5.0, 0.0))  # facing east: the wall is on the left
    assert ahead == pytest.approx(4.0) and right == pytest.approx(4.0)
    assert left == pytest.approx(2.5 / math.sin(math.radians(45)), abs=0.03)


def test_ranges_env_passes_check_env_and_never_renders(tmp_path, monkeypatch):
    env = DepthNavEnv("corridor", observation=ObservationConfig(kind="ranges"))
    monkeypatch.setattr(env.camera, "render", lambda pose: pytest.fail("a ranges env rendered a frame"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (35,) and np.all(obs[:33] <= 1.0)
    obs, *_ = env.step(np.array([0.11, -0.5], np.float32))
    assert obs[33:] == pytest.approx([0.5, -1.0], abs=1e-5)  # the previous action, scaled
    env.close()


def test_ranges_depth_rule_fires_in_front_of_a_wall(tmp_path):
    world = write_world(tmp_path / "room.yaml")
    env = DepthNavEnv(str(world), observation=ObservationConfig(kind="ranges"))
    env.reset(seed=0, options={"pose": (2.5, 1.0, 0.0)})  # facing the east wall at x = 2.75 m
    collided = None
    for _ in range(40):
        _, reward, terminated, _, info = env.step(np.array([0.22, 0.0], np.float32))
        if terminated:
            collided = info["collision"]
            break
    assert collided == "depth" and reward == -100
    camera_x = env.robot.pose.x + env.camera_config.mount_forward_m
    assert 2.75 - camera_x <= 0.22  # it fired at the rule's 0.2 m, not at contact
    env.close()


def test_depth_env_offers_the_teachers_observation():
    env = DepthNavEnv("maze")
    env.reset(seed=1)
    priv = env.privileged_obs()
    assert priv.shape == (35,) and env.observation_space.shape == (1, 27, 64)
    env.close()


def test_inverse_depth_encoding_is_one_at_the_rule_on_every_ray(tmp_path):
    """range_encoding: inverse_depth feeds 0.2 m / optical-axis depth, capped at 1: the rule's threshold reads
    the same on the centre ray and at the edge of the view, where its range is 0.28 m."""
    world = write_world(tmp_path / "room.yaml")
    obs_cfg = ObservationConfig(kind="ranges", range_encoding="inverse_depth")
    env = DepthNavEnv(str(world), observation=obs_cfg)
    plain = DepthNavEnv(str(world), observation=ObservationConfig(kind="ranges"))
    for e in (env, plain):
        e.reset(seed=0, options={"pose": (2.0, 1.0, 0.0)})  # facing the east wall at x = 2.75 m
    ranges = plain.privileged_obs()[:33] * plain.observation.max_range_m
    encoded = env.privileged_obs()[:33]
    expected = np.minimum(1.0, env.touch_depth_m / env.range_sensor.planar(ranges))
    assert np.allclose(encoded, expected, atol=1e-6) and np.all((encoded > 0) & (encoded <= 1))
    # the wall is a plane square to the view: every ray reads the same optical-axis depth, so the same input
    assert np.ptp(encoded) < 0.02 and np.ptp(ranges) > 0.2
    assert env.observation_space.contains(env.privileged_obs())
    for e in (env, plain):
        e.close()


def test_unknown_range_encoding_is_one_line(tmp_path):
    from depthnav.config.schema import load_run_config
    from depthnav.errors import ConfigError

    path = tmp_path / "c.yaml"
    path.write_text("observation: {kind: ranges, range_encoding: log}\nstages: [{name: a, world: maze, max_steps: 10}]\n")
    with pytest.raises(ConfigError, match="range_encoding"):
        load_run_config(path)


def test_heading_memory_is_the_turn_of_the_last_seconds_and_survives_a_state_roundtrip():
    """observation.heading_memory_s: the sum of the executed w dt over each window, over pi (a teacher's values)."""
    from depthnav.config.schema import ObservationConfig
    from depthnav.envs.env import DepthNavEnv

    obs_cfg = ObservationConfig(kind="ranges", heading_memory_s=(1.0, 5.0))
    env = DepthNavEnv("maze", observation=obs_cfg)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (33 + 2 + 2,) and env.observation_space.contains(obs) and np.all(obs[-2:] == 0)
    for _ in range(20):  # 2 s of turning on the spot at 0.5 rad/s
        obs, *_ = env.step(np.array([0.0, 0.5], np.float32))
    assert obs[-2:] == pytest.approx([0.5 / np.pi, 1.0 / np.pi], abs=1e-6)
    state = env.get_state()
    for _ in range(5):
        env.step(np.array([0.0, -0.5], np.float32))
    env.set_state(state)
    again, *_ = env.step(np.array([0.0, 0.0], np.float32))
    assert again[-2:] == pytest.approx([0.45 / np.pi, 1.0 / np.pi], abs=1e-6)  # one still step pushed in
    assert np.all(env.reset(seed=1)[0][-2:] == 0)
    env.close()
