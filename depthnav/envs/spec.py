"""One env description for every caller: trainer workers, evaluation workers, distillation and export.

An EnvSpec is plain, picklable data (it crosses process boundaries); `make()` builds the env it
describes. Workers never need torch, so the env is imported only there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..config.schema import CameraConfig, GeneratorConfig, ObservationConfig, PreprocessConfig, TaskConfig


@dataclass(frozen=True)
class EnvSpec:
    world: str
    camera: CameraConfig = field(default_factory=CameraConfig)
    preprocess: PreprocessConfig = field(default_factory=PreprocessConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    train: bool = True  # training-only randomness: pipeline noise, sensor randomization
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    generator: GeneratorConfig | None = None
    sim: str = "pybullet"  # pybullet (the reference) | fast (sim/fastsim.py)
    privileged: bool = False  # a depth env also keeps the teacher's observation (distillation)

    def make(self):
        """The env this spec describes."""
        from .env import DepthNavEnv

        return DepthNavEnv(self.world, self.camera, self.preprocess, self.task, self.train, self.observation,
                           self.generator, privileged=self.privileged, sim=self.sim)
