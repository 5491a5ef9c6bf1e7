"""rosbag2 recordings of depth frames: read with the pure-Python `rosbags` package (no ROS install needed) for
shadow mode, and written by `depthnav ros2 record` from a live topic (sqlite3 or mcap, what `ros2 bag` writes)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import FrameError, RunDirError
from .images import depth_mm
from .session import ros_session

IMAGE_TYPE = "sensor_msgs/msg/Image"


def is_bag(path: Path) -> bool:
    """A rosbag2 folder (metadata.yaml inside) or a lone .mcap / .db3 file."""
    path = Path(path)
    return (path.is_dir() and (path / "metadata.yaml").is_file()) or path.suffix in (".mcap", ".db3")


def read_frames(bag: Path, topic: str | None = None) -> tuple[np.ndarray, list[int]]:
    """The depth frames of a bag's image topic (uint16 mm, N x H x W) and their receive times (ns). With no topic
    named, the bag must hold exactly one sensor_msgs/Image topic. Frames of another size or an unknown encoding are
    skipped (the count is in the error if none is left)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    try:
        reader = AnyReader([Path(bag)], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except Exception as exc:  # rosbags raises its own types for a missing or malformed bag
        raise RunDirError(f"{bag}: not a readable rosbag2 ({type(exc).__name__}: {exc})") from None
    try:
        images = sorted({c.topic for c in reader.connections if c.msgtype == IMAGE_TYPE})
        if topic is None and len(images) != 1:
            raise RunDirError(f"{bag}: {len(images)} image topics ({', '.join(images) or 'none'}): name one with --topic")
        topic = topic or images[0]
        if topic not in images:
            raise RunDirError(f"{bag}: no {IMAGE_TYPE} topic '{topic}' (it has {', '.join(images) or 'none'})")
        frames, stamps, skipped = [], [], 0
        for conn, t, raw in reader.messages(connections=[c for c in reader.connections if c.topic == topic]):
            try:
                frame = depth_mm(reader.deserialize(raw, conn.msgtype))
            except FrameError:
                skipped += 1
                continue
            if frames and frame.shape != frames[0].shape:
                skipped += 1
                continue
            frames.append(frame)
            stamps.append(int(t))
    finally:
        reader.close()
    if not frames:
        raise RunDirError(f"{bag}: no usable depth frame on {topic} ({skipped} skipped: expected 16UC1 or 32FC1)")
    return np.stack(frames), stamps


def record(out: Path, topic: str, frames: int, timeout_s: float, ros_args: list[str], mcap: bool = False,
           progress: Callable[[int], None] | None = None) -> int:
    """Record `frames` messages of a depth image topic (serialized as they arrive) into a new rosbag2 at `out`;
    stops early after `timeout_s` without a message, or on Ctrl-C, keeping what came. Returns the count."""
    import rclpy
    from rclpy.qos import qos_profile_sensor_data
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore
    from sensor_msgs.msg import Image

    if Path(out).exists():
        raise RunDirError(f"{out}: exists; a recording goes into a new folder")
    with ros_session(ros_args):
        writer = Writer(out, version=9, storage_plugin=StoragePlugin.MCAP if mcap else StoragePlugin.SQLITE3)
        writer.open()
        try:
            conn = writer.add_connection(topic, IMAGE_TYPE, typestore=get_typestore(Stores.ROS2_JAZZY))
            node = rclpy.create_node("depthnav_record")
            count, last = 0, time.monotonic()

            def on_image(raw: bytes) -> None:
                nonlocal count, last
                if count < frames:
                    writer.write(conn, time.time_ns(), raw)
                    count, last = count + 1, time.monotonic()
                    if progress:
                        progress(count)

            node.create_subscription(Image, topic, on_image, qos_profile_sensor_data, raw=True)
            try:
                while count < frames and time.monotonic() - last < timeout_s:
                    rclpy.spin_once(node, timeout_sec=0.1)
            except KeyboardInterrupt:
                pass
            node.destroy_node()
            return count
        finally:
            writer.close()
