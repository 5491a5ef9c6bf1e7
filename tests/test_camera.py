"""The simulated D455: metric planar depth, artefacts, the collision rule's calibration."""

from __future__ import annotations

import math

import numpy as np
import pytest

from depthnav.config.schema import ArtefactConfig, CameraConfig
from depthnav.envs.env import DepthNavEnv
from depthnav.sim.robot import Pose

from conftest import write_world

# A long room: the robot faces the east wall from various distances.
LONG = "\n".join(["#" * 40] + ["#" + "S" * 37 + "G#"] * 16 + ["#" * 40])
CLEAN = CameraConfig(tilt_deg=0.0, artefacts=ArtefactConfig(range_holes=False, edge_dropout=False, surface_holes=False, noise=False))


@pytest.fixture(scope="module")
def long_world(tmp_path_factory):
    return str(write_world(tmp_path_factory.mktemp("w") / "long.yaml", LONG, name="long"))


def facing_wall(env: DepthNavEnv, gap_m: float) -> np.ndarray:
    """Clean depth with the camera gap_m in front of the east wall's face (x = 9.75)."""
    env.reset(seed=0)
    x = 9.75 - gap_m - env.camera_config.mount_forward_m
    env.robot.set_pose(Pose(x, 2.25, 0.0))
    return env.camera.render(env.robot.pose)[0]


@pytest.mark.parametrize("render", ["direct", "native"])
@pytest.mark.parametrize("distance", [0.5, 1.0, 2.0, 4.0])
def test_planar_metric_depth_within_1cm(long_world, render, distance):
    env = DepthNavEnv(long_world, camera=CameraConfig(render=render, tilt_deg=0.0, artefacts=CLEAN.artefacts))
    depth = facing_wall(env, distance)
    # planar depth: the wall reads one distance across the view (not only at the centre pixel);
    # the middle third of the columns sees the end wall, not the side walls, up to 4 m
    h, w = depth.shape
    wall = depth[h // 4 : h // 2, w // 3 : 2 * w // 3]
    assert np.abs(wall - distance).max() < 0.01
    env.close()


def test_vertical_fov_follows_from_87_degrees_horizontal():
    cam = CameraConfig()
    assert cam.vfov_deg == pytest.approx(2 * math.degrees(math.atan(math.tan(math.radians(43.5)) * 9 / 16)))
    assert 56 < cam.vfov_deg < 57


def test_collision_rule_fires_at_15cm_not_at_50cm(long_world):
    env = DepthNavEnv(long_world, camera=CLEAN)
    for gap, fires in [(0.15, True), (0.5, False)]:
        env.reset(seed=0)
        env.robot.set_pose(Pose(9.75 - gap - env.camera_config.mount_forward_m, 2.25, 0.0))
        _, too_near = env._observe()
        assert too_near is fires, gap
    env.close()


def test_grayscale_value_7_is_about_20cm():
    cam = CameraConfig()
    assert 7 * cam.gray_max_m / 255 == pytest.approx(0.2, abs=0.005)


def test_artefacts_make_range_holes_and_noise_grows_with_distance(long_world):
    noisy = CameraConfig(artefacts=ArtefactConfig(range_holes=True, edge_dropout=False, surface_holes=False, noise=True))
    env = DepthNavEnv(long_world, camera=noisy)
    env.reset(seed=1)
    errors = {}
    for gap in (1.0, 4.0):
        env.robot.set_pose(Pose(9.75 - gap - noisy.mount_forward_m, 2.25, 0.0))
        clean, mask = env.camera.render(env.robot.pose)
        seen = apply(clean, mask, env)
        rows = slice(clean.shape[0] // 4, clean.shape[0] // 2)
        errors[gap] = np.std(seen[rows] - clean[rows])
    assert errors[4.0] > 4 * errors[1.0]  # quadratic growth
    assert errors[4.0] / 4.0 < 0.02  # the D455: under 2% at 4 m
    clean, mask = env.camera.render(Pose(9.75 - 0.1 - noisy.mount_forward_m, 2.25, 0.0))
    assert (apply(clean, mask, env) == 0).mean() > 0.5  # below the minimum range: no data
    env.close()


def apply(clean, mask, env):
    from depthnav.sim.camera import apply_artefacts

    return apply_artefacts(clean, mask, env.camera.special, env.camera_config, env.np_random)


def test_dark_surface_and_edges_make_holes(tmp_path):
    grid = "\n".join(["#" * 20] + ["#" + "S" * 17 + "GD"] * 6 + ["#" * 20])
    world = str(write_world(tmp_path / "dark.yaml", grid, obstacles="[{kind: box, at: [2.5, 1.0]}]", name="dark"))
    only_dark = CameraConfig(render="native", artefacts=ArtefactConfig(range_holes=False, edge_dropout=False, noise=False))
    env = DepthNavEnv(world, camera=only_dark)
    env.reset(seed=0)
    env.robot.set_pose(Pose(3.5, 1.0, 0.0))  # facing the dark east wall 1.4 m away
    clean, mask = env.camera.render(env.robot.pose)
    holes = apply(clean, mask, env) == 0
    on_dark = np.isin(mask, env.camera.special)
    assert on_dark.mean() > 0.1
    assert holes[on_dark].mean() == pytest.approx(0.85, abs=0.03) and not holes[~on_dark].any()
    only_edges = CameraConfig(render="native", artefacts=ArtefactConfig(range_holes=False, surface_holes=False, noise=False))
    env2 = DepthNavEnv(world, camera=only_edges)
    env2.reset(seed=0)
    env2.robot.set_pose(Pose(1.2, 1.0, 0.0))  # the box in front of the far wall: depth edges
    clean, mask = env2.camera.render(env2.robot.pose)
    holes = apply(clean, mask, env2) == 0
    assert 0 < holes.mean() < 0.2
    env.close()
    env2.close()
