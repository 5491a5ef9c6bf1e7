"""DAgger: distil the privileged ranges teacher into the paper's depth CNN (issue 10, step 2).

Each round, worker processes drive the depth env with a mixture of teacher and student (each step the
teacher's action with probability beta, else the student's, behind its safety stop with collect_behind_stop),
and label every frame the student saw with the teacher's deterministic action on the same state (Ross et al.
2011; Learning by Cheating, Chen et al. 2019). The student (the paper's actor CNN on exactly the deploy
pipeline's input) is then trained by supervised regression on the aggregate of all rounds: MSE between its
squashed mean action and the teacher's, each scaled to [0, 1] x [-1, 1], plus a small pull of its std toward
`student_std` so PPO fine-tuning starts with sane exploration. After each round the student is evaluated on
the validation split; the best round's student is `student.pt` (chosen on validation only).

Each round's frames and labels are kept in the run's `data/` and its end state (student, optimizer, torch RNG,
rows, pick) in `latest.pt`, so `depthnav resume` continues a stopped run after its last finished round, to
the result an uninterrupted run has.

The student file is an ordinary policy checkpoint (the paper's network, the depth observation), so
`eval`, `export` and `train --init` (PPO fine-tuning) take it as they take any policy.
"""

from __future__ import annotations

import csv
import io
import time
from dataclasses import replace
from pathlib import Path
from typing import Callable, Literal

import numpy as np
import torch
import yaml

from ..config.distill import EXPERT, DistillConfig
from ..config.schema import ObservationConfig, RunConfig, TaskConfig
from ..config.strictyaml import build, load_yaml, to_dict
from ..envs.baselines import GoalFieldExpert
from ..envs.episodes import controller_for, eval_spec, evaluate, safety_stop
from ..envs.env import pipeline_params
from ..envs.pointgoal import goal_bounds
from ..envs.spec import EnvSpec
from ..envs.workers import map_in_workers
from ..errors import CheckpointError, RunDirError, first_line
from ..files import atomic_write, write_json, write_text
from ..runtime.preprocess import add_noise_to_output
from . import checkpoint as ckpt
from .curves import distill_curve
from .export import OnnxActor
from .policy import ActorCritic


def normalized(actions: torch.Tensor, task: TaskConfig) -> torch.Tensor:
    return actions / torch.tensor([task.v_max, task.w_max])


# -- teachers ------------------------------------------------------------------------------------------------


class _PolicyTeacher:
    """Ranges policy checkpoints: their deterministic action on the env's privileged observation; with more than
    one (co_teachers, seeds of one recipe), the component-wise median of their actions (the mean of two), so one
    seed's odd choice is outvoted where the others agree."""

    def __init__(self, payloads: list[dict], paths: list[str]):
        self.policies = []
        for payload, path in zip(payloads, paths):
            policy, config = ckpt.policy_from(payload, Path(path))
            if config.observation.kind != "ranges":
                raise CheckpointError(f"{path}: not a ranges teacher (observation.kind is {config.observation.kind})")
            if self.policies and config.observation != self.observation:
                raise CheckpointError(f"{path}: its observation differs from {paths[0]}'s; co_teachers must share it")
            if self.policies and config.task.v_min != self.v_min:
                raise CheckpointError(f"{path}: its task.v_min ({config.task.v_min}) differs from {paths[0]}'s "
                                      f"({self.v_min}); co_teachers must share it")
            self.policies.append(policy)
            self.observation, self.v_min = config.observation, config.task.v_min
        self.privileged = True
        self.ends_at_goal = False  # it has an action everywhere: collection roams on past the goal as before

    def reset(self, env) -> None:
        pass

    def act(self, env) -> np.ndarray:
        obs = env.privileged_obs()
        actions = [policy.act_one(obs) for policy in self.policies]
        return actions[0] if len(actions) == 1 else np.median(np.stack(actions), axis=0).astype(actions[0].dtype)


class _ExpertTeacher:
    """The map expert: sees what no camera does (the map, the pose, the goal), so it labels every state the
    student reaches with the planner's way on, including the ones off the planner's own path."""

    def __init__(self, task: TaskConfig, behind_m: float):
        self.expert = GoalFieldExpert(task, behind_m=behind_m)
        self.v_min = task.v_min
        self.observation, self.privileged = ObservationConfig(), False  # single frames for the student
        self.ends_at_goal = True  # the field is flat there: no action to learn, so an episode ends at the goal

    def reset(self, env) -> None:
        self.expert.reset(env)

    def act(self, env) -> np.ndarray:
        return self.expert.act(None, env)


def _teacher(config: DistillConfig, payloads: list[dict] | None):
    if payloads is None:
        return _ExpertTeacher(config.task, config.expert_behind_m)
    return _PolicyTeacher(payloads, _teacher_paths(config))


def _teacher_paths(config: DistillConfig) -> list[str]:
    """The policy teacher's file, then its co_teachers'."""
    return [config.teacher, *config.co_teachers]


def _load_teacher(config: DistillConfig) -> list[dict] | None:
    """The teachers' checkpoint payloads, the teacher's first (None for the map expert)."""
    return None if config.teacher == EXPERT else [ckpt.load(Path(f)) for f in _teacher_paths(config)]


def _teacher_sha(config: DistillConfig) -> str | None:
    """What resume checks the teachers against: the teacher file's sha256 (joined with the co_teachers')."""
    if config.teacher == EXPERT:
        return None
    return "+".join(ckpt.sha256(Path(f)) for f in _teacher_paths(config))


# -- collection (worker processes) ----------------------------------------------------------------------
def _collect(args: tuple) -> tuple[np.ndarray, np.ndarray, dict]:
    """One worker's share of a round: frames (float16) the student saw and the teacher's actions on them."""
    config, teacher_files, student_state, beta, seed, frames = args
    torch.set_num_threads(1)
    teacher = _teacher(config, teacher_files)
    student = ActorCritic(config.network, student_state["shape"], config.task.v_max, config.task.w_max,
                          v_min=config.task.v_min)
    student.load_state_dict(student_state["weights"])
    student.eval()
    rng = np.random.default_rng(seed)
    stop = safety_stop(config.student_run_config(teacher.observation)) if config.collect_behind_stop else None
    envs = [_env(config, world, teacher, train=True) for world in config.worlds]
    obs_out = np.zeros((frames, *student.input_shape), np.float16)
    act_out = np.zeros((frames, 2), np.float32)
    stats = {"episodes": 0, "collisions": 0, "teacher_steps": 0}
    # drive_clean: the fit's frames get the noise the env left out, from a stream of their own
    noise = pipeline_params(config.camera, config.preprocess) if config.drive_clean and config.preprocess.noise else None
    noise_rng = np.random.default_rng([seed, 1])
    frame_planes = teacher.observation.history
    n, episode = 0, 0
    while n < frames:
        env = envs[episode % len(envs)]
        obs, _ = env.reset(seed=int(rng.integers(2**31)))
        teacher.reset(env)
        if stop:
            stop.reset()
        episode += 1
        drift = 0.0
        for step in range(config.episode_steps):
            label, mine = teacher.act(env), student.act_one(obs)
            if stop:  # every step, so its memory of recent frames is whole
                mine = stop.command(obs[0], mine)
            obs_out[n], act_out[n] = obs, label
            if noise is not None:
                obs_out[n, :frame_planes] = add_noise_to_output(obs[:frame_planes], noise, noise_rng)
            n += 1
            use_teacher = rng.random() < beta
            stats["teacher_steps"] += int(use_teacher)
            action = np.array(label if use_teacher else mine, np.float64)
            if config.turn_noise > 0:
                if step % config.turn_noise_hold == 0:
                    drift = rng.normal(0.0, config.turn_noise * config.task.w_max)
                action[1] += drift  # the env clips to the velocity limits
            obs, _, terminated, truncated, info = env.step(action)
            if stop:  # its remembered points move with what was driven
                stop.last = tuple(float(a) for a in env.last_action)
            at_goal = teacher.ends_at_goal and env.world.in_goal(env.robot.pose.x, env.robot.pose.y)
            if terminated or truncated or at_goal or n >= frames:
                stats["collisions"] += int(info["collision"] is not None)  # a goal_reward task also terminates
                break
        stats["episodes"] += 1
    for env in envs:
        env.close()
    return obs_out, act_out, stats


def _env(config: DistillConfig, world: str, teacher, train: bool):
    """The collection env: the student's depth observation (with the previous command's planes if asked), which
    for a policy teacher also keeps the teacher's (privileged_obs) with the teacher's range sensor and temporal
    context."""
    task = replace(config.task, max_episode_steps=config.episode_steps)
    preprocess = replace(config.preprocess, noise=False) if config.drive_clean else config.preprocess
    return EnvSpec(world, config.camera, preprocess, task, train=train,
                   observation=replace(teacher.observation, **config.student_keys()),
                   generator=config.generator, sim=config.sim,
                   privileged=teacher.privileged).make()


def _validate(config: DistillConfig, student: ActorCritic, student_config: RunConfig) -> list[str]:
    """Outcomes of the student on the validation episodes (seeds 0.., deterministic, the same every round)."""
    spec = eval_spec(student_config, config.validation_world, config.validation_time_s, config.sim)
    results, _ = evaluate(spec, controller_for(OnnxActor(student), student_config), config.validation_episodes,
                          seed=0, workers=config.workers)  # the actor's means in ONNX Runtime, as eval drives them
    return [r.outcome for r in results]


# -- the loop ---------------------------------------------------------------------------------------------
def distill(config: DistillConfig, run_dir: Path, force: bool, report: Callable[[dict], None]) -> dict:
    """Run every DAgger round; write student.pt (best on validation), rounds/round<k>.pt (each round's student),
    latest.pt, metrics.csv, a curve PNG."""
    teacher_files = _load_teacher(config)
    _teacher(config, teacher_files)  # refuses a depth teacher before the run directory is touched
    ckpt.fresh_run_dir(run_dir, force, "run directory exists; pass --force to start over (or depthnav resume it)")
    (run_dir / "config.yaml").write_text(yaml.safe_dump(to_dict(config), sort_keys=False))
    return _rounds(config, run_dir, teacher_files, None, report)


def is_distill_run(run_dir: Path) -> bool:
    """A run directory made by `depthnav distill` (its config names a teacher), not by `depthnav train`."""
    path = run_dir / "config.yaml"
    return path.is_file() and not (run_dir / "checkpoints").exists() and "teacher" in (load_yaml(path) or {})


def resume_distill(run_dir: Path, report: Callable[[dict], None]) -> dict:
    """Continue an interrupted DAgger run after its last finished round, to the same result as an
    uninterrupted run: the aggregate so far (data/), the student, its optimizer and the torch RNG are restored."""
    path = run_dir / "config.yaml"
    config = build(DistillConfig, load_yaml(path), path)
    if (run_dir / "summary.json").exists():
        raise RunDirError(f"{run_dir}: this distillation already finished; nothing to resume")
    latest = run_dir / "latest.pt"
    state = ckpt.load(latest) if latest.exists() else None  # killed in round 0: start the rounds again
    if state is not None and "distill_state" not in state:
        raise CheckpointError(f"{latest}: no DAgger state to resume from (written by an older depthnav)")
    return _rounds(config, run_dir, _load_teacher(config), state, report)


def _rounds(config: DistillConfig, run_dir: Path, teacher_files: list[dict] | None, state: dict | None,
            report: Callable[[dict], None]) -> dict:
    """The rounds from the first unfinished one; each ends with its data, student.pt if best, then latest.pt."""
    teacher = _teacher(config, teacher_files)
    # the student drives the teacher's gears: its actions' range is the teacher's (a reverse gear or none)
    config = replace(config, task=replace(config.task, v_min=teacher.v_min))
    teacher_sha = _teacher_sha(config)
    torch.manual_seed(config.seed)
    student_config = config.student_run_config(teacher.observation)
    probe = _env(config, config.worlds[0], teacher, train=False)
    shape = probe.observation_space.shape
    probe.close()
    student = ActorCritic(config.network, shape, config.task.v_max, config.task.w_max, v_min=config.task.v_min)
    optimizer = torch.optim.Adam(student.actor_parameters(), lr=config.lr)
    goal_planes = len(goal_bounds(student_config.observation)[0]) if student_config.task.kind == "pointgoal" else 0
    share = -(-config.frames_per_round // config.workers)
    data = RoundData(config.rounds * share * config.workers, shape)
    rows: list[dict] = []
    best, first = -1.0, 0
    if state is not None:
        saved = state["distill_state"]
        if saved["teacher_sha256"] != teacher_sha:
            raise RunDirError(f"{config.teacher}: the teacher changed since {run_dir} started; start over with --force")
        student.load_state_dict(ckpt.policy_from(state, run_dir / "latest.pt")[0].state_dict())
        optimizer.load_state_dict(saved["optimizer"])
        torch.set_rng_state(saved["torch_rng"])
        rows, best, first = list(saved["rows"]), float(saved["best"]), int(saved["round"]) + 1
        for rnd in range(first):
            data.add(*_load_round(run_dir, rnd))
    for rnd in range(first, config.rounds):
        started = time.perf_counter()
        beta = config.beta[min(rnd, len(config.beta) - 1)]
        weights = {"shape": shape, "weights": {k: v.clone() for k, v in student.state_dict().items()}}
        jobs = [(config, teacher_files, weights, beta, config.seed * 1000 + rnd * 16 + w, share)
                for w in range(config.workers)]
        parts = list(map_in_workers(_collect, jobs, config.workers, "a DAgger collection worker",
                                   doing=lambda job: f"round {rnd}'s collection"))
        collect_s = time.perf_counter() - started
        stored = data.add(np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]))
        _save_round(run_dir, rnd, *stored)
        episodes = sum(p[2]["episodes"] for p in parts)
        collisions = sum(p[2]["collisions"] for p in parts)
        del parts  # the round is in `data` now
        t0 = time.perf_counter()
        loss = _fit(student, optimizer, *data.all(), config, goal_planes)
        fit_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        outcomes = _validate(config, student, student_config)
        val_s = time.perf_counter() - t0
        success = float(np.mean([o == "success" for o in outcomes]))
        collision = float(np.mean([o == "collision" for o in outcomes]))
        row = {"round": rnd, "beta": beta, "frames": data.filled, "episodes": episodes,
               "collision_episodes": collisions, "loss": round(loss, 6), "val_success": success,
               "val_collision": collision, "collect_s": round(collect_s, 1), "fit_s": round(fit_s, 1),
               "val_s": round(val_s, 1)}
        rows.append(row)
        _write_rows(run_dir / "metrics.csv", rows)
        payload = {**ckpt.policy_payload(student, student_config), "distill_round": rnd, "val_success": success}
        # every round's student (2.7 MB each, the critic included): a 30-episode check cannot tell rounds
        # apart, a later pick on more episodes can
        ckpt.save(run_dir / "rounds" / f"round{rnd}.pt", payload)
        if success > best:  # before latest.pt: a kill in between redoes this round, which writes it again
            best = success
            ckpt.save(run_dir / "student.pt", payload)
        ckpt.save(run_dir / "latest.pt", {**payload, "distill_state": {
            "round": rnd, "rows": rows, "best": best, "optimizer": optimizer.state_dict(),
            "torch_rng": torch.get_rng_state(), "teacher_sha256": teacher_sha}})
        report(row)
    summary = {"rounds": rows, "best_val_success": best, "teacher": config.teacher, "co_teachers": list(config.co_teachers),
               "teacher_sha256": teacher_sha}
    write_json(run_dir / "summary.json", summary)
    import shutil

    shutil.rmtree(run_dir / "data", ignore_errors=True)  # the aggregate (~190 MB a round of 40k frames) is done with
    distill_curve(rows, run_dir / "distill_curve.png")
    return summary


class RoundData:
    """Every round's frames and labels in one array allocated for all rounds up front: a fit reads them without a
    concatenated copy (the pointgoal student's 1.9 GB rounds, six of them, needed twice their size that way). The
    pages are touched only as rounds fill them."""

    def __init__(self, capacity: int, shape: tuple[int, ...]):
        self.obs = np.empty((capacity, *shape), np.float16)
        self.actions = np.empty((capacity, 2), np.float32)
        self.filled = 0

    def add(self, obs: np.ndarray, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Append a round's frames and labels; returns them as stored (views)."""
        start, self.filled = self.filled, self.filled + len(obs)
        if self.filled > len(self.obs):
            raise ValueError(f"a round of {len(obs)} frames overflows the {len(self.obs)} allocated for all rounds")
        self.obs[start : self.filled], self.actions[start : self.filled] = obs, actions
        return self.obs[start : self.filled], self.actions[start : self.filled]

    def all(self) -> tuple[np.ndarray, np.ndarray]:
        return self.obs[: self.filled], self.actions[: self.filled]


def _save_round(run_dir: Path, rnd: int, obs: np.ndarray, actions: np.ndarray) -> None:
    """One round's frames and labels, written atomically as checkpoints are."""
    atomic_write(run_dir / "data" / f"round{rnd}.npz", lambda f: np.savez(f, obs=obs, actions=actions))


def _load_round(run_dir: Path, rnd: int) -> tuple[np.ndarray, np.ndarray]:
    path = run_dir / "data" / f"round{rnd}.npz"
    try:
        with np.load(path, allow_pickle=False) as data:
            return data["obs"], data["actions"]
    except Exception as exc:  # noqa: BLE001 - missing, truncated or foreign: one line
        raise RunDirError(f"{path}: round {rnd}'s DAgger data is unreadable ({first_line(exc)}); "
                          "start over with depthnav distill --force") from None


def _fit(student: ActorCritic, optimizer: torch.optim.Optimizer, obs: np.ndarray, actions: np.ndarray,
         config: DistillConfig, goal_planes: int = 0) -> float:
    """`epochs` passes of minibatch regression onto the teacher's actions; returns the last epoch's mean loss."""
    torch.set_num_threads(config.threads)
    student.train()
    target = normalized(torch.from_numpy(actions), config.task)
    weight = keyframe_weights(obs, target, config.keyframe_weight, config.keyframe_on, goal_planes)
    command = _command_planes(obs.shape[1], goal_planes)
    n = len(obs)
    losses = []
    for _ in range(config.epochs):
        order = torch.randperm(n)
        losses = []
        for start in range(0, n, config.batch_size):
            idx = order[start : start + config.batch_size]
            batch = torch.from_numpy(obs[idx.numpy()].astype(np.float32))
            if config.action_dropout > 0:
                dropped = torch.rand(len(batch)) < config.action_dropout
                batch[dropped, command] = 0.0
            dist = student.distribution(batch)
            pred = normalized(student.squash(dist.mean), config.task)
            error = (pred - target[idx]).pow(2).sum(-1)
            fit = error.mean() if weight is None else (weight[idx] * error).sum() / weight[idx].sum()
            loss = fit + 0.1 * (dist.stddev - config.student_std).pow(2).mean()
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            losses.append(loss.item())
    student.eval()
    return float(np.mean(losses))


def _command_planes(channels: int, goal_planes: int = 0) -> slice:
    """Where a depth observation holds the previous command's two planes: after the frames, before the goal's
    `goal_planes` (pointgoal: the goal's three and any memory sectors; env._with_planes appends them in that order)."""
    return slice(channels - goal_planes - 2, channels - goal_planes)


def keyframe_weights(obs: np.ndarray, target: torch.Tensor, keyframe_weight: float,
                     on: Literal["command", "slowdown"] = "command", goal_planes: int = 0) -> torch.Tensor | None:
    """Each frame's weight in the fit with keyframe weighting (None without: a plain mean, as before): 1 +
    keyframe_weight x the squared distance of the (scaled) label from the previous command in the frame's command
    planes (`slowdown`: only the speed's drop below the previous one); 1 where those are both 0 (an episode's first
    frame, which has no previous command, or a standstill)."""
    if keyframe_weight == 0:
        return None
    previous = torch.from_numpy(obs[:, _command_planes(obs.shape[1], goal_planes), 0, 0].astype(np.float32))
    fresh = (previous == 0).all(-1)
    if on == "slowdown":
        departure = (previous[:, 0] - target[:, 0]).clamp(min=0).pow(2)
    else:
        departure = (target - previous).pow(2).sum(-1)
    return torch.where(fresh, torch.ones(len(obs)), 1 + keyframe_weight * departure)


def _write_rows(path: Path, rows: list[dict]) -> None:
    text = io.StringIO()
    writer = csv.DictWriter(text, list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    write_text(path, text.getvalue())
