"""The fast backend against PyBullet, the reference: depth per pixel, SSIM, surface masks, contact verdicts,
and the env contract (checker, determinism by seed, identical driving on both backends)."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from depthnav.envs.env import DepthNavEnv
from depthnav.evaluation.ssim import backend_agreement, contact_agreement


@pytest.mark.parametrize("world", ["maze", "corridor", "unseen", "procedural:validation"])
def test_depth_agrees_with_pybullet_on_500_poses(world):
    r = backend_agreement(world, poses=500, seed=1)
    assert r["pixels_within_1cm"] >= 0.99, r
    assert r["ssim_mean"] >= 0.98, r
    assert r["surface_mask_agreement"] >= 0.99, r


@pytest.mark.parametrize("world,poses", [("unseen", 10_000), ("corridor", 3_000), ("procedural:validation", 3_000)])
def test_contact_verdicts_agree_except_within_5mm_of_touching(world, poses):
    r = contact_agreement(world, poses=poses, seed=2)
    assert r["disagreements_beyond_5mm"] == 0, r
    assert 0.2 * poses < r["pybullet_contacts"] < 0.8 * poses, r  # the poses do probe both verdicts


@pytest.mark.parametrize("world", ["corridor", "procedural:train"])
def test_culling_obstacles_per_column_changes_no_pixel(world):
    """Each column's rays are tested only against the obstacles its fan can reach: the same depth and mask, to the
    bit, as testing every obstacle for every ray, from spawn poses and from poses anywhere (inside obstacles too)."""
    from depthnav.sim.robot import Pose

    env, rng = DepthNavEnv(world, sim="fast"), np.random.default_rng(4)
    for episode in range(6):
        env.reset(seed=episode)
        spec = env.world.spec
        for k in range(60):
            x, y, yaw = env.world.sample_spawn(rng, 0.05) if k % 2 else (
                rng.uniform(0, len(env.world.rows[0]) * spec.cell_m), rng.uniform(0, len(env.world.rows) * spec.cell_m),
                rng.uniform(-np.pi, np.pi))
            pose = Pose(float(x), float(y), float(yaw))
            env.camera.cull = True
            culled = env.camera.render(pose)
            env.camera.cull = False
            every = env.camera.render(pose)
            assert np.array_equal(culled[0], every[0])
            assert (culled[1] is None) == (every[1] is None)
            assert culled[1] is None or np.array_equal(culled[1], every[1])
    assert env.world.spec.obstacles  # the worlds have obstacles to cull
    env.close()


def test_fast_env_passes_the_checker_and_is_deterministic_by_seed():
    env = DepthNavEnv("procedural:validation", sim="fast", train=True)
    check_env(env, skip_render_check=True)

    def rollout():
        obs, _ = env.reset(seed=5)
        out = [obs]
        for t in range(60):
            obs, _, terminated, truncated, _ = env.step(np.array([0.2, 0.4 * np.sin(t / 7)], np.float32))
            out.append(obs)
            if terminated or truncated:
                break
        return out

    a, b = rollout(), rollout()
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    env.close()


def test_both_backends_drive_the_same_episode():
    """Same seed, same commands: the same trajectory and the same ending (the frames differ in < 1% of pixels)."""
    ends = {}
    for sim in ("pybullet", "fast"):
        env = DepthNavEnv("corridor", sim=sim)
        env.reset(seed=3)
        poses = []
        for t in range(400):
            _, _, terminated, truncated, info = env.step(np.array([0.22, 0.3 * np.sin(t / 15)], np.float32))
            poses.append(info["pose"])
            if terminated or truncated:
                break
        ends[sim] = (len(poses), info["collision"], (info["hit_class"], info["hit_surface"]), np.array(poses))
        env.close()
    (n_a, c_a, k_a, p_a), (n_b, c_b, k_b, p_b) = ends["pybullet"], ends["fast"]
    assert (n_a, c_a, k_a) == (n_b, c_b, k_b) and c_a is not None  # this drive does end in a collision
    assert np.abs(p_a - p_b).max() < 1e-9


@pytest.mark.parametrize("world", ["corridor", "unseen", "procedural:train"])
def test_fast_env_builds_no_pybullet_bodies_and_numbers_them_as_pybullet_does(world):
    reference, fast = DepthNavEnv(world), DepthNavEnv(world, sim="fast")
    try:
        assert fast.client is None
        for seed in (0, 1, 2):  # generated worlds: three different worlds, each built anew
            reference.reset(seed=seed)
            fast.reset(seed=seed)
            a, b = reference.world, fast.world
            assert (a.floor, a.obstacle_bodies, a.special_surface_bodies) == (b.floor, b.obstacle_bodies, b.special_surface_bodies)
            assert a.body_class == b.body_class and a.body_surface == b.body_surface
            assert a.poses == b.poses and np.array_equal(a.occupancy, b.occupancy)
    finally:
        reference.close()
        fast.close()


@pytest.mark.parametrize("sim", ["pybullet", "fast"])
def test_pixel_centres_put_the_flat_floor_where_the_stop_and_the_map_model_it(sim):
    """TinyRenderer samples row i at i + 1, half a row below the centre that safety.floor_depth assumes (and a resized
    native frame has): near the horizon the floor then reads under 0.85 of the model, an obstacle on the goal map.
    camera.pixel_centres renders at the centres; both backends still agree pixel for pixel."""
    from dataclasses import replace

    from depthnav.config.schema import ArtefactConfig, CameraConfig, PreprocessConfig
    from depthnav.envs.env import pipeline_params
    from depthnav.runtime.safety import floor_depth, frame_depth
    from depthnav.sim.camera import contract_camera

    clean = replace(CameraConfig(), artefacts=ArtefactConfig(range_holes=False, edge_dropout=False, surface_holes=False,
                                                             noise=False))
    params = pipeline_params(clean, PreprocessConfig())
    c = contract_camera(clean)
    model = floor_depth(params, c["height"], c["vfov_deg"], c["tilt_down_deg"], c["mount_height_m"])[13:18, 0]

    def floor_rows(camera):  # the flat floor's depth in rows 13-17: a row's most common value, farthest over spawns
        env = DepthNavEnv("procedural:validation", camera, train=False, sim=sim)
        seen = np.zeros(5)
        for seed in range(10):
            depth = frame_depth(env.reset(seed=seed)[0][0], params)
            for k, row in enumerate(np.round(depth[13:18], 2)):
                values, counts = np.unique(row, return_counts=True)
                seen[k] = max(seen[k], values[counts.argmax()]) if counts.max() >= 8 else seen[k]
        env.close()
        return seen

    assert np.allclose(floor_rows(replace(clean, pixel_centres=True)), model, rtol=0.02)
    assert floor_rows(clean)[0] < 0.85 * model[0]  # as trained to date: the far floor is an obstacle to the rule
    if sim == "fast":
        r = backend_agreement("procedural:validation", poses=50, seed=1, camera=replace(clean, pixel_centres=True))
        assert r["pixels_within_1cm"] >= 0.99, r
