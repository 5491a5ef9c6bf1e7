"""How far the pointgoal student's map limits it: the shipped pointgoal teacher driving goal-validation with its goal
input and map sectors from the goal map of the depth frames (what its student reads, and what its labels in
collection read), against its own range-ray map. The same 200 episodes as its eval (seed 60, fast, 180 s, no stop).
`--perfect`: the frames without the D455's artefacts (no noise, no holes), so what is left is the map's own rule.
PROBE_BETWEEN=1 in the environment (the eval workers inherit it): the map ignores every frame pixel whose depth lies
strictly between its two neighbours' (left and right, or above and below) with a step of more than 10% on each side,
a resized pixel that mixes an obstacle's edge with what is behind it (a probe of the phantoms, not the shipped rule).

    python results/probe_teacher_on_frame_map.py [--perfect]   # writes results/probe_teacher_on_frame_map[_perfect][_between].json
"""
import json
import os
import sys
from dataclasses import replace

import numpy as np

from depthnav.config.distill import load_distill_config
from depthnav.config.schema import ArtefactConfig
from depthnav.envs.episodes import evaluate
from depthnav.envs.spec import EnvSpec
from depthnav.rl.distill import _load_teacher, _teacher
from depthnav.runtime import goalmap

BETWEEN = os.environ.get("PROBE_BETWEEN") == "1"


def _between(depth: np.ndarray, axis: int, step: float = 0.1) -> np.ndarray:
    """Pixels strictly between their two neighbours along axis, with a relative step over `step` on each side."""
    d = np.moveaxis(depth, axis, -1)
    mid, lo, hi = d[..., 1:-1], d[..., :-2], d[..., 2:]
    up = (mid > lo * (1 + step)) & (hi > mid * (1 + step))
    down = (mid < lo / (1 + step)) & (hi < mid / (1 + step))
    out = np.zeros(d.shape, bool)
    out[..., 1:-1] = (up | down) & (lo > 0) & (hi > 0)
    return np.moveaxis(out, -1, axis)


if BETWEEN:
    _frame_rays = goalmap.frame_rays

    def _rays_without_mixed_pixels(depth, *args):
        mixed = _between(depth, 0) | _between(depth, 1)
        return _frame_rays(np.where(mixed, 0.0, depth), *args)

    goalmap.frame_rays = _rays_without_mixed_pixels

PERFECT = "--perfect" in sys.argv
CONFIG = load_distill_config("curricula/student-pointgoal.yaml", [])
if PERFECT:
    CONFIG = replace(CONFIG, camera=replace(CONFIG.camera, artefacts=ArtefactConfig(
        range_holes=False, edge_dropout=False, surface_holes=False, noise=False)))


class TeacherOnFrameMap:
    """The teacher's deterministic action on the env's privileged observation (its ranges, its last command, and
    the goal and sectors of the env's goal map, which a depth env builds from the frames)."""

    def __init__(self):
        self.teacher = _teacher(CONFIG, _load_teacher(CONFIG))

    def reset(self, env) -> None:
        pass

    def act(self, obs, env) -> np.ndarray:
        return self.teacher.act(env)


def spec_on_frame_map(controller: TeacherOnFrameMap) -> EnvSpec:
    """Goal-validation episodes of 180 s on the fast backend, the depth env (its map from the frames) that keeps
    the teacher's privileged observation."""
    observation = replace(controller.teacher.observation, kind="depth", action_planes=CONFIG.action_planes)
    task = replace(CONFIG.task, max_episode_steps=int(round(180 * CONFIG.task.control_hz)))
    return EnvSpec("procedural:goal-validation", CONFIG.camera, CONFIG.preprocess, task, train=False,
                   observation=observation, sim="fast", privileged=True)


if __name__ == "__main__":
    controller = TeacherOnFrameMap()
    results, _ = evaluate(spec_on_frame_map(controller), controller, 200, seed=60, workers=2)
    outcomes = [r.outcome for r in results]
    report = {"episodes": len(results), "success_rate": outcomes.count("success") / len(results),
              "collision_rate": outcomes.count("collision") / len(results),
              "timeout_rate": outcomes.count("timeout") / len(results),
              "spl": float(np.mean([r.spl for r in results])),
              "per_episode": [{"seed": r.seed, "outcome": r.outcome} for r in results]}
    print({k: v for k, v in report.items() if k != "per_episode"})
    name = f"probe_teacher_on_frame_map{'_perfect' if PERFECT else ''}{'_between' if BETWEEN else ''}"
    with open(f"results/{name}.json", "w") as f:
        json.dump(report, f, indent=1)
