"""Shared fixtures: tiny worlds and curricula built in code."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

# A 3 x 2 m room: spawn cells west, goal cells east, nothing else.
ROOM = """
############
#SS......GG#
#SS......GG#
#SS......GG#
#SS......GG#
#SS......GG#
#SS......GG#
############
"""


def write_world(path: Path, grid: str = ROOM, obstacles: str = "[]", name: str = "room") -> Path:
    body = "\n".join("  " + r for r in grid.strip().splitlines())
    path.write_text(f"name: {name}\ncell_m: 0.25\ngrid: |\n{body}\nobstacles: {obstacles}\n")
    return path


TINY_CURRICULUM = """
seed: 3
ppo: {rollout_steps: 64, minibatch_size: 32, epochs: 2, workers: 2, envs_per_worker: 2, policy_lr: 3.0e-4}
task: {max_episode_steps: 10}
stages:
  - {name: first, world: maze, max_steps: 192}
  - {name: second, world: corridor, max_steps: 192, sim: fast}  # collected in the workers (VecEnv.rollout)
"""


@pytest.fixture
def tiny_curriculum(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(textwrap.dedent(TINY_CURRICULUM))
    return path
