"""Worker processes (default one per core), each running a few envs, each env with its own PyBullet client and seed.

Workers reset themselves when an episode ends and hand back the final observation (for the
truncation bootstrap) and the episode's summary. Their whole state can be read and restored, which is
what makes `depthnav resume` exact. Workers are started with "spawn" (no forked torch threads) and
exit when the trainer's end of the pipe closes, so a killed trainer leaves no orphans.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .config import CameraConfig, GeneratorConfig, ObservationConfig, PreprocessConfig, TaskConfig


@dataclass
class EnvSpec:
    """What a worker needs to build its env (plain, picklable data)."""

    world: str
    camera: CameraConfig
    preprocess: PreprocessConfig
    task: TaskConfig
    train: bool = True
    observation: ObservationConfig = field(default_factory=ObservationConfig)
    generator: GeneratorConfig | None = None

    def make(self):
        """The env this spec describes (imported here: workers never need torch)."""
        from .env import DepthNavEnv

        return DepthNavEnv(self.world, self.camera, self.preprocess, self.task, self.train, self.observation, self.generator)


@dataclass
class EpisodeTracker:
    """Running totals of the episode in progress."""

    ret: float = 0.0
    length: int = 0
    terms: dict[str, float] = field(default_factory=dict)


class _Slot:
    """One env in a worker, with its episode in progress."""

    def __init__(self, spec: EnvSpec):
        self.env = spec.make()
        self.tracker = EpisodeTracker()

    def reset(self, seed: int | None) -> np.ndarray:
        self.tracker = EpisodeTracker()
        return self.env.reset(seed=seed)[0]

    def step(self, action: np.ndarray) -> tuple:
        obs, reward, terminated, truncated, info = self.env.step(action)
        tr = self.tracker
        tr.ret += reward
        tr.length += 1
        for k, v in info["reward_terms"].items():
            tr.terms[k] = tr.terms.get(k, 0.0) + v
        episode, final_obs = None, None
        if terminated or truncated:
            episode = {"return": tr.ret, "length": tr.length, "collision": info["collision"],
                       "hit_class": info["hit_class"], "distance_m": info["distance_m"],
                       "goal_reached": info["goal_reached"], "terms": dict(tr.terms)}
            final_obs = obs
            obs = self.reset(None)
        return obs, reward, terminated, truncated, episode, final_obs

    def get_state(self) -> dict:
        return {"env": self.env.get_state(), "ret": self.tracker.ret, "length": self.tracker.length,
                "terms": dict(self.tracker.terms)}

    def set_state(self, state: dict) -> None:
        self.env.set_state(state["env"])
        self.tracker = EpisodeTracker(state["ret"], state["length"], dict(state["terms"]))


def _worker(conn: Any, specs: list[EnvSpec]) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the trainer's to handle
    slots = [_Slot(spec) for spec in specs]
    try:
        _serve(conn, slots)
    except (BrokenPipeError, ConnectionResetError):
        pass  # the trainer went away (Ctrl-C or kill): nothing left to answer
    finally:
        for slot in slots:
            slot.env.close()
        conn.close()


def _serve(conn: Any, slots: list[_Slot]) -> None:
    """Answer the trainer's commands until it closes the pipe or says close."""
    while True:
        try:
            cmd, arg = conn.recv()
        except EOFError:
            break
        if cmd == "reset":
            conn.send([slot.reset(seed) for slot, seed in zip(slots, arg)])
        elif cmd == "step":
            conn.send([slot.step(action) for slot, action in zip(slots, arg)])
        elif cmd == "get_state":
            conn.send([slot.get_state() for slot in slots])
        elif cmd == "set_state":
            for slot, state in zip(slots, arg):
                slot.set_state(state)
            conn.send(True)
        elif cmd == "close":
            break


class VecEnv:
    """Synchronous vector of envs spread over worker processes (env i lives in worker i // per_worker)."""

    def __init__(self, spec: EnvSpec, workers: int, per_worker: int):
        ctx = mp.get_context("spawn")
        self.per_worker = per_worker
        self.conns, self.procs = [], []
        for _ in range(workers):
            parent, child = ctx.Pipe()
            proc = ctx.Process(target=_worker, args=(child, [spec] * per_worker), daemon=True)
            proc.start()
            child.close()
            self.conns.append(parent)
            self.procs.append(proc)

    @property
    def num_envs(self) -> int:
        return len(self.conns) * self.per_worker

    def _call(self, cmd: str, args: list | None = None) -> list:
        """Send one command to every worker (with its slice of args), gather the answers env by env."""
        k = self.per_worker
        for w, conn in enumerate(self.conns):
            conn.send((cmd, None if args is None else args[w * k : (w + 1) * k]))
        return [item for conn in self.conns for item in conn.recv()]

    def reset(self, seeds: list[int]) -> np.ndarray:
        return np.stack(self._call("reset", seeds))

    def step(self, actions: np.ndarray) -> list[tuple]:
        return self._call("step", list(actions))

    def get_states(self) -> list[dict]:
        return self._call("get_state")

    def set_states(self, states: list[dict]) -> None:
        k = self.per_worker
        for w, conn in enumerate(self.conns):
            conn.send(("set_state", states[w * k : (w + 1) * k]))
        for conn in self.conns:
            conn.recv()

    def close(self) -> None:
        for conn in self.conns:
            try:
                conn.send(("close", None))
            except (BrokenPipeError, OSError):
                pass
            conn.close()
        for proc in self.procs:
            proc.join(timeout=5)
            if proc.is_alive():
                proc.terminate()
