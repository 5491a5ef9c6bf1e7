"""The Gymnasium environment: world + robot + D455 camera + pipeline + the paper's task.

Reward (named terms in info["reward_terms"]): ``collision`` = -100 on a collision, else ``motion`` =
v / (|w| + 0.1). Collision is either the paper's depth rule (more than 5% of the artefact-free
frame's pixels at grayscale <= 7, i.e. within ~0.2 m) or a PyBullet contact; info["collision"] says
which fired ("depth" first when both). A collision terminates and does not bootstrap; reaching
max_episode_steps truncates. The depth rule reads the clean frame, as the paper's Gazebo camera had
no holes: a hole (0) would otherwise count as "touching" on every dark wall.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
import pybullet as p

from .camera import DepthCamera, apply_artefacts, render_size
from .config import CameraConfig, PreprocessConfig, TaskConfig
from .preprocess import Pipeline, PipelineParams
from .robot import RADIUS_M, Pose, Robot
from .worlds import WALL, World, load_world_spec

SPAWN_CLEARANCE_M = RADIUS_M + 0.2  # spawn well clear, so the depth rule cannot fire on the first frame


def pipeline_params(camera: CameraConfig, preprocess: PreprocessConfig) -> PipelineParams:
    """The pipeline's parameters for a run config; on the direct path the render already has the small size."""
    q = preprocess
    size = (max(1, round(camera.width * q.scale)), max(1, round(camera.height * q.scale)))
    return PipelineParams(gray_max_m=camera.gray_max_m, resize=q.resize, size=size, crop=q.crop,
                          keep_rows=q.keep_rows, inpaint=q.inpaint, inpaint_radius=q.inpaint_radius, noise=q.noise,
                          noise_std=q.noise_std, normalize=q.normalize, mean=q.mean, std=q.std)


class DepthNavEnv(gym.Env):
    """Depth-only roaming in one world. Each instance owns a PyBullet DIRECT client."""

    metadata = {"render_modes": []}

    def __init__(self, world: str = "maze", camera: CameraConfig | None = None,
                 preprocess: PreprocessConfig | None = None, task: TaskConfig | None = None, train: bool = False):
        self.camera_config = camera or CameraConfig()
        self.preprocess_config = preprocess or PreprocessConfig()
        self.task = task or TaskConfig()
        self.train = train
        self.client = p.connect(p.DIRECT)
        self.world = World(load_world_spec(world), self.client)
        self.robot = Robot(self.client, ignore_bodies=(self.world.floor,))
        scale = self.preprocess_config.scale if self.preprocess_config.resize else None
        self.camera = DepthCamera(self.camera_config, self.client, render_size(self.camera_config, scale),
                                  self.world.special_surface_bodies)
        self.pipeline = Pipeline(pipeline_params(self.camera_config, self.preprocess_config))
        low, high = self.pipeline.bounds
        shape = self.pipeline.output_shape(self.camera.height, self.camera.width)
        self.observation_space = gym.spaces.Box(low, high, shape, np.float32)
        self.action_space = gym.spaces.Box(np.array([0.0, -self.task.w_max], np.float32),
                                           np.array([self.task.v_max, self.task.w_max], np.float32))
        self.dt = 1.0 / self.task.control_hz
        rule_value = self.task.depth_rule_value * self.camera_config.gray_max_m / 255.0
        self._touch_depth_m = rule_value + 0.5 * self.camera_config.gray_max_m / 255.0  # gray rounds to <= value
        self.steps = 0
        self.distance = 0.0
        self.last_depth: np.ndarray | None = None
        self.last_clean: np.ndarray | None = None

    # -- gymnasium API -------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.world.place_obstacles(self.np_random)
        x, y, yaw = self.world.sample_spawn(self.np_random, SPAWN_CLEARANCE_M)
        if options and "pose" in options:
            x, y, yaw = options["pose"]
        self.robot.set_pose(Pose(float(x), float(y), float(yaw)))
        self.steps, self.distance = 0, 0.0
        obs, _ = self._observe()
        return obs, self._info(None, None, {"motion": 0.0, "collision": 0.0})

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        v = float(np.clip(action[0], 0.0, self.task.v_max))
        w = float(np.clip(action[1], -self.task.w_max, self.task.w_max))
        before = self.robot.pose
        hit = self.robot.drive(v, w, self.dt)
        self.steps += 1
        self.distance += math.hypot(self.robot.pose.x - before.x, self.robot.pose.y - before.y)
        obs, too_near = self._observe()
        collision, hit_class = None, None
        if too_near:
            collision, hit_class = "depth", self._nearest_class()
        elif hit:
            collision, hit_class = "contact", self.world.body_class.get(hit[0], WALL)
        terms = {"motion": 0.0 if collision else v / (abs(w) + 0.1),
                 "collision": self.task.collision_penalty if collision else 0.0}
        terminated = collision is not None
        truncated = not terminated and self.steps >= self.task.max_episode_steps
        return obs, float(sum(terms.values())), terminated, truncated, self._info(collision, hit_class, terms)

    # -- internals ------------------------------------------------------------------------------------
    def _observe(self) -> tuple[np.ndarray, bool]:
        clean, mask = self.camera.render(self.robot.pose)
        depth = apply_artefacts(clean, mask, self.camera.special, self.camera_config, self.np_random)
        self.last_clean, self.last_depth = clean, depth
        obs = self.pipeline(depth, self.np_random, train=self.train)
        too_near = False
        if self.task.depth_rule:
            too_near = np.count_nonzero(clean <= self._touch_depth_m) > self.task.depth_rule_fraction * clean.size
        return obs, bool(too_near)

    def _nearest_class(self) -> str:
        best, best_class = math.inf, WALL
        for body, cls in self.world.body_class.items():
            for pt in p.getClosestPoints(self.robot.body, body, 0.5, physicsClientId=self.client):
                if pt[8] < best:
                    best, best_class = pt[8], cls
        return best_class

    def _info(self, collision: str | None, hit_class: str | None, terms: dict[str, float]) -> dict[str, Any]:
        pose = self.robot.pose
        return {"pose": (pose.x, pose.y, pose.yaw), "distance_m": self.distance, "steps": self.steps,
                "goal_reached": self.world.in_goal(pose.x, pose.y), "collision": collision,
                "hit_class": hit_class, "reward_terms": terms}

    # -- exact resume ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """Everything that decides the future of this env, as plain Python values (weights_only-safe)."""
        pose = self.robot.pose
        rng = self.np_random.bit_generator.state
        return {"rng": _stringify(rng), "pose": [pose.x, pose.y, pose.yaw], "steps": self.steps,
                "distance": self.distance, "obstacles": [list(q) for q in self.world.poses]}

    def set_state(self, state: dict[str, Any]) -> None:
        self.np_random.bit_generator.state = _unstringify(state["rng"])
        self.world.set_poses(state["obstacles"])
        self.robot.set_pose(Pose(*state["pose"]))
        self.steps, self.distance = state["steps"], state["distance"]

    def close(self) -> None:
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None


def _stringify(value: Any) -> Any:
    """numpy's PCG64 state holds 128-bit ints; store ints as strings so torch.load(weights_only) is safe."""
    if isinstance(value, dict):
        return {k: _stringify(v) for k, v in value.items()}
    if isinstance(value, int) and not isinstance(value, bool):
        return f"int:{value}"
    return value


def _unstringify(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _unstringify(v) for k, v in value.items()}
    if isinstance(value, str) and value.startswith("int:"):
        return int(value[4:])
    return value


WORLD_IDS = {"maze": "depthnav/Maze-v0", "corridor": "depthnav/Corridor-v0", "unseen": "depthnav/Unseen-v0"}


def register_envs() -> None:
    """Register one Gymnasium id per shipped world (idempotent)."""
    for world, env_id in WORLD_IDS.items():
        if env_id not in gym.registry:
            gym.register(env_id, entry_point="depthnav.env:DepthNavEnv", kwargs={"world": world})
