"""Replays a report's collision episodes (same checkpoint, world, seeds, overrides) and prints the surface each hit
(reports older than `hit_surface` lack it): `python results/probe_surface.py REPORT.json [CONFIRMATION_INDEX]`."""
import json, sys
from collections import Counter
from pathlib import Path
from depthnav.rl.checkpoint import load_policy
from depthnav.evaluation.evaluate import override, eval_spec, make_controller
from depthnav.envs.episodes import run_episode

report = json.load(open(sys.argv[1]))
if "confirmation" in report:
    report = report["confirmation"][int(sys.argv[2])]
policy, config, _ = load_policy(Path(report["checkpoint"]))
config = override(config, [o for o in report["overrides"] if not o.startswith("safety.zone_m")])  # zone_m 0 (off) left the code
spec = eval_spec(config, report["world"], report.get("time_limit_s", 180.0), report.get("sim", "fast"))
env = spec.make()
ctrl = make_controller("learned", spec, policy, config=config)
surfaces = Counter()
for e in report["per_episode"]:
    if e["outcome"] != "collision":
        continue
    r = run_episode(env, ctrl, e["seed"])
    surfaces[r.hit_surface] += 1
    print(e["seed"], e["hit_class"], "->", r.outcome, r.hit_class, r.hit_surface, "same" if r.steps == e["steps"] else f"steps {r.steps} vs {e['steps']}", flush=True)
print(report["checkpoint"], dict(surfaces))
