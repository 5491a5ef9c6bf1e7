"""A map of what the depth camera has seen, in the odometry frame, and the way to the goal on it: a pointgoal
policy's memory (observation.goal_map_lookahead_m > 0).

Each frame gives rays (one per image column, or a teacher's range rays): the floor up to the nearest obstacle is
free, the obstacle's cell occupied, as log-odds, so a person who walks on is cleared again. The way to the goal is
Dijkstra from the goal over the map grown by the robot's radius, with unseen cells counted free (planning under
the free-space assumption: a dead end costs one visit, then the map knows it) and a cost for passing near what was
seen. The policy's goal input becomes the point `lookahead_m` down that way instead of the goal itself, so a policy
that reaches a point a metre ahead reaches the goal round any island, and out of any pocket, the map has seen.

Torch-free (numpy, OpenCV, scikit-image's Dijkstra): the env in training and evaluation and the Navigator on the
robot run this same code.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from .localize import MapAligner, obstacle_points

HIT, MISS, LIMIT = 1.0, 0.4, 3.0  # log-odds per frame: an obstacle seen, the floor seen; the clip
# the way keeps to the middle of a passage: a cell NEAR_M from the grown map costs 1, at its edge 1 + NEAR_COST
# (the map planner's rule, 2 falling off over ~0.1 m, led the depthmap baseline to 80% collisions of 30 episodes,
# this one to 47%: a robot turning in place 0.3 m from a wall meets it within the depth rule's 0.2 m)
NEAR_COST, NEAR_M = 8.0, 0.5
BAND_COST = 50.0  # inside the grown map: passable, so a robot that is there is led out
SECTOR_RADIUS_M = 1.5  # the sectors' reach (GoalMap.sectors)
PLAN_MARGIN_M = 3.0  # the plan's window: the box round robot and goal, this much wider (the whole map if no way)
CELL_M = 0.1  # the map's cells
INFLATE_M = 0.3  # the robot's radius (0.11 m) and a margin: closer to an obstacle costs BAND_COST
_R = int(math.ceil(INFLATE_M / CELL_M))
POINT_BAND_M = 0.1  # frame_rays' obstacle point: its pixels this far behind the nearest count
KERNEL = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * _R + 1, 2 * _R + 1))


class GoalMap:
    """An occupancy grid built from rays, and the subgoal toward a goal on it."""

    def __init__(self, lookahead_m: float = 1.0, size_m: float = 40.0, reach_m: float = 3.0, replan_steps: int = 10):
        self.lookahead_m, self.cell_m, self.reach_m, self.replan_steps = lookahead_m, CELL_M, reach_m, replan_steps
        self.n = int(round(size_m / CELL_M))
        self.footprint = max(1, _R - 1)  # cells round the robot that it shows free
        self.reset(0.0, 0.0)

    def reset(self, x: float, y: float) -> None:
        """A new run starting at odometry position (x, y): an empty map centred there."""
        half = self.n * self.cell_m / 2
        self.origin = (x - half, y - half)
        self.logodds = np.zeros((self.n, self.n), np.float32)
        self.field: np.ndarray | None = None
        self.window = (0, 0)  # the field's top-left cell in the map
        self.since_plan = 0
        self.goal: tuple[float, float] | None = None

    def get_state(self) -> dict:
        """The map as plain values (the cells seen, the last plan), so an exact resume plans the same ways."""
        seen = np.flatnonzero(self.logodds)
        return {"origin": [float(v) for v in self.origin], "cells": seen.tolist(),
                "values": self.logodds.reshape(-1)[seen].tolist(), "since_plan": int(self.since_plan),
                "goal": [float(v) for v in self.goal] if self.goal else None,
                "window": [int(v) for v in self.window], "field": None if self.field is None else
                {"shape": list(self.field.shape), "values": self.field.reshape(-1).tolist()}}

    def set_state(self, state: dict) -> None:
        self.reset(0.0, 0.0)
        self.origin = tuple(state["origin"])
        self.logodds.reshape(-1)[np.asarray(state["cells"], np.int64)] = np.asarray(state["values"], np.float32)
        self.since_plan, self.window = state["since_plan"], tuple(state["window"])
        self.goal = tuple(state["goal"]) if state["goal"] else None
        field = state["field"]
        self.field = None if field is None else np.asarray(field["values"], np.float64).reshape(field["shape"])

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """(row, col) of a point, clipped to the map."""
        c = int((x - self.origin[0]) / self.cell_m)
        r = int((y - self.origin[1]) / self.cell_m)
        return min(self.n - 1, max(0, r)), min(self.n - 1, max(0, c))

    def centre(self, r: int, c: int) -> tuple[float, float]:
        return float(self.origin[0] + (c + 0.5) * self.cell_m), float(self.origin[1] + (r + 0.5) * self.cell_m)

    @property
    def occupied(self) -> np.ndarray:
        return self.logodds > 0

    def add_view(self, x: float, y: float, yaw: float, mount_forward_m: float, bearings: np.ndarray,
                 free_m: np.ndarray, hit: np.ndarray) -> None:
        """add_rays from a sensor mount_forward_m ahead of the robot at pose (x, y, yaw)."""
        self.add_rays(x + mount_forward_m * math.cos(yaw), y + mount_forward_m * math.sin(yaw), yaw, bearings,
                      free_m, hit)

    def add_rays(self, x: float, y: float, yaw: float, bearings: np.ndarray, free_m: np.ndarray,
                 hit: np.ndarray) -> None:
        """Rays from (x, y) at `bearings` (radians, left positive) from heading `yaw`: floor free out to free_m, an
        obstacle at the end of each ray with `hit` (only within reach_m). A NaN free_m: the ray saw nothing."""
        ok = np.isfinite(free_m)
        bearings, free_m, hit = bearings[ok], np.minimum(free_m[ok], self.reach_m), hit[ok] & (free_m[ok] <= self.reach_m)
        angle = yaw + bearings
        cos, sin = np.cos(angle), np.sin(angle)
        steps = np.arange(0.0, self.reach_m, self.cell_m / 2)
        along = steps[None, :] < (free_m[:, None] - self.cell_m / 2)  # stop short of the obstacle's cell
        fx = (x + cos[:, None] * steps[None, :])[along]
        fy = (y + sin[:, None] * steps[None, :])[along]
        hx, hy = x + cos[hit] * free_m[hit], y + sin[hit] * free_m[hit]
        flat = self.logodds.reshape(-1)
        flat[self._indices(fx, fy)] -= MISS  # fancy indexing: a cell on several rays counts once a frame
        flat[self._indices(hx, hy)] += HIT
        np.clip(self.logodds, -LIMIT, LIMIT, out=self.logodds)

    def clear_robot(self, x: float, y: float) -> None:
        """The robot stands here: its cells are floor (a wrongly marked cell under it would block every way)."""
        r, c = self.cell(x, y)
        k = self.footprint
        view = self.logodds[max(0, r - k) : r + k + 1, max(0, c - k) : c + k + 1]
        np.minimum(view, -MISS, out=view)

    def _indices(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        c = ((x - self.origin[0]) / self.cell_m).astype(np.int64)
        r = ((y - self.origin[1]) / self.cell_m).astype(np.int64)
        inside = (r >= 0) & (r < self.n) & (c >= 0) & (c < self.n)
        return r[inside] * self.n + c[inside]

    def sectors(self, x: float, y: float, yaw: float, count: int, radius_m: float = SECTOR_RADIUS_M) -> np.ndarray:
        """Per bearing sector round the pose (sector 0 centred ahead, then counter-clockwise), the nearest obstacle
        on the map within radius_m as 1 - distance / radius_m (0: none): what was seen beside and behind."""
        out = np.zeros(count, np.float32)
        r, c = self.cell(x, y)
        k = int(math.ceil(radius_m / self.cell_m))
        r0, c0 = max(0, r - k), max(0, c - k)
        rows, cols = np.nonzero(self.logodds[r0 : r + k + 1, c0 : c + k + 1] > 0)
        if not len(rows):
            return out
        dx = self.origin[0] + (cols + c0 + 0.5) * self.cell_m - x
        dy = self.origin[1] + (rows + r0 + 0.5) * self.cell_m - y
        d = np.hypot(dx, dy)
        near = d < radius_m
        width = math.tau / count
        sector = np.floor(np.mod(np.arctan2(dy[near], dx[near]) - yaw + width / 2, math.tau) / width).astype(int) % count
        np.maximum.at(out, sector, (1.0 - d[near] / radius_m).astype(np.float32))
        return out

    def subgoal(self, goal: tuple[float, float], x: float, y: float) -> tuple[float, float]:
        """The point lookahead_m down the way from the robot at (x, y) to `goal` (odometry frame) on the map; the
        goal itself when it is nearer than that in a straight line, or when the map leaves no way at all."""
        if math.hypot(goal[0] - x, goal[1] - y) <= self.lookahead_m:
            return goal
        self.since_plan += 1
        if self.field is None or goal != self.goal or self.since_plan >= self.replan_steps or not self._planned(x, y):
            self._plan(goal, x, y)
        if self.field is None or not self._planned(x, y):
            return goal
        r, c = self.cell(x, y)
        r, c = r - self.window[0], c - self.window[1]
        field = self.field
        for _ in range(int(round(self.lookahead_m / self.cell_m))):
            window = field[max(0, r - 1) : r + 2, max(0, c - 1) : c + 2]
            dr, dc = np.unravel_index(int(np.argmin(window)), window.shape)
            if window[dr, dc] >= field[r, c]:  # at the goal's cell
                break
            r, c = max(0, r - 1) + dr, max(0, c - 1) + dc
        return self.centre(r + self.window[0], c + self.window[1])

    def _planned(self, x: float, y: float) -> bool:
        """The last plan reaches the robot's cell (it may have driven out of what that plan covered)."""
        r, c = self.cell(x, y)
        r, c = r - self.window[0], c - self.window[1]
        rows, cols = self.field.shape
        return 0 <= r < rows and 0 <= c < cols and bool(np.isfinite(self.field[r, c]))

    def _plan(self, goal: tuple[float, float], x: float, y: float) -> None:
        """Dijkstra from the goal over the box round robot and goal (PLAN_MARGIN_M wider; the whole map if the
        box has no way), stopped once it has covered the cells round the robot: all that a descent from there
        reads before the next plan."""
        from skimage.graph import MCP_Geometric

        self.goal, self.since_plan = goal, 0
        self.clear_robot(x, y)
        start, gcell = self.cell(x, y), self.cell(*goal)
        m = int(PLAN_MARGIN_M / self.cell_m)
        near = self.footprint + 2  # cells round the robot the plan must cover
        box = (max(0, min(start[0], gcell[0]) - m), max(0, min(start[1], gcell[1]) - m),
               min(self.n, max(start[0], gcell[0]) + m + 1), min(self.n, max(start[1], gcell[1]) + m + 1))
        for r0, c0, r1, c1 in (box, (0, 0, self.n, self.n)):
            cost = self.cost(self.logodds[r0:r1, c0:c1])
            g, s = (gcell[0] - r0, gcell[1] - c0), (start[0] - r0, start[1] - c0)
            cost[g] = 1.0  # the goal itself is always a place to plan to
            ends = [(r, c) for r in range(max(0, s[0] - near), min(r1 - r0, s[0] + near + 1))
                    for c in range(max(0, s[1] - near), min(c1 - c0, s[1] + near + 1)) if np.isfinite(cost[r, c])]
            field, _ = MCP_Geometric(cost).find_costs([g], ends, find_all_ends=True)
            if np.isfinite(field[s]):
                self.field, self.window = field, (r0, c0)
                return
        # walled in on the map (drift, or a person standing in a door): forget it and head for the goal
        self.logodds[:] = 0.0
        self.field = None

    @staticmethod
    def cost(logodds: np.ndarray) -> np.ndarray:
        """Per-cell cost of (a part of) the map: 1 in the open and where nothing was seen, more near obstacles,
        BAND_COST inside the map grown by the robot's radius, infinite on an obstacle seen."""
        occupied = (logodds > 0).astype(np.uint8)
        if not occupied.any():
            return np.ones(logodds.shape, np.float64)
        grown = cv2.dilate(occupied, KERNEL)
        clearance = cv2.distanceTransform((grown == 0).astype(np.uint8), cv2.DIST_L2, 3) * CELL_M
        cost = 1.0 + NEAR_COST * np.maximum(0.0, NEAR_M - clearance) / NEAR_M
        cost[grown > 0] = BAND_COST
        cost[occupied > 0] = np.inf
        return cost.astype(np.float64)


def mixed_pixels(depth: np.ndarray, step: float) -> np.ndarray:
    """Pixels whose depth lies strictly between their two neighbours', left-right or above-below, more than `step`
    (a fraction) from each: a resized pixel that mixes an obstacle's edge with what lies behind it, and reads as an
    obstacle where there is none. Steep smooth surfaces match too: the far floor's rows, a wall seen along its length."""
    out = np.zeros(depth.shape, bool)
    for axis in (0, 1):
        d = np.moveaxis(depth, axis, -1)
        mid, lo, hi = d[..., 1:-1], d[..., :-2], d[..., 2:]
        rising = (mid > lo * (1 + step)) & (hi > mid * (1 + step))
        falling = (mid < lo / (1 + step)) & (hi < mid / (1 + step))
        np.moveaxis(out, axis, -1)[..., 1:-1] |= (rising | falling) & (lo > 0) & (hi > 0)
    return out


def frame_rays(depth: np.ndarray, floor: np.ndarray, ground: tuple[np.ndarray, np.ndarray], reach_m: float,
               obstacle_fraction: float, mixed_step: float = 0.0,
               point_ground: tuple[np.ndarray, np.ndarray] | None = None, measured: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One ray per column of a frame's planar depth (metres, 0 = no data): its bearing, the floor seen free out to
    the nearest obstacle pixel (or the farthest floor pixel, capped at reach_m), and whether it ends on an obstacle;
    and where that obstacle lies (W x 2: forward and left of the camera, metres, the mean of its pixels within
    POINT_BAND_M of the nearest; NaN: none). The ray's bearing is its middle row's: a pixel's own differs by up to
    ~2 deg at the image's edge (the camera's tilt), which the map's 0.1 m cells do not see and an alignment of the
    points does (runtime/localize.py).
    A pixel is an obstacle when it reads nearer than obstacle_fraction of the flat floor at its row (runtime/safety's
    rule, so low bricks count); `ground`: safety.ground_factors, the pixel's forward and left per metre of depth.
    mixed_step > 0: mixed_pixels(depth, mixed_step) count as no data (they filled the map with phantom obstacles).
    point_ground: the factors the points are placed with, if not `ground` (where the pixels were truly sampled).
    measured: the pixels whose depth was measured (preprocess.measured_pixels); the points come from those alone."""
    forward_f, left_f = ground
    if mixed_step > 0:
        depth = np.where(mixed_pixels(depth, mixed_step), 0.0, depth)
    valid = depth > 0
    obstacle = valid & (depth < obstacle_fraction * floor)
    dist = depth * np.hypot(forward_f, left_f)  # ground distance from the camera
    near = np.where(obstacle, dist, np.inf).min(axis=0)
    floor_far = np.where(valid & ~obstacle, dist, 0.0).max(axis=0)
    hit = near <= reach_m
    # no obstacle within reach: free to reach if one was seen beyond it, else as far as the floor was seen
    free = np.where(hit, near, np.where(np.isfinite(near), reach_m, np.minimum(floor_far, reach_m)))
    free = np.where(free > 0, free, np.nan)
    mid = forward_f.shape[0] // 2
    bearings = np.arctan2(left_f[mid], forward_f[mid])
    # the points from measured pixels only: inpainting fills a dark or reflective wall's holes from the floor below
    # it, 2-4 cm nearer than the wall at 1.4-2 m (the unseen world's walls), and aligned on such a wall the pose
    # turned 3.5 deg in 5 s with perfect odometry
    seen = obstacle if measured is None else obstacle & measured
    near_seen = near if measured is None else np.where(seen, dist, np.inf).min(axis=0)
    # the nearest pixel alone is the least of ~27 noisy reads: a few cm nearer than the surface, and scattered
    band = seen & (dist <= near_seen[None, :] + POINT_BAND_M)
    count = np.maximum(band.sum(axis=0), 1)
    point_forward, point_left = point_ground or ground
    points = np.stack([np.where(band, depth * point_forward, 0.0).sum(axis=0) / count,
                       np.where(band, depth * point_left, 0.0).sum(axis=0) / count], 1)
    points[~np.isfinite(near_seen)] = np.nan
    return bearings, free, hit, points


class FrameMapper:
    """A GoalMap fed with preprocessed frames: the camera's geometry for frame_rays, and where the camera sits."""

    def __init__(self, goal_map: GoalMap, params, camera: dict, mixed_step: float = 0.0, align: bool = False,
                 sample_shift: tuple[float, float] = (0.0, 0.0)):
        from .safety import FLOOR_FRACTION, floor_depth, frame_depth, ground_factors

        rows, cols = camera["height"], camera["width"]
        self.map, self.params, self.frame_depth = goal_map, params, frame_depth
        self.floor = floor_depth(params, rows, camera["vfov_deg"], camera["tilt_down_deg"], camera["mount_height_m"])
        self.ground = ground_factors(params, rows, cols, camera["hfov_deg"], camera["vfov_deg"], camera["tilt_down_deg"])
        # the aligner's points where the frame's pixels were sampled (sample_shift: pixels right and down of their
        # centres, a simulator's direct render); the map keeps the centres' geometry its policies were trained with
        self.point_ground = ground_factors(params, rows, cols, camera["hfov_deg"], camera["vfov_deg"],
                                           camera["tilt_down_deg"], sample_shift) if any(sample_shift) else None
        self.mount_forward_m, self.fraction, self.mixed_step = camera["mount_forward_m"], FLOOR_FRACTION, mixed_step
        # the odometry corrected by aligning each frame to the frames before it (runtime/localize.py), or None
        self.aligner = MapAligner(goal_map.n * goal_map.cell_m) if align else None

    def reset(self, x: float, y: float) -> None:
        """A new run starting at odometry position (x, y): an empty map (and aligner) there."""
        self.map.reset(x, y)
        if self.aligner:
            self.aligner.reset(x, y)

    def update(self, frame: np.ndarray, x: float, y: float, yaw: float, measured: np.ndarray | None = None
               ) -> tuple[float, float, float]:
        """Add the newest preprocessed frame seen from odometry pose (x, y, yaw); the pose on the map it was added
        from: the odometry's, or with `align` the odometry's corrected by this frame's obstacles (of its `measured`
        pixels, preprocess.measured_pixels, if given)."""
        depth = self.frame_depth(frame, self.params)
        bearings, free, hit, points = frame_rays(depth, self.floor, self.ground, self.map.reach_m, self.fraction,
                                                 self.mixed_step, self.point_ground,
                                                 measured if self.aligner else None)  # the points are the aligner's
        pose = (x, y, yaw)
        if self.aligner:
            pose = self.aligner.update(x, y, yaw, obstacle_points(self.mount_forward_m, points, hit))
        self.map.add_view(*pose, self.mount_forward_m, bearings, free, hit)
        return pose
