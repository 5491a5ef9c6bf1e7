"""The safety stop (runtime/safety.py): what it lets through, when it turns, which way, and that the env's eval
controller and the torch-free Navigator run it alike."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from depthnav.config.schema import PreprocessConfig, RunConfig, SafetyConfig, StageConfig
from depthnav.envs.env import frame_floor_depth, pipeline_params
from depthnav.config.strictyaml import Invalid
from depthnav.envs.spec import EnvSpec
from depthnav.evaluation.evaluate import LearnedController, run_episode, safety_stop
from depthnav.rl import checkpoint as ckpt
from depthnav.rl.export import export
from depthnav.rl.policy import ActorCritic
from depthnav.runtime.deploy import Navigator
from depthnav.runtime.history import scaled_command
from depthnav.runtime.preprocess import Pipeline, depth_to_gray, normalize
from depthnav.runtime.safety import floor_depth

PRE = PreprocessConfig(encoding="log")  # the shipped student's grayscale
CONFIG = RunConfig(stages=(StageConfig(name="a", world="corridor", max_steps=1),), preprocess=PRE,
                   safety=SafetyConfig(stop_m=0.4))
W_MAX = CONFIG.task.w_max


def frame(depth_m: np.ndarray) -> np.ndarray:
    """The pipeline's output for a clean depth image already at its size (27 x 64)."""
    q = pipeline_params(CONFIG.camera, PRE)
    return normalize(depth_to_gray(depth_m, q.gray_max_m, q.encoding, q.near_m), q.mean, q.std)


def floor_scene() -> np.ndarray:
    """What the camera sees over an empty floor: the floor's depth on each row below the horizon, far above it."""
    return np.minimum(np.broadcast_to(frame_floor_depth(CONFIG.camera, PRE), (27, 64)), 7.0).astype(np.float32)


def with_brick(scene: np.ndarray, depth_m: float, cols: slice = slice(28, 37)) -> np.ndarray:
    scene = scene.copy()
    scene[19:27, cols] = depth_m  # a low brick's face fills the lowest rows of the crop
    return scene


def test_it_lets_the_floor_and_far_obstacles_through_and_turns_before_a_near_one():
    stop = safety_stop(CONFIG)
    drive = np.array([0.2, 0.3], np.float32)
    assert stop.command(frame(floor_scene()), drive) is drive
    assert stop.command(frame(with_brick(floor_scene(), 0.6)), drive) is drive  # beyond stop_m
    assert stop.command(frame(with_brick(floor_scene(), 0.3, slice(0, 10))), drive) is drive  # not ahead
    # near and ahead: a turn in place, the way the policy was turning, kept while the brick is there
    assert stop.command(frame(with_brick(floor_scene(), 0.3)), drive).tolist() == [0.0, W_MAX]
    other = np.array([0.2, -0.3], np.float32)
    assert stop.command(frame(with_brick(floor_scene(), 0.3)), other).tolist() == [0.0, W_MAX]
    assert stop.command(frame(floor_scene()), other) is other and stop.turn == 0.0  # clear: released
    # a policy going straight is turned toward the more open half: here a wall near on the left
    scene = with_brick(floor_scene(), 0.3)
    scene[:19, :24] = 0.8
    assert stop.command(frame(scene), np.array([0.2, 0.0], np.float32)).tolist() == [0.0, -W_MAX]


def test_a_few_pixels_of_noise_do_not_stop_it():
    stop = safety_stop(replace(CONFIG, safety=SafetyConfig(stop_m=0.4, pixels=3)))
    scene = floor_scene()
    scene[20, 30:32] = 0.3  # two near pixels
    drive = np.array([0.2, 0.0], np.float32)
    assert stop.command(frame(scene), drive) is drive
    scene[21, 30] = 0.3
    assert stop.command(frame(scene), drive)[0] == 0.0


def test_the_arc_check_keeps_the_footprint_off_what_it_saw_even_after_it_left_the_view():
    cfg = replace(CONFIG, safety=SafetyConfig(stop_m=0.4, horizon_s=2.0))
    brick = frame(with_brick(floor_scene(), 0.35, slice(48, 58)))  # right of the middle sectors: the stop lets it by
    right, left = np.array([0.2, -W_MAX], np.float32), np.array([0.2, W_MAX], np.float32)
    assert safety_stop(CONFIG).command(brick, right) is right
    stop = safety_stop(cfg)
    assert stop.command(brick, right).tolist() == pytest.approx([0.2, 0.0])  # that arc meets it: straight on
    stop.reset()
    assert stop.command(brick, left) is left  # turning away passes
    floor = frame(floor_scene())  # the brick is out of view now; the arc toward it is still refused
    assert stop.command(floor, right).tolist() == pytest.approx([0.2, 0.0])
    stop.reset()  # a new episode forgets it
    assert stop.command(floor, right) is right
    assert stop.fired == 0


def test_the_last_resort_turns_away_from_what_is_near_anywhere_in_view_and_backs_out_of_a_squeeze():
    cfg = replace(CONFIG, safety=SafetyConfig(stop_m=0.4, horizon_s=2.0, near_m=0.3))
    right_brick = frame(with_brick(floor_scene(), 0.25, slice(52, 62)))  # front-right, outside the middle sectors
    creep_right = np.array([0.02, -0.03], np.float32)
    assert safety_stop(replace(CONFIG, safety=SafetyConfig(stop_m=0.4))).command(right_brick, creep_right) is creep_right
    stop = safety_stop(cfg)
    assert stop.command(right_brick, creep_right).tolist() == [0.0, W_MAX]  # away from it, whatever the policy does
    left_brick = frame(with_brick(floor_scene(), 0.25, slice(2, 12)))
    assert stop.command(left_brick, creep_right).tolist() == [0.0, W_MAX]  # kept while something is that near
    assert stop.command(frame(floor_scene()), creep_right) is creep_right  # clear: released
    assert stop.command(left_brick, creep_right).tolist() == [0.0, -W_MAX]
    stop.reset()
    squeeze = frame(with_brick(with_brick(floor_scene(), 0.25, slice(2, 12)), 0.25, slice(52, 62)))
    commands = [stop.command(squeeze, creep_right).tolist() for _ in range(12)]
    assert commands[:10] == [pytest.approx([-0.1, 0.0])] * 10  # both sides near: reverse, for at most BACK_S
    assert commands[10][0] == 0.0 and abs(commands[10][1]) == W_MAX
    assert stop.cornered == 3 + 12  # since construction
    no_memory = safety_stop(replace(CONFIG, safety=SafetyConfig(stop_m=0.4, near_m=0.3)))
    assert no_memory.command(squeeze, creep_right)[0] == 0.0  # without the arc check's memory, no reverse
    with pytest.raises(Invalid, match="stop_m"):
        SafetyConfig(stop_m=0.4, near_m=0.4)
    slow_arc = np.array([0.08, -0.03], np.float32)  # slower than 0.1 m/s, faster than the default creep (0.05)
    plain = SafetyConfig(stop_m=0.4, near_m=0.3)
    assert safety_stop(replace(CONFIG, safety=plain)).command(right_brick, slow_arc) is slow_arc
    arcs_too = safety_stop(replace(CONFIG, safety=replace(plain, near_creep_m_s=0.1)))
    assert arcs_too.command(right_brick, slow_arc).tolist() == [0.0, W_MAX]
    with pytest.raises(Invalid, match=r"\(0, 0.22\] m/s"):
        SafetyConfig(stop_m=0.4, near_m=0.3, near_creep_m_s=0.0)


def test_a_reverse_reads_as_standing_still_in_the_policys_previous_command():
    assert scaled_command(np.array([-0.1, 0.5]), 0.2, 1.0).tolist() == [0.0, 0.5]
    assert scaled_command(np.array([0.1, -0.5]), 0.2, 1.0).tolist() == [0.5, -0.5]
    # a policy with a reverse gear reads its own reverse, down to its v_min
    assert scaled_command(np.array([-0.05, 0.5]), 0.2, 1.0, v_min=-0.1).tolist() == [-0.25, 0.5]
    assert scaled_command(np.array([-0.2, 0.5]), 0.2, 1.0, v_min=-0.1).tolist() == [-0.5, 0.5]


def test_a_policys_own_reverse_backs_off_what_is_ahead_unless_it_remembers_something_behind():
    """A reverse gear's command (v < 0) backs away from what is ahead: neither the stop ahead nor the last resort
    turns it; it passes while the footprint's way back meets no remembered point, else it is a turn in place."""
    cfg = replace(CONFIG, safety=SafetyConfig(stop_m=0.4, horizon_s=2.0, near_m=0.3))
    back = np.array([-0.1, 0.2], np.float32)
    near_ahead = frame(with_brick(floor_scene(), 0.25))
    stop = safety_stop(cfg)
    assert stop.command(near_ahead, np.array([0.2, 0.2], np.float32))[0] == 0.0  # driving on: turned
    assert stop.command(near_ahead, back) is back and stop.turn == 0.0
    for behind_m, passes in ((-0.5, True), (-0.115, False)):  # the footprint's rear edge is 0.099 m back
        stop.reset()
        stop.points, stop.counts = np.array([[behind_m] * 5, np.linspace(-0.05, 0.05, 5)]), [5]
        got = stop.command(near_ahead, back)
        assert (got is back) == passes and (passes or got.tolist() == pytest.approx([0.0, 0.2]))
    no_memory = safety_stop(replace(CONFIG, safety=SafetyConfig(stop_m=0.4)))
    assert no_memory.command(near_ahead, back) is back


def test_the_arc_checks_cut_to_points_near_the_path_counts_what_testing_every_point_counts():
    stop = safety_stop(replace(CONFIG, safety=SafetyConfig(stop_m=0.4, horizon_s=2.0)))
    hx, hy = stop.half
    rng = np.random.default_rng(0)
    for _ in range(300):
        n = int(rng.integers(1, 3000))
        x, y = rng.uniform(-1.0, 1.0, (2, n))
        v = float(rng.choice([0.0, rng.uniform(0.0, 0.26)]))
        w = float(rng.choice([0.0, 1e-6, 2e-3, rng.uniform(-W_MAX, W_MAX)]))
        t = np.arange(1, 21)[:, None] / 10.0  # every pose of the 2 s horizon against every point
        yaw = w * t
        px, py = (v * t, 0 * t) if abs(w) < 1e-9 else (v / w * np.sin(yaw), v / w * (1 - np.cos(yaw)))
        lx = np.cos(yaw) * (x - px) + np.sin(yaw) * (y - py)
        ly = -np.sin(yaw) * (x - px) + np.cos(yaw) * (y - py)
        expected = np.count_nonzero(((np.abs(lx) < hx) & (np.abs(ly) < hy)).any(axis=0))
        assert stop._arc_hits(x, y, v, w) == expected


def test_it_is_off_by_default_and_refused_for_a_ranges_policy():
    from depthnav.config.schema import ObservationConfig
    from depthnav.config.strictyaml import Invalid

    assert safety_stop(replace(CONFIG, safety=SafetyConfig())) is None
    with pytest.raises(Invalid, match="depth frame"):
        RunConfig(stages=CONFIG.stages, observation=ObservationConfig(kind="ranges"), safety=SafetyConfig(stop_m=0.4))
    with pytest.raises(Invalid, match="needs the stop"):
        SafetyConfig(horizon_s=1.0)  # the arc check belongs to the stop


class Straight:
    """A 'policy' that drives straight ahead at full speed whatever it sees."""

    def act_one(self, obs, deterministic=True):
        return np.array([CONFIG.task.v_max, 0.0], np.float32)


class Backer:
    """A 'policy' that reverses slowly whatever it sees (the stop's last resort's command, say)."""

    def act_one(self, obs, deterministic=True):
        return np.array([-0.1, 0.0], np.float32)


def test_an_eval_episode_executes_a_reverse_as_the_robot_does():
    """run_episode keeps commands inside the robot's ranges, not a forward-only policy's: a stop's reverse moves the
    robot back in eval as on the robot, and reversing is not standing still."""
    spec = EnvSpec("corridor", CONFIG.camera, PRE, replace(CONFIG.task, max_episode_steps=5), train=False, sim="fast")
    env = spec.make()
    poses = []
    try:
        result = run_episode(env, LearnedController(Backer()), 0, on_step=lambda e, o, i: poses.append(i["pose"]))
    finally:
        env.close()
    x, y, yaw = result.spawn
    back = [(p[0] - x) * np.cos(yaw) + (p[1] - y) * np.sin(yaw) for p in poses]
    assert back[-1] == pytest.approx(-0.1 * 0.1 * len(poses), abs=1e-3)
    assert result.longest_standstill_s == 0.0


def test_in_the_env_it_turns_a_straight_driver_away_from_what_it_would_hit():
    spec = EnvSpec("corridor", CONFIG.camera, PRE, replace(CONFIG.task, max_episode_steps=300), train=False, sim="fast")
    env = spec.make()
    try:
        for seed in range(3):
            blind = run_episode(env, LearnedController(Straight()), seed)
            guarded = LearnedController(Straight(), safety=safety_stop(CONFIG))
            result = run_episode(env, guarded, seed)
            assert blind.outcome == "collision"
            assert guarded.safety.fired > 0
            assert result.outcome != "collision" or result.steps > blind.steps
    finally:
        env.close()


@pytest.mark.parametrize("horizon_s, near_m", [(0.0, 0.0), (2.0, 0.0), (2.0, 0.35)])
def test_the_navigator_runs_the_contracts_safety_stop_as_the_eval_controller_does(tmp_path, horizon_s, near_m):
    torch.manual_seed(0)
    config = replace(CONFIG, safety=SafetyConfig(stop_m=0.4, horizon_s=horizon_s, near_m=near_m))
    policy = ActorCritic(config.network, (1, 27, 64), config.task.v_max, W_MAX)
    with torch.no_grad():
        policy.actor_head.bias[0] = -2.0  # a creeping policy (v ~ 0.004 m/s): the last resort acts on it
    path = tmp_path / "policy.pt"
    ckpt.save(path, ckpt.policy_payload(policy, config))
    contract = export(path, tmp_path / "export", frames=4, int8=False)
    assert contract["safety"] == {"stop_m": 0.4, "pixels": 3, "horizon_s": horizon_s, "near_m": near_m,
                                  "near_creep_m_s": 0.05, "footprint_m": [0.138, 0.178]}
    nav = Navigator.from_export(tmp_path / "export")
    controller = LearnedController(policy, safety=safety_stop(config))
    # raw 640 x 360 frames in millimetres: an empty floor, and a box face 0.3 m ahead in the lower middle
    params = pipeline_params(CONFIG.camera, PRE)
    full = floor_depth(replace(params, resize=False, crop=False), 360, CONFIG.camera.vfov_deg, CONFIG.camera.tilt_deg,
                       CONFIG.camera.mount_height_m)
    empty = (np.minimum(np.broadcast_to(full, (360, 640)), 7.0) * 1000).astype(np.uint16)
    boxed = empty.copy()
    boxed[180:270, 260:380] = 300
    pipeline = Pipeline(replace(params, noise=False))
    reversed_ = 0
    for raw, stops in ((empty, False), (boxed, True), (boxed, True), (empty, False)):
        got = np.array(nav.act(raw))
        obs = nav.last_observation[0]
        expected = controller.act(obs, None)
        assert np.abs(got - expected).max() <= 1e-5
        reversed_ += got[0] < 0
        assert (got[0] <= 0.0 and (abs(got[1]) == W_MAX or got[0] < 0)) == stops
        assert np.allclose(obs[0], pipeline(raw / 1000.0)[0], atol=1e-5)
    assert reversed_ == (2 if near_m else 0)  # the box 0.3 m ahead fills both halves within near_m: it backs off
    old = {k: v for k, v in contract.items() if k != "safety"}  # a contract written before the stop: none
    assert Navigator(old, tmp_path / "export").safety is None


def test_the_navigator_drives_a_reverse_gear_as_the_eval_controller_does(tmp_path):
    """A policy with a reverse gear: the contract's limits carry v_min, the torch-free runtime clips to it and its
    stop lets the reverse through as the eval controller's does."""
    torch.manual_seed(0)
    config = replace(CONFIG, task=replace(CONFIG.task, v_min=-0.1),
                     safety=SafetyConfig(stop_m=0.4, horizon_s=2.0, near_m=0.35))
    policy = ActorCritic(config.network, (1, 27, 64), config.task.v_max, W_MAX, v_min=-0.1)
    with torch.no_grad():
        policy.actor_head.bias[0] = -2.0  # v ~ -0.094 m/s
    path = tmp_path / "policy.pt"
    ckpt.save(path, ckpt.policy_payload(policy, config))
    contract = export(path, tmp_path / "export", frames=4, int8=False)
    assert contract["limits"]["v_min"] == -0.1
    nav = Navigator.from_export(tmp_path / "export")
    controller = LearnedController(policy, safety=safety_stop(config))
    raw = np.full((360, 640), 300, np.uint16)  # a wall 0.3 m ahead: driving on, the stop and last resort would turn
    for _ in range(3):
        got = np.array(nav.act(raw))
        assert np.abs(got - controller.act(nav.last_observation[0], None)).max() <= 1e-5
        assert got[0] == pytest.approx(-0.094, abs=1e-3)
