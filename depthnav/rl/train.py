"""The training loop: curriculum stages of PPO on N worker envs, checkpointed after every update.

Read top to bottom: `train()` runs stages; each stage collects rollouts, updates, logs and checks
its stop criteria; after every update the whole run state goes to latest.pt, so a run killed at any
moment loses at most one rollout and `resume()` continues it bit-exactly (same seed, same threads).
"""

from __future__ import annotations

import csv
import os
import random
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np
import torch
import yaml

from ..config.schema import RunConfig, StageConfig
from ..config.strictyaml import to_dict
from ..envs.episodes import controller_for, eval_spec, evaluate
from ..envs.spec import EnvSpec
from ..envs.vecenv import VecEnv
from ..errors import CheckpointError, RunDirError, WriteFailed
from ..files import write_json
from . import checkpoint as ckpt
from .curves import learning_curve
from .export import OnnxActor
from .policy import ActorCritic
from .ppo import RolloutBuffer, UpdateStats, compute_gae, make_optimizer, ppo_update

METRIC_FIELDS = ["kind", "stage", "update", "step", "episode", "return", "length", "collision", "hit_class",
                 "distance_m", "policy_loss", "value_loss", "entropy", "approx_kl", "clip_fraction", "steps_per_s",
                 "rolling_return", "collision_free_rate", "validation_success"]
PLOT_EVERY_UPDATES = 5


@dataclass
class Progress:
    """Counters and curriculum position: everything about the run but weights, RNGs and envs."""

    max_steps: int | None
    step: int = 0
    update: int = 0
    stage: int = 0
    stage_steps: int = 0
    stage_episodes: int = 0
    episodes: int = 0
    window: list[list[float]] = field(default_factory=list)  # [return, collided] of this stage's recent episodes
    best: float | None = None
    validation: float | None = None  # the stage's latest validation success (metric validation_success)
    best_validation: float | None = None
    metrics_bytes: int = 0
    stages_done: list[dict[str, Any]] = field(default_factory=list)

    def rolling(self, window: int) -> tuple[float, float]:
        recent = self.window[-window:]
        if not recent:
            return float("nan"), float("nan")
        return float(np.mean([r for r, _ in recent])), float(1 - np.mean([c for _, c in recent]))


def num_workers(config: RunConfig) -> int:
    return config.ppo.workers or os.cpu_count() or 1


def resolved(config: RunConfig) -> RunConfig:
    """The config with `workers: 0` (one per core) made explicit, so a run resumes with the same envs anywhere."""
    return replace(config, ppo=replace(config.ppo, workers=num_workers(config)))


def stage_seeds(config: RunConfig, stage: int, n: int) -> list[int]:
    """Distinct, reproducible seeds per (run seed, stage, worker)."""
    return [int(np.random.SeedSequence([config.seed, stage, i]).generate_state(1)[0]) for i in range(n)]


def env_spec(config: RunConfig, stage: StageConfig) -> EnvSpec:
    task = config.task if stage.max_episode_steps is None else replace(config.task, max_episode_steps=stage.max_episode_steps)
    return EnvSpec(stage.world, config.camera, config.preprocess, task, train=True, observation=config.observation,
                   generator=stage.generator, sim=stage.sim, privileged=config.ppo.critic == "privileged")


def stage_finished(stage: StageConfig, progress: Progress) -> str | None:
    """Why the stage stops now (budget or target), or None."""
    if stage.max_steps is not None and progress.stage_steps >= stage.max_steps:
        return "step budget"
    if stage.max_episodes is not None and progress.stage_episodes >= stage.max_episodes:
        return "episode budget"
    if stage.target is not None and stage.target.metric == "validation_success":
        return "target" if progress.validation is not None and progress.validation >= stage.target.threshold else None
    if stage.target is not None and len(progress.window) >= stage.target.window:
        mean_return, free_rate = progress.rolling(stage.target.window)
        value = free_rate if stage.target.metric == "collision_free_rate" else mean_return
        if value >= stage.target.threshold:
            return "target"
    return None


class Trainer:
    """Owns the policy, optimizer, run directory and metrics file of one run."""

    def __init__(self, config: RunConfig, run_dir: Path, progress: Progress, report: Callable[[dict], None]):
        self.config, self.run_dir, self.progress, self.report = config, run_dir, progress, report
        probe = env_spec(config, config.stages[0]).make()  # one throwaway env tells the observation shape
        self.obs_shape = probe.observation_space.shape
        self.critic_shape = None  # the critic reads the actor's observation
        if config.ppo.critic == "privileged":
            self.critic_shape = (probe.privileged_bounds()[0].size * config.observation.history,)
        probe.close()
        task = config.task
        self.policy = ActorCritic(config.network, self.obs_shape, task.v_max, task.w_max, self.critic_shape, task.v_min)
        self.policy.to(memory_format=torch.channels_last)  # max-pool and conv backward run ~2x faster so on CPU
        self.optimizer = make_optimizer(self.policy, config.ppo)
        self.workers = num_workers(config)
        self.n_envs = self.workers * config.ppo.envs_per_worker
        self.tb = _tensorboard(run_dir)

    # -- the loop -----------------------------------------------------------------------------------
    def run(self, env_states: list[dict] | None = None, obs: np.ndarray | None = None) -> None:
        try:
            self._run(env_states, obs)
        finally:  # also on Ctrl-C or --max-steps: summary.json says how far the run got, the curve is current
            self.write_summary()
            self.draw_current_curve()

    def _run(self, env_states: list[dict] | None, obs: np.ndarray | None) -> None:
        cfg, pr = self.config, self.progress
        while pr.stage < len(cfg.stages) and not self.capped():
            stage = cfg.stages[pr.stage]
            vec = VecEnv(env_spec(cfg, stage), self.workers, cfg.ppo.envs_per_worker)
            try:
                if env_states is not None:
                    vec.set_states(env_states)
                else:
                    obs = vec.reset(stage_seeds(cfg, pr.stage, self.n_envs))
                    self.save_latest(vec, obs)
                env_states = None
                while True:
                    started = time.perf_counter()
                    buffer, obs = self.collect(vec, obs, stage)
                    stats = self.update(buffer)
                    self.validate(stage)
                    reason = stage_finished(stage, pr)
                    self.log_update(stage, stats, time.perf_counter() - started, final=reason is not None)
                    if reason is not None:
                        self.end_stage(stage, reason)
                        break
                    self.save_latest(vec, obs)
                    if self.capped():
                        break
            finally:
                vec.close()

    def capped(self) -> bool:
        return self.progress.max_steps is not None and self.progress.step >= self.progress.max_steps

    def collect(self, vec: VecEnv, obs: np.ndarray, stage: StageConfig) -> tuple[dict[str, torch.Tensor], np.ndarray]:
        if stage.sim == "fast" and not self.critic_shape:
            return self.collect_in_workers(vec, obs, stage)
        cfg, pr = self.config, self.progress
        steps = max(1, cfg.ppo.rollout_steps // self.n_envs)
        buf = RolloutBuffer(steps, self.n_envs, self.obs_shape, self.critic_shape)
        final_values: list[tuple[int, int, np.ndarray]] = []
        torch.set_num_threads(1)  # the workers need the other cores while collecting
        critic = vec.critic_obs() if self.critic_shape else obs  # what the critic reads of the current step
        for t in range(steps):
            action, u, log_prob, value = self.policy.act(torch.from_numpy(obs), critic_obs=torch.from_numpy(critic))
            buf.obs[t], buf.u[t], buf.log_prob[t], buf.values[t] = obs, u.numpy(), log_prob.numpy(), value.numpy()
            if self.critic_shape:
                buf.critic_obs[t] = critic
            results = vec.step(action.numpy())
            obs = np.stack([r.obs for r in results])
            critic = np.stack([r.critic[0] for r in results]) if self.critic_shape else obs
            for i, r in enumerate(results):
                buf.rewards[t, i], buf.terminated[t, i], buf.truncated[t, i] = r.reward, r.terminated, r.truncated
                if r.episode is not None:
                    final_values.append((t, i, r.critic[1] if self.critic_shape else r.final_obs))
                    self.log_episode(stage, r.episode)
            pr.step += self.n_envs
            pr.stage_steps += self.n_envs
        with torch.no_grad():
            buf.next_values[:-1] = buf.values[1:]
            buf.next_values[-1] = self.policy.value(torch.from_numpy(critic)).numpy()
            if final_values:
                finals = torch.from_numpy(np.stack([f for _, _, f in final_values]))
                for (t, i, _), v in zip(final_values, self.policy.value(finals).numpy()):
                    buf.next_values[t, i] = v
        adv, ret = compute_gae(buf.rewards, buf.values, buf.next_values, buf.terminated, buf.truncated,
                               cfg.ppo.gamma, cfg.ppo.gae_lambda)
        return buf.flat(adv, ret), obs

    def collect_in_workers(self, vec: VecEnv, obs: np.ndarray, stage: StageConfig
                           ) -> tuple[dict[str, torch.Tensor], np.ndarray]:
        """The fast backend's rollout: each worker runs the policy on its own envs (VecEnv.rollout), from sampling
        noise this process draws; the episodes are logged in the order the step loop of `collect` logs them."""
        cfg, pr = self.config, self.progress
        steps = max(1, cfg.ppo.rollout_steps // self.n_envs)
        noise = torch.randn(steps, self.n_envs, 2).numpy()
        policy = {"factory": ActorCritic, "network": cfg.network, "shape": self.obs_shape, "v_max": cfg.task.v_max,
                  "w_max": cfg.task.w_max, "v_min": cfg.task.v_min,
                  # numpy, not tensors: a tensor crosses the pipe as shared memory whose file descriptor the worker
                  # fetches from this process afterwards, and a worker killed in that exchange printed a traceback here
                  "state_dict": {k: v.detach().cpu().numpy() for k, v in self.policy.state_dict().items()}}
        parts = vec.rollout(policy, obs, noise)
        buf = RolloutBuffer(steps, self.n_envs, self.obs_shape)
        for name in ("obs", "u", "log_prob", "rewards", "terminated", "truncated"):
            getattr(buf, name)[:] = np.concatenate([part[name] for part in parts], axis=1)
        ended = []  # (t, env, summary, final observation) of every finished episode, in the step loop's order
        for w, part in enumerate(parts):
            for (t, i, episode), final in zip(part["episodes"], part["final_obs"]):
                ended.append((t, w * vec.per_worker + i, episode, final))
        ended.sort(key=lambda e: (e[0], e[1]))
        last_obs = np.concatenate([part["last_obs"] for part in parts])
        torch.set_num_threads(self.workers)  # the workers wait: the critic's values in large batches on their cores
        frames = np.concatenate([buf.obs.reshape(-1, *self.obs_shape), last_obs] + [e[3][None] for e in ended])
        values = self.values(frames)
        buf.values[:] = values[: steps * self.n_envs].reshape(steps, self.n_envs)
        buf.next_values[:-1] = buf.values[1:]
        buf.next_values[-1] = values[steps * self.n_envs : (steps + 1) * self.n_envs]
        for (t, i, _, _), value in zip(ended, values[(steps + 1) * self.n_envs :]):
            buf.next_values[t, i] = value
        by_step: dict[int, list[dict]] = {}
        for t, _, episode, _ in ended:
            by_step.setdefault(t, []).append(episode)
        for t in range(steps):
            for episode in by_step.get(t, []):
                self.log_episode(stage, episode)
            pr.step += self.n_envs
            pr.stage_steps += self.n_envs
        adv, ret = compute_gae(buf.rewards, buf.values, buf.next_values, buf.terminated, buf.truncated,
                               cfg.ppo.gamma, cfg.ppo.gae_lambda)
        return buf.flat(adv, ret), last_obs

    @torch.no_grad()
    def values(self, frames: np.ndarray, chunk: int = 1024) -> np.ndarray:
        """V of many frames, a chunk at a time."""
        return np.concatenate([self.policy.value(torch.from_numpy(frames[i : i + chunk])).numpy()
                               for i in range(0, len(frames), chunk)])

    def update(self, batch: dict[str, torch.Tensor]) -> UpdateStats:
        torch.set_num_threads(1)  # ppo.threads is the update's own: one torch thread for each of actor and critic
        warmup = self.progress.update < self.config.ppo.critic_warmup_updates
        stats = ppo_update(self.policy, self.optimizer, batch, self.config.ppo, train_actor=not warmup)
        self.progress.update += 1
        return stats

    def validate(self, stage: StageConfig) -> None:
        """The validation_success metric: deterministic episodes on the validation split, every few updates."""
        target, pr = stage.target, self.progress
        if target is None or target.metric != "validation_success" or pr.update % target.every_updates != 0:
            return
        torch.set_num_threads(1)
        self.policy.eval()
        spec = eval_spec(self.config, target.world, target.time_limit_s, stage.sim)
        # the rollout workers wait meanwhile, so the episodes go to as many processes (the same results as one;
        # a teacher's 30-episode check on 2 cores: 18.4 -> 13.2 s, process start included)
        # the actor's means in ONNX Runtime: the torch policy's episodes, faster (docs/results.md section 7)
        results, _ = evaluate(spec, controller_for(OnnxActor(self.policy), self.config), target.episodes,
                              seed=0, workers=min(self.workers, target.episodes))
        pr.validation = float(np.mean([r.outcome == "success" for r in results]))
        self.write_row({"kind": "validation", "stage": stage.name, "update": pr.update, "step": pr.step,
                        "validation_success": round(pr.validation, 4)})
        if pr.best_validation is None or pr.validation > pr.best_validation:
            pr.best_validation = pr.validation
            ckpt.save(self.run_dir / "checkpoints" / "best_validation.pt",
                      {**self.policy_file(), "stage": stage.name, "validation_success": pr.validation,
                       "validation_world": target.world})

    # -- logging ------------------------------------------------------------------------------------
    def write_row(self, row: dict[str, Any]) -> None:
        path = self.run_dir / "metrics.csv"
        new = not path.exists() or path.stat().st_size == 0
        try:  # appended, not rewritten: resume cuts the file back to the checkpoint's length, a torn row included
            with open(path, "a", newline="") as f:
                writer = csv.DictWriter(f, METRIC_FIELDS)
                if new:
                    writer.writeheader()
                writer.writerow({k: ("" if v is None else v) for k, v in row.items()})
        except OSError as exc:
            raise WriteFailed(f"{path}: could not append a row ({exc.strerror}); the last checkpoint is kept") from None

    def log_episode(self, stage: StageConfig, episode: dict[str, Any]) -> None:
        pr = self.progress
        pr.episodes += 1
        pr.stage_episodes += 1
        collided = episode["collision"] is not None
        pr.window.append([float(episode["return"]), float(collided)])
        window = stage.target.window if stage.target else 100
        pr.window = pr.window[-window:]
        self.write_row({"kind": "episode", "stage": stage.name, "update": pr.update, "step": pr.step,
                        "episode": pr.stage_episodes, "return": round(episode["return"], 4),
                        "length": episode["length"], "collision": episode["collision"],
                        "hit_class": episode["hit_class"], "distance_m": round(episode["distance_m"], 4)})
        if self.tb:
            self.tb.add_scalar(f"{stage.name}/episode_return", episode["return"], pr.step)
            for name, value in episode["terms"].items():
                self.tb.add_scalar(f"{stage.name}/reward/{name}", value, pr.step)

    def log_update(self, stage: StageConfig, stats: UpdateStats, seconds: float, final: bool) -> None:
        pr = self.progress
        window = stage.target.window if stage.target else 100
        mean_return, free_rate = pr.rolling(window)
        speed = self.config.ppo.rollout_steps / max(seconds, 1e-9)
        self.write_row({"kind": "update", "stage": stage.name, "update": pr.update, "step": pr.step,
                        "episode": pr.stage_episodes, "policy_loss": round(stats.policy_loss, 6),
                        "value_loss": round(stats.value_loss, 6), "entropy": round(stats.entropy, 6),
                        "approx_kl": round(stats.approx_kl, 6), "clip_fraction": round(stats.clip_fraction, 6),
                        "steps_per_s": round(speed, 1), "rolling_return": round(mean_return, 4),
                        "collision_free_rate": round(free_rate, 4)})
        if self.tb:
            for name, value in vars(stats).items():
                self.tb.add_scalar(f"{stage.name}/loss/{name}", value, pr.step)
        if pr.update % PLOT_EVERY_UPDATES == 0 or final:
            learning_curve(self.run_dir / "metrics.csv", stage.name, stage.world,
                           self.run_dir / f"learning_curve_{pr.stage}_{stage.name}.png")
        if len(pr.window) >= min(window, 10) and (pr.best is None or mean_return > pr.best):
            pr.best = mean_return
            ckpt.save(self.run_dir / "checkpoints" / "best.pt", {**self.policy_file(), "stage": stage.name,
                                                                 "rolling_return": mean_return})
        self.report({"stage": stage.name, "stage_index": pr.stage, "episodes": pr.stage_episodes, "step": pr.step,
                     "stage_steps": pr.stage_steps, "steps_per_s": speed, "mean_return": mean_return,
                     "collision_rate": 1 - free_rate if free_rate == free_rate else float("nan")})

    # -- checkpoints --------------------------------------------------------------------------------
    def policy_file(self) -> dict[str, Any]:
        return ckpt.policy_payload(self.policy, self.config)

    def state(self, env_states: list[dict] | None, obs: np.ndarray | None) -> dict[str, Any]:
        metrics = self.run_dir / "metrics.csv"
        self.progress.metrics_bytes = metrics.stat().st_size if metrics.exists() else 0
        return {**self.policy_file(), "optimizer": self.optimizer.state_dict(), "progress": vars(self.progress).copy(),
                "rng": ckpt.rng_state(), "envs": env_states,
                "obs": None if obs is None else torch.from_numpy(obs.copy())}

    def save_latest(self, vec: VecEnv, obs: np.ndarray) -> None:
        ckpt.save(self.run_dir / "checkpoints" / "latest.pt", self.state(vec.get_states(), obs))

    def end_stage(self, stage: StageConfig, reason: str) -> None:
        pr = self.progress
        mean_return, free_rate = pr.rolling(stage.target.window if stage.target else 100)
        pr.stages_done.append({"stage": stage.name, "world": stage.world, "reason": reason,
                               "episodes": pr.stage_episodes, "steps": pr.stage_steps,
                               "converged": reason == "target", "rolling_return": mean_return,
                               "collision_free_rate": free_rate})
        ckpt.save(self.run_dir / "checkpoints" / f"stage{pr.stage}_{stage.name}.pt", self.policy_file())
        pr.stage += 1
        pr.stage_steps = pr.stage_episodes = 0
        pr.window, pr.best, pr.validation = [], None, None
        ckpt.save(self.run_dir / "checkpoints" / "latest.pt", self.state(None, None))

    def draw_current_curve(self) -> None:
        """The learning curve of the stage in progress (a stage that ended drew its own)."""
        pr, stages = self.progress, self.config.stages
        metrics = self.run_dir / "metrics.csv"
        if pr.stage < len(stages) and pr.stage_episodes > 0 and metrics.exists():
            stage = stages[pr.stage]
            learning_curve(metrics, stage.name, stage.world, self.run_dir / f"learning_curve_{pr.stage}_{stage.name}.png")

    def write_summary(self) -> None:
        pr = self.progress
        summary = {"finished": pr.stage >= len(self.config.stages), "steps": pr.step, "updates": pr.update,
                   "episodes": pr.episodes, "stages": pr.stages_done, "max_steps": pr.max_steps}
        write_json(self.run_dir / "summary.json", summary)


def _tensorboard(run_dir: Path):
    try:
        from torch.utils.tensorboard import SummaryWriter
    except ImportError:  # tensorboard is optional
        return None
    return SummaryWriter(str(run_dir / "tb"))


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


def start(config: RunConfig, run_dir: Path, max_steps: int | None, force: bool, report: Callable[[dict], None],
          init: Path | None = None) -> Trainer:
    """Set up a fresh run directory and run it to its end (the first stage from `init`'s weights, if given)."""
    init_policy = None
    if init is not None:  # read it before touching the run directory: a bad file must not cost a run
        init_policy, _ = ckpt.policy_from(ckpt.load(init), init)
    ckpt.fresh_run_dir(run_dir, force, f"run directory exists; continue it with `depthnav resume {run_dir}` "
                                        "or pass --force to start over")
    config = resolved(config)
    (run_dir / "config.yaml").write_text(yaml.safe_dump(to_dict(config), sort_keys=False))
    seed_everything(config.seed)
    trainer = Trainer(config, run_dir, Progress(max_steps=max_steps), report)
    if init_policy is not None:
        if tuple(init_policy.input_shape) != tuple(trainer.obs_shape):
            raise CheckpointError(f"{init}: input {init_policy.input_shape} does not fit this run's {trainer.obs_shape}")
        try:
            if trainer.policy.asymmetric and not init_policy.asymmetric:  # a depth student: its actor, a new critic
                trainer.policy.actor_trunk.load_state_dict(init_policy.actor_trunk.state_dict())
                trainer.policy.actor_head.load_state_dict(init_policy.actor_head.state_dict())
            else:
                trainer.policy.load_state_dict(init_policy.state_dict())
        except RuntimeError:
            raise CheckpointError(f"{init}: weights do not fit this run's network") from None
        (run_dir / "init.txt").write_text(f"first stage initialised from {init} (sha256 {ckpt.sha256(init)})\n")
    trainer.run()
    return trainer


def resume(run_dir: Path, report: Callable[[dict], None]) -> Trainer:
    """Continue a run exactly where its latest checkpoint left it, to the end its train command set."""
    path = run_dir / "checkpoints" / "latest.pt"
    if not run_dir.is_dir():
        raise RunDirError(f"{run_dir}: no such run directory")
    if not path.exists():
        raise CheckpointError(f"{path}: no checkpoint to resume from (was this run started by depthnav train?)")
    data = ckpt.load(path)
    config = ckpt.config_of(data, path)
    try:
        progress = Progress(**data["progress"])
    except (KeyError, TypeError) as exc:
        raise CheckpointError(f"{path}: progress record is malformed ({exc})") from None
    if progress.stage >= len(config.stages) or (progress.max_steps is not None and progress.step >= progress.max_steps):
        raise RunDirError(f"{run_dir}: this run already finished (step {progress.step}); nothing to resume")
    metrics = run_dir / "metrics.csv"
    if metrics.exists():  # drop rows written after the checkpoint: they will be written again
        with open(metrics, "r+b") as f:
            f.truncate(progress.metrics_bytes)
    trainer = Trainer(config, run_dir, progress, report)
    if data["envs"] is not None and len(data["envs"]) != trainer.n_envs:
        raise CheckpointError(f"{path}: the run was checkpointed with {len(data['envs'])} envs, this config makes "
                              f"{trainer.n_envs} (workers {trainer.workers} x {config.ppo.envs_per_worker}); "
                              "exact resume needs the same count")
    policy, _ = ckpt.policy_from(data, path)
    trainer.policy.load_state_dict(policy.state_dict())
    trainer.optimizer.load_state_dict(data["optimizer"])
    ckpt.set_rng_state(data["rng"])
    obs = None if data["obs"] is None else data["obs"].numpy()
    trainer.run(env_states=data["envs"], obs=obs)
    return trainer
