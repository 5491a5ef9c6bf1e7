"""Soak: a trained policy driven for millions of env steps on the fast backend, a new generated world at every
episode, in worker processes: no crash, and resident memory flat after warm-up (what a long training run or a
robot's day asks of the env, the pipeline, the safety stop and the policy).

The steps are cut into chunks; each worker keeps one env and one controller across its chunks and reports, after
each, the steps and episodes it drove and its resident set size (VmRSS). Growth is the largest RSS after warm-up
(the first tenth of a worker's chunks) over its RSS at the end of warm-up, per worker.
"""

from __future__ import annotations

import math
import os
import time
from pathlib import Path
from typing import Any, Callable

from ..envs.episodes import controller_for, eval_spec, run_episode
from ..envs.workers import map_in_workers
from ..files import save_figure
from ..rl.checkpoint import load_policy

WORLD = "procedural:train"
WARMUP_FRACTION = 0.1
_WORKER: dict[str, Any] = {}


def rss_mb() -> float:
    """This process's resident set size in MB (Linux /proc; elsewhere the peak, from getrusage)."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _init(spec, controller) -> None:
    import torch

    torch.set_num_threads(1)
    _WORKER.update(env=spec.make(), controller=controller)


def _chunk(job: tuple[int, int]) -> dict[str, Any]:
    """Whole episodes (seeds index x 100,000 + k: a new world each) until `steps` env steps are driven."""
    index, steps = job
    env, controller = _WORKER["env"], _WORKER["controller"]
    done = episodes = 0
    outcomes: dict[str, int] = {}
    while done < steps:
        result = run_episode(env, controller, index * 100_000 + episodes)
        done += result.steps
        episodes += 1
        outcomes[result.outcome] = outcomes.get(result.outcome, 0) + 1
    return {"chunk": index, "pid": os.getpid(), "steps": done, "episodes": episodes, "outcomes": outcomes,
            "rss_mb": rss_mb()}


def soak(checkpoint: Path, steps: int, workers: int, chunk_steps: int = 25_000,
         progress: Callable[[dict, dict], None] | None = None) -> dict[str, Any]:
    """Drive `steps` env steps of the policy behind its stored safety stop; the report (see the module doc).
    progress(row, report so far) after every chunk, so a long soak's figures are kept as it goes."""
    policy, config, _ = load_policy(checkpoint)
    spec = eval_spec(config, WORLD, 180.0, "fast")
    jobs = [(i, min(chunk_steps, steps - i * chunk_steps)) for i in range(math.ceil(steps / chunk_steps))]
    started, rows = time.perf_counter(), []
    meta = {"checkpoint": str(checkpoint), "world": WORLD, "sim": "fast", "workers": workers, "planned_steps": steps}
    for row in map_in_workers(_chunk, jobs, workers, "a soak worker", _init, (spec, controller_for(policy, config)),
                              doing=lambda job: f"chunk {job[0]}"):
        row["elapsed_s"] = round(time.perf_counter() - started, 1)
        rows.append(row)
        if progress:
            progress(row, summarize(rows, meta, time.perf_counter() - started))
    return summarize(rows, meta, time.perf_counter() - started)


def summarize(rows: list[dict[str, Any]], meta: dict[str, Any], wall: float) -> dict[str, Any]:
    """The report of the chunks so far."""
    per_worker = {}
    for pid in sorted({r["pid"] for r in rows}):
        series = [r["rss_mb"] for r in rows if r["pid"] == pid]
        warm = max(1, math.ceil(WARMUP_FRACTION * len(series)))
        base = series[warm - 1]
        per_worker[str(pid)] = {"chunks": len(series), "rss_mb_after_warmup": round(base, 1),
                                "rss_mb_max_after_warmup": round(max(series[warm - 1:]), 1),
                                "rss_mb_last": round(series[-1], 1),
                                "growth_after_warmup": round(max(series[warm - 1:]) / base - 1, 4)}
    outcomes: dict[str, int] = {}
    for r in rows:
        for k, v in r["outcomes"].items():
            outcomes[k] = outcomes.get(k, 0) + v
    return {**meta, "steps": sum(r["steps"] for r in rows), "episodes": sum(r["episodes"] for r in rows),
            "outcomes": outcomes, "wall_s": round(wall, 1), "env_steps_per_s": round(sum(r["steps"] for r in rows) / wall),
            "max_growth_after_warmup": max(w["growth_after_warmup"] for w in per_worker.values()),
            "per_worker": per_worker, "chunks": rows}


def soak_png(report: dict[str, Any], out: Path) -> None:
    """Each worker's resident memory against the env steps driven."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.6), dpi=110)
    for pid in report["per_worker"]:
        rows = [r for r in report["chunks"] if str(r["pid"]) == pid]
        steps = [sum(r["steps"] for r in report["chunks"][: report["chunks"].index(row) + 1]) for row in rows]
        ax.plot([s / 1e6 for s in steps], [r["rss_mb"] for r in rows], ".-", label=f"worker pid {pid}")
    ax.set_xlabel("env steps driven, all workers (millions)")
    ax.set_ylabel("resident memory (MB)")
    ax.set_ylim(bottom=0)
    ax.set_title(f"soak: {report['steps']:,} steps, {report['episodes']:,} episodes, a new world each; "
                 f"growth after warm-up {report['max_growth_after_warmup']:.1%}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    try:
        save_figure(fig, out)
    finally:
        plt.close(fig)
