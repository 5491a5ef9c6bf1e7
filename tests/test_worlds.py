"""World files are data: load, build, spawn clear of obstacles; bad files are clear errors."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from depthnav.errors import ConfigError
from depthnav.sim.worlds import OBSTACLE_CLASSES, World, load_world_spec

from conftest import write_world


def test_shipped_worlds_match_the_paper():
    maze, corridor, unseen = (load_world_spec(n) for n in ("maze", "corridor", "unseen"))
    assert not maze.obstacles
    assert {o.kind for o in corridor.obstacles} == set(OBSTACLE_CLASSES)
    assert {o.kind for o in unseen.obstacles} == set(OBSTACLE_CLASSES)
    assert "D" in unseen.grid and "R" in unseen.grid
    assert {(o.kind, o.at) for o in unseen.obstacles}.isdisjoint({(o.kind, o.at) for o in corridor.obstacles})


def test_spawns_are_clear_and_randomized():
    client = p.connect(p.DIRECT)
    world = World(load_world_spec("corridor"), client)
    rng = np.random.default_rng(0)
    poses = set()
    for _ in range(50):
        world.place_obstacles(rng)
        x, y, yaw = world.sample_spawn(rng, 0.3)
        assert world.is_free(x, y, 0.3)
        poses.add((round(x, 3), round(y, 3)))
    assert len(poses) == 50
    p.disconnect(client)


@pytest.mark.parametrize("grid, obstacles, expected", [
    ("###\n#S#\n###", "[]", "needs at least one goal cell"),
    ("####\n#SG#\n###", "[]", "same length"),
    ("####\n#SGX\n####", "[]", "unknown characters"),
    ("####\n#SG#\n####", "[{kind: sofa, at: [0.3, 0.3]}]", "obstacles[0].kind: expected one of"),
    ("####\n#SG#\n####", "[{kind: box, at: [9, 9]}]", "obstacles[0].at: must lie inside"),
])
def test_bad_world_files(tmp_path, grid, obstacles, expected):
    path = write_world(tmp_path / "w.yaml", grid, obstacles)
    with pytest.raises(ConfigError, match=None) as exc:
        load_world_spec(path)
    assert str(path) in str(exc.value) and expected in str(exc.value)


def test_unknown_world_name():
    with pytest.raises(ConfigError, match="no world named 'mase'"):
        load_world_spec("mase")


def test_every_unseen_episode_has_a_ground_truth_path():
    """The test world is fair: jittered obstacles never shut both ways round the loop."""
    from depthnav.envs.baselines import plan
    from depthnav.envs.env import DepthNavEnv
    from depthnav.sim.robot import RADIUS_M

    env = DepthNavEnv("unseen")
    for seed in range(10_000, 10_020):  # the first seeds `depthnav eval` uses
        env.reset(seed=seed)
        assert plan(env.world, (env.robot.pose.x, env.robot.pose.y), RADIUS_M + 0.1) is not None, seed
    env.close()
