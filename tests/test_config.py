"""Strict config loading: every bad input is one line naming file, key and expectation, exit 2."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from depthnav.cli import app
from depthnav.config.schema import RunConfig, load_run_config
from depthnav.errors import ConfigError

runner = CliRunner()

GOOD = "stages:\n  - {name: a, world: maze, max_steps: 100}\n"


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "c.yaml"
    path.write_text(text)
    return path


def test_defaults_are_the_papers_table_1(tmp_path):
    cfg = load_run_config(write(tmp_path, GOOD))
    p = cfg.ppo
    assert (p.gamma, p.gae_lambda, p.max_grad_norm, p.rollout_steps, p.minibatch_size, p.epochs, p.clip) == \
        (0.99, 0.95, 0.4, 4096, 256, 10, 0.2)
    assert (p.policy_lr, p.value_lr, p.adam_eps) == (1e-5, 3e-3, 1e-5)
    assert cfg.task.max_episode_steps == 15_000 and cfg.task.collision_penalty == -100
    assert cfg.preprocess.keep_rows == 27 and cfg.preprocess.noise_std == 15


def test_yaml_exponent_without_dot_is_a_float(tmp_path):
    cfg = load_run_config(write(tmp_path, GOOD + "ppo: {policy_lr: 3e-4}\n"))
    assert cfg.ppo.policy_lr == pytest.approx(3e-4)


def test_set_overrides_any_key(tmp_path):
    cfg = load_run_config(write(tmp_path, GOOD), ["ppo.clip=0.1", "stages.0.world=corridor", "camera.artefacts.noise=false"])
    assert cfg.ppo.clip == 0.1 and cfg.stages[0].world == "corridor" and cfg.camera.artefacts.noise is False


@pytest.mark.parametrize("text, expected", [
    ("stages: [\n", "malformed YAML"),
    (GOOD + "ppo: {clip: 0.2, clip: 0.3}\n", "duplicate key 'clip'"),
    (GOOD + "ppo: {clipp: 0.2}\n", "ppo.clipp: unknown key"),
    ("seed: 1\n", "stages: missing key"),
    (GOOD + "ppo: {epochs: ten}\n", "ppo.epochs: expected an integer, got 'ten'"),
    (GOOD + "ppo: {clip: big}\n", "ppo.clip: expected a number, got 'big'"),
    (GOOD + "camera: {hfov_deg: -87}\n", "camera.hfov_deg: must be in (0, 170) degrees, got -87.0"),
    (GOOD + "preprocess: {keep_rows: 40}\n", "preprocess.keep_rows: must be < 36"),
    (GOOD + "task: {v_max: 0.5}\n", "task.v_max: must be in (0, 0.22] m/s"),
    (GOOD + "task: {v_min: 0.1}\n", "task.v_min: must be in [-v_max, 0] m/s (0: no reverse gear), got 0.1"),
    (GOOD + "task: {wall_follow_m: 0}\n", "task.wall_follow_m: must be > 0, got 0"),
    (GOOD + "task: {wall_follow_towards_goal: true}\n", "task.wall_follow_towards_goal: needs progress_reward > 0"),
    (GOOD + "task: {step_penalty: -1}\n", "task.step_penalty: must be >= 0, got -1"),
    ("stages:\n  - {name: a, world: corridr, max_steps: 10}\n", "stages[0].world: no world named 'corridr' (known: corridor, maze, unseen)"),
    ("stages:\n  - {name: a, world: maze}\n", "stages[0].max_steps: a stage needs max_episodes or max_steps"),
])
def test_bad_config_is_one_clear_line(tmp_path, text, expected):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as exc:
        load_run_config(path)
    assert str(path) in str(exc.value) and expected in str(exc.value)
    run_dir = tmp_path / "run"
    result = runner.invoke(app, ["train", str(path), "--run-dir", str(run_dir)])
    assert result.exit_code == 2
    assert "Traceback" not in result.output
    assert expected in result.output.replace("\n", "") or expected in result.output
    assert not run_dir.exists()  # nothing written


def test_missing_file(tmp_path):
    result = runner.invoke(app, ["train", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2 and "no such file" in result.output


def test_config_round_trips_through_to_dict(tmp_path):
    from depthnav.config.strictyaml import build, to_dict

    cfg = load_run_config(write(tmp_path, GOOD))
    assert build(RunConfig, to_dict(cfg), "x") == cfg


REPO = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("path", sorted((REPO / "curricula").rglob("*.yaml")), ids=lambda p: p.stem)
def test_every_shipped_curriculum_and_distillation_file_loads(path):
    """A file in curricula/ (or curricula/experiments/) is a training curriculum or (with a teacher key, its own or
    its base's) a distillation file; both strict, `extends:` chains resolved."""
    from depthnav.config.distill import load_distill_config
    from depthnav.config.strictyaml import load_mapping

    if "teacher" in load_mapping(path):
        load_distill_config(path)
    else:
        load_run_config(path)


@pytest.mark.parametrize("path", sorted((REPO / "sweeps").glob("*.yaml")), ids=lambda p: p.name)
def test_every_shipped_sweep_file_loads(path):
    from depthnav.config.sweep import load_sweep

    load_sweep(path)


def test_extends_merges_mappings_and_replaces_lists(tmp_path):
    """A variant is its diff: `extends:` takes the base file's keys, merges nested mappings key by key and replaces
    anything else (lists included), relative to the variant's own folder; chains resolve."""
    from depthnav.config.strictyaml import load_mapping

    (tmp_path / "base.yaml").write_text(GOOD + "ppo: {epochs: 3}\n")
    (tmp_path / "v").mkdir()
    (tmp_path / "v" / "mid.yaml").write_text("extends: ../base.yaml\nppo: {clip: 0.1}\n")
    (tmp_path / "v" / "top.yaml").write_text("extends: mid.yaml\nstages: [{name: only, world: maze, max_steps: 5}]\n")
    base = load_run_config(tmp_path / "base.yaml")
    top = load_run_config(tmp_path / "v" / "top.yaml")
    assert top.ppo.clip == 0.1 and top.ppo.epochs == base.ppo.epochs  # merged, the rest kept
    assert [s.name for s in top.stages] == ["only"]  # a list replaces the base's whole
    assert "extends" not in load_mapping(tmp_path / "v" / "top.yaml")


@pytest.mark.parametrize("text, message", [
    ("extends: nowhere.yaml\n", "nowhere.yaml: no such file"),
    ("extends: [a, b]\n", "extends: expected the path of the base file"),
    ("extends: self.yaml\n", "extends itself (a cycle)"),
])
def test_bad_extends_is_one_clear_error(tmp_path, text, message):
    path = tmp_path / "self.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=re.escape(message)):
        load_run_config(path)


def test_an_extends_cycle_of_two_files_is_refused(tmp_path):
    (tmp_path / "a.yaml").write_text("extends: b.yaml\n")
    (tmp_path / "b.yaml").write_text("extends: a.yaml\n")
    with pytest.raises(ConfigError, match="a cycle"):
        load_run_config(tmp_path / "a.yaml")
