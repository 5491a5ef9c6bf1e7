"""Long runs on the real worlds: not in the default suite (`pytest -m slow`)."""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest


@pytest.mark.slow
def test_fast_curriculum_learns_to_drive_the_maze(tmp_path):
    run_dir = tmp_path / "run"
    subprocess.run([sys.executable, "-m", "depthnav.cli", "train", "curricula/fast.yaml", "--run-dir", str(run_dir),
                    "--max-steps", "100000"], check=True, capture_output=True)
    with open(run_dir / "metrics.csv") as f:
        returns = [float(r["return"]) for r in csv.DictReader(f) if r["kind"] == "episode"]
    first, last = sum(returns[:20]) / 20, sum(returns[-20:]) / 20
    assert last > first + 200, (first, last)
