"""Where the robot has been, as a pointgoal policy's memory: breadcrumbs of its odometry path, read as a few
numbers in its own frame (observation.trail_sectors > 0).

A crumb is dropped every `spacing_m` of odometry travel. The features of a pose are, per bearing sector (sector 0
centred straight ahead, then counter-clockwise), the crumbs within `radius_m` weighted by 1 - distance / radius,
summed and scaled so that one straight pass through the sector reads about 1, clipped to 1; the crumbs of the last
`skip_m` of travel are left out, or the path just laid would always fill the sector behind. So a robot that has
already driven into a pocket, or round an island, sees that it has been there, from the odometry alone: torch-free,
the same code in the env and in the Navigator on the robot.
"""

from __future__ import annotations

import math

import numpy as np


class Trail:
    """Breadcrumbs of one run's odometry path and their sector features."""

    def __init__(self, sectors: int, radius_m: float = 3.0, spacing_m: float = 0.25, skip_m: float = 0.75):
        self.sectors, self.radius_m, self.spacing_m = sectors, radius_m, spacing_m
        self.skip = max(0, int(round(skip_m / spacing_m)))
        # a straight pass at distance ~0 through a sector of width 2 pi / sectors: crumbs over the sector's chord
        self.scale = 1.0 / max(1e-6, radius_m / spacing_m * 0.5)
        self.reset()

    def reset(self) -> None:
        self.points = np.zeros((64, 2))  # the crumbs, first `count` rows (grown by doubling)
        self.count = 0
        self.travelled = 0.0  # since the last crumb
        self.last: tuple[float, float] | None = None

    @property
    def crumbs(self) -> np.ndarray:
        return self.points[: self.count]

    def _drop(self, x: float, y: float) -> None:
        if self.count == len(self.points):
            self.points = np.concatenate([self.points, np.zeros_like(self.points)])
        self.points[self.count] = (x, y)
        self.count += 1

    def update(self, x: float, y: float) -> None:
        """The odometry position after a step: a crumb at the start and after every spacing_m of travel."""
        if self.last is None:
            self._drop(x, y)
        else:
            self.travelled += math.hypot(x - self.last[0], y - self.last[1])
            if self.travelled >= self.spacing_m:
                self._drop(x, y)
                self.travelled = 0.0
        self.last = (x, y)

    def features(self, x: float, y: float, yaw: float) -> np.ndarray:
        """Per sector, the scaled and clipped weight of the crumbs near the pose (x, y, yaw) in [0, 1]."""
        out = np.zeros(self.sectors, np.float64)
        pts = self.points[: max(0, self.count - self.skip)]
        if len(pts):
            dx, dy = pts[:, 0] - x, pts[:, 1] - y
            d = np.hypot(dx, dy)
            near = d < self.radius_m
            if near.any():
                bearing = np.arctan2(dy[near], dx[near]) - yaw
                width = math.tau / self.sectors
                sector = np.floor(np.mod(bearing + width / 2, math.tau) / width).astype(int) % self.sectors
                np.add.at(out, sector, 1.0 - d[near] / self.radius_m)
        return np.minimum(out * self.scale, 1.0).astype(np.float32)

    def get_state(self) -> dict:
        return {"crumbs": self.crumbs.tolist(), "travelled": self.travelled,
                "last": list(self.last) if self.last else None}

    def set_state(self, state: dict) -> None:
        self.reset()
        for x, y in state["crumbs"]:
            self._drop(x, y)
        self.travelled = state["travelled"]
        self.last = tuple(state["last"]) if state["last"] else None
