"""Typed errors. Library code raises these; only the CLI turns them into messages and exit codes."""

from pathlib import Path


def not_a_file(path: Path, expected: str) -> str | None:
    """Why `path` cannot be read as `expected` ("a curriculum YAML file"), or None when it is a file."""
    path = Path(path)
    if path.is_file():
        return None
    if path.is_dir():
        return f"{path}: is a directory, expected {expected}"
    return f"{path}: no such file (expected {expected})"


def first_line(exc: BaseException, limit: int = 120) -> str:
    """An exception's message cut to its first line (and `limit` characters) for a one-line error (its type's name
    if it has none)."""
    text = str(exc).strip()
    return (text.splitlines()[0] if text else type(exc).__name__)[:limit]


class DepthnavError(Exception):
    """Base class: a problem the user can fix, reported as one line (exit code 2 in the CLI)."""


class ConfigError(DepthnavError):
    """A config or world file is malformed, has unknown/missing keys, wrong types or impossible values."""


class CheckpointError(DepthnavError):
    """A checkpoint is missing, truncated, foreign or of another architecture."""


class FrameError(DepthnavError):
    """A depth frame cannot be processed (NaN/inf, wrong shape or dtype, all holes)."""


class RunDirError(DepthnavError):
    """A run or export directory is in a state that refuses the command (exists, empty, foreign)."""


class WorkerFailed(Exception):
    """An env in a worker process raised: the run stops, keeps its last checkpoint (exit code 1)."""


class ParityError(Exception):
    """The exported model does not reproduce the torch policy (exit code 1)."""


class WriteFailed(Exception):
    """A file could not be written (disk full, quota, a read-only folder): the previous one stays (exit code 1)."""


class Stalled(Exception):
    """A ROS 2 peer did not answer in time (no driver, no reset service, no command): exit code 1."""


class Terminated(KeyboardInterrupt):
    """SIGTERM (what Slurm, Kubernetes, systemd and `timeout` send): handled as Ctrl-C is, exit code 143."""


class TrainingDiverged(Exception):
    """A NaN/inf loss: the run stops and keeps its last good checkpoint (exit code 1)."""
