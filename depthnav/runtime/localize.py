"""The odometry pose corrected on what the camera has seen (observation.goal_map_align): each frame's obstacle points
are aligned to the points of the frames before it (scan-to-map matching, point to line: each point against the line
through the mapped points near it, Gauss-Newton as in Censi's PL-ICP, 2008), so the goal, a fixed point of the run's
start frame, drifts with the alignment's error instead of the wheels'.

The map's frame is the odometry frame at the run's start; MapAligner.offset carries the odometry frame onto it. The
mapped points are kept as the mean point of each CELL_M cell (no cell-centre steps: aligned to cell centres the pose
walked off by a cell within a room). One frame moves the pose at most MAX_SHIFT_M and MAX_TURN_DEG, against a prior
that holds it where the odometry put it, and only where at least MIN_POINTS of its points lie within MATCH_M of a
mapped line: in an open hall, or facing walls never seen, the odometry's pose stands. Only points within MATCH_M
count, so a point on a wall's unseen continuation does not pull the pose back toward the seen part's end.
Torch-free: the env and the Navigator run this same code.
"""

from __future__ import annotations

import math

import numpy as np

MATCH_M = 0.06  # a point farther than this from every mapped line is new (or a person who moved): not a match
MIN_POINTS = 10  # fewer matches: the frame says too little to move the pose
SIGMA_M = 0.03  # a point's error (the frame's depth steps: ~2% of the range)
CORRELATED = 4.0  # a frame's points are not independent (one surface, one depth error): each counts 1/4
# the wheels' error as the aligner assumes it (per metre driven: position, heading; per radian turned: heading);
# the pose's uncertainty grows by these between frames, so a frame moves the pose by as much as the odometry may
# have drifted since the frames before it agreed, not by its own error (a frame's alignment scatters ~0.5 deg)
WHEEL_M_PER_M, WHEEL_DEG_PER_SQRT_M, TURN_FRACTION = 0.02, 1.0, 0.02
MAX_SHIFT_M, MAX_TURN_DEG = 0.05, 1.0  # one frame's largest correction
ITERATIONS = 3
CELL_M = 0.05  # the mapped points' cells
# only obstacles this near the camera: farther, a quarter of the points lie 0.2 m or more off any obstacle (of
# 4 goal-validation episodes' frames: the far floor read as an obstacle, a phantom that moves with the robot)
RANGE_M = 2.0
KEY_M, KEY_DEG = 0.25, 15.0  # a frame's points are added this far from the last frame's that were
# a cell and its 8 neighbours (row and column offsets): where the points of a line round a point are looked for
_NEAR_ROWS, _NEAR_COLS = (a.ravel() for a in np.mgrid[-1:2, -1:2])


def on_map(offset: tuple[float, float, float], x: float, y: float, yaw: float) -> tuple[float, float, float]:
    """The odometry pose (x, y, yaw) in the map's frame: rotated by offset[2], then shifted by offset[:2]."""
    c, s = math.cos(offset[2]), math.sin(offset[2])
    return offset[0] + c * x - s * y, offset[1] + s * x + c * y, yaw + offset[2]


def offset_between(odometry: tuple[float, float, float], mapped: tuple[float, float, float]
                   ) -> tuple[float, float, float]:
    """The offset that carries the odometry pose onto the mapped one (on_map's inverse in the offset)."""
    turn = mapped[2] - odometry[2]
    c, s = math.cos(turn), math.sin(turn)
    return mapped[0] - (c * odometry[0] - s * odometry[1]), mapped[1] - (s * odometry[0] + c * odometry[1]), turn


def obstacle_points(mount_forward_m: float, points: np.ndarray, hit: np.ndarray) -> np.ndarray:
    """The obstacles a frame's rays end on (goalmap.frame_rays' points and hits) within RANGE_M, N x 2 metres in the
    robot frame."""
    ok = hit & np.isfinite(points[:, 0]) & (np.hypot(points[:, 0], points[:, 1]) <= RANGE_M)
    return points[ok] + np.array([mount_forward_m, 0.0])


class MapAligner:
    """The odometry frame's offset on the map, kept by aligning each frame's obstacle points to the mean points,
    per CELL_M cell, of the frames before it."""

    def __init__(self, size_m: float = 40.0):
        self.n = int(round(size_m / CELL_M))
        self.reset(0.0, 0.0)

    def reset(self, x: float, y: float) -> None:
        """A new run starting at odometry position (x, y): no points, the odometry frame is the map's."""
        half = self.n * CELL_M / 2
        self.origin = (x - half, y - half)
        self.sums = np.zeros((self.n, self.n, 2), np.float64)  # per cell: the points' x and y (from the origin)
        self.counts = np.zeros((self.n, self.n), np.int32)
        self.offset = (0.0, 0.0, 0.0)
        self.key: tuple[float, float, float] | None = None  # the pose whose points were added last
        self.odometry: tuple[float, float, float] | None = None  # the last frame's odometry pose
        self.cov = np.zeros((3, 3))  # the pose's uncertainty on the map (x, y metres; yaw radians): exact at the start

    def get_state(self) -> dict:
        seen = np.flatnonzero(self.counts)
        return {"origin": [float(v) for v in self.origin], "cells": seen.tolist(),
                "counts": self.counts.reshape(-1)[seen].tolist(), "sums": self.sums.reshape(-1, 2)[seen].tolist(),
                "offset": [float(v) for v in self.offset], "key": None if self.key is None else list(self.key),
                "odometry": None if self.odometry is None else list(self.odometry), "cov": self.cov.tolist()}

    def set_state(self, state: dict) -> None:
        self.reset(0.0, 0.0)
        self.origin, self.offset = tuple(state["origin"]), tuple(state["offset"])
        self.key = None if state["key"] is None else tuple(state["key"])
        self.odometry = None if state["odometry"] is None else tuple(state["odometry"])
        self.cov = np.asarray(state["cov"], np.float64)
        cells = np.asarray(state["cells"], np.int64)
        self.counts.reshape(-1)[cells] = state["counts"]
        self.sums.reshape(-1, 2)[cells] = np.asarray(state["sums"], np.float64).reshape(-1, 2)

    def update(self, x: float, y: float, yaw: float, points: np.ndarray) -> tuple[float, float, float]:
        """The odometry pose (x, y, yaw) on the map, corrected by this frame's obstacle `points` (N x 2, robot
        frame); the points are then added, as seen from that pose, if it is KEY_M or KEY_DEG from the last pose
        whose points were (each frame's added, each frame aligned mostly to the one just before it)."""
        if self.odometry is not None:  # the wheels' drift since the last frame
            step = math.hypot(x - self.odometry[0], y - self.odometry[1])
            turn = abs(math.remainder(yaw - self.odometry[2], math.tau))
            heading = math.radians(WHEEL_DEG_PER_SQRT_M) ** 2 * step + (TURN_FRACTION * turn) ** 2
            self.cov = self.cov + np.diag([(WHEEL_M_PER_M * step) ** 2 + 1e-10] * 2 + [heading + 1e-12])
        self.odometry = (x, y, yaw)
        pose, information = align(self.sums, self.counts, self.origin, on_map(self.offset, x, y, yaw), points,
                                  np.linalg.inv(self.cov + np.eye(3) * 1e-12))
        self.cov = np.linalg.inv(information)
        self.offset = offset_between((x, y, yaw), pose)
        if self.key and math.hypot(pose[0] - self.key[0], pose[1] - self.key[1]) < KEY_M and \
                abs(math.remainder(pose[2] - self.key[2], math.tau)) < math.radians(KEY_DEG):
            return pose
        self.key = pose
        local = in_world(pose, points) - self.origin
        rows, cols = (local[:, 1] / CELL_M).astype(np.int64), (local[:, 0] / CELL_M).astype(np.int64)
        inside = (rows >= 0) & (rows < self.n) & (cols >= 0) & (cols < self.n)
        np.add.at(self.counts, (rows[inside], cols[inside]), 1)
        np.add.at(self.sums, (rows[inside], cols[inside]), local[inside])
        return pose


def in_world(pose: tuple[float, float, float], points: np.ndarray) -> np.ndarray:
    """Robot-frame points (N x 2) seen from `pose`, in the map's frame."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return np.stack([pose[0] + c * points[:, 0] - s * points[:, 1], pose[1] + s * points[:, 0] + c * points[:, 1]], 1)


def lines_near(sums: np.ndarray, counts: np.ndarray, local: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For points (N x 2, metres from the grid's corner): the nearest mapped mean point in the 3 x 3 cells round
    each, the normal of the line through the mapped points round that one (their covariance's minor axis), and
    whether there is such a line (at least 3 points round it)."""
    n = counts.shape[0]
    rows, cols = (local[:, 1] / CELL_M).astype(np.int64), (local[:, 0] / CELL_M).astype(np.int64)

    def means_round(r: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rr = np.clip(r[:, None] + _NEAR_ROWS, 0, n - 1)
        cc = np.clip(c[:, None] + _NEAR_COLS, 0, n - 1)
        k = counts[rr, cc]
        return sums[rr, cc] / np.maximum(k, 1)[..., None], k > 0

    means, seen = means_round(rows, cols)
    d = np.where(seen, np.hypot(*(means - local[:, None]).transpose(2, 0, 1)), np.inf)
    best = np.argmin(d, axis=1)
    nearest = means[np.arange(len(local)), best]
    ok = np.isfinite(d[np.arange(len(local)), best])
    # the line through the mapped points round the nearest one
    round_means, round_seen = means_round((nearest[:, 1] / CELL_M).astype(np.int64),
                                          (nearest[:, 0] / CELL_M).astype(np.int64))
    w = round_seen.astype(np.float64)
    count = w.sum(1)
    centre = (round_means * w[..., None]).sum(1) / np.maximum(count, 1)[:, None]
    dev = (round_means - centre[:, None]) * w[..., None]
    sxx, syy, sxy = (dev[..., 0] ** 2).sum(1), (dev[..., 1] ** 2).sum(1), (dev[..., 0] * dev[..., 1]).sum(1)
    angle = 0.5 * np.arctan2(2 * sxy, sxx - syy)  # the major axis: the line's direction
    normal = np.stack([-np.sin(angle), np.cos(angle)], 1)
    return centre, normal, ok & (count >= 3)


def align(sums: np.ndarray, counts: np.ndarray, origin: tuple[float, float], pose: tuple[float, float, float],
          points: np.ndarray, prior: np.ndarray) -> tuple[tuple[float, float, float], np.ndarray]:
    """The pose near `pose` from which `points` (N x 2, robot frame) best meet the lines of the mapped points (a
    MapAligner's sums and counts, its corner at `origin`), weighed against `prior` (the inverse of the predicted
    pose's covariance); and its information (the inverse of its covariance). `pose` itself, and the prior, where
    too few points meet a line."""
    delta, information = np.zeros(3), prior
    if len(points) < MIN_POINTS:
        return pose, information
    for _ in range(ITERATIONS):
        moved = (pose[0] + delta[0], pose[1] + delta[1], pose[2] + delta[2])
        world = in_world(moved, points)
        centre, normal, ok = lines_near(sums, counts, world - origin)
        off = ((world - origin - centre) * normal).sum(1)  # each point's distance from its line, signed
        match = ok & (np.abs(off) < MATCH_M)
        if match.sum() < MIN_POINTS:
            return (pose[0] + float(delta[0]), pose[1] + float(delta[1]), pose[2] + float(delta[2])), information
        rel = world[match] - np.array(moved[:2])
        nx, ny = normal[match, 0], normal[match, 1]
        jac = np.stack([nx, ny, -nx * rel[:, 1] + ny * rel[:, 0]], 1) / (SIGMA_M * math.sqrt(CORRELATED))
        information = jac.T @ jac + prior
        gradient = jac.T @ (off[match] / (SIGMA_M * math.sqrt(CORRELATED))) + prior @ delta
        delta = delta - np.linalg.solve(information, gradient)
        shift = math.hypot(delta[0], delta[1])
        if shift > MAX_SHIFT_M:
            delta[:2] *= MAX_SHIFT_M / shift
        delta[2] = float(np.clip(delta[2], -math.radians(MAX_TURN_DEG), math.radians(MAX_TURN_DEG)))
    return (pose[0] + float(delta[0]), pose[1] + float(delta[1]), pose[2] + float(delta[2])), information
