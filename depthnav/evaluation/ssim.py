"""ssim-check: does the 0.1x resize keep the scene's structure, and may the direct render stand in?

How the two sizes are compared: the 64x36 image is scaled back up to 640x360 (bilinear) and
compared with the original at native size; scikit-image SSIM, data_range 255 (the fixed grayscale
scale), default 7x7 window. Frames are artefact-free (sensor noise is per-pixel and would be
averaged away by resizing, hiding what is asked: is the *structure* kept). The direct-path check
compares the 64x36 direct render with the resized native one at 64x36.

`backend_agreement` and `contact_agreement` validate the fast backend (fastsim.py) against PyBullet:
the same artefact-free direct frames from random free poses (per-pixel depth within 1 cm, SSIM of the
grayscale images, the dark/reflective surface mask) and the same contact verdicts on random poses
near walls and obstacles (disagreements counted apart within 5 mm of touching).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
from skimage.metrics import structural_similarity

from ..sim.camera import DepthCamera, apply_artefacts, render_size
from ..sim.fastsim import FastCamera, FastRobot
from ..config.schema import ArtefactConfig, CameraConfig, PreprocessConfig
from ..envs.env import DepthNavEnv, pipeline_params
from ..sim.quiet_pybullet import p
from ..sim.robot import Pose
from ..config.world_names import split_of

POSES_PER_WORLD = 50  # generated splits: a new world every 50 poses
from ..runtime.preprocess import Pipeline, depth_to_gray, resize
from ..files import save_figure


def ssim(a: np.ndarray, b: np.ndarray) -> float:
    return float(structural_similarity(a, b, data_range=255.0))


def ssim_check(world: str, frames: int, seed: int, camera: CameraConfig | None = None,
               preprocess: PreprocessConfig | None = None) -> tuple[dict, dict[str, np.ndarray]]:
    """SSIM statistics over `frames` random poses, and one frame's pipeline stages for the picture."""
    camera = camera or CameraConfig()
    preprocess = preprocess or PreprocessConfig()
    clean_native = replace(camera, render="native", artefacts=ArtefactConfig(
        range_holes=False, edge_dropout=False, surface_holes=False, noise=False))
    env = DepthNavEnv(world, clean_native, preprocess)
    size = render_size(replace(camera, render="direct"), preprocess.scale)
    direct = DepthCamera(replace(clean_native, render="direct"), env.client, size, [])
    params = pipeline_params(camera, preprocess)
    resized_vs_native, direct_vs_resized = [], []
    busiest, busiest_std = 0, -1.0
    for i in range(frames):
        env.reset(seed=seed + i)
        native = depth_to_gray(env.last_clean, camera.gray_max_m)
        small = resize(native, params.size)
        back = cv2.resize(small, (native.shape[1], native.shape[0]), interpolation=cv2.INTER_LINEAR)
        resized_vs_native.append(ssim(native, back))
        fast = depth_to_gray(direct.render(env.robot.pose)[0], camera.gray_max_m)
        direct_vs_resized.append(ssim(small, fast))
        if native.std() > busiest_std:
            busiest, busiest_std = i, float(native.std())
    # the picture: the pose with the most depth structure, sensor artefacts on, through every stage
    env.reset(seed=seed + busiest)
    rng = np.random.default_rng(seed)
    raw = apply_artefacts(env.last_clean, None, env.camera.special, replace(camera, render="native"), rng)
    stages = Pipeline(params).stages(raw, rng, train=True)
    env.close()

    def stats(values: list[float]) -> dict[str, float]:
        return {"mean": float(np.mean(values)), "min": float(np.min(values)), "max": float(np.max(values))}

    report = {"world": world, "frames": frames, "seed": seed, "paper_ssim": 0.9547,
              "resized_vs_native": stats(resized_vs_native), "direct_vs_resized_native": stats(direct_vs_resized),
              "comparison": "64x36 upscaled bilinear to 640x360 vs the native frame; direct 64x36 vs resized native; "
                            "skimage SSIM, data_range 255, artefact-free frames"}
    return report, stages


def stages_png(stages: dict[str, np.ndarray], out: Path) -> None:
    """One frame through every pipeline stage, side by side, on the fixed 0-255 scale."""
    from .plots import plt

    names = [k for k in ("raw", "resized", "cropped", "inpainted", "noised") if k in stages]
    fig, axes = plt.subplots(1, len(names), figsize=(4 * len(names), 3), dpi=100)
    for ax, name in zip(np.atleast_1d(axes), names):
        img = stages[name]
        ax.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
        ax.set_title(f"{name} {img.shape[1]}x{img.shape[0]}")
        ax.axis("off")
    fig.suptitle("pipeline stages (grayscale 0-255 = 0-7.3 m; black = no data)")
    fig.tight_layout()
    save_figure(fig, out)
    plt.close(fig)


def _worlds(world: str, poses: int, seed: int, camera: CameraConfig):
    """(env, pose count) per world: one env for a named world, one generated world per POSES_PER_WORLD poses."""
    env = DepthNavEnv(world, camera)
    if split_of(world) is None:
        env.reset(seed=seed)
        yield env, poses
    else:
        for k in range(-(-poses // POSES_PER_WORLD)):
            env.reset(seed=seed + k)
            yield env, min(POSES_PER_WORLD, poses - k * POSES_PER_WORLD)
    env.close()


def _random_pose(env: DepthNavEnv, rng: np.random.Generator, clearance_m: float, near_m: float | None = None) -> Pose:
    """A uniform pose whose centre is clear by clearance_m (and, with near_m, not clear by near_m)."""
    while True:
        x, y = rng.uniform(0, env.world.width_m), rng.uniform(0, env.world.height_m)
        if env.world.is_free(x, y, clearance_m) and (near_m is None or not env.world.is_free(x, y, near_m)):
            return Pose(x, y, rng.uniform(-np.pi, np.pi))


def backend_agreement(world: str, poses: int = 500, seed: int = 0, camera: CameraConfig | None = None,
                      preprocess: PreprocessConfig | None = None) -> dict:
    """Fast vs PyBullet depth on artefact-free direct frames from `poses` random free poses."""
    camera = replace(camera or CameraConfig(), render="direct")
    preprocess = preprocess or PreprocessConfig()
    size = render_size(camera, preprocess.scale)
    rng = np.random.default_rng(seed)
    within, ssims, mask_agree, pixels = 0, [], 0, 0
    for env, count in _worlds(world, poses, seed, camera):
        reference = DepthCamera(camera, env.client, size, env.world.special_surface_bodies)
        fast = FastCamera(camera, env.world, size)
        for _ in range(count):
            pose = _random_pose(env, rng, 0.15)
            env.robot.set_pose(pose)  # PyBullet draws the robot's body: keep it where the camera is
            a, mask_a = reference.render(pose)
            b, mask_b = fast.render(pose)
            within += int(np.count_nonzero(np.abs(a - b) <= 0.01))
            pixels += a.size
            ssims.append(ssim(depth_to_gray(a, camera.gray_max_m), depth_to_gray(b, camera.gray_max_m)))
            special_a = np.isin(mask_a, reference.special) if mask_a is not None else np.zeros(a.shape, bool)
            special_b = np.isin(mask_b, fast.special) if mask_b is not None else np.zeros(b.shape, bool)
            mask_agree += int(np.count_nonzero(special_a == special_b))
    return {"world": world, "poses": poses, "seed": seed, "pixels_within_1cm": within / pixels,
            "ssim_mean": float(np.mean(ssims)), "ssim_min": float(np.min(ssims)),
            "surface_mask_agreement": mask_agree / pixels}


def contact_agreement(world: str, poses: int = 10_000, seed: int = 0, tolerance_m: float = 0.005) -> dict:
    """Fast vs PyBullet contact verdicts on random poses near walls and obstacles (within 0.3 m of one)."""
    rng = np.random.default_rng(seed)
    agree, disagree_far, disagree_near, touching = 0, 0, 0, 0
    for env, count in _worlds(world, poses, seed, CameraConfig()):
        fast = FastRobot(env.world)
        for _ in range(count):
            pose = _random_pose(env, rng, 0.0, near_m=0.3)
            env.robot.set_pose(pose)
            fast.set_pose(pose)
            a, b = bool(env.robot.contacts()), bool(fast.contacts())
            touching += a
            if a == b:
                agree += 1
                continue
            gap = min((pt[8] for body in env.world.body_class
                       for pt in p.getClosestPoints(env.robot.body, body, 0.05, physicsClientId=env.client)), default=1.0)
            if abs(gap) <= tolerance_m:
                disagree_near += 1
            else:
                disagree_far += 1
    return {"world": world, "poses": poses, "seed": seed, "agreement": agree / poses, "pybullet_contacts": touching,
            "disagreements_within_5mm": disagree_near, "disagreements_beyond_5mm": disagree_far}
