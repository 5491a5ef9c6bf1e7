"""Worker processes (default one per core), each running a few envs, each env with its own PyBullet client and seed.

Workers reset themselves when an episode ends and hand back the final observation (for the
truncation bootstrap) and the episode's summary; for a privileged spec (an asymmetric critic) also the
teacher's observation of each, which the critic reads. Their whole state can be read and restored, which is
what makes `depthnav resume` exact. Workers are started with "spawn" (no forked torch threads) and
exit when the trainer's end of the pipe closes, so a killed trainer leaves no orphans.

`rollout` (the fast backend's path) has each worker run the policy on its own envs' frames for a whole rollout:
one batched inference per step in every worker at once, and one pipe message per rollout instead of two per step.
The trainer sends the weights and the sampling noise (drawn from its own RNG, so resume stays exact); only then do
the workers import torch.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ..errors import WorkerFailed
from .spec import EnvSpec
from .workers import STOPS, how_it_ended, stops_held

DOING = {"reset": "resetting its envs", "step": "stepping its envs", "rollout": "collecting a rollout",
         "critic_obs": "reading the critic's observations", "get_state": "reading its envs' state for a checkpoint",
         "set_state": "restoring its envs' state"}


@dataclass
class EpisodeTracker:
    """Running totals of the episode in progress."""

    ret: float = 0.0
    length: int = 0
    terms: dict[str, float] = field(default_factory=dict)


class StepResult(NamedTuple):
    """One env's step as a worker reports it. After an episode's last step, `obs` is already the next episode's
    first observation: `episode` holds the finished one's summary and `final_obs` its last observation (for the
    truncation bootstrap). `critic` (privileged specs) is the teacher's observation now and at the episode's end."""

    obs: np.ndarray
    reward: float
    terminated: bool
    truncated: bool
    episode: dict | None
    final_obs: np.ndarray | None
    critic: tuple[np.ndarray, np.ndarray | None] | None


class _Slot:
    """One env in a worker, with its episode in progress."""

    def __init__(self, spec: EnvSpec):
        self.env = spec.make()
        self.privileged = spec.privileged
        self.tracker = EpisodeTracker()

    def reset(self, seed: int | None) -> np.ndarray:
        self.tracker = EpisodeTracker()
        return self.env.reset(seed=seed)[0]

    def step(self, action: np.ndarray) -> StepResult:
        obs, reward, terminated, truncated, info = self.env.step(action)
        tr = self.tracker
        tr.ret += reward
        tr.length += 1
        for k, v in info["reward_terms"].items():
            tr.terms[k] = tr.terms.get(k, 0.0) + v
        episode, final_obs, final_critic = None, None, None
        if terminated or truncated:
            episode = {"return": tr.ret, "length": tr.length, "collision": info["collision"],
                       "hit_class": info["hit_class"], "distance_m": info["distance_m"],
                       "goal_reached": info["goal_reached"], "terms": dict(tr.terms)}
            final_obs = obs
            final_critic = self.critic_obs()
            obs = self.reset(None)
        critic = (self.critic_obs(), final_critic) if self.privileged else None
        return StepResult(obs, reward, terminated, truncated, episode, final_obs, critic)

    def critic_obs(self) -> np.ndarray | None:
        return self.env.privileged_obs() if self.privileged else None

    def get_state(self) -> dict:
        return {"env": self.env.get_state(), "ret": self.tracker.ret, "length": self.tracker.length,
                "terms": dict(self.tracker.terms)}

    def set_state(self, state: dict) -> None:
        self.env.set_state(state["env"])
        self.tracker = EpisodeTracker(state["ret"], state["length"], dict(state["terms"]))


def _worker(conn: Any, specs: list[EnvSpec]) -> None:
    # Ctrl-C and SIGTERM (sent to a whole process group by Kubernetes or Slurm) are the trainer's to handle: it
    # checkpoints, then closes the workers
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOPS)  # started with them held (workers.stops_held)
    slots: list[_Slot] = []
    try:
        try:
            for spec in specs:
                slots.append(_Slot(spec))
        except Exception as exc:  # e.g. a bad world: say so to every command instead of dying unheard
            failure = _Failure(len(slots), f"building the env: {type(exc).__name__}: {exc}".splitlines()[0])
            while conn.recv()[0] != "close":
                conn.send(failure)
            return
        _serve(conn, slots)
    except (BrokenPipeError, ConnectionResetError, EOFError):
        pass  # the trainer went away (Ctrl-C or kill): nothing left to answer
    finally:
        for slot in slots:
            slot.env.close()
        conn.close()


def _serve(conn: Any, slots: list[_Slot]) -> None:
    """Answer the trainer's commands until it closes the pipe or says close; an exception is sent back, never hangs."""
    while True:
        try:
            cmd, arg = conn.recv()
        except EOFError:
            break
        try:
            if not _answer(conn, slots, cmd, arg):
                break
        except (BrokenPipeError, ConnectionResetError):
            raise
        except Exception as exc:  # the parent raises it with the env's index
            index = getattr(exc, "slot", None)
            conn.send(_Failure(index, f"{type(exc).__name__}: {exc}".splitlines()[0]))


@dataclass
class _Failure:
    """What a worker sends instead of an answer when one of its envs raised."""

    slot: int | None
    message: str


def _each(slots: list[_Slot], fn, args) -> list:
    out = []
    for i, (slot, arg) in enumerate(zip(slots, args)):
        try:
            out.append(fn(slot, arg))
        except Exception as exc:
            exc.slot = i  # type: ignore[attr-defined]
            raise
    return out


def _answer(conn: Any, slots: list[_Slot], cmd: str, arg: Any) -> bool:
    """Run one command; False when the worker should stop."""
    if cmd == "reset":
        conn.send(_each(slots, lambda s, seed: s.reset(seed), arg))
    elif cmd == "step":
        conn.send(_each(slots, lambda s, action: s.step(action), arg))
    elif cmd == "rollout":
        conn.send(_rollout(slots, *arg))
    elif cmd == "critic_obs":
        conn.send(_each(slots, lambda s, _: s.critic_obs(), [None] * len(slots)))
    elif cmd == "get_state":
        conn.send(_each(slots, lambda s, _: s.get_state(), [None] * len(slots)))
    elif cmd == "set_state":
        _each(slots, lambda s, state: s.set_state(state), arg)
        conn.send(True)
    elif cmd == "close":
        return False
    else:
        raise ValueError(f"unknown worker command '{cmd}'")
    return True


_POLICY: dict[str, Any] = {}  # this worker's copy of the trainer's policy (rollout), built on first use


def _rollout(slots: list[_Slot], policy: dict[str, Any], obs: np.ndarray, noise: np.ndarray) -> dict[str, Any]:
    """len(noise) steps of this worker's envs under the policy: u = mean + std * noise (the trainer's draws), a
    batched actor pass per step on one torch thread. Returns the rollout's arrays (steps x envs), each finished
    episode as (step, env, summary) with its final observation, and the last observation. The critic's values are
    left to the trainer, which computes them in large batches while the workers wait."""
    import torch

    torch.set_num_threads(1)
    build = (policy["network"], policy["shape"], policy["v_max"], policy["w_max"], None, policy["v_min"])
    if _POLICY.get("build") != build:  # the trainer's network class comes with the message: envs import no rl code
        _POLICY.update(build=build, net=policy["factory"](*build).to(memory_format=torch.channels_last))
    net = _POLICY["net"]
    net.load_state_dict({k: torch.from_numpy(v) for k, v in policy["state_dict"].items()})
    steps, k = noise.shape[:2]
    out: dict[str, Any] = {name: np.zeros((steps, k, *shape), np.float32) for name, shape in
                           (("obs", obs.shape[1:]), ("u", (2,)), ("log_prob", ()), ("rewards", ()),
                            ("terminated", ()), ("truncated", ()))}
    out["episodes"], finals = [], []
    with torch.inference_mode():
        for t in range(steps):
            x = torch.from_numpy(obs)
            dist = net.distribution(x)
            u = dist.mean + dist.stddev * torch.from_numpy(noise[t])
            out["obs"][t], out["u"][t] = obs, u.numpy()
            out["log_prob"][t] = dist.log_prob(u).sum(-1).numpy()
            results = _each(slots, lambda slot, a: slot.step(a), list(net.squash(u).numpy()))
            obs = np.stack([r.obs for r in results])
            for i, r in enumerate(results):
                out["rewards"][t, i], out["terminated"][t, i], out["truncated"][t, i] = r.reward, r.terminated, r.truncated
                if r.episode is not None:
                    out["episodes"].append((t, i, r.episode))
                    finals.append(r.final_obs)
    out["final_obs"], out["last_obs"] = finals, obs
    return out


class VecEnv:
    """Synchronous vector of envs spread over worker processes (env i lives in worker i // per_worker)."""

    def __init__(self, spec: EnvSpec, workers: int, per_worker: int):
        ctx = mp.get_context("spawn")
        self.per_worker = per_worker
        self.conns, self.procs = [], []
        for _ in range(workers):
            parent, child = ctx.Pipe()
            proc = ctx.Process(target=_worker, args=(child, [spec] * per_worker), daemon=True)
            with stops_held():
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
            self._send(w, cmd, (cmd, None if args is None else args[w * k : (w + 1) * k]))
        answers = self._gather(cmd)
        return [item for answer in answers for item in answer]

    def _send(self, w: int, cmd: str, message: tuple) -> None:
        try:
            self.conns[w].send(message)
        except (BrokenPipeError, ConnectionResetError):
            raise self._died(w, cmd) from None

    def _gather(self, cmd: str) -> list:
        """Every worker's answer (all read, so none is left in a pipe); then the first failure, if any, is raised."""
        answers, failure = [], None
        for w in range(len(self.conns)):
            try:
                answers.append(self._recv(w, cmd))
            except WorkerFailed as exc:
                failure = failure or exc
        if failure is not None:
            raise failure
        return answers

    def _died(self, w: int, cmd: str) -> WorkerFailed:
        """The error for a worker that is gone: which, how it ended, what it was doing."""
        proc = self.procs[w]
        proc.join(timeout=2)  # reap it, so its exit code or signal is known
        return WorkerFailed(f"worker {w} (pid {proc.pid}, envs {w * self.per_worker}-{(w + 1) * self.per_worker - 1}) "
                            f"died, {how_it_ended(proc.exitcode)}, while {DOING.get(cmd, cmd)}")

    def _recv(self, w: int, cmd: str) -> Any:
        """Worker w's answer; its failure (or death) becomes a WorkerFailed naming the env."""
        try:
            answer = self.conns[w].recv()
        except (EOFError, ConnectionResetError):
            raise self._died(w, cmd) from None
        if isinstance(answer, _Failure):
            env = "" if answer.slot is None else f"env {w * self.per_worker + answer.slot} "
            raise WorkerFailed(f"{env}in worker {w} failed: {answer.message}")
        return answer

    def reset(self, seeds: list[int]) -> np.ndarray:
        return np.stack(self._call("reset", seeds))

    def step(self, actions: np.ndarray) -> list[StepResult]:
        return self._call("step", list(actions))

    def rollout(self, policy: dict[str, Any], obs: np.ndarray, noise: np.ndarray) -> list[dict[str, Any]]:
        """Every worker collects len(noise) steps of its envs from obs under the policy (see `_rollout`);
        noise is (steps, envs, 2). One answer per worker, in env order."""
        k = self.per_worker
        for w in range(len(self.conns)):
            self._send(w, "rollout", ("rollout", (policy, obs[w * k : (w + 1) * k], noise[:, w * k : (w + 1) * k])))
        return self._gather("rollout")

    def critic_obs(self) -> np.ndarray:
        """Each env's teacher observation now (privileged specs): after a reset or a restored state."""
        return np.stack(self._call("critic_obs"))

    def get_states(self) -> list[dict]:
        return self._call("get_state")

    def set_states(self, states: list[dict]) -> None:
        k = self.per_worker
        for w in range(len(self.conns)):
            self._send(w, "set_state", ("set_state", states[w * k : (w + 1) * k]))
        self._gather("set_state")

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
                proc.kill()  # it ignores SIGTERM
