"""`depthnav ros2 drive`: the exported policy as a ROS 2 node on the robot.

Depth image in (sensor-data QoS; 16UC1 millimetres or 32FC1 metres), the Navigator with its safety stop, a velocity
command out on cmd_vel for every frame (TwistStamped stamped with the frame's time, or plain Twist). No usable frame
for `watchdog_s` (on the node's clock: sim time under use_sim_time) publishes zero, as does a refused frame and the
node's end (Ctrl-C, SIGTERM). A pointgoal export also takes the goal from goal_topic (geometry_msgs/PoseStamped in the
odometry frame, what RViz's 2D Goal Pose sends) and the pose from odom_topic (nav_msgs/Odometry): it stops and reports
arrival where its pose (the odometry, or that aligned on its map) puts the goal within the contract's stop radius.
A status topic carries JSON: decision time p50/p99, whether the safety stop acts, frames driven and refused, the
goal. A `reset` service (std_srvs/Empty) starts a new run: the Navigator forgets its recent frames (the simulator
bridge calls it at every episode).

Torch-free, like the runtime it wraps: rclpy, the message packages, numpy, OpenCV and ONNX Runtime.
"""

from __future__ import annotations

import json
import math
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import FrameError
from ..runtime.deploy import Navigator
from ..runtime.history import goal_in_robot_frame
from .images import declared, depth_mm, stamp_key, yaw_of
from .session import ros_session

PENDING_S = 0.05  # a pointgoal frame waits this long (wall) for the odometry of its own time before using the newest


@dataclass
class DriveParams:
    """The node's ROS parameters (options give their defaults; `--ros-args -p name:=value` overrides)."""

    image_topic: str = "/camera/depth/image_rect_raw"
    cmd_topic: str = "cmd_vel"
    status_topic: str = "~/status"
    goal_topic: str = "/goal_pose"
    odom_topic: str = "/odom"
    watchdog_s: float = 0.3
    twist: bool = False  # plain geometry_msgs/Twist (Humble's TurtleBot3) instead of TwistStamped (Jazzy's)
    status_hz: float = 1.0
    frame_id: str = "base_link"


class DriveNode:
    """The node: built on an rclpy context that is already initialised."""

    def __init__(self, export: Path, params: DriveParams, name: str = "depthnav_drive", use_sim_time: bool = False):
        import rclpy.node
        from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
        from nav_msgs.msg import Odometry
        from rclpy.clock import Clock, ClockType
        from rclpy.parameter import Parameter
        from rclpy.qos import QoSProfile, qos_profile_sensor_data
        from sensor_msgs.msg import Image
        from std_msgs.msg import String
        from std_srvs.srv import Empty

        self.nav = Navigator.from_export(export)
        self.node = rclpy.node.Node(name, parameter_overrides=[Parameter("use_sim_time", value=use_sim_time)])
        self.params = p = declared(self.node, params)
        self.Twist, self.TwistStamped = Twist, TwistStamped
        self.cmd = self.node.create_publisher(Twist if p.twist else TwistStamped, p.cmd_topic, 10)
        self.status = self.node.create_publisher(String, p.status_topic, 10)
        self.String = String
        self.node.create_subscription(Image, p.image_topic, self.on_image, qos_profile_sensor_data)
        self.pointgoal = self.nav.goal_range_m is not None
        if self.pointgoal:
            self.node.create_subscription(PoseStamped, p.goal_topic, self.on_goal, QoSProfile(depth=1))
            self.node.create_subscription(Odometry, p.odom_topic, self.on_odom, 10)
        self.node.create_service(Empty, "~/reset", self.on_reset)
        self.node.create_timer(min(p.watchdog_s / 3, 0.1), self.watchdog)
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.node.create_timer(1.0 / p.status_hz, self.publish_status, clock=wall)
        if self.pointgoal:
            self.node.create_timer(PENDING_S / 2, self.flush_pending, clock=wall)
        goal = self.nav.contract.get("goal") or {}
        self.radius_m = goal.get("stop_radius_m", goal.get("success_radius_m", 0.3))  # contracts before it: the edge
        self.decisions: deque[float] = deque(maxlen=200)
        self.frames = self.refused = 0
        self.last_usable = self.node.get_clock().now()
        self.last_stamp: tuple[int, int] | None = None
        self.last_command = (0.0, 0.0)
        self.safety_acting = False
        self.stale = False
        self.goal: tuple[float, float] | None = None
        self.odom: tuple[tuple[int, int], float, float, float] | None = None  # stamp, x, y, yaw
        self.pending = None  # a pointgoal frame waiting for its odometry: (message, wall time received)
        self.arrived = False

    # -- inputs ------------------------------------------------------------------------------------------------
    def on_image(self, msg) -> None:
        key = stamp_key(msg.header.stamp)
        if key == self.last_stamp and key != (0, 0):  # the same frame again (a lockstep re-send): the same command
            self.publish(self.last_command, msg.header.stamp)
            return
        if self.pointgoal and not self.odom_reached(key):
            self.pending = (msg, time.monotonic())
            return
        self.handle(msg)

    def on_goal(self, msg) -> None:
        self.goal = (float(msg.pose.position.x), float(msg.pose.position.y))
        self.arrived = False
        self.node.get_logger().info(f"goal ({self.goal[0]:.2f}, {self.goal[1]:.2f}) in frame '{msg.header.frame_id}'")

    def on_odom(self, msg) -> None:
        pose = msg.pose.pose
        self.odom = (stamp_key(msg.header.stamp), float(pose.position.x), float(pose.position.y), yaw_of(pose.orientation))
        if self.pending is not None and self.odom_reached(stamp_key(self.pending[0].header.stamp)):
            self.flush_pending(force=True)

    def on_reset(self, request, response):
        """A new run: recent frames, the last command and the goal are forgotten."""
        self.nav.reset()
        self.last_stamp, self.last_command, self.goal, self.odom, self.pending = None, (0.0, 0.0), None, None, None
        self.arrived = False
        self.last_usable = self.node.get_clock().now()
        return response

    def odom_reached(self, key: tuple[int, int]) -> bool:
        return self.goal is not None and self.odom is not None and self.odom[0] >= key

    def flush_pending(self, force: bool = False) -> None:
        if self.pending is not None and (force or time.monotonic() - self.pending[1] > PENDING_S):
            msg, self.pending = self.pending[0], None
            self.handle(msg)

    # -- the decision ------------------------------------------------------------------------------------------
    def handle(self, msg) -> None:
        """One frame: the Navigator's command, or zero for a frame it cannot use (one warning per 5 s)."""
        self.last_stamp = stamp_key(msg.header.stamp)
        self.frames += 1
        command = (0.0, 0.0)
        try:
            frame = depth_mm(msg)
            goal = self.robot_goal()
            seen = None if goal is None else math.hypot(*self.nav.goal_seen(goal, self.odom[1:]))  # on its map
            if seen is not None and seen <= self.radius_m:
                if not self.arrived:
                    self.node.get_logger().info(f"arrived: {seen:.2f} m from the goal")
                self.arrived = True
            else:
                started = time.perf_counter()
                fired = self.nav.safety.fired + self.nav.safety.guarded if self.nav.safety else 0
                command = self.nav.act(frame, goal, self.odom[1:] if self.nav.needs_pose else None)
                self.decisions.append((time.perf_counter() - started) * 1e3)
                self.safety_acting = bool(self.nav.safety) and self.nav.safety.fired + self.nav.safety.guarded > fired
            self.last_usable = self.node.get_clock().now()
            self.stale = False
        except FrameError as exc:
            self.refused += 1
            self.nav.command = np.zeros(2, np.float32)
            self.node.get_logger().warning(f"frame refused, commanding zero: {exc}", throttle_duration_sec=5.0)
        self.last_command = command
        self.publish(command, msg.header.stamp)

    def robot_goal(self) -> tuple[float, float] | None:
        """A pointgoal's goal in the robot frame from the newest odometry, or None for a roaming policy."""
        if not self.pointgoal:
            return None
        if self.goal is None or self.odom is None:
            raise FrameError(f"no goal yet on {self.params.goal_topic}" if self.goal is None
                             else f"no odometry yet on {self.params.odom_topic}")
        _, x, y, yaw = self.odom
        return goal_in_robot_frame(self.goal, x, y, yaw)

    # -- outputs -----------------------------------------------------------------------------------------------
    def publish(self, command: tuple[float, float], stamp=None) -> None:
        if self.params.twist:
            msg = self.Twist()
            twist = msg
        else:
            msg = self.TwistStamped()
            msg.header.stamp = stamp if stamp is not None else self.node.get_clock().now().to_msg()
            msg.header.frame_id = self.params.frame_id
            twist = msg.twist
        twist.linear.x, twist.angular.z = float(command[0]), float(command[1])
        self.cmd.publish(msg)

    def watchdog(self) -> None:
        """Zero velocity while no usable frame came for watchdog_s."""
        late = (self.node.get_clock().now() - self.last_usable).nanoseconds * 1e-9
        if late > self.params.watchdog_s:
            if not self.stale:
                self.node.get_logger().warning(f"no usable depth frame for {late:.2f} s: commanding zero")
            self.stale = True
            self.publish((0.0, 0.0))

    def status_report(self) -> dict:
        ms = np.array(self.decisions) if self.decisions else np.zeros(1)
        return {"frames": self.frames, "frames_refused": self.refused, "decision_ms_p50": round(float(np.median(ms)), 3),
                "decision_ms_p99": round(float(np.percentile(ms, 99)), 3), "safety_stop_acting": self.safety_acting,
                "watchdog_stopped": self.stale, "command": list(self.last_command),
                "goal": list(self.goal) if self.goal else None, "arrived": self.arrived}

    def publish_status(self) -> None:
        self.status.publish(self.String(data=json.dumps(self.status_report())))

    def stop(self) -> None:
        """Zero velocity before the node goes, waited for until the subscribers have it (at most 0.3 s)."""
        from rclpy.duration import Duration

        self.publish((0.0, 0.0))
        self.cmd.wait_for_all_acked(Duration(seconds=0.3))


def run(export: Path, params: DriveParams, ros_args: list[str], use_sim_time: bool) -> None:
    """Spin the node until Ctrl-C or SIGTERM (a KeyboardInterrupt here), then command zero and leave."""
    import rclpy

    with ros_session(ros_args):
        drive = DriveNode(export, params, use_sim_time=use_sim_time)
        drive.node.get_logger().info(f"driving with {export} from {drive.params.image_topic} to {drive.params.cmd_topic}")
        try:
            while rclpy.ok():
                rclpy.spin_once(drive.node, timeout_sec=0.1)
        finally:
            drive.stop()
            drive.node.destroy_node()
