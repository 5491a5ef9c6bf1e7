"""A safety stop between the learned policy and the motors: a turn in place when an obstacle is about to be hit.

Why: the students' collisions are mostly low bricks they can see. 0.6 s before, the brick is 0.25-0.5 m ahead and
in view, and the teacher stops and turns while the student drives on (results/probe_bricks.py). This layer reads
the frame the policy sees (the newest preprocessed one): a pixel is an obstacle when it reads nearer than the flat
floor would at its row (the reactive controller's rule, so low bricks count and the floor does not). When at least
`pixels` obstacle pixels of the middle three of seven column sectors read nearer than `stop_m`, the command
becomes a turn in place at full rate, toward the policy's own turn if it turns, else toward the more open half of
the image, and stays that turn until the way ahead is clear. Otherwise the policy's command passes unchanged, except
with the arc check (`horizon_s` > 0): the obstacle pixels of the frames of the last horizon_s, put on the ground
plane and moved by the commands since, are tested against the robot's footprint (plus MARGIN_M) along the arc the
command would drive for horizon_s; if the arc meets at least `pixels` of them, the command becomes straight driving
at the policy's speed if that arc is clear, else a turn in place away from them. Why: behind the stop alone the
students' brick collisions were side hits, the brick 0.3-0.45 m away at 35-65 deg off the heading and the robot
arcing into it, the middle sectors never seeing it, and the brick's near part below the cropped view by then
(results/probe_stop.py). A rule on the outer sectors alone (straighten any turn toward near pixels there) traded
its brick collisions for others: it blocks turns away from a person with a wall on the other side.
The last resort (`near_m` > 0) comes before both: while the policy creeps (slower than `near_creep_m_s`, by default
CREEP_M_S) and at least `pixels` obstacle pixels anywhere in the frame read nearer than near_m, the command becomes a
turn in place away from the image half with more of them, or, with them in both halves and the arc check's memory
on, reversing at BACK_M_S (up to BACK_S, while the footprint's way back is clear of remembered points). Why: every
student collision on validation and test is the depth rule (planar depth under 0.2 m in view), none a contact; in a
replay of them the robot crept (0.02 m/s, turning under a tenth of w_max) toward an obstacle 40-50 deg off its
heading, where the middle sectors do not look, until its planar depth fell under 0.2 m; a turn away takes it out of
view. Acting on commands at any speed it fired on fast passes too, 1-4 steps an episode, and the turns sent the roamer
elsewhere (timeouts 8.5 -> 17.0% of validation 200). The pointgoal student also arcs slowly (0.03-0.1 m/s, turning at
0.2-0.45 rad/s) into what is beside it (results/probe_stop_collisions.py): its file sets near_creep_m_s 0.1.
A policy's own reverse (a reverse gear, `task.v_min` < 0) backs away from what is ahead, so neither the stop ahead nor
the last resort acts on it: it passes while the footprint's way back is clear of remembered points, else becomes a
turn in place.

Numpy only: the eval controller (evaluation/evaluate.py) and the torch-free robot runtime (deploy.Navigator)
run this same code, the Navigator from the parameters the export contract stores.
"""

from __future__ import annotations

import math

import numpy as np

from .preprocess import PipelineParams, gray_to_depth, output_to_gray

SECTORS = 7  # column sectors of the image; the middle three are "ahead"
FLOOR_FRACTION = 0.85  # nearer than this share of the floor's depth at its row: an obstacle, not the floor
OPEN_FAR_M = 4.0  # free columns count this far when the open side is chosen
TURNING = 0.1  # the policy "turns" when |w| exceeds this share of w_max
MARGIN_M = 0.03  # the arc check's clearance around the robot's footprint
STEPS_PER_S = 10  # the arc check's poses per second of its horizon
REACH_M = 1.0  # the arc check remembers obstacle pixels this near
BACK_M_S = 0.1  # the last resort's reverse speed
BACK_S = 1.0  # the longest the last resort reverses in one go (0.1 m at BACK_M_S)
CREEP_M_S = 0.05  # the last resort acts on policy commands slower than this (and not reversing), unless set
BACK_CHECK_S = 0.3  # a reverse passes while the footprint's way back for this long meets no remembered point


def row_tangents(params: PipelineParams, camera_rows: int, vfov_deg: float, shift: float = 0.0) -> np.ndarray:
    """The tan of each output row's ray angle below the optical axis (the rows the pipeline keeps), shape (keep,);
    `shift`: rows sampled this many pixels below their centres."""
    rows = params.size[1] if params.resize else camera_rows
    keep = params.keep_rows if params.crop else rows
    fy = (rows / 2) / math.tan(math.radians(vfov_deg) / 2)
    return (np.arange(keep) + 0.5 + shift - rows / 2) / fy


def floor_depth(params: PipelineParams, camera_rows: int, vfov_deg: float, tilt_deg: float, mount_height_m: float
                ) -> np.ndarray:
    """The planar depth at which each row of the pipeline's output frame sees the flat floor (inf for a row at or
    above the horizon), from the camera's geometry; shape (rows, 1), to compare with a frame."""
    below = row_tangents(params, camera_rows, vfov_deg)
    tilt = math.radians(tilt_deg)
    drop = math.sin(tilt) + below * math.cos(tilt)  # downward component of the ray (planar z = 1)
    with np.errstate(divide="ignore"):
        floor = np.where(drop > 0, mount_height_m / np.maximum(drop, 1e-9), np.inf)
    return floor[:, None]


def ground_factors(params: PipelineParams, camera_rows: int, camera_cols: int, hfov_deg: float, vfov_deg: float,
                   tilt_deg: float, shift: tuple[float, float] = (0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel of the output frame, the factors that put a pixel of planar depth d on the ground plane in the
    camera mount's frame: forward = d * forward_f, left = d * left_f, both of the frame's shape (rows, cols).
    `shift`: pixels sampled this far (columns right, rows down) from their centres."""
    cols = params.size[0] if params.resize else camera_cols
    fx = (cols / 2) / math.tan(math.radians(hfov_deg) / 2)
    tilt = math.radians(tilt_deg)
    forward = math.cos(tilt) - row_tangents(params, camera_rows, vfov_deg, shift[1]) * math.sin(tilt)  # planar z = 1
    left = -(np.arange(cols) + 0.5 + shift[0] - cols / 2) / fx
    forward_f, left_f = np.broadcast_arrays(forward[:, None], left[None, :])
    return forward_f.copy(), left_f.copy()


def frame_depth(frame: np.ndarray, params: PipelineParams) -> np.ndarray:
    """Metres back from a preprocessed frame (normalized or not, as the pipeline left it); 0 stays 0."""
    return gray_to_depth(output_to_gray(frame, params), params.gray_max_m, params.encoding, params.near_m)


def build(safety: dict, params: PipelineParams, camera: dict, w_max: float, control_hz: float,
          footprint_m: tuple[float, float]) -> "SafetyStop":
    """The stop of a safety config (`SafetyConfig` as a dict) for a camera (width and height of the native frame,
    hfov_deg, vfov_deg, tilt_down_deg, mount_height_m, mount_forward_m: the export contract's "camera" keys)."""
    rows, cols = camera["height"], camera["width"]
    floor = floor_depth(params, rows, camera["vfov_deg"], camera["tilt_down_deg"], camera["mount_height_m"])
    ground = ground_factors(params, rows, cols, camera["hfov_deg"], camera["vfov_deg"], camera["tilt_down_deg"])
    return SafetyStop(safety["stop_m"], safety["pixels"], params, floor, w_max, safety.get("horizon_s", 0.0), ground,
                      camera["mount_forward_m"], tuple(footprint_m), 1.0 / control_hz, safety.get("near_m", 0.0),
                      safety.get("near_creep_m_s", CREEP_M_S))


class SafetyStop:
    """Overrides a command with a turn in place while an obstacle is nearer than stop_m ahead."""

    def __init__(self, stop_m: float, pixels: int, params: PipelineParams, floor_m: np.ndarray, w_max: float,
                 horizon_s: float = 0.0, ground: tuple[np.ndarray, np.ndarray] | None = None,
                 mount_forward_m: float = 0.0, footprint_m: tuple[float, float] = (0.0, 0.0), dt: float = 0.1,
                 near_m: float = 0.0, near_creep_m_s: float = CREEP_M_S):
        self.stop_m, self.pixels, self.params, self.floor_m, self.w_max = stop_m, pixels, params, floor_m, w_max
        self.horizon_s, self.ground, self.mount_forward_m = horizon_s, ground, mount_forward_m  # the arc check
        self.near_m, self.near_creep_m_s = near_m, near_creep_m_s  # the last resort (near_m 0: off)
        self.backing = 0  # steps of the last resort's current reverse
        self.away = 0.0  # the last resort's latched turn (+1 left, -1 right), 0 while nothing is that near
        self.half = (footprint_m[0] / 2 + MARGIN_M, footprint_m[1] / 2 + MARGIN_M)
        self.dt = dt
        self.points = np.zeros((2, 0))  # the arc check's ground points of recent frames, oldest first
        self.counts: list[int] = []  # how many of them each frame gave
        self.last = (0.0, 0.0)  # the command returned last (v, w)
        self.turn = 0.0  # the latched turn direction (+1 left, -1 right), 0 while the way is clear
        self.fired = 0  # overridden commands since construction (a diagnostic)
        self.guarded = 0  # commands the arc check changed (a diagnostic)
        self.cornered = 0  # commands the last resort overrode (a diagnostic)

    def reset(self) -> None:
        self.turn, self.points, self.counts, self.last = 0.0, np.zeros((2, 0)), [], (0.0, 0.0)
        self.backing, self.away = 0, 0.0

    def command(self, frame: np.ndarray, action: np.ndarray) -> np.ndarray:
        """The command to execute for the policy's `action` (v, w) on `frame` (the newest preprocessed frame)."""
        depth = frame_depth(frame, self.params)
        obstacle = (depth < FLOOR_FRACTION * self.floor_m) & (depth > 0)
        if self.horizon_s > 0:
            self._remember(obstacle, depth)
        width = depth.shape[1]
        side = width // SECTORS * 2
        ahead = obstacle[:, side : width - side] & (depth[:, side : width - side] < self.stop_m)
        # the last resort's mask only where it can act: off (the shipped default) it costs nothing a step
        near = obstacle & (depth < self.near_m) if self.near_m > 0 and 0 <= action[0] < self.near_creep_m_s else None
        if action[0] < 0:
            command = self._reverse(action)
        elif near is not None and np.count_nonzero(near) >= self.pixels:
            command = self._away(near)
        elif np.count_nonzero(ahead) < self.pixels:
            self.backing, self.away, self.turn = 0, 0.0, 0.0
            command = self._check_arc(action) if self.horizon_s > 0 else action
        else:
            if self.turn == 0.0:
                if abs(action[1]) > TURNING * self.w_max:
                    self.turn = float(np.sign(action[1]))
                else:
                    free = np.where(obstacle, depth, OPEN_FAR_M)
                    self.turn = 1.0 if free[:, : width // 2].mean() > free[:, width // 2 :].mean() else -1.0
            self.fired += 1
            command = np.array([0.0, self.turn * self.w_max], np.float32)
        self.last = (float(command[0]), float(command[1]))
        return command

    def _away(self, near: np.ndarray) -> np.ndarray:
        """The last resort's command for the mask of obstacle pixels nearer than near_m: reverse while both halves of
        the image have them (for up to BACK_S, while the way back is clear), else a turn in place away from them,
        kept until none is that near (an obstacle straddling the middle flips the halves' counts as the robot turns)."""
        self.cornered += 1
        half = near.shape[1] // 2
        left, right = np.count_nonzero(near[:, :half]), np.count_nonzero(near[:, half:])
        if min(left, right) >= self.pixels and self.horizon_s > 0 and self.backing < round(BACK_S / self.dt):
            x, y = self.points
            if self._arc_hits(x, y, -BACK_M_S, 0.0, BACK_CHECK_S) < self.pixels:
                self.backing += 1
                return np.array([-BACK_M_S, 0.0], np.float32)
        if self.away == 0.0:
            self.away = -1.0 if left > right else 1.0
        self.turn = self.away  # the stop keeps turning this way while the way ahead is blocked
        return np.array([0.0, self.turn * self.w_max], np.float32)

    def _reverse(self, action: np.ndarray) -> np.ndarray:
        """A policy's own reverse (task.v_min < 0): it backs away from what is ahead, so the stop ahead does not
        apply; it passes while the footprint's way back for BACK_CHECK_S is clear of the arc check's remembered points
        (the camera does not look back), else becomes a turn in place at the policy's rate."""
        self.backing, self.away, self.turn = 0, 0.0, 0.0
        x, y = self.points
        if self.horizon_s <= 0 or self._arc_hits(x, y, float(action[0]), float(action[1]), BACK_CHECK_S) < self.pixels:
            return action
        self.guarded += 1
        return np.array([0.0, action[1]], np.float32)

    def _remember(self, obstacle: np.ndarray, depth: np.ndarray) -> None:
        """Keep this frame's near obstacle pixels as ground points (robot frame) beside those of the frames of the
        last horizon_s, moved by the commands since: an obstacle close beside the robot has left the view."""
        forward_f, left_f = self.ground
        mask = obstacle & (depth < REACH_M)
        d = depth[mask]
        seen = np.stack([self.mount_forward_m + d * forward_f[mask], d * left_f[mask]])
        keep = int(round(self.horizon_s * STEPS_PER_S))
        self.counts = self.counts[-keep:] + [seen.shape[1]]
        old = self.points[:, self.points.shape[1] - sum(self.counts[:-1]):]
        self.points = np.concatenate([_moved(old, *self.last, self.dt), seen], axis=1)

    def _check_arc(self, action: np.ndarray) -> np.ndarray:
        """The policy's command if the robot's footprint (plus a margin) stays off every remembered obstacle point along
        its arc for horizon_s; else straight on at its speed if that arc is clear; else a turn in place away from
        the points."""
        v, w = float(action[0]), float(action[1])
        x, y = self.points
        if x.size < self.pixels or self._arc_hits(x, y, v, w) < self.pixels:
            return action
        self.guarded += 1
        if self._arc_hits(x, y, v, 0.0) < self.pixels:
            return np.array([action[0], 0.0], np.float32)
        return np.array([0.0, (1.0 if self.points[1].mean() < 0 else -1.0) * self.w_max], np.float32)

    def _arc_hits(self, x: np.ndarray, y: np.ndarray, v: float, w: float, seconds: float | None = None) -> int:
        """How many ground points the footprint meets on the unicycle arc of (v, w) over `seconds` (the horizon)."""
        seconds = self.horizon_s if seconds is None else seconds
        t = np.arange(1, max(1, int(round(seconds * STEPS_PER_S))) + 1)[:, None] / STEPS_PER_S
        yaw = w * t
        if abs(w) < 1e-9:
            px, py = v * t, np.zeros_like(t)
        else:
            px, py = v / w * np.sin(yaw), v / w * (1 - np.cos(yaw))
        x, y = _near_path(x, y, px, py, v, w, math.hypot(*self.half))
        c, s = np.cos(yaw), np.sin(yaw)
        lx = c * (x - px) + s * (y - py)
        ly = -s * (x - px) + c * (y - py)
        inside = (np.abs(lx) < self.half[0]) & (np.abs(ly) < self.half[1])
        return int(np.count_nonzero(inside.any(axis=0)))


def _near_path(x: np.ndarray, y: np.ndarray, px: np.ndarray, py: np.ndarray, v: float, w: float, reach: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """The points within `reach` (the footprint's half diagonal) of the path of the poses' centres (px, py): a point
    the footprint covers at some pose is that near its centre, so the rest cannot count. Why: testing every pose
    against every remembered point was a fifth of an eval step (profiled); this O(N) cut leaves the count unchanged."""
    reach += 1e-9  # rounding: keep a point on the bound
    box = (x > px.min() - reach) & (x < px.max() + reach) & (y > py.min() - reach) & (y < py.max() + reach)
    x, y = x[box], y[box]
    if abs(w) > 1e-3:  # the centres lie on a circle of radius |v / w| about (0, v / w)
        ring = np.abs(np.hypot(x, y - v / w) - abs(v / w)) < reach
        x, y = x[ring], y[ring]
    return x, y


def _moved(points: np.ndarray, v: float, w: float, dt: float) -> np.ndarray:
    """Ground points (2 x N, robot frame) in the robot's frame after it drove (v, w) for dt."""
    if abs(w) < 1e-9:
        px, py = v * dt, 0.0
    else:
        px, py = v / w * math.sin(w * dt), v / w * (1 - math.cos(w * dt))
    c, s = math.cos(w * dt), math.sin(w * dt)
    x, y = points[0] - px, points[1] - py
    return np.stack([c * x + s * y, -s * x + c * y])
