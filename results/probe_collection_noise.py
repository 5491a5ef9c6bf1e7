"""What the pipeline's training noise does to the pointgoal student's collection env: the goal map's sectors (the
nearest obstacle per bearing sector within 1.5 m, 1 - d / 1.5) that the student's planes and the teacher's
privileged input read, with the noise in the frames the map is built from (drive_clean: false) and without (true).
The seed 0 pointgoal teacher (checkpoints/runs/train-goal-seed0/teacher-pointgoal.pt, shipped when this ran) drives
4 goal-train episodes of up to 250 steps each way.

    python results/probe_collection_noise.py   # writes results/probe_collection_noise.json
"""
import json
from dataclasses import replace

import numpy as np

from depthnav.config.distill import load_distill_config
from depthnav.rl.distill import _env, _load_teacher, _teacher

base = load_distill_config("curricula/student-pointgoal.yaml",
                           ["teacher=checkpoints/runs/train-goal-seed0/teacher-pointgoal.pt"])  # the seed 0 draw
payload = _load_teacher(base)
out = {}
for clean in (False, True):
    config = replace(base, drive_clean=clean)
    teacher = _teacher(config, payload)
    env = _env(config, "procedural:goal-train", teacher, train=True)
    sectors, collisions = [], 0
    for seed in range(4):
        obs, _ = env.reset(seed=seed)
        teacher.reset(env)
        for _ in range(250):
            obs, _, terminated, truncated, info = env.step(np.array(teacher.act(env), np.float64))
            sectors.append(obs[-8:, 0, 0].astype(np.float32))
            if terminated or truncated:
                collisions += int(info["collision"] is not None)
                break
    env.close()
    s = np.array(sectors)
    out["drive_clean" if clean else "noisy"] = {"steps": len(s), "sector_mean": round(float(s.mean()), 3),
                                                "sector_share_over_0.5": round(float((s > 0.5).mean()), 3),
                                                "collisions": collisions}
    print(out)
with open("results/probe_collection_noise.json", "w") as f:
    json.dump(out, f, indent=2)
