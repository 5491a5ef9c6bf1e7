"""Probe (not a feature): what the safety stop sees and does in the last steps before a collision behind it.

    python results/probe_stop.py CKPT SEED...                       # validation episodes, fast backend, 180 s
    SETS="safety.side_m=0.5" BRIEF=1 python results/probe_stop.py CKPT SEED...   # with overrides, outcomes only

For each episode it prints the outcome and, for the last 25 steps: the step, the nearest brick's distance (robot
centre to its footprint) and bearing from the heading, whether the stop fired, the obstacle pixels nearer than
stop_m in the middle sectors (what the stop counts) and in the whole frame, the nearest obstacle pixel's depth, and
the command executed. `guarded` counts the side guard's straightened turns (cumulative over the episodes).
"""
import os
import sys
from pathlib import Path

import numpy as np
import torch

sys.path.insert(0, str(Path(__file__).parent))
from probe_bricks import nearest_brick  # noqa: E402

from depthnav.evaluation.evaluate import eval_spec, make_controller, override, run_episode  # noqa: E402
from depthnav.rl.checkpoint import load_policy  # noqa: E402
from depthnav.runtime.safety import FLOOR_FRACTION, SECTORS, frame_depth  # noqa: E402


def main(path: str, seeds: list[int]) -> None:
    torch.set_num_threads(1)
    policy, config, _ = load_policy(Path(path))
    if os.environ.get("SETS"):
        config = override(config, os.environ["SETS"].split())
    spec = eval_spec(config, "procedural:validation", 180.0, sim="fast")
    controller = make_controller("learned", spec, policy, config=config)
    stop, env, act = controller.safety, spec.make(), controller.act
    for seed in seeds:
        rows = []

        def traced(obs, env_):
            fired = stop.fired
            command = act(obs, env_)
            depth = frame_depth(obs[0], stop.params)
            obstacle = (depth < FLOOR_FRACTION * stop.floor_m) & (depth > 0)
            side = depth.shape[1] // SECTORS * 2
            near = obstacle & (depth < stop.stop_m)
            nearest = float(depth[obstacle].min()) if obstacle.any() else 0.0
            dist, bearing = nearest_brick(env_)
            rows.append((env_.steps, round(dist, 3), round(bearing, 1), stop.fired > fired,
                         int(near[:, side:-side].sum()), int(near.sum()), round(nearest, 2), np.round(command, 2).tolist()))
            return command

        controller.act = traced
        result = run_episode(env, controller, seed)
        controller.act = act
        print("seed", seed, result.outcome, result.hit_class, result.steps, "guarded", stop.guarded)
        if not os.environ.get("BRIEF"):
            for row in rows[-25:]:
                print("  ", row)
    env.close()


if __name__ == "__main__":
    main(sys.argv[1], [int(s) for s in sys.argv[2:]])
