"""Temporal context: the last few observations stacked into one (issue 10, step 4).

An 87 deg camera loses a corner or an obstacle from view while passing it; a memoryless policy then
turns back or clips it. `observation.history: K` with `history_stride: S` stacks the observations of
steps t, t-S, ..., t-(K-1)S, newest first, along the first axis: depth frames become K channels of
the CNN's input, the teacher's range vectors are concatenated. Before the episode has that many
steps, the oldest slots repeat the first observation (as at reset). With K = 1 this is the identity.

`observation.action_planes` appends the previous command as two constant planes after the frames
(`with_action_planes`): what the policy itself did last, which the camera does not show. In pointgoal the goal's
three features follow as three more planes (`with_planes`). `observation.heading_memory_s` (`TurnMemory`): the
heading change over the last few seconds, from the executed turn rates, as a teacher's values or a student's planes
after the command's: where it was going, which a hall's middle does not show.

Used by the env (training, eval) and by the torch-free runtime (deploy.Navigator), so the robot sees
exactly the stack the policy was trained on.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np


class History:
    """A ring of the last (K - 1) * S + 1 observations; `push` returns the stacked observation."""

    def __init__(self, frames: int = 1, stride: int = 1):
        if frames < 1 or stride < 1:
            raise ValueError(f"history needs frames >= 1 and stride >= 1, got {frames} and {stride}")
        self.frames, self.stride = frames, stride
        self.ring: deque[np.ndarray] = deque(maxlen=(frames - 1) * stride + 1)

    def shape(self, single: tuple[int, ...]) -> tuple[int, ...]:
        """The stacked shape for one observation of shape `single`."""
        return (single[0] * self.frames, *single[1:])

    def reset(self, obs: np.ndarray) -> np.ndarray:
        self.ring.clear()
        return self.push(obs)

    def push(self, obs: np.ndarray) -> np.ndarray:
        if not self.ring:
            self.ring.extend([obs] * self.ring.maxlen)
        else:
            self.ring.append(obs)
        return self.stacked()

    def stacked(self) -> np.ndarray:
        """The current stacked observation."""
        if self.frames == 1:
            return self.ring[-1]
        newest_first = [self.ring[-1 - i * self.stride] for i in range(self.frames)]
        return np.concatenate(newest_first, axis=0)

    # exact resume: plain lists (torch.load(weights_only=True) reads them)
    def get_state(self) -> list:
        return [o.tolist() for o in self.ring]

    def set_state(self, state: list, dtype: type = np.float32) -> None:
        self.ring.clear()
        self.ring.extend(np.asarray(o, dtype) for o in state)


class TurnMemory:
    """The executed turn rates of the last max(windows_s) seconds, oldest first; `features` gives per window T the
    heading change over the last T seconds (sum of w dt, over pi, clipped to [-1, 1])."""

    def __init__(self, windows_s: tuple[float, ...], control_hz: float):
        self.steps = [round(t * control_hz) for t in windows_s]
        self.dt = 1.0 / control_hz
        self.rates = np.zeros(max(self.steps, default=0))

    def __len__(self) -> int:
        return len(self.steps)

    def reset(self) -> None:
        self.rates[:] = 0.0

    def push(self, w: float) -> None:
        """The turn rate executed this step."""
        if len(self.rates):
            self.rates = np.roll(self.rates, -1)
            self.rates[-1] = w

    def features(self) -> np.ndarray:
        turned = [self.rates[len(self.rates) - n:].sum() * self.dt / math.pi for n in self.steps]
        return np.clip(np.asarray(turned, np.float32), -1.0, 1.0)

    def get_state(self) -> list[float]:
        return [float(w) for w in self.rates]

    def set_state(self, state: list[float]) -> None:
        if len(self.rates):
            self.rates = np.array(state, np.float64)


def scaled_command(command: np.ndarray, v_max: float, w_max: float, v_min: float = 0.0) -> np.ndarray:
    """A command (v, w) as (v / v_max, w / w_max), in [v_min / v_max, 1] x [-1, 1]: the student's planes and the
    teacher's last_action both read it so. A reverse below the policy's own v_min (the safety stop's last resort
    reversing a forward-only policy) reads as v_min: no such policy saw one."""
    scaled = np.asarray(command, np.float32) / np.array([v_max, w_max], np.float32)
    return np.clip(scaled, np.array([v_min / v_max, -1.0], np.float32), np.array([1.0, 1.0], np.float32))


def with_action_planes(frames: np.ndarray, command: np.ndarray, v_max: float, w_max: float, v_min: float = 0.0
                       ) -> np.ndarray:
    """The stacked frames (K x H x W) then two constant planes, the previous command's v / v_max and w / w_max."""
    return with_planes(frames, scaled_command(command, v_max, w_max, v_min))


def goal_in_robot_frame(goal: tuple[float, float], x: float, y: float, yaw: float) -> tuple[float, float]:
    """A goal point (odometry frame) seen from the pose (x, y, yaw) in that frame: metres, x forward, y left."""
    dx, dy = goal[0] - x, goal[1] - y
    c, s = math.cos(yaw), math.sin(yaw)
    return c * dx + s * dy, -s * dx + c * dy


def goal_features(x_forward_m: float, y_left_m: float, range_m: float) -> np.ndarray:
    """A pointgoal's goal in the robot frame (metres; x forward, y left) as the policy reads it:
    (min(distance / range_m, 1), cos bearing, sin bearing), Habitat's encoding with the distance scaled."""
    rho, phi = math.hypot(x_forward_m, y_left_m), math.atan2(y_left_m, x_forward_m)
    return np.array([min(rho / range_m, 1.0), math.cos(phi), math.sin(phi)], np.float32)


def with_planes(frames: np.ndarray, values: np.ndarray) -> np.ndarray:
    """The stacked frames (C x H x W) then one constant plane per value (the command's, a pointgoal's goal)."""
    planes = np.broadcast_to(np.asarray(values, np.float32)[:, None, None], (len(values), *frames.shape[1:]))
    return np.concatenate([frames, planes.astype(frames.dtype)])
