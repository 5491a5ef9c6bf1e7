"""The odometry corrected on the map (runtime/localize.py): exact points keep an exact pose, a drifting odometry is
pulled back by the walls it has seen, a frame that says too little leaves the odometry's pose, and the state
resumes exactly."""

from __future__ import annotations

import math

import numpy as np

from depthnav.runtime.localize import MapAligner, obstacle_points

ROOM = (-1.0, 3.0, -1.0, 1.0)  # x0, x1, y0, y1: a 4 x 2 m room's walls


def room_points(x: float, y: float, yaw: float, n: int = 64, fov_deg: float = 87.0) -> np.ndarray:
    """What a camera at the robot's pose sees of the room's walls: the wall point of each of n bearings within
    reach (frame_rays' points and hits), N x 2 in the robot frame."""
    bearings = np.radians(np.linspace(fov_deg / 2, -fov_deg / 2, n))
    ranges = []
    for b in bearings:
        c, s = math.cos(yaw + b), math.sin(yaw + b)
        ts = [(ROOM[1] - x) / c if c > 1e-9 else math.inf, (ROOM[0] - x) / c if c < -1e-9 else math.inf,
              (ROOM[3] - y) / s if s > 1e-9 else math.inf, (ROOM[2] - y) / s if s < -1e-9 else math.inf]
        ranges.append(min(ts))
    r = np.array(ranges)
    return obstacle_points(0.0, np.stack([r * np.cos(bearings), r * np.sin(bearings)], 1), np.ones(n, bool))


def drive(aligner: MapAligner, truth: list[tuple[float, float, float]], odometry: list[tuple[float, float, float]]):
    """Feed the aligner each frame of a run (true poses for what is seen, odometry poses for what it is told);
    the largest position and heading error of its estimates."""
    worst_m, worst_deg = 0.0, 0.0
    for (x, y, yaw), odo in zip(truth, odometry):
        ex, ey, eyaw = aligner.update(*odo, room_points(x, y, yaw))
        worst_m = max(worst_m, math.hypot(ex - x, ey - y))
        worst_deg = max(worst_deg, abs(math.degrees(math.remainder(eyaw - yaw, math.tau))))
    return worst_m, worst_deg


def loop() -> list[tuple[float, float, float]]:
    """A run in the room (10 Hz): a look round on the spot, a drive down it, a turn back, a drive back."""
    poses = [(0.0, 0.0, math.radians(a)) for a in [*np.arange(0.0, 40.0, 3.0), *np.arange(40.0, 0.0, -3.0)]]
    poses += [(0.015 * i, 0.0, 0.0) for i in range(1, 120)]
    x = poses[-1][0]
    poses += [(x, 0.0, math.radians(a)) for a in np.arange(3.0, 181.0, 3.0)]
    poses += [(x - 0.015 * i, 0.0, math.pi) for i in range(1, 120)]
    return poses


def test_exact_points_and_odometry_keep_the_pose_exact():
    a = MapAligner()
    a.reset(0.0, 0.0)
    truth = loop()
    worst_m, worst_deg = drive(a, truth, truth)
    assert worst_m < 0.01 and worst_deg < 0.2


def test_a_drifting_odometry_is_held_to_the_walls_it_has_seen():
    """The odometry reads every turn 2% short and every metre 2% long (twice the simulator's default drift): by the
    run's end it is 3.6 deg and 0.11 m off; the aligner, seeing the room's walls, stays within a few centimetres
    and about a degree (what the turn back showed for the first time carries the turn's error)."""
    truth = loop()
    odometry, (ox, oy, oyaw) = [truth[0]], truth[0]
    for before, after in zip(truth, truth[1:]):
        turn = math.remainder(after[2] - before[2], math.tau) * 0.98
        step = math.hypot(after[0] - before[0], after[1] - before[1]) * 1.02
        direction = 1.0 if (after[0] - before[0]) * math.cos(before[2]) >= -1e-12 else -1.0
        ox, oy, oyaw = ox + direction * step * math.cos(oyaw), oy + direction * step * math.sin(oyaw), oyaw + turn
        odometry.append((ox, oy, oyaw))
    end = truth[-1]
    assert math.degrees(abs(odometry[-1][2] - end[2])) > 3 and math.hypot(ox - end[0], oy - end[1]) > 0.08
    a = MapAligner()
    a.reset(0.0, 0.0)
    drive(a, truth[:-1], odometry[:-1])
    ex, ey, eyaw = a.update(*odometry[-1], room_points(*end))
    assert math.hypot(ex - end[0], ey - end[1]) < 0.04 and abs(math.degrees(eyaw - end[2])) < 1.5


def test_a_frame_that_says_too_little_leaves_the_odometrys_pose():
    a = MapAligner()
    a.reset(0.0, 0.0)
    a.update(0.0, 0.0, 0.0, room_points(0.0, 0.0, 0.0))
    few = room_points(0.0, 0.0, 0.0)[:5]
    assert a.update(0.02, 0.01, 0.01, few) == (0.02, 0.01, 0.01)  # five points: no alignment
    assert a.update(0.03, 0.01, 0.01, np.zeros((0, 2))) == (0.03, 0.01, 0.01)


def test_the_aligner_resumes_exactly():
    truth = loop()
    a = MapAligner()
    a.reset(0.0, 0.0)
    drive(a, truth[:80], [(x + 0.001 * i, y, yaw) for i, (x, y, yaw) in enumerate(truth[:80])])
    b = MapAligner()
    b.set_state(a.get_state())
    for i, pose in enumerate(truth[80:120], start=80):
        odo = (pose[0] + 0.001 * i, pose[1], pose[2])
        assert a.update(*odo, room_points(*pose)) == b.update(*odo, room_points(*pose))
    assert np.array_equal(a.counts, b.counts) and np.array_equal(a.cov, b.cov)


def test_aligning_needs_a_goal_map():
    import pytest

    from depthnav.config.schema import ObservationConfig
    from depthnav.config.strictyaml import Invalid

    with pytest.raises(Invalid, match="needs goal_map_lookahead_m") as raised:
        ObservationConfig(goal_map_align=True)
    assert raised.value.key == "goal_map_align"  # the loader names the file and this key


def test_pick_keeps_the_alignment_in_the_copys_config_and_nothing_else_of_the_observation():
    import pytest

    from depthnav.config.schema import ObservationConfig, RunConfig, StageConfig, TaskConfig
    from depthnav.errors import ConfigError
    from depthnav.evaluation.pick import with_safety

    config = RunConfig(stages=(StageConfig(name="a", world="unseen", max_steps=1),), task=TaskConfig(kind="pointgoal"),
                       observation=ObservationConfig(goal_map_lookahead_m=1.5))
    kept = with_safety(config, ["observation.goal_map_align=true", "safety.stop_m=0.4"])
    assert kept.observation.goal_map_align and kept.safety.stop_m == 0.4 and not config.observation.goal_map_align
    with pytest.raises(ConfigError, match="safety"):
        with_safety(config, ["observation.history=2"])  # the network's input: not the pick's to change


def test_a_dark_walls_filled_in_depth_does_not_turn_the_pose(tmp_path):
    """The simulator's camera makes holes on a dark wall and the pipeline inpaints them from the floor below, a few
    cm nearer than the wall. Driving west along such a wall 1 m away, then arcing towards it (true poses, perfect
    odometry), the pose aligned on the measured pixels keeps its heading; aligned on every pixel it turns ~1 deg."""
    from conftest import write_world

    from depthnav.envs.env import DepthNavEnv
    from depthnav.runtime.goalmap import FrameMapper, GoalMap
    from depthnav.runtime.preprocess import measured_pixels
    from depthnav.sim.camera import apply_artefacts, contract_camera
    from depthnav.sim.fastsim import sample_shift
    from depthnav.sim.robot import Pose

    rows = ["#" * 8 + "D" * 16 + "#" * 16] + ["#" + "S" * 37 + "G#"] * 7 + ["#" * 40]  # the north wall dark at x 2-6 m
    world = str(write_world(tmp_path / "dark.yaml", "\n".join(rows), name="dark"))
    env = DepthNavEnv(world, sim="fast")  # its camera, artefacts and pipeline; the aligning mappers are the test's
    env.reset(seed=0)
    poses = [(7.0 - 0.017 * i, 1.0, math.pi) for i in range(60)]
    x, y, yaw = poses[-1]
    for _ in range(60):
        yaw -= math.radians(1.2)
        x, y = x + 0.017 * math.cos(yaw), y + 0.017 * math.sin(yaw)
        poses.append((x, y, yaw))
    worst = {}
    for measured in (True, False):
        mapper = FrameMapper(GoalMap(1.5), env.pipeline.params, contract_camera(env.camera_config), 0.1, True,
                             sample_shift(env.camera_config))
        mapper.reset(*poses[0][:2])
        rng, worst[measured] = np.random.default_rng(0), 0.0
        for pose in poses:
            env.robot.set_pose(Pose(*pose))
            clean, mask = env.camera.render(env.robot.pose)
            stages = env.pipeline.stages(apply_artefacts(clean, mask, env.camera.special, env.camera_config, rng))
            aligned = mapper.update(stages["output"], *pose, measured_pixels(stages) if measured else None)
            worst[measured] = max(worst[measured], abs(math.degrees(math.remainder(aligned[2] - pose[2], math.tau))))
    env.close()
    assert worst[True] < 0.3 and worst[False] > 0.8, worst
