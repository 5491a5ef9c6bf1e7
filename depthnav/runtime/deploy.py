"""The robot-side runtime: an exported model and its contract, with numpy, OpenCV and ONNX Runtime only.

No torch, no pybullet (a test imports this module in a clean subprocess to prove it). A frame goes
through the very same preprocessing code as in training (depthnav.runtime.preprocess), with the parameters
the contract stores (its grayscale step read from a table of all uint16 readings, the same values to the bit),
then the ONNX actor returns (v, w) already inside the robot's limits.

    nav = Navigator.from_export("export/")
    v, w = nav.act(depth_frame_uint16_mm)   # e.g. a RealSense D455 frame, 0 = no data

A policy trained with temporal context (contract "history") gets the same stack of recent frames the
env built in training: the Navigator keeps them (depthnav.runtime.history), one frame per control step; call
`reset()` when the robot starts a new run. A policy with the previous command as input (contract
"action_planes") gets the command this Navigator returned last, as the env gave it the one it executed last; one
with a heading memory ("heading_memory_s") the turn those commands made over the last seconds.
A contract with a safety stop ("safety", runtime/safety.py) has it override the model's command while an
obstacle ahead reads nearer than its stop distance, as in evaluation; that command is then the one returned.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Any

import numpy as np
import onnxruntime as ort

from ..errors import FrameError, RunDirError, not_a_file
from .goalmap import FrameMapper, GoalMap
from .localize import on_map
from .history import History, TurnMemory, goal_features, goal_in_robot_frame, with_action_planes, with_planes
from .preprocess import Pipeline, PipelineParams, gray_table, measured_pixels
from .safety import SafetyStop
from .safety import build as build_safety
from .trail import Trail

CONTRACT = "contract.json"
CONTRACT_SCHEMA = "depthnav.export"
CONTRACT_VERSION = 1


def read_contract(folder: Path) -> dict[str, Any]:
    """The export's contract; a missing or foreign one is a RunDirError naming the file."""
    path = Path(folder) / CONTRACT
    if not path.is_file():
        raise RunDirError(f"{path}: no export contract here (make one with `depthnav export`)")
    try:
        contract = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise RunDirError(f"{path}: not a depthnav contract (invalid JSON: {exc.msg if hasattr(exc, 'msg') else exc})") from None
    if not isinstance(contract, dict) or contract.get("schema") != CONTRACT_SCHEMA:
        raise RunDirError(f"{path}: foreign contract (no '{CONTRACT_SCHEMA}' schema)")
    if contract.get("version") != CONTRACT_VERSION:
        raise RunDirError(f"{path}: contract version {contract.get('version')}, this runtime reads {CONTRACT_VERSION}")
    return contract


def session(model: Path | bytes, threads: int = 1) -> ort.InferenceSession:
    """An ONNX Runtime session of a model file (or its bytes) on the CPU, sequential, `threads` intra-op threads."""
    options = ort.SessionOptions()
    options.intra_op_num_threads = threads
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    return ort.InferenceSession(model if isinstance(model, bytes) else str(model), options,
                                providers=["CPUExecutionProvider"])


class Navigator:
    """Raw depth frame in, (v, w) out."""

    def __init__(self, contract: dict[str, Any], folder: Path, quantized: bool = False, threads: int = 1):
        self.contract = contract
        stored = contract["preprocessing"]
        # a key a contract predates (encoding, near_m) keeps its default: those contracts were written with it
        stored = {f.name: stored.get(f.name, f.default) for f in dataclasses.fields(PipelineParams)}
        self.pipeline = Pipeline(PipelineParams(**{k: tuple(v) if isinstance(v, list) else v for k, v in stored.items()}))
        name = contract["quantized"]["file"] if quantized else contract["model"]["file"]
        self.session = session(Path(folder) / name, threads)
        self.input_name = contract["model"]["input"]
        self.depth_scale_m = contract["sensor"]["depth_units_m"]
        q = self.pipeline.params  # the grayscale of every possible reading: a frame's is one lookup
        self.gray = gray_table(self.depth_scale_m, q.gray_max_m, q.encoding, q.near_m)
        self.aspect = contract["camera"]["width"] / contract["camera"]["height"]
        history = contract.get("history", {"frames": 1, "stride": 1})  # contracts before temporal context
        self.history = History(history["frames"], history["stride"])
        limits = contract["limits"]
        # contracts before the reverse gear have no v_min: forward only
        self.low = np.array([limits.get("v_min", 0.0), -limits["w_max"]], np.float32)
        self.high = np.array([limits["v_max"], limits["w_max"]], np.float32)
        self.action_planes = bool(contract.get("action_planes", False))  # contracts before it: frames only
        self.turns = TurnMemory(tuple(contract.get("heading_memory_s", ())), contract["control_hz"])
        self.goal_range_m = (contract.get("goal") or {}).get("range_m")  # pointgoal: the goal's planes follow
        trail = contract.get("trail")  # pointgoal memory: the breadcrumbs' planes follow the goal's
        self.trail = Trail(trail["sectors"], trail["radius_m"], trail["spacing_m"]) if trail else None
        goal_map = contract.get("goal_map")  # pointgoal memory: the goal's planes point down the way on a map
        self.mapper = FrameMapper(GoalMap(goal_map["lookahead_m"], reach_m=goal_map["reach_m"],
                                          replan_steps=goal_map["replan_steps"]), q, contract["camera"],
                                  goal_map.get("mixed_step", 0.0), goal_map.get("align", False)
                                  ) if goal_map else None  # contracts before them: no mixed pixels, no alignment
        self.map_sectors = (goal_map or {}).get("sectors", 0)  # the map's obstacles round the robot, as planes
        self.mapped = False  # the map starts at the run's first pose
        self.pose_on_map: tuple[float, float, float] | None = None  # the last frame's pose on the map (aligned)
        self.goal_on_map: tuple[tuple[float, float], tuple[float, float]] | None = None  # (odometry, map) of the goal
        self.command = np.zeros(2, np.float32)  # the last (v, w) returned: the robot stands still at the start
        self.last_observation: np.ndarray | None = None
        self.safety = safety_stop(contract, q)

    @classmethod
    def from_export(cls, folder: str | Path, quantized: bool = False, threads: int = 1) -> "Navigator":
        return cls(read_contract(Path(folder)), Path(folder), quantized, threads)

    def reset(self) -> None:
        """Forget the recent frames and the last command (a new run starts)."""
        self.history.ring.clear()
        self.command = np.zeros(2, np.float32)
        self.turns.reset()
        if self.safety:
            self.safety.reset()
        if self.trail:
            self.trail.reset()
        self.mapped = False
        self.pose_on_map = self.goal_on_map = None

    @property
    def needs_pose(self) -> bool:
        """The policy remembers where it has been (a trail or a goal map): act() needs the odometry pose too."""
        return bool(self.trail or self.mapper)

    def observe(self, frame: np.ndarray, goal: tuple[float, float] | None = None,
                pose: tuple[float, float, float] | None = None) -> np.ndarray:
        """Check a raw frame, preprocess it and stack it with the recent ones (and the last command's planes, and a
        pointgoal policy's goal and trail planes, as the contract says) into the model's input (1 x C x 27 x 64)."""
        if self.goal_range_m is not None and (goal is None or len(goal) != 2 or not np.all(np.isfinite(goal))):
            raise FrameError(f"this policy heads for a goal: act(frame, goal) needs the goal as (x forward, y left) "
                             f"metres in the robot frame, got {goal!r}")
        if self.needs_pose and (pose is None or len(pose) != 3 or not np.all(np.isfinite(pose))):
            raise FrameError(f"this policy remembers where it has been: act(frame, goal, pose) needs the odometry "
                             f"pose (x, y metres, yaw radians), got {pose!r}")
        if not isinstance(frame, np.ndarray) or frame.ndim != 2:
            raise FrameError(f"expected a 2-D depth frame (H x W), got shape {getattr(frame, 'shape', None)}")
        if frame.dtype != np.uint16:
            raise FrameError(f"expected uint16 depth in millimetres (as a RealSense gives it), got {frame.dtype}")
        h, w = frame.shape
        if abs(w / h - self.aspect) > 0.02 * self.aspect:
            raise FrameError(f"frame {w}x{h} does not have the contract's aspect {self.aspect:.3f} (640x360 family)")
        if not frame.any():
            raise FrameError("frame is all holes (no depth data): refusing to produce a command")
        stages = self.pipeline.gray_stages(self.gray[frame])
        stacked = self.history.push(stages["output"][None].astype(np.float32))
        if self.action_planes:
            stacked = with_action_planes(stacked, self.command, float(self.high[0]), float(self.high[1]),
                                         float(self.low[0]))
        if len(self.turns):
            stacked = with_planes(stacked, self.turns.features())
        if self.goal_range_m is not None:
            goal = (float(goal[0]), float(goal[1]))
            pose = tuple(float(v) for v in pose) if self.needs_pose else None
            if self.mapper:
                goal = self._subgoal(stacked[0], goal, pose, measured_pixels(stages))
            values = goal_features(*goal, self.goal_range_m)
            if self.trail:
                self.trail.update(pose[0], pose[1])
                values = np.concatenate([values, self.trail.features(*pose)])
            if self.map_sectors:
                values = np.concatenate([values, self.mapper.map.sectors(*self.pose_on_map, self.map_sectors)])
            stacked = with_planes(stacked, values)
        return stacked[None]

    def _subgoal(self, frame: np.ndarray, goal: tuple[float, float], pose: tuple[float, float, float],
                 measured: np.ndarray | None = None) -> tuple[float, float]:
        """The goal map's point down the way to `goal` (robot frame), after adding the newest preprocessed frame
        seen from the odometry `pose`; in the robot frame, seen from the pose on the map (the odometry's, or with
        the contract's goal_map.align the odometry's aligned to the frames before on its `measured` pixels,
        runtime/localize.py)."""
        x, y, yaw = pose
        if not self.mapped:
            self.mapper.reset(x, y)
            self.mapped = True
        target = self._goal_on_map(goal, pose)  # before this frame moves the pose on the map
        self.pose_on_map = self.mapper.update(frame, x, y, yaw, measured)
        mx, my, myaw = self.pose_on_map
        return goal_in_robot_frame(self.mapper.map.subgoal(target, mx, my), mx, my, myaw)

    def _goal_on_map(self, goal: tuple[float, float], pose: tuple[float, float, float]) -> tuple[float, float]:
        """Where a goal (robot frame, from the odometry `pose`) lies on the map: fixed when it is first seen (a new
        goal point in the odometry frame), so the alignment moves the robot on the map, not its goal."""
        x, y, yaw = pose
        c, s = np.cos(yaw), np.sin(yaw)
        odometry = (float(x + c * goal[0] - s * goal[1]), float(y + s * goal[0] + c * goal[1]))
        if self.goal_on_map is None or np.hypot(*np.subtract(odometry, self.goal_on_map[0])) > 1e-6:
            offset = self.mapper.aligner.offset if self.mapper.aligner else (0.0, 0.0, 0.0)
            self.goal_on_map = (odometry, on_map(offset, *odometry, 0.0)[:2])
        return self.goal_on_map[1]

    def goal_seen(self, goal: tuple[float, float], pose: tuple[float, float, float]) -> tuple[float, float]:
        """A goal (robot frame, from the odometry `pose`) as the policy's pose on its map sees it, where the ROS 2
        node decides it has arrived: the goal itself without an aligning map (or before the map's first frame)."""
        if not (self.mapper and self.mapper.aligner and self.mapped):
            return goal
        offset = self.mapper.aligner.offset
        mx, my, myaw = on_map(offset, *pose)
        return goal_in_robot_frame(self._goal_on_map(goal, pose), mx, my, myaw)

    def act(self, frame: np.ndarray, goal: tuple[float, float] | None = None,
            pose: tuple[float, float, float] | None = None) -> tuple[float, float]:
        """(v m/s, w rad/s) for one raw frame (and, for a pointgoal policy, the goal in the robot frame: x forward,
        y left, metres; with a trail also the odometry pose x, y, yaw); it is also the next frame's previous command.
        A refused frame (FrameError) gives no command, so the robot stops: the next frame's previous command is zero."""
        try:
            self.last_observation = self.observe(frame, goal, pose)
        except FrameError:
            self.command = np.zeros(2, np.float32)
            self.turns.push(0.0)
            raise
        out = self.session.run(None, {self.input_name: self.last_observation})[0][0]
        command = np.clip(out, self.low, self.high).astype(np.float32)
        if self.safety:  # on the newest frame, as the eval controller does
            command = self.safety.command(self.last_observation[0, 0], command)
        self.command = command
        self.turns.push(float(command[1]))
        return float(self.command[0]), float(self.command[1])


def safety_stop(contract: dict[str, Any], params: PipelineParams) -> SafetyStop | None:
    """The contract's safety stop (runtime/safety.py), or None: off, or a contract that predates it."""
    stop = contract.get("safety") or {}
    if stop.get("stop_m", 0) <= 0:
        return None
    return build_safety(stop, params, contract["camera"], contract["limits"]["w_max"], contract["control_hz"],
                        stop.get("footprint_m", (0.0, 0.0)))


def load_frames(frames_file: Path) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """Recorded frames (N x H x W uint16 mm) and, if stored, their goals (N x 2) and odometry poses (N x 3) from a
    .npz file."""
    problem = not_a_file(frames_file, "a replay file (.npz)")
    if problem:
        raise RunDirError(problem)
    try:
        data = np.load(frames_file)
    except Exception as exc:  # numpy raises several types for non-npz input
        raise RunDirError(f"{frames_file}: not a .npz file ({type(exc).__name__})") from None
    if "frames" not in data:
        raise RunDirError(f"{frames_file}: no 'frames' array (expected N x H x W uint16 millimetres)")
    frames = data["frames"]
    if frames.ndim != 3 or len(frames) == 0:
        raise RunDirError(f"{frames_file}: 'frames' must be N x H x W with N >= 1, got shape {frames.shape}")
    return frames, data["goals"] if "goals" in data else None, data["poses"] if "poses" in data else None


def replay(folder: Path, frames: np.ndarray, goals: np.ndarray | None, poses: np.ndarray | None,
           source: str) -> tuple[np.ndarray, np.ndarray]:
    """Shadow mode: the export on recorded frames (from `source`); returns actions (N x 2) and latency per frame (ms).
    A frame the Navigator refuses (FrameError: all holes, a wrong shape) gets the robot's answer, zero, and a NaN
    latency."""
    import time

    nav = Navigator.from_export(folder)
    if nav.goal_range_m is not None and (goals is None or goals.shape != (len(frames), 2)):
        raise RunDirError(f"{source}: this export heads for a goal: expected a 'goals' array of N x 2 "
                          "(x forward, y left, metres) beside the frames")
    if nav.needs_pose and (poses is None or poses.shape != (len(frames), 3)):
        raise RunDirError(f"{source}: this export remembers its odometry path: expected a 'poses' array of N x 3 "
                          "(x, y metres, yaw radians) beside the frames")
    actions, latency = [], []
    for i, frame in enumerate(frames):
        t = time.perf_counter()
        try:
            actions.append(nav.act(frame, None if nav.goal_range_m is None else tuple(goals[i]),
                                   tuple(poses[i]) if nav.needs_pose else None))
            latency.append((time.perf_counter() - t) * 1e3)
        except FrameError:
            actions.append((0.0, 0.0))
            latency.append(float("nan"))
    return np.array(actions, np.float32), np.array(latency)
