"""How far the pointgoal student's map limits it: the shipped pointgoal teacher driving goal-validation with its goal
input and map sectors from the goal map of the depth frames (what its student reads, and what its labels in
collection read), against its own range-ray map. The same 200 episodes as its eval (seed 60, fast, 180 s, no stop).

    python results/probe_teacher_on_frame_map.py   # writes results/probe_teacher_on_frame_map.json
"""
import json
from dataclasses import replace

import numpy as np

from depthnav.config.distill import load_distill_config
from depthnav.envs.episodes import evaluate
from depthnav.envs.spec import EnvSpec
from depthnav.rl.distill import _load_teacher, _teacher

CONFIG = load_distill_config("curricula/student-pointgoal.yaml", [])


class TeacherOnFrameMap:
    """The teacher's deterministic action on the env's privileged observation (its ranges, its last command, and
    the goal and sectors of the env's goal map, which a depth env builds from the frames)."""

    def __init__(self):
        self.teacher = _teacher(CONFIG, _load_teacher(CONFIG))

    def reset(self, env) -> None:
        pass

    def act(self, obs, env) -> np.ndarray:
        return self.teacher.act(env)


if __name__ == "__main__":
    controller = TeacherOnFrameMap()
    observation = replace(controller.teacher.observation, kind="depth", action_planes=CONFIG.action_planes)
    task = replace(CONFIG.task, max_episode_steps=int(round(180 * CONFIG.task.control_hz)))
    spec = EnvSpec("procedural:goal-validation", CONFIG.camera, CONFIG.preprocess, task, train=False,
                   observation=observation, sim="fast", privileged=True)
    results, _ = evaluate(spec, controller, 200, seed=60, workers=2)
    outcomes = [r.outcome for r in results]
    report = {"episodes": len(results), "success_rate": outcomes.count("success") / len(results),
              "collision_rate": outcomes.count("collision") / len(results),
              "timeout_rate": outcomes.count("timeout") / len(results),
              "spl": float(np.mean([r.spl for r in results])),
              "per_episode": [{"seed": r.seed, "outcome": r.outcome} for r in results]}
    print({k: v for k, v in report.items() if k != "per_episode"})
    with open("results/probe_teacher_on_frame_map.json", "w") as f:
        json.dump(report, f, indent=1)
