"""hard-worlds: the training worlds a policy failed in, read from `depthnav eval --world procedural:train --json`
reports, for a curriculum's `generator.replay_worlds`. With the teacher's report on the same episodes, only the
worlds where the teacher succeeded are kept: there its labels can mend the student; where it failed too they cannot.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import ConfigError, not_a_file


def _train_index(name: object) -> int | None:
    """The index of a train-split world's name (procedural-train-<index>), else None."""
    prefix, _, index = str(name).rpartition("-")
    return int(index) if prefix == "procedural-train" and index.isdigit() else None


def read_train_report(path: Path) -> list[dict[str, Any]]:
    """The per-episode results of an eval report on the train split (ConfigError naming the file otherwise)."""
    problem = not_a_file(path, "a `depthnav eval --json` report")
    if problem:
        raise ConfigError(problem)
    try:
        report = json.loads(Path(path).read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: not a JSON eval report ({exc.__class__.__name__})") from None
    if not isinstance(report, dict) or report.get("world") != "procedural:train":
        raise ConfigError(f"{path}: world must be procedural:train (hard worlds are mined on training worlds only)")
    episodes = report.get("per_episode")
    if not isinstance(episodes, list) or not all(isinstance(e, dict) and {"world", "outcome", "spawn"} <= e.keys()
                                                 and _train_index(e["world"]) is not None for e in episodes):
        raise ConfigError(f"{path}: per_episode must list episodes with world (procedural-train-<index>), outcome and spawn "
                          "(an eval report of this version)")
    return episodes


def hard_worlds(report: Path, teacher_report: Path | None = None) -> list[int]:
    """Sorted train-split indices of the worlds `report`'s policy failed in (and the teacher's did not)."""
    episodes = read_train_report(report)
    teacher = read_train_report(teacher_report) if teacher_report is not None else None
    if teacher is not None and [(e["world"], e["spawn"]) for e in teacher] != [(e["world"], e["spawn"]) for e in episodes]:
        raise ConfigError(f"{teacher_report}: not the same episodes as {report} (use the same --episodes and --seed)")
    failed = {_train_index(e["world"]) for i, e in enumerate(episodes)
              if e["outcome"] != "success" and (teacher is None or teacher[i]["outcome"] == "success")}
    return sorted(failed)
