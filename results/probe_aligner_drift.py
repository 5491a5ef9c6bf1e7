"""Probe (issue 36): how far does the aligned pose drift on its own? With perfect odometry (no scale, turn or heading
error) every error of the pose on the map (observation.goal_map_align, runtime/localize.py) is the aligner's.

Drives a pointgoal file behind its stored safety stop (one process, fast backend) on seeded episodes and splits the
change of the pose's error at each step by what the robot did: turning on the spot (heading error per radian
turned, signed with the turn) or driving (error along the way and to its left per metre, heading error per metre);
and the error at each episode's end.

    python results/probe_aligner_drift.py CHECKPOINT WORLD EPISODES SEED [--set KEY=VALUE ...] --out FILE
    # checkpoints/pointgoal.pt procedural:goal-validation 20 60 gave results/probe_aligner_drift.json, with
    # --set camera.pixel_centres=true results/probe_aligner_drift_pixel_centres.json
"""
import json
import math
import sys
from pathlib import Path

import numpy as np

from depthnav.envs.episodes import eval_spec, run_episode
from depthnav.evaluation.evaluate import make_controller, override
from depthnav.rl import checkpoint as ckpt

path, world, episodes, seed = Path(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
args = sys.argv[5:]
out = Path(args.pop(args.index("--out") + 1))
perfect = ["task.odometry.scale_std=0", "task.odometry.turn_scale_std=0", "task.odometry.heading_walk_deg=0"]
overrides = ["task.kind=pointgoal", *perfect, *(a for a in args if a not in ("--set", "--out"))]
policy, config = ckpt.policy_from(ckpt.load(path), path)
config = override(config, overrides)
spec = eval_spec(config, world, 180.0, "fast")
env = spec.make()
controller = make_controller("learned", spec, policy, config=config)
total = dict.fromkeys(["turned_rad", "turn_heading_rad", "driven_m", "along_m", "left_m", "drive_heading_rad"], 0.0)
rows = []
for i in range(episodes):
    last = {}

    def watch(env, obs, info):
        true, est = env.robot.pose, env.estimate
        error = (est.x - true.x, est.y - true.y, math.remainder(est.yaw - true.yaw, math.tau))
        if last:
            before, was = last["true"], last["error"]
            step = math.hypot(true.x - before.x, true.y - before.y)
            turn = math.remainder(true.yaw - before.yaw, math.tau)
            dx, dy, dyaw = error[0] - was[0], error[1] - was[1], error[2] - was[2]
            if step < 0.01 and abs(turn) > 0.02:  # turning on the spot
                total["turned_rad"] += abs(turn)
                total["turn_heading_rad"] += math.copysign(dyaw, turn)
            elif step >= 0.01:
                c, s = math.cos(true.yaw), math.sin(true.yaw)
                total["driven_m"] += step
                total["along_m"] += c * dx + s * dy
                total["left_m"] += -s * dx + c * dy
                total["drive_heading_rad"] += dyaw
        last["true"], last["error"] = true, error

    r = run_episode(env, controller, seed + i, on_step=watch)
    est, true = env.estimate, env.robot.pose
    rows.append({"seed": seed + i, "outcome": r.outcome, "path_m": round(r.path_length_m, 2),
                 "error_m": round(math.hypot(est.x - true.x, est.y - true.y), 3),
                 "heading_error_deg": round(math.degrees(math.remainder(est.yaw - true.yaw, math.tau)), 2)})
    print(rows[-1], flush=True)
env.close()
errors = np.array([row["error_m"] for row in rows])
report = {"checkpoint": str(path), "world": world, "seed": seed, "episodes": episodes, "overrides": overrides,
          "turning": {"radians": round(total["turned_rad"], 1),
                      "heading_error_per_radian": round(total["turn_heading_rad"] / max(total["turned_rad"], 1e-9), 4)},
          "driving": {"metres": round(total["driven_m"], 1),
                      "along_error_per_m": round(total["along_m"] / max(total["driven_m"], 1e-9), 4),
                      "left_error_per_m": round(total["left_m"] / max(total["driven_m"], 1e-9), 4),
                      "heading_error_deg_per_m": round(math.degrees(total["drive_heading_rad"]) / max(total["driven_m"], 1e-9), 3)},
          "error_at_end_m": {"median": round(float(np.median(errors)), 3), "p90": round(float(np.percentile(errors, 90)), 3),
                             "max": round(float(errors.max()), 3)},
          "per_episode": rows}
print(json.dumps({k: v for k, v in report.items() if k != "per_episode"}, indent=2))
out.write_text(json.dumps(report, indent=2) + "\n")
print("written", out)
