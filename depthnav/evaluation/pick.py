"""pick: which of several policies to ship, decided on validation episodes only.

Every candidate (typically the students of several distillation seeds) drives the same seeded episodes; the
best (highest success, then fewest collisions, then the first given) is copied to the output file. Held-out
worlds (`unseen`, `procedural:test`) are refused: a pick made on them would tune on the figures they report.
With `safety.*` overrides every candidate drives behind that safety stop, and the copy carries it in its
stored config (the weights and everything else unchanged), so eval and export of the picked file apply it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

from ..config.strictyaml import apply_overrides, build, to_dict
from ..config.schema import RunConfig
from ..errors import ConfigError
from ..rl import checkpoint as ckpt
from ..files import atomic_write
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


def with_safety(config: RunConfig, overrides: list[str]) -> RunConfig:
    """The config with `safety.*` KEY=VALUE overrides (nothing else may change: the pick ships the weights as trained)."""
    data = to_dict(config)
    apply_overrides(data, overrides, "--set", sections=("safety",))
    return build(RunConfig, data, "--set")


def pick(checkpoints: list[Path], out: Path, world: str, episodes: int, seed: int, workers: int, sim: str,
         time_limit_s: float, progress: Callable[[Path], None] | None = None, overrides: list[str] = ()
         ) -> dict[str, Any]:
    """Evaluate each checkpoint on the same episodes, copy the best to `out` atomically; the reports and the pick."""
    check_pick_world(world)
    if out.resolve() in {c.resolve() for c in checkpoints}:
        raise ConfigError(f"--out {out}: is one of the candidates; pick writes a new file")
    loaded = []  # every file and override checked before any episode runs
    for path in checkpoints:
        policy, config, _ = load_policy(path)
        loaded.append((path, policy, with_safety(config, list(overrides))))
    reports = []
    for path, policy, config in loaded:
        if progress:
            progress(path)
        spec = eval_spec(config, world, time_limit_s, sim)
        # the actor's means in ONNX Runtime: the same episodes as the torch policy, a third faster (docs/results.md)
        results, timing = evaluate(spec, controller_for(OnnxActor(policy), config), episodes, seed, workers=workers)
        report = summarize(results, {"checkpoint": str(path), "world": world, "seed": seed, "sim": sim,
                                     "overrides": list(overrides), **timing})
        reports.append({**report, "per_episode": results_json(results)})  # every episode, as eval --json writes them
    best = min(range(len(reports)), key=lambda i: (-reports[i]["success_rate"], reports[i]["collision_rate"], i))
    if overrides:
        data = {k: v for k, v in ckpt.load(checkpoints[best]).items() if k not in ("schema", "version", "versions")}
        ckpt.save(out, {**data, "config": to_dict(loaded[best][2])})
    else:
        data = checkpoints[best].read_bytes()
        atomic_write(out, lambda f: f.write(data))
    return {"world": world, "episodes": episodes, "seed": seed, "picked": str(checkpoints[best]), "out": str(out),
            "overrides": list(overrides), "candidates": reports}
