"""depthnav hard-worlds: mined from real eval reports on the train split."""

import json
import subprocess
import sys

import numpy as np
import pytest

from depthnav.errors import ConfigError
from depthnav.evaluation import evaluate as ev
from depthnav.evaluation.mine import hard_worlds


class Constant:
    name = "constant"

    def __init__(self, v, w):
        self.action = np.array([v, w], np.float32)

    def reset(self, env):
        pass

    def act(self, obs, env):
        return self.action


def _report(tmp_path, name, controller, world="procedural:train", episodes=4, seed=0):
    results, _ = ev.evaluate(ev.eval_spec(None, world, time_limit_s=3, sim="fast"), controller, episodes, seed)
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps({**ev.summarize(results, {"world": world}), "per_episode": ev.results_json(results)}))
    return path, results


def test_hard_worlds_are_the_failed_train_worlds_the_teacher_drove(tmp_path):
    stall, stalled = _report(tmp_path, "stall", Constant(0.0, 0.0))  # 3 s of standing still: every episode times out
    indices = sorted({int(r.world.rsplit("-", 1)[1]) for r in stalled})
    assert hard_worlds(stall) == indices
    assert hard_worlds(stall, teacher_report=stall) == []  # the teacher failed there too: nothing its labels mend
    other, _ = _report(tmp_path, "other", Constant(0.0, 0.0), seed=7)
    with pytest.raises(ConfigError, match="not the same episodes"):
        hard_worlds(stall, teacher_report=other)


def test_bad_reports_are_one_line_and_exit_2(tmp_path):
    validation, _ = _report(tmp_path, "validation", Constant(0.0, 0.0), world="procedural:validation", episodes=1)
    (tmp_path / "bad.json").write_bytes(b"\xff\xfe not json")
    for path, message in ((validation, "procedural:train"), (tmp_path / "bad.json", "not a JSON eval report"),
                          (tmp_path / "missing.json", "no such file")):
        out = subprocess.run([sys.executable, "-m", "depthnav.cli", "hard-worlds", str(path)], capture_output=True,
                             text=True, timeout=120)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr, out.stderr
