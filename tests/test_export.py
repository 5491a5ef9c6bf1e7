"""Export and the torch-free deploy runtime: contract, parity, refusals, Navigator == torch policy."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from depthnav.rl import checkpoint as ckpt
from depthnav.cli import app
from depthnav.config.schema import RunConfig, StageConfig
from depthnav.runtime.deploy import Navigator
from depthnav.envs.env import pipeline_params
from depthnav.errors import FrameError
from depthnav.rl.export import export
from depthnav.rl.policy import ActorCritic, DeterministicActor
from depthnav.runtime.preprocess import Pipeline

runner = CliRunner()


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """A (randomly initialised, so outputs vary) policy checkpoint and its ONNX export."""
    base = tmp_path_factory.mktemp("export")
    torch.manual_seed(0)
    config = RunConfig(stages=(StageConfig(name="a", world="maze", max_steps=1),))
    policy = ActorCritic(config.network, (1, 27, 64), 0.22, 0.5)
    with torch.no_grad():
        policy.actor_head.weight.mul_(100)  # make the actions depend visibly on the frame
        policy.actor_trunk[-2].weight.mul_(10)
    path = base / "policy.pt"
    ckpt.save(path, ckpt.policy_payload(policy, config))
    out = base / "export"
    contract = export(path, out, frames=8)
    return path, out, contract, policy, config


def test_contract_holds_everything_a_robot_needs(exported):
    path, out, contract, _, _ = exported
    assert (out / "policy.onnx").stat().st_size < 2.5e6
    assert contract["model"]["input_shape"] == [1, 1, 27, 64] and contract["model"]["output_shape"] == [1, 2]
    assert contract["preprocessing"]["size"] == [64, 36] and contract["preprocessing"]["keep_rows"] == 27
    assert contract["preprocessing"]["noise"] is False
    assert contract["grayscale"]["gray_max_m"] == 7.3
    assert contract["camera"]["width"] == 640 and contract["camera"]["hfov_deg"] == 87.0
    assert contract["limits"] == {"v_max": 0.22, "w_max": 0.5, "v_min": 0.0} and contract["control_hz"] == 10.0
    assert contract["source"]["sha256"] == ckpt_hash(path)
    assert contract["parity"]["max_abs_diff"] <= 1e-5 and contract["parity"]["passed"]
    assert "max_abs_diff" in contract["quantized"]
    assert json.loads((out / "contract.json").read_text()) == contract


def ckpt_hash(path):
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_deploy_imports_without_torch_or_pybullet():
    code = ("import sys; import depthnav.runtime.deploy; "
            "bad = [m for m in ('torch', 'pybullet', 'matplotlib') if m in sys.modules]; "
            "assert not bad, bad; print('clean')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and "clean" in out.stdout, out.stderr


def test_navigator_on_uint16_frame_equals_the_torch_policy(exported):
    _, out, _, policy, config = exported
    nav = Navigator.from_export(out)
    frames = np.load(out / "frames.npz")["frames"]
    actor = DeterministicActor(policy).eval()
    pipeline = Pipeline(pipeline_params(config.camera, config.preprocess))
    near = np.full((360, 640), 400, np.uint16)
    far = np.tile(np.linspace(500, 6000, 640).astype(np.uint16), (360, 1))
    actions = []
    for frame in [*frames, near, far]:
        obs = pipeline(frame.astype(np.float32) / 1000.0)
        with torch.no_grad():
            expected = actor(torch.from_numpy(obs[None]))[0].numpy()
        got = np.array(nav.act(frame))
        assert np.abs(got - expected).max() <= 1e-5
        actions.append(got)
    assert np.abs(actions[-1] - actions[-2]).max() > 1e-3  # the frames really drive different commands
    big = np.kron(frames[0], np.ones((2, 2), np.uint16))  # 1280x720: same aspect, any resolution
    assert np.isfinite(nav.act(big)).all()


@pytest.mark.parametrize("frame, message", [
    (np.zeros((360, 640, 3), np.uint16), "2-D depth frame"),
    (np.ones((360, 640), np.float32), "uint16"),
    (np.ones((480, 480), np.uint16), "aspect"),
    (np.zeros((360, 640), np.uint16), "all holes"),
])
def test_navigator_refuses_bad_frames(exported, frame, message):
    with pytest.raises(FrameError, match=message):
        Navigator.from_export(exported[1]).act(frame)


def test_export_refuses_non_empty_and_foreign_folders(exported, tmp_path):
    path, out, _, _, _ = exported
    before = (out / "contract.json").read_text()
    result = runner.invoke(app, ["export", "--checkpoint", str(path), "--out", str(out)])
    assert result.exit_code == 2 and "--force" in result.output
    assert (out / "contract.json").read_text() == before
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "contract.json").write_text('{"schema": "someone.else"}')
    result = runner.invoke(app, ["export", "--checkpoint", str(path), "--out", str(foreign), "--force"])
    assert result.exit_code == 2 and "foreign contract" in result.output
    assert (foreign / "contract.json").read_text() == '{"schema": "someone.else"}'


def test_replay_shadow_mode(exported, tmp_path):
    _, out, _, _, _ = exported
    result = runner.invoke(app, ["eval", "--replay", str(out / "frames.npz"), "--export", str(out),
                                 "--json", str(tmp_path / "r.json")])
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["frames"] == 8 and len(report["actions"]) == 8 and min(report["latency_ms"]) > 0
    empty = tmp_path / "empty.npz"
    np.savez(empty, depth=np.zeros(3))
    result = runner.invoke(app, ["eval", "--replay", str(empty), "--export", str(out)])
    assert result.exit_code == 2 and "no 'frames' array" in result.output


def test_a_log_encoded_policy_runs_the_same_on_the_robot(tmp_path):
    """preprocess.encoding reaches the contract, and the torch-free Navigator applies it (parity <= 1e-5)."""
    from dataclasses import replace

    from depthnav.config.schema import PreprocessConfig

    torch.manual_seed(1)
    config = RunConfig(stages=(StageConfig(name="a", world="maze", max_steps=1),),
                       preprocess=PreprocessConfig(encoding="log"))
    policy = ActorCritic(config.network, (1, 27, 64), 0.22, 0.5)
    with torch.no_grad():
        policy.actor_head.weight.mul_(100)
    path = tmp_path / "policy.pt"
    ckpt.save(path, ckpt.policy_payload(policy, config))
    contract = export(path, tmp_path / "export", frames=4)
    assert contract["preprocessing"]["encoding"] == "log" and contract["parity"]["max_abs_diff"] <= 1e-5
    nav = Navigator.from_export(tmp_path / "export")
    frame = np.tile(np.linspace(300, 4000, 640).astype(np.uint16), (360, 1))
    obs = Pipeline(replace(pipeline_params(config.camera, config.preprocess), noise=False))(frame / 1000.0)
    assert obs.shape == (1, 27, 64)
    with torch.no_grad():
        expected = DeterministicActor(policy).eval()(torch.from_numpy(obs[None].astype(np.float32)))[0].numpy()
    assert np.abs(np.array(nav.act(frame)) - expected).max() <= 1e-5


@pytest.mark.parametrize("encoding", ["linear", "log"])
def test_the_runtimes_grayscale_lookup_is_the_arithmetic_to_the_bit(encoding):
    """Navigator reads a raw frame's grayscale from a 65,536-entry table: every reading, and a frame with holes and
    the D455's whole range, give exactly depth_to_gray of the metres, as training computes them."""
    from depthnav.runtime.preprocess import depth_to_gray, gray_table

    table = gray_table(0.001, 7.3, encoding)
    readings = np.arange(65536, dtype=np.uint16)
    rng = np.random.default_rng(0)
    frame = rng.integers(0, 12000, (360, 640)).astype(np.uint16)
    frame[rng.random(frame.shape) < 0.1] = 0
    for raw in (readings, frame):
        direct = depth_to_gray(raw.astype(np.float32) * np.float32(0.001), 7.3, encoding)
        assert table[raw].dtype == direct.dtype and np.array_equal(table[raw], direct)
    assert np.unique(table[frame]).size > 200  # the frame spans many gray levels, holes stay 0
    assert table[0] == 0


@pytest.mark.parametrize("encoding", ["linear", "log"])
def test_contract_states_the_grayscale_the_runtime_applies(tmp_path, encoding):
    """A robot integrator reads contract.json: its formula, evaluated as written, is the runtime's grayscale."""
    import math

    from depthnav.config.schema import PreprocessConfig
    from depthnav.rl.export import build_contract
    from depthnav.runtime.preprocess import depth_to_gray

    config = RunConfig(stages=(StageConfig(name="a", world="maze", max_steps=1),),
                       preprocess=PreprocessConfig(encoding=encoding))
    (tmp_path / "p.pt").write_bytes(b"x")
    contract = build_contract(config, tmp_path / "p.pt", (1, 27, 64), "policy.onnx")
    g = contract["grayscale"]
    assert g["encoding"] == contract["preprocessing"]["encoding"] == encoding
    depths = np.array([0.15, 0.2, 0.5, 1.0, 2.0, 4.0, 7.0])
    if encoding == "log":
        assert g["formula"].startswith("gray = 255 * ln(depth_m / near_m) / ln(gray_max_m / near_m)")
        stated = [min(255.0, max(1.0, 255 * math.log(d / g["near_m"]) / math.log(g["gray_max_m"] / g["near_m"])))
                  for d in depths]
    else:
        assert g["formula"].startswith("gray = 255 * depth_m / gray_max_m")
        stated = [min(255.0, 255 * d / g["gray_max_m"]) for d in depths]
    runtime = depth_to_gray(depths, g["gray_max_m"], encoding)
    assert np.allclose(runtime, stated, atol=1e-3)


def test_the_onnx_actor_that_drives_eval_and_pick_gives_the_policys_actions(exported):
    """eval and pick drive the actor's means in ONNX Runtime: act_one's actions, through a pickle (to workers)."""
    import pickle

    from depthnav.rl.export import OnnxActor

    _, out, _, policy, _ = exported
    actor = pickle.loads(pickle.dumps(OnnxActor(policy)))
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs = rng.uniform(-1, 1, policy.input_shape).astype(np.float32)
        assert np.abs(actor.act_one(obs) - policy.act_one(obs)).max() < 1e-5
    with pytest.raises(ValueError, match="means only"):
        actor.act_one(obs, deterministic=False)
