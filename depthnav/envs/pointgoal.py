"""PointGoal (task.kind: pointgoal): each episode has a goal point; the policy observes it in its own frame from
odometry, as a robot does without a map (Anderson et al. 2018; Habitat's PointNav with GPS+compass replaced by
drifting wheel odometry).

- The goal: `task.goal` if set (eval --goal X,Y), else one of the world's goal points (its `goals:` list, else the
  centres of its G cells), drawn from the episode's RNG after the spawn, so every policy meets the same goals. The
  world's goal region becomes the disk of goal_radius_m round it (World.set_goal_point): success, the planner, the
  map expert and the progress term all aim there.
- Odometry: the estimate starts at the true pose (the odometry frame is the episode's start) and integrates each
  step's true motion with the errors of OdometryConfig: a wheel-scale and a turn-scale error drawn per episode,
  and a heading random walk growing with the square root of the distance driven. The goal's odometry-frame
  position is fixed at the start; as the estimate drifts, the observed goal drifts with it, so no figure rests on
  perfect odometry.
- The observation: (min(rho / goal_range_m, 1), cos phi, sin phi) of the goal at distance rho and bearing phi
  (left positive) from the estimated pose (Habitat's encoding, distance scaled).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..config.schema import ObservationConfig, TaskConfig
from ..runtime.history import goal_features as robot_goal_features
from ..runtime.history import goal_in_robot_frame
from ..runtime.goalmap import GoalMap
from ..runtime.trail import Trail
from ..sim.robot import Pose

GOAL_FEATURES = 3  # scaled distance, cos and sin of the bearing


class Odometry:
    """The robot's drifting estimate of its own pose."""

    def __init__(self, task: TaskConfig, start: Pose, rng: np.random.Generator):
        cfg = task.odometry
        self.rng = rng
        self.scale = 1.0 + rng.normal(0.0, cfg.scale_std) if cfg.scale_std else 1.0
        self.turn_scale = 1.0 + rng.normal(0.0, cfg.turn_scale_std) if cfg.turn_scale_std else 1.0
        self.walk = math.radians(cfg.heading_walk_deg)
        self.pose = Pose(start.x, start.y, start.yaw)

    def update(self, before: Pose, after: Pose) -> None:
        """Integrate one step's true motion (before -> after), read with this episode's errors."""
        dx, dy = after.x - before.x, after.y - before.y
        turn = math.remainder(after.yaw - before.yaw, math.tau)
        # the chord of the step's arc, signed by its direction: along the mid heading it is exact for an arc
        step = math.hypot(dx, dy)
        forward = math.copysign(step, dx * math.cos(before.yaw + turn / 2) + dy * math.sin(before.yaw + turn / 2))
        noise = self.rng.normal(0.0, self.walk * math.sqrt(step)) if self.walk and step > 0 else 0.0
        d, dyaw = forward * self.scale, turn * self.turn_scale + noise
        mid = self.pose.yaw + dyaw / 2
        self.pose = Pose(self.pose.x + d * math.cos(mid), self.pose.y + d * math.sin(mid), self.pose.yaw + dyaw)

    def get_state(self) -> dict[str, Any]:
        return {"pose": [self.pose.x, self.pose.y, self.pose.yaw], "scale": self.scale, "turn_scale": self.turn_scale,
                "rng": self.rng.bit_generator.state}

    def set_state(self, state: dict[str, Any]) -> None:
        self.pose = Pose(*state["pose"])
        self.scale, self.turn_scale = state["scale"], state["turn_scale"]
        self.rng.bit_generator.state = state["rng"]


def choose_goal(task: TaskConfig, points: list[tuple[float, float]], from_spawn: tuple[np.ndarray, float],
                rng: np.random.Generator) -> tuple[float, float]:
    """The episode's goal: task.goal, else one of the world's goal points whose shortest path from the spawn
    (from_spawn: World.distance_from's field and cell size) is in task.goal_geodesic_m; any reachable one if none
    is, any at all if none is reachable (the episode then times out)."""
    if task.goal is not None:
        return float(task.goal[0]), float(task.goal[1])
    field, res = from_spawn
    pts = np.asarray(points, np.float64)
    rows = np.clip((pts[:, 1] / res).astype(int), 0, field.shape[0] - 1)
    cols = np.clip((pts[:, 0] / res).astype(int), 0, field.shape[1] - 1)
    d = field[rows, cols]
    lo, hi = task.goal_geodesic_m
    for keep in ((d >= lo) & (d <= hi), np.isfinite(d), np.ones(len(pts), bool)):
        if keep.any():
            x, y = pts[np.flatnonzero(keep)[int(rng.integers(keep.sum()))]]
            return float(x), float(y)
    raise ValueError("a world without goal points")


def goal_features(goal: tuple[float, float], estimate: Pose, observation: ObservationConfig) -> np.ndarray:
    """The goal as the policy sees it from the estimated pose (runtime/history.goal_features: one encoding)."""
    return robot_goal_features(*goal_in_robot_frame(goal, estimate.x, estimate.y, estimate.yaw), observation.goal_range_m)


def goal_bounds(observation: ObservationConfig) -> tuple[np.ndarray, np.ndarray]:
    """The goal's values (distance, cos, sin), then the trail's sectors and the goal map's (each in [0, 1])."""
    extra = observation.trail_sectors + observation.goal_map_sectors
    return np.array([0.0, -1.0, -1.0] + [0.0] * extra, np.float32), np.ones(GOAL_FEATURES + extra, np.float32)


def make_trail(observation: ObservationConfig) -> Trail | None:
    """The pointgoal memory the observation asks for (runtime/trail.py), or None."""
    if not observation.trail_sectors:
        return None
    return Trail(observation.trail_sectors, observation.trail_radius_m, observation.trail_spacing_m)


def make_goal_map(observation: ObservationConfig) -> GoalMap | None:
    """The map the observation plans the goal's way on (runtime/goalmap.py), or None."""
    if not observation.goal_map_lookahead_m:
        return None
    return GoalMap(observation.goal_map_lookahead_m, reach_m=observation.goal_map_reach_m,
                   replan_steps=observation.goal_map_replan_steps)
