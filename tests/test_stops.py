"""Runs that end the way machines end them: SIGTERM, a killed worker, a failed write, a directory for a file.
Every test signals or kills a real process, or makes a real write fail (RLIMIT_FSIZE), and expects one clear line,
the right exit code within seconds, and the previous files whole."""

from __future__ import annotations

import hashlib
import json
import os
import resource
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import torch

from depthnav.config.schema import NetworkConfig, ObservationConfig, RunConfig, StageConfig
from depthnav.rl import checkpoint as ckpt
from depthnav.rl.policy import ActorCritic

LONG_CURRICULUM = """
seed: 3
ppo: {rollout_steps: 64, minibatch_size: 32, epochs: 1, workers: 2, envs_per_worker: 2}
task: {max_episode_steps: 10}
stages:
  - {name: first, world: maze, max_steps: 1000000, sim: fast}
"""


def depthnav(*args: str, limit_bytes: int | None = None) -> subprocess.Popen:
    """The CLI as a process of its own (its own session, so a kill reaches only what we aim at)."""
    def child() -> None:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        if limit_bytes is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return subprocess.Popen([sys.executable, "-m", "depthnav.cli", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=child, start_new_session=True)


def wait_for(predicate, timeout: float, proc: subprocess.Popen) -> None:
    deadline = time.time() + timeout
    while not predicate():
        if proc.poll() is not None:
            raise AssertionError(f"exited early ({proc.returncode}): {proc.stderr.read()[-2000:]}")
        if time.time() > deadline:
            proc.kill()
            raise AssertionError("timed out waiting")
        time.sleep(0.05)


def ended(proc: subprocess.Popen, within_s: float = 10.0) -> tuple[int, str]:
    """Exit code and stderr; fails if the process takes longer than `within_s` to end."""
    try:
        _, stderr = proc.communicate(timeout=within_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        raise AssertionError(f"still running {within_s} s after the signal") from None
    return proc.returncode, stderr


def children(pid: int) -> list[int]:
    """The worker processes of `pid` (multiprocessing's spawn children, not its resource tracker)."""
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        for child in (task / "children").read_text().split():
            cmdline = Path(f"/proc/{child}/cmdline").read_bytes().replace(b"\0", b" ")
            if b"spawn_main" in cmdline:
                found.append(int(child))
    return found


def one_line(stderr: str) -> str:
    lines = [line for line in stderr.strip().splitlines() if line.strip()]
    assert "Traceback" not in stderr, stderr[-3000:]
    return " ".join(lines)


@pytest.fixture
def long_curriculum(tmp_path: Path) -> Path:
    path = tmp_path / "long.yaml"
    path.write_text(textwrap.dedent(LONG_CURRICULUM))
    return path


def update_rows(run_dir: Path) -> int:
    path = run_dir / "metrics.csv"
    return path.read_text().count("\nupdate,") if path.exists() else 0


def distill_file(tmp_path: Path, frames: int, workers: int) -> Path:
    """A long distillation of a tiny ranges teacher on the fast backend (stopped by the test long before its end)."""
    teacher = ranges_teacher(tmp_path / "teacher.pt")
    cfg = tmp_path / "student.yaml"
    cfg.write_text(f"teacher: {teacher}\nworlds: [maze]\nrounds: 50\nframes_per_round: {frames}\nepochs: 1\n"
                   f"validation_episodes: 1\nvalidation_time_s: 1\nsim: fast\nworkers: {workers}\n"
                   "network: {fc1: 32, fc2: 32}\n")
    return cfg


def ranges_teacher(path: Path) -> Path:
    config = RunConfig(stages=(StageConfig(name="s", world="maze", max_steps=1),),
                       observation=ObservationConfig(kind="ranges"), network=NetworkConfig(fc1=32, fc2=32))
    torch.manual_seed(0)
    ckpt.save(path, ckpt.policy_payload(ActorCritic(config.network, (35,), 0.22, 0.5), config))
    return path


def test_sigterm_ends_train_as_ctrl_c_does(long_curriculum, tmp_path):
    run_dir = tmp_path / "run"
    proc = depthnav("train", str(long_curriculum), "--run-dir", str(run_dir))
    wait_for(lambda: update_rows(run_dir) >= 2, 240, proc)
    proc.send_signal(signal.SIGTERM)
    code, stderr = ended(proc)
    assert code == 143, stderr[-2000:]
    message = one_line(stderr)
    assert "terminated (SIGTERM)" in message and f"depthnav resume {run_dir}" in message
    assert json.loads((run_dir / "summary.json").read_text())["finished"] is False
    assert (run_dir / "learning_curve_0_first.png").read_bytes()[:4] == b"\x89PNG"
    assert ckpt.load(run_dir / "checkpoints" / "latest.pt")["progress"]["update"] >= 1
    assert not list(run_dir.rglob(".*tmp*"))  # no half-written file left behind


def test_sigterm_ends_distill_and_eval(tmp_path):
    cfg = distill_file(tmp_path, frames=300, workers=1)
    run_dir = tmp_path / "run"
    proc = depthnav("distill", str(cfg), "--run-dir", str(run_dir))
    wait_for(lambda: (run_dir / "latest.pt").exists(), 240, proc)
    proc.send_signal(signal.SIGTERM)
    code, stderr = ended(proc)
    assert code == 143, stderr[-3000:]
    assert "terminated (SIGTERM)" in one_line(stderr) and f"depthnav resume {run_dir}" in one_line(stderr)
    assert ckpt.load(run_dir / "latest.pt")["distill_state"]["round"] >= 0

    proc = depthnav("eval", "--world", "maze", "--policy", "map", "--episodes", "200", "--workers", "2")
    wait_for(lambda: len(children(proc.pid)) == 2, 120, proc)
    workers = children(proc.pid)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    code, stderr = ended(proc)
    assert code == 143 and one_line(stderr) == "terminated (SIGTERM)", stderr[-2000:]
    time.sleep(0.5)
    assert not [w for w in workers if Path(f"/proc/{w}").exists() and "Z" not in Path(f"/proc/{w}/stat").read_text().split()[2]]


def test_a_killed_eval_worker_is_one_line_and_exit_1(tmp_path):
    proc = depthnav("eval", "--world", "maze", "--policy", "map", "--episodes", "200", "--workers", "2",
                    "--json", str(tmp_path / "r.json"))
    wait_for(lambda: len(children(proc.pid)) == 2, 120, proc)
    time.sleep(1.0)
    victim = children(proc.pid)[0]
    os.kill(victim, signal.SIGKILL)
    code, stderr = ended(proc)
    assert code == 1, stderr[-2000:]
    message = one_line(stderr)
    assert message.startswith(f"stopped: an eval worker (pid {victim} killed by SIGKILL) died while the episode of seed")
    assert not (tmp_path / "r.json").exists()


def test_a_killed_training_worker_names_it_and_the_resume_command(long_curriculum, tmp_path):
    run_dir = tmp_path / "run"
    proc = depthnav("train", str(long_curriculum), "--run-dir", str(run_dir))
    wait_for(lambda: update_rows(run_dir) >= 1, 240, proc)
    victim = children(proc.pid)[0]
    os.kill(victim, signal.SIGKILL)
    code, stderr = ended(proc)
    assert code == 1, stderr[-2000:]
    message = one_line(stderr)
    assert f"(pid {victim}, envs " in message and "killed by SIGKILL" in message, message
    assert f"depthnav resume {run_dir}" in message
    ckpt.load(run_dir / "checkpoints" / "latest.pt")  # whole


def test_a_killed_distillation_worker_keeps_the_finished_rounds(tmp_path):
    cfg = distill_file(tmp_path, frames=3000, workers=2)
    run_dir = tmp_path / "run"
    proc = depthnav("distill", str(cfg), "--run-dir", str(run_dir))
    wait_for(lambda: len(children(proc.pid)) == 2, 120, proc)
    time.sleep(1.0)
    os.kill(children(proc.pid)[0], signal.SIGKILL)
    code, stderr = ended(proc)
    message = one_line(stderr)
    assert code == 1 and "killed by SIGKILL" in message and f"depthnav resume {run_dir}" in message, message


def test_a_failed_checkpoint_write_keeps_the_previous_one(tiny_curriculum, tmp_path):
    """A file-size limit below the checkpoint's size: the write fails (EFBIG), the run says which file, exit 1, and
    the checkpoint from before the limit is the one on disk, byte for byte."""
    run_dir = tmp_path / "run"
    first = subprocess.run([sys.executable, "-m", "depthnav.cli", "train", str(tiny_curriculum), "--run-dir",
                            str(run_dir), "--max-steps", "64"], capture_output=True, text=True, timeout=300)
    assert first.returncode == 0, first.stderr[-2000:]
    latest = run_dir / "checkpoints" / "latest.pt"
    data = torch.load(latest, weights_only=True)
    data["progress"]["max_steps"] = None  # unfinished: resume goes on and saves again
    torch.save(data, latest)
    before = hashlib.sha256(latest.read_bytes()).hexdigest()
    proc = depthnav("resume", str(run_dir), limit_bytes=latest.stat().st_size // 2)
    code, stderr = ended(proc, 240)
    message = one_line(stderr)
    assert code == 1, message
    assert "latest.pt: could not write it (" in message and "the previous file, if any, is kept" in message, message
    assert hashlib.sha256(latest.read_bytes()).hexdigest() == before
    assert not list(run_dir.rglob(".*.tmp-*"))


def test_a_failed_report_write_keeps_the_previous_report(tmp_path):
    report = tmp_path / "r.json"
    report.write_text('{"old": true}')
    proc = depthnav("eval", "--world", "maze", "--policy", "map", "--episodes", "1", "--json", str(report),
                    limit_bytes=1000)
    code, stderr = ended(proc, 120)
    assert code == 1 and one_line(stderr).startswith(f"stopped: {report}: could not write it (EFBIG"), stderr[-2000:]
    assert report.read_text() == '{"old": true}'


def test_a_directory_where_a_file_is_expected_says_so(tmp_path):
    for args, expected in ((["train", str(tmp_path)], "is a directory, expected a YAML file"),
                           (["eval", "--checkpoint", str(tmp_path), "--episodes", "1"], "is a directory, expected a checkpoint file"),
                           (["distill", str(tmp_path)], "is a directory, expected a YAML file")):
        proc = depthnav(*args)
        code, stderr = ended(proc, 60)
        assert code == 2 and one_line(stderr) == f"error: {tmp_path}: {expected}", (args, stderr[-1000:])
