"""Where the depth frames' goal map departs from the range rays' map: the shipped pointgoal teacher drives, on the
frames' map (as in probe_teacher_on_frame_map.py), the goal-validation episodes it wins on its own map and loses on
the frames'; beside the env's map a second GoalMap takes the teacher's range rays from the same odometry poses.
Per episode: the cells each map calls occupied that the other has seen free (phantoms, misses), and a PNG of both.

    python results/probe_frame_map.py   # writes results/probe_frame_map.json and results/probe_frame_map.png
"""
import json

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from depthnav.runtime.goalmap import GoalMap
from probe_teacher_on_frame_map import CONFIG, TeacherOnFrameMap, spec_on_frame_map

own = {e["seed"]: e["outcome"] for e in json.load(open("results/goal_validation_teacher_pointgoal_fast.json"))["per_episode"]}
frame = {e["seed"]: e["outcome"] for e in json.load(open("results/probe_teacher_on_frame_map.json"))["per_episode"]}
lost = [s for s in sorted(own) if own[s] == "success" and frame[s] == "timeout"][:4]
controller = TeacherOnFrameMap()
env = spec_on_frame_map(controller).make()
report, panels = [], []
for seed in lost:
    env.reset(seed=seed)
    m = env.goal_map
    ranges_map = GoalMap(m.lookahead_m, reach_m=m.reach_m)
    ranges_map.origin = m.origin
    sensor = env.range_sensor
    path = []
    for _ in range(1800):
        _, _, terminated, truncated, info = env.step(np.array(controller.act(None, env), np.float64))
        pose = env.odometry.pose
        ranges = sensor.read(env.world.occupancy, env.robot.pose).astype(np.float64)
        ranges_map.add_view(pose.x, pose.y, pose.yaw, sensor.mount_forward, sensor.angles, ranges, ranges < sensor.max_range)
        path.append(m.cell(pose.x, pose.y))
        if terminated or truncated or info["goal_reached"]:
            break
    a, b = m.logodds, ranges_map.logodds
    row = {"seed": seed, "family": env.world.spec.description.split(";")[0], "steps": len(path),
           "frame_seen": int((a != 0).sum()), "ranges_seen": int((b != 0).sum()),
           "frame_occupied": int((a > 0).sum()), "ranges_occupied": int((b > 0).sum()),
           "phantoms": int(((a > 0) & (b < 0)).sum()), "misses": int(((b > 0) & (a < 0)).sum()),
           "frame_unseen_of_ranges_seen": int(((a == 0) & (b != 0)).sum())}
    report.append(row)
    print(row)
    panels.append((seed, row["family"], np.sign(a), np.sign(b), np.array(path), env.goal_map.cell(*env.goal)))
env.close()
fig, axes = plt.subplots(len(panels), 2, figsize=(9, 4.5 * len(panels)), squeeze=False)
for i, (seed, family, a, b, path, goal) in enumerate(panels):
    rows, cols = np.nonzero((a != 0) | (b != 0))
    box = (rows.min() - 5, rows.max() + 5, cols.min() - 5, cols.max() + 5)
    for j, (grid, name) in enumerate(((a, "depth frames' map"), (b, "range rays' map"))):
        ax = axes[i][j]
        ax.imshow(grid[box[0]:box[1], box[2]:box[3]], origin="lower", cmap="RdYlGn_r", vmin=-1, vmax=1)
        ax.plot(path[:, 1] - box[2], path[:, 0] - box[0], "b-", lw=0.8)
        ax.plot(goal[1] - box[2], goal[0] - box[0], "k*", ms=12)
        ax.set_title(f"seed {seed} ({family}): {name}", fontsize=9)
        ax.set_xticks([]), ax.set_yticks([])
fig.suptitle("green: seen free, red: occupied, yellow: unseen; blue: the path driven on the frames' map", fontsize=9)
fig.tight_layout()
fig.savefig("results/probe_frame_map.png", dpi=80)
with open("results/probe_frame_map.json", "w") as f:
    json.dump(report, f, indent=1)
