"""Procedural worlds: determinism, disjoint splits, solvability, strict config, cheap rebuilds, exact resume."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pybullet as p
import pytest
from gymnasium.utils.env_checker import check_env

from depthnav.envs.baselines import plan
from depthnav.config.schema import FAMILIES, GeneratorConfig
from depthnav.envs.env import DepthNavEnv
from depthnav.errors import ConfigError
from depthnav.sim.robot import RADIUS_M
from depthnav.config.strictyaml import build
from depthnav.config.world_names import split_of
from depthnav.sim.worldgen import generate
from depthnav.sim.worlds import World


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


@pytest.mark.parametrize("family", FAMILIES)
def test_200_worlds_of_each_family_are_valid_and_every_spawn_reaches_the_goal(family):
    """An independent check (scipy labelling of the map grown by the robot's radius), not the generator's own."""
    from scipy import ndimage

    from depthnav.sim.worlds import MAP_RES_M, occupancy_grid, wall_map

    cfg = GeneratorConfig(families=(family,))
    for index in range(200):
        spec = generate(cfg, "train", index)  # building the WorldSpec validates it (grid, spawn, goal, obstacles)
        walls = wall_map(spec.rows, spec.cell_m)
        poses = [(o.at[0], o.at[1], math.radians(o.yaw_deg)) for o in spec.obstacles]
        free = occupancy_grid(walls, spec.obstacles, poses, RADIUS_M + 0.05) == 0
        labels, _ = ndimage.label(free, structure=np.ones((3, 3)))
        k = int(round(spec.cell_m / MAP_RES_M))
        cells = lambda ch: np.kron(np.array([[c == ch for c in row] for row in spec.rows[::-1]]), np.ones((k, k), bool))  # noqa: E731
        spawn, goal = cells("S") & free, cells("G") & free
        assert spawn.any() and goal.any(), (family, index)
        assert set(np.unique(labels[spawn])) <= set(np.unique(labels[goal])), (family, index)


@pytest.mark.parametrize("lo, hi", [(0.6, 2.5), (0.9, 1.3), (1.05, 1.15)])
def test_drawn_widths_stay_in_their_range_on_the_cell_grid(lo, hi):
    from depthnav.sim.worldgen import CELL_M, _width

    rng = np.random.default_rng(0)
    widths = [_width(GeneratorConfig(width_m=(lo, hi), narrow_width_m=(0.6, 0.6)), rng) for _ in range(300)]
    assert all(lo - 1e-9 <= w <= hi + 1e-9 for w in widths)
    on_grid = [w for w in widths if abs(w / CELL_M - round(w / CELL_M)) < 1e-9]
    assert len(on_grid) >= 0.5 * len(widths) or hi - lo < CELL_M


def test_generated_worlds_vary_widths_obstacles_and_surfaces():
    specs = [generate(GeneratorConfig(), "train", i) for i in range(30)]
    assert {s.description.split(";")[0] for s in specs} == set(FAMILIES)
    obstacles = [o for s in specs for o in s.obstacles]
    assert {o.kind for o in obstacles} == {"person", "cabinet", "box", "brick"}
    scales = [o.scale for o in obstacles]
    assert 0.8 <= min(scales) < 0.9 and 1.1 < max(scales) <= 1.2
    assert {o.surface for o in obstacles} >= {"normal", "dark"}
    assert any("D" in s.grid for s in specs) and any("R" in s.grid for s in specs)
    cfg = GeneratorConfig()
    faces = dark = reflective = 0
    for spec in specs:  # wall cells that face the floor: the share in dark and reflective runs
        grid = np.array([list(r) for r in spec.rows])
        floor = np.isin(grid, list(".SG"))
        padded = np.pad(floor, 1)
        face = ~floor & (padded[:-2, 1:-1] | padded[2:, 1:-1] | padded[1:-1, :-2] | padded[1:-1, 2:])
        faces, dark, reflective = faces + face.sum(), dark + (grid == "D").sum(), reflective + (grid == "R").sum()
    assert 0.7 * cfg.dark_wall_rate <= dark / faces <= 1.3 * cfg.dark_wall_rate
    assert 0.7 * cfg.reflective_wall_rate <= reflective / faces <= 1.3 * cfg.reflective_wall_rate
    area = sum(np.isin(np.array([list(r) for r in s.rows]), list(".SG")).sum() * s.cell_m**2 for s in specs)
    per_10m2 = len(obstacles) / area * 10
    assert 0.6 * cfg.obstacles_per_10m2 <= per_10m2 <= 1.5 * cfg.obstacles_per_10m2  # halls get 1.5x


def test_route_jogs_step_a_leg_sideways_and_leave_other_worlds_alone():
    """A jog draws from its own stream: with jog_prob 0 or 1 every world but a jogged route is the same."""
    from depthnav.sim.worldgen import _jogs

    pts = [(0.0, 0.0), (6.0, 0.0), (6.0, 5.0)]
    jogged = _jogs(pts, 1.0, np.random.default_rng(0))
    assert len(jogged) == 5 and jogged[0] == pts[0]
    (ax, ay), (bx, _) = jogged[1], jogged[2]
    assert ax == bx and ay == 0.0  # the first leg (along x) steps sideways in y ...
    assert 0.6 <= math.dist(jogged[1], jogged[2]) <= 1.6  # ... 0.6-1.6 m long
    assert all(x0 == x1 or y0 == y1 for (x0, y0), (x1, y1) in zip(jogged, jogged[1:]))  # every leg on the grid axes
    assert _jogs(pts, 0.0, np.random.default_rng(0)) == pts
    plain, always = GeneratorConfig(jog_prob=0.0), GeneratorConfig(jog_prob=1.0)
    changed = {"route": 0}
    for index in range(40):
        a, b = generate(plain, "validation", index), generate(always, "validation", index)
        family = a.description.split(";")[0]
        if family != "route":
            assert a == b, index
        else:
            changed["route"] += a.grid != b.grid
    assert changed["route"] >= 5


@pytest.mark.parametrize("data, key", [
    ({"families": ["loop", "spiral"]}, "families"),
    ({"width_m": [2.0, 1.0]}, "width_m"),
    ({"obstacles_per_10m2": -1}, "obstacles_per_10m2"),
    ({"every_episodes": 0}, "every_episodes"),
    ({"jog_prob": 1.5}, "jog_prob"),
    ({"densty": 1}, "densty"),
    ({"replay_prob": 0.5}, "replay_worlds"),
    ({"replay_prob": 1.5, "replay_worlds": [3]}, "replay_prob"),
    ({"replay_worlds": [-1]}, "replay_worlds"),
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


def test_replayed_train_worlds_come_from_the_list_and_prob_0_changes_nothing():
    def names(generator: GeneratorConfig) -> list[str]:
        env = DepthNavEnv("procedural:train", generator=generator, sim="fast")
        out = []
        for seed in range(8):
            env.reset(seed=seed)
            out.append(env.world.spec.name)
        env.close()
        return out

    plain = names(GeneratorConfig())
    assert names(GeneratorConfig(replay_worlds=(5, 7), replay_prob=0.0)) == plain  # the RNG stream is untouched
    replayed = names(GeneratorConfig(replay_worlds=(5, 7), replay_prob=1.0))
    assert set(replayed) == {"procedural-train-5", "procedural-train-7"}
    half = names(GeneratorConfig(replay_worlds=(5,), replay_prob=0.5))
    assert 0 < half.count("procedural-train-5") < len(half)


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


def test_world_show_with_a_negative_index_is_one_line_exit_2(tmp_path):
    from typer.testing import CliRunner

    from depthnav.cli import app

    result = CliRunner().invoke(app, ["world", "show", "procedural:test", "--index", "-1", "--png", str(tmp_path / "w.png")])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert result.output.strip().splitlines() == ["error: procedural:test world index -1: indices start at 0"]
    assert not (tmp_path / "w.png").exists()
