"""rclpy's lifetime for depthnav's ROS 2 commands, one way for all three."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def ros_session(ros_args: list[str]) -> Iterator[None]:
    """rclpy initialised for the block and shut down after it. Without rclpy's signal handlers: Ctrl-C and SIGTERM
    reach the command as a KeyboardInterrupt (cli/common.py), so a node leaves through its own cleanup."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    rclpy.init(args=["depthnav", *ros_args], signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield
    finally:
        if rclpy.ok():
            rclpy.shutdown()
