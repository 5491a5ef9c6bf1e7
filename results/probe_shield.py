"""Probe (not a feature): the shipped student behind a depth safety stop, on the 200 validation episodes
(seeds 60-259, fast backend). When at least `count` obstacle pixels (nearer than the floor, the reactive
controller's rule) of the middle sectors read nearer than STOP_M, the command becomes a turn in place at full
rate, its direction the student's if it turns, else toward the more open half, kept until clear.
`python results/probe_shield.py OUT.json CKPT STOP_M [COUNT]`."""
import json, sys
from pathlib import Path
import numpy as np
from depthnav.rl.checkpoint import load_policy
from depthnav.evaluation.baselines import ReactiveController
from depthnav.evaluation.evaluate import LearnedController, eval_spec, evaluate, summarize, results_json
from depthnav.runtime.preprocess import gray_to_depth


class Shielded(LearnedController):
    name = "shielded"

    def __init__(self, policy, spec, stop_m, count):
        super().__init__(policy)
        self.eyes = ReactiveController(spec.camera, spec.preprocess, spec.task)
        self.stop_m, self.count, self.w_max = stop_m, count, spec.task.w_max
        self.turn, self.fired = 0.0, 0

    def reset(self, env):
        self.turn = 0.0

    def act(self, obs, env):
        action = super().act(obs, env)
        e = self.eyes
        img = obs[0]
        gray = (img * e.pre.std + e.pre.mean) * 255 if e.pre.normalize else img
        depth = gray_to_depth(gray, e.gray_max, e.pre.encoding)
        obstacle = (depth < 0.85 * e.floor_depth) & (depth > 0)
        w = depth.shape[1]
        mid = slice(w // 7 * 2, w - w // 7 * 2)  # the middle three of seven sectors
        near = obstacle[:, mid] & (depth[:, mid] < self.stop_m)
        if np.count_nonzero(near) >= self.count:
            if self.turn == 0.0:
                if abs(action[1]) > 0.1 * self.w_max:
                    self.turn = float(np.sign(action[1]))
                else:
                    free = np.where(obstacle, depth, 4.0)
                    self.turn = 1.0 if free[:, : w // 2].mean() > free[:, w // 2 :].mean() else -1.0
            self.fired += 1
            return np.array([0.0, self.turn * self.w_max], np.float32)
        self.turn = 0.0
        return action


if __name__ == "__main__":
    out, ckpt, stop_m, *rest = sys.argv[1:]
    count = int(rest[0]) if rest else 3
    policy, config, _ = load_policy(Path(ckpt))
    spec = eval_spec(config, "procedural:validation", 180.0, "fast")
    results, timing = evaluate(spec, Shielded(policy.eval(), spec, float(stop_m), count), 200, 60, workers=1)
    s = summarize(results, {"checkpoint": ckpt, "stop_m": float(stop_m), "count": count, **timing})
    s["per_episode"] = results_json(results)
    json.dump(s, open(out, "w"), indent=1)
    print(out, s["success_rate"], s["collision_rate"], s["timeout_rate"], s["collisions_by_class"])
