"""Training runs end to end: artefacts, stages, refusals, Ctrl-C, NaN, and exact resume after SIGKILL."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch
from typer.testing import CliRunner

from depthnav.rl import checkpoint as ckpt
from depthnav.cli import app

runner = CliRunner()


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "depthnav.cli", *args], capture_output=True, text=True, timeout=300)


def update_rows(run_dir: Path) -> int:
    path = run_dir / "metrics.csv"
    if not path.exists():
        return 0
    return sum(1 for line in path.read_text().splitlines() if line.startswith("update,"))


@pytest.fixture(scope="module")
def reference_run(tmp_path_factory) -> tuple[Path, Path]:
    """One uninterrupted two-stage run of the tiny curriculum (shared by several tests)."""
    from conftest import TINY_CURRICULUM

    base = tmp_path_factory.mktemp("ref")
    curriculum = base / "tiny.yaml"
    curriculum.write_text(TINY_CURRICULUM)
    run_dir = base / "run"
    result = run_cli("train", str(curriculum), "--run-dir", str(run_dir))
    assert result.returncode == 0, result.stderr
    return curriculum, run_dir


def test_two_stage_smoke_run_writes_every_artefact(reference_run):
    _, run_dir = reference_run
    for name in ["config.yaml", "metrics.csv", "summary.json", "learning_curve_0_first.png", "learning_curve_1_second.png",
                 "checkpoints/latest.pt", "checkpoints/best.pt", "checkpoints/stage0_first.pt", "checkpoints/stage1_second.pt"]:
        assert (run_dir / name).is_file() and (run_dir / name).stat().st_size > 0, name
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["finished"] and [s["stage"] for s in summary["stages"]] == ["first", "second"]
    assert summary["steps"] == 384 and all(s["steps"] == 192 for s in summary["stages"])
    with open(run_dir / "metrics.csv") as f:
        rows = list(csv.DictReader(f))
    assert {(r["kind"], r["stage"]) for r in rows} == {(k, s) for k in ("episode", "update") for s in ("first", "second")}
    assert sum(r["kind"] == "update" for r in rows) == 6
    latest = ckpt.load(run_dir / "checkpoints" / "latest.pt")
    assert latest["progress"]["stage"] == 2 and latest["version"] == ckpt.VERSION


def test_existing_run_dir_is_refused(reference_run):
    curriculum, run_dir = reference_run
    before = (run_dir / "metrics.csv").read_bytes()
    result = runner.invoke(app, ["train", str(curriculum), "--run-dir", str(run_dir)])
    assert result.exit_code == 2 and "depthnav resume" in result.output
    assert (run_dir / "metrics.csv").read_bytes() == before


def test_finished_run_cannot_be_resumed(reference_run):
    result = runner.invoke(app, ["resume", str(reference_run[1])])
    assert result.exit_code == 2 and "already finished" in result.output


# at the stage change in the default suite; inside either stage in the slow one (~45 s each on a busy machine)
@pytest.mark.parametrize("kill_after_updates", [pytest.param(1, marks=pytest.mark.slow), 3,
                                                pytest.param(4, marks=pytest.mark.slow)])
def test_sigkill_then_resume_is_bit_identical(reference_run, tmp_path, kill_after_updates):
    """Kill at several points (first stage, at the stage change, second stage); resume; same parameters."""
    curriculum, reference = reference_run
    run_dir = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "depthnav.cli", "train", str(curriculum), "--run-dir", str(run_dir)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 240
    while update_rows(run_dir) < kill_after_updates and proc.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert update_rows(run_dir) < 6, "the run ended before it could be killed"
    result = run_cli("resume", str(run_dir))
    assert result.returncode == 0, result.stderr
    a = ckpt.load(reference / "checkpoints" / "latest.pt")
    b = ckpt.load(run_dir / "checkpoints" / "latest.pt")
    assert a["policy"].keys() == b["policy"].keys()
    assert all(torch.equal(a["policy"][k], b["policy"][k]) for k in a["policy"])
    assert a["progress"]["step"] == b["progress"]["step"] == 384

    def rows(path):  # wall-clock columns differ, everything else must not
        with open(path / "metrics.csv") as f:
            return [{k: v for k, v in r.items() if k != "steps_per_s"} for r in csv.DictReader(f)]

    assert rows(reference) == rows(run_dir)


def test_ctrl_c_keeps_a_checkpoint_and_exits_130(tiny_curriculum, tmp_path):
    run_dir = tmp_path / "run"
    # started as a shell starts a background job, SIGINT ignored (Python keeps that): the command takes SIGINT back
    proc = subprocess.Popen([sys.executable, "-m", "depthnav.cli", "train", str(tiny_curriculum), "--run-dir", str(run_dir)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    deadline = time.time() + 240
    while update_rows(run_dir) < 2 and time.time() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr[-2000:]
    assert f"depthnav resume {run_dir}" in stderr.replace("\n", "")
    # the checkpoint is the last finished update (the second row may be written just before its save)
    assert ckpt.load(run_dir / "checkpoints" / "latest.pt")["progress"]["update"] >= 1
    assert json.loads((run_dir / "summary.json").read_text())["finished"] is False
    assert run_cli("resume", str(run_dir)).returncode == 0
    assert json.loads((run_dir / "summary.json").read_text())["finished"] is True


def test_nan_loss_stops_and_keeps_the_last_good_checkpoint(tiny_curriculum, tmp_path, monkeypatch):
    import depthnav.rl.train as training

    real_update = training.ppo_update
    calls = []

    def poisoned(policy, optimizer, batch, ppo, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            batch["returns"][0] = float("nan")
        return real_update(policy, optimizer, batch, ppo, **kwargs)

    monkeypatch.setattr(training, "ppo_update", poisoned)
    run_dir = tmp_path / "run"
    result = runner.invoke(app, ["train", str(tiny_curriculum), "--run-dir", str(run_dir)])
    assert result.exit_code == 1 and "training stopped: loss became nan" in result.output
    latest = ckpt.load(run_dir / "checkpoints" / "latest.pt")
    assert latest["progress"]["update"] == 1
    assert all(torch.isfinite(v).all() for v in latest["policy"].values())


def corrupt_files(tmp_path: Path, good: Path) -> dict[str, Path]:
    data = good.read_bytes()
    files = {"empty": b"", "truncated": data[: len(data) // 2], "garbage": os.urandom(2048)}
    out = {}
    for name, content in files.items():
        out[name] = tmp_path / f"{name}.pt"
        out[name].write_bytes(content)
    out["foreign"] = tmp_path / "foreign.pt"
    torch.save({"state_dict": {"w": torch.zeros(3)}}, out["foreign"])
    wrong = ckpt.load(good)
    wrong["policy"] = {k: torch.zeros(2) for k in wrong["policy"]}
    out["wrong_architecture"] = tmp_path / "wrong.pt"
    ckpt.save(out["wrong_architecture"], {k: v for k, v in wrong.items() if k not in ("schema", "version", "versions")})
    return out


@pytest.mark.parametrize("kind, expected", [("empty", "empty file"), ("truncated", "not a readable checkpoint"),
                                            ("garbage", "not a readable checkpoint"),
                                            ("foreign", "not a depthnav checkpoint"),
                                            ("wrong_architecture", "do not fit the network")])
def test_bad_checkpoints_are_one_line_errors(reference_run, tmp_path, kind, expected):
    _, run_dir = reference_run
    path = corrupt_files(tmp_path, run_dir / "checkpoints" / "latest.pt")[kind]
    with pytest.raises(Exception) as exc:
        ckpt.load_policy(path)
    assert expected in str(exc.value) and str(path) in str(exc.value)
    resumable = tmp_path / "run"
    (resumable / "checkpoints").mkdir(parents=True)
    (resumable / "checkpoints" / "latest.pt").write_bytes(path.read_bytes())
    result = runner.invoke(app, ["resume", str(resumable)])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert len(result.output.strip().splitlines()) == 1


def test_resume_without_a_checkpoint(tmp_path):
    result = runner.invoke(app, ["resume", str(tmp_path)])
    assert result.exit_code == 2 and "no checkpoint to resume from" in result.output


def test_init_starts_from_a_checkpoints_weights(reference_run, tmp_path):
    curriculum, reference = reference_run
    source = reference / "checkpoints" / "stage1_second.pt"
    run_dir = tmp_path / "run"
    result = runner.invoke(app, ["train", str(curriculum), "--run-dir", str(run_dir), "--init", str(source),
                                 "--max-steps", "1"])
    assert result.exit_code == 0, result.output
    assert ckpt.sha256(source) in (run_dir / "init.txt").read_text()
    start = ckpt.load(source)["policy"]
    after = ckpt.load(run_dir / "checkpoints" / "latest.pt")["policy"]  # one update of 4 small Adam steps later
    key = "actor_trunk.0.0.weight"
    assert (after[key] - start[key]).abs().max() < 0.01  # a fresh init (uniform, bound 0.2) would be far off
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"")
    result = runner.invoke(app, ["train", str(curriculum), "--run-dir", str(tmp_path / "other"), "--init", str(bad)])
    assert result.exit_code == 2 and "empty file" in result.output and not (tmp_path / "other").exists()


def test_one_worker_per_core_is_saved_resolved_and_resume_refuses_another_env_count(tiny_curriculum, tmp_path):
    import os

    import yaml

    run_dir = tmp_path / "run"
    result = runner.invoke(app, ["train", str(tiny_curriculum), "--run-dir", str(run_dir), "--workers", "0",
                                 "--max-steps", "64"])
    assert result.exit_code == 0, result.output
    assert yaml.safe_load((run_dir / "config.yaml").read_text())["ppo"]["workers"] == (os.cpu_count() or 1)
    latest = run_dir / "checkpoints" / "latest.pt"
    data = torch.load(latest, weights_only=True)
    data["progress"]["max_steps"] = None  # unfinished, so resume would run
    data["config"]["ppo"]["envs_per_worker"] = 1  # as if the run came from a machine making other envs
    torch.save(data, latest)
    result = runner.invoke(app, ["resume", str(run_dir)])
    assert result.exit_code == 2 and "exact resume needs the same count" in result.output


def test_a_run_stopped_by_max_steps_draws_its_learning_curve(tiny_curriculum, tmp_path):
    run_dir = tmp_path / "run"
    result = runner.invoke(app, ["train", str(tiny_curriculum), "--run-dir", str(run_dir), "--max-steps", "64"])
    assert result.exit_code == 0, result.output
    assert (run_dir / "learning_curve_0_first.png").read_bytes()[:4] == b"\x89PNG"
    assert "learning curves" in result.output


def test_a_stage_gated_on_validation_success_evaluates_and_keeps_the_best(tmp_path):
    curriculum = tmp_path / "gated.yaml"
    curriculum.write_text(
        "seed: 1\nppo: {rollout_steps: 32, minibatch_size: 16, epochs: 1, workers: 1, envs_per_worker: 2}\n"
        "task: {max_episode_steps: 10}\nstages:\n"
        "  - {name: gen, world: procedural:train, max_steps: 320,\n"
        "     target: {metric: validation_success, threshold: 0.0, episodes: 2, every_updates: 2, time_limit_s: 1}}\n"
        "  - {name: maze, world: maze, max_steps: 32}\n")
    run_dir = tmp_path / "run"
    result = runner.invoke(app, ["train", str(curriculum), "--run-dir", str(run_dir)])
    assert result.exit_code == 0, result.output
    rows = list(csv.DictReader(open(run_dir / "metrics.csv")))
    validation = [r for r in rows if r["kind"] == "validation"]
    assert [int(r["update"]) for r in validation] == [2]  # threshold 0: the first validation ends the stage
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["stages"][0]["reason"] == "target" and summary["stages"][0]["steps"] == 64
    best = ckpt.load(run_dir / "checkpoints" / "best_validation.pt")
    assert best["validation_world"] == "procedural:validation" and best["validation_success"] == 0.0


def test_a_test_split_cannot_gate_a_stage(tmp_path):
    curriculum = tmp_path / "peek.yaml"
    curriculum.write_text("stages:\n  - {name: s, world: maze, max_steps: 10,\n"
                          "     target: {metric: validation_success, threshold: 0.5, world: 'procedural:test'}}\n")
    result = runner.invoke(app, ["train", str(curriculum), "--run-dir", str(tmp_path / "run")])
    assert result.exit_code == 2 and "validation split only" in result.output


def test_ctrl_c_during_a_checkpoint_write_waits_for_the_file(tmp_path, monkeypatch):
    """A SIGINT raised while torch.save runs is held until the file is whole, then raised as KeyboardInterrupt."""
    import signal as sig

    real = torch.save

    def interrupted_save(obj, f):
        sig.raise_signal(sig.SIGINT)  # arrives in the middle of the write
        real(obj, f)

    monkeypatch.setattr(torch, "save", interrupted_save)
    monkeypatch.setattr(sig, "getsignal", sig.getsignal)
    previous = sig.signal(sig.SIGINT, sig.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            ckpt.save(tmp_path / "c.pt", {"x": torch.ones(3)})
    finally:
        sig.signal(sig.SIGINT, previous)
    assert torch.equal(ckpt.load(tmp_path / "c.pt")["x"], torch.ones(3))


ASYMMETRIC = """
seed: 3
observation: {kind: depth, range_encoding: inverse_depth}
ppo: {rollout_steps: 64, minibatch_size: 32, epochs: 2, workers: 2, envs_per_worker: 2, policy_lr: 3.0e-4,
      critic: privileged, critic_warmup_updates: 2}
task: {max_episode_steps: 10}
stages:
  - {name: first, world: maze, max_steps: 192}
"""


def test_an_asymmetric_critic_reads_the_teachers_ranges_warms_up_alone_and_resumes_exactly(reference_run, tmp_path):
    """ppo.critic privileged: the critic is an MLP on the 33 map ranges + last action while the actor keeps the
    depth CNN from --init; the warm-up updates leave the actor as loaded; a run continued from a checkpoint
    ends bit-identical to an uninterrupted one; the export holds the actor alone."""
    from depthnav.rl.export import export

    _, reference = reference_run
    source = reference / "checkpoints" / "stage1_second.pt"
    curriculum = tmp_path / "asym.yaml"
    curriculum.write_text(ASYMMETRIC)
    whole, part = tmp_path / "whole", tmp_path / "part"
    for run_dir, extra in ((whole, []), (part, ["--max-steps", "128"])):
        result = runner.invoke(app, ["train", str(curriculum), "--run-dir", str(run_dir), "--init", str(source), *extra])
        assert result.exit_code == 0, result.output
    start = ckpt.load(source)["policy"]
    warm = ckpt.load(part / "checkpoints" / "latest.pt")
    assert warm["critic_shape"] == [35] and warm["input_shape"] == [1, 27, 64]
    assert warm["policy"]["critic_trunk.0.weight"].shape == (512, 35)
    actor = [k for k in start if k.startswith("actor")]
    assert all(torch.equal(warm["policy"][k], start[k]) for k in actor)  # two warm-up updates: the actor waits
    final = ckpt.load(whole / "checkpoints" / "latest.pt")["policy"]
    assert not all(torch.equal(final[k], start[k]) for k in actor)  # the third update trains it
    warm["progress"]["max_steps"] = None  # as if killed after update 2: resume runs the stage to its end
    ckpt.save(part / "checkpoints" / "latest.pt", warm)
    result = runner.invoke(app, ["resume", str(part)])
    assert result.exit_code == 0, result.output
    resumed = ckpt.load(part / "checkpoints" / "latest.pt")["policy"]
    assert all(torch.equal(resumed[k], final[k]) for k in final)
    out = tmp_path / "export"
    contract = export(whole / "checkpoints" / "latest.pt", out)
    assert contract["parity"]["max_abs_diff"] <= 1e-5
