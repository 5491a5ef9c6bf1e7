"""How far the pointgoal student's map limits it: the seed 0 pointgoal teacher (shipped when this ran) driving
goal-validation with its goal input and map sectors from the goal map of the depth frames (what its student reads,
and what its labels in collection read), against its own range-ray map. The same 200 episodes as its eval (seed
60, fast, 180 s, no stop).
`--perfect`: the frames without the D455's artefacts (no noise, no holes), so what is left is the map's own rule.
`--mixed-step S`: the map ignores mixed pixels (observation.goal_map_mixed_step S: a frame pixel whose depth lies
strictly between its two neighbours', left and right or above and below, with a step of more than S on each side,
a resized pixel that mixes an obstacle's edge with what is behind it); results/..._between.json is S = 0.1.
Variants of that rule (PROBE_MIXED in the environment, so the eval workers patch it too): `rows` only left-right
neighbours; `planar` spares a pixel whose inverse depth is linear with its two neighbours' (a plane: the far floor, a
wall seen along its length), `planar-rows` only along a row (walls, not the far floor); `keep-floor` keeps a pixel
within 5% of the flat floor's depth at its row (the rule drops the flat floor's rows 13-21 too: their vertical steps
exceed 10%). PROBE_ROW_SAMPLE=1: the map's rows where the direct render samples them (below).

    [PROBE_MIXED=rows|keep-floor|planar|planar-rows] [PROBE_ROW_SAMPLE=1] \
        python results/probe_teacher_on_frame_map.py [--perfect] [--mixed-step S]
    # writes results/probe_teacher_on_frame_map[_perfect][_between | _mixed<S>]
    #        [_rows | _keep-floor | _planar | _planar-rows][_rows_as_rendered].json
"""
import json
import os
import sys
from dataclasses import replace

import numpy as np

from depthnav.config.distill import load_distill_config
from depthnav.config.schema import ArtefactConfig
from depthnav.envs.episodes import evaluate
from depthnav.envs.env import pipeline_params
from depthnav.envs.spec import EnvSpec
from depthnav.rl.distill import _load_teacher, _teacher
from depthnav.runtime import goalmap
from depthnav.runtime.safety import floor_depth
from depthnav.sim.camera import contract_camera

VARIANT = os.environ.get("PROBE_MIXED", "")
MIXED_STEP = float(sys.argv[sys.argv.index("--mixed-step") + 1]) if "--mixed-step" in sys.argv else 0.0
PERFECT = "--perfect" in sys.argv
CONFIG = load_distill_config("curricula/student-pointgoal.yaml",
                             ["teacher=checkpoints/runs/train-goal-seed0/teacher-pointgoal.pt"])  # the seed 0 draw
if VARIANT:
    _both_axes, _camera = goalmap.mixed_pixels, contract_camera(CONFIG.camera)
    _floor = floor_depth(pipeline_params(CONFIG.camera, CONFIG.preprocess), _camera["height"], _camera["vfov_deg"],
                         _camera["tilt_down_deg"], _camera["mount_height_m"])

    def _off_plane(depth: np.ndarray, step: float, axes=(0, 1)) -> np.ndarray:
        """mixed_pixels sparing a pixel on a plane with its two neighbours (inverse depth linear across the three,
        within a quarter of the step's): a smooth steep surface, the far floor or a wall seen along its length."""
        out = np.zeros(depth.shape, bool)
        with np.errstate(divide="ignore"):
            inverse = np.where(depth > 0, 1.0 / np.maximum(depth, 1e-9), 0.0)
        for axis in (0, 1):
            inv = np.moveaxis(inverse, axis, -1)
            bend = np.abs(inv[..., :-2] + inv[..., 2:] - 2 * inv[..., 1:-1])
            planar = (bend <= 0.25 * np.abs(inv[..., :-2] - inv[..., 2:])) & (axis in axes)
            mixed = np.moveaxis(_one_axis(depth, step, axis), axis, -1)[..., 1:-1]
            np.moveaxis(out, axis, -1)[..., 1:-1] |= mixed & ~planar
        return out

    def _one_axis(depth: np.ndarray, step: float, axis: int) -> np.ndarray:
        """mixed_pixels with the neighbours along one axis only (1: left-right, 0: above-below): each line alone."""
        lines = depth if axis == 1 else depth.T
        mask = np.stack([_both_axes(line[None], step)[0] for line in lines])
        return mask if axis == 1 else mask.T

    def _variant(depth: np.ndarray, step: float) -> np.ndarray:
        if VARIANT == "planar":
            return _off_plane(depth, step)
        if VARIANT == "planar-rows":  # spare planes left-right only (walls seen along their length), not the floor's
            return _off_plane(depth, step, axes=(1,))
        if VARIANT == "rows":
            return _one_axis(depth, step, 1)  # no above-below
        return _both_axes(depth, step) & ~(np.abs(depth - _floor) <= 0.05 * _floor)

    goalmap.mixed_pixels = _variant
# PROBE_ROW_SAMPLE=1: the map's row geometry (safety.row_tangents) at row i + 1, where the simulator's direct render
# samples its rows (sim/fastsim.py: TinyRenderer's), instead of the pixel centre i + 0.5 that a resized native
# frame, and the robot's, has
ROW_SAMPLE = os.environ.get("PROBE_ROW_SAMPLE") == "1"
if ROW_SAMPLE:
    from depthnav.runtime import safety

    _at_centres = safety.row_tangents

    def _rows_as_rendered(params, camera_rows: int, vfov_deg: float) -> np.ndarray:
        tangents = _at_centres(params, camera_rows, vfov_deg)
        return tangents + 0.5 * (tangents[1] - tangents[0])  # half a row (1 / fy) lower

    safety.row_tangents = _rows_as_rendered
if PERFECT:
    CONFIG = replace(CONFIG, camera=replace(CONFIG.camera, artefacts=ArtefactConfig(
        range_holes=False, edge_dropout=False, surface_holes=False, noise=False)))


class TeacherOnFrameMap:
    """The teacher's deterministic action on the env's privileged observation (its ranges, its last command, and
    the goal and sectors of the env's goal map, which a depth env builds from the frames)."""

    def __init__(self):
        self.teacher = _teacher(CONFIG, _load_teacher(CONFIG))

    def reset(self, env) -> None:
        pass

    def act(self, obs, env) -> np.ndarray:
        return self.teacher.act(env)


def spec_on_frame_map(controller: TeacherOnFrameMap) -> EnvSpec:
    """Goal-validation episodes of 180 s on the fast backend, the depth env (its map from the frames) that keeps
    the teacher's privileged observation."""
    observation = replace(controller.teacher.observation, kind="depth", action_planes=CONFIG.action_planes,
                          goal_map_mixed_step=MIXED_STEP)
    task = replace(CONFIG.task, max_episode_steps=int(round(180 * CONFIG.task.control_hz)))
    return EnvSpec("procedural:goal-validation", CONFIG.camera, CONFIG.preprocess, task, train=False,
                   observation=observation, sim="fast", privileged=True)


if __name__ == "__main__":
    controller = TeacherOnFrameMap()
    results, _ = evaluate(spec_on_frame_map(controller), controller, 200, seed=60, workers=2)
    outcomes = [r.outcome for r in results]
    report = {"episodes": len(results), "success_rate": outcomes.count("success") / len(results),
              "collision_rate": outcomes.count("collision") / len(results),
              "timeout_rate": outcomes.count("timeout") / len(results),
              "spl": float(np.mean([r.spl for r in results])),
              "per_episode": [{"seed": r.seed, "outcome": r.outcome} for r in results]}
    print({k: v for k, v in report.items() if k != "per_episode"})
    mixed = "" if not MIXED_STEP else "_between" if MIXED_STEP == 0.1 else f"_mixed{MIXED_STEP:g}"
    name = (f"probe_teacher_on_frame_map{'_perfect' if PERFECT else ''}{mixed}{'_' + VARIANT if VARIANT else ''}"
            f"{'_rows_as_rendered' if ROW_SAMPLE else ''}")
    with open(f"results/{name}.json", "w") as f:
        json.dump(report, f, indent=1)
