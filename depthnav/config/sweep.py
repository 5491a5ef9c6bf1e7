"""The sweep file (`depthnav sweep SWEEP.yaml`): the base curriculum or distillation file, rows of --set
overrides, seeds, one budget for every trial, the evaluation and CPUs per trial. Read strictly; every row's
overrides are checked against the base file before a trial runs."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, Optional

from ..errors import ConfigError
from .distill import load_distill_config
from .schema import load_run_config
from .strictyaml import build, check, load_yaml
from .world_names import check_world


@dataclass(frozen=True)
class RowConfig:
    name: str
    set: tuple[str, ...] = ()  # --set overrides of the base curriculum

    def __post_init__(self) -> None:
        check(bool(self.name) and all(ch.isalnum() or ch in "-_." for ch in self.name), "name",
              f"must be a folder-safe name (letters, digits, - _ .), got '{self.name}'")
        for item in self.set:
            check("=" in item, "set", f"each override is KEY.PATH=VALUE, got '{item}'")


@dataclass(frozen=True)
class SweepEvalConfig:
    worlds: tuple[str, ...] = ("unseen",)
    episodes: int = 50
    time_limit_s: float = 180.0
    checkpoint: str = "best"  # best | latest | best_validation: which of the run's checkpoints is evaluated

    def __post_init__(self) -> None:
        check(len(self.worlds) >= 1, "worlds", "needs at least one world")
        check(self.episodes >= 1, "episodes", f"must be >= 1, got {self.episodes}")
        check(self.time_limit_s > 0, "time_limit_s", f"must be > 0, got {self.time_limit_s}")
        check(self.checkpoint in ("best", "latest", "best_validation"), "checkpoint",
              f"must be best, latest or best_validation, got '{self.checkpoint}'")


@dataclass(frozen=True)
class SweepConfig:
    curriculum: str
    rows: tuple[RowConfig, ...]
    seeds: tuple[int, ...] = (0, 1, 2)
    max_steps: Optional[int] = None  # per trial: one fixed budget for every row
    eval: SweepEvalConfig = field(default_factory=SweepEvalConfig)
    cpus_per_trial: float = 1.0  # Ray resources of one trial; its trainer gets max(1, int(cpus)) workers
    # train: each trial is `depthnav train CURRICULUM`; distill: `depthnav distill FILE` (a DAgger student of the
    # file's teacher; rows override the distillation file; its student.pt, the best round on validation, is evaluated)
    kind: Literal["train", "distill"] = "train"

    def __post_init__(self) -> None:
        check(len(self.rows) >= 1, "rows", "needs at least one row")
        names = [r.name for r in self.rows]
        check(len(set(names)) == len(names), "rows", f"row names must be distinct, got {names}")
        check(len(self.seeds) >= 1 and len(set(self.seeds)) == len(self.seeds), "seeds", "needs distinct seeds")
        check(self.max_steps is None or self.max_steps >= 1, "max_steps", f"must be >= 1, got {self.max_steps}")
        check(self.cpus_per_trial > 0, "cpus_per_trial", f"must be > 0, got {self.cpus_per_trial}")
        check(self.kind == "train" or self.max_steps is None, "max_steps",
              "is a train budget; a distill trial's budget is its file's rounds and frames_per_round")


def load_sweep(path: Path) -> SweepConfig:
    """The sweep file, strictly: unknown keys, wrong types, bad overrides or worlds are one ConfigError."""
    config = build(SweepConfig, load_yaml(path), path)
    base = Path(config.curriculum)
    if not base.is_absolute() and not base.exists():
        base = path.parent / base  # relative to the sweep file
    config = SweepConfig(**{**config.__dict__, "curriculum": str(base.resolve())})  # Ray workers start elsewhere
    for i, row in enumerate(config.rows):
        try:
            load_trial_config(config, base, list(row.set), config.seeds[0])
        except ConfigError as exc:
            raise ConfigError(f"{path}: rows[{i}] ({row.name}): {exc}") from None
    for i, world in enumerate(config.eval.worlds):
        try:
            check_world(world)
        except ConfigError as exc:
            raise ConfigError(f"{path}: eval.worlds[{i}]: {exc}") from None
    return config


def load_trial_config(config: SweepConfig, base: Path, overrides: list[str], seed: int):
    """A trial's RunConfig (kind train) or DistillConfig (kind distill)."""
    return (load_distill_config if config.kind == "distill" else load_run_config)(base, overrides, seed)
