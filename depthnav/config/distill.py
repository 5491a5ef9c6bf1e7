"""The distillation file (`depthnav distill STUDENT.yaml`): which teacher, how many DAgger rounds of how many
frames, the student's sensor, pipeline and safety stop. Read strictly, as curricula are."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Literal, Optional

from ..data import shipped
from ..errors import ConfigError
from .schema import (CameraConfig, GeneratorConfig, NetworkConfig, ObservationConfig, PreprocessConfig, RunConfig,
                     SafetyConfig, StageConfig, TaskConfig)
from .strictyaml import check, load_with_overrides
from .world_names import check_world

EXPERT = "expert"  # the map planner's cost-to-go field (GoalFieldExpert): ground truth map, pose and goal


@dataclass(frozen=True)
class DistillConfig:
    teacher: str  # a checkpoint trained with observation.kind: ranges, or `expert` (EXPERT below)
    # more ranges teachers of the same observation (other seeds of the teacher's recipe): the label is then the
    # component-wise median of all the teachers' actions (distill.py's _PolicyTeacher)
    co_teachers: tuple[str, ...] = ()
    expert_behind_m: float = 0.0  # teacher expert: the floor behind the robot it avoids (GoalFieldExpert.behind_m)
    worlds: tuple[str, ...] = ("maze", "corridor", "procedural:train")  # each worker cycles these per episode
    rounds: int = 6
    frames_per_round: int = 40_000
    beta: tuple[float, ...] = (1.0, 0.5, 0.25, 0.12, 0.06, 0.0)  # teacher share per round (last value repeats)
    epochs: int = 3  # passes over the aggregate per round
    lr: float = 1e-3
    batch_size: int = 256
    student_std: float = 0.3  # target std of the pre-squash Gaussians (for PPO fine-tuning)
    episode_steps: int = 1000  # cap of a collection episode
    # DART (Laskey et al. 2017): Gaussian noise on the executed turn rate while collecting (std as a fraction of
    # w_max, a new draw every turn_noise_hold steps), so the rounds also visit the states a drift leads to; the
    # labels stay the teacher's action on each visited state. 0: off (the rng stream is then untouched).
    turn_noise: float = 0.0
    turn_noise_hold: int = 5
    # the student also sees its previous command (observation.action_planes), as the teacher sees last_action
    action_planes: bool = False
    # the share of training frames whose command planes are zeroed in the fit (past-motion dropout, ChauffeurNet,
    # Bansal et al. 2018): those must be read from the frame alone, against copying the previous command
    action_dropout: float = 0.0
    # keyframe weighting (Wen et al., ICML 2021, against copycat students): a frame's squared error weighs
    # 1 + keyframe_weight x |label - previous command|^2 (both scaled as the planes are), so the rare frames where
    # the teacher departs from what was just done (a stop and turn before a brick) are not drowned by the many where
    # repeating the last command is right. Needs action_planes (the previous command is read from them); planes 0, 0
    # (an episode's first frame, or a standstill) weigh 1. The round's logged loss is then the weighted one. 0: off.
    keyframe_weight: float = 0.0
    # what departs: `command` (the speed and the turn) or `slowdown` (only a drop of the speed below the previous
    # one, the teacher's stop before an obstacle; its turn onsets keep weight 1 and the commitment the planes give)
    keyframe_on: Literal["command", "slowdown"] = "command"
    validation_world: str = "procedural:validation"
    validation_episodes: int = 30
    validation_time_s: float = 180.0
    workers: int = 2
    threads: int = 2
    sim: Literal["pybullet", "fast"] = "pybullet"  # backend of collection and validation (fastsim.py)
    seed: int = 0
    network: NetworkConfig = field(default_factory=NetworkConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    preprocess: PreprocessConfig = field(default_factory=PreprocessConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    generator: Optional[GeneratorConfig] = None
    # the student's safety stop in its validation checks, its eval and export (runtime/safety.py)
    safety: SafetyConfig = field(default_factory=SafetyConfig)
    # the student's own steps in collection go through that stop too, so the rounds visit the states the student
    # meets where it is deployed (behind the stop, e.g. its turns in place beside walls); labels stay the teacher's
    collect_behind_stop: bool = False
    # the student, its stop and its goal map drive collection on the frames evaluation gives them, without the
    # pipeline's training noise (preprocess.noise), which goes onto the frames stored for the fit instead: the rounds
    # then visit the states the deployed student meets (on noisy frames its stop fires on noise, its map fills with it)
    drive_clean: bool = False
    # the student's goal map from its frames ignores mixed pixels (observation.goal_map_mixed_step; the teacher's
    # map is from its range rays): in collection, where the teacher's labels read that map too, and on the robot
    goal_map_mixed_step: float = 0.0
    # the student's pose aligned on its goal map (observation.goal_map_align) in collection: its goal input and map
    # then drift as they do deployed, and the teacher's labels read the same pose
    goal_map_align: bool = False

    def __post_init__(self) -> None:
        check(self.rounds >= 1, "rounds", f"must be >= 1, got {self.rounds}")
        check(self.frames_per_round >= 100, "frames_per_round", f"must be >= 100, got {self.frames_per_round}")
        check(len(self.beta) >= 1 and all(0 <= b <= 1 for b in self.beta), "beta", "must be a list of values in [0, 1]")
        check(len(self.worlds) >= 1, "worlds", "needs at least one world")
        check(self.turn_noise >= 0, "turn_noise", f"must be >= 0 (a fraction of w_max), got {self.turn_noise}")
        for name in ("epochs", "batch_size", "workers", "threads", "episode_steps", "validation_episodes",
                     "turn_noise_hold"):
            check(getattr(self, name) >= 1, name, f"must be >= 1, got {getattr(self, name)}")
        check(self.lr > 0 and self.student_std > 0, "lr", "lr and student_std must be > 0")
        check(not self.co_teachers or self.teacher != EXPERT, "co_teachers", "needs a policy teacher, not the expert")
        check(self.expert_behind_m >= 0, "expert_behind_m", f"must be >= 0 m, got {self.expert_behind_m}")
        check(0 <= self.action_dropout < 1, "action_dropout", f"must be in [0, 1), got {self.action_dropout}")
        check(self.action_dropout == 0 or self.action_planes, "action_dropout", "needs action_planes: true")
        check(self.keyframe_weight >= 0, "keyframe_weight", f"must be >= 0, got {self.keyframe_weight}")
        check(self.keyframe_weight == 0 or self.action_planes, "keyframe_weight", "needs action_planes: true")
        check(not self.collect_behind_stop or self.safety.stop_m > 0, "collect_behind_stop",
              "needs the student's stop (safety.stop_m > 0)")
        check(not self.goal_map_align or self.task.kind == "pointgoal", "goal_map_align",
              "aligns the pose on the goal map: it needs task.kind pointgoal")
        # the student's run config cross-checks camera, preprocess and task (a crop as tall as the image), so such a
        # file is refused when it is read, not after the teacher loads (with a stand-in goal map where the pose is
        # aligned on one: the teacher's own is checked when it loads)
        self.student_run_config(ObservationConfig(goal_map_lookahead_m=1.0 if self.goal_map_align else 0.0))

    def student_keys(self) -> dict:
        """The observation keys the student sets itself; the rest it shares with its teacher (STUDENT_SHARES in its
        checkpoint; all of the teacher's in the collection env, which also computes the teacher's observation)."""
        return {"kind": "depth", "action_planes": self.action_planes, "goal_map_mixed_step": self.goal_map_mixed_step,
                "goal_map_align": self.goal_map_align}

    def student_run_config(self, teacher_obs: ObservationConfig) -> RunConfig:
        """The RunConfig stored in the student's checkpoint: depth observation with the teacher's temporal
        context (history frames and stride: it imitates from the same span of time), its heading memory, and a
        pointgoal teacher's goal encoding and memory (trail, goal map: the student computes its own, as the collection
        env gave them), the paper's network."""
        stage = StageConfig(name="distill", world=self.worlds[0], max_steps=self.rounds * self.frames_per_round,
                            generator=self.generator)
        shared = {k: getattr(teacher_obs, k) for k in STUDENT_SHARES}
        observation = ObservationConfig(**self.student_keys(), **shared)
        return RunConfig(stages=(stage,), seed=self.seed, network=self.network, camera=self.camera, observation=observation,
                         preprocess=self.preprocess, task=replace(self.task, max_episode_steps=self.episode_steps),
                         safety=self.safety)


STUDENT_SHARES = ("history", "history_stride", "heading_memory_s", "goal_range_m", "trail_sectors", "trail_radius_m",
                  "trail_spacing_m", "goal_map_lookahead_m", "goal_map_reach_m", "goal_map_replan_steps", "goal_map_sectors")


def load_distill_config(path: Path, overrides: list[str] | None = None, seed: int | None = None) -> DistillConfig:
    """A distillation file, strictly, with --set KEY=VALUE overrides (as a sweep row gives) and the seed."""
    path = shipped(path, "curricula")
    config = load_with_overrides(DistillConfig, path, overrides or [])
    if seed is not None:
        config = replace(config, seed=seed)
    if config.teacher != EXPERT:
        config = replace(config, teacher=str(shipped(Path(config.teacher), "checkpoints")),
                         co_teachers=tuple(str(shipped(Path(f), "checkpoints")) for f in config.co_teachers))
    for i, world in enumerate(config.worlds):
        try:
            check_world(world)
        except ConfigError as exc:
            raise ConfigError(f"{path}: worlds[{i}]: {exc}") from None
    return config
