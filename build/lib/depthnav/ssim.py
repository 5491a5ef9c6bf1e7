"""ssim-check: does the 0.1x resize keep the scene's structure, and may the direct render stand in?

How the two sizes are compared: the 64x36 image is scaled back up to 640x360 (bilinear) and
compared with the original at native size; scikit-image SSIM, data_range 255 (the fixed grayscale
scale), default 7x7 window. Frames are artefact-free (sensor noise is per-pixel and would be
averaged away by resizing, hiding what is asked: is the *structure* kept). The direct-path check
compares the 64x36 direct render with the resized native one at 64x36.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
from skimage.metrics import structural_similarity

from .camera import DepthCamera, apply_artefacts, render_size
from .config import ArtefactConfig, CameraConfig, PreprocessConfig
from .env import DepthNavEnv, pipeline_params
from .preprocess import Pipeline, depth_to_gray, resize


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
    fig.savefig(out)
    plt.close(fig)
