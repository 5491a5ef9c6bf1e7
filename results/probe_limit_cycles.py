"""Probe (not a feature): how the students' timeouts look, and how many are limit cycles.

    python results/probe_limit_cycles.py plot OUT.png SEEDS CKPT...   # validation episodes SEEDS (comma list), every
                                                                      # checkpoint's path on the same map
    python results/probe_limit_cycles.py count REPORT.json CKPT       # re-runs the report's timeouts of CKPT

A timeout counts as a limit cycle when the second half of its path enters no 0.5 m cell that the first half had
not visited. Fast backend, 180 s, episode seed s on validation world s (as `depthnav eval`)."""
import json
import sys
from collections import Counter
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from depthnav.evaluation.evaluate import LearnedController, eval_spec, run_episode
from depthnav.evaluation.plots import draw_map
from depthnav.rl.checkpoint import load_policy

COLOURS = ("tab:orange", "tab:green", "tab:purple")


def controller(path: str):
    model, config, _ = load_policy(Path(path))
    return LearnedController(model.eval()), eval_spec(config, "procedural:validation", 180.0, "fast").make()


def cycles(trajectory) -> bool:
    cells = [(int(x / 0.5), int(y / 0.5)) for x, y in trajectory]
    half = len(cells) // 2
    return not set(cells[half:]) - set(cells[:half])


def plot(out: str, seeds: list[int], paths: list[str]) -> None:
    runs = [controller(p) for p in paths]
    cols = 3
    fig, axes = plt.subplots(-(-len(seeds) // cols), cols, figsize=(15, 4.2 * -(-len(seeds) // cols)), dpi=80,
                             squeeze=False)
    for ax, seed in zip(axes.flat, seeds):
        labels = []
        for k, (ctl, env) in enumerate(runs):
            r = run_episode(env, ctl, seed)
            if k == 0:
                draw_map(ax, env.world)
            xy = np.array(r.trajectory)
            ax.plot(xy[:, 0], xy[:, 1], color=COLOURS[k], lw=1.1)
            labels.append(f"{Path(paths[k]).stem}: {r.outcome}{' (cycle)' if r.outcome == 'timeout' and cycles(r.trajectory) else ''}")
        ax.plot(xy[0, 0], xy[0, 1], "o", color="tab:blue", ms=4)
        ax.set_title(f"validation world {seed}\n" + "\n".join(labels), fontsize=8)
    for ax in list(axes.flat)[len(seeds):]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(out)


def count(report: str, path: str) -> None:
    d = json.load(open(report))
    per = next(c for c in d["candidates"] if c["checkpoint"] == path)["per_episode"] if "candidates" in d \
        else d["per_episode"]
    ctl, env = controller(path)
    kinds = Counter()
    for e in per:
        if e["outcome"] == "timeout":
            r = run_episode(env, ctl, e["seed"])
            kinds[(r.outcome, "cycle" if cycles(r.trajectory) else "roaming", r.family)] += 1
    print(json.dumps({" ".join(k): v for k, v in sorted(kinds.items())}, indent=1))


if __name__ == "__main__":
    if sys.argv[1] == "plot":
        plot(sys.argv[2], [int(s) for s in sys.argv[3].split(",")], sys.argv[4:])
    else:
        count(sys.argv[2], sys.argv[3])
