"""Probe (issue 36): in the pointgoal student's collisions, who turned: the policy or its safety stop?

Drives a pointgoal file on seeded episodes behind its stored safety stop (as eval does, one process) and, for every
collision, reads the last steps: the policy's own command, the executed one, and which part of the stop changed it
(the stop ahead, its arc check, the last resort), from the stop's counters.

    python results/probe_stop_collisions.py CHECKPOINT WORLD EPISODES SEED [--set KEY=VALUE ...]
    # checkpoints/runs/train-goal-seed0/pointgoal.pt (shipped then) --set safety.near_m=0:
    # procedural:goal-validation 200 60 gave results/probe_stop_collisions.json,
    # corridor 100 500 results/probe_stop_collisions_corridor.json (written to runs/, then copied)
"""
import json
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from depthnav.envs.episodes import LearnedController, eval_spec, run_episode, safety_stop
from depthnav.evaluation.evaluate import override
from depthnav.rl import checkpoint as ckpt
from depthnav.rl.export import OnnxActor

LAST = 5  # steps before a collision that are read


class Recording(LearnedController):
    """The eval controller, keeping each step's (policy command, executed command, the stop part that acted)."""

    def reset(self, env):
        super().reset(env)
        self.log = []

    def act(self, obs, env):
        before = (self.safety.fired, self.safety.guarded, self.safety.cornered)
        action = self.policy.act_one(obs, deterministic=True)
        executed = self.safety.command(obs[0], action)
        after = (self.safety.fired, self.safety.guarded, self.safety.cornered)
        part = ("stop", "arc", "last resort")[[a - b for a, b in zip(after, before)].index(1)] if after != before else "policy"
        self.log.append((action.tolist(), executed.tolist(), part))
        return executed


path, world, episodes, seed = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
overrides = [a for a in sys.argv[5:] if a != "--set"]
policy, config = ckpt.policy_from(ckpt.load(path), path)
config = override(config, ["task.kind=pointgoal", *overrides])
env = eval_spec(config, world, 180.0, "fast").make()
controller = Recording(OnnxActor(policy), False, safety_stop(config))
rows = []
for i in range(episodes):
    r = run_episode(env, controller, seed + i)
    if r.outcome == "collision":
        last = controller.log[-LAST:]
        rows.append({"seed": seed + i, "hit": r.hit_class, "parts": [p for _, _, p in last],
                     "policy": [np.round(a, 3).tolist() for a, _, _ in last],
                     "executed": [np.round(e, 3).tolist() for _, e, _ in last]})
env.close()
final = Counter(row["parts"][-1] for row in rows)
stop_turn = [row for row in rows if row["parts"][-1] == "stop"]
out = {"checkpoint": str(path), "world": world, "episodes": episodes, "seed": seed, "overrides": overrides,
       "collisions": len(rows), "last_step_by_part": dict(final),
       "stop_turning_into_it_then_policy_turn_same_way": int(sum(np.sign(r["policy"][-1][1]) == np.sign(r["executed"][-1][1])
                                                             for r in stop_turn)),
       "collisions_detail": rows}
print(json.dumps({k: v for k, v in out.items() if k != "collisions_detail"}, indent=1))
Path(f"runs/probe_stop_collisions_{path.stem}_{world.split(':')[-1]}.json").write_text(json.dumps(out, indent=1))
