"""Probe (issue 36): where the seed 0 pointgoal student (shipped when this ran) stands still, what does its teacher
label, and where is the goal?

The student drives its own DAgger collection on goal-validation worlds (teacher share 0, behind its stop and arc
check, the training noise off as in evaluation) and every frame is labelled with the teacher's action on the same
state (distill.py's _collect). Frames where the student's own command holds the robot still (|v| < 0.02 m/s,
|w| < a tenth of w_max) are compared with the rest: the teacher's label, the goal input's bearing, the map sectors.

    python results/probe_standstill.py SEED FRAMES OUT.npz   # 5 8000 gave results/probe_standstill.json
"""
import json
import sys
from pathlib import Path

import numpy as np

from depthnav.config.distill import load_distill_config
from depthnav.rl import checkpoint as ckpt
from depthnav.rl.distill import _collect, _load_teacher

DRAW = Path("checkpoints/runs/train-goal-seed0")  # the seed 0 draw, shipped when this ran
config = load_distill_config(Path("curricula/student-pointgoal.yaml"), ["worlds=[procedural:goal-validation]",
                             "preprocess.noise=false", f"teacher={DRAW / 'teacher-pointgoal.pt'}"], seed=0)
student, student_cfg = ckpt.policy_from(ckpt.load(DRAW / "pointgoal.pt"), DRAW / "pointgoal.pt")
state = {"shape": tuple(student.input_shape), "weights": student.state_dict()}
obs, labels, stats = _collect((config, _load_teacher(config), state, 0.0, int(sys.argv[1]), int(sys.argv[2])))
mine = np.stack([student.act_one(o.astype(np.float32)) for o in obs])
w_max = config.task.w_max
still = (np.abs(mine[:, 0]) < 0.02) & (np.abs(mine[:, 1]) < 0.1 * w_max)
# the observation's planes: frame, the previous command's 2, the goal's distance, cos, sin, the map's 8 sectors
bearing = np.degrees(np.arctan2(obs[:, 5, 0, 0].astype(np.float32), obs[:, 4, 0, 0].astype(np.float32)))
sectors = obs[:, 6:, 0, 0].astype(np.float32)  # 1 - distance / 1.5 m of the nearest mapped obstacle; 0 ahead, CCW
lab = labels[still]
runs, n = [], 0
for s in list(still) + [False]:  # the lengths of the standstills
    if s:
        n += 1
    elif n:
        runs.append(n)
        n = 0
out = {"episodes": stats["episodes"], "collisions": stats["collisions"], "frames": len(obs), "still_frames": int(still.sum()),
       "longest_still_runs_steps": sorted(runs)[-5:],
       "teacher_on_still": {"v_mean_mps": float(lab[:, 0].mean()), "abs_w_mean_radps": float(np.abs(lab[:, 1]).mean()),
                            "share_turning_over_0.3_w_max": float((np.abs(lab[:, 1]) > 0.3 * w_max).mean()),
                            "share_still": float(((np.abs(lab[:, 0]) < 0.02) & (np.abs(lab[:, 1]) < 0.1 * w_max)).mean()),
                            "share_driving_over_0.05_mps": float((lab[:, 0] > 0.05).mean())},
       "teacher_still_elsewhere": float(((np.abs(labels[~still, 0]) < 0.02) & (np.abs(labels[~still, 1]) < 0.1 * w_max)).mean()),
       "goal_bearing_deg_percentiles_5_25_50_75_95": {"still": np.percentile(bearing[still], [5, 25, 50, 75, 95]).round(0).tolist(),
                                                      "elsewhere": np.percentile(bearing[~still], [5, 25, 50, 75, 95]).round(0).tolist()},
       "share_goal_beyond_60_deg": {"still": float((np.abs(bearing[still]) > 60).mean()),
                                    "elsewhere": float((np.abs(bearing[~still]) > 60).mean())},
       "mean_sectors_ahead_then_ccw": {"still": sectors[still].mean(0).round(2).tolist(),
                                       "elsewhere": sectors[~still].mean(0).round(2).tolist()}}
np.savez_compressed(sys.argv[3], mine=mine, labels=labels, bearing=bearing, sectors=sectors)
print(json.dumps(out, indent=1))
