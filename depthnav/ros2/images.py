"""sensor_msgs/Image <-> depth frames, and the message helpers both nodes share. Torch-free (the drive node runs on
the robot); the message classes are passed in or imported late, so the decoding is plain numpy."""

from __future__ import annotations

import math

import numpy as np

from ..errors import FrameError

MM_ENCODINGS = ("16UC1", "mono16")  # realsense2_camera publishes 16UC1 millimetres
M_ENCODINGS = ("32FC1",)  # metres, as Gazebo's depth camera and depth_image_proc publish


def depth_mm(msg) -> np.ndarray:
    """A depth image message as uint16 millimetres (H x W, 0 = no data), honouring `step` (row padding) and
    `is_bigendian`; 32FC1 metres are rounded to millimetres, NaN, inf and non-positive readings become holes.
    Any other encoding, or a buffer shorter than its rows, is a FrameError."""
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    if msg.encoding in MM_ENCODINGS:
        size, dtype = 2, ">u2" if msg.is_bigendian else "<u2"
    elif msg.encoding in M_ENCODINGS:
        size, dtype = 4, ">f4" if msg.is_bigendian else "<f4"
    else:
        raise FrameError(f"depth image encoding '{msg.encoding}': expected one of "
                         f"{', '.join(MM_ENCODINGS + M_ENCODINGS)}")
    data = np.frombuffer(bytes(msg.data) if not isinstance(msg.data, (bytes, np.ndarray)) else msg.data, np.uint8)
    if h == 0 or w == 0 or step < w * size or data.size < h * step:
        raise FrameError(f"depth image {w}x{h} with step {step}: {data.size} bytes, expected at least "
                         f"{h * max(step, w * size)}")
    rows = data[: h * step].reshape(h, step)[:, : w * size]
    values = np.ascontiguousarray(rows).view(dtype).reshape(h, w)
    if size == 2:
        return values.astype(np.uint16)
    metres = values.astype(np.float64)
    metres[~np.isfinite(metres) | (metres <= 0)] = 0.0
    return np.round(metres * 1000).clip(0, 65535).astype(np.uint16)


def image_msg(image_cls, frame_mm: np.ndarray, stamp, frame_id: str):
    """A 16UC1 little-endian image of uint16 millimetres, as the RealSense driver publishes it."""
    frame = np.ascontiguousarray(frame_mm, dtype="<u2")
    msg = image_cls()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.height, msg.width = frame.shape
    msg.encoding, msg.is_bigendian, msg.step = "16UC1", 0, frame.shape[1] * 2
    msg.data = frame.tobytes()
    return msg


def camera_info_msg(info_cls, width: int, height: int, hfov_deg: float, vfov_deg: float, stamp, frame_id: str):
    """A pinhole camera_info for a frame of width x height with these fields of view (no distortion)."""
    fx = (width / 2) / math.tan(math.radians(hfov_deg) / 2)
    fy = (height / 2) / math.tan(math.radians(vfov_deg) / 2)
    cx, cy = width / 2, height / 2
    msg = info_cls()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.width, msg.height, msg.distortion_model = width, height, "plumb_bob"
    msg.d = [0.0] * 5
    msg.k = [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0]
    msg.r = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    msg.p = [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return msg


def yaw_of(q) -> float:
    """The heading of a quaternion (x, y, z, w attributes) about the vertical axis."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def set_yaw(q, yaw: float) -> None:
    q.x, q.y, q.z, q.w = 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)


def stamp_key(stamp) -> tuple[int, int]:
    return int(stamp.sec), int(stamp.nanosec)


def declared(node, params):
    """The node's ROS parameters, declared with `params` (a dataclass of options) as their defaults, so that
    `--ros-args -p name:=value` overrides an option; returns the values in force, as the same dataclass."""
    for key, default in vars(params).items():
        node.declare_parameter(key, default)
    return type(params)(**{k: node.get_parameter(k).value for k in vars(params)})
