"""The goal map (runtime/goalmap.py): what rays mark, the way it plans round what it has seen, the env's goal input
equal to the Navigator's from the same frames and poses, exact resume, and a goal-map export."""

from __future__ import annotations

import math

import numpy as np
import pytest

from depthnav.config.schema import ObservationConfig, OdometryConfig, TaskConfig
from depthnav.envs.env import DepthNavEnv
from depthnav.runtime.goalmap import GoalMap

PERFECT = OdometryConfig(scale_std=0, turn_scale_std=0, heading_walk_deg=0)


def wall_rays(distance_m: float, half_width_deg: float = 40.0, n: int = 41):
    """Rays from the origin facing +x onto a wall across the way at x = distance_m."""
    bearings = np.radians(np.linspace(half_width_deg, -half_width_deg, n))
    return bearings, distance_m / np.cos(bearings), np.ones(n, bool)


def test_rays_mark_the_floor_free_and_the_obstacle_occupied_and_a_person_who_leaves_is_cleared():
    m = GoalMap(lookahead_m=1.0, reach_m=3.0)
    m.reset(0.0, 0.0)
    bearings, ranges, hit = wall_rays(2.0)
    for _ in range(3):
        m.add_rays(0.0, 0.0, 0.0, bearings, ranges, hit)
    assert m.occupied[m.cell(2.0, 0.0)] and m.occupied[m.cell(2.0, 1.0)]
    assert m.logodds[m.cell(1.0, 0.0)] < 0 and m.logodds[m.cell(1.8, 0.5)] < 0  # the floor before it
    assert m.logodds[m.cell(2.6, 0.0)] == 0 and m.logodds[m.cell(0.0, 3.0)] == 0  # behind it, beside: unseen
    # beyond reach: free out to reach, no obstacle marked
    m.add_rays(0.0, 0.0, math.pi / 2, *wall_rays(5.0))
    assert m.logodds[m.cell(0.0, 2.5)] < 0 and not m.occupied[m.cell(0.0, 5.0)]
    # the wall was a person who walked on: the floor seen there again clears it (within a second of frames)
    for _ in range(10):
        m.add_rays(0.0, 0.0, 0.0, bearings, np.full_like(ranges, 2.8), np.zeros_like(hit))
    assert not m.occupied[m.cell(2.0, 0.0)]


def test_the_subgoal_goes_straight_on_an_empty_map_and_round_a_wall_it_has_seen():
    m = GoalMap(lookahead_m=1.0, reach_m=3.0)
    m.reset(0.0, 0.0)
    goal = (6.0, 0.0)
    sx, sy = m.subgoal(goal, 0.0, 0.0)
    assert abs(math.hypot(sx, sy) - 1.0) < 0.2 and abs(sy) < 0.15  # nothing seen: toward the goal
    # a wall across the way from y = -3 to y = +1 (seen), open beyond y = 1: the way bends left round its end
    bearings = np.radians(np.linspace(60, -60, 121))
    ranges = 2.0 / np.cos(bearings)
    y_end = 2.0 * np.tan(bearings)
    hit = (y_end > -3.0) & (y_end < 1.0)
    ranges = np.where(hit, ranges, 2.9)
    for _ in range(3):
        m.add_rays(0.0, 0.0, 0.0, bearings, ranges, hit)
    m.since_plan = m.replan_steps  # a replan is due
    sx, sy = m.subgoal(goal, 0.0, 0.0)
    assert sy > 0.4  # toward the wall's open end on the left
    assert m.subgoal((0.5, 0.3), 0.0, 0.0) == (0.5, 0.3)  # nearer than the lookahead: the goal itself


def test_a_pocket_seen_sends_the_way_back_out():
    """A U-shaped pocket opening west with the goal east beyond its end wall: once the pocket is mapped, the way
    from inside it leads out of its mouth, not into the end wall."""
    m = GoalMap(lookahead_m=1.0, reach_m=3.0)
    m.reset(0.0, 0.0)
    occ = m.logodds
    for x in np.arange(-2.0, 1.05, 0.05):  # side walls y = +-0.6 from x = -2 to 1, end wall at x = 1
        occ[m.cell(x, 0.6)] = occ[m.cell(x, -0.6)] = 3.0
    for y in np.arange(-0.6, 0.65, 0.05):
        occ[m.cell(1.0, y)] = 3.0
    sx, _ = m.subgoal((4.0, 0.0), 0.0, 0.0)
    assert sx < -0.6  # out through the mouth (west), the way round the pocket


def test_the_sectors_read_what_the_map_holds_round_the_robot():
    m = GoalMap(lookahead_m=1.0)
    m.reset(0.0, 0.0)
    m.logodds[m.cell(0.0, 0.75)] = 3.0  # 0.75 m to the left (north) of a robot facing east
    m.logodds[m.cell(-3.0, 0.0)] = 3.0  # behind, beyond reach
    out = m.sectors(0.0, 0.0, 0.0, 8)
    assert out[2] == pytest.approx(1 - 0.75 / 1.5, abs=0.05) and out.sum() == out[2]
    facing_north = m.sectors(0.0, 0.0, math.pi / 2, 8)
    assert facing_north[0] == out[2]  # now ahead


def test_walled_in_by_the_map_it_forgets_and_heads_for_the_goal():
    m = GoalMap(lookahead_m=1.0)
    m.reset(0.0, 0.0)
    for a in np.linspace(0, math.tau, 400):
        for r in (1.0, 1.07):  # two cells thick: a diagonal step cannot slip between its cells
            m.logodds[m.cell(r * math.cos(a), r * math.sin(a))] = 3.0
    assert m.subgoal((5.0, 0.0), 0.0, 0.0) == (5.0, 0.0)
    assert not m.occupied.any()


def test_a_mixed_pixel_at_an_obstacles_edge_is_no_obstacle_and_the_obstacle_stays():
    """A box's edge resized into the floor behind it gives a column of pixels between the two depths, which the
    0.85-of-floor rule calls an obstacle (a phantom the map keeps); mixed_step drops them, not the box."""
    from depthnav.config.schema import CameraConfig, PreprocessConfig
    from depthnav.envs.env import pipeline_params
    from depthnav.runtime.goalmap import FrameMapper, frame_rays, mixed_pixels
    from depthnav.sim.camera import contract_camera

    camera = CameraConfig()
    mapper = FrameMapper(GoalMap(), pipeline_params(camera, PreprocessConfig()), contract_camera(camera))
    floor = mapper.floor[:, 0]
    depth = np.tile(np.where(np.isfinite(floor), floor, 0.0)[:, None], (1, 64))  # the flat floor, nothing above it
    box = floor > 1.0  # rows where a box 1 m ahead hides the floor
    depth[box, 20:30] = 1.0
    depth[box, 30] = np.sqrt(floor[box] * 1.0)  # the edge column: between the box and the floor behind it
    mixed = mixed_pixels(depth, 0.1)
    assert mixed[box, 30].sum() >= 3 and not mixed[box, 20:30].any()
    rays = {step: frame_rays(depth, mapper.floor, mapper.ground, 3.0, mapper.fraction, step) for step in (0.0, 0.1)}
    _, free, hit, _ = rays[0.0]
    assert hit[30] and free[30] < 1.5  # the phantom: an obstacle ~1.2 m out where the floor runs on
    _, free, hit, _ = rays[0.1]
    assert not hit[30] and hit[20:30].all() and np.allclose(free[20:30], rays[0.0][1][20:30])
    assert not hit[40:].any()


def test_the_aligners_points_come_from_measured_pixels_and_the_maps_rays_from_all():
    """A wall 1.5 m ahead whose lowest rows were filled in 5 cm nearer (as inpainting fills a dark wall's holes from
    the floor below it): given the measured pixels, each column's point is that of its measured pixels alone (none
    where it has none), as if the filled ones held no data; the map's rays read the frame as it is."""
    from depthnav.config.schema import CameraConfig, PreprocessConfig
    from depthnav.envs.env import pipeline_params
    from depthnav.runtime.goalmap import FrameMapper, frame_rays
    from depthnav.sim.camera import contract_camera

    camera = CameraConfig()
    mapper = FrameMapper(GoalMap(), pipeline_params(camera, PreprocessConfig()), contract_camera(camera))
    floor = mapper.floor[:, 0]
    rows = np.flatnonzero(np.isfinite(floor) & (floor > 1.5))  # the rows that see the wall, not the floor before it
    depth = np.tile(np.where(np.isfinite(floor), floor, 0.0)[:, None], (1, 64))
    depth[rows] = 1.5
    filled = np.zeros(depth.shape, bool)
    filled[rows[-4:], :] = True
    filled[rows, 40:44] = True  # columns with no measured wall pixel
    depth[filled] = 1.45
    args = (mapper.floor, mapper.ground, 3.0, mapper.fraction)
    _, free_all, hit_all, points_all = frame_rays(depth, *args)
    _, free, hit, points = frame_rays(depth, *args, measured=~filled)
    _, _, _, points_dropped = frame_rays(np.where(filled, 0.0, depth), *args)
    assert np.array_equal(hit, hit_all) and np.array_equal(free, free_all)
    assert np.array_equal(points, points_dropped, equal_nan=True) and np.isnan(points[40:44]).all()
    assert np.all(points[:40, 0] - points_all[:40, 0] > 0.02)  # counted, the filled rows pulled the points in


@pytest.mark.parametrize("kind", ["depth", "ranges"])
def test_the_env_aims_at_the_maps_subgoal_and_resumes_exactly(kind):
    obs_cfg = ObservationConfig(kind=kind, action_planes=kind == "depth", goal_map_lookahead_m=1.5,
                                goal_map_sectors=8, range_encoding="inverse_depth", goal_map_mixed_step=0.1,
                                goal_map_align=kind == "depth")  # a depth env also aligns its frames
    task = TaskConfig(kind="pointgoal", odometry=PERFECT, goal_geodesic_m=(6.0, 15.0))
    a = DepthNavEnv("procedural:goal-train", task=task, sim="fast", observation=obs_cfg)
    a.reset(seed=3)
    rng = np.random.default_rng(0)
    actions = [np.array([0.2, w]) for w in rng.uniform(-0.8, 0.8, 80)]
    for act in actions[:40]:
        a.step(act)
    pose = a.odometry.pose
    assert a.goal_map.occupied.any() and (a.goal_map.logodds < 0).any()
    assert a.observation_space.contains(a._obs) and len(a.map_sectors) == 8
    if math.hypot(a.goal[0] - pose.x, a.goal[1] - pose.y) > 1.5:
        assert abs(math.hypot(a.goal_input[0] - pose.x, a.goal_input[1] - pose.y) - 1.5) < 0.35
    import io

    import torch

    buffer = io.BytesIO()
    torch.save(a.get_state(), buffer)  # as a checkpoint holds it: plain values only
    state = torch.load(io.BytesIO(buffer.getvalue()), weights_only=True)
    b = DepthNavEnv("procedural:goal-train", task=task, sim="fast", observation=obs_cfg)
    b.reset(seed=99)
    b.set_state(state)
    for act in actions[40:]:
        oa, ra, *_ = a.step(act)
        ob, rb, *_ = b.step(act)
        assert np.array_equal(oa, ob) and ra == rb
    assert np.array_equal(a.goal_map.logodds, b.goal_map.logodds)
    if kind == "depth":
        assert a.aligner.offset == b.aligner.offset and a.estimate == b.estimate
    a.close()
    b.close()


@pytest.mark.parametrize("mixed_step,align", [(0.0, False), (0.1, True)])
def test_a_goal_map_policy_exports_and_the_navigator_plans_as_the_env_does(tmp_path, mixed_step, align):
    """The export's parity runs the Navigator on the raw frames with the goals and odometry poses the env had;
    its goal planes equal the env's, so the map it builds from the frames plans the same subgoals (and, aligning
    its frames to the map, corrects the odometry as the env does)."""
    import torch

    from depthnav.config.schema import RunConfig, StageConfig
    from depthnav.errors import FrameError
    from depthnav.rl import checkpoint as ckpt
    from depthnav.rl.export import export
    from depthnav.rl.policy import ActorCritic
    from depthnav.runtime.deploy import Navigator, load_frames

    obs_cfg = ObservationConfig(action_planes=True, goal_map_lookahead_m=1.5, goal_map_sectors=8,
                                goal_map_mixed_step=mixed_step, goal_map_align=align)
    task = TaskConfig(kind="pointgoal", goal_geodesic_m=(6.0, 15.0))
    config = RunConfig(stages=(StageConfig(name="a", world="unseen", max_steps=1),), task=task, observation=obs_cfg)
    torch.manual_seed(1)
    ckpt.save(tmp_path / "p.pt", ckpt.policy_payload(ActorCritic(config.network, (1 + 2 + 3 + 8, 27, 64), 0.22, 0.5), config))
    contract = export(tmp_path / "p.pt", tmp_path / "out", world="unseen", frames=40, int8=False)
    assert contract["goal_map"]["lookahead_m"] == 1.5 and contract["parity"]["passed"]
    assert contract["goal_map"]["mixed_step"] == Navigator.from_export(tmp_path / "out").mapper.mixed_step == mixed_step
    assert contract["goal_map"]["align"] == bool(Navigator.from_export(tmp_path / "out").mapper.aligner) == align
    frames, goals, poses = load_frames(tmp_path / "out" / "frames.npz")
    with pytest.raises(FrameError, match="odometry pose"):
        Navigator.from_export(tmp_path / "out").act(frames[0], tuple(goals[0]))
    from depthnav.evaluation.bench import deploy_figures

    costs = deploy_figures(tmp_path / "out", 30)  # bench's deploy probe: the map's share of a frame, torch-free
    assert 0 < costs["goal_map_ms"]["p50"] <= costs["frame_640x360_ms"]["p50"] and costs["heavy_modules_loaded"] == "-"
    # the env's own goal planes along the same episode (export records seed 0 on unseen, the render at native size)
    from dataclasses import replace

    env = DepthNavEnv("unseen", camera=replace(config.camera, render="native"), task=task, train=False,
                      observation=obs_cfg, sim="pybullet")
    obs, _ = env.reset(seed=0)
    nav = Navigator.from_export(tmp_path / "out")
    policy, _, _ = ckpt.load_policy(tmp_path / "p.pt")
    for i in range(len(frames)):
        nav.act(frames[i], tuple(goals[i]), tuple(poses[i]))
        assert np.allclose(nav.last_observation[0, -11:, 0, 0], obs[-11:, 0, 0], atol=2e-3), i  # goal, sectors
        assert np.allclose(nav.pose_on_map, (env.estimate.x, env.estimate.y, env.estimate.yaw), atol=1e-3), i
        action = policy.act(torch.from_numpy(obs[None]), deterministic=True)[0][0].numpy()
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert (env.aligner is not None and env.aligner.offset != (0.0, 0.0, 0.0)) == align  # frames moved the pose
    env.close()
