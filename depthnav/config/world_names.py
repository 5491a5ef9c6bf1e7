"""World names as configs give them: a hand-written world (worlds/NAME.yaml, or a path to a .yaml) or a
generated split (`procedural:train`, `procedural:validation`, `procedural:test`). Here, below the simulator,
so a config file's worlds are checked when it is read."""

from __future__ import annotations

from pathlib import Path

from ..data import data_dir
from ..errors import ConfigError, not_a_file

WORLDS_DIR = data_dir("worlds")
# the generator's stream id of each split: the roam splits, and the pointgoal splits (worldgen_goal.py) of their own
SPLITS = {"train": 0, "validation": 1, "test": 2, "goal-train": 3, "goal-validation": 4, "goal-test": 5}
PREFIX = "procedural:"


def split_of(world: str) -> str | None:
    """'procedural:test' -> 'test'; None for a hand-written world."""
    if not world.startswith(PREFIX):
        return None
    split = world[len(PREFIX):]
    if split not in SPLITS:
        raise ConfigError(f"no world named '{world}' (procedural splits: {', '.join(PREFIX + s for s in SPLITS)})")
    return split


def is_training(split: str | None) -> bool:
    """A training split (roam or pointgoal): a new world every few episodes, hard worlds mined there."""
    return split in ("train", "goal-train")


def is_held_out(world: str) -> bool:
    """The unseen world and the test splits: evaluated, never picked, gated or tuned on."""
    return world == "unseen" or split_of(world) in ("test", "goal-test")


def is_pointgoal_split(split: str | None) -> bool:
    return bool(split) and split.startswith("goal-")


def resolve_world(name_or_path: str | Path) -> Path:
    """A world by name (worlds/NAME.yaml) or by path."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml"):
        problem = not_a_file(path, "a world file")
        if problem:
            raise ConfigError(problem)
        return path
    candidate = WORLDS_DIR / f"{name_or_path}.yaml"
    if not candidate.is_file():
        known = ", ".join(sorted(q.stem for q in WORLDS_DIR.glob("*.yaml")))
        raise ConfigError(f"no world named '{name_or_path}' (known: {known})")
    return candidate


def check_world(world: str) -> None:
    """A clear ConfigError now for an unknown world name, file or split."""
    if split_of(world) is None:
        resolve_world(world)
