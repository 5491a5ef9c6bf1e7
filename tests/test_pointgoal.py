"""PointGoal: goals from the world, the goal observed from drifting odometry, success within the radius, SPL,
exact resume, and the CLI's refusals."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from typer.testing import CliRunner

from depthnav.cli import app
from depthnav.config.schema import ObservationConfig, OdometryConfig, TaskConfig
from depthnav.config.strictyaml import Invalid
from depthnav.envs.baselines import MapPlanner
from depthnav.envs.env import DepthNavEnv
from depthnav.envs.episodes import run_episode
from depthnav.envs.pointgoal import goal_features
from depthnav.errors import ConfigError

from conftest import write_world

PERFECT = OdometryConfig(scale_std=0, turn_scale_std=0, heading_walk_deg=0)


def pointgoal(world="unseen", **task) -> TaskConfig:
    return TaskConfig(kind="pointgoal", max_episode_steps=task.pop("max_episode_steps", 2500), **task)


@pytest.mark.parametrize("observation", [ObservationConfig(action_planes=True),
                                         ObservationConfig(kind="ranges", range_encoding="inverse_depth")],
                         ids=["depth", "ranges"])
def test_pointgoal_envs_pass_the_env_checker_and_carry_the_goal(observation):
    env = DepthNavEnv("unseen", task=pointgoal(odometry=PERFECT), observation=observation, sim="fast")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=4)
    pose = env.robot.pose
    expected = goal_features(info["goal"], pose, observation)  # perfect odometry: the true relative goal
    gx, gy = info["goal"]
    assert expected[0] == pytest.approx(min(math.hypot(gx - pose.x, gy - pose.y) / 10.0, 1.0))
    if observation.kind == "depth":
        assert obs.shape == (1 + 2 + 3, 27, 64)
        assert np.allclose(obs[-3:], expected[:, None, None])  # three constant planes after the command's
    else:
        assert obs.shape == (33 + 2 + 3,) and np.allclose(obs[-3:], expected)
    assert env.world.in_goal(gx, gy) and not env.world.in_goal(gx + 0.31, gy)  # the 0.3 m disk
    env.close()


def test_the_goal_comes_from_the_g_cells_the_world_list_or_the_task(tmp_path):
    env = DepthNavEnv("unseen", task=pointgoal(), sim="fast")
    goals = {env.reset(seed=s)[1]["goal"] for s in range(12)}
    cells = set(env.world.goal_points())
    assert goals <= cells and len(goals) > 3  # drawn per episode from the G cells' centres
    assert env.reset(seed=5)[1]["goal"] == env.reset(seed=5)[1]["goal"]  # from the episode seed
    env.close()
    world = write_world(tmp_path / "room.yaml")
    world.write_text(world.read_text() + "goals: [[1.6, 0.9], [2.2, 1.1]]\n")
    env = DepthNavEnv(str(world), task=pointgoal(), sim="fast")
    assert {env.reset(seed=s)[1]["goal"] for s in range(10)} == {(1.6, 0.9), (2.2, 1.1)}
    env.close()
    env = DepthNavEnv(str(world), task=pointgoal(goal=(2.0, 1.0)), sim="fast")
    assert env.reset(seed=1)[1]["goal"] == (2.0, 1.0)
    env.close()
    env = DepthNavEnv(str(world), task=pointgoal(goal=(0.1, 0.1)), sim="fast")  # inside the wall
    with pytest.raises(ConfigError, match=r"task.goal \[0.1, 0.1\]: not floor the robot can reach"):
        env.reset(seed=1)
    env.close()


def test_the_map_planner_reaches_the_goal_and_spl_counts_the_path():
    env = DepthNavEnv("unseen", task=pointgoal(), sim="fast")
    results = [run_episode(env, MapPlanner(env.task), s) for s in range(3)]
    for r in results:
        assert r.outcome == "success" and r.geodesic_m > 5
        assert r.spl == pytest.approx(r.geodesic_m / max(r.path_length_m, r.geodesic_m))
        assert 0.8 < r.spl <= 1.0  # the planner keeps off the walls, so it drives a little more than the shortest path
        assert math.hypot(r.trajectory[-1][0] - r.goal[0], r.trajectory[-1][1] - r.goal[1]) <= 0.3  # ends there
    env.close()
    env = DepthNavEnv("unseen", task=pointgoal(max_episode_steps=20), sim="fast")
    assert run_episode(env, MapPlanner(env.task), 0).spl == 0.0  # a timeout scores nothing
    env.close()


def test_with_a_stop_radius_the_robot_stops_where_its_odometry_says_and_the_true_pose_scores_it():
    from depthnav.sim.robot import Pose

    env = DepthNavEnv("unseen", task=pointgoal(odometry=PERFECT, stop_radius_m=0.1), sim="fast")
    _, info = env.reset(seed=4)
    (gx, gy), spawn = info["goal"], env.robot.pose
    still = np.zeros(2, np.float32)
    env.robot.set_pose(Pose(gx, gy, spawn.yaw))  # truly at the goal, the odometry still at the spawn: drives on
    env.odometry.pose = spawn
    _, _, terminated, _, info = env.step(still)
    assert not terminated and not info["goal_reached"] and not info["stopped"]
    env.robot.set_pose(spawn)  # the odometry at the goal, the robot at the spawn: it stops there, a miss
    env.odometry.pose = Pose(gx + 0.05, gy, spawn.yaw)
    _, _, terminated, _, info = env.step(still)
    assert terminated and info["stopped"] and not info["goal_reached"]
    env.robot.set_pose(Pose(gx + 0.2, gy, spawn.yaw))  # both within their radii: a success
    env.odometry.pose = Pose(gx + 0.05, gy, spawn.yaw)
    _, _, terminated, _, info = env.step(still)
    assert terminated and info["stopped"] and info["goal_reached"]
    env.close()
    # perfect odometry and the goal's own radius: the same episode as without a stop radius
    ends = []
    for stop in (None, 0.3):
        env = DepthNavEnv("unseen", task=pointgoal(odometry=PERFECT, stop_radius_m=stop), sim="fast")
        r = run_episode(env, MapPlanner(env.task), 0)
        ends.append((r.outcome, r.steps))
        env.close()
    assert ends[0] == ends[1] and ends[0][0] == "success"
    with pytest.raises(Invalid, match="pointgoal setting"):
        TaskConfig(stop_radius_m=0.1)  # a roam task has no goal point to stop at

def test_odometry_drifts_about_one_to_two_percent_of_the_distance():
    env = DepthNavEnv("unseen", task=pointgoal(), sim="fast")
    ratios = []
    for s in range(12):
        r = run_episode(env, MapPlanner(env.task), s)
        est = env.odometry.pose
        ratios.append(math.hypot(est.x - env.robot.pose.x, est.y - env.robot.pose.y) / r.path_length_m)
    assert 0.003 < float(np.mean(ratios)) < 0.03, ratios
    env.close()
    env = DepthNavEnv("unseen", task=pointgoal(odometry=PERFECT), sim="fast")
    run_episode(env, MapPlanner(env.task), 0)
    est, true = env.odometry.pose, env.robot.pose
    assert math.hypot(est.x - true.x, est.y - true.y) < 1e-6 and abs(math.remainder(est.yaw - true.yaw, math.tau)) < 1e-6
    env.close()


def test_a_pointgoal_env_resumes_exactly():
    task = pointgoal()
    a = DepthNavEnv("procedural:train", task=task, sim="fast", observation=ObservationConfig(action_planes=True))
    a.reset(seed=7)
    rng = np.random.default_rng(0)
    actions = [np.array([0.2, w]) for w in rng.uniform(-0.5, 0.5, 60)]
    for act in actions[:30]:
        a.step(act)
    state = a.get_state()
    b = DepthNavEnv("procedural:train", task=task, sim="fast", observation=ObservationConfig(action_planes=True))
    b.reset(seed=99)
    b.set_state(state)
    for act in actions[30:]:
        oa, ra, *_ = a.step(act)
        ob, rb, *_ = b.step(act)
        assert np.array_equal(oa, ob) and ra == rb
    assert a.goal == b.goal and a.odometry.pose == b.odometry.pose
    a.close()
    b.close()


def test_eval_refuses_a_roam_policy_for_pointgoal_and_a_bad_goal(tmp_path):
    runner = CliRunner()
    result = runner.invoke(app, ["eval", "--world", "unseen", "--task", "pointgoal", "--episodes", "1",
                                 "--checkpoint", "checkpoints/student.pt"])
    assert result.exit_code == 2 and "was trained for roam, its input has no goal" in result.output
    result = runner.invoke(app, ["eval", "--world", "unseen", "--task", "pointgoal", "--episodes", "1", "--sim", "fast",
                                 "--time-limit", "20", "--json", str(tmp_path / "default.json")])
    assert result.exit_code == 0, result.output  # --task pointgoal alone: the shipped pointgoal policy
    assert json.loads((tmp_path / "default.json").read_text())["checkpoint"].endswith("checkpoints/pointgoal.pt")
    result = runner.invoke(app, ["eval", "--world", "unseen", "--policy", "map", "--goal", "5,x", "--episodes", "1"])
    assert result.exit_code == 2 and "expected X,Y in metres" in result.output
    result = runner.invoke(app, ["eval", "--world", "unseen", "--policy", "map", "--task", "pointgoal", "--episodes", "2",
                                 "--sim", "fast", "--time-limit", "300", "--plot", str(tmp_path / "goals.png")])
    assert result.exit_code == 0 and "SPL" in result.output, result.output
    assert (tmp_path / "goals.png").read_bytes()[:4] == b"\x89PNG"  # paths with their goals drawn


def test_goal_splits_hold_the_pointgoal_families_and_the_roam_splits_stay_as_they_were():
    import hashlib

    from depthnav.config.schema import GOAL_FAMILIES, GeneratorConfig
    from depthnav.sim.worldgen import generate

    specs = [generate(GeneratorConfig(), "goal-validation", i) for i in range(40)]
    assert {s.description.split(";")[0] for s in specs} == set(GOAL_FAMILIES)
    assert all(s.open_floor and "S" not in s.grid and "G" not in s.grid for s in specs)
    assert generate(GeneratorConfig(), "goal-validation", 3) == specs[3]  # seeded
    assert generate(GeneratorConfig(), "goal-test", 3).grid != specs[3].grid  # a stream of its own
    digest = hashlib.sha256()  # the first 10 roam validation worlds, as before the pointgoal splits existed
    for i in range(10):
        s = generate(GeneratorConfig(), "validation", i)
        digest.update(repr((s.name, s.grid, s.description, s.obstacles)).encode())
    assert digest.hexdigest() == "7738e9a6791a2645bc15ab4b2bd7c2798db7b5f984d9051348d4446192c01e6d"


def test_goals_are_drawn_at_a_shortest_path_distance_in_range():
    env = DepthNavEnv("procedural:goal-validation", task=pointgoal(goal_geodesic_m=(3.0, 6.0)), sim="fast")
    lengths = [env.reset(seed=s)[1]["geodesic_m"] for s in range(15)]
    assert all(3.0 - 0.35 <= d <= 6.0 for d in lengths), lengths  # to the 0.3 m disk, not its centre
    env.close()


def test_pick_and_stage_gates_refuse_the_pointgoal_test_split(tmp_path):
    from depthnav.config.schema import load_run_config
    from depthnav.evaluation.pick import check_pick_world

    with pytest.raises(ConfigError, match="held-out"):
        check_pick_world("procedural:goal-test")
    check_pick_world("procedural:goal-validation")
    path = tmp_path / "c.yaml"
    path.write_text("stages:\n  - {name: s, world: maze, max_steps: 10,\n"
                    "     target: {metric: validation_success, threshold: 0.5, world: 'procedural:goal-test'}}\n")
    with pytest.raises(ConfigError, match="validation split only"):
        load_run_config(path)


def test_bug2_reaches_a_goal_across_an_open_room_from_odometry_alone(tmp_path):
    from depthnav.envs.baselines import Bug2

    world = write_world(tmp_path / "room.yaml")
    env = DepthNavEnv(str(world), task=pointgoal(goal=(2.4, 1.0), max_episode_steps=400), sim="fast")
    bug = Bug2(env.camera_config, env.preprocess_config, env.task)
    results = [run_episode(env, bug, s) for s in range(3)]
    assert all(r.outcome == "success" and r.spl > 0.5 for r in results), results
    env.close()
    result = CliRunner().invoke(app, ["eval", "--world", "maze", "--policy", "bug2", "--episodes", "1"])
    assert result.exit_code == 2 and "needs --task pointgoal" in result.output


def test_the_depthmap_baseline_builds_its_map_with_the_students_mixed_pixel_rule_and_reaches_a_goal(tmp_path):
    from depthnav.envs.episodes import eval_spec
    from depthnav.evaluation.evaluate import make_controller, override

    world = write_world(tmp_path / "room.yaml")
    config = override(None, ["observation.goal_map_mixed_step=0.1", "task.kind=pointgoal", "task.goal=[2.4, 1.0]"])
    spec = eval_spec(config, str(world), 40.0, sim="fast")
    pursuit = make_controller("depthmap", spec)
    assert pursuit.mapper.mixed_step == 0.1  # --set reaches the baseline's map as it reaches the student's
    env = spec.make()
    results = [run_episode(env, pursuit, s) for s in range(2)]
    assert all(r.outcome == "success" and r.spl > 0.5 for r in results), results
    env.close()


def test_a_pointgoal_export_carries_the_goal_and_the_navigator_takes_it(tmp_path):
    import torch

    from depthnav.config.schema import RunConfig, StageConfig
    from depthnav.errors import FrameError
    from depthnav.rl import checkpoint as ckpt
    from depthnav.rl.export import STOP_RADIUS_M, export
    from depthnav.rl.policy import ActorCritic
    from depthnav.runtime.deploy import Navigator, load_frames, replay

    config = RunConfig(stages=(StageConfig(name="a", world="unseen", max_steps=1),), task=pointgoal(),
                       observation=ObservationConfig(action_planes=True))
    torch.manual_seed(0)
    policy = ActorCritic(config.network, (1 + 2 + 3, 27, 64), 0.22, 0.5)
    ckpt.save(tmp_path / "p.pt", ckpt.policy_payload(policy, config))
    contract = export(tmp_path / "p.pt", tmp_path / "out", world="unseen", frames=8, int8=False)
    assert contract["goal"]["range_m"] == 10.0 and contract["goal"]["frame"].startswith("robot: x forward, y left")
    assert contract["goal"]["stop_radius_m"] == STOP_RADIUS_M < contract["goal"]["success_radius_m"]  # the node's stop
    assert contract["parity"]["passed"]  # ONNX against torch on the Navigator's own observations, goals included
    recorded = np.load(tmp_path / "out" / "frames.npz")
    assert recorded["goals"].shape == (8, 2)
    nav = Navigator.from_export(tmp_path / "out")
    with pytest.raises(FrameError, match="needs the goal"):
        nav.act(recorded["frames"][0])
    nav.act(recorded["frames"][0], (3.0, 4.0))
    assert np.allclose(nav.last_observation[0, -3:, 0, 0], [0.5, 0.6, 0.8])  # 5 m of 10, bearing atan2(4, 3)
    actions, _ = replay(tmp_path / "out", *load_frames(tmp_path / "out" / "frames.npz"), "frames.npz")
    assert actions.shape == (8, 2)
    np.savez(tmp_path / "bare.npz", frames=recorded["frames"])
    from depthnav.errors import RunDirError

    with pytest.raises(RunDirError, match="expected a 'goals' array"):
        replay(tmp_path / "out", *load_frames(tmp_path / "bare.npz"), "bare.npz")


def test_the_goal_the_env_observes_is_the_one_a_robot_passes_the_navigator():
    """The env's goal planes equal runtime.history.goal_features of the goal in the robot frame from odometry."""
    from depthnav.runtime.history import goal_in_robot_frame
    from depthnav.runtime.history import goal_features as robot_features

    env = DepthNavEnv("unseen", task=pointgoal(), sim="fast", observation=ObservationConfig(action_planes=True))
    obs, _ = env.reset(seed=2)
    for w in (0.3, -0.4, 0.1):
        obs, *_ = env.step(np.array([0.2, w]))
    x, y = goal_in_robot_frame(env.goal, env.odometry.pose.x, env.odometry.pose.y, env.odometry.pose.yaw)
    assert np.allclose(obs[-3:, 0, 0], robot_features(x, y, 10.0))
    env.close()


def test_the_trail_reads_old_crumbs_by_sector_in_the_robot_frame():
    from depthnav.runtime.trail import Trail

    trail = Trail(sectors=8, radius_m=3.0, spacing_m=0.25, skip_m=0.75)
    for i in range(13):  # east along y = 0 from x = 0 to x = 3: 13 crumbs
        trail.update(i * 0.25, 0.0)
    facing_west = trail.features(3.0, 0.0, math.pi)  # at the end, turned round: the path is ahead
    assert facing_west[0] > 0.5 and facing_west[1:].sum() == 0  # the last 0.75 m (3 crumbs) left out
    facing_north = trail.features(3.0, 0.0, math.pi / 2)  # the path is on the left (west, 90 deg)
    assert facing_north[2] > 0.5 and facing_north.sum() == facing_north[2]
    assert trail.features(10.0, 10.0, 0.0).sum() == 0  # nothing within 3 m
    copy = Trail(8)
    copy.set_state(trail.get_state())
    assert np.array_equal(copy.features(1.0, 1.0, 0.3), trail.features(1.0, 1.0, 0.3))


def test_the_trail_the_env_observes_is_the_one_the_navigator_computes_from_odometry():
    """An env with trail_sectors: its planes after the goal's are runtime.trail's, fed the odometry poses one per
    step, as the Navigator is on the robot; the teacher's vector carries the same values."""
    from depthnav.runtime.trail import Trail

    obs_cfg = ObservationConfig(action_planes=True, trail_sectors=8)
    env = DepthNavEnv("unseen", task=pointgoal(), sim="fast", observation=obs_cfg, privileged=True)
    assert env.observation_space.shape[0] == 1 + 2 + 3 + 8
    obs, _ = env.reset(seed=2)
    robot = Trail(8, obs_cfg.trail_radius_m, obs_cfg.trail_spacing_m)
    for k in range(60):
        pose = env.odometry.pose
        robot.update(pose.x, pose.y)
        assert np.allclose(obs[-8:, 0, 0], robot.features(pose.x, pose.y, pose.yaw))
        assert np.allclose(env.privileged_obs()[-8:], obs[-8:, 0, 0])
        obs, *_ = env.step(np.array([0.2, 0.6 if k % 20 < 10 else -0.6]))
    assert obs[-8:, 0, 0].sum() > 0  # it has been somewhere
    env.close()
    from depthnav.config.schema import RunConfig, StageConfig
    from depthnav.config.strictyaml import Invalid

    with pytest.raises(Invalid, match="needs task.kind pointgoal"):  # the loader names the file and the key
        RunConfig(stages=(StageConfig(name="a", world="unseen", max_steps=1),), observation=obs_cfg)


def test_a_trail_policy_exports_and_the_navigator_needs_the_odometry_pose(tmp_path):
    import torch

    from depthnav.config.schema import RunConfig, StageConfig
    from depthnav.errors import FrameError, RunDirError
    from depthnav.rl import checkpoint as ckpt
    from depthnav.rl.export import export
    from depthnav.rl.policy import ActorCritic
    from depthnav.runtime.deploy import Navigator, load_frames, replay

    config = RunConfig(stages=(StageConfig(name="a", world="unseen", max_steps=1),), task=pointgoal(),
                       observation=ObservationConfig(action_planes=True, trail_sectors=6))
    torch.manual_seed(1)
    ckpt.save(tmp_path / "p.pt", ckpt.policy_payload(ActorCritic(config.network, (1 + 2 + 3 + 6, 27, 64), 0.22, 0.5), config))
    contract = export(tmp_path / "p.pt", tmp_path / "out", world="unseen", frames=12, int8=False)
    assert contract["trail"]["sectors"] == 6 and contract["parity"]["passed"]
    frames, goals, poses = load_frames(tmp_path / "out" / "frames.npz")
    assert poses.shape == (12, 3)
    with pytest.raises(FrameError, match="odometry pose"):
        Navigator.from_export(tmp_path / "out").act(frames[0], tuple(goals[0]))
    actions, _ = replay(tmp_path / "out", frames, goals, poses, "frames.npz")
    assert actions.shape == (12, 2)
    with pytest.raises(RunDirError, match="'poses' array"):
        replay(tmp_path / "out", frames, goals, None, "frames.npz")
