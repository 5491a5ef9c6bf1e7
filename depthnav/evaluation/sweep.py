"""depthnav sweep: a grid of settings x seeds, each trial an ordinary resumable `train` run (or, with
`kind: distill`, a `distill` run) plus its `eval`, on Ray.

Why Ray core (tasks) and not Ray Tune: a trial here is already a complete program with its own
checkpointing, resume and stop rules (the curriculum's), and its result is an evaluation after
training, not a metric stream to schedule on. Tune would add a second checkpoint and trial-state
system beside the project's; tasks add nothing but placement. `ray.init()` starts a local Ray
(no dashboard) by default; `--address` (or RAY_ADDRESS) joins a cluster. On a cluster the output
folder must be on storage every node sees (a shared file system), as run directories are the state.

A trial's folder is OUT/<row>/seed<N>/: `run/` (the train run directory), `started.json` (host,
process and Ray node of its latest attempt) and `trial.json` (written last, when its evaluation is done). A sweep started again skips trials with a trial.json, resumes
those with a checkpoint (`depthnav resume`, exact) and starts the others; a failing trial is
reported with its error and the others go on. Results: OUT/sweep.json, sweep.md and sweep.png
(success per row and eval world, mean over seeds with a 95% t-interval).
"""

from __future__ import annotations

import json
import math
import os
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..config.distill import load_distill_config
from ..config.schema import load_run_config
from ..config.sweep import SweepConfig
from ..files import save_figure, write_json


@dataclass(frozen=True)
class Trial:
    row: str
    seed: int
    overrides: tuple[str, ...]

    @property
    def key(self) -> str:
        return f"{self.row}/seed{self.seed}"


def trials(config: SweepConfig) -> list[Trial]:
    """Seed-major: every row's first seed comes first, so a sweep stopped early still has a whole table."""
    return [Trial(row.name, seed, row.set) for seed in config.seeds for row in config.rows]


def trial_dir(out: Path, trial: Trial) -> Path:
    return out / trial.row / f"seed{trial.seed}"


def run_trial(config: SweepConfig, trial: Trial, out: str) -> dict:
    """One trial, start to end, in this process: train (or resume, or skip when trained), then evaluate each
    world. Returns the trial's record, also written as trial.json; an exception becomes an error record."""
    import socket

    folder = trial_dir(Path(out), trial)
    folder.mkdir(parents=True, exist_ok=True)
    record = {"row": trial.row, "seed": trial.seed, "host": socket.gethostname(), "pid": os.getpid(),
              "node": _node_id()}
    write_json(folder / "started.json", record)  # where the trial runs (or ran last): host, process, Ray node
    started = time.perf_counter()
    try:
        record.update(_train_and_eval(config, trial, folder))
        record["status"] = "done"
    except BaseException as exc:  # noqa: BLE001 - a trial's failure is its result, the sweep goes on
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}".splitlines()[0],
                      traceback=traceback.format_exc(limit=5))
    record["wall_s"] = time.perf_counter() - started
    if record["status"] == "done":
        write_json(folder / "trial.json", record)
    return record


def _train_and_eval(config: SweepConfig, trial: Trial, folder: Path) -> dict:
    from ..rl.checkpoint import load_policy
    from .evaluate import controller_for, eval_spec, evaluate, summarize

    run_dir = folder / "run"
    workers = max(1, int(config.cpus_per_trial))
    record, policy_file = (_distill if config.kind == "distill" else _train)(config, trial, run_dir, workers)
    policy, run_config, _ = load_policy(policy_file)
    evals = {}
    for world in config.eval.worlds:
        spec = eval_spec(run_config, world, config.eval.time_limit_s)
        results, timing = evaluate(spec, controller_for(policy, run_config), config.eval.episodes, _eval_seed(world), workers=workers)
        report = summarize(results, {"world": world, **timing})
        evals[world] = {k: report[k] for k in ("success_rate", "success_ci95", "collision_rate", "timeout_rate")}
    return {**record, "eval": evals}


def _train(config: SweepConfig, trial: Trial, run_dir: Path, workers: int) -> tuple[dict, Path]:
    """Train (or resume, or skip when trained) the trial's run; its record and the checkpoint to evaluate."""
    from ..rl import train as training

    summary_file = run_dir / "summary.json"
    trained = summary_file.exists() and _complete(json.loads(summary_file.read_text()))
    resumed = False
    if not trained:
        if (run_dir / "checkpoints" / "latest.pt").exists():
            training.resume(run_dir, lambda r: None)
            resumed = True
        else:
            run_config = load_run_config(Path(config.curriculum), [*trial.overrides, f"ppo.workers={workers}"], trial.seed)
            training.start(run_config, run_dir, config.max_steps, True, lambda r: None)
    summary = json.loads(summary_file.read_text())
    stages = load_run_config(Path(config.curriculum), list(trial.overrides), trial.seed).stages
    record = {"resumed": resumed, "steps": summary["steps"], "episodes": summary["episodes"],
              "converged_stages": sum(bool(s.get("converged")) for s in summary["stages"]), "stages": len(stages)}
    return record, run_dir / "checkpoints" / f"{config.eval.checkpoint}.pt"


def _distill(config: SweepConfig, trial: Trial, run_dir: Path, workers: int) -> tuple[dict, Path]:
    """Distil (or resume, or skip when done) the trial's student; its record and the student to evaluate
    (student.pt, the best round on validation; latest.pt with eval.checkpoint: latest)."""
    from ..rl.distill import distill, resume_distill

    summary_file = run_dir / "summary.json"
    resumed = not summary_file.exists() and (run_dir / "config.yaml").exists()
    if resumed:
        resume_distill(run_dir, lambda r: None)
    elif not summary_file.exists():
        distill_config = load_distill_config(Path(config.curriculum), [*trial.overrides, f"workers={workers}"], trial.seed)
        distill(distill_config, run_dir, True, lambda r: None)
    rounds = json.loads(summary_file.read_text())["rounds"]
    record = {"resumed": resumed, "steps": rounds[-1]["frames"], "episodes": sum(r["episodes"] for r in rounds),
              "best_round": max(rounds, key=lambda r: r["val_success"])["round"]}
    return record, run_dir / ("latest.pt" if config.eval.checkpoint == "latest" else "student.pt")


def _complete(summary: dict) -> bool:
    return bool(summary.get("finished")) or (summary.get("max_steps") is not None and summary["steps"] >= summary["max_steps"])


def _eval_seed(world: str) -> int:
    """The seeds depthnav eval uses: 10000.. on named worlds and the test split, 0.. on validation."""
    return 0 if world == "procedural:validation" else 10_000


def _node_id() -> str | None:
    try:
        import ray

        return ray.get_runtime_context().get_node_id() if ray.is_initialized() else None
    except Exception:  # noqa: BLE001 - outside Ray
        return None


# -- the sweep --------------------------------------------------------------------------------------------
def sweep(config: SweepConfig, out: Path, address: str | None, progress: Callable[[dict], None],
          run: bool = True) -> dict:
    """Run every unfinished trial as a Ray task (none with run=False: a report of a sweep under way or
    stopped); aggregate every finished one. Returns the aggregate."""
    import ray

    out.mkdir(parents=True, exist_ok=True)
    todo = [t for t in trials(config) if not (trial_dir(out, t) / "trial.json").exists()]
    records = {t.key: json.loads((trial_dir(out, t) / "trial.json").read_text())
               for t in trials(config) if t not in todo}
    counts = {"done": len(records), "running": 0, "failed": 0, "total": len(trials(config))}
    progress(dict(counts))
    if todo and run:
        address = address or os.environ.get("RAY_ADDRESS")
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(include_dashboard=False, log_to_driver=False)
        try:
            task = ray.remote(num_cpus=config.cpus_per_trial, max_retries=0)(run_trial)
            started = time.time()
            pending = {task.remote(config, t, str(out.resolve())): t for t in todo}

            def count_pending() -> None:
                """running: a pending trial that wrote started.json in this sweep; the rest wait for CPUs."""
                counts["running"] = sum(_started_since(trial_dir(out, t), started) for t in pending.values())
                counts["queued"] = len(pending) - counts["running"]

            while pending:
                before = (counts["running"], counts.get("queued"))
                count_pending()
                if (counts["running"], counts["queued"]) != before:
                    progress(dict(counts))
                ready, _ = ray.wait(list(pending), num_returns=1, timeout=5.0)
                if not ready:
                    continue
                trial = pending.pop(ready[0])
                try:
                    record = ray.get(ready[0])
                except Exception as exc:  # noqa: BLE001 - the task's process died (a node went away)
                    record = {"row": trial.row, "seed": trial.seed, "status": "failed",
                              "error": f"{type(exc).__name__}: {exc}".splitlines()[0]}
                records[trial.key] = record
                count_pending()
                counts["done" if record["status"] == "done" else "failed"] += 1
                progress({**counts, "last": trial.key, "last_status": record["status"], "error": record.get("error")})
        except KeyboardInterrupt:  # Ctrl-C or SIGTERM: the finished trials' report, then stop (the CLI says how to go on)
            write_reports(aggregate_records(config, records), out)
            raise
        finally:
            ray.shutdown()
    aggregate = aggregate_records(config, records)
    write_reports(aggregate, out)
    return aggregate


def _started_since(folder: Path, since: float) -> bool:
    stamp = folder / "started.json"
    try:
        return stamp.stat().st_mtime >= since
    except FileNotFoundError:
        return False


def _interval(values: list[float], high: float = math.inf) -> tuple[float, float, float]:
    """Mean and 95% t-interval across seeds (a single seed: no interval), cut to [0, high]: with two or three
    seeds the t-interval of a rate can reach past 0 and 1, which no rate can."""
    from scipy import stats

    mean = float(np.mean(values))
    if len(values) < 2:
        return mean, mean, mean
    half = float(stats.t.ppf(0.975, len(values) - 1) * np.std(values, ddof=1) / math.sqrt(len(values)))
    return mean, max(0.0, mean - half), min(high, mean + half)


def aggregate_records(config: SweepConfig, records: dict[str, dict]) -> dict:
    rows = []
    for row in config.rows:
        done = [records[f"{row.name}/seed{s}"] for s in config.seeds
                if records.get(f"{row.name}/seed{s}", {}).get("status") == "done"]
        failed = [records[f"{row.name}/seed{s}"] for s in config.seeds
                  if records.get(f"{row.name}/seed{s}", {}).get("status") == "failed"]
        entry = {"row": row.name, "set": list(row.set), "seeds_done": [r["seed"] for r in done],
                 "failed": [{"seed": r["seed"], "error": r.get("error")} for r in failed], "success": {}}
        for world in config.eval.worlds:
            values = [r["eval"][world]["success_rate"] for r in done]
            if values:
                mean, lo, hi = _interval(values, high=1.0)
                entry["success"][world] = {"mean": mean, "ci95": [lo, hi], "per_seed": values}
        if done:
            mean, lo, hi = _interval([float(r["episodes"]) for r in done])
            entry["episodes"] = {"mean": mean, "ci95": [lo, hi]}
            if config.kind == "train":  # a distillation runs all its rounds: nothing converges
                entry["converged"] = f"{sum(r['converged_stages'] == r['stages'] for r in done)}/{len(done)}"
        rows.append(entry)
    return {"curriculum": config.curriculum, "seeds": list(config.seeds), "max_steps": config.max_steps,
            "eval": {"worlds": list(config.eval.worlds), "episodes": config.eval.episodes,
                     "checkpoint": config.eval.checkpoint},
            "rows": rows, "wall_s_per_trial": _median([r.get("wall_s") for r in records.values()])}


def _median(values: list) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else None


def write_reports(aggregate: dict, out: Path) -> None:
    """sweep.json, sweep.md (a markdown table) and sweep.png (rows x success with intervals)."""
    write_json(out / "sweep.json", aggregate)
    worlds = aggregate["eval"]["worlds"]
    lines = [f"| row | seeds | {' | '.join(f'success on {w}' for w in worlds)} | episodes | converged |",
             "|---" * (4 + len(worlds)) + "|"]
    for r in aggregate["rows"]:
        cells = []
        for w in worlds:
            s = r["success"].get(w)
            cells.append("n/a" if s is None else f"{s['mean']:.0%} (1 seed)" if len(s["per_seed"]) < 2
                         else f"{s['mean']:.0%} ({s['ci95'][0]:.0%}-{s['ci95'][1]:.0%})")
        episodes = "n/a" if r.get("episodes") is None else f"{r['episodes']['mean']:.0f}"
        lines.append(f"| {r['row']} | {len(r['seeds_done'])} | {' | '.join(cells)} | {episodes} | "
                     f"{r.get('converged', 'n/a')} |")
    (out / "sweep.md").write_text("\n".join(lines) + "\n")
    from .plots import plt

    fig, ax = plt.subplots(figsize=(1.6 + 1.4 * len(aggregate["rows"]), 3.6), dpi=100)
    width = 0.8 / len(worlds)
    for k, w in enumerate(worlds):
        xs, means, errs = [], [], [[], []]
        for i, r in enumerate(aggregate["rows"]):
            s = r["success"].get(w)
            if s is None:
                continue
            xs.append(i + (k - (len(worlds) - 1) / 2) * width)
            means.append(s["mean"])
            errs[0].append(s["mean"] - s["ci95"][0])
            errs[1].append(s["ci95"][1] - s["mean"])
        ax.bar(xs, means, width, yerr=errs, capsize=3, label=w)
    ax.set_xticks(range(len(aggregate["rows"])), [r["row"] for r in aggregate["rows"]], rotation=20)
    ax.set_ylim(0, 1)
    ax.set_ylabel("success rate")
    ax.set_title(f"sweep: mean of {len(aggregate['seeds'])} seeds, 95% t-interval")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, out / "sweep.png")
    plt.close(fig)
