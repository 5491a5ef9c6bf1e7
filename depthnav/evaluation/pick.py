"""pick: which of several policies to ship, decided on validation episodes only.

Every candidate (typically the students of several distillation seeds) drives the same seeded episodes; the
best (highest success, then fewest collisions, then the first given) is copied to the output file. Held-out
worlds (`unseen`, `procedural:test`) are refused: a pick made on them would tune on the figures they report.
With `safety.*` overrides every candidate drives behind that safety stop, and the copy carries it in its
stored config (the weights and everything else unchanged), so eval and export of the picked file apply it.
Every finished evaluation is kept beside the output (`OUT.pick-reports.json`, keyed by the file's sha256 and the
episodes' settings): a pick run again after an interruption, or with more candidates, drives only what is new.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable

from ..config.strictyaml import apply_overrides, build, to_dict
from ..config.schema import RunConfig
from ..errors import ConfigError, first_line
from ..rl import checkpoint as ckpt
from ..files import atomic_write, write_json
from ..rl.checkpoint import load_policy
from ..rl.export import OnnxActor
from ..config.world_names import check_world, is_held_out
from .evaluate import controller_for, eval_spec, evaluate, results_json, summarize



def check_pick_world(world: str) -> None:
    """A training or validation world; a held-out one is a ConfigError."""
    if is_held_out(world):
        raise ConfigError(f"--world {world}: held-out worlds are evaluated, never picked on; "
                          "use procedural:validation (or a training world)")
    check_world(world)


def reports_path(out: Path) -> Path:
    """Where a pick keeps its finished evaluations: beside its output."""
    return out.with_name(f"{out.stem}.pick-reports.json")


def _saved_reports(path: Path) -> list[dict[str, Any]]:
    """The evaluations an earlier pick into the same output finished ([] if none)."""
    if not path.exists():
        return []
    try:
        saved = json.loads(path.read_text(encoding="utf-8"))["reports"]
        if not all(isinstance(r["key"], dict) and isinstance(r["report"], dict) for r in saved):
            raise TypeError("an entry without key and report")
        return saved
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError) as exc:
        reason = first_line(exc)
        raise ConfigError(f"{path}: not a pick's saved reports ({reason}); remove it to drive every candidate again"
                          ) from None


ALIGN = "observation.goal_map_align"  # how the goal map reads the pose: a deploy setting, not the network's


def with_safety(config: RunConfig, overrides: list[str]) -> RunConfig:
    """The config with `safety.*` KEY=VALUE overrides and observation.goal_map_align (nothing else may change: the
    pick ships the weights as trained)."""
    data = to_dict(config)
    align = [item for item in overrides if item.startswith(ALIGN + "=")]
    apply_overrides(data, align, "--set", sections=("observation",))
    apply_overrides(data, [item for item in overrides if item not in align], "--set", sections=("safety",))
    return build(RunConfig, data, "--set")


def pick(checkpoints: list[Path], out: Path, world: str, episodes: int, seed: int, workers: int, sim: str,
         time_limit_s: float, progress: Callable[[Path], None] | None = None, overrides: list[str] = (),
         finalists: int = 0, confirm_episodes: int = 0) -> dict[str, Any]:
    """Evaluate each checkpoint on the same episodes, copy the best to `out` atomically; the reports and the pick.
    With finalists K and confirm_episodes N, the best K drive N further episodes (seeds after the first ones) and
    the pick is the best of them there: the first round's winner of many is an optimistic draw, the confirmation
    an independent one."""
    check_pick_world(world)
    if out.resolve() in {c.resolve() for c in checkpoints}:
        raise ConfigError(f"--out {out}: is one of the candidates; pick writes a new file")
    if bool(finalists) != bool(confirm_episodes):
        raise ConfigError("--finalists and --confirm-episodes go together (the finalists drive the confirmation)")
    loaded = []  # every file and override checked before any episode runs
    for path in checkpoints:
        policy, config, _ = load_policy(path)
        loaded.append((path, policy, with_safety(config, list(overrides)), ckpt.sha256(path)))
    saved_path = reports_path(out)
    saved = _saved_reports(saved_path)

    def run(i: int, first_seed: int, n: int) -> dict[str, Any]:
        path, policy, config, sha = loaded[i]
        key = {"sha256": sha, "world": world, "seed": first_seed, "episodes": n, "sim": sim,
               "time_limit_s": time_limit_s, "overrides": list(overrides)}
        for entry in saved:
            if entry["key"] == key:  # the same file on the same episodes: its report stands
                return {**entry["report"], "checkpoint": str(path)}
        if progress:
            progress(path)
        spec = eval_spec(config, world, time_limit_s, sim)
        # the actor's means in ONNX Runtime: the same episodes as the torch policy, a third faster (docs/results.md)
        results, timing = evaluate(spec, controller_for(OnnxActor(policy), config), n, first_seed, workers=workers)
        report = summarize(results, {"checkpoint": str(path), "world": world, "seed": first_seed, "sim": sim,
                                     "overrides": list(overrides), **timing})
        report = {**report, "per_episode": results_json(results)}  # every episode, as eval --json writes them
        saved.append({"key": key, "report": report})
        write_json(saved_path, {"reports": saved})
        return report

    def ranked(reports: list[dict[str, Any]], among: list[int]) -> list[int]:
        """Candidates `among` (reports[k] is among[k]'s), best first: success, then fewest collisions, then order."""
        pairs = sorted(zip(among, reports), key=lambda p: (-p[1]["success_rate"], p[1]["collision_rate"], p[0]))
        return [i for i, _ in pairs]

    everyone = list(range(len(loaded)))
    reports = [run(i, seed, episodes) for i in everyone]
    order = ranked(reports, everyone)
    confirmation: list[dict[str, Any]] = []
    if finalists:
        top = order[:finalists]
        confirmation = [run(i, seed + episodes, confirm_episodes) for i in top]
        best = ranked(confirmation, top)[0]
    else:
        best = order[0]
    if overrides:
        data = {k: v for k, v in ckpt.load(checkpoints[best]).items() if k not in ("schema", "version", "versions")}
        ckpt.save(out, {**data, "config": to_dict(loaded[best][2])})
    else:
        data = checkpoints[best].read_bytes()
        atomic_write(out, lambda f: f.write(data))
    return {"world": world, "episodes": episodes, "seed": seed, "picked": str(checkpoints[best]), "out": str(out),
            "overrides": list(overrides), "candidates": reports, "finalists": finalists,
            "confirm_episodes": confirm_episodes, "confirmation": confirmation}
