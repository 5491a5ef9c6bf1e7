"""Checkpoints: one schema with a version, written atomically, loaded with weights_only=True.

Schema (version 1), plain Python values and tensors only:
    schema, version, versions{depthnav, torch}, config (the resolved run config),
    policy, optimizer, progress{...counters, curriculum position...},
    rng{python, numpy, torch}, envs[per worker state], obs (the observation in progress)
Every integer that does not fit 64 bits (numpy's PCG64 state) is stored as a string.
"""

from __future__ import annotations

import hashlib
import random
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .. import __version__
from ..config.schema import RunConfig
from ..errors import CheckpointError, ConfigError, RunDirError, first_line, not_a_file
from ..files import atomic_write
from .policy import ActorCritic
from ..config.strictyaml import build, to_dict

SCHEMA = "depthnav.checkpoint"
VERSION = 1


def sha256(path: Path) -> str:
    """Hex digest of a file (the provenance of exports and initialised runs)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def rng_state() -> dict[str, Any]:
    """The trainer's RNG states (python, numpy global, torch) as weights_only-safe values."""
    kind, keys, pos, has_gauss, cached = np.random.get_state()
    return {"python": random.getstate(), "torch": torch.get_rng_state(),
            "numpy": {"kind": kind, "keys": torch.from_numpy(keys.astype(np.int64)), "pos": int(pos),
                      "has_gauss": int(has_gauss), "cached": float(cached)}}


def set_rng_state(state: dict[str, Any]) -> None:
    random.setstate(state["python"])
    torch.set_rng_state(state["torch"])
    n = state["numpy"]
    np.random.set_state((n["kind"], n["keys"].numpy().astype(np.uint32), n["pos"], n["has_gauss"], n["cached"]))


def fresh_run_dir(run_dir: Path, force: bool, hint: str) -> None:
    """Make an empty run (or export) directory: a non-empty one is refused unless `force`, then emptied. `hint`
    says how else to go on (e.g. the resume command)."""
    if run_dir.exists() and any(run_dir.iterdir()):
        if not force:
            raise RunDirError(f"{run_dir}: {hint}")
        shutil.rmtree(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)


def save(path: Path, payload: dict[str, Any]) -> None:
    """Write atomically: a temp file in the same folder, fsync, os.replace. A kill leaves the old file whole.

    Ctrl-C and SIGTERM are held back while the file is written (a KeyboardInterrupt inside torch.save surfaced as
    the zip writer's RuntimeError, exit 1); they are raised as soon as the write is done. A failed write (disk full,
    quota, read-only folder) is a WriteFailed naming the file, and the previous file stays.
    """
    payload = {"schema": SCHEMA, "version": VERSION,
               "versions": {"depthnav": __version__, "torch": str(torch.__version__)}, **payload}
    atomic_write(path, lambda f: torch.save(payload, f))


def load(path: Path) -> dict[str, Any]:
    """Read and check a checkpoint; every way it can be bad is a one-line CheckpointError naming the file."""
    path = Path(path)
    problem = not_a_file(path, "a checkpoint file")
    if problem:
        raise CheckpointError(problem)
    if path.stat().st_size == 0:
        raise CheckpointError(f"{path}: empty file (0 bytes), not a checkpoint")
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for truncated or foreign files
        raise CheckpointError(f"{path}: not a readable checkpoint (truncated or foreign file: {first_line(exc)})"
                              ) from None
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        raise CheckpointError(f"{path}: not a depthnav checkpoint (no '{SCHEMA}' schema)")
    if data.get("version") != VERSION:
        raise CheckpointError(f"{path}: checkpoint version {data.get('version')}, this depthnav reads {VERSION}")
    return data


def config_of(data: dict[str, Any], path: Path) -> RunConfig:
    try:
        stored = data["config"]
        ppo = stored.get("ppo", {}) if isinstance(stored, dict) else {}
        if "envs" in ppo:  # files written before ppo.envs was renamed ppo.workers
            stored = {**stored, "ppo": {**{k: v for k, v in ppo.items() if k != "envs"}, "workers": ppo["envs"]}}
        return build(RunConfig, stored, f"{path} (stored config)")
    except (ConfigError, KeyError) as exc:
        raise CheckpointError(f"{path}: stored config is invalid: {exc}") from None


def policy_from(data: dict[str, Any], path: Path) -> tuple[ActorCritic, RunConfig]:
    """Rebuild the policy a checkpoint holds; a state that does not fit the architecture is an error."""
    config = config_of(data, path)
    shape = tuple(data.get("input_shape", (1, 27, 64)))
    critic_shape = data.get("critic_shape")  # an asymmetric critic's input (files without one: the actor's)
    policy = ActorCritic(config.network, shape, config.task.v_max, config.task.w_max,
                         None if critic_shape is None else tuple(critic_shape), config.task.v_min)
    try:
        policy.load_state_dict(data["policy"])
    except (RuntimeError, KeyError, TypeError) as exc:
        first = str(exc).strip().splitlines()[0][:160]
        raise CheckpointError(f"{path}: weights do not fit the network its config describes ({first})") from None
    policy.eval()
    return policy, config


def load_policy(path: Path) -> tuple[ActorCritic, RunConfig, dict[str, Any]]:
    data = load(path)
    policy, config = policy_from(data, path)
    return policy, config, data


def policy_payload(policy: ActorCritic, config: RunConfig) -> dict[str, Any]:
    """The minimal payload of a shippable policy file (checkpoints/paper.pt)."""
    return {"config": to_dict(config), "policy": policy.state_dict(), "input_shape": list(policy.input_shape),
            "critic_shape": list(policy.critic_shape)}
