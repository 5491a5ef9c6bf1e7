"""The `depthnav` command line: parse, load config, call the library, print. The exit codes are common.py's;
the ROS 2 commands are ros2.py's."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import Annotated, Callable, Optional

import typer

from ..errors import ConfigError, TrainingDiverged, WorkerFailed, WriteFailed
from ..files import write_json
from .common import check_sim, cli_errors, console, err, print_report, stopped, task_overrides

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Depth-only robot navigation learned by PPO: train, resume, eval, distill, pick, hard-worlds, sweep, ssim-check, bench, export, world, ros2.")


def _training_display():
    """Two lines, each under 80 columns: stage, steps, elapsed and ETA; then the stage's figures."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn
    from rich.text import Text

    class TwoLines(Progress):
        def get_renderables(self):
            yield self.make_tasks_table(self.tasks)
            for task in self.tasks:
                yield Text("  " + task.fields.get("info", ""), no_wrap=True, overflow="ellipsis")

    return TwoLines(TextColumn("[bold]{task.description}"), BarColumn(bar_width=12),
                    TextColumn("{task.completed:,}/{task.total:,}"), TimeElapsedColumn(), TextColumn("ETA"),
                    TimeRemainingColumn(), console=console, disable=not console.is_terminal)


def _run_training(run: Callable, run_dir: Path, config_total: int | None) -> None:
    """Drive a train or resume call with a rich progress display; Ctrl-C keeps the checkpoint."""
    progress = _training_display()
    task = progress.add_task("starting", total=config_total, info="")

    def report(r: dict) -> None:
        progress.update(task, completed=r["step"],
                        description=f"stage {r['stage_index'] + 1} {r['stage'][:14]}",
                        info=f"{r['episodes']} episodes  {r['steps_per_s']:.0f} steps/s  return {r['mean_return']:.1f}  "
                             f"collisions {r['collision_rate']:.0%}")
        if not console.is_terminal:
            console.print(f"stage {r['stage']}: step {r['step']}, episodes {r['episodes']}, "
                          f"{r['steps_per_s']:.0f} steps/s, mean return {r['mean_return']:.2f}, "
                          f"collision rate {r['collision_rate']:.2f}", highlight=False)

    try:
        with progress:
            run(report)
    except KeyboardInterrupt as exc:
        what, code = stopped(exc)
        err.print(f"{what}: the run is checkpointed in {run_dir}/checkpoints/latest.pt; "
                  f"continue with: depthnav resume {run_dir}", highlight=False)
        raise typer.Exit(code) from None
    except (TrainingDiverged, WorkerFailed, WriteFailed) as exc:
        err.print(f"training stopped: {exc}; the last checkpoint is kept in {run_dir}/checkpoints/latest.pt; "
                  f"continue with: depthnav resume {run_dir}", markup=False, highlight=False)
        raise typer.Exit(1) from None
    made = [name for name in ("metrics.csv", "summary.json", "checkpoints/") if (run_dir / name).exists()]
    made += ["learning curves"] if any(run_dir.glob("learning_curve_*.png")) else []
    console.print(f"run finished: {run_dir} ({', '.join(made)})")


def _total_steps(config, max_steps: int | None) -> int | None:
    budget = [s.max_steps for s in config.stages]
    total = None if None in budget else sum(budget)
    if max_steps is not None:
        total = max_steps if total is None else min(total, max_steps)
    return total


@app.command()
@cli_errors
def train(
    curriculum: Annotated[Path, typer.Argument(help="curriculum YAML (e.g. curricula/paper.yaml)")],
    run_dir: Annotated[Optional[Path], typer.Option("--run-dir", help="run directory (default runs/<curriculum>-seed<N>)")] = None,
    seed: Annotated[Optional[int], typer.Option(help="run seed (overrides the file's)")] = None,
    workers: Annotated[Optional[int], typer.Option(help="worker processes (default: the file's, else one per core)")] = None,
    max_steps: Annotated[Optional[int], typer.Option("--max-steps", help="stop the whole run after this many env steps")] = None,
    set_: Annotated[Optional[list[str]], typer.Option("--set", help="override a config key: KEY.PATH=VALUE")] = None,
    force: Annotated[bool, typer.Option(help="start over in an existing run directory")] = False,
    init: Annotated[Optional[Path], typer.Option(help="start from this checkpoint's policy weights (same network)")] = None,
) -> None:
    """Train a policy through a curriculum's stages with PPO."""
    from ..config.schema import load_run_config
    from ..rl import train as training

    overrides = list(set_ or []) + ([f"ppo.workers={workers}"] if workers is not None else [])
    config = load_run_config(curriculum, overrides, seed)
    if max_steps is not None and max_steps < 1:
        raise typer.BadParameter("must be >= 1", param_hint="--max-steps")
    run_dir = run_dir or Path("runs") / f"{curriculum.stem}-seed{config.seed}"
    _run_training(lambda report: training.start(config, run_dir, max_steps, force, report, init), run_dir,
                  _total_steps(config, max_steps))


@app.command()
@cli_errors
def resume(run_dir: Annotated[Path, typer.Argument(help="a run directory made by depthnav train or depthnav distill")]) -> None:
    """Continue an interrupted run exactly, to the end its train (or distill) command set."""
    from ..rl import train as training
    from ..rl.distill import is_distill_run, resume_distill

    if is_distill_run(run_dir):
        _run_distill(lambda report: resume_distill(run_dir, report), run_dir)
    else:
        _run_training(lambda report: training.resume(run_dir, report), run_dir, None)


@app.command()
@cli_errors
def distill(
    config_path: Annotated[Path, typer.Argument(help="distillation YAML (e.g. curricula/student-early.yaml)")],
    run_dir: Annotated[Optional[Path], typer.Option("--run-dir", help="output directory (default runs/<file>-seed<N>)")] = None,
    force: Annotated[bool, typer.Option(help="start over in an existing run directory")] = False,
    teacher: Annotated[Optional[Path], typer.Option(help="teacher checkpoint, or 'expert' (overrides the file's)")] = None,
    seed: Annotated[Optional[int], typer.Option(help="distillation seed (overrides the file's)")] = None,
    set_: Annotated[Optional[list[str]], typer.Option("--set", help="override a key of the file: KEY.PATH=VALUE")] = None,
) -> None:
    """DAgger: distil a ranges teacher (or the map expert) into the paper's depth CNN; student.pt is the best
    round on validation."""
    from dataclasses import replace

    from ..config.distill import load_distill_config
    from ..rl.distill import distill as run

    config = load_distill_config(config_path, list(set_ or []), seed)
    if teacher is not None:
        config = replace(config, teacher=str(teacher))
    run_dir = run_dir or Path("runs") / f"{config_path.stem}-seed{config.seed}"
    _run_distill(lambda report: run(config, run_dir, force, report), run_dir)


def _run_distill(run: Callable, run_dir: Path) -> None:
    """Drive a distill or its resume, a line per round; Ctrl-C keeps the finished rounds."""
    def report(row: dict) -> None:
        console.print(f"round {row['round']}: beta {row['beta']}, {row['frames']:,} frames, loss {row['loss']:.4f}, "
                      f"validation success {row['val_success']:.0%} collision {row['val_collision']:.0%} "
                      f"(collect {row['collect_s']} s, fit {row['fit_s']} s, validate {row['val_s']} s)", highlight=False)

    try:
        summary = run(report)
    except KeyboardInterrupt as exc:
        what, code = stopped(exc)
        err.print(f"{what}: the finished rounds are kept in {run_dir}; continue with: depthnav resume {run_dir}",
                  highlight=False)
        raise typer.Exit(code) from None
    except (WorkerFailed, WriteFailed) as exc:
        err.print(f"distillation stopped: {exc}; the finished rounds are kept in {run_dir}; continue with: "
                  f"depthnav resume {run_dir}", markup=False, highlight=False)
        raise typer.Exit(1) from None
    console.print(f"distilled: {run_dir}/student.pt (best validation success {summary['best_val_success']:.0%})")


@app.command("eval")
@cli_errors
def eval_(
    world: Annotated[str, typer.Option(help="world name or YAML path")] = "unseen",
    checkpoint: Annotated[Optional[Path], typer.Option(help="policy checkpoint (default checkpoints/student.pt, else checkpoints/paper.pt; with --task pointgoal checkpoints/pointgoal.pt)")] = None,
    episodes: Annotated[int, typer.Option(min=1, help="episodes (identical spawns for every policy)")] = 50,
    seed: Annotated[int, typer.Option(help="episode i uses seed + i")] = 10_000,
    policy: Annotated[str, typer.Option(help="learned | reactive | map | expert (the map planner's cost-to-go field, the DAgger expert) | bug2, depthmap (pointgoal)")] = "learned",
    stochastic: Annotated[bool, typer.Option(help="sample actions instead of using the means")] = False,
    time_limit: Annotated[float, typer.Option("--time-limit", min=1.0, help="seconds per episode")] = 180.0,
    json_path: Annotated[Optional[Path], typer.Option("--json", help="write the report as JSON")] = None,
    plot: Annotated[Optional[Path], typer.Option(help="PNG of every trajectory over the map")] = None,
    video: Annotated[Optional[Path], typer.Option(help="GIF/MP4 of the first episode: depth input and top-down view")] = None,
    replay: Annotated[Optional[Path], typer.Option(help="shadow mode: run an export on recorded frames (.npz or a rosbag2)")] = None,
    export_dir: Annotated[Optional[Path], typer.Option("--export", help="export folder for --replay")] = None,
    set_: Annotated[Optional[list[str]], typer.Option("--set", help="override the policy's camera/preprocess/task/safety config, e.g. preprocess.inpaint=false")] = None,
    workers: Annotated[int, typer.Option(min=1, help="processes to spread the episodes over (results identical to 1)")] = 1,
    sim: Annotated[str, typer.Option(help="simulation backend: pybullet (the reference) | fast (ray casting)")] = "pybullet",
    task: Annotated[Optional[str], typer.Option(help="roam (the paper's) | pointgoal (a goal point from odometry); default: the policy's")] = None,
    goal: Annotated[Optional[str], typer.Option(help="pointgoal: this goal point X,Y (metres) in every episode")] = None,
) -> None:
    """Evaluate a policy against baselines on identical episodes (or replay frames through an export)."""
    if replay is not None:
        return _replay(replay, export_dir, json_path)
    from ..evaluation import evaluate as ev
    from ..rl.checkpoint import load_policy
    from ..config.world_names import check_world

    if policy not in ("learned", "reactive", "map", "expert", "bug2", "depthmap"):
        raise typer.BadParameter(f"expected learned, reactive, map, expert, bug2 or depthmap, got '{policy}'",
                                 param_hint="--policy")
    check_sim(sim)
    check_world(world)  # unknown world: a clear error before anything runs
    model, config, source = None, None, None
    if policy == "learned" or checkpoint is not None:
        source = checkpoint or ev.default_checkpoint(task=task)
        model, config, _ = load_policy(source)
    overrides = list(set_ or []) + task_overrides(task, goal)
    trained_for = config.task.kind if config else None
    if overrides:
        config = ev.override(config, overrides)
    if model is not None and config.task.kind != trained_for:
        raise ConfigError(f"--task {config.task.kind}: {source} was trained for {trained_for}, its input has "
                          f"{'no' if trained_for == 'roam' else 'a'} goal")
    spec = ev.eval_spec(config, world, time_limit, sim)
    if policy in ("bug2", "depthmap") and spec.task.kind != "pointgoal":
        raise ConfigError(f"--policy {policy} heads for a goal: it needs --task pointgoal")
    controller = ev.make_controller(policy, spec, model, stochastic, config)
    recorder = None
    if video is not None:
        from ..evaluation.video import EpisodeRecorder

        recorder = EpisodeRecorder()
    from rich.progress import Progress

    started = time.monotonic()

    def done(i: int) -> None:
        bar.update(task, completed=i)
        if not console.is_terminal and (i % max(1, episodes // 10) == 0 or i == episodes):  # a log gets a line a tenth
            console.print(f"{policy} on {world}: {i}/{episodes} episodes, {time.monotonic() - started:.0f} s",
                          highlight=False)

    with Progress(console=console, disable=not console.is_terminal) as bar:
        task = bar.add_task(f"{policy} on {world}", total=episodes)
        results, timing = ev.evaluate(spec, controller, episodes, seed, done, recorder.on_step if recorder else None,
                                      workers)
    report = ev.summarize(results, {"policy": policy, "checkpoint": str(source) if source else None, "world": world,
                                    "seed": seed, "time_limit_s": time_limit, "stochastic": stochastic, "sim": sim,
                                    "task": spec.task.kind, "overrides": overrides, **timing})
    print_report(report)
    if json_path:
        write_json(json_path, {**report, "per_episode": ev.results_json(results)})
    if plot:
        from ..evaluation.plots import trajectories_png

        trajectories_png(world, results, plot, f"{policy} on {world}: {report['success_rate']:.0%} success of {len(results)}")
    if recorder:
        recorder.save(video)


@app.command()
@cli_errors
def pick(
    checkpoints: Annotated[list[Path], typer.Argument(help="candidate policies, e.g. the students of several seeds")],
    out: Annotated[Path, typer.Option(help="where the best candidate is copied")],
    world: Annotated[str, typer.Option(help="a validation or training world (held-out worlds are refused)")] = "procedural:validation",
    episodes: Annotated[int, typer.Option(min=1, help="episodes per candidate (the same for each)")] = 60,
    seed: Annotated[int, typer.Option(help="episode i uses seed + i")] = 0,
    workers: Annotated[int, typer.Option(min=1, help="processes per evaluation")] = 1,
    sim: Annotated[str, typer.Option(help="pybullet (the reference) | fast")] = "pybullet",
    time_limit: Annotated[float, typer.Option("--time-limit", min=1.0, help="seconds per episode")] = 180.0,
    json_path: Annotated[Optional[Path], typer.Option("--json", help="write every candidate's report and the pick")] = None,
    set_: Annotated[Optional[list[str]], typer.Option("--set", help="a safety stop (or observation.goal_map_align) for every candidate, kept in the copy's config, e.g. safety.stop_m=0.4")] = None,
    finalists: Annotated[int, typer.Option(min=0, help="the best K drive --confirm-episodes more, and the pick is the best of them there")] = 0,
    confirm_episodes: Annotated[int, typer.Option(min=0, help="the finalists' further episodes (seeds after the first ones)")] = 0,
) -> None:
    """Evaluate candidates on identical validation episodes; copy the best (success, then fewest collisions) to --out."""
    from ..evaluation.pick import pick as run

    check_sim(sim)
    with console.status("picking ..") as status:
        result = run(checkpoints, out, world, episodes, seed, workers, sim, time_limit,
                     lambda path: status.update(f"evaluating {path} on {world} ..."), set_ or [],
                     finalists, confirm_episodes)
    for stage in ("candidates", "confirmation"):
        for r in result[stage]:
            lo, hi = r["success_ci95"]
            console.print(f"{'confirmed ' if stage == 'confirmation' else ''}{r['checkpoint']}: success "
                          f"{r['success_rate']:.1%} ({lo:.1%}-{hi:.1%}) of {r['episodes']}, collisions "
                          f"{r['collision_rate']:.1%}, timeouts {r['timeout_rate']:.1%}", highlight=False)
    console.print(f"picked {result['picked']} -> {out}", highlight=False)
    if json_path:
        write_json(json_path, result)


@app.command("hard-worlds")
@cli_errors
def hard_worlds(
    report: Annotated[Path, typer.Argument(help="`depthnav eval --world procedural:train --json` report of the policy")],
    teacher: Annotated[Optional[Path], typer.Option(help="the teacher's report on the same episodes: keep the worlds it drove")] = None,
) -> None:
    """Print the training worlds a policy failed in, as a list for --set generator.replay_worlds=..."""
    from ..evaluation.mine import hard_worlds as mine

    print("[" + ", ".join(map(str, mine(report, teacher))) + "]")  # plain print: rich would wrap it for `$(...)`


def _replay(frames: Path, export_dir: Optional[Path], json_path: Optional[Path]) -> None:
    """Shadow mode: the exported model on recorded frames (.npz, or a rosbag2's depth topic), actions and latency."""
    import numpy as np

    from ..ros2.bag import is_bag, read_frames
    from ..runtime.deploy import load_frames, replay

    if export_dir is None:
        raise typer.BadParameter("--replay needs --export DIR", param_hint="--export")
    recorded, goals, poses = (read_frames(frames)[0], None, None) if is_bag(frames) else load_frames(frames)
    actions, latency = replay(export_dir, recorded, goals, poses, str(frames))
    refused = int(np.isnan(latency).sum())
    console.print(f"{len(actions)} frames through {export_dir}: latency p50 {np.nanmedian(latency):.3f} ms, "
                  f"p99 {np.nanpercentile(latency, 99):.3f} ms (preprocessing + inference)"
                  + (f"; {refused} refused (zero command)" if refused else ""))
    console.print(f"v: mean {actions[:, 0].mean():.3f} m/s [{actions[:, 0].min():.3f}, {actions[:, 0].max():.3f}]; "
                  f"w: mean {actions[:, 1].mean():.3f} rad/s [{actions[:, 1].min():.3f}, {actions[:, 1].max():.3f}]")
    if json_path:
        write_json(json_path, {"frames": len(actions), "refused": refused,
                               "latency_ms": [None if np.isnan(x) else x for x in latency.tolist()],
                               "actions": actions.tolist()})


@app.command()
@cli_errors
def sweep(
    sweep_file: Annotated[Path, typer.Argument(help="sweep YAML: base curriculum, rows of --set overrides, seeds, eval")],
    out: Annotated[Optional[Path], typer.Option(help="output folder (default sweeps/<file>)")] = None,
    address: Annotated[Optional[str], typer.Option(help="join a Ray cluster (default RAY_ADDRESS, else a local Ray)")] = None,
    report_only: Annotated[bool, typer.Option("--report-only", help="aggregate the finished trials, run none")] = False,
) -> None:
    """Seed x setting grid on Ray: each trial a resumable train run plus its eval; unfinished trials rerun."""
    from ..config.sweep import load_sweep
    from ..evaluation.sweep import sweep as run

    config = load_sweep(sweep_file)
    out = out or Path("sweeps") / sweep_file.stem

    def report(c: dict) -> None:
        line = f"trials: {c['done']} done, {c['running']} running, {c.get('queued', 0)} queued, {c['failed']} failed of {c['total']}"
        if c.get("last"):
            line += f"  (last: {c['last']} {c['last_status']}{': ' + c['error'] if c.get('error') else ''})"
        console.print(line, highlight=False)

    try:
        aggregate = run(config, out, address, report, run=not report_only)
    except KeyboardInterrupt as exc:
        what, code = stopped(exc)
        err.print(f"{what}: the finished trials' report is in {out}/sweep.md; run the same command again to go on "
                  "(finished trials are skipped, interrupted ones resume)", highlight=False)
        raise typer.Exit(code) from None
    console.print((out / "sweep.md").read_text(), highlight=False)
    console.print(f"wrote {out}/sweep.json, sweep.md, sweep.png")
    if any(r["failed"] for r in aggregate["rows"]):
        raise typer.Exit(1)


world_app = typer.Typer(no_args_is_help=True, help="Look at worlds: hand-written ones and the procedural splits.")
app.add_typer(world_app, name="world")


@world_app.command("show")
@cli_errors
def world_show(
    names: Annotated[list[str], typer.Argument(help="world names or YAML paths, or procedural:train|validation|test")],
    png: Annotated[Path, typer.Option(help="where to write the picture")] = Path("worlds.png"),
    index: Annotated[Optional[list[int]], typer.Option(help="procedural world indices (default 0)")] = None,
) -> None:
    """Draw worlds from above (walls, obstacles, spawn cells blue, goal green, dark and reflective walls)."""
    from ..evaluation.plots import worlds_png
    from ..config.world_names import check_world

    for name in names:
        check_world(name)
    worlds_png(names, png, index)
    console.print(f"wrote {png}")


@app.command("ssim-check")
@cli_errors
def ssim_check(
    world: Annotated[str, typer.Option(help="world name or YAML path")] = "corridor",
    frames: Annotated[int, typer.Option(min=1, help="random poses to render")] = 50,
    seed: Annotated[int, typer.Option(help="seed of the poses")] = 0,
    json_path: Annotated[Optional[Path], typer.Option("--json", help="write the figures as JSON")] = None,
    png: Annotated[Optional[Path], typer.Option(help="PNG of one frame through every pipeline stage")] = None,
    sim: Annotated[str, typer.Option(help="fast: also validate the fast backend against PyBullet (depth, contacts)")] = "pybullet",
    poses: Annotated[int, typer.Option(min=1, help="--sim fast: random poses for the depth comparison (x20 for contacts)")] = 500,
) -> None:
    """Does downsampled depth keep the scene's structure (SSIM), and may the fast render stand in?"""
    from rich.table import Table

    from ..evaluation.ssim import ssim_check as run, stages_png

    from ..config.world_names import check_world

    check_sim(sim)
    check_world(world)
    with console.status(f"rendering {frames} native frames in {world} ..."):
        report, stages = run(world, frames, seed)
    table = Table(title=f"SSIM on {world}, {frames} frames (paper: 0.9547 original vs resized)")
    for col in ("comparison", "mean", "min", "max"):
        table.add_column(col, justify="right" if col != "comparison" else "left")
    for key, label in (("resized_vs_native", "resized x0.1 vs native"), ("direct_vs_resized_native", "direct vs resized native")):
        r = report[key]
        table.add_row(label, f"{r['mean']:.4f}", f"{r['min']:.4f}", f"{r['max']:.4f}")
    console.print(table)
    if sim == "fast":
        from ..evaluation.ssim import backend_agreement, contact_agreement

        with console.status(f"fast backend vs PyBullet: {poses} frames, {20 * poses} contact poses ..."):
            report["fast_vs_pybullet"] = {"depth": backend_agreement(world, poses, seed),
                                          "contact": contact_agreement(world, 20 * poses, seed)}
        d, c = report["fast_vs_pybullet"]["depth"], report["fast_vs_pybullet"]["contact"]
        console.print(f"fast vs PyBullet on {poses} poses: {d['pixels_within_1cm']:.2%} of pixels within 1 cm, SSIM mean "
                      f"{d['ssim_mean']:.4f} (min {d['ssim_min']:.4f}), surface mask {d['surface_mask_agreement']:.2%}; "
                      f"contacts agree on {c['agreement']:.2%} of {c['poses']} poses ({c['disagreements_beyond_5mm']} "
                      f"disagreements beyond 5 mm of touching)", highlight=False)
    if json_path:
        write_json(json_path, report)
    if png:
        stages_png(stages, png)


@app.command()
@cli_errors
def bench(
    device: Annotated[str, typer.Option(help="cpu (the only device measured here)")] = "cpu",
    checkpoint: Annotated[Optional[Path], typer.Option(help="policy checkpoint (default as for eval; else an untrained net)")] = None,
    threads: Annotated[int, typer.Option(min=1, help="torch / ONNX Runtime threads for the latency figures")] = 1,
    json_path: Annotated[Optional[Path], typer.Option("--json", help="write every figure as JSON")] = None,
    sim: Annotated[bool, typer.Option("--sim", help="also: env steps/s per render path")] = False,
    train: Annotated[bool, typer.Option("--train", help="also: training steps/s (collection, update, total)")] = False,
    quick: Annotated[bool, typer.Option(help="few iterations (for tests); figures are rough")] = False,
    curriculum: Annotated[Path, typer.Option(help="schedule for --train")] = Path("curricula/paper.yaml"),
    soak: Annotated[Optional[int], typer.Option(min=1, help="instead: drive the policy this many env steps on the fast backend (new worlds), memory per worker")] = None,
    workers: Annotated[int, typer.Option(min=1, help="--soak: worker processes")] = 2,
    png: Annotated[Optional[Path], typer.Option(help="--soak: PNG of each worker's resident memory against the steps")] = None,
) -> None:
    """What the policy costs (FLOPs, latency, memory) and how fast the simulator and trainer run; or a soak."""
    from ..evaluation.bench import run_bench
    from ..errors import CheckpointError
    from ..evaluation.evaluate import default_checkpoint

    if device != "cpu":
        raise typer.BadParameter(f"only cpu is supported here, got '{device}'", param_hint="--device")
    if soak is not None:
        return _soak(checkpoint or default_checkpoint(), soak, workers, json_path, png)
    if checkpoint is None:
        try:
            checkpoint = default_checkpoint()
        except CheckpointError:
            checkpoint = None
    with console.status("benchmarking: model latencies, ResNet-18, deploy process"
                        + (", simulator" if sim else "") + (", trainer" if train else "") + " ..."):
        report = run_bench(checkpoint, threads, sim, train, quick, curriculum)
    _print_bench(report)
    if json_path:
        write_json(json_path, report)


def _soak(checkpoint: Path, steps: int, workers: int, json_path: Optional[Path], png: Optional[Path]) -> None:
    """bench --soak: millions of steps, a new world every episode; the figures, the JSON and the memory curve."""
    from rich.progress import Progress

    from ..evaluation.soak import soak as run, soak_png

    with Progress(console=console, disable=not console.is_terminal) as bar:
        task = bar.add_task(f"soak of {checkpoint.name}", total=steps)

        def report(row: dict, so_far: dict) -> None:
            bar.advance(task, row["steps"])
            if not console.is_terminal and row["chunk"] % 20 == 0:
                console.print(f"soak: chunk {row['chunk']}, worker {row['pid']} at {row['rss_mb']:.0f} MB, "
                              f"{row['elapsed_s']:.0f} s", highlight=False)
            if json_path and row["chunk"] % 10 == 0:  # a long soak keeps its figures as it goes
                write_json(json_path, so_far)

        result = run(checkpoint, steps, workers, progress=report)
    console.print(f"soak: {result['steps']:,} env steps, {result['episodes']:,} episodes ({result['outcomes']}), "
                  f"{result['env_steps_per_s']:,} steps/s; resident memory after warm-up grew at most "
                  f"{result['max_growth_after_warmup']:.1%}", highlight=False)
    for pid, w in result["per_worker"].items():
        console.print(f"  worker {pid}: {w['rss_mb_after_warmup']:.0f} MB after warm-up, max "
                      f"{w['rss_mb_max_after_warmup']:.0f} MB, last {w['rss_mb_last']:.0f} MB", highlight=False)
    if json_path:
        write_json(json_path, result)
    if png:
        soak_png(result, png)


def _print_bench(r: dict) -> None:
    from rich.table import Table

    table = Table(title=f"bench (cpu, {r['threads']} thread(s), batch 1){' [quick]' if r['quick'] else ''}")
    for col in ("figure", "our CNN", "ResNet-18", "ratio"):
        table.add_column(col, justify="right" if col != "figure" else "left")
    ours, res = r["policy"], r["resnet18"]
    table.add_row("parameters", f"{ours['parameters']:,}", f"{res['parameters']:,}", f"{res['parameters'] / ours['parameters']:.1f}x")
    table.add_row("FLOPs / inference", f"{ours['flops'] / 1e6:.2f} M", f"{res['flops'] / 1e6:.1f} M", f"{res['flops'] / ours['flops']:.0f}x")
    table.add_row("ONNX file", f"{ours['onnx_file_mb']:.2f} MB", f"{res['onnx_file_mb']:.1f} MB", "")
    for key, label in (("torch_eager_ms", "torch eager"), ("onnxruntime_ms", "ONNX Runtime"), ("onnxruntime_int8_ms", "ONNX int8")):
        table.add_row(f"{label} p50 / p99 (ms)", f"{ours[key]['p50']:.4f} / {ours[key]['p99']:.4f}",
                      f"{res[key]['p50']:.3f} / {res[key]['p99']:.3f}", f"{r['speedup_vs_resnet18'][key]:.1f}x")
    table.add_row("distillation fit, samples/s (batch 256)", f"{ours['fit_samples_per_s']:,.0f}",
                  f"{res['fit_samples_per_s']:,.0f}", f"{ours['fit_samples_per_s'] / res['fit_samples_per_s']:.0f}x")
    d = r["deploy"]
    table.add_row("deploy process peak RSS", f"{d['peak_rss_mb']:.0f} MB", "", "")
    table.add_row("deploy 640x360 frame p50 / p99", f"{d['frame_640x360_ms']['p50']:.3f} / {d['frame_640x360_ms']['p99']:.3f} ms", "", "")
    if "goal_map_ms" in d:
        table.add_row("  of which the goal map p50 / p99", f"{d['goal_map_ms']['p50']:.3f} / {d['goal_map_ms']['p99']:.3f} ms", "", "")
    console.print(table)
    if "sim" in r:
        s = r["sim"]
        console.print("sim (one core, steps/s): " + ", ".join(
            f"{k.removesuffix('_steps_per_s').replace('_', ' ')} {v:.0f}" for k, v in s.items() if k.endswith("_per_s")))
        console.print("fast backend / PyBullet direct (same run): " + ", ".join(
            f"{k.removesuffix('_fast_vs_pybullet')} {v:.1f}x" for k, v in s.items() if k.endswith("_fast_vs_pybullet")))
        for key, parts in s.items():
            if key.endswith("_step_ms_by_part"):
                world = key.removesuffix("_step_ms_by_part")
                console.print(f"{world} step by part (ms): " + "; ".join(
                    f"{backend} " + ", ".join(f"{part} {ms:.3f}" for part, ms in p.items()) for backend, p in parts.items())
                    + f"; ratio ceiling with the shared artefacts + pipeline: {s[world + '_ratio_ceiling_shared_code']:.1f}x"
                    + f", with render and contact free: {s[world + '_ratio_ceiling_render_and_contact_free']:.1f}x")
        console.print("generated world reset (new world): " + ", ".join(
            f"{k.removeprefix('procedural_').removesuffix('_reset_ms')} {v:.1f} ms" for k, v in s.items() if k.endswith("_ms")))
    for key in ("train", "train_fast"):
        if key in r:
            t = r[key]
            console.print(f"train on {t['sim']} ({t['workers']} workers x {t['envs'] // t['workers']} envs, rollout "
                          f"{t['rollout_steps']}, {t['epochs']} epochs): total {t['total_steps_per_s']:.0f} steps/s, "
                          f"collection {t['collection_steps_per_s']:.0f}, update {t['update_steps_per_s']:.0f} "
                          f"({t['update_share']:.0%} of the wall time)"
                          + (f"; the trainer's step loop collects {t['collection_trainer_loop_steps_per_s']:.0f}"
                             if "collection_trainer_loop_steps_per_s" in t else ""))


@app.command()
@cli_errors
def export(
    checkpoint: Annotated[Optional[Path], typer.Option(help="policy checkpoint (default as for eval)")] = None,
    out: Annotated[Path, typer.Option(help="export folder")] = Path("export"),
    int8: Annotated[bool, typer.Option(help="also write a dynamic-int8 quantized ONNX model")] = True,
    force: Annotated[bool, typer.Option(help="replace an existing export in --out")] = False,
    task: Annotated[Optional[str], typer.Option(help="without --checkpoint: pointgoal exports checkpoints/pointgoal.pt")] = None,
) -> None:
    """Export the deterministic actor with a deployment contract, and check parity against torch."""
    from ..evaluation.evaluate import default_checkpoint
    from ..errors import ParityError
    from ..rl.export import export as run

    if task not in (None, "roam", "pointgoal"):
        raise typer.BadParameter(f"expected roam or pointgoal, got '{task}'", param_hint="--task")
    source = checkpoint or default_checkpoint(task=task)
    try:
        with console.status(f"exporting {source}: recording frames, ONNX, parity check ..."):
            contract = run(source, out, force, int8)
    except ParityError as exc:
        err.print(f"export failed parity: {exc}", highlight=False)
        raise typer.Exit(1) from None
    console.print(f"exported {source} -> {out}/{contract['model']['file']} (contract.json, frames.npz)")
    if "parity" in contract:
        console.print(f"parity on {contract['parity']['frames']} recorded frames: max |torch - onnx| = "
                      f"{contract['parity']['max_abs_diff']:.2e} (tolerance {contract['parity']['tolerance']:.0e})")
    if "quantized" in contract:
        console.print(f"int8 model: {contract['quantized']['file']}, max |torch - int8| = "
                      f"{contract['quantized']['max_abs_diff']:.2e}")


from .ros2 import ros2_app  # noqa: E402  (after the app it joins)

app.add_typer(ros2_app, name="ros2")


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
