"""The Gymnasium environment: world + robot + D455 camera + pipeline + the paper's task.

Reward (named terms in info["reward_terms"]): ``collision`` = -100 on a collision, else ``motion`` =
v / (|w| + 0.1) (scaled by task.motion_reward, 1 = the paper). Collision is either the paper's depth
rule (more than 5% of the artefact-free frame's pixels at grayscale <= 7, i.e. within ~0.2 m) or a
PyBullet contact; info["collision"] says which fired ("depth" first when both). A collision terminates and does not bootstrap; reaching
max_episode_steps truncates. The depth rule reads the clean frame, as the paper's Gazebo camera had
no holes: a hole (0) would otherwise count as "touching" on every dark wall.

With ``observation.kind: ranges`` (the privileged teacher) nothing is rendered: the observation is the
ground-truth ranges over the camera's field (ranges.py) and the previous action, and the depth rule
reads those ranges instead of a frame: more than 5% of the rays with an optical-axis depth within the
rule's 0.2 m, the column-wise form of the pixel rule. Either kind offers `privileged_obs()`, the
teacher's observation of the current state, for distillation.

``world: procedural:<split>`` draws generated worlds (worldgen.py); training may randomize the sensor per
episode (camera.randomize) and delay commands by a step (task.action_latency_steps); task.progress_reward
adds a privileged shortest-path progress term for a teacher, task.goal_reward a bonus that ends the episode at
the goal, task.clearance_penalty a privileged term for coming near anything on the map, task.wall_follow_reward one for
driving along a wall (task.wall_follow_towards_goal: only while facing down the shortest path), task.step_penalty
a cost per step.

``observation.history`` stacks the last observations (runtime/history.py; with ``privileged=True`` the
teacher's stack is kept beside a depth env's own, for distillation). ``sim="fast"`` swaps PyBullet's
camera and contact checks for the ray-casting backend (sim/fastsim.py); everything else is shared.
"""

from __future__ import annotations

import math
from dataclasses import astuple, replace
from typing import Any

import gymnasium as gym
import numpy as np

from ..config.schema import CameraConfig, GeneratorConfig, ObservationConfig, PreprocessConfig, TaskConfig
from ..config.world_names import is_training, split_of
from ..errors import ConfigError
from ..runtime.goalmap import FrameMapper
from ..runtime.localize import on_map
from ..runtime.history import History, TurnMemory, scaled_command, with_action_planes, with_planes
from ..runtime.preprocess import Pipeline, PipelineParams, measured_pixels
from ..runtime.safety import floor_depth
from ..sim.camera import DepthCamera, apply_artefacts, contract_camera, render_size
from ..sim.fastsim import FastCamera, FastRobot, nearest_hit, sample_shift
from ..sim.quiet_pybullet import p
from ..sim.ranges import RangeSensor
from ..sim.robot import RADIUS_M, Pose, Robot
from ..sim.worldgen import generate
from ..sim.worlds import MAP_RES_M, WALL, World, WorldSpec, clearance_map, load_world_spec
from .pointgoal import Odometry, choose_goal, goal_bounds, goal_features, make_goal_map, make_trail

SIMS = ("pybullet", "fast")  # the simulation backends: PyBullet (the reference) and fastsim.py (ray casting)
SPAWN_CLEARANCE_M = RADIUS_M + 0.2  # spawn well clear, so the depth rule cannot fire on the first frame


def frame_floor_depth(camera: CameraConfig, preprocess: PreprocessConfig) -> np.ndarray:
    """The planar depth at which each row of the pipeline's output frame sees the flat floor (runtime/safety.py)."""
    return floor_depth(pipeline_params(camera, preprocess), camera.height, camera.vfov_deg, camera.tilt_deg,
                       camera.mount_height_m)


def pipeline_params(camera: CameraConfig, preprocess: PreprocessConfig) -> PipelineParams:
    """The pipeline's parameters for a run config; on the direct path the render already has the small size."""
    q = preprocess
    size = (max(1, round(camera.width * q.scale)), max(1, round(camera.height * q.scale)))
    return PipelineParams(gray_max_m=camera.gray_max_m, encoding=q.encoding, resize=q.resize, size=size, crop=q.crop,
                          keep_rows=q.keep_rows, inpaint=q.inpaint, inpaint_radius=q.inpaint_radius, noise=q.noise,
                          noise_std=q.noise_std, normalize=q.normalize, mean=q.mean, std=q.std)


class DepthNavEnv(gym.Env):
    """Depth-only roaming, or pointgoal (task.kind, pointgoal.py), in one world. Each instance owns a PyBullet DIRECT
    client (none on the fast backend)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, world: str = "maze", camera: CameraConfig | None = None,
                 preprocess: PreprocessConfig | None = None, task: TaskConfig | None = None, train: bool = False,
                 observation: ObservationConfig | None = None, generator: GeneratorConfig | None = None,
                 normalized_actions: bool = False, privileged: bool = False, sim: str = "pybullet",
                 render_mode: str | None = None):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        self.camera_config = camera or CameraConfig()
        self.observation = observation or ObservationConfig()
        self.preprocess_config = preprocess or PreprocessConfig()
        self.task = task or TaskConfig()
        self.train = train
        if sim not in SIMS:
            raise ValueError(f"sim must be one of {', '.join(SIMS)}, got {sim!r}")
        self.sim = sim
        self.pointgoal = self.task.kind == "pointgoal"
        self.goal: tuple[float, float] | None = None
        self.odometry: Odometry | None = None
        self.trail = make_trail(self.observation) if self.pointgoal else None  # where the odometry has been
        self.goal_map = make_goal_map(self.observation) if self.pointgoal else None  # what the camera has seen
        self.goal_input: tuple[float, float] | None = None  # the goal, or the goal map's subgoal (odometry frame)
        self.stopped = False  # task.stop_radius_m: the pose estimate put the goal within it this step (episode over)
        self.estimate: Pose | None = None  # pointgoal: where the robot believes it is (odometry, or aligned on its map)
        self.map_sectors = np.zeros(0, np.float32)  # the goal map's obstacles round the robot, if asked
        self.geodesic_m: float | None = None  # pointgoal: the shortest path from the spawn to the goal disk (SPL's l)
        self.client = p.connect(p.DIRECT) if sim == "pybullet" else None  # the fast backend needs no PyBullet
        self.split = split_of(world)  # procedural:<split>, else None
        self.generator = generator or GeneratorConfig()
        self.world_index, self.world_episodes = 0, 0
        self._build(generate(self.generator, self.split, 0) if self.split else load_world_spec(world))
        self.pipeline = Pipeline(pipeline_params(self.camera_config, self.preprocess_config))
        self.range_sensor = RangeSensor(self.observation, self.camera_config)
        self.frame_mapper: FrameMapper | None = None
        if self.goal_map and self.observation.kind == "depth":  # the map from the frames, as on the robot
            self.frame_mapper = FrameMapper(self.goal_map, self.pipeline.params, contract_camera(self.camera_config),
                                            self.observation.goal_map_mixed_step, self.observation.goal_map_align,
                                            sample_shift(self.camera_config))
        obs_cfg = self.observation
        self.history = History(obs_cfg.history, obs_cfg.history_stride)
        # privileged=True (distillation) keeps the teacher's stacked observation beside a depth env's own
        self.privileged = privileged and obs_cfg.kind == "depth"
        self.privileged_history = History(obs_cfg.history, obs_cfg.history_stride)
        if obs_cfg.kind == "ranges":
            low_r, high_r = (np.tile(b, obs_cfg.history) for b in self.privileged_bounds())
            self.observation_space = gym.spaces.Box(low_r, high_r, None, np.float32)
        else:
            low, high = self.pipeline.bounds
            shape = self.history.shape(self.pipeline.output_shape(self.camera.height, self.camera.width))
            low, high = np.full(shape, low, np.float32), np.full(shape, high, np.float32)
            plane = np.ones((1, *shape[1:]), np.float32)
            extra = ([(0.0, 1.0), (-1.0, 1.0)] if obs_cfg.action_planes else []) + (  # v / v_max, w / w_max
                [(-1.0, 1.0)] * len(obs_cfg.heading_memory_s)) + (  # heading change per window
                list(zip(*goal_bounds(obs_cfg))) if self.pointgoal else [])  # goal, trail, map sectors
            if extra:
                low = np.concatenate([low] + [lo * plane for lo, _ in extra])
                high = np.concatenate([high] + [hi * plane for _, hi in extra])
                shape = low.shape
            self.observation_space = gym.spaces.Box(low, high, shape, np.float32)
        # physical (v, w) for the project's trainer, export and runtime; [-1, 1]^2 for generic RL libraries
        # (SB3's Gaussian with std 1 saturates on physical bounds and drives bang-bang)
        self.normalized_actions = normalized_actions
        if normalized_actions:
            self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        else:
            self.action_space = gym.spaces.Box(np.array([self.task.v_min, -self.task.w_max], np.float32),
                                               np.array([self.task.v_max, self.task.w_max], np.float32))
        self.dt = 1.0 / self.task.control_hz
        rule_value = self.task.depth_rule_value * self.camera_config.gray_max_m / 255.0
        # the depth rule's distance (gray rounds to <= value); public: the inverse-depth encoding reads it too
        self.touch_depth_m = rule_value + 0.5 * self.camera_config.gray_max_m / 255.0
        self.steps = 0
        self.distance = 0.0
        self.last_action = np.zeros(2, np.float32)
        self.turns = TurnMemory(self.observation.heading_memory_s, self.task.control_hz)  # observation.heading_memory_s
        self.pending = np.zeros(2, np.float32)  # the command still to take effect (action_latency_steps: 1)
        self.last_depth: np.ndarray | None = None
        self.last_clean: np.ndarray | None = None

    def _randomize_camera(self, sample: list[float] | None = None) -> None:
        """Draw this episode's tilt, mount height, FOV, hole rate and noise (training only), or restore a draw."""
        cam, rnd = self.camera_config, self.camera_config.randomize
        if sample is None:
            if not (self.train and rnd.active):
                return
            u = self.np_random.uniform(-1.0, 1.0, 5)
            sample = [cam.tilt_deg + u[0] * rnd.tilt_deg, cam.mount_height_m + u[1] * rnd.mount_height_m,
                      cam.hfov_deg + u[2] * rnd.hfov_deg,
                      float(np.clip(cam.artefacts.surface_hole_prob + u[3] * rnd.surface_hole_prob, 0, 1)),
                      cam.artefacts.noise_coeff * (1 + u[4] * rnd.noise_scale)]
        tilt, height, hfov, holes, noise = sample
        self.episode_camera = replace(cam, tilt_deg=tilt, mount_height_m=height, hfov_deg=hfov,
                                      artefacts=replace(cam.artefacts, surface_hole_prob=holes, noise_coeff=noise))
        self.camera = self._camera(self.episode_camera, (self.camera.width, self.camera.height))

    def _camera_sample(self) -> list[float]:
        c = self.episode_camera
        return [c.tilt_deg, c.mount_height_m, c.hfov_deg, c.artefacts.surface_hole_prob, c.artefacts.noise_coeff]

    def _build(self, spec: WorldSpec) -> None:
        """(Re)build the world, robot and camera in this env's client; a rebuild drops every old body."""
        if self.client is not None:
            p.resetSimulation(physicsClientId=self.client)
        self.world = World(spec, self.client)
        self.robot = FastRobot(self.world) if self.sim == "fast" else Robot(self.client, ignore_bodies=(self.world.floor,))
        self.episode_camera = self.camera_config
        scale = self.preprocess_config.scale if self.preprocess_config.resize else None
        self.camera = self._camera(self.camera_config, render_size(self.camera_config, scale))

    def _camera(self, config: CameraConfig, size: tuple[int, int]) -> DepthCamera | FastCamera:
        if self.sim == "fast":
            return FastCamera(config, self.world, size)
        return DepthCamera(config, self.client, size, self.world.special_surface_bodies)

    def _next_world(self, seed: int | None) -> None:
        """Procedural worlds: evaluation splits use world `seed` (identical episodes for every policy);
        the train split draws a new world from the env's RNG every `every_episodes` episodes (and at every seeded reset),
        one of `replay_worlds` with probability `replay_prob`."""
        if self.split is None:
            return
        if seed is not None:
            self.world_episodes = 0  # a seeded reset decides the world itself
        training = is_training(self.split)
        if not training and seed is not None:
            index = int(seed)
        elif training and self.world_episodes % self.generator.every_episodes != 0:
            self.world_episodes += 1
            return
        elif training and self.generator.replay_prob > 0 and self.np_random.random() < self.generator.replay_prob:
            index = int(self.generator.replay_worlds[self.np_random.integers(len(self.generator.replay_worlds))])
        else:
            index = int(self.np_random.integers(2**31))
        self.world_episodes = 1
        if index != self.world_index or self.world.spec.name != f"procedural-{self.split}-{index}":
            self.world_index = index
            self._build(generate(self.generator, self.split, index))

    # -- gymnasium API -------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        self.stopped = False
        self._next_world(seed)
        self._randomize_camera()
        self.world.place_obstacles(self.np_random)
        x, y, yaw = self.world.sample_spawn(self.np_random, SPAWN_CLEARANCE_M)
        if options and "pose" in options:
            x, y, yaw = options["pose"]
        self.robot.set_pose(Pose(float(x), float(y), float(yaw)))
        if self.pointgoal:  # drawn after the spawn, so a roam episode's stream is unchanged
            from_spawn = self.world.distance_from(x, y, RADIUS_M) if self.task.goal is None else None
            self.goal = choose_goal(self.task, self.world.goal_points(), from_spawn, self.np_random)
            self.world.set_goal_point(*self.goal, self.task.goal_radius_m)
            self.odometry = Odometry(self.task, self.robot.pose, np.random.default_rng(int(self.np_random.integers(2**63))))
            if self.trail:
                self.trail.reset()
                self.trail.update(self.odometry.pose.x, self.odometry.pose.y)
            if self.goal_map:
                (self.frame_mapper or self.goal_map).reset(self.odometry.pose.x, self.odometry.pose.y)
        self.steps, self.distance = 0, 0.0
        self.last_action = np.zeros(2, np.float32)
        self.turns.reset()
        self.pending = np.zeros(2, np.float32)
        self._reward_maps()
        if self.task.progress_reward > 0:
            self._to_goal = self._distance_to_goal(math.inf)
        if self.pointgoal:
            self.geodesic_m = self._distance_to_goal(math.inf)
            if self.task.goal is not None and not (self.world.is_free(*self.goal, RADIUS_M) and self.geodesic_m < math.inf):
                raise ConfigError(f"task.goal {list(self.goal)}: not floor the robot can reach in world "
                                  f"{self.world.spec.name} (from the spawn {[round(x, 2), round(y, 2)]})")
        single, _ = self._observe()
        return self._stack(single, fresh=True), self._info(None, None, {"motion": 0.0, "collision": 0.0})

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        if not np.all(np.isfinite(np.asarray(action, np.float64))):
            raise ValueError(f"action must be finite (v, w), got {list(np.asarray(action).ravel())}")
        if self.normalized_actions:
            a = np.clip(np.asarray(action, np.float64), -1.0, 1.0)
            action = (self.task.v_min + (a[0] + 1) / 2 * (self.task.v_max - self.task.v_min), a[1] * self.task.w_max)
        v = float(np.clip(action[0], -self.task.v_max, self.task.v_max))  # v < 0: reverse gear or last resort
        w = float(np.clip(action[1], -self.task.w_max, self.task.w_max))
        if self.task.action_latency_steps:
            (v, w), self.pending = self.pending.tolist(), np.array([v, w], np.float32)
        self.last_action = np.array([v, w], np.float32)
        self.turns.push(w)
        before = self.robot.pose
        hit = self.robot.drive(v, w, self.dt)
        if self.odometry is not None:
            self.odometry.update(before, self.robot.pose)
            if self.trail:
                self.trail.update(self.odometry.pose.x, self.odometry.pose.y)
        self.steps += 1
        self.distance += math.hypot(self.robot.pose.x - before.x, self.robot.pose.y - before.y)
        single, too_near = self._observe()
        obs = self._stack(single, fresh=False)
        collision, struck = None, None  # struck: the class and surface of what the robot hit
        if too_near:
            collision, struck = "depth", self._nearest()
        elif hit:
            collision, struck = "contact", self.world.struck(hit[0])
        terms = {"motion": 0.0 if collision else self.task.motion_reward * v / (abs(w) + 0.1),
                 "collision": self.task.collision_penalty if collision else 0.0}
        terminated = collision is not None
        truncated = not terminated and self.steps >= self.task.max_episode_steps
        if self.task.progress_reward > 0:
            before_m, self._to_goal = self._to_goal, self._distance_to_goal(self._to_goal)
            progress = before_m - self._to_goal if math.isfinite(before_m) and math.isfinite(self._to_goal) else 0.0
            terms["progress"] = self.task.progress_reward * progress
            truncated = truncated or (not terminated and self.world.in_goal(self.robot.pose.x, self.robot.pose.y))
        self.stopped = not terminated and self._estimate_arrived()
        at_goal = not terminated and self._goal_reached()
        if at_goal and (self.pointgoal or self.task.goal_reward > 0):  # pointgoal episodes end at the goal
            terms["goal"] = self.task.goal_reward
            terminated, truncated = True, False
        elif self.stopped:  # stopped on its pose estimate off the goal disk: the run is over, a miss
            terminated, truncated = True, False
        if self.task.clearance_penalty > 0 and not collision:
            terms["clearance"] = -self.task.clearance_penalty * max(0.0, 1.0 - self._gap_m() / self.task.clearance_m)
        if self.task.wall_follow_reward > 0 and not collision and (
                not self.task.wall_follow_towards_goal or self._facing_goal_way()):
            off = abs(self._map_value(self._wall_distance) - self.task.wall_follow_m) / (0.5 * self.task.wall_follow_m)
            terms["wall_follow"] = self.task.wall_follow_reward * v / self.task.v_max * max(0.0, 1.0 - off)
        if self.task.step_penalty > 0:
            terms["time"] = -self.task.step_penalty
        return obs, float(sum(terms.values())), terminated, truncated, self._info(collision, struck, terms)

    # -- internals ------------------------------------------------------------------------------------
    def privileged_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        n = self.observation.rays
        low, high = np.zeros(n, np.float32), np.ones(n, np.float32)
        if self.observation.last_action:
            low, high = np.concatenate([low, [0.0, -1.0]]), np.concatenate([high, [1.0, 1.0]])
        k = len(self.observation.heading_memory_s)
        low, high = np.concatenate([low, -np.ones(k)]), np.concatenate([high, np.ones(k)])
        if self.pointgoal:
            low, high = (np.concatenate([a, b]) for a, b in zip((low, high), goal_bounds(self.observation)))
        return low.astype(np.float32), high.astype(np.float32)

    def privileged_obs(self) -> np.ndarray:
        """The teacher's observation of the current state (stacked as the observation config says)."""
        if self.observation.kind == "ranges":
            return self._obs
        if self.privileged:
            return self._privileged
        if self.observation.history > 1:
            raise RuntimeError("a depth env with history keeps the teacher's stack only when built with privileged=True")
        return self._privileged_single()

    def _privileged_single(self, ranges: np.ndarray | None = None) -> np.ndarray:
        """One step's teacher observation: the encoded ranges, then the previous (v / v_max, w / w_max)."""
        if ranges is None:
            ranges = self.range_sensor.read(self.world.occupancy, self.robot.pose)
        if self.observation.range_encoding == "inverse_depth":
            # an edge ray's range at the rule's threshold is 0.28 m, the centre's 0.2 m: one scale for all rays
            obs = np.minimum(1.0, self.touch_depth_m / np.maximum(self.range_sensor.planar(ranges), 1e-3))
        else:
            obs = ranges / self.observation.max_range_m
        if self.observation.last_action:
            obs = np.concatenate([obs, scaled_command(self.last_action, self.task.v_max, self.task.w_max,
                                                        self.task.v_min)])
        if len(self.turns):
            obs = np.concatenate([obs, self.turns.features()])
        if self.pointgoal:
            obs = np.concatenate([obs, self.goal_features()])
        return obs.astype(np.float32)

    def goal_features(self) -> np.ndarray:
        """Pointgoal: the goal as the policy observes it, from the pose estimate (the drifting odometry, pointgoal.py,
        or that aligned on the goal map), then the trail's sectors if it has one (runtime/trail.py), then the goal
        map's sectors if asked (runtime/goalmap.py)."""
        goal = goal_features(self.goal_input, self.estimate, self.observation)
        pose = self.odometry.pose
        trail = [self.trail.features(pose.x, pose.y, pose.yaw)] if self.trail else []
        return np.concatenate([goal, *trail, self.map_sectors])

    def _observe(self) -> tuple[np.ndarray, bool]:
        if self.observation.kind == "ranges":
            ranges = self.range_sensor.read(self.world.occupancy, self.robot.pose)
            near = np.count_nonzero(self.range_sensor.planar(ranges) <= self.touch_depth_m)
            too_near = self.task.depth_rule and near > self.task.depth_rule_fraction * ranges.size
            if self.pointgoal:
                self._aim(ranges=ranges)
            return self._privileged_single(ranges), bool(too_near)
        clean, mask = self.camera.render(self.robot.pose)
        depth = apply_artefacts(clean, mask, self.camera.special, self.episode_camera, self.np_random)
        self.last_clean, self.last_depth = clean, depth
        stages = self.pipeline.stages(depth, self.np_random, train=self.train)
        obs = stages["output"][None]
        if self.pointgoal:
            self._aim(frame=obs[0], measured=measured_pixels(stages))
        too_near = False
        if self.task.depth_rule:
            too_near = np.count_nonzero(clean <= self.touch_depth_m) > self.task.depth_rule_fraction * clean.size
        return obs, bool(too_near)

    def _aim(self, ranges: np.ndarray | None = None, frame: np.ndarray | None = None,
             measured: np.ndarray | None = None) -> None:
        """Pointgoal: what the goal input points at this step: the goal, or with a goal map the subgoal on the map
        this step's view (a teacher's ranges, else the frame) has added to, all from the pose estimate: the odometry,
        or with goal_map_align the odometry aligned on the map (runtime/localize.py)."""
        pose = self.estimate = self.odometry.pose
        if not self.goal_map:
            self.goal_input = self.goal
            return
        if frame is not None:
            pose = self.estimate = Pose(*self.frame_mapper.update(frame, pose.x, pose.y, pose.yaw, measured))
        else:
            sensor = self.range_sensor
            self.goal_map.add_view(pose.x, pose.y, pose.yaw, sensor.mount_forward, sensor.angles,
                                   ranges.astype(np.float64), ranges < sensor.max_range)
        self.goal_input = self.goal_map.subgoal(self.goal, pose.x, pose.y)
        if self.observation.goal_map_sectors:
            self.map_sectors = self.goal_map.sectors(pose.x, pose.y, pose.yaw, self.observation.goal_map_sectors)

    def _stack(self, single: np.ndarray, fresh: bool) -> np.ndarray:
        """The policy's observation from this step's single one (history.py); also the teacher's, if kept."""
        self._obs = self._with_planes((self.history.reset if fresh else self.history.push)(single))
        if self.privileged:
            priv = self._privileged_single()
            self._privileged = (self.privileged_history.reset if fresh else self.privileged_history.push)(priv)
        return self._obs

    def _with_planes(self, stacked: np.ndarray) -> np.ndarray:
        """A depth stack with the previous command's planes, the heading memory's and (pointgoal) the goal's
        appended, as configured."""
        if self.observation.kind != "depth":
            return stacked
        if self.observation.action_planes:
            stacked = with_action_planes(stacked, self.last_action, self.task.v_max, self.task.w_max, self.task.v_min)
        if len(self.turns):
            stacked = with_planes(stacked, self.turns.features())
        return with_planes(stacked, self.goal_features()) if self.pointgoal else stacked

    @property
    def aligner(self):
        """The frames' aligner that corrects the odometry on the goal map (observation.goal_map_align), or None."""
        return self.frame_mapper.aligner if self.frame_mapper else None

    def remaining_m(self) -> float:
        """Pointgoal: the shortest path left from here to the goal disk (inf where the grown map has none)."""
        return self._distance_to_goal(math.inf)

    def _distance_to_goal(self, fallback: float) -> float:
        """Shortest-path metres to the goal from here (the previous value where the grown map has no path)."""
        grid, res = self._goal_distance
        r, c = int(self.robot.pose.y / res), int(self.robot.pose.x / res)
        inside = 0 <= r < grid.shape[0] and 0 <= c < grid.shape[1]
        d = float(grid[r, c]) if inside else math.inf
        return d if math.isfinite(d) else fallback

    def _facing_goal_way(self) -> bool:
        """True when the heading is within 90 deg of the steepest descent of the shortest-path distance to the goal
        (towards the lowest of the 8 neighbouring cells)."""
        grid, res = self._goal_distance
        r, c = int(self.robot.pose.y / res), int(self.robot.pose.x / res)
        best, step = math.inf, (0, 0)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                rr, cc = r + dr, c + dc
                if (dr or dc) and 0 <= rr < grid.shape[0] and 0 <= cc < grid.shape[1] and grid[rr, cc] < best:
                    best, step = float(grid[rr, cc]), (dr, dc)
        yaw = self.robot.pose.yaw
        return math.isfinite(best) and step[1] * math.cos(yaw) + step[0] * math.sin(yaw) > 0

    def _reward_maps(self) -> None:
        """The privileged terms' maps of this episode's obstacle layout (after it is placed or restored)."""
        if self.task.progress_reward > 0 or self.pointgoal:  # pointgoal: also SPL's shortest path from the spawn
            self._goal_distance = self.world.goal_distance(RADIUS_M)
        if self.task.clearance_penalty > 0:
            self._clearance = clearance_map(self.world.occupancy)
        if self.task.wall_follow_reward > 0:
            # walls only, not this layout's obstacles; less half a pixel: to the face of the nearest wall pixel
            self._wall_distance = clearance_map(self.world.static_map) - MAP_RES_M / 2

    def _map_value(self, grid: np.ndarray) -> float:
        """The value of a 2-D map (MAP_RES_M pixels) under the robot's centre, clamped to the map."""
        r, c = int(self.robot.pose.y / MAP_RES_M), int(self.robot.pose.x / MAP_RES_M)
        rows, cols = grid.shape
        return float(grid[min(max(r, 0), rows - 1), min(max(c, 0), cols - 1)])

    def _gap_m(self) -> float:
        """Metres from the robot's circumscribed circle to the nearest wall or obstacle on the map."""
        return self._map_value(self._clearance) - RADIUS_M

    def _nearest(self) -> tuple[str, str]:
        """The class and surface of the body nearest to the robot (within 0.5 m; a wall if none)."""
        if self.sim == "fast":
            return nearest_hit(self.world, self.robot.pose)
        best, nearest = math.inf, (WALL, "normal")
        for body in self.world.body_class:
            for pt in p.getClosestPoints(self.robot.body, body, 0.5, physicsClientId=self.client):
                if pt[8] < best:
                    best, nearest = pt[8], self.world.struck(body)
        return nearest

    def _goal_reached(self) -> bool:
        """The robot's centre in the goal disk (with task.stop_radius_m: and stopped there by its odometry)."""
        pose = self.robot.pose
        return self.world.in_goal(pose.x, pose.y) and (self.task.stop_radius_m is None or self.stopped)

    def _estimate_arrived(self) -> bool:
        """task.stop_radius_m: the pose estimate puts the goal within it (where the robot's node stops)."""
        if self.task.stop_radius_m is None or self.estimate is None:
            return False
        est = self.estimate
        return math.hypot(self.goal[0] - est.x, self.goal[1] - est.y) <= self.task.stop_radius_m

    def _info(self, collision: str | None, struck: tuple[str, str] | None, terms: dict[str, float]) -> dict[str, Any]:
        pose = self.robot.pose
        return {"pose": (pose.x, pose.y, pose.yaw), "distance_m": self.distance, "steps": self.steps,
                "goal_reached": self._goal_reached(), "stopped": self.stopped, "collision": collision,
                "goal": self.goal, "geodesic_m": self.geodesic_m,
                "hit_class": struck and struck[0], "hit_surface": struck and struck[1], "reward_terms": terms,
                "command": tuple(float(a) for a in self.last_action)}

    # -- exact resume ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """Everything that decides the future of this env, as plain Python values (weights_only-safe)."""
        pose = self.robot.pose
        rng = self.np_random.bit_generator.state
        return {"rng": _stringify(rng), "pose": [pose.x, pose.y, pose.yaw], "steps": self.steps,
                "distance": self.distance, "obstacles": [list(q) for q in self.world.poses],
                "last_action": [float(a) for a in self.last_action], "pending": [float(a) for a in self.pending],
                "world": [self.world_index, self.world_episodes], "camera": self._camera_sample(),
                "to_goal": getattr(self, "_to_goal", None), "history": self.history.get_state(),
                "privileged_history": self.privileged_history.get_state(),
                "turn_history": self.turns.get_state(),
                "pointgoal": None if not self.pointgoal else {"goal": list(self.goal), "geodesic_m": self.geodesic_m,
                                                             "odometry": _stringify(self.odometry.get_state()),
                                                             "trail": self.trail.get_state() if self.trail else None,
                                                             "goal_map": self.goal_map.get_state() if self.goal_map else None,
                                                             "aligner": self.aligner.get_state() if self.aligner else None,
                                                             "goal_input": [float(v) for v in self.goal_input],
                                                             "map_sectors": self.map_sectors.tolist()}}

    def set_state(self, state: dict[str, Any]) -> None:
        if self.split is not None:
            self.world_index, self.world_episodes = state["world"]
            self._build(generate(self.generator, self.split, self.world_index))
        self.np_random.bit_generator.state = _unstringify(state["rng"])
        self.world.set_poses(state["obstacles"])
        if state.get("pointgoal"):
            saved = state["pointgoal"]
            self.goal, self.geodesic_m = tuple(saved["goal"]), saved["geodesic_m"]
            self.world.set_goal_point(*self.goal, self.task.goal_radius_m)
            self.odometry = Odometry(self.task, Pose(*state["pose"]), np.random.default_rng())
            self.odometry.set_state(_unstringify(saved["odometry"]))
            if self.trail:
                self.trail.set_state(saved["trail"])
            self.estimate = self.odometry.pose
            if self.goal_map:
                self.goal_map.set_state(saved["goal_map"])
            if self.aligner:
                self.aligner.set_state(saved["aligner"])
                self.estimate = Pose(*on_map(self.aligner.offset, *astuple(self.estimate)))
            self.goal_input = tuple(saved.get("goal_input", self.goal))
            self.map_sectors = np.array(saved.get("map_sectors", []), np.float32)
        self.robot.set_pose(Pose(*state["pose"]))
        self.steps, self.distance = state["steps"], state["distance"]
        self.last_action = np.array(state.get("last_action", [0.0, 0.0]), np.float32)
        self.pending = np.array(state.get("pending", [0.0, 0.0]), np.float32)
        self.turns.set_state(state.get("turn_history", []))
        self._reward_maps()
        if self.task.progress_reward > 0:
            self._to_goal = state["to_goal"]
        if "camera" in state and state["camera"] != self._camera_sample():
            self._randomize_camera(state["camera"])
        if state.get("history"):
            self.history.set_state(state["history"])
            self._obs = self._with_planes(self.history.stacked())
        if self.privileged and state.get("privileged_history"):
            self.privileged_history.set_state(state["privileged_history"])
            self._privileged = self.privileged_history.stacked()

    def render(self) -> np.ndarray | None:
        """render_mode rgb_array: the world from above (north up, 5 cm a pixel): floor light, walls and obstacles
        dark, goal cells green, the robot a red disc with its heading drawn blue."""
        if self.render_mode != "rgb_array":
            return None
        import cv2

        occ = self.world.occupancy[::-1]  # map rows run south to north; an image's run north to south
        image = np.where(occ[..., None] > 0, np.uint8(60), np.uint8(225)).repeat(3, axis=2)
        goal = cv2.resize(self.world.goal_cells[::-1].astype(np.uint8), (occ.shape[1], occ.shape[0]),
                          interpolation=cv2.INTER_NEAREST).astype(bool)
        image[goal & (occ == 0)] = (150, 220, 150)
        pose = self.robot.pose
        centre = (int(pose.x / MAP_RES_M), int(occ.shape[0] - 1 - pose.y / MAP_RES_M))
        tip = (int(centre[0] + 0.25 / MAP_RES_M * math.cos(pose.yaw)), int(centre[1] - 0.25 / MAP_RES_M * math.sin(pose.yaw)))
        cv2.circle(image, centre, max(1, round(RADIUS_M / MAP_RES_M)), (220, 40, 40), -1)
        cv2.line(image, centre, tip, (40, 40, 220), 2)
        return image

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
