"""bench in quick mode writes every JSON key with real (positive, consistent) values."""

from __future__ import annotations

import json

import pytest

from typer.testing import CliRunner

from depthnav.cli import app
from depthnav.envs.env import DepthNavEnv
from depthnav.evaluation.evaluate import default_checkpoint
from depthnav.rl.checkpoint import load_policy

runner = CliRunner()


def test_bench_quick_writes_every_key(tmp_path, tiny_curriculum):
    path = tmp_path / "bench.json"
    # the training figures on a tiny schedule: the paper's (4096 steps, 10 epochs of two CNNs) on both backends
    # made this one test most of the suite's wall time
    result = runner.invoke(app, ["bench", "--device", "cpu", "--quick", "--sim", "--train", "--json", str(path),
                                 "--curriculum", str(tiny_curriculum)])
    assert result.exit_code == 0, result.output
    r = json.loads(path.read_text())
    for model in ("policy", "resnet18"):
        m = r[model]
        assert m["parameters"] > 0 and m["onnx_file_mb"] > 0
        for key in ("torch_eager_ms", "onnxruntime_ms", "onnxruntime_int8_ms"):
            assert m[key]["p50"] > 0
        assert m["fit_samples_per_s"] > 0
    # the shipped policy's input channels: the frame, and two command planes if it has them (action_planes)
    c = load_policy(default_checkpoint())[0].input_shape[0]
    # FLOPs counted by hand, 2 per multiply-add: conv1 8@5x5xc over 14x32 outputs, conv2 16@3x3x8 over 7x16,
    # FC 384->512, 512->256, head 256->4
    assert r["policy"]["flops"] == 2 * (8 * 25 * c * 14 * 32 + 16 * 8 * 9 * 7 * 16 + 384 * 512 + 512 * 256 + 256 * 4)
    assert r["resnet18"]["flops"] > 50 * r["policy"]["flops"]
    assert r["policy"]["parameters"] == 330_852 + 8 * 25 * (c - 1)  # actor only: what the robot runs
    assert set(r["speedup_vs_resnet18"]) == {"torch_eager_ms", "onnxruntime_ms", "onnxruntime_int8_ms"}
    assert r["deploy"]["peak_rss_mb"] > 10 and r["deploy"]["heavy_modules_loaded"] == "-"
    for world in ("maze", "corridor"):
        assert r["sim"][f"{world}_direct_steps_per_s"] > r["sim"][f"{world}_native_steps_per_s"] > 0
    for world in ("maze", "corridor", "procedural_train"):
        parts = r["sim"][f"{world}_step_ms_by_part"]
        assert set(parts) == {"direct", "fast"} and all(p[k] > 0 for p in parts.values() for k in p if k != "other")
        assert r["sim"][f"{world}_ratio_ceiling_shared_code"] > 1
        # the rest of the step (bookkeeping, resets) is shared as well, so this bound is the lower one
        assert 1 < r["sim"][f"{world}_ratio_ceiling_render_and_contact_free"] <= r["sim"][f"{world}_ratio_ceiling_shared_code"]
    assert r["sim"]["procedural_depth_reset_ms"] > 0
    assert r["sim"]["procedural_ranges_steps_per_s"] > r["sim"]["procedural_depth_steps_per_s"] > 0  # no render
    t = r["train"]
    assert t["collection_steps_per_s"] > 0 and t["update_steps_per_s"] > 0 and t["total_steps_per_s"] > 0
    assert t["update_share"] == pytest.approx(t["total_steps_per_s"] / t["update_steps_per_s"])
    assert "collection_trainer_loop_steps_per_s" not in t and r["train_fast"]["collection_trainer_loop_steps_per_s"] > 0


def test_bench_refuses_other_devices():
    result = runner.invoke(app, ["bench", "--device", "cuda"])
    assert result.exit_code == 2 and "only cpu" in result.output


def test_step_parts_are_timed_on_both_backends_and_the_functions_restored():
    from depthnav.envs import env as env_module
    from depthnav.evaluation.bench import _drive, timed_step_parts
    from depthnav.sim.camera import DepthCamera
    from depthnav.sim.fastsim import FastCamera

    from depthnav.runtime import preprocess

    originals = (DepthCamera.render, FastCamera.render, env_module.apply_artefacts, preprocess.inpaint)
    for sim in ("pybullet", "fast"):
        env = DepthNavEnv("maze", sim=sim)
        env.reset(seed=0)
        with timed_step_parts() as totals:
            seconds = _drive(env, 20)
        env.close()
        inpaint = totals.pop("inpaint")  # a part of the pipeline's time (0 if no frame had a hole)
        assert all(t > 0 for t in totals.values()) and sum(totals.values()) < seconds
        assert 0 <= inpaint < totals["pipeline"]
    assert (DepthCamera.render, FastCamera.render, env_module.apply_artefacts, preprocess.inpaint) == originals
