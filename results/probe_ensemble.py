"""Probe (not a feature): an ensemble of students, the mean of their pre-squash action means, on the 200
validation episodes of the students' rows (seeds 60-259, fast backend). Run from the repository:
`python results/probe_ensemble.py OUT.json CKPT...`."""
import json, sys
from pathlib import Path
import numpy as np, torch
from depthnav.rl.checkpoint import load_policy
from depthnav.evaluation.evaluate import eval_spec, evaluate, summarize, results_json


class Ensemble:
    name = "ensemble"

    def __init__(self, policies):
        self.policies = policies

    def reset(self, env):
        pass

    @torch.no_grad()
    def act(self, obs, env):
        x = torch.from_numpy(obs[None])
        u = torch.stack([p.distribution(x).mean for p in self.policies]).mean(0)
        return self.policies[0].squash(u)[0].numpy()


if __name__ == "__main__":
    out, *paths = sys.argv[1:]
    loaded = [load_policy(Path(p)) for p in paths]
    policies = [m.eval() for m, _, _ in loaded]
    spec = eval_spec(loaded[0][1], "procedural:validation", 180.0, "fast")
    results, timing = evaluate(spec, Ensemble(policies), 200, 60, workers=2)
    s = summarize(results, {"members": paths, **timing})
    s["per_episode"] = results_json(results)
    json.dump(s, open(out, "w"), indent=1)
    print(out, s["success_rate"], s["collision_rate"], s["timeout_rate"], s["collisions_by_class"])
