"""Evaluation reports: which checkpoint by default, the summary of seeded episodes (success with its Wilson
interval, collisions by class, timeouts, times, per family), eval-time overrides and the controllers by kind.
The episodes themselves are driven by envs/episodes.py.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..config.schema import RunConfig
from ..data import data_dir
from ..envs.episodes import (Controller, EpisodeResult, LearnedController, controller_for, eval_spec,  # noqa: F401
                             evaluate, results_json, run_episode, safety_stop)
from ..envs.spec import EnvSpec
from ..errors import CheckpointError
from ..sim.worlds import GRID_CHARS, OBSTACLE_CLASSES, WALL

CHECKPOINTS = data_dir("checkpoints")
STUDENT_CHECKPOINT = CHECKPOINTS / "student.pt"  # the navigating policy (teacher -> DAgger student)
PAPER_CHECKPOINT = CHECKPOINTS / "paper.pt"  # the paper's method (pure PPO from pixels), kept for comparison
POINTGOAL_CHECKPOINT = CHECKPOINTS / "pointgoal.pt"  # the pointgoal policy (goal-map teacher -> DAgger student)


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval for a binomial proportion."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def default_checkpoint(runs_dir: Path = Path("runs"), task: str | None = None) -> Path:
    """checkpoints/student.pt, else checkpoints/paper.pt, else the newest run's best.pt; for task pointgoal
    checkpoints/pointgoal.pt."""
    if task == "pointgoal":
        if not POINTGOAL_CHECKPOINT.is_file():
            raise CheckpointError(f"--task pointgoal: no {POINTGOAL_CHECKPOINT} here (`make train-goal` trains it, "
                                  "or pass --checkpoint)")
        return POINTGOAL_CHECKPOINT
    for shipped in (STUDENT_CHECKPOINT, PAPER_CHECKPOINT):
        if shipped.is_file():
            return shipped
    candidates = sorted(runs_dir.glob("*/checkpoints/best.pt"), key=lambda q: q.stat().st_mtime)
    if not candidates:
        raise CheckpointError(f"no checkpoint: neither {PAPER_CHECKPOINT} nor any {runs_dir}/*/checkpoints/best.pt "
                              "exists (train one with `depthnav train`, or pass --checkpoint)")
    return candidates[-1]


def summarize(results: list[EpisodeResult], meta: dict[str, Any]) -> dict[str, Any]:
    """The eval report (every key the README and JSON promise)."""
    n = len(results)
    outcomes = [r.outcome for r in results]
    wins = outcomes.count("success")
    successful = [r for r in results if r.outcome == "success"]
    by_class = {c: 0 for c in (*OBSTACLE_CLASSES, WALL)}
    by_surface = {s: 0 for s in GRID_CHARS.values()}  # normal, dark, reflective
    for r in results:
        if r.outcome == "collision":
            by_class[r.hit_class or WALL] += 1
            by_surface[r.hit_surface or "normal"] += 1
    lo, hi = wilson_interval(wins, n)
    return {
        **meta,
        "episodes": n,
        "success_rate": wins / n,
        "success_ci95": [lo, hi],
        "collision_rate": outcomes.count("collision") / n,
        # no collision before the goal or the time limit: what a roaming policy is trained for
        "survival_rate": 1 - outcomes.count("collision") / n,
        "collisions_by_class": by_class,
        "collisions_by_surface": by_surface,
        "timeout_rate": outcomes.count("timeout") / n,
        "missed_rate": outcomes.count("missed") / n,  # task.stop_radius_m: stopped on its pose, off the goal disk
        "mean_nav_time_s": float(np.mean([r.nav_time_s for r in successful])) if successful else None,
        "mean_path_length_m": float(np.mean([r.path_length_m for r in results])),
        "mean_abs_angular_velocity": float(np.mean([r.mean_abs_w for r in results])),
        "spin_rate": float(np.mean([r.spun for r in results])),
        # pointgoal: SPL over every episode (a failure counts 0), and the mean shortest path
        "spl": float(np.mean([r.spl for r in results])) if results and results[0].spl is not None else None,
        "mean_geodesic_m": float(np.mean([r.geodesic_m for r in results])) if results and results[0].spl is not None else None,
        # generated worlds: outcomes per layout family (where a policy fails)
        "by_family": {f: {o: sum(r.outcome == o for r in results if r.family == f)
                          for o in ("success", "collision", "timeout", "missed")}
                      for f in sorted({r.family for r in results if r.family})},
        "failures": failures(results),
    }


TURNING_V = 0.05  # m/s: a collision at a lower speed happened turning in place; below -TURNING_V, reversing
DETOURS = (1.2, 1.6)  # shortest path over straight line: near-straight, a detour, a long way round
STOOD_S = 10.0  # a failure "stood still" when the robot was held still this long at some point of its episode


def failures(results: list[EpisodeResult]) -> dict[str, Any]:
    """Where a policy fails, by situation: collisions driving, turning in place or reversing; for pointgoal also
    timeouts by the shortest path left (stopped short of the goal, or trapped far from it) and success by the detour the
    layout asks (shortest path over straight line from the spawn); and the failures in which the robot stood
    still for STOOD_S or more (a policy stuck on an unchanging frame)."""
    hits = [r for r in results if r.outcome == "collision" and r.last_command is not None]
    out: dict[str, Any] = {"collisions_turning_in_place": sum(abs(r.last_command[0]) < TURNING_V for r in hits),
                           "collisions_driving": sum(r.last_command[0] >= TURNING_V for r in hits),
                           "collisions_reversing": sum(r.last_command[0] <= -TURNING_V for r in hits),
                           "failures_after_standing_still": {
                               kind: sum(r.outcome == kind and r.longest_standstill_s >= STOOD_S for r in results)
                               for kind in ("collision", "timeout")}}
    if not results or results[0].geodesic_m is None:
        return out
    timeouts = [r.remaining_m for r in results if r.outcome == "timeout"]
    stuck = [d for d in timeouts if d is not None]
    # no path left to measure: the robot's centre ended nearer an obstacle than its circumscribed radius (the
    # grown map's margin), i.e. pressed against it
    out["timeouts_by_remaining_m"] = {"<1.5": sum(d < 1.5 for d in stuck), "1.5-5": sum(1.5 <= d < 5 for d in stuck),
                                      ">=5": sum(d >= 5 for d in stuck), "beside_obstacle": len(timeouts) - len(stuck)}
    bins: dict[str, list[int]] = {"<1.2": [0, 0], "1.2-1.6": [0, 0], ">=1.6": [0, 0]}
    for r in results:
        straight = math.hypot(r.goal[0] - r.spawn[0], r.goal[1] - r.spawn[1])
        detour = r.geodesic_m / max(straight, 1e-6)
        key = "<1.2" if detour < DETOURS[0] else "1.2-1.6" if detour < DETOURS[1] else ">=1.6"
        bins[key][0] += r.outcome == "success"
        bins[key][1] += 1
    out["success_by_detour"] = {k: {"success": w, "episodes": n} for k, (w, n) in bins.items()}
    return out


def override(config: RunConfig | None, items: list[str]) -> RunConfig:
    """Eval-time --set overrides of the sensor, pipeline, task, safety stop or goal map (never the network)."""
    from ..config.strictyaml import apply_overrides, build, to_dict

    data = to_dict(config) if config else {"stages": [{"name": "eval", "world": "maze", "max_steps": 1}]}
    planner = [item for item in items if item.startswith("observation.goal_map_")]  # what the goal input points at
    apply_overrides(data, planner, "--set", sections=("observation",))
    apply_overrides(data, [i for i in items if i not in planner], "--set", sections=("camera", "preprocess", "task", "safety"))
    return build(RunConfig, data, "--set")


def make_controller(kind: str, spec: EnvSpec, policy=None, stochastic: bool = False,
                    config: RunConfig | None = None) -> Controller:
    """A controller of `kind`; a learned one gets the safety stop its (possibly overridden) config asks for."""
    from ..envs.baselines import Bug2, DepthMapPursuit, GoalFieldExpert, MapPlanner, ReactiveController
    from ..rl.export import OnnxActor

    if kind == "learned":
        actor = policy if stochastic else OnnxActor(policy)  # the means in ONNX Runtime: the same actions, faster
        return controller_for(actor, config, stochastic) if config else LearnedController(actor, stochastic)
    if kind == "reactive":
        return ReactiveController(spec.camera, spec.preprocess, spec.task)
    if kind == "expert":
        return GoalFieldExpert(spec.task)
    if kind == "bug2":
        return Bug2(spec.camera, spec.preprocess, spec.task)
    if kind == "depthmap":
        return DepthMapPursuit(spec.camera, spec.preprocess, spec.task, safety=safety_stop(config) if config else None,
                               mixed_step=spec.observation.goal_map_mixed_step)
    return MapPlanner(spec.task)


