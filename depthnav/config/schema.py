"""Run configuration: frozen dataclasses loaded strictly from one curriculum YAML file.

Defaults are the paper's (../shared/PAPER.md) unless a comment says why not.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal, Optional

from ..errors import ConfigError
from ..data import shipped
from .strictyaml import check, load_with_overrides
from .world_names import check_world

FAMILIES = ("loop", "route", "rooms", "hall")  # procedural world layouts (worldgen.py)
GOAL_FAMILIES = ("branches", "aisles", "rooms", "hall", "loop")  # pointgoal world layouts (worldgen_goal.py)
V_MAX = 0.22  # TurtleBot3 Burger limits (m/s, rad/s): the robot cannot go beyond these
W_MAX = 0.5


@dataclass(frozen=True)
class ArtefactConfig:
    """Simulated D455 sensor artefacts; each one switchable, all on by default."""

    range_holes: bool = True  # 0 = no data below min_range_m and beyond max_range_m
    edge_dropout: bool = True  # holes in a band along depth discontinuities
    edge_jump_m: float = 0.25  # a neighbour difference above this is a depth edge
    edge_band_px: int = 3  # band width at 640 px; at lower resolutions an edge pixel drops with prob band*scale
    surface_holes: bool = True  # holes on surfaces a world marks dark or reflective
    surface_hole_prob: float = 0.85
    noise: bool = True
    # sigma(d) = noise_coeff * d^2 (stereo error grows with the square of range): 1.6% at 4 m, D455 spec < 2%.
    noise_coeff: float = 0.004

    def __post_init__(self) -> None:
        check(self.edge_jump_m > 0, "edge_jump_m", f"must be > 0, got {self.edge_jump_m}")
        check(self.edge_band_px >= 0, "edge_band_px", f"must be >= 0, got {self.edge_band_px}")
        check(0 <= self.surface_hole_prob <= 1, "surface_hole_prob", f"must be in [0, 1], got {self.surface_hole_prob}")
        check(0 <= self.noise_coeff < 0.1, "noise_coeff", f"must be in [0, 0.1), got {self.noise_coeff}")


@dataclass(frozen=True)
class RandomizeConfig:
    """Per-episode sensor and mount randomization in training (eval uses the nominal sensor): each value is
    the half-width of a uniform draw around the camera's own setting; 0 (the default) keeps it fixed."""

    tilt_deg: float = 0.0  # e.g. 2: tilt in [tilt - 2, tilt + 2] deg
    mount_height_m: float = 0.0  # e.g. 0.01
    hfov_deg: float = 0.0  # e.g. 2
    surface_hole_prob: float = 0.0  # e.g. 0.1: the dark/reflective hole rate, clipped to [0, 1]
    noise_scale: float = 0.0  # e.g. 0.5: noise_coeff times a factor in [0.5, 1.5]

    def __post_init__(self) -> None:
        for name, top in (("tilt_deg", 10), ("mount_height_m", 0.05), ("hfov_deg", 10), ("surface_hole_prob", 1),
                          ("noise_scale", 1)):
            check(0 <= getattr(self, name) <= top, name, f"must be in [0, {top}], got {getattr(self, name)}")

    @property
    def active(self) -> bool:
        return any(getattr(self, name) > 0 for name in self.__dataclass_fields__)


@dataclass(frozen=True)
class CameraConfig:
    """Pinhole model of the RealSense D455 depth stream, mounted on top of the robot."""

    hfov_deg: float = 87.0
    width: int = 640  # native resolution
    height: int = 360
    render: Literal["direct", "native"] = "direct"  # direct: render at the pipeline's size (fast)
    # sample each rendered pixel at its centre, as a resized native frame and the robot's are, and as the safety
    # stop's and goal map's geometry (safety.row_tangents) assume; False: where TinyRenderer samples, half a row
    # lower and half a column left, which on the direct path puts the far floor's rows under 0.85 of the modelled
    # floor (a phantom obstacle ring 2.3-3.5 m out on the goal map). Every policy to date was trained with False
    pixel_centres: bool = False
    mount_height_m: float = 0.20  # just above the Burger's 0.192 m top plate
    mount_forward_m: float = 0.06  # near the front edge (the body is 0.138 m long)
    tilt_deg: float = 10.0  # pitched down: low bricks stay in view down to ~0.2 m (at 0 deg they vanish inside 0.375 m)
    min_range_m: float = 0.2  # nearer reads 0 (the real D455 needs ~0.4 m; 0.2 m keeps the paper's rule alive)
    max_range_m: float = 6.0  # D455 ideal range ends ~6 m
    gray_max_m: float = 7.3  # grayscale = round(255 * depth / 7.3): value 7 <=> ~0.2 m, the paper's collision rule
    near_clip_m: float = 0.02
    far_clip_m: float = 12.0
    artefacts: ArtefactConfig = field(default_factory=ArtefactConfig)
    randomize: RandomizeConfig = field(default_factory=RandomizeConfig)

    def __post_init__(self) -> None:
        check(0 < self.hfov_deg < 170, "hfov_deg", f"must be in (0, 170) degrees, got {self.hfov_deg}")
        check(self.width >= 8 and self.height >= 8, "width", f"image must be at least 8x8, got {self.width}x{self.height}")
        check(0 < self.mount_height_m < 2, "mount_height_m", f"must be in (0, 2) m, got {self.mount_height_m}")
        check(0 < self.min_range_m < self.max_range_m, "min_range_m", "must be > 0 and below max_range_m")
        check(self.max_range_m <= self.gray_max_m, "max_range_m", f"must be <= gray_max_m ({self.gray_max_m})")
        check(0 < self.near_clip_m < self.min_range_m, "near_clip_m", "must be > 0 and below min_range_m")
        check(self.far_clip_m > self.max_range_m, "far_clip_m", "must be beyond max_range_m")

    @property
    def vfov_deg(self) -> float:
        """Vertical FOV of the pinhole (PyBullet's projection takes this one): 56.2 deg for 87 deg at 16:9."""
        half = math.atan(math.tan(math.radians(self.hfov_deg) / 2) * self.height / self.width)
        return math.degrees(2 * half)


@dataclass(frozen=True)
class PreprocessConfig:
    """The paper's pipeline, in its order; every step can be switched off (Table 2 ablation)."""

    # the grayscale step (runtime/preprocess.py): linear is the paper's; log gives the near range more levels
    encoding: Literal["linear", "log"] = "linear"
    resize: bool = True
    scale: float = 0.1  # 640x360 -> 64x36 with cv2.INTER_AREA
    crop: bool = True
    keep_rows: int = 27  # keep the upper 27 of 36 rows: the lower rows see only the flat floor
    inpaint: bool = True
    inpaint_radius: float = 3.0
    noise: bool = True  # training only
    noise_std: float = 15.0  # on the 0-255 scale
    normalize: bool = True
    mean: float = 0.5
    std: float = 0.5

    def __post_init__(self) -> None:
        check(0 < self.scale <= 1, "scale", f"must be in (0, 1], got {self.scale}")
        check(self.keep_rows >= 4, "keep_rows", f"must be >= 4, got {self.keep_rows}")
        check(self.inpaint_radius > 0, "inpaint_radius", f"must be > 0, got {self.inpaint_radius}")
        check(self.noise_std >= 0, "noise_std", f"must be >= 0, got {self.noise_std}")
        check(self.std > 0, "std", f"must be > 0, got {self.std}")


@dataclass(frozen=True)
class OdometryConfig:
    """Pointgoal: how the robot's own pose estimate drifts from the truth, as wheel odometry does (envs/pointgoal.py).
    Each episode draws a wheel-scale error (distances read x (1 + N(0, scale_std))) and a turn-scale error (turns
    read x (1 + N(0, turn_scale_std))); the heading also takes a random walk of heading_walk_deg x sqrt(metres
    driven). All 0: perfect odometry. The defaults, on by default in training and evaluation, give a position error
    of about 1-2% of the distance driven (tests/test_pointgoal.py measures it)."""

    scale_std: float = 0.01
    turn_scale_std: float = 0.01
    heading_walk_deg: float = 0.5

    def __post_init__(self) -> None:
        check(0 <= self.scale_std <= 0.5, "scale_std", f"must be in [0, 0.5], got {self.scale_std}")
        check(0 <= self.turn_scale_std <= 0.5, "turn_scale_std", f"must be in [0, 0.5], got {self.turn_scale_std}")
        check(0 <= self.heading_walk_deg <= 20, "heading_walk_deg", f"must be in [0, 20] deg, got {self.heading_walk_deg}")


@dataclass(frozen=True)
class TaskConfig:
    """Reward, collision and episode limits."""

    # roam: the paper's task, drive on without a collision (reaching the goal region is a success). pointgoal:
    # every episode has a goal point, which the policy observes in its own frame from (drifting) odometry; success
    # is the robot's centre within goal_radius_m of it, and the episode ends there (envs/pointgoal.py)
    kind: Literal["roam", "pointgoal"] = "roam"
    goal_radius_m: float = 0.3
    # pointgoal: None: the episode ends when the robot's centre enters the goal disk (success). A radius: the robot
    # stops where its odometry puts the goal within stop_radius_m, as the ROS 2 node does on the robot, and the
    # episode ends there: a success if its centre truly is inside the goal disk, else `missed` (an evaluation
    # setting: how the robot ends a run it cannot see the truth of)
    stop_radius_m: Optional[float] = None
    goal: Optional[tuple[float, float]] = None  # pointgoal: this goal point (x, y in metres) in every episode
    # pointgoal: goals are drawn among the world's goal points whose shortest path from the spawn is this long
    # (any reachable one if none is)
    goal_geodesic_m: tuple[float, float] = (1.0, 100.0)
    odometry: OdometryConfig = field(default_factory=OdometryConfig)

    collision_penalty: float = -100.0
    motion_reward: float = 1.0  # scale of the paper's v / (|w| + 0.1) term (a teacher may drop it: 0)
    max_episode_steps: int = 15_000
    control_hz: float = 10.0
    v_max: float = V_MAX
    w_max: float = W_MAX
    # the policy's lowest speed: 0 drives forward only (the paper); below 0 a reverse gear down to that speed (m/s),
    # so a policy can back off an obstacle it stands before instead of turning in place into it (the camera looks
    # forward only: what it reverses into it saw on the way in)
    v_min: float = 0.0
    depth_rule: bool = True  # the paper's collision rule, on the artefact-free frame
    depth_rule_value: int = 7  # grayscale value counted as "touching"
    depth_rule_fraction: float = 0.05
    action_latency_steps: int = 0  # 1: each command takes effect one control step late (as over a busy link)
    # A privileged training signal for a teacher (0 = the paper's reward): reward per metre of progress along the
    # shortest path to the goal region, and a training episode ends (truncated, bootstrapped) at the goal.
    # The policy never sees the goal; this only breaks the roaming reward's indifference to turning back.
    progress_reward: float = 0.0
    # A privileged training signal for a teacher (0 = off): paid once on reaching the goal region, which then ends
    # the episode as terminal (not bootstrapped). Where the goal is a strip along a wall (a hall's east wall, 0.6 m
    # deep), progress alone does not pay for driving that close to a wall the policy cannot tell from the others.
    goal_reward: float = 0.0
    # A privileged shaping term for a teacher (0 = off): per step, -clearance_penalty x (1 - gap / clearance_m)
    # while the robot's circumscribed circle is within clearance_m of a wall or obstacle on the map (any
    # direction, seen or not), so keeping away is learned before the -100 of a collision.
    clearance_penalty: float = 0.0
    clearance_m: float = 0.25
    # A privileged shaping term for a teacher (0 = off): per step, wall_follow_reward x v / v_max x a tent that is 1
    # with the robot's centre wall_follow_m from the nearest wall (walls only: circling an obstacle is not paid)
    # and 0 at half or 1.5 times that. Driving along walls is the memoryless way to reach a goal on the boundary
    # (the hand rule), such as a hall's east strip 0.6 m deep that a policy keeping a metre from walls never enters.
    wall_follow_reward: float = 0.0
    wall_follow_m: float = 0.4
    # Pay wall following only while the robot faces down the shortest-path distance to the goal (within 90 deg of
    # its steepest descent; needs progress_reward). Unconditioned, the pay (1.0 at full speed) cancels most of the
    # progress term's cost of driving back (-1.1), and teacher-wall's timeouts are shuttles along a wall between
    # two U-turns.
    wall_follow_towards_goal: bool = False
    # A cost per control step (0 = off), so that waiting is not free: gated wall following made teacher-wall's
    # shuttles between U-turns into stops in front of the same obstacles, and standing still costs nothing.
    step_penalty: float = 0.0

    def __post_init__(self) -> None:
        check(self.motion_reward >= 0, "motion_reward", f"must be >= 0, got {self.motion_reward}")
        check(self.clearance_penalty >= 0, "clearance_penalty", f"must be >= 0, got {self.clearance_penalty}")
        check(self.clearance_m > 0, "clearance_m", f"must be > 0, got {self.clearance_m}")
        check(self.wall_follow_reward >= 0, "wall_follow_reward", f"must be >= 0, got {self.wall_follow_reward}")
        check(self.wall_follow_m > 0, "wall_follow_m", f"must be > 0, got {self.wall_follow_m}")
        check(not self.wall_follow_towards_goal or self.progress_reward > 0, "wall_follow_towards_goal",
              "needs progress_reward > 0 (the shortest-path distance it reads)")
        check(self.step_penalty >= 0, "step_penalty", f"must be >= 0, got {self.step_penalty}")
        check(0.05 <= self.goal_radius_m <= 2, "goal_radius_m", f"must be in [0.05, 2] m, got {self.goal_radius_m}")
        check(self.goal is None or self.kind == "pointgoal", "goal", "is a pointgoal setting (task.kind: pointgoal)")
        check(self.stop_radius_m is None or self.kind == "pointgoal", "stop_radius_m",
              "is a pointgoal setting (task.kind: pointgoal)")
        check(self.stop_radius_m is None or 0 < self.stop_radius_m <= 2, "stop_radius_m",
              f"must be in (0, 2] m or null, got {self.stop_radius_m}")
        lo, hi = self.goal_geodesic_m
        check(0 <= lo <= hi, "goal_geodesic_m", f"must be [lo, hi] metres with 0 <= lo <= hi, got {[lo, hi]}")
        check(self.progress_reward >= 0, "progress_reward", f"must be >= 0, got {self.progress_reward}")
        check(self.goal_reward >= 0, "goal_reward", f"must be >= 0, got {self.goal_reward}")
        check(self.action_latency_steps in (0, 1), "action_latency_steps", f"must be 0 or 1, got {self.action_latency_steps}")
        check(self.collision_penalty <= 0, "collision_penalty", f"must be <= 0, got {self.collision_penalty}")
        check(self.max_episode_steps >= 1, "max_episode_steps", f"must be >= 1, got {self.max_episode_steps}")
        check(0 < self.control_hz <= 100, "control_hz", f"must be in (0, 100], got {self.control_hz}")
        check(0 < self.v_max <= V_MAX, "v_max", f"must be in (0, {V_MAX}] m/s (the robot's range), got {self.v_max}")
        check(-self.v_max <= self.v_min <= 0, "v_min",
              f"must be in [-v_max, 0] m/s (0: no reverse gear), got {self.v_min}")
        check(0 < self.w_max <= W_MAX, "w_max", f"must be in (0, {W_MAX}] rad/s (the robot's range), got {self.w_max}")
        check(0 < self.depth_rule_fraction < 1, "depth_rule_fraction", "must be in (0, 1)")


@dataclass(frozen=True)
class ObservationConfig:
    """What the policy sees: the depth pipeline's image (the paper), or privileged 2-D ranges (a teacher)."""

    kind: Literal["depth", "ranges"] = "depth"
    rays: int = 33  # ranges: rays over fov_deg, from the camera mount
    fov_deg: float = 87.0  # the camera's horizontal field: the teacher sees only what the camera sees
    max_range_m: float = 4.0
    last_action: bool = True  # ranges: append the previous (v, w), scaled to [0, 1] x [-1, 1]
    # ranges: `distance` = range / max_range_m; `inverse_depth` = the depth rule's distance over each ray's
    # optical-axis depth (capped at 1): the rule's threshold is 1 on every ray and most of the scale is near
    range_encoding: Literal["distance", "inverse_depth"] = "distance"
    # for each T, the heading change over the last T seconds from the policy's own executed turn rates (sum of w dt,
    # over pi, clipped to [-1, 1]): a memory of where it was going, in a hall with nothing near; a teacher's values
    # after last_action, a depth student's constant planes after the command planes (the runtime sums its own)
    heading_memory_s: tuple[float, ...] = ()
    # temporal context (history.py): the observations of steps t, t-S, ..., t-(K-1)S stacked, newest first
    history: int = 1  # K
    history_stride: int = 1  # S, in control steps
    # depth: two constant planes after the frames holding the previous command (v / v_max, w / w_max), the
    # student's counterpart of the teacher's last_action (history.with_action_planes); the runtime keeps its own
    action_planes: bool = False
    # pointgoal (task.kind): the goal as (min(distance / goal_range_m, 1), cos, sin of its bearing) in the robot's
    # frame from odometry (Habitat's encoding): three more values of a teacher's vector, three constant planes of
    # a depth student's input after the command planes
    goal_range_m: float = 10.0
    # pointgoal memory (runtime/trail.py): per bearing sector, the odometry breadcrumbs within trail_radius_m
    # (one every trail_spacing_m of travel), after the goal's values; 0 sectors: none
    trail_sectors: int = 0
    trail_radius_m: float = 3.0
    trail_spacing_m: float = 0.25
    # pointgoal memory as a map (runtime/goalmap.py): the goal input becomes the point goal_map_lookahead_m down
    # the way to the goal on a map of what the camera has seen out to goal_map_reach_m (unseen floor counted
    # free), replanned every goal_map_replan_steps; 0: the goal itself
    goal_map_lookahead_m: float = 0.0
    goal_map_reach_m: float = 3.0
    goal_map_replan_steps: int = 10
    # and, after the goal's values (and the trail's), per bearing sector round the robot (sector 0 ahead, then
    # counter-clockwise) the nearest obstacle on that map within 1.5 m as 1 - distance / 1.5: what it has seen
    # beside and behind it, out of the camera's view; 0 sectors: none
    goal_map_sectors: int = 0
    # a depth env's map from the frames ignores mixed pixels (goalmap.mixed_pixels): depths strictly between both
    # neighbours' with a step over this fraction on each side, a resized pixel mixing an obstacle's edge with what
    # is behind it on the robot; in simulation it mostly drops the far floor's rows, which the direct render samples
    # half a row low (camera.pixel_centres) and which filled the frames' map with phantom obstacles; 0: off
    goal_map_mixed_step: float = 0.0
    # a depth env's map corrects the odometry: each frame's obstacles are aligned to what the map has seen
    # (runtime/localize.py), and the goal, the way and the stop are read from the corrected pose
    goal_map_align: bool = False

    def __post_init__(self) -> None:
        check(0 <= self.goal_map_lookahead_m <= 5, "goal_map_lookahead_m",
              f"must be in [0, 5] m (0: off), got {self.goal_map_lookahead_m}")
        check(0.5 <= self.goal_map_reach_m <= 6, "goal_map_reach_m", f"must be in [0.5, 6] m, got {self.goal_map_reach_m}")
        check(0 <= self.goal_map_sectors <= 16, "goal_map_sectors", f"must be in [0, 16], got {self.goal_map_sectors}")
        check(self.goal_map_sectors == 0 or self.goal_map_lookahead_m > 0, "goal_map_sectors",
              "reads the goal map: it needs goal_map_lookahead_m > 0")
        check(0 <= self.goal_map_mixed_step <= 1, "goal_map_mixed_step",
              f"must be in [0, 1] (a fraction; 0: off), got {self.goal_map_mixed_step}")
        check(not self.goal_map_align or self.goal_map_lookahead_m > 0, "goal_map_align",
              "aligns frames to the goal map: it needs goal_map_lookahead_m > 0")
        check(1 <= self.goal_map_replan_steps <= 50, "goal_map_replan_steps",
              f"must be in [1, 50] steps, got {self.goal_map_replan_steps}")
        check(1 <= self.goal_range_m <= 100, "goal_range_m", f"must be in [1, 100] m, got {self.goal_range_m}")
        check(0 <= self.trail_sectors <= 16, "trail_sectors", f"must be in [0, 16], got {self.trail_sectors}")
        check(0.5 <= self.trail_radius_m <= 10, "trail_radius_m", f"must be in [0.5, 10] m, got {self.trail_radius_m}")
        check(0.05 <= self.trail_spacing_m <= 1, "trail_spacing_m",
              f"must be in [0.05, 1] m, got {self.trail_spacing_m}")
        check(1 <= self.history <= 8, "history", f"must be in [1, 8] frames, got {self.history}")
        check(1 <= self.history_stride <= 20, "history_stride", f"must be in [1, 20] steps, got {self.history_stride}")
        check(self.rays >= 2, "rays", f"must be >= 2, got {self.rays}")
        check(0 < self.fov_deg <= 360, "fov_deg", f"must be in (0, 360] degrees, got {self.fov_deg}")
        check(0.5 <= self.max_range_m <= 12, "max_range_m", f"must be in [0.5, 12] m, got {self.max_range_m}")
        check(all(0 < t <= 60 for t in self.heading_memory_s), "heading_memory_s", "must be seconds in (0, 60]")
        check(not self.action_planes or self.kind == "depth", "action_planes",
              "is a depth input (the ranges teacher has last_action)")


@dataclass(frozen=True)
class SafetyConfig:
    """The safety stop between a depth policy and the motors, in evaluation and on the robot (runtime/safety.py):
    a turn in place while at least `pixels` obstacle pixels ahead read nearer than `stop_m`; with `horizon_s` > 0 a
    command whose arc over horizon_s meets obstacles seen in recent frames is straightened or turned away. Not used in
    training; in DAgger collection only where a distillation file asks (collect_behind_stop). stop_m 0: off."""

    stop_m: float = 0.0
    pixels: int = 3
    horizon_s: float = 0.0
    # the last resort: obstacle pixels anywhere in view nearer than near_m turn the robot away from them (0: off),
    # while the policy's command is slower than near_creep_m_s (faster passes it leaves alone)
    near_m: float = 0.0
    near_creep_m_s: float = 0.05

    def __post_init__(self) -> None:
        check(0 <= self.stop_m <= 2.0, "stop_m", f"must be in [0, 2] m (0: off), got {self.stop_m}")
        check(self.pixels >= 1, "pixels", f"must be >= 1, got {self.pixels}")
        check(0 <= self.horizon_s <= 5.0, "horizon_s", f"must be in [0, 5] s (0: off), got {self.horizon_s}")
        check(self.horizon_s == 0 or self.stop_m > 0, "horizon_s", "needs the stop itself (stop_m > 0)")
        check(self.near_m == 0 or 0 < self.near_m < self.stop_m, "near_m",
              f"must be in (0, stop_m) m (0: off), got {self.near_m}")
        check(0 < self.near_creep_m_s <= V_MAX, "near_creep_m_s",
              f"must be in (0, {V_MAX}] m/s, got {self.near_creep_m_s}")


@dataclass(frozen=True)
class PPOConfig:
    """PPO hyperparameters; defaults are the paper's Table 1."""

    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip: float = 0.2
    epochs: int = 10
    rollout_steps: int = 4096  # summed over all envs
    minibatch_size: int = 256
    policy_lr: float = 1e-5
    value_lr: float = 3e-3
    max_grad_norm: float = 0.4
    entropy_coef: float = 0.0
    adam_eps: float = 1e-5
    workers: int = 0  # worker processes; 0 = one per CPU core (resolved and saved when a run starts)
    envs_per_worker: int = 4  # more envs per step batch the policy's inference (a batch of 8 costs what 2 do)
    # the update's threads: 2 runs the critic's half beside the actor's, one torch thread each (ppo.py); 1 and 2
    # give the same weights to the bit
    threads: int = 2
    # `privileged`: an asymmetric critic (Pinto et al. 2017) on the teacher's observation (the map ranges that
    # `observation`'s ray keys describe) while the actor sees depth; only the actor is exported
    critic: Literal["same", "privileged"] = "same"
    critic_warmup_updates: int = 0  # the run's first N updates fit the critic alone (a fine-tuned actor waits)

    def __post_init__(self) -> None:
        check(0 < self.gamma <= 1, "gamma", f"must be in (0, 1], got {self.gamma}")
        check(0 <= self.gae_lambda <= 1, "gae_lambda", f"must be in [0, 1], got {self.gae_lambda}")
        check(0 < self.clip < 1, "clip", f"must be in (0, 1), got {self.clip}")
        check(self.epochs >= 1, "epochs", f"must be >= 1, got {self.epochs}")
        check(self.rollout_steps >= 2, "rollout_steps", f"must be >= 2, got {self.rollout_steps}")
        check(1 <= self.minibatch_size <= self.rollout_steps, "minibatch_size", "must be in [1, rollout_steps]")
        check(self.policy_lr > 0, "policy_lr", f"must be > 0, got {self.policy_lr}")
        check(self.value_lr > 0, "value_lr", f"must be > 0, got {self.value_lr}")
        check(self.max_grad_norm > 0, "max_grad_norm", f"must be > 0, got {self.max_grad_norm}")
        check(self.entropy_coef >= 0, "entropy_coef", f"must be >= 0, got {self.entropy_coef}")
        check(self.workers >= 0, "workers", f"must be >= 0, got {self.workers}")
        check(self.envs_per_worker >= 1, "envs_per_worker", f"must be >= 1, got {self.envs_per_worker}")
        check(self.threads >= 1, "threads", f"must be >= 1, got {self.threads}")
        check(self.critic_warmup_updates >= 0, "critic_warmup_updates", f"must be >= 0, got {self.critic_warmup_updates}")


@dataclass(frozen=True)
class NetworkConfig:
    """The paper's 2-conv CNN; kernel sizes and channels are ours (see policy.py)."""

    conv1_channels: int = 8
    conv1_kernel: int = 5
    conv1_stride: int = 2
    conv2_channels: int = 16
    conv2_kernel: int = 3
    fc1: int = 512
    fc2: int = 256
    init_std: float = 0.6  # initial std of the pre-squash Gaussians

    def __post_init__(self) -> None:
        for name in ("conv1_channels", "conv1_kernel", "conv1_stride", "conv2_channels", "conv2_kernel", "fc1", "fc2"):
            check(getattr(self, name) >= 1, name, f"must be >= 1, got {getattr(self, name)}")
        check(self.init_std > 0, "init_std", f"must be > 0, got {self.init_std}")


@dataclass(frozen=True)
class TargetConfig:
    """Stop a stage early once the rolling metric over `window` episodes reaches threshold.

    ``validation_success``: every `every_updates` updates the policy drives `episodes` deterministic
    episodes of `world` (the validation split, never a test world); the stage ends when the success
    rate reaches threshold, and the best such policy is kept as best_validation.pt.
    """

    metric: Literal["collision_free_rate", "mean_return", "validation_success"]
    threshold: float
    window: int = 100
    world: str = "procedural:validation"
    episodes: int = 20
    every_updates: int = 10
    time_limit_s: float = 120.0

    def __post_init__(self) -> None:
        check(self.window >= 1, "window", f"must be >= 1, got {self.window}")
        check(self.episodes >= 1 and self.every_updates >= 1, "episodes", "episodes and every_updates must be >= 1")
        check(not self.world.startswith("procedural:") or self.world in ("procedural:validation", "procedural:goal-validation"),
              "world", f"a stage may be gated on a validation split only (procedural:validation or "
                       f"procedural:goal-validation), got '{self.world}'")


@dataclass(frozen=True)
class GeneratorConfig:
    """Parameters of the procedural world generator (worldgen.py), a curriculum stage's `generator:` key."""

    families: tuple[str, ...] = FAMILIES
    goal_families: tuple[str, ...] = GOAL_FAMILIES  # the procedural:goal-* splits'
    width_m: tuple[float, float] = (0.8, 2.4)
    narrow_prob: float = 0.3
    narrow_width_m: tuple[float, float] = (0.6, 0.8)
    jog_prob: float = 0.3  # route legs of >= 3.5 m: the chance of a jog (an S-bend) halfway along
    size_m: tuple[float, float] = (6.0, 13.0)  # extent of the layout, each side
    obstacles_per_10m2: float = 1.2
    dark_wall_rate: float = 0.08  # share of wall face cells in dark runs
    reflective_wall_rate: float = 0.06
    dark_obstacle_rate: float = 0.1
    reflective_obstacle_rate: float = 0.05
    every_episodes: int = 1  # train split: a new world every K episodes
    # Train split: with probability replay_prob a new world is one of these indices instead of a fresh draw (hard
    # training worlds mined from an eval on procedural:train, whose per-episode `world` names them). 0: off, and
    # the env's RNG stream is then untouched.
    replay_worlds: tuple[int, ...] = ()
    replay_prob: float = 0.0

    def __post_init__(self) -> None:
        check(len(self.families) >= 1, "families", f"needs at least one of {', '.join(FAMILIES)}")
        bad = [f for f in self.families if f not in FAMILIES]
        check(not bad, "families", f"unknown {bad} (known: {', '.join(FAMILIES)})")
        bad = [f for f in self.goal_families if f not in GOAL_FAMILIES]
        check(len(self.goal_families) >= 1 and not bad, "goal_families",
              f"needs one or more of {', '.join(GOAL_FAMILIES)}, got {list(self.goal_families)}")
        for name, lo_min, hi_max in (("width_m", 0.6, 4.0), ("narrow_width_m", 0.6, 1.2), ("size_m", 4.0, 30.0)):
            lo, hi = getattr(self, name)
            check(lo_min <= lo <= hi <= hi_max, name, f"must be [lo, hi] with {lo_min} <= lo <= hi <= {hi_max}, got {[lo, hi]}")
        check(self.width_m[0] >= self.narrow_width_m[0], "width_m", "must start at or above narrow_width_m")
        check(0 <= self.obstacles_per_10m2 <= 6, "obstacles_per_10m2", f"must be in [0, 6], got {self.obstacles_per_10m2}")
        for name in ("narrow_prob", "jog_prob", "dark_wall_rate", "reflective_wall_rate", "dark_obstacle_rate",
                     "reflective_obstacle_rate"):
            check(0 <= getattr(self, name) <= 1, name, f"must be in [0, 1], got {getattr(self, name)}")
        check(self.dark_obstacle_rate + self.reflective_obstacle_rate <= 1, "dark_obstacle_rate",
              "dark_obstacle_rate + reflective_obstacle_rate must be <= 1")
        check(self.every_episodes >= 1, "every_episodes", f"must be >= 1, got {self.every_episodes}")
        check(0 <= self.replay_prob <= 1, "replay_prob", f"must be in [0, 1], got {self.replay_prob}")
        check(self.replay_prob == 0 or len(self.replay_worlds) > 0, "replay_worlds",
              "must list at least one train-world index when replay_prob > 0")
        check(all(0 <= i < 2**31 for i in self.replay_worlds), "replay_worlds", "indices must be in [0, 2^31)")


@dataclass(frozen=True)
class StageConfig:
    """One curriculum stage: a world and its stop criteria (whichever comes first)."""

    name: str
    world: str
    max_episodes: Optional[int] = None
    max_steps: Optional[int] = None
    target: Optional[TargetConfig] = None
    max_episode_steps: Optional[int] = None  # overrides task.max_episode_steps in this stage
    generator: Optional[GeneratorConfig] = None  # world procedural:<split>: the generator's parameters (default if unset)
    sim: Literal["pybullet", "fast"] = "pybullet"  # the simulation backend (fastsim.py: ray casting, validated against PyBullet)

    def __post_init__(self) -> None:
        check(self.max_episodes is not None or self.max_steps is not None, "max_steps",
              "a stage needs max_episodes or max_steps")
        check(self.max_episodes is None or self.max_episodes >= 1, "max_episodes", "must be >= 1")
        check(self.max_steps is None or self.max_steps >= 1, "max_steps", "must be >= 1")


@dataclass(frozen=True)
class RunConfig:
    """Everything one training run needs."""

    stages: tuple[StageConfig, ...]
    seed: int = 0
    ppo: PPOConfig = field(default_factory=PPOConfig)
    network: NetworkConfig = field(default_factory=NetworkConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    preprocess: PreprocessConfig = field(default_factory=PreprocessConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    safety: SafetyConfig = field(default_factory=SafetyConfig)

    def __post_init__(self) -> None:
        check(len(self.stages) >= 1, "stages", "needs at least one stage")
        check(self.observation.trail_sectors == 0 or self.task.kind == "pointgoal", "observation.trail_sectors",
              "is pointgoal memory (from odometry): it needs task.kind pointgoal")
        check(self.observation.goal_map_lookahead_m == 0 or self.task.kind == "pointgoal",
              "observation.goal_map_lookahead_m", "plans the way to a goal: it needs task.kind pointgoal")
        check(self.safety.stop_m == 0 or self.observation.kind == "depth", "safety.stop_m",
              "reads the depth frame: a ranges teacher has none (0: off)")
        rows = round(self.camera.height * (self.preprocess.scale if self.preprocess.resize else 1))
        check(not self.preprocess.crop or self.preprocess.keep_rows < rows, "preprocess.keep_rows",
              f"must be < {rows} (the resized image height), got {self.preprocess.keep_rows}")
        check(self.ppo.critic == "same" or self.observation.kind == "depth", "ppo.critic",
              "privileged needs observation.kind depth (a ranges policy's critic sees the ranges already)")


def load_run_config(path: Path, overrides: list[str] | None = None, seed: int | None = None) -> RunConfig:
    """Load a curriculum file, apply --set KEY=VALUE overrides and check every world exists."""
    path = shipped(path, "curricula")
    config = load_with_overrides(RunConfig, path, overrides or [])
    if seed is not None:
        config = replace(config, seed=seed)
    for i, stage in enumerate(config.stages):
        try:
            check_world(stage.world)
        except ConfigError as exc:
            raise ConfigError(f"{path}: stages[{i}].world: {exc}") from None
    return config
