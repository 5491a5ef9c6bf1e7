"""Simulated RealSense D455 depth stream: PyBullet render -> planar metric depth -> sensor artefacts.

Two render paths feed the same pipeline: ``native`` renders 640x360 (faithful, slow) and ``direct``
renders at the pipeline's resized size (64x36 for scale 0.1; fast). Depth is planar (z along the
optical axis) in metres, 0 meaning "no data", like the real sensor's depth frames.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from .quiet_pybullet import p

from ..config.schema import ArtefactConfig, CameraConfig
from .robot import Pose


# the projection's x and y offsets, times 1 / size (half a pixel in NDC), that move TinyRenderer's samples (x = j,
# y = i + 1, rows downward) to the pixel centres: the signs measured against the fast backend's centres (99.95% of
# pixels within 1 cm against 47% or less with either sign flipped; tests/test_fastsim.py)
PIXEL_SHIFT = (1.0, 1.0)


def render_size(camera: CameraConfig, scale: float | None) -> tuple[int, int]:
    """(width, height) actually rendered: native, or native * scale on the direct path."""
    if camera.render == "direct" and scale is not None:
        return max(1, round(camera.width * scale)), max(1, round(camera.height * scale))
    return camera.width, camera.height


def intrinsics(camera: CameraConfig, width: int, height: int) -> dict[str, float]:
    """Pinhole intrinsics (pixels) for an image of the given size with the camera's FOV."""
    fx = (width / 2) / math.tan(math.radians(camera.hfov_deg) / 2)
    fy = (height / 2) / math.tan(math.radians(camera.vfov_deg) / 2)
    return {"fx": fx, "fy": fy, "cx": width / 2, "cy": height / 2, "width": width, "height": height}


def contract_camera(camera: CameraConfig) -> dict[str, float]:
    """The export contract's "camera" keys: intrinsics of the native frame, FOV and mount (what the robot's
    safety stop is built from, here and in the torch-free runtime)."""
    return {**intrinsics(camera, camera.width, camera.height), "hfov_deg": camera.hfov_deg,
            "vfov_deg": camera.vfov_deg, "mount_height_m": camera.mount_height_m,
            "mount_forward_m": camera.mount_forward_m, "tilt_down_deg": camera.tilt_deg}


class DepthCamera:
    """Renders depth from the robot's camera mount in one PyBullet client."""

    def __init__(self, camera: CameraConfig, client: int, size: tuple[int, int], special_bodies: list[int]):
        self.config = camera
        self.client = client
        self.width, self.height = size
        self.special = np.array(sorted(special_bodies), np.int32)
        self.projection = list(p.computeProjectionMatrixFOV(
            camera.vfov_deg, self.width / self.height, camera.near_clip_m, camera.far_clip_m))
        if camera.pixel_centres:  # shift the image half a pixel so that TinyRenderer's samples fall on the centres
            self.projection[8] += PIXEL_SHIFT[0] / self.width
            self.projection[9] += PIXEL_SHIFT[1] / self.height

    def render(self, pose: Pose) -> tuple[np.ndarray, np.ndarray | None]:
        """Clean planar depth (H x W float32, metres) and, if the world has special surfaces, the body mask."""
        cfg = self.config
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        eye = [pose.x + cfg.mount_forward_m * c, pose.y + cfg.mount_forward_m * s, cfg.mount_height_m]
        tilt = math.radians(cfg.tilt_deg)
        target = [eye[0] + c * math.cos(tilt), eye[1] + s * math.cos(tilt), eye[2] - math.sin(tilt)]
        view = p.computeViewMatrix(eye, target, [0, 0, 1], physicsClientId=self.client)
        want_mask = self.special.size > 0
        flags = 0 if want_mask else p.ER_NO_SEGMENTATION_MASK
        _, _, _, zbuf, seg = p.getCameraImage(self.width, self.height, view, self.projection, renderer=p.ER_TINY_RENDERER,
                                              flags=flags, physicsClientId=self.client)
        zbuf = np.asarray(zbuf, np.float32).reshape(self.height, self.width)
        near, far = cfg.near_clip_m, cfg.far_clip_m
        depth = (far * near / (far - (far - near) * zbuf)).astype(np.float32)  # linearized z-buffer
        # a z-buffer value outside [0, 1] (NaN, or a division by ~zero) is untrustworthy: a hole, as on the real sensor
        depth[~(np.isfinite(depth) & (depth >= 0) & (depth <= far * 1.001))] = 0.0
        mask = np.asarray(seg, np.int32).reshape(self.height, self.width) if want_mask else None
        return depth, mask


def apply_artefacts(depth: np.ndarray, mask: np.ndarray | None, special: np.ndarray, camera: CameraConfig,
                    rng: np.random.Generator) -> np.ndarray:
    """The D455's failure modes on a clean depth frame; returns a new frame with 0 where data is missing.

    The random draws are numpy's, in a fixed order (noise, edge band, dark surfaces), so that a seed gives the
    same frames on either backend; the per-pixel work is one compiled pass (`_artefacts`), as a dozen small
    numpy operations on a 64x36 frame cost more in call overhead than in arithmetic."""
    art: ArtefactConfig = camera.artefacts
    shape = depth.shape
    noise = rng.standard_normal(shape, dtype=np.float32) if art.noise else np.zeros((0, 0), np.float32)
    edges = art.edge_dropout and art.edge_band_px > 0
    # the band is edge_band_px wide at 640 px; at lower resolutions it is a dilation of round(band) pixels, or,
    # under one pixel, a drop of each edge pixel with probability `band`
    band = art.edge_band_px * (depth.shape[1] / camera.width)
    edge_draw = rng.random(shape) if edges and band < 1 else np.zeros((0, 0))
    surface = art.surface_holes and mask is not None and special.size > 0
    surface_draw = rng.random(shape) if surface else np.zeros((0, 0))
    out = np.empty(shape, np.float32)
    _artefacts(depth.astype(np.float32, copy=False), noise, np.float32(art.noise_coeff), art.range_holes,
               np.float32(camera.min_range_m), np.float32(camera.max_range_m), edges, np.float32(art.edge_jump_m),
               int(round(band)) if band >= 1 else 0, edge_draw, band,
               mask if surface else np.zeros((0, 0), np.int32), special.astype(np.int32), surface_draw,
               art.surface_hole_prob, out)
    return out


@numba.njit(cache=True)
def _artefacts(depth, noise, coeff, range_holes, lo, hi, edges, jump, reach, edge_draw, band, mask, special,
               surface_draw, hole_prob, out):
    """Noise sigma = coeff d^2 (all in float32, as numpy computes it), then holes: out of range, the far side of
    depth jumps (stereo occlusion shadow), and dark or reflective surfaces."""
    h, w = depth.shape
    edge = np.zeros((h, w), np.bool_)
    if edges:  # mark the farther pixel of each jump: the occluded background is what the stereo pair cannot match
        for i in range(h):
            for j in range(w):
                if j + 1 < w and abs(depth[i, j + 1] - depth[i, j]) > jump:
                    edge[i, j + 1 if depth[i, j + 1] > depth[i, j] else j] = True
                if i + 1 < h and abs(depth[i + 1, j] - depth[i, j]) > jump:
                    edge[i + 1 if depth[i + 1, j] > depth[i, j] else i, j] = True
    for i in range(h):
        for j in range(w):
            d = depth[i, j]
            value = d + noise[i, j] * (coeff * d * d) if noise.size else d
            hole = range_holes and (d < lo or d > hi)
            if edges and not hole:
                if reach == 0:
                    hole = edge[i, j] and edge_draw[i, j] < band
                else:  # a horizontal dilation by reach - 1 pixels each side
                    for jj in range(max(0, j - reach + 1), min(w, j + reach)):
                        if edge[i, jj]:
                            hole = True
                            break
            if mask.size and surface_draw[i, j] < hole_prob:
                for body in special:  # a dark or reflective surface (np.isin costs ~90 us a frame)
                    if mask[i, j] == body:
                        hole = True
            out[i, j] = 0.0 if hole else value
