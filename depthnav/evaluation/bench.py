"""bench: what the policy costs (FLOPs, latency, memory) and how fast the simulator and trainer run.

Latencies are single-threaded batch-1 medians (p50) and p99 over many calls in one run; the ResNet-18
comparison is measured in the same run so that the ratio holds on a noisy machine. FLOPs are counted
by torch.utils.flop_counter (convolutions and matrix products, 2 FLOPs per multiply-add; ReLU, pooling
and tanh are not counted).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import torch

from ..rl.policy import ActorCritic, DeterministicActor
from ..rl.resnet import ResNet18Actor


def latency_ms(fn: Callable[[], Any], calls: int, warmup: int = 20) -> dict[str, float]:
    for _ in range(warmup):
        fn()
    times = np.empty(calls)
    for i in range(calls):
        t = time.perf_counter()
        fn()
        times[i] = time.perf_counter() - t
    times *= 1e3
    return {"p50": float(np.median(times)), "p99": float(np.percentile(times, 99))}


def count_flops(model: torch.nn.Module, shape: tuple[int, ...]) -> int:
    from torch.utils.flop_counter import FlopCounterMode

    with torch.no_grad(), FlopCounterMode(display=False) as counter:
        model(torch.zeros(1, *shape))
    return int(counter.get_total_flops())


def fit_samples_per_s(model: torch.nn.Module, shape: tuple[int, ...], steps: int, batch: int = 256) -> float:
    """Training throughput as distillation fits a student: Adam steps of action regression on batches of the
    distillation's size (median step time), on a copy so the measured model keeps its weights."""
    import copy

    model = copy.deepcopy(model).train()
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    x, target = torch.randn(batch, *shape), torch.zeros(batch, 2)

    def step() -> None:
        loss = (model(x) - target).pow(2).sum(-1).mean()
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()

    return batch / (latency_ms(step, steps, warmup=2)["p50"] / 1e3)


def model_figures(name: str, model: torch.nn.Module, shape: tuple[int, ...], folder: Path, calls: int,
                  fit_steps: int) -> dict[str, Any]:
    """Parameters, FLOPs, ONNX file size, batch-1 latency (torch eager, ONNX Runtime fp32 and int8) and the
    distillation fit's samples/s (median of fit_steps Adam steps)."""
    from ..runtime.deploy import session
    from ..rl.export import export_onnx, quantize

    model.eval()
    x = torch.zeros(1, *shape)
    onnx_path = folder / f"{name}.onnx"
    export_onnx(model, shape, onnx_path)
    int8_path = folder / f"{name}.int8.onnx"
    quantize(onnx_path, int8_path)
    feed = {"obs": np.zeros((1, *shape), np.float32)}
    fp32, int8 = session(onnx_path), session(int8_path)
    with torch.no_grad():
        eager = latency_ms(lambda: model(x), calls)
    return {
        "parameters": sum(p.numel() for p in model.parameters()),
        "flops": count_flops(model, shape),
        "onnx_file_mb": onnx_path.stat().st_size / 1e6,
        "int8_file_mb": int8_path.stat().st_size / 1e6,
        "torch_eager_ms": eager,
        "onnxruntime_ms": latency_ms(lambda: fp32.run(None, feed), calls),
        "onnxruntime_int8_ms": latency_ms(lambda: int8.run(None, feed), calls),
        "fit_samples_per_s": fit_samples_per_s(model, shape, fit_steps),
    }


DEPLOY_PROBE = """
import sys, time, numpy as np
from depthnav.runtime.deploy import Navigator
nav = Navigator.from_export(sys.argv[1])
frame = (np.random.default_rng(0).random((360, 640)) * 4000 + 300).astype(np.uint16)
goal = (5.0, 0.0) if nav.goal_range_m is not None else None  # a pointgoal policy: a goal ahead, the robot driving
mapped = []  # a goal map's share of each frame (update and subgoal, its replans included)
if nav.mapper:
    subgoal = nav._subgoal
    def timed(*args):
        t = time.perf_counter(); out = subgoal(*args); mapped.append(time.perf_counter() - t); return out
    nav._subgoal = timed
times = []
for i in range(int(sys.argv[2])):
    pose = (0.02 * i, 0.0, 0.0) if nav.needs_pose else None
    t = time.perf_counter(); nav.act(frame, goal, pose); times.append(time.perf_counter() - t)
mods = sorted(m for m in ("torch", "pybullet") if m in sys.modules)
# VmHWM (peak RSS of this program since exec); ru_maxrss would count the forked parent's pages too
hwm = [l for l in open("/proc/self/status") if l.startswith("VmHWM")][0].split()[1]
m50, m99 = (np.median(mapped) * 1e3, np.percentile(mapped, 99) * 1e3) if mapped else ("-", "-")
print(int(hwm) / 1024, np.median(times) * 1e3, np.percentile(times, 99) * 1e3, ",".join(mods) or "-", m50, m99)
"""


def deploy_figures(export_dir: Path, calls: int) -> dict[str, Any]:
    """Peak RSS of a fresh process that runs only the deploy runtime, and its per-frame latency (a goal map's share
    of it too, if the policy has one)."""
    out = subprocess.run([sys.executable, "-c", DEPLOY_PROBE, str(export_dir), str(calls)], capture_output=True,
                         text=True, check=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    rss, p50, p99, mods, m50, m99 = out.stdout.split()
    return {"peak_rss_mb": float(rss), "frame_640x360_ms": {"p50": float(p50), "p99": float(p99)},
            "heavy_modules_loaded": mods,
            **({"goal_map_ms": {"p50": float(m50), "p99": float(m99)}} if m50 != "-" else {})}


@contextmanager
def timed_step_parts() -> Iterator[dict[str, float]]:
    """Seconds spent in each part of an env step while inside: the render (either backend), the sensor
    artefacts and the preprocessing pipeline (code both backends share; `inpaint` is the pipeline's Telea step,
    a part of `pipeline`, not beside it), and the motion with its contact check. The functions are wrapped where
    the env looks them up and restored on exit."""
    from ..envs import env as env_module
    from ..runtime import preprocess
    from ..runtime.preprocess import Pipeline
    from ..sim.camera import DepthCamera
    from ..sim.fastsim import FastCamera, FastRobot
    from ..sim.robot import Robot

    parts = {"render": [(DepthCamera, "render"), (FastCamera, "render")], "artefacts": [(env_module, "apply_artefacts")],
             "pipeline": [(Pipeline, "stages")], "inpaint": [(preprocess, "inpaint")],
             "contact": [(Robot, "drive"), (FastRobot, "drive")]}
    totals = dict.fromkeys(parts, 0.0)
    saved = [(owner, name, getattr(owner, name)) for targets in parts.values() for owner, name in targets]

    def timed(fn: Callable, part: str) -> Callable:
        def wrapper(*args, **kwargs):
            t = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                totals[part] += time.perf_counter() - t
        return wrapper

    for part, targets in parts.items():
        for owner, name in targets:
            setattr(owner, name, timed(getattr(owner, name), part))
    try:
        yield totals
    finally:
        for owner, name, fn in saved:
            setattr(owner, name, fn)


def _drive(env, steps: int) -> float:
    """Seconds for `steps` random-action steps of env (reset on every episode end)."""
    rng = np.random.default_rng(0)
    t = time.perf_counter()
    for _ in range(steps):
        action = np.array([rng.uniform(0.05, 0.22), rng.uniform(-0.5, 0.5)], np.float32)
        if any(env.step(action)[2:4]):
            env.reset()
    return time.perf_counter() - t


def sim_figures(steps: int, native_steps: int, worlds: tuple[str, ...] = ("maze", "corridor", "procedural:train")
                ) -> dict[str, Any]:
    """Env steps/s (contact + render + pipeline, resets included) on one core, per world, render path and
    backend: PyBullet direct, the fast backend (fastsim.py) and PyBullet native, measured in turns (three
    rounds each, medians) so the fast/PyBullet ratio holds on a noisy machine."""

    from ..config.schema import CameraConfig
    from ..envs.env import DepthNavEnv

    result: dict[str, Any] = {}
    for world in worlds:
        name = world.replace("procedural:", "procedural_")
        runs = {"direct": (DepthNavEnv(world, CameraConfig(), train=True), steps),
                "fast": (DepthNavEnv(world, CameraConfig(), train=True, sim="fast"), steps),
                "native": (DepthNavEnv(world, replace(CameraConfig(), render="native"), train=True), native_steps)}
        rates: dict[str, list[float]] = {k: [] for k in runs}
        for env, _ in runs.values():
            env.reset(seed=0)
        for _ in range(3):
            for key, (env, n) in runs.items():
                rates[key].append(n / _drive(env, n))
        parts: dict[str, dict[str, float]] = {}
        step_ms: dict[str, float] = {}
        for key in ("direct", "fast"):  # a fourth turn, timed by part (the wrappers cost ~1 us a call)
            env, n = runs[key]
            with timed_step_parts() as totals:
                step_ms[key] = _drive(env, n) / n * 1e3
            parts[key] = {part: t / n * 1e3 for part, t in totals.items()}
            # inpaint is inside pipeline: counted once
            parts[key]["other"] = step_ms[key] - sum(t for part, t in parts[key].items() if part != "inpaint")
        for key, (env, _) in runs.items():
            env.close()
            result[f"{name}_{key}_steps_per_s"] = float(np.median(rates[key]))
        result[f"{name}_fast_vs_pybullet"] = result[f"{name}_fast_steps_per_s"] / result[f"{name}_direct_steps_per_s"]
        result[f"{name}_step_ms_by_part"] = parts
        # Amdahl: were the fast backend's own parts (render, contact, the rest) free, a step would still cost the
        # shared artefacts and pipeline, so the fast/PyBullet ratio cannot pass this with the shared code unchanged
        shared = parts["fast"]["artefacts"] + parts["fast"]["pipeline"]
        result[f"{name}_ratio_ceiling_shared_code"] = step_ms["direct"] / shared
        # the same with the rest of the step counted as shared too (the env's bookkeeping and resets run on both):
        # the bound were the fast backend's render and contact check free
        own = parts["fast"]["render"] + parts["fast"]["contact"]
        result[f"{name}_ratio_ceiling_render_and_contact_free"] = step_ms["direct"] / (step_ms["fast"] - own)
    result.update(procedural_figures(max(3, steps // 100)))
    return result


def procedural_figures(resets: int) -> dict[str, Any]:
    """Generated worlds: ms per reset onto a new world (generation + PyBullet rebuild), and steps/s of the
    depth env and of the teacher's ranges env on them (resets included)."""
    from ..config.schema import ObservationConfig
    from ..envs.env import DepthNavEnv

    out: dict[str, Any] = {}
    for kind in ("depth", "ranges"):
        env = DepthNavEnv("procedural:train", train=True, observation=ObservationConfig(kind=kind))
        t = time.perf_counter()
        for seed in range(resets):
            env.reset(seed=seed)
        out[f"procedural_{kind}_reset_ms"] = (time.perf_counter() - t) / resets * 1e3
        n = 20 * resets
        out[f"procedural_{kind}_steps_per_s"] = n / _drive(env, n)
        env.close()
    return out


def train_figures(curriculum: Path, rollouts: int, sim: str = "pybullet") -> dict[str, Any]:
    """Training throughput with the curriculum's schedule (first stage, on backend `sim`): collection,
    update and total steps/s. On the fast backend (collected in the workers) also the collection of the trainer's
    own step loop over the same envs, in turns with it: what the workers' rollout buys."""
    from ..config.schema import load_run_config
    from ..rl.train import Progress, Trainer, env_spec, stage_seeds
    from ..envs.vecenv import VecEnv

    config = load_run_config(curriculum)
    with tempfile.TemporaryDirectory() as tmp:
        trainer = Trainer(config, Path(tmp), Progress(max_steps=None), lambda r: None)
        stage = replace(config.stages[0], sim=sim)
        vec = VecEnv(env_spec(config, stage), trainer.workers, config.ppo.envs_per_worker)
        try:
            obs = vec.reset(stage_seeds(config, 0, trainer.n_envs))
            collect, update, loop = [], [], []
            for _ in range(rollouts):
                t0 = time.perf_counter()
                batch, obs = trainer.collect(vec, obs, stage)
                t1 = time.perf_counter()
                trainer.update(batch)
                t2 = time.perf_counter()
                collect.append(t1 - t0)
                update.append(t2 - t1)
                if sim == "fast":  # a stage that says pybullet takes the trainer's step loop, here over fast envs
                    _, obs = trainer.collect(vec, obs, replace(stage, sim="pybullet"))
                    loop.append(time.perf_counter() - t2)
        finally:
            vec.close()
    n = config.ppo.rollout_steps
    c, u = float(np.median(collect)), float(np.median(update))
    out = {"sim": sim, "rollout_steps": n, "epochs": config.ppo.epochs, "minibatch": config.ppo.minibatch_size,
           "workers": trainer.workers, "envs": trainer.n_envs, "update_threads": config.ppo.threads,
           "collection_steps_per_s": n / c, "update_steps_per_s": n / u, "total_steps_per_s": n / (c + u),
           "update_share": u / (c + u)}  # the PPO update's share of the wall time: where it is the bound
    if loop:
        out["collection_trainer_loop_steps_per_s"] = n / float(np.median(loop))
    return out


def run_bench(checkpoint: Path | None, threads: int, sim: bool, train: bool, quick: bool,
              curriculum: Path) -> dict[str, Any]:
    torch.set_num_threads(threads)
    # quick (the test suite's): a ResNet-18 fit step on 256 frames is ~2 s here, and the sim figures need few steps
    calls, fit_steps, sim_steps = (200, 2, 150) if quick else (2000, 20, 3000)
    report: dict[str, Any] = {"device": "cpu", "threads": threads, "quick": quick, "torch": str(torch.__version__)}
    if checkpoint is not None:
        from ..rl.checkpoint import load_policy

        policy, config, _ = load_policy(checkpoint)
        report["checkpoint"] = str(checkpoint)
    else:
        report["checkpoint"] = None  # an untrained network of the same architecture: costs do not depend on weights
        policy = None
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        if policy is None:
            from ..rl import checkpoint as ckpt
            from ..config.schema import RunConfig, StageConfig

            config = RunConfig(stages=(StageConfig(name="bench", world="maze", max_steps=1),))
            policy = ActorCritic(config.network, (1, 27, 64), config.task.v_max, config.task.w_max)
            checkpoint = folder / "untrained.pt"
            ckpt.save(checkpoint, ckpt.policy_payload(policy, config))
        shape = policy.input_shape
        ours = model_figures("policy", DeterministicActor(policy), shape, folder, calls, fit_steps)
        resnet = model_figures("resnet18", ResNet18Actor(in_channels=shape[0]), shape, folder, max(50, calls // 4),
                               max(2, fit_steps // 4))
        report["policy"], report["resnet18"] = ours, resnet
        report["speedup_vs_resnet18"] = {k: resnet[k]["p50"] / ours[k]["p50"]
                                         for k in ("torch_eager_ms", "onnxruntime_ms", "onnxruntime_int8_ms")}
        from ..rl.export import export

        export(checkpoint, folder / "export", frames=4)
        report["deploy"] = deploy_figures(folder / "export", calls // 2)
    if sim:
        report["sim"] = sim_figures(sim_steps, 5 if quick else 40)
    if train:
        report["train"] = train_figures(curriculum, 1 if quick else 3)
        if sim:  # the same schedule on the fast backend, in the same run
            report["train_fast"] = train_figures(curriculum, 1 if quick else 3, "fast")
    return report

