"""Defects of issue 8, each with a test that failed before its fix."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from depthnav.envs.env import DepthNavEnv


def run(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=300, cwd=cwd)


def test_no_pybullet_banner_on_stdout_or_stderr(tmp_path):
    out = run("-m", "depthnav.cli", "world", "show", "maze", "--png", str(tmp_path / "m.png"))
    assert out.returncode == 0, out.stderr
    assert "pybullet build time" not in out.stdout + out.stderr
    assert out.stdout.splitlines()[0].startswith("wrote ")


@pytest.mark.parametrize("content", [b"\x80\x81\xfe binary \x00\xff", "stages: [{name: caf\xe9}]".encode("latin-1")])
def test_a_file_that_is_not_utf8_is_one_line_and_exit_2(tmp_path, content):
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(content)
    out = run("-m", "depthnav.cli", "train", str(bad), "--run-dir", str(tmp_path / "run"))
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "not a UTF-8 text file" in out.stderr and str(bad) in out.stderr
    assert not (tmp_path / "run").exists()


def test_import_depthnav_registers_the_gymnasium_ids(tmp_path):
    code = ("import depthnav, gymnasium as gym\n"
            "for i in ('depthnav/Maze-v0', 'depthnav/Procedural-v0'):\n"
            "    env = gym.make(i); env.reset(seed=0); env.close()\n"
            "print('ok')")
    out = run("-c", code, cwd=tmp_path)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_a_non_finite_action_is_rejected_by_name():
    env = DepthNavEnv("maze")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be finite"):
        env.step(np.array([np.nan, 0.0], np.float32))
    env.close()


def test_a_corrupt_z_buffer_becomes_holes_not_an_exception(monkeypatch):
    import depthnav.sim.camera as camera

    env = DepthNavEnv("maze")
    env.reset(seed=0)
    real = camera.p.getCameraImage
    far, near = env.camera_config.far_clip_m, env.camera_config.near_clip_m

    def corrupt(*args, **kwargs):
        w, h, rgb, zbuf, seg = real(*args, **kwargs)
        zbuf = np.asarray(zbuf, np.float32).reshape(h, w).copy()
        zbuf[:4, :4] = far / (far - near)  # linearizes to a division by zero: inf
        zbuf[4, :4] = np.nan
        return w, h, rgb, zbuf.ravel(), seg

    monkeypatch.setattr(camera.p, "getCameraImage", corrupt)
    depth, _ = env.camera.render(env.robot.pose)
    assert np.isfinite(depth).all() and (depth[:5, :4] == 0).all()
    obs, *_ = env.step(np.array([0.1, 0.0], np.float32))  # the pipeline inpaints the holes
    assert np.isfinite(obs).all()
    env.close()


@pytest.mark.parametrize("world", ["maze", "corridor", "procedural:validation"])
def test_soak_wall_hugging_and_corner_cutting_frames_stay_finite(world):
    """Poses within 1-5 cm of touching a wall or obstacle (hugging walls, cutting corners), every yaw, then a
    step from each: no frame raises or carries NaN/inf into the observation, on PyBullet's native and direct
    renders (the defect: a trained policy reached a state whose frame held NaN, mid-run)."""
    from dataclasses import replace

    from depthnav.config.schema import CameraConfig
    from depthnav.sim.robot import RADIUS_M, Pose

    rng = np.random.default_rng(0)
    for render, poses in (("direct", 250), ("native", 8)):
        env = DepthNavEnv(world, replace(CameraConfig(), render=render), train=True)
        env.reset(seed=1)
        done = 0
        while done < poses:
            x, y = rng.uniform(0, env.world.width_m), rng.uniform(0, env.world.height_m)
            near = rng.uniform(0.01, 0.05)
            if not env.world.is_free(x, y, RADIUS_M) or env.world.is_free(x, y, RADIUS_M + near):
                continue
            env.robot.set_pose(Pose(x, y, rng.uniform(-np.pi, np.pi)))
            if env.robot.contacts():
                continue
            obs, *_ = env.step(np.array([rng.uniform(0, 0.22), rng.uniform(-0.5, 0.5)], np.float32))
            assert np.isfinite(obs).all() and np.isfinite(env.last_depth).all()
            done += 1
        env.close()


def test_a_worker_exception_reaches_the_parent_naming_the_env(monkeypatch):
    from depthnav.config.schema import CameraConfig, PreprocessConfig, TaskConfig
    from depthnav.errors import WorkerFailed
    from depthnav.envs.spec import EnvSpec
    from depthnav.envs.vecenv import VecEnv

    vec = VecEnv(EnvSpec("maze", CameraConfig(), PreprocessConfig(), TaskConfig()), workers=2, per_worker=2)
    try:
        vec.reset([0, 1, 2, 3])
        actions = np.full((4, 2), 0.1, np.float32)
        actions[3, 0] = np.nan  # env 3 (worker 1, slot 1) raises inside the worker
        with pytest.raises(WorkerFailed, match=r"env 3 in worker 1 failed: ValueError: action must be finite"):
            vec.step(actions)
        with pytest.raises(WorkerFailed, match="unknown worker command 'dance'"):
            vec._call("dance")
        assert len(vec.step(np.full((4, 2), 0.1, np.float32))) == 4  # the workers still serve
    finally:
        vec.close()


def test_a_worker_that_cannot_build_its_env_says_why(tmp_path):
    from depthnav.config.schema import CameraConfig, PreprocessConfig, TaskConfig
    from depthnav.errors import WorkerFailed
    from depthnav.envs.spec import EnvSpec
    from depthnav.envs.vecenv import VecEnv

    vec = VecEnv(EnvSpec(str(tmp_path / "gone.yaml"), CameraConfig(), PreprocessConfig(), TaskConfig()), 1, 1)
    try:
        with pytest.raises(WorkerFailed, match=r"building the env: ConfigError: .*gone.yaml: no such file \(expected a world file\)"):
            vec.reset([0])
    finally:
        vec.close()


def test_the_wheel_packages_every_checkpoint_a_curriculum_names():
    import tomllib

    from depthnav.config.strictyaml import load_mapping

    repo = Path(__file__).resolve().parent.parent
    packaged = tomllib.loads((repo / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    names = set(packaged["depthnav._data.checkpoints"])
    wanted = {"student.pt", "paper.pt", "pointgoal.pt"}  # eval's and export's defaults
    for path in (repo / "curricula").glob("*.yaml"):
        teacher = load_mapping(path).get("teacher", "")
        if str(teacher).startswith("checkpoints/"):
            wanted.add(Path(teacher).name)
    assert wanted <= names, f"add to pyproject.toml's package-data: {sorted(wanted - names)}"
    assert all((repo / "checkpoints" / n).is_file() for n in names if "*" not in n)


def test_an_installed_wheel_finds_its_worlds_curricula_and_checkpoints(tmp_path):
    import shutil

    repo = Path(__file__).resolve().parent.parent
    source, wheel_dir, target, work = tmp_path / "src", tmp_path / "wheel", tmp_path / "site", tmp_path / "elsewhere"
    work.mkdir()
    source.mkdir()
    for name in ("pyproject.toml", "README.md", "depthnav", "worlds", "curricula", "checkpoints"):  # build off-tree
        if (repo / name).is_dir():
            shutil.copytree(repo / name, source / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(repo / name, source / name)
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", str(source),
                            "-w", str(wheel_dir)], capture_output=True, text=True, timeout=300)
    assert build.returncode == 0, build.stderr
    (wheel,) = wheel_dir.glob("*.whl")
    assert wheel.stat().st_size < 20e6  # the shipped policies and named teachers, not every experiment's checkpoint
    install = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target),
                              str(wheel)], capture_output=True, text=True, timeout=300)
    assert install.returncode == 0, install.stderr
    env = {**__import__("os").environ, "PYTHONPATH": str(target)}

    def cli(*args):
        return subprocess.run([sys.executable, "-m", "depthnav.cli", *args], capture_output=True, text=True,
                              timeout=300, cwd=work, env=env)

    where = subprocess.run([sys.executable, "-c", "import depthnav; print(depthnav.__file__)"], capture_output=True,
                           text=True, cwd=work, env=env)
    assert where.stdout.startswith(str(target))  # the wheel, not this checkout
    out = cli("eval", "--world", "unseen", "--policy", "map", "--episodes", "1")
    assert out.returncode == 0 and "success rate" in out.stdout, out.stderr
    out = cli("eval", "--world", "maze", "--episodes", "1", "--time-limit", "2", "--json", "r.json")  # default checkpoint
    assert out.returncode == 0, out.stderr
    import json

    assert json.loads((work / "r.json").read_text())["checkpoint"].startswith(str(target / "depthnav" / "_data" / "checkpoints"))
    out = cli("train", "curricula/paper.yaml", "--max-steps", "1", "--set", "ppo.rollout_steps=8",
              "--set", "ppo.minibatch_size=8", "--set", "ppo.workers=1", "--set", "ppo.envs_per_worker=1",
              "--run-dir", str(work / "run"))
    assert out.returncode == 0, out.stderr
