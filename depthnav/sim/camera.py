"""Simulated RealSense D455 depth stream: PyBullet render -> planar metric depth -> sensor artefacts.

Two render paths feed the same pipeline: ``native`` renders 640x360 (faithful, slow) and ``direct``
renders at the pipeline's resized size (64x36 for scale 0.1; fast). Depth is planar (z along the
optical axis) in metres, 0 meaning "no data", like the real sensor's depth frames.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from .quiet_pybullet import p

from ..config.schema import ArtefactConfig, CameraConfig
from .robot import Pose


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


class DepthCamera:
    """Renders depth from the robot's camera mount in one PyBullet client."""

    def __init__(self, camera: CameraConfig, client: int, size: tuple[int, int], special_bodies: list[int]):
        self.config = camera
        self.client = client
        self.width, self.height = size
        self.special = np.array(sorted(special_bodies), np.int32)
        self.projection = p.computeProjectionMatrixFOV(
            camera.vfov_deg, self.width / self.height, camera.near_clip_m, camera.far_clip_m)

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
    """The D455's failure modes on a clean depth frame; returns a new frame with 0 where data is missing."""
    art: ArtefactConfig = camera.artefacts
    out = depth.copy()
    holes = np.zeros(depth.shape, bool)
    if art.noise:
        out += rng.standard_normal(depth.shape, dtype=np.float32) * (art.noise_coeff * depth * depth)
    if art.range_holes:
        holes |= (depth < camera.min_range_m) | (depth > camera.max_range_m)
    if art.edge_dropout and art.edge_band_px > 0:
        holes |= _edge_band(depth, art, depth.shape[1] / camera.width, rng)
    if art.surface_holes and mask is not None and special.size:
        on_special = np.isin(mask, special)
        holes |= on_special & (rng.random(depth.shape) < art.surface_hole_prob)
    out[holes] = 0.0
    return out


def _edge_band(depth: np.ndarray, art: ArtefactConfig, scale: float, rng: np.random.Generator) -> np.ndarray:
    """Pixels on the far side of depth jumps (stereo occlusion shadow), band_px wide at 640 px."""
    edge = np.zeros(depth.shape, bool)
    dx = np.abs(np.diff(depth, axis=1)) > art.edge_jump_m
    dy = np.abs(np.diff(depth, axis=0)) > art.edge_jump_m
    # mark the farther pixel of each jump: the occluded background is what the stereo pair cannot match
    far_right = depth[:, 1:] > depth[:, :-1]
    edge[:, 1:] |= dx & far_right
    edge[:, :-1] |= dx & ~far_right
    far_down = depth[1:, :] > depth[:-1, :]
    edge[1:, :] |= dy & far_down
    edge[:-1, :] |= dy & ~far_down
    band = art.edge_band_px * scale
    if band >= 1:
        k = int(round(band))
        return cv2.dilate(edge.astype(np.uint8), np.ones((1, 2 * k - 1), np.uint8)).astype(bool) if k > 1 else edge
    return edge & (rng.random(depth.shape) < band)  # a sub-pixel band at low resolution: drop with that probability
