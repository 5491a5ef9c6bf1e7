"""The paper's pipeline: shapes, dtype, range, hole handling, switchable steps."""

from __future__ import annotations

import numpy as np
import pytest

from depthnav.errors import FrameError
from depthnav.runtime.preprocess import Pipeline, PipelineParams, depth_to_gray, inpaint, measured_pixels, resize


def frame(h=360, w=640, seed=0):
    rng = np.random.default_rng(seed)
    depth = np.tile(np.linspace(0.5, 5.0, w, dtype=np.float32), (h, 1))
    holes = rng.random((h, w)) < 0.1
    depth[holes] = 0
    depth[100:140, 200:260] = 0  # a block of missing data
    return depth


def test_full_pipeline_shape_dtype_range():
    out = Pipeline(PipelineParams())(frame(), np.random.default_rng(0), train=True)
    assert out.shape == (1, 27, 64) and out.dtype == np.float32
    assert out.min() >= -1 and out.max() <= 1


def test_inpainting_leaves_no_hole():
    stages = Pipeline(PipelineParams()).stages(frame())
    assert (stages["cropped"] == 0).any()
    assert (stages["inpainted"] > 0).all()


def test_the_measured_pixels_are_those_inpainting_did_not_fill():
    stages = Pipeline(PipelineParams()).stages(frame())
    measured = measured_pixels(stages)
    assert measured.shape == stages["output"].shape and np.array_equal(measured, stages["cropped"] > 0)
    assert not measured.all() and (stages["inpainted"][~measured] > 0).all()  # the filled-in pixels
    assert measured_pixels(Pipeline(PipelineParams(inpaint=False)).stages(frame())) is None  # holes stay 0 there


def test_resize_averages_valid_pixels_only():
    gray = np.full((360, 640), 100.0, np.float32)
    gray[::2, ::2] = 0  # a quarter of the pixels missing everywhere
    small = resize(gray, (64, 36))
    assert small.shape == (36, 64)
    assert np.allclose(small, 100.0)  # a plain INTER_AREA would read 75 ("nearer")
    gray[:, :320] = 0
    assert (resize(gray, (64, 36))[:, :32] == 0).all()


def test_grayscale_scale_is_fixed_not_per_frame():
    a = depth_to_gray(np.full((4, 4), 2.0, np.float32), 7.3)
    assert np.allclose(a, 255 * 2.0 / 7.3)


def test_nan_and_inf_are_rejected_before_inpainting():
    bad = frame()
    bad[5, 5] = np.nan
    with pytest.raises(FrameError, match="NaN or inf"):
        Pipeline(PipelineParams())(bad)
    bad[5, 5] = np.inf
    with pytest.raises(FrameError):
        Pipeline(PipelineParams())(bad)


def test_every_step_can_be_switched_off():
    raw = Pipeline(PipelineParams(resize=False, crop=False, inpaint=False, noise=False, normalize=False))(frame())
    assert raw.shape == (1, 360, 640) and raw.max() <= 255 and (raw == 0).any()
    no_crop = Pipeline(PipelineParams(crop=False))(frame())
    assert no_crop.shape == (1, 36, 64)
    assert set(Pipeline(PipelineParams()).stages(frame(), train=True)) >= {"raw", "resized", "cropped", "inpainted", "noised"}


def test_noise_only_in_training_and_std_15():
    pipe = Pipeline(PipelineParams(normalize=False))
    clean = pipe(frame())
    assert np.array_equal(clean, pipe(frame()))
    noisy = pipe(frame(), np.random.default_rng(1), train=True)
    diff = (noisy - clean)[(clean > 40) & (clean < 215)]
    assert diff.std() == pytest.approx(15, rel=0.1)


def test_all_hole_frame_is_left_for_the_caller():
    empty = np.zeros((27, 64), np.float32)
    assert (inpaint(empty, 3.0) == 0).all()


def test_log_encoding_gives_the_near_range_the_scale_and_keeps_holes():
    """encoding: log (an option; linear is the paper's): 0 stays a hole, 0.2 m and 2 m are 137 levels apart
    (63 on the linear scale), the far bound is still 255, and gray_to_depth reads metres back."""
    from depthnav.runtime.preprocess import gray_to_depth

    depth = np.array([0.0, 0.05, 0.2, 2.0, 7.3, 9.0], np.float32)
    log = depth_to_gray(depth, 7.3, "log")
    lin = depth_to_gray(depth, 7.3)
    assert log[0] == 0 and lin[0] == 0 and log[1] == 1.0  # nearer than near_m is near, never a hole
    assert log[3] - log[2] == pytest.approx(136.8, abs=0.5) and lin[3] - lin[2] == pytest.approx(62.9, abs=0.5)
    assert log[4] == log[5] == 255.0
    assert np.allclose(gray_to_depth(log[2:5], 7.3, "log"), depth[2:5], rtol=1e-4)
    assert np.allclose(gray_to_depth(lin[2:5], 7.3), depth[2:5], rtol=1e-4)
    a = Pipeline(PipelineParams(encoding="log"))(frame())
    b = Pipeline(PipelineParams())(frame())
    assert a.shape == b.shape == (1, 27, 64) and a.min() >= -1 and a.max() <= 1 and not np.allclose(a, b)
