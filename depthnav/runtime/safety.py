"""A safety stop between the learned policy and the motors: a turn in place when an obstacle is about to be hit.

Why: the students' collisions are mostly low bricks they can see. 0.6 s before, the brick is 0.25-0.5 m ahead and
in view, and the teacher stops and turns while the student drives on (results/probe_bricks.py). This layer reads
the frame the policy sees (the newest preprocessed one): a pixel is an obstacle when it reads nearer than the flat
floor would at its row (the reactive controller's rule, so low bricks count and the floor does not). When at least
`pixels` obstacle pixels of the middle three of seven column sectors read nearer than `stop_m`, the command
becomes a turn in place at full rate, toward the policy's own turn if it turns, else toward the more open half of
the image, and stays that turn until the way ahead is clear. Otherwise the policy's command passes unchanged, except
with the side guard (`side_m` > 0): a turn toward a side whose two outer sectors hold at least `pixels` obstacle
pixels nearer than `side_m` becomes straight driving at the policy's speed. Why: behind the stop alone the students'
brick collisions are side hits, the brick 0.3-0.45 m away at 35-65 deg off the heading and the robot arcing into it
(the stop's middle sectors never see it); straight on, the robot passes it.

Numpy only: the eval controller (evaluation/evaluate.py) and the torch-free robot runtime (deploy.Navigator)
run this same code, the Navigator from the parameters the export contract stores.
"""

from __future__ import annotations

import math

import numpy as np

from .preprocess import PipelineParams, gray_to_depth

SECTORS = 7  # column sectors of the image; the middle three are "ahead"
FLOOR_FRACTION = 0.85  # nearer than this share of the floor's depth at its row: an obstacle, not the floor
OPEN_FAR_M = 4.0  # free columns count this far when the open side is chosen
TURNING = 0.1  # the policy "turns" when |w| exceeds this share of w_max


def floor_depth(params: PipelineParams, camera_rows: int, vfov_deg: float, tilt_deg: float, mount_height_m: float
                ) -> np.ndarray:
    """The planar depth at which each row of the pipeline's output frame sees the flat floor (inf for a row at or
    above the horizon), from the camera's geometry; shape (rows, 1), to compare with a frame."""
    rows = params.size[1] if params.resize else camera_rows
    keep = params.keep_rows if params.crop else rows
    fy = (rows / 2) / math.tan(math.radians(vfov_deg) / 2)
    below = (np.arange(keep) + 0.5 - rows / 2) / fy  # tan of each row's ray angle below the optical axis
    tilt = math.radians(tilt_deg)
    drop = math.sin(tilt) + below * math.cos(tilt)  # downward component of the ray (planar z = 1)
    with np.errstate(divide="ignore"):
        floor = np.where(drop > 0, mount_height_m / np.maximum(drop, 1e-9), np.inf)
    return floor[:, None]


def frame_depth(frame: np.ndarray, params: PipelineParams) -> np.ndarray:
    """Metres back from a preprocessed frame (normalized or not, as the pipeline left it); 0 stays 0."""
    gray = (frame * params.std + params.mean) * 255 if params.normalize else frame
    return gray_to_depth(gray, params.gray_max_m, params.encoding, params.near_m)


class SafetyStop:
    """Overrides a command with a turn in place while an obstacle is nearer than stop_m ahead."""

    def __init__(self, stop_m: float, pixels: int, params: PipelineParams, floor_m: np.ndarray, w_max: float,
                 side_m: float = 0.0):
        self.stop_m, self.pixels, self.params, self.floor_m, self.w_max = stop_m, pixels, params, floor_m, w_max
        self.side_m = side_m  # the side guard's range (0: off)
        self.turn = 0.0  # the latched turn direction (+1 left, -1 right), 0 while the way is clear
        self.fired = 0  # overridden commands since construction (a diagnostic)
        self.guarded = 0  # turns the side guard straightened (a diagnostic)

    def reset(self) -> None:
        self.turn = 0.0

    def command(self, frame: np.ndarray, action: np.ndarray) -> np.ndarray:
        """The command to execute for the policy's `action` (v, w) on `frame` (the newest preprocessed frame)."""
        depth = frame_depth(frame, self.params)
        obstacle = (depth < FLOOR_FRACTION * self.floor_m) & (depth > 0)
        width = depth.shape[1]
        side = width // SECTORS * 2
        ahead = obstacle[:, side : width - side] & (depth[:, side : width - side] < self.stop_m)
        if np.count_nonzero(ahead) < self.pixels:
            self.turn = 0.0
            return self._guard_sides(obstacle, depth, side, action)
        if self.turn == 0.0:
            if abs(action[1]) > TURNING * self.w_max:
                self.turn = float(np.sign(action[1]))
            else:
                free = np.where(obstacle, depth, OPEN_FAR_M)
                self.turn = 1.0 if free[:, : width // 2].mean() > free[:, width // 2 :].mean() else -1.0
        self.fired += 1
        return np.array([0.0, self.turn * self.w_max], np.float32)

    def _guard_sides(self, obstacle: np.ndarray, depth: np.ndarray, side: int, action: np.ndarray) -> np.ndarray:
        """The policy's command, or straight on at its speed if it turns toward a near obstacle in the outer sectors
        on that side (image columns run left to right; w > 0 turns left)."""
        if self.side_m <= 0 or abs(action[1]) <= TURNING * self.w_max:
            return action
        cols = slice(0, side) if action[1] > 0 else slice(depth.shape[1] - side, None)
        if np.count_nonzero(obstacle[:, cols] & (depth[:, cols] < self.side_m)) < self.pixels:
            return action
        self.guarded += 1
        return np.array([action[0], 0.0], np.float32)
