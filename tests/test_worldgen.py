"""Procedural worlds: determinism, disjoint splits, solvability, strict config, cheap rebuilds, exact resume."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env

from depthnav.baselines import plan
from depthnav.config import FAMILIES, GeneratorConfig
from depthnav.env import DepthNavEnv
from depthnav.errors import ConfigError
from depthnav.robot import RADIUS_M
from depthnav.strictyaml import build
from depthnav.worldgen import generate, split_of
from depthnav.worlds import World


def test_same_index_same_world_and_splits_differ():
    cfg = GeneratorConfig()
    a, b = generate(cfg, "test", 7), generate(cfg, "test", 7)
    assert a == b
    grids = {split: generate(cfg, split, 7).grid for split in ("train", "validation", "test")}
    assert len(set(grids.values())) == 3


@pytest.mark.parametrize("family", FAMILIES)
def test_every_family_is_solvable_by_the_map_planner(family):
    cfg = GeneratorConfig(families=(family,))
    client = p.connect(p.DIRECT)
    try:
        for index in range(4):
            spec = generate(cfg, "validation", index)
            assert spec.description.startswith(family)
            world = World(spec, client)
            rng = np.random.default_rng(index)
            for _ in range(3):  # random spawns: a planner path to the goal from each
                x, y, _ = world.sample_spawn(rng, RADIUS_M + 0.2)
                path = plan(world, (x, y), RADIUS_M + 0.05)
                assert path is not None and world.in_goal(*path[-1]), (family, index)
            p.resetSimulation(physicsClientId=client)
    finally:
        p.disconnect(client)


def test_generated_worlds_vary_widths_obstacles_and_surfaces():
    specs = [generate(GeneratorConfig(), "train", i) for i in range(30)]
    assert {s.description.split(";")[0] for s in specs} == set(FAMILIES)
    obstacles = [o for s in specs for o in s.obstacles]
    assert {o.kind for o in obstacles} == {"person", "cabinet", "box", "brick"}
    scales = [o.scale for o in obstacles]
    assert 0.8 <= min(scales) < 0.9 and 1.1 < max(scales) <= 1.2
    assert {o.surface for o in obstacles} >= {"normal", "dark"}
    assert any("D" in s.grid for s in specs) and any("R" in s.grid for s in specs)


@pytest.mark.parametrize("data, key", [
    ({"families": ["loop", "spiral"]}, "families"),
    ({"width_m": [2.0, 1.0]}, "width_m"),
    ({"obstacles_per_10m2": -1}, "obstacles_per_10m2"),
    ({"every_episodes": 0}, "every_episodes"),
    ({"densty": 1}, "densty"),
])
def test_bad_generator_config_names_the_key(data, key):
    with pytest.raises(ConfigError, match=key):
        build(GeneratorConfig, data, "stage.generator")


def test_unknown_split_is_a_config_error():
    assert split_of("corridor") is None
    with pytest.raises(ConfigError, match="procedural:validation"):
        split_of("procedural:tset")


def test_env_rebuilds_without_leaking_bodies_and_eval_splits_follow_the_seed():
    env = DepthNavEnv("procedural:test")
    counts = []
    for seed in (3, 4, 3):
        env.reset(seed=seed)
        assert env.world.spec.name == f"procedural-test-{seed}"
        counts.append(p.getNumBodies(physicsClientId=env.client))
    assert counts[0] == counts[2]  # the same world rebuilt: the same bodies, nothing left over
    assert counts[0] == len(env.world.body_class) + 2  # walls and obstacles, floor, robot
    env.close()


def test_train_split_keeps_a_world_for_every_episodes_and_passes_check_env():
    env = DepthNavEnv("procedural:train", generator=GeneratorConfig(every_episodes=2))
    env.reset(seed=0)
    names = [env.world.spec.name]
    for _ in range(3):
        env.reset()
        names.append(env.world.spec.name)
    assert names[0] == names[1] and names[2] == names[3] and names[1] != names[2]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    env.close()


def test_state_restores_the_world_and_the_episode():
    env = DepthNavEnv("procedural:train", train=True)
    env.reset(seed=5)
    for _ in range(5):
        env.step(np.array([0.2, 0.1], np.float32))
    state = env.get_state()
    after = [env.step(np.array([0.2, -0.2], np.float32))[0] for _ in range(3)]
    other = DepthNavEnv("procedural:train", train=True)
    other.reset(seed=99)
    other.set_state(state)
    assert other.world.spec.name == env.world.spec.name
    again = [other.step(np.array([0.2, -0.2], np.float32))[0] for _ in range(3)]
    assert all(np.array_equal(a, b) for a, b in zip(after, again))
    env.close()
    other.close()
