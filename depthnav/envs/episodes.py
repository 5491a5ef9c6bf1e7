"""Seeded episodes of a controller (learned, reactive, map planner or expert) in an env, over worker processes.

Episode i starts from env.reset(seed=seed + i): the obstacle jitter and the spawn are drawn first
from that seed, so every policy meets identical episodes. An episode succeeds when the robot is in
the goal region without a collision before the time limit; it ends at success, collision or timeout.
Here, below the trainer, because its validation checks drive such episodes; the reports are evaluation/.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace
from typing import Any, Callable, Protocol

import numpy as np

from ..config.schema import RunConfig, StageConfig
from ..runtime.safety import SafetyStop
from ..runtime.safety import build as build_safety
from ..sim.camera import contract_camera
from ..sim.robot import LENGTH_M, WIDTH_M
from .env import DepthNavEnv, pipeline_params
from .spec import EnvSpec
from .workers import map_in_workers

SPIN_FRACTION = 0.5  # an episode "spins" when most of its steps turn in place


class Controller(Protocol):
    name: str

    def reset(self, env: DepthNavEnv) -> None: ...

    def act(self, obs: np.ndarray, env: DepthNavEnv) -> np.ndarray: ...


class LearnedController:
    """The trained actor: Gaussian means (deterministic) unless stochastic; behind its safety stop, if it has one."""

    name = "learned"

    def __init__(self, policy, stochastic: bool = False, safety: SafetyStop | None = None):
        # picklable: eval --workers sends it to each process
        self.policy, self.stochastic, self.safety = policy, stochastic, safety

    def reset(self, env: DepthNavEnv) -> None:
        if self.safety:
            self.safety.reset()

    def act(self, obs: np.ndarray, env: DepthNavEnv) -> np.ndarray:
        action = self.policy.act_one(obs, deterministic=not self.stochastic)  # policy.act would also run the critic
        return self.safety.command(obs[0], action) if self.safety else action  # obs[0]: the newest frame


def safety_stop(config: RunConfig) -> SafetyStop | None:
    """The safety stop a policy's config asks for (runtime/safety.py), or None at stop_m 0 (RunConfig refuses a
    stop for a ranges policy). The same construction as the robot's, from the export contract's keys."""
    if config.safety.stop_m <= 0:
        return None
    return build_safety(asdict(config.safety), pipeline_params(config.camera, config.preprocess),
                        contract_camera(config.camera), config.task.w_max, config.task.control_hz, (LENGTH_M, WIDTH_M))


def controller_for(policy, config: RunConfig, stochastic: bool = False) -> LearnedController:
    """A policy as a controller, behind the safety stop (and arc check) its config asks for: what eval, pick, the
    trainer's and DAgger's validation checks and a sweep's evaluation all drive."""
    return LearnedController(policy, stochastic, safety_stop(config))


@dataclass
class EpisodeResult:
    seed: int
    outcome: str  # success | collision | timeout | missed (task.stop_radius_m: stopped on its pose, off the goal)
    steps: int
    nav_time_s: float
    path_length_m: float
    mean_abs_w: float
    spun: bool
    hit_class: str | None
    collision: str | None
    spawn: tuple[float, float, float]
    trajectory: list[tuple[float, float]] = field(repr=False, default_factory=list)
    family: str | None = None  # a generated world's layout family (loop, route, rooms, hall); None if hand-written
    world: str | None = None  # the world's name (procedural-<split>-<index> for a generated one)
    goal: tuple[float, float] | None = None  # pointgoal: the episode's goal point
    geodesic_m: float | None = None  # pointgoal: shortest path from the spawn to the goal disk on the map
    spl: float | None = None  # pointgoal: success x geodesic / max(path, geodesic) (Anderson et al. 2018)
    last_command: tuple[float, float] | None = None  # (v, w) of the last step: a collision driving or turning in place
    remaining_m: float | None = None  # pointgoal: shortest path left from where the episode ended
    longest_standstill_s: float = 0.0  # the longest the executed command held the robot still (no drive, no turn)
    hit_surface: str | None = None  # a collision's: normal, dark or reflective (the D455's depth fails on the latter)


def run_episode(env: DepthNavEnv, controller: Controller, seed: int, on_step: Callable | None = None) -> EpisodeResult:
    obs, info = env.reset(seed=seed)
    controller.reset(env)
    spawn = info["pose"]
    trajectory = [spawn[:2]]
    abs_w, spin_steps, outcome, steps = 0.0, 0, "timeout", 0
    standing = longest_standing = 0  # steps in a row (and the most of them) with the robot held still
    hit_class = hit_surface = collision = None
    v_max, w_max = env.task.v_max, env.task.w_max
    # the robot's ranges, not the policy's action space: a safety stop's reverse (its last resort) must reach the
    # wheels here as it does on the robot (deploy.Navigator), where a forward-only policy's range would make it a stop
    low, high = np.array([-v_max, -w_max], np.float32), np.array([v_max, w_max], np.float32)
    while True:
        action = np.clip(controller.act(obs, env), low, high)
        obs, _, _, truncated, info = env.step(action)
        steps += 1
        slow, turn = abs(float(action[0])) < 0.1 * v_max, abs(float(action[1]))
        abs_w += turn
        spin_steps += slow and turn > 0.2
        standing = standing + 1 if slow and turn < 0.1 * w_max else 0
        longest_standing = max(longest_standing, standing)
        trajectory.append(info["pose"][:2])
        if on_step:
            on_step(env, obs, info)
        if info["collision"] is not None:  # not `terminated`: a goal_reward task also terminates at the goal
            outcome, hit_class, hit_surface, collision = "collision", info["hit_class"], info["hit_surface"], info["collision"]
            break
        if info["goal_reached"]:
            outcome = "success"
            break
        if info["stopped"]:  # task.stop_radius_m: stopped where its pose estimate says, off the goal disk
            outcome = "missed"
            break
        if truncated:
            break
    family = env.world.spec.description.split(";")[0] if env.split else None
    goal = geodesic = spl = remaining = None
    if env.pointgoal:
        goal, geodesic = env.goal, env.geodesic_m
        reachable = 0 < geodesic < math.inf
        spl = float(outcome == "success") * geodesic / max(info["distance_m"], geodesic) if reachable else 0.0
        remaining = 0.0 if outcome == "success" else env.remaining_m()
        remaining = remaining if math.isfinite(remaining) else None  # off the grown map: no path to report
    return EpisodeResult(seed, outcome, steps, steps * env.dt, info["distance_m"], abs_w / steps,
                         spin_steps / steps > SPIN_FRACTION, hit_class, collision, tuple(spawn), trajectory, family,
                         env.world.spec.name, goal, geodesic, spl, tuple(float(a) for a in action), remaining,
                         longest_standing * env.dt, hit_surface)


def eval_spec(config: RunConfig | None, world: str, time_limit_s: float, sim: str = "pybullet") -> EnvSpec:
    """The env of evaluation episodes in `world`: the sensor, pipeline and observation the policy was trained
    with, the nominal sensor (no training randomness), the time limit; PyBullet unless `sim` says otherwise."""
    config = config or RunConfig(stages=(StageConfig(name="eval", world=world, max_steps=1),))
    steps = max(1, int(round(time_limit_s * config.task.control_hz)))
    return EnvSpec(world, config.camera, config.preprocess, replace(config.task, max_episode_steps=steps), train=False,
                   observation=config.observation, sim=sim)


def evaluate(spec: EnvSpec, controller: Controller, episodes: int, seed: int,
             progress: Callable[[int], None] | None = None, on_step: Callable | None = None, workers: int = 1
             ) -> tuple[list[EpisodeResult], dict[str, float]]:
    """Run episodes seed .. seed + episodes - 1, over `workers` processes (1: in this process; a video's
    on_step needs 1); also time the controller's decisions (ms per step, median and p99) and the whole run
    (wall seconds, env steps per second: what a faster backend buys)."""
    started = time.perf_counter()
    seeds = list(range(seed, seed + episodes))
    results: list[EpisodeResult] = []
    timings: list[float] = []
    if workers <= 1 or on_step is not None:
        _init_worker(spec, controller)
        try:
            for i, s in enumerate(seeds):
                result, ms = _run_seed(s, on_step)
                results.append(result)
                timings += ms
                if progress:
                    progress(i + 1)
        finally:
            _WORKER["env"].close()
    else:
        done = map_in_workers(_run_seed, seeds, workers, "an eval worker", _init_worker, (spec, controller),
                              doing=lambda s: f"the episode of seed {s}")
        for i, (result, ms) in enumerate(done):
            results.append(result)
            timings += ms
            if progress:
                progress(i + 1)
    wall_s = time.perf_counter() - started
    ms = np.array(timings)
    hz = spec.task.control_hz
    return results, {"decision_ms_p50": float(np.median(ms)), "decision_ms_p99": float(np.percentile(ms, 99)),
                     "cpu_percent_at_control_rate": float(np.median(ms) * hz / 10.0), "wall_s": wall_s,
                     "workers": 1 if workers <= 1 or on_step is not None else workers,
                     "env_steps_per_s": sum(r.steps for r in results) / wall_s}


_WORKER: dict[str, Any] = {}  # the env and controller of this (worker) process


def _init_worker(spec: EnvSpec, controller: Controller) -> None:
    import torch

    # batch-1 decisions gain nothing from threads, and OpenMP threads spinning beside a busy core
    # (a training run, the other eval worker) made a 0.1 ms MLP call take 6 ms
    torch.set_num_threads(1)
    _WORKER["env"] = spec.make()
    _WORKER["controller"] = controller


def _run_seed(seed: int, on_step: Callable | None = None) -> tuple[EpisodeResult, list[float]]:
    """One episode in this process's env; the controller's decision times in ms."""
    controller, timings = _WORKER["controller"], []
    act = controller.act

    def timed(obs, env_):
        t = time.perf_counter()
        out = act(obs, env_)
        timings.append((time.perf_counter() - t) * 1e3)
        return out

    controller.act = timed  # type: ignore[method-assign]
    try:
        return run_episode(_WORKER["env"], controller, seed, on_step), timings
    finally:
        controller.act = act  # type: ignore[method-assign]


def results_json(results: list[EpisodeResult]) -> list[dict[str, Any]]:
    return [{k: v for k, v in asdict(r).items() if k != "trajectory"} for r in results]
