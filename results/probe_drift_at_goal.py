"""Probe (issue 36): how many pointgoal failures are the odometry's, not the policy's?

Drives a pointgoal file (behind its stored safety stop, as eval does, one process), or with `--planner` the map
planner on that file's episodes (the shortest way on the true map and pose, the same drifting odometry beside it),
on seeded episodes, and reads at
every step where the robot believes it is (the pose estimate: the odometry, or that aligned on the goal map with
observation.goal_map_align) against where it is. An episode "arrived by
odometry" once its estimate came within the goal radius of the goal: a robot told to stop there (the ROS 2 node's
arrival) would have stopped. For each outcome: how many arrived by odometry, and the true distance to the goal
then; and the odometry's error when the episode ended.

    python results/probe_drift_at_goal.py CHECKPOINT WORLD EPISODES SEED [--planner] [--set KEY=VALUE ...] [--out FILE]
    # checkpoints/pointgoal.pt procedural:goal-validation 200 60 gave results/probe_drift_at_goal.json (on the odometry,
    # before the shipped file aligned its pose; written to runs/, then copied); with --out
    # results/probe_drift_at_goal_align.json the aligned pose
"""
import json
import math
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from depthnav.envs.episodes import eval_spec, run_episode
from depthnav.evaluation.evaluate import make_controller, override
from depthnav.rl import checkpoint as ckpt

path, world, episodes, seed = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
planner = "--planner" in sys.argv[5:]
args = sys.argv[5:]
out = Path(args.pop(args.index("--out") + 1)) if "--out" in args else None  # default: runs/probe_drift_at_goal_*.json
overrides = ["task.kind=pointgoal", *(a for a in args if a not in ("--set", "--planner", "--out"))]
policy, config = ckpt.policy_from(ckpt.load(path), path)
config = override(config, overrides)
spec = eval_spec(config, world, 180.0, "fast")
env = spec.make()
controller = make_controller("map", spec) if planner else make_controller("learned", spec, policy, config=config)
radius = env.task.goal_radius_m
rows = []
for i in range(episodes):
    seen = {"arrived_true_m": None}

    def watch(env, obs, info):
        est, goal = env.estimate, env.goal  # the pose the robot believes: odometry, or aligned on its map
        if seen["arrived_true_m"] is None and math.hypot(goal[0] - est.x, goal[1] - est.y) <= radius:
            seen["arrived_true_m"] = math.hypot(goal[0] - env.robot.pose.x, goal[1] - env.robot.pose.y)

    r = run_episode(env, controller, seed + i, on_step=watch)
    est, true = env.estimate, env.robot.pose
    rows.append({"seed": seed + i, "outcome": r.outcome, "path_m": round(r.path_length_m, 2),
                 "geodesic_m": round(r.geodesic_m, 2), "error_m": round(math.hypot(est.x - true.x, est.y - true.y), 3),
                 "arrived_true_m": None if seen["arrived_true_m"] is None else round(seen["arrived_true_m"], 3)})
env.close()
by_outcome = defaultdict(list)
for row in rows:
    by_outcome[row["outcome"]].append(row)
summary = {}
for outcome, group in sorted(by_outcome.items()):
    arrived = [row["arrived_true_m"] for row in group if row["arrived_true_m"] is not None]
    summary[outcome] = {"episodes": len(group), "arrived_by_odometry": len(arrived),
                        "true_distance_then_m_median": round(float(np.median(arrived)), 3) if arrived else None,
                        "error_at_end_m_median": round(float(np.median([row["error_m"] for row in group])), 3)}
errors = np.array([row["error_m"] for row in rows])
report = {"checkpoint": str(path), "controller": "map" if planner else "learned", "world": world, "seed": seed, "episodes": episodes, "overrides": overrides,
          "goal_radius_m": radius, "by_outcome": summary,
          "error_at_end_m": {"median": round(float(np.median(errors)), 3), "p90": round(float(np.percentile(errors, 90)), 3),
                             "over_radius": int((errors > radius).sum())},
          "per_episode": rows}
print(json.dumps({k: v for k, v in report.items() if k != "per_episode"}, indent=2))
name = f"{'planner' if planner else path.stem}_{world.replace(':', '_')}_{seed}"
out = out or Path("runs") / f"probe_drift_at_goal_{name}.json"
out.write_text(json.dumps(report, indent=2) + "\n")
print("written", out)
