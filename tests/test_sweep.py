"""depthnav sweep on a real Ray: a local 2 rows x 2 seeds sweep, kill-and-rerun, bad sweep files, and a
two-node cluster on loopback (`ray start --head` plus a second `ray start --address`) that loses a node
mid-sweep. The last two (Ray kills, ~3 min together) are in the slow suite (`pytest -m slow`)."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from depthnav.cli import app

runner = CliRunner()
RAY = Path(sys.executable).parent / "ray"

TINY = """seed: 0
ppo: {{rollout_steps: 256, minibatch_size: 128, epochs: 1, envs_per_worker: 2, workers: 1}}
task: {{max_episode_steps: 100}}
stages:
  - {{name: maze, world: maze, max_steps: {steps}}}
"""


def write_sweep(folder: Path, steps: int = 512, seeds: str = "[0, 1]", extra: str = "") -> Path:
    (folder / "tiny.yaml").write_text(TINY.format(steps=steps))
    path = folder / "sweep.yaml"
    path.write_text("curriculum: tiny.yaml\n"
                    "rows:\n  - {name: full}\n  - {name: no_inpaint, set: [preprocess.inpaint=false]}\n"
                    f"seeds: {seeds}\n"
                    "eval: {worlds: [maze], episodes: 2, time_limit_s: 3, checkpoint: latest}\n" + extra)
    return path


def sweep_cli(*args: str, cwd: Path, env: dict | None = None, **kw) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "depthnav.cli", "sweep", *args], cwd=cwd, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env={**os.environ, **(env or {})}, **kw)


def records(out: Path) -> dict[str, dict]:
    return {f"{p.parent.parent.name}/{p.parent.name}": json.loads(p.read_text()) for p in out.glob("*/seed*/trial.json")}


def test_bad_sweep_files_are_one_line_and_exit_2(tmp_path):
    good = write_sweep(tmp_path)
    cases = {"unknown key": good.read_text() + "color: red\n",
             "bad override": good.read_text().replace("preprocess.inpaint=false", "preprocess.inpaintt=false"),
             "unknown world": good.read_text().replace("worlds: [maze]", "worlds: [mazee]"),
             "duplicate rows": good.read_text().replace("no_inpaint", "full")}
    for name, text in cases.items():
        bad = tmp_path / f"{name.replace(' ', '_')}.yaml"
        bad.write_text(text)
        result = runner.invoke(app, ["sweep", str(bad), "--out", str(tmp_path / "o")])
        assert result.exit_code == 2, (name, result.output)
        assert len(result.output.strip().splitlines()) == 1 and str(bad) in result.output, (name, result.output)
    assert not (tmp_path / "o").exists()


def test_local_sweep_runs_every_trial_then_reruns_nothing(tmp_path):
    path = write_sweep(tmp_path)
    proc = sweep_cli(str(path), "--out", str(tmp_path / "out"), cwd=tmp_path)
    output, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, output
    # progress counts trials that started, not tasks submitted: 2 CPUs run at most 2 one-CPU trials at a time
    assert "queued" in output and "3 running" not in output and "4 running" not in output, output
    done = records(tmp_path / "out")
    assert sorted(done) == ["full/seed0", "full/seed1", "no_inpaint/seed0", "no_inpaint/seed1"]
    assert all(r["status"] == "done" and 0 <= r["eval"]["maze"]["success_rate"] <= 1 for r in done.values())
    aggregate = json.loads((tmp_path / "out" / "sweep.json").read_text())
    assert [r["row"] for r in aggregate["rows"]] == ["full", "no_inpaint"]
    assert all(r["seeds_done"] == [0, 1] and "maze" in r["success"] for r in aggregate["rows"])
    assert (tmp_path / "out" / "sweep.png").stat().st_size > 0 and "| full | 2 |" in (tmp_path / "out" / "sweep.md").read_text()
    stamps = {k: (tmp_path / "out" / k / "trial.json").stat().st_mtime_ns for k in done}
    again = sweep_cli(str(path), "--out", str(tmp_path / "out"), cwd=tmp_path)
    output, _ = again.communicate(timeout=300)
    assert again.returncode == 0 and "4 done, 0 running" in output, output
    assert stamps == {k: (tmp_path / "out" / k / "trial.json").stat().st_mtime_ns for k in done}
    # --report-only aggregates what is finished and runs nothing
    (tmp_path / "out" / "no_inpaint" / "seed1" / "trial.json").unlink()
    result = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "out"), "--report-only"])
    assert result.exit_code == 0 and "3 done" in result.output and "| no_inpaint | 1 |" in result.output, result.output
    assert not (tmp_path / "out" / "no_inpaint" / "seed1" / "trial.json").exists()


def test_a_distill_sweep_trains_and_evaluates_a_student_per_row(tmp_path):
    """kind: distill: each trial is a DAgger run of the file's teacher with the row's overrides, on a real local
    Ray; the row's setting reaches the student it evaluates."""
    from depthnav.rl.checkpoint import load_policy
    from test_distill import save_policy

    teacher = save_policy(tmp_path / "teacher.pt", "ranges")
    (tmp_path / "student.yaml").write_text(
        f"teacher: {teacher}\nworlds: [maze]\nrounds: 1\nframes_per_round: 100\nepochs: 1\nvalidation_episodes: 1\n"
        "validation_world: maze\nvalidation_time_s: 1\nsim: fast\nnetwork: {fc1: 32, fc2: 32}\n")
    path = tmp_path / "sweep.yaml"
    path.write_text("kind: distill\ncurriculum: student.yaml\n"
                    "rows:\n  - {name: full}\n  - {name: no_inpaint, set: [preprocess.inpaint=false]}\n"
                    "seeds: [0]\neval: {worlds: [maze], episodes: 1, time_limit_s: 2}\n")
    proc = sweep_cli(str(path), "--out", str(tmp_path / "out"), cwd=tmp_path)
    output, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, output
    done = records(tmp_path / "out")
    assert sorted(done) == ["full/seed0", "no_inpaint/seed0"]
    assert all(r["status"] == "done" and r["steps"] == 100 and r["best_round"] == 0 for r in done.values()), done
    inpaint = {row: load_policy(tmp_path / "out" / row / "seed0/run/student.pt")[1].preprocess.inpaint
               for row in ("full", "no_inpaint")}
    assert inpaint == {"full": True, "no_inpaint": False}
    assert "| no_inpaint | 1 |" in (tmp_path / "out" / "sweep.md").read_text()
    path.write_text(path.read_text() + "max_steps: 1000\n")
    result = runner.invoke(app, ["sweep", str(path), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "max_steps" in result.output


def _wait_for(predicate, timeout: float, proc: subprocess.Popen | None = None) -> None:
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"sweep ended early: {proc.stdout.read()}")
        time.sleep(0.5)
    raise AssertionError("timed out")


def _interrupted_but_checkpointed(out: Path) -> list[Path]:
    return [d for d in out.glob("*/seed*") if (d / "run/checkpoints/latest.pt").exists() and not (d / "trial.json").exists()
            and json.loads((d / "run/summary.json").read_text() if (d / "run/summary.json").exists() else '{"steps": 0}')]


# slow suite: ~110 s here; the default suite's local sweep test covers a sweep and a rerun that redoes nothing
@pytest.mark.slow
def test_a_killed_sweep_reruns_only_unfinished_trials_from_their_checkpoints(tmp_path):
    # one trial at a time; a long enough budget that a trial is caught between checkpoints
    path = write_sweep(tmp_path, steps=1024, extra="cpus_per_trial: 2\n")
    out = tmp_path / "out"
    proc = sweep_cli(str(path), "--out", str(out), cwd=tmp_path, start_new_session=True)
    try:
        _wait_for(lambda: records(out) and any((d / "run/checkpoints/latest.pt").exists() and not (d / "trial.json").exists()
                                               for d in out.glob("*/seed*")), 600, proc)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the driver and the local Ray it started
        proc.wait()
    subprocess.run([str(RAY), "stop", "--force"], capture_output=True)
    finished = records(out)
    stamps = {k: (out / k / "trial.json").stat().st_mtime_ns for k in finished}
    rerun = sweep_cli(str(path), "--out", str(out), cwd=tmp_path)
    output, _ = rerun.communicate(timeout=900)
    assert rerun.returncode == 0, output
    after = records(out)
    assert len(after) == 4
    assert stamps == {k: (out / k / "trial.json").stat().st_mtime_ns for k in finished}  # finished ones untouched
    assert any(r["resumed"] for k, r in after.items() if k not in finished), after  # the interrupted one resumed


@pytest.fixture
def two_node_cluster(tmp_path):
    """A Ray head and a second node on this machine, one CPU each; yields (address, the second node's raylet pid)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
    subprocess.run([str(RAY), "stop", "--force"], capture_output=True)
    head = subprocess.run([str(RAY), "start", "--head", f"--port={port}", "--num-cpus=1", "--include-dashboard=false",
                           "--node-ip-address=127.0.0.1"], capture_output=True, text=True, env=env, timeout=120)
    assert head.returncode == 0, head.stderr
    before = _raylets()
    second = subprocess.run([str(RAY), "start", f"--address=127.0.0.1:{port}", "--num-cpus=1",
                             "--node-ip-address=127.0.0.1"], capture_output=True, text=True, env=env, timeout=120)
    assert second.returncode == 0, second.stderr
    (second_raylet,) = set(_raylets()) - set(before)
    try:
        yield f"127.0.0.1:{port}", second_raylet
    finally:
        subprocess.run([str(RAY), "stop", "--force"], capture_output=True, timeout=120)


def _raylets() -> list[int]:
    out = subprocess.run(["pgrep", "-f", "raylet/raylet"], capture_output=True, text=True).stdout.split()
    return [int(pid) for pid in out]


# slow suite: ~70 s here, two Ray nodes on loopback
@pytest.mark.slow
def test_a_two_node_sweep_uses_both_nodes_and_survives_losing_one(tmp_path, two_node_cluster):
    address, second_raylet = two_node_cluster
    path = write_sweep(tmp_path, steps=1024)
    out = tmp_path / "out"
    proc = sweep_cli(str(path), "--address", address, "--out", str(out), cwd=tmp_path)
    nodes = lambda: {json.loads(p.read_text())["node"] for p in out.glob("*/seed*/started.json")}  # noqa: E731
    running = lambda: [d for d in out.glob("*/seed*") if (d / "started.json").exists() and not (d / "trial.json").exists()]  # noqa: E731
    # one trial finished, one running on each node (one CPU each), each with a checkpoint
    _wait_for(lambda: len(nodes()) == 2 and records(out) and len(running()) == 2
              and all((d / "run/checkpoints/latest.pt").exists() for d in running()), 900, proc)
    assert len(nodes()) == 2  # trials landed on both nodes
    finished_before = records(out)
    os.kill(second_raylet, signal.SIGKILL)  # the second node goes away mid-sweep
    output, _ = proc.communicate(timeout=900)
    after = records(out)
    assert all(after[k] == r for k, r in finished_before.items())  # no finished trial lost
    if len(after) < 4:  # the trial that died with its node is reported, the others went on; a rerun finishes it
        assert proc.returncode == 1 and "failed" in output, output
        rerun = sweep_cli(str(path), "--address", address, "--out", str(out), cwd=tmp_path)
        output, _ = rerun.communicate(timeout=900)
        assert rerun.returncode == 0, output
        after = records(out)
        assert any(r["resumed"] for k, r in after.items() if k not in finished_before), after
    assert len(after) == 4, output


def test_a_rate_interval_stays_between_0_and_1():
    from depthnav.evaluation.sweep import _interval

    mean, lo, hi = _interval([1.0, 0.54], high=1.0)  # two seeds: t = 12.7 makes the raw interval -2.2..3.7
    assert mean == pytest.approx(0.77) and lo == 0.0 and hi == 1.0
    assert _interval([0.7, 0.74, 0.7], high=1.0)[1:] == pytest.approx(_interval([0.7, 0.74, 0.7])[1:])  # inside: as is
    assert _interval([0.5]) == (0.5, 0.5, 0.5)
