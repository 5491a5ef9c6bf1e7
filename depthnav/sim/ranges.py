"""A privileged 2-D range sensor: ground-truth distances over the camera's field of view, from the occupancy map.

The teacher policy sees this instead of depth images (Learning by Cheating, Chen et al. 2019): no
rendering, so its steps cost a fraction of a depth step. It sees only what the camera sees: the rays
leave the camera mount and span the camera's horizontal field (a wider teacher, +-120 deg, was
measured to make a student that cannot imitate what it cannot see: 2% on unseen against 54%).
Every obstacle class is on the map, bricks included, which the camera also sees (pitched 10 deg down).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..config.schema import CameraConfig, ObservationConfig
from .robot import Pose
from .worlds import MAP_RES_M

MARCH_M = 0.025  # ray-march step: half a map cell, so no obstacle is stepped over


class RangeSensor:
    """Distances (metres, capped at max_range_m) along `rays` rays spread over the field of view."""

    def __init__(self, observation: ObservationConfig, camera: CameraConfig):
        self.max_range = observation.max_range_m
        self.mount_forward = camera.mount_forward_m
        half = math.radians(observation.fov_deg) / 2
        # ray 0 on the left, like image column 0 (positive yaw turns left)
        self.angles = np.linspace(half, -half, observation.rays)
        self.steps = np.arange(1, int(math.ceil(self.max_range / MARCH_M)) + 1) * MARCH_M

    def read(self, occupancy: np.ndarray, pose: Pose) -> np.ndarray:
        """Ranges (float32, one per ray) from the camera at `pose` on the uint8 map (1 = occupied)."""
        cx = pose.x + self.mount_forward * math.cos(pose.yaw)
        cy = pose.y + self.mount_forward * math.sin(pose.yaw)
        heading = pose.yaw + self.angles
        out = np.empty(len(self.angles), np.float32)
        # each ray marched to its first occupied cell in a compiled loop (the whole rays x steps grid in numpy cost
        # ~0.3 ms a step, a third of a teacher's env step); the cosines stay numpy's, so the ranges are bit-identical
        _march(cx, cy, np.cos(heading), np.sin(heading), self.steps, occupancy, self.max_range, out)
        return out

    def planar(self, ranges: np.ndarray) -> np.ndarray:
        """Depth along the optical axis of each ray's hit (what a depth pixel in that column would read)."""
        return ranges * np.cos(self.angles).astype(np.float32)


@numba.njit(cache=True)
def _march(cx, cy, cos_h, sin_h, steps, occupancy, max_range, out):
    """Per ray: the first march step on an occupied cell or off the map (a wall), less half a step; else max_range."""
    h, w = occupancy.shape
    for k in range(cos_h.shape[0]):
        dist = max_range
        for s in range(steps.shape[0]):
            col = int(math.floor((cx + cos_h[k] * steps[s]) / MAP_RES_M))
            row = int(math.floor((cy + sin_h[k] * steps[s]) / MAP_RES_M))
            if not (0 <= row < h and 0 <= col < w) or occupancy[row, col] > 0:
                dist = steps[s] - MARCH_M / 2
                break
        out[k] = min(dist, max_range)
