"""Probe (not a feature): what the student and its teacher do in the last steps before the student hits a brick.

    python results/probe_bricks.py REPORT.json CKPT TEACHER [NAME]   # re-runs CKPT's brick collisions of REPORT
                                                                      # (validation); NAME: its name in a pick report

For each of the student's brick collisions it re-drives the episode (fast backend, 180 s, as `depthnav eval`) and
prints, for the last 12 steps: the nearest brick's distance (centre to its footprint) and bearing from the heading,
the student's command and the teacher's command on the same state. The teacher is then run alone from the same
spawn: does it drive the episode?"""
import json
import math
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from depthnav.evaluation.evaluate import LearnedController, eval_spec, run_episode
from depthnav.rl import checkpoint as ckpt
from depthnav.rl.checkpoint import load_policy


def nearest_brick(env) -> tuple[float, float]:
    pose, best = env.robot.pose, (math.inf, 0.0)
    for ob, (x, y, yaw) in zip(env.world.spec.obstacles, env.world.poses):
        if ob.kind != "brick":
            continue
        w, d, _ = ob.size
        c, s = math.cos(yaw), math.sin(yaw)
        px, py = pose.x - x, pose.y - y
        lx, ly = c * px + s * py, -s * px + c * py  # robot centre in the brick's frame
        qx, qy = np.clip(lx, -w / 2, w / 2), np.clip(ly, -d / 2, d / 2)  # nearest footprint point
        gx, gy = x + c * qx - s * qy, y + s * qx + c * qy
        dist = math.hypot(gx - pose.x, gy - pose.y)
        bearing = math.degrees(math.atan2(gy - pose.y, gx - pose.x) - pose.yaw)
        if dist < best[0]:
            best = (dist, (bearing + 180) % 360 - 180)
    return best


def main(report: str, path: str, teacher_path: str, name: str | None = None) -> None:
    d = json.load(open(report))
    per = next(c for c in d["candidates"] if c["checkpoint"] == (name or path))["per_episode"] if "candidates" in d \
        else d["per_episode"]
    model, config, _ = load_policy(Path(path))
    policy, tconfig = ckpt.policy_from(ckpt.load(Path(teacher_path)), Path(teacher_path))
    base = eval_spec(config, "procedural:validation", 180.0, "fast")
    spec = replace(base, observation=replace(tconfig.observation, kind="depth", action_planes=config.observation.action_planes),
                   privileged=True)
    env, student = spec.make(), LearnedController(model.eval())
    tenv = eval_spec(tconfig, "procedural:validation", 180.0, "fast").make()
    teacher_wins = 0
    for e in per:
        if e["hit_class"] != "brick":
            continue
        rows = []

        def log(env, obs, info):
            rows.append((*nearest_brick(env), info["command"], policy.act_one(env.privileged_obs())))

        r = run_episode(env, student, e["seed"], on_step=log)
        t = run_episode(tenv, LearnedController(policy), e["seed"])
        teacher_wins += t.outcome == "success"
        print(f"seed {e['seed']} {e['family']}: student {r.outcome} ({r.hit_class}, {r.collision}) at step {r.steps}; "
              f"teacher alone {t.outcome} ({t.hit_class})")
        for dist, bearing, (v, w), (tv, tw) in rows[-12:]:
            print(f"   brick {dist:4.2f} m at {bearing:+6.1f} deg   student v {v:4.2f} w {w:+5.2f}   teacher v {tv:4.2f} w {tw:+5.2f}")
    print(f"teacher alone drives {teacher_wins} of these")


if __name__ == "__main__":
    main(*sys.argv[1:5])
