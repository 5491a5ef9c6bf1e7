"""Export the deterministic actor (ONNX opset 17) with a deployment contract.

The folder holds: policy.onnx (input "obs" 1x1x27x64 preprocessed, output "action" (v, w) inside
the velocity limits), optionally policy.int8.onnx (dynamic int8 weights), contract.json (shapes,
every preprocessing parameter, the grayscale scale, camera intrinsics and mount, limits, control
rate, source checkpoint and its sha256, parity figures) and frames.npz: simulated raw D455 frames
(uint16 mm) on which parity was checked, ready for `depthnav eval --replay`.
"""

from __future__ import annotations

import dataclasses
import io
import json
import warnings
from dataclasses import replace
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .. import __version__
from ..sim.camera import contract_camera
from ..sim.robot import LENGTH_M, WIDTH_M
from ..files import write_json
from .checkpoint import fresh_run_dir, load_policy, sha256
from ..config.schema import RunConfig
from ..runtime.deploy import CONTRACT, CONTRACT_SCHEMA, CONTRACT_VERSION, Navigator, read_contract, session
from ..envs.env import pipeline_params
from ..runtime.history import goal_in_robot_frame
from ..envs.spec import EnvSpec
from ..errors import CheckpointError, ParityError, RunDirError
from .policy import ActorCritic, DeterministicActor

PARITY_TOLERANCE = 1e-5
# Where a pointgoal robot stops: its odometry puts the goal within this (eval's --set task.stop_radius_m drives the
# same rule). Chosen on goal-validation 200 (docs/results.md section 10), the shipped file: 0.3 m (the goal disk's
# own edge, the odometry's error added to it) 46.0% success, 44.0% stopped outside the true disk; 0.2 m 66.5%
# (19.5%); 0.1 m 64.0% (9.5%, but 21.0% timeouts: the policy circles a point it is not trained to stop on)
STOP_RADIUS_M = 0.2


def prepare_folder(out: Path, force: bool) -> None:
    """Refuse a non-empty folder unless --force; never overwrite a folder holding someone else's contract."""
    if out.exists() and any(out.iterdir()):
        if (out / CONTRACT).exists():
            read_contract(out)  # a foreign contract raises here, even with --force
        elif force:
            raise RunDirError(f"{out}: folder holds files but no depthnav export; refusing to overwrite them")
    fresh_run_dir(out, force, "folder is not empty (pass --force to replace the export in it)")


def record_frames(config: RunConfig, policy: ActorCritic, world: str, count: int, seed: int
                  ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Raw native D455 frames (uint16 mm) from the policy driving in the simulator; for a pointgoal policy also the
    goal of each frame in the robot frame (metres, x forward, y left, from the env's odometry estimate) and, for
    one with a trail or a goal map, the odometry pose of each frame (x, y, yaw)."""
    camera = replace(config.camera, render="native")
    env = EnvSpec(world, camera, config.preprocess, config.task, train=False, observation=config.observation).make()
    obs, _ = env.reset(seed=seed)
    frames, goals, poses = [], [], []
    for _ in range(count):
        frames.append(np.round(env.last_depth * 1000).clip(0, 65535).astype(np.uint16))
        if env.pointgoal:
            odom = env.odometry.pose
            goals.append(goal_in_robot_frame(env.goal, odom.x, odom.y, odom.yaw))
            poses.append((odom.x, odom.y, odom.yaw))
        action = policy.act(torch.from_numpy(obs[None]), deterministic=True)[0][0].numpy()
        obs, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            obs, _ = env.reset()
    env.close()
    return (np.stack(frames), np.array(goals, np.float32) if goals else None,
            np.array(poses, np.float64) if env.trail or env.goal_map else None)


class OnnxActor:
    """A policy's deterministic actor in ONNX Runtime, for driving episodes: the actions of `act_one` (to ~1e-7)
    at a fifth of the cost at batch 1 (0.10 against 0.55 ms here). Picklable: the model travels as bytes and each
    process opens its own one-thread session."""

    def __init__(self, policy: ActorCritic):
        buffer, training = io.BytesIO(), policy.training
        try:
            export_onnx(DeterministicActor(policy).eval(), policy.input_shape, buffer)
        finally:
            policy.train(training)  # a policy in training (a validation check) goes on as it was
        self.model, self.input_shape, self._session = buffer.getvalue(), policy.input_shape, None

    def __getstate__(self) -> dict[str, Any]:
        return {"model": self.model, "input_shape": self.input_shape}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state, _session=None)

    def act_one(self, obs: np.ndarray, deterministic: bool = True) -> np.ndarray:
        if not deterministic:
            raise ValueError("OnnxActor drives the Gaussian means only; sample with the torch policy")
        if self._session is None:
            self._session = session(self.model)
        return self._session.run(None, {"obs": obs[None]})[0][0]


def export_onnx(actor: torch.nn.Module, shape: tuple[int, ...], path: Path | io.BytesIO) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the TorchScript-based exporter warns that it is deprecated
        torch.onnx.export(actor, (torch.zeros(1, *shape),), path if isinstance(path, io.BytesIO) else str(path),
                          opset_version=17, input_names=["obs"],
                          output_names=["action"], dynamo=False)


def quantize(src: Path, dst: Path) -> None:
    import logging

    from onnxruntime.quantization import QuantType, quantize_dynamic

    logging.getLogger().setLevel(logging.ERROR)  # it suggests an optional pre-processing pass on every call
    quantize_dynamic(str(src), str(dst), weight_type=QuantType.QInt8)


def parity(model: Path, actor: torch.nn.Module, observations: np.ndarray) -> float:
    """Max |torch - onnxruntime| over the observations."""
    sess = session(model)
    with torch.no_grad():
        expected = actor(torch.from_numpy(observations)).numpy()
    got = np.concatenate([sess.run(None, {"obs": o[None]})[0] for o in observations])
    return float(np.abs(expected - got).max())


def grayscale_contract(params) -> dict[str, Any]:
    """The grayscale the policy was trained on, as a robot integrator reads it (runtime/preprocess.depth_to_gray)."""
    if params.encoding == "log":
        return {"encoding": "log", "gray_max_m": params.gray_max_m, "near_m": params.near_m,
                "formula": "gray = 255 * ln(depth_m / near_m) / ln(gray_max_m / near_m) (clipped to 1..255), 0 = no data"}
    return {"encoding": "linear", "gray_max_m": params.gray_max_m,
            "formula": "gray = 255 * depth_m / gray_max_m (clipped to 0..255), 0 = no data"}


def build_contract(config: RunConfig, checkpoint: Path, shape: tuple[int, ...], model_file: str) -> dict[str, Any]:
    cam = config.camera
    params = pipeline_params(cam, config.preprocess)
    contract = {
        "schema": CONTRACT_SCHEMA, "version": CONTRACT_VERSION, "created": datetime.now(timezone.utc).isoformat(),
        "depthnav": __version__, "torch": str(torch.__version__),
        "model": {"file": model_file, "input": "obs", "input_shape": [1, *shape], "input_dtype": "float32",
                  "output": "action", "output_shape": [1, 2], "output_meaning": ["v (m/s)", "w (rad/s)"],
                  "deterministic": True},
        "preprocessing": {**dataclasses.asdict(replace(params, noise=False)),
                          "order": ["grayscale", "resize", "crop", "inpaint", "normalize"]},
        "grayscale": grayscale_contract(params),
        "sensor": {"model": "Intel RealSense D455", "depth_units_m": 0.001, "format": "uint16 millimetres, 0 = no data",
                   "min_range_m": cam.min_range_m, "max_range_m": cam.max_range_m},
        "camera": contract_camera(cam),
        "limits": {"v_max": config.task.v_max, "w_max": config.task.w_max, "v_min": config.task.v_min},
        "control_hz": config.task.control_hz,
        # the model's input stacks the preprocessed frames of steps t, t-stride, ... (newest first, history.py)
        "history": {"frames": config.observation.history, "stride": config.observation.history_stride},
        # then, if true, two constant planes: the previous command's v / v_max and w / w_max (history.py)
        "action_planes": config.observation.action_planes,
        # then, if set, one constant plane per window T: the heading change over the last T seconds from the commands
        # Navigator.act returned (sum of w dt over pi, clipped to [-1, 1]; history.TurnMemory)
        "heading_memory_s": list(config.observation.heading_memory_s),
        # pointgoal: then three constant planes of the goal, which Navigator.act takes in the robot frame
        "goal": None if config.task.kind != "pointgoal" else {
            "frame": "robot: x forward, y left, metres (from the robot's odometry)",
            "features": "min(distance / range_m, 1), cos(bearing), sin(bearing); bearing = atan2(y, x)",
            "range_m": config.observation.goal_range_m, "success_radius_m": config.task.goal_radius_m,
            # the robot stops (the ROS 2 node reports arrival) where its pose puts the goal this near
            "stop_radius_m": STOP_RADIUS_M},
        # pointgoal memory: then one plane per sector of the odometry breadcrumbs (runtime/trail.py), for which
        # Navigator.act takes the odometry pose (x, y, yaw) of every frame
        "trail": None if not config.observation.trail_sectors else {
            "sectors": config.observation.trail_sectors, "radius_m": config.observation.trail_radius_m,
            "spacing_m": config.observation.trail_spacing_m, "frame": "odometry: x, y metres, yaw radians"},
        # pointgoal memory as a map (runtime/goalmap.py): the goal's planes hold the point lookahead_m down the way
        # to the goal on a map of the frames seen, for which Navigator.act takes the odometry pose of every frame
        "goal_map": None if not config.observation.goal_map_lookahead_m else {
            "lookahead_m": config.observation.goal_map_lookahead_m, "reach_m": config.observation.goal_map_reach_m,
            "replan_steps": config.observation.goal_map_replan_steps, "frame": "odometry: x, y metres, yaw radians",
            # frame pixels ignored as mixed (goalmap.mixed_pixels): this step on each side; 0: none
            "mixed_step": config.observation.goal_map_mixed_step,
            # each frame's obstacles aligned to the frames before: the pose on the map corrects the odometry's
            # drift (runtime/localize.py); the goal, the way and the stop are read from it
            "align": config.observation.goal_map_align,
            # then one plane per sector round the robot (after the trail's): its nearest obstacle on the map
            "sectors": config.observation.goal_map_sectors},
        # a turn in place while obstacle pixels ahead read nearer than stop_m (runtime/safety.py); 0: off. The arc
        # check (horizon_s) keeps the robot's footprint off the obstacles seen
        "safety": {**dataclasses.asdict(config.safety), "footprint_m": [LENGTH_M, WIDTH_M]},
        "source": {"checkpoint": str(checkpoint), "sha256": sha256(checkpoint)},
    }
    return json.loads(json.dumps(contract))  # exactly what contract.json will hold (tuples become lists)


def export(checkpoint: Path, out: Path, force: bool = False, int8: bool = True,
           world: str = "corridor", frames: int = 32, seed: int = 0) -> dict[str, Any]:
    """Write the export folder; returns the contract. Parity above tolerance is a runtime failure."""
    policy, config, _ = load_policy(checkpoint)
    if config.observation.kind != "depth":
        raise CheckpointError(f"{checkpoint}: a {config.observation.kind} teacher sees the ground-truth map, "
                              "not the camera; export a depth policy (e.g. the distilled checkpoints/student.pt)")
    prepare_folder(out, force)
    actor = DeterministicActor(policy).eval()
    shape = policy.input_shape
    raw, goals, poses = record_frames(config, policy, world, frames, seed)
    np.savez_compressed(out / "frames.npz", frames=raw, **({"goals": goals} if goals is not None else {}),
                        **({"poses": poses} if poses is not None else {}))
    export_onnx(actor, shape, out / "policy.onnx")
    contract = build_contract(config, checkpoint, shape, "policy.onnx")
    write_json(out / CONTRACT, contract)
    nav = Navigator.from_export(out)
    observations = []  # the deploy runtime's own preprocessing, with its own previous commands
    for i, f in enumerate(raw):
        nav.act(f, None if goals is None else tuple(goals[i]), None if poses is None else tuple(poses[i]))
        observations.append(nav.last_observation)
    observations = np.concatenate(observations)
    err = parity(out / "policy.onnx", actor, observations)
    contract["parity"] = {"frames": len(raw), "max_abs_diff": err, "tolerance": PARITY_TOLERANCE,
                          "passed": err <= PARITY_TOLERANCE}
    if int8:
        quantize(out / "policy.onnx", out / "policy.int8.onnx")
        contract["quantized"] = {"file": "policy.int8.onnx", "scheme": "dynamic int8 weights (onnxruntime)",
                                 "max_abs_diff": parity(out / "policy.int8.onnx", actor, observations)}
    write_json(out / CONTRACT, contract)
    if err > PARITY_TOLERANCE:
        raise ParityError(f"ONNX output differs from torch by {err:.2e} > {PARITY_TOLERANCE:.0e} on {len(raw)} frames")
    return contract

