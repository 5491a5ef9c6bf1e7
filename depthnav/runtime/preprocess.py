"""The paper's preprocessing, as small pure functions and one composed pipeline.

One pipeline serves training, evaluation and deployment (deploy.py imports this module; it must stay
free of torch and pybullet). Input: planar metric depth in metres, 0 = no data. Steps, in the
paper's order, each switchable (Table 2 ablation):

    depth (m) -> grayscale 0..255 -> resize x0.1 (INTER_AREA) -> keep upper rows -> Telea inpainting
      -> Gaussian noise std 15 (training only) -> normalize mean 0.5 std 0.5 -> [-1, 1]

Grayscale convention: ``gray = 255 * depth / gray_max_m`` with gray_max_m = 7.3 m, so the paper's
collision rule (value <= 7) is a depth of at most 0.2 m; bright = far, dark = near, 0 = hole.
Grayscale values stay float32 (not quantized to uint8): the conversion is exact and keeps the metric scale.
``encoding: log`` (an option, not the paper's) spends the scale on the near range instead:
``gray = 255 * ln(depth / near_m) / ln(gray_max_m / near_m)`` (near_m = 0.1 m; nearer depths read 1, never 0),
so 0.2-2 m take 137 gray levels instead of 63 and the training noise of 15 levels is 6 cm at 0.3 m instead of 43.

Resizing is hole-aware: INTER_AREA averages valid pixels only and a low-res pixel becomes a hole
when under half its source pixels had data. A plain INTER_AREA would average holes (0 = "very
near") into their neighbours and make phantom obstacles, the very failure the paper inpaints away.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from ..errors import FrameError


LOG_NEAR_M = 0.1  # log encoding: the depth at gray 0 (nearer depths read 1, since 0 means a hole)


@dataclass(frozen=True)
class PipelineParams:
    """Everything the pipeline needs; built from the run config, stored in the export contract."""

    gray_max_m: float = 7.3
    encoding: str = "linear"  # linear: the paper's gray = 255 * d / gray_max_m; log: the near range gets more levels
    near_m: float = LOG_NEAR_M
    resize: bool = True
    size: tuple[int, int] = (64, 36)  # (width, height) after resizing: the native 640x360 times 0.1
    crop: bool = True
    keep_rows: int = 27
    inpaint: bool = True
    inpaint_radius: float = 3.0
    noise: bool = True
    noise_std: float = 15.0
    normalize: bool = True
    mean: float = 0.5
    std: float = 0.5


def depth_to_gray(depth_m: np.ndarray, gray_max_m: float, encoding: str = "linear",
                  near_m: float = LOG_NEAR_M) -> np.ndarray:
    """Metric depth -> float32 grayscale in [0, 255] with fixed bounds (never the frame's own min/max); 0 stays a hole."""
    if not np.all(np.isfinite(depth_m)):
        raise FrameError("depth frame contains NaN or inf values")
    if encoding == "log":
        gray = 255.0 * np.log(np.maximum(depth_m, 1e-6) / near_m) / np.log(gray_max_m / near_m)
        return np.where(depth_m > 0, np.clip(gray, 1.0, 255.0), 0.0).astype(np.float32)
    return np.clip(depth_m * (255.0 / gray_max_m), 0.0, 255.0).astype(np.float32)


def gray_table(depth_unit_m: float, gray_max_m: float, encoding: str = "linear", near_m: float = LOG_NEAR_M
               ) -> np.ndarray:
    """depth_to_gray of every uint16 reading (metres = reading x depth_unit_m), so that a raw frame's grayscale
    is one lookup, `table[frame]`: the same values, elementwise, at a fraction of the log encoding's cost."""
    readings = np.arange(65536, dtype=np.float32) * np.float32(depth_unit_m)
    return depth_to_gray(readings, gray_max_m, encoding, near_m)


def gray_to_depth(gray: np.ndarray, gray_max_m: float, encoding: str = "linear",
                  near_m: float = LOG_NEAR_M) -> np.ndarray:
    """The inverse of depth_to_gray (0 stays 0): a hand-written controller reads metres back from the image."""
    if encoding == "log":
        return np.where(gray > 0, near_m * np.exp(gray / 255.0 * np.log(gray_max_m / near_m)), 0.0).astype(np.float32)
    return (gray * (gray_max_m / 255.0)).astype(np.float32)


def resize(gray: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Hole-aware INTER_AREA resize to size = (width, height); a frame already that size passes through."""
    h, w = gray.shape
    if tuple(size) == (w, h):
        return gray
    valid = (gray > 0).astype(np.float32)
    total = cv2.resize(gray, size, interpolation=cv2.INTER_AREA)
    fraction = cv2.resize(valid, size, interpolation=cv2.INTER_AREA)
    out = np.where(fraction >= 0.5, total / np.maximum(fraction, 1e-6), 0.0)
    return out.astype(np.float32)


def crop(gray: np.ndarray, keep_rows: int) -> np.ndarray:
    """Keep the upper keep_rows rows (the lower ones see only the flat floor)."""
    if keep_rows >= gray.shape[0]:
        raise FrameError(f"keep_rows must be < {gray.shape[0]} (image height), got {keep_rows}")
    return gray[:keep_rows]


def inpaint(gray: np.ndarray, radius: float) -> np.ndarray:
    """Fill holes (value 0) with OpenCV's Telea method; a frame with no data at all is returned as is."""
    holes = (gray <= 0).astype(np.uint8)
    if not holes.any() or holes.all():
        return gray
    return cv2.inpaint(gray.astype(np.float32), holes, radius, cv2.INPAINT_TELEA)


def measured_pixels(stages: dict[str, np.ndarray]) -> np.ndarray | None:
    """Where the output frame's depth was measured rather than filled in: the pixels that held data just before
    inpainting (a gray_stages dict); None if the pipeline does not inpaint (its holes are still 0 in the output)."""
    if "inpainted" not in stages:
        return None
    names = list(stages)
    return stages[names[names.index("inpainted") - 1]] > 0


def add_noise(gray: np.ndarray, std: float, rng: np.random.Generator) -> np.ndarray:
    """Training-time Gaussian noise on the 0-255 scale, clipped back to it."""
    noisy = gray + rng.standard_normal(gray.shape, dtype=np.float32) * np.float32(std)
    return np.clip(noisy, 0.0, 255.0).astype(np.float32)


def normalize(gray: np.ndarray, mean: float, std: float) -> np.ndarray:
    """[0, 255] -> [0, 1] -> (x - mean) / std: [-1, 1] for the paper's 0.5 / 0.5."""
    return ((gray / 255.0 - mean) / std).astype(np.float32)


def output_to_gray(frames: np.ndarray, params: PipelineParams) -> np.ndarray:
    """The pipeline's output (normalized or not, as it left it) back on the 0-255 scale."""
    return (frames * params.std + params.mean) * 255 if params.normalize else frames


def add_noise_to_output(frames: np.ndarray, params: PipelineParams, rng: np.random.Generator) -> np.ndarray:
    """The training noise on frames the pipeline gave without it: the same draw as the noise step, which comes
    just before normalizing."""
    noisy = add_noise(output_to_gray(frames, params), params.noise_std, rng)
    return normalize(noisy, params.mean, params.std) if params.normalize else noisy


class Pipeline:
    """The composed pipeline. `train=True` adds the noise step when it is switched on."""

    def __init__(self, params: PipelineParams):
        self.params = params

    def stages(self, depth_m: np.ndarray, rng: np.random.Generator | None = None, train: bool = False
               ) -> dict[str, np.ndarray]:
        """Every intermediate image, in order (for the ssim-check picture and for tests)."""
        q = self.params
        return self.gray_stages(depth_to_gray(depth_m, q.gray_max_m, q.encoding, q.near_m), rng, train)

    def gray_stages(self, raw: np.ndarray, rng: np.random.Generator | None = None, train: bool = False
                    ) -> dict[str, np.ndarray]:
        """The stages after the grayscale step, from a grayscale frame (depth_to_gray's, or gray_table's)."""
        q = self.params
        out = {"raw": raw}
        img = raw
        if q.resize:
            img = out["resized"] = resize(img, q.size)
        if q.crop:
            img = out["cropped"] = crop(img, q.keep_rows)
        if q.inpaint:
            img = out["inpainted"] = inpaint(img, q.inpaint_radius)
        if train and q.noise:
            img = out["noised"] = add_noise(img, q.noise_std, rng if rng is not None else np.random.default_rng())
        if q.normalize:
            img = out["normalized"] = normalize(img, q.mean, q.std)
        out["output"] = img
        return out

    def __call__(self, depth_m: np.ndarray, rng: np.random.Generator | None = None, train: bool = False) -> np.ndarray:
        """Metric depth (H x W, metres) -> observation (1 x h x w float32)."""
        return self.stages(depth_m, rng, train)["output"][None]

    def output_shape(self, height: int, width: int) -> tuple[int, int, int]:
        q = self.params
        if q.resize:
            width, height = q.size
        if q.crop:
            height = q.keep_rows
        return 1, height, width

    @property
    def bounds(self) -> tuple[float, float]:
        q = self.params
        return ((0 - q.mean) / q.std, (1 - q.mean) / q.std) if q.normalize else (0.0, 255.0)
