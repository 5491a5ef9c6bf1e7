"""`depthnav ros2 sim`: depthnav's simulator as a ROS 2 node, so any ROS 2 stack can drive in its worlds.

Per control step it publishes /clock (sim time), /odom (nav_msgs/Odometry, odom -> base_link: the drifting odometry
of a pointgoal episode, else the true pose), the raw simulated D455 frame (sensor_msgs/Image 16UC1 millimetres, with
camera_info) and, for a pointgoal episode, its goal on /goal_pose; it executes the command from cmd_vel. The
episodes are eval's own (envs/episodes.run_episode with this bridge as the controller): the same seeds, worlds,
spawns, outcomes and report as `depthnav eval`. Each episode's outcome goes out on ~/episode (JSON).

Lockstep: a frame goes out and the world steps only when that frame's command came back (a TwistStamped with the
frame's stamp; with plain Twist the first one after the frame), so a run is deterministic and as fast as the two
nodes are; a frame is sent again each RESEND_S without an answer (sensor-data QoS may drop one). Before each
episode the bridge calls the driver's reset service (std_srvs/Empty), if it has one. Without lockstep the world
steps at the control rate of wall time, with the newest command, as a robot does.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..envs.env import DepthNavEnv
from ..envs.episodes import EpisodeResult, run_episode
from ..envs.spec import EnvSpec
from ..errors import Stalled
from .images import camera_info_msg, declared, image_msg, set_yaw, stamp_key
from .session import ros_session

RESEND_S = 0.5


@dataclass
class SimParams:
    image_topic: str = "/camera/depth/image_rect_raw"
    info_topic: str = "/camera/depth/camera_info"
    cmd_topic: str = "cmd_vel"
    odom_topic: str = "/odom"
    goal_topic: str = "/goal_pose"
    twist: bool = False
    reset_service: str = "/depthnav_drive/reset"  # "" for a driver without one
    command_timeout_s: float = 10.0  # lockstep: no command for a frame this long (wall) stops the run


class Bridge:
    """The node and the controller run_episode drives: act() publishes the step's frame and returns the command."""

    name = "ros2"

    def __init__(self, params: SimParams, lockstep: bool, control_hz: float, camera: dict):
        import rclpy.node
        from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import DurabilityPolicy, QoSProfile, qos_profile_sensor_data
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import CameraInfo, Image
        from std_msgs.msg import String
        from std_srvs.srv import Empty

        self.lockstep, self.camera = lockstep, camera
        self.dt_ns = int(round(1e9 / control_hz))
        self.node = rclpy.node.Node("depthnav_sim")
        self.params = params = declared(self.node, params)
        self.msgs = {"Image": Image, "CameraInfo": CameraInfo, "Odometry": Odometry, "Clock": Clock,
                     "PoseStamped": PoseStamped, "String": String, "Empty": Empty}
        self.image = self.node.create_publisher(Image, params.image_topic, qos_profile_sensor_data)
        self.info = self.node.create_publisher(CameraInfo, params.info_topic, qos_profile_sensor_data)
        self.odom = self.node.create_publisher(Odometry, params.odom_topic, 10)
        self.clock = self.node.create_publisher(Clock, "/clock", 10)
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        self.goal = self.node.create_publisher(PoseStamped, params.goal_topic, latched)
        self.episode = self.node.create_publisher(String, "~/episode", 100)
        self.node.create_subscription(Twist if params.twist else TwistStamped, params.cmd_topic, self.on_command, 10)
        self.reset_client = self.node.create_client(Empty, params.reset_service) if params.reset_service else None
        self.sim_ns = 0
        self.commands: list[tuple[tuple[int, int] | None, tuple[float, float]]] = []
        self.latest = (0.0, 0.0)
        self.next_tick = time.monotonic()
        self.round_trip_ms: list[float] = []  # frame out to its command back (plain Twist: lockstep only)
        self.sent: tuple[tuple[int, int] | None, float] = (None, 0.0)  # the newest frame's stamp and send time

    def on_command(self, msg) -> None:
        twist = msg if self.params.twist else msg.twist
        self.latest = (float(twist.linear.x), float(twist.angular.z))
        if not self.lockstep and not self.params.twist and stamp_key(msg.header.stamp) == self.sent[0]:
            self.round_trip_ms.append((time.perf_counter() - self.sent[1]) * 1e3)  # the newest frame's answer
            self.sent = (None, 0.0)
        if self.lockstep:  # kept until the frame's own command is found (wall time only needs the newest)
            self.commands.append((None if self.params.twist else stamp_key(msg.header.stamp), self.latest))

    def spin_until(self, done: Callable[[], bool], timeout_s: float, waiting_for: str) -> None:
        import rclpy

        deadline = time.monotonic() + timeout_s
        while not done():
            if time.monotonic() > deadline:
                raise Stalled(f"no {waiting_for} within {timeout_s:g} s: is a driver (`depthnav ros2 drive`) running "
                              f"on {self.params.image_topic} -> {self.params.cmd_topic}?")
            rclpy.spin_once(self.node, timeout_sec=0.01)

    def wait_for_driver(self) -> None:
        """Lockstep: the driver's subscription, publisher and reset service matched before the first frame."""
        t = self.params.command_timeout_s
        self.spin_until(lambda: self.image.get_subscription_count() > 0, t, f"subscriber on {self.params.image_topic}")
        self.spin_until(lambda: self.node.count_publishers(self.params.cmd_topic) > 0, t,
                        f"publisher on {self.params.cmd_topic}")
        drivers = self.node.count_publishers(self.params.cmd_topic)
        if drivers > 1:  # two drivers answer every frame: the first command wins, whichever it is
            self.node.get_logger().warning(f"{drivers} publishers on {self.params.cmd_topic}: lockstep expects one driver")
        if self.reset_client and not self.reset_client.wait_for_service(timeout_sec=t):
            raise Stalled(f"no reset service {self.params.reset_service} within {t:g} s (--reset-service '' for a "
                          "driver without one)")

    # -- the controller run_episode drives ----------------------------------------------------------------------
    def reset(self, env: DepthNavEnv) -> None:
        if self.reset_client and self.reset_client.service_is_ready():
            future = self.reset_client.call_async(self.msgs["Empty"].Request())
            self.spin_until(future.done, self.params.command_timeout_s, f"answer from {self.params.reset_service}")
        self.commands.clear()
        self.latest = (0.0, 0.0)
        if env.pointgoal:
            msg = self.msgs["PoseStamped"]()
            msg.header.stamp, msg.header.frame_id = self.stamp(), "odom"
            msg.pose.position.x, msg.pose.position.y = float(env.goal[0]), float(env.goal[1])
            msg.pose.orientation.w = 1.0
            self.goal.publish(msg)
        self.next_tick = time.monotonic()

    def act(self, obs: np.ndarray, env: DepthNavEnv) -> np.ndarray:
        stamp, sent = self.stamp(), time.perf_counter()
        self.sent = (stamp_key(stamp), sent)
        self.publish_step(env, stamp)
        if self.lockstep:
            command = self.wait_command(env, stamp)
            self.round_trip_ms.append((time.perf_counter() - sent) * 1e3)
        else:
            self.next_tick += self.dt_ns * 1e-9
            import rclpy

            while (left := self.next_tick - time.monotonic()) > 0:
                rclpy.spin_once(self.node, timeout_sec=left)
            command = self.latest
        self.sim_ns += self.dt_ns
        return np.array(command, np.float32)

    def stamp(self):
        from builtin_interfaces.msg import Time

        return Time(sec=self.sim_ns // 1_000_000_000, nanosec=self.sim_ns % 1_000_000_000)

    def publish_step(self, env: DepthNavEnv, stamp) -> None:
        clock = self.msgs["Clock"]()
        clock.clock = stamp
        self.clock.publish(clock)
        pose = env.odometry.pose if env.pointgoal else env.robot.pose
        odom = self.msgs["Odometry"]()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, "odom", "base_link"
        odom.pose.pose.position.x, odom.pose.pose.position.y = float(pose.x), float(pose.y)
        set_yaw(odom.pose.pose.orientation, float(pose.yaw))
        odom.twist.twist.linear.x, odom.twist.twist.angular.z = (float(a) for a in env.last_action)
        self.odom.publish(odom)
        self.send_frame(env, stamp)

    def send_frame(self, env: DepthNavEnv, stamp) -> None:
        frame = np.round(env.last_depth * 1000).clip(0, 65535).astype(np.uint16)  # the D455's millimetres
        c = self.camera
        self.info.publish(camera_info_msg(self.msgs["CameraInfo"], frame.shape[1], frame.shape[0], c["hfov_deg"],
                                          c["vfov_deg"], stamp, "camera_depth_optical_frame"))
        self.image.publish(image_msg(self.msgs["Image"], frame, stamp, "camera_depth_optical_frame"))

    def wait_command(self, env: DepthNavEnv, stamp):
        """The command for the frame of `stamp` (TwistStamped), or the first command after it (Twist)."""
        import rclpy

        key = stamp_key(stamp)
        seen = len(self.commands)
        deadline = time.monotonic() + self.params.command_timeout_s
        resend = time.monotonic() + RESEND_S
        while True:
            for k, command in self.commands[seen:]:
                if self.params.twist or k == key:
                    self.commands.clear()
                    return command
            if time.monotonic() > deadline:
                raise Stalled(f"no command on {self.params.cmd_topic} for the frame at sim time {self.sim_ns / 1e9:.1f} s "
                              f"within {self.params.command_timeout_s:g} s: is a driver (`depthnav ros2 drive`) running?")
            if not self.params.twist and time.monotonic() > resend:  # a frame lost on the way
                self.send_frame(env, stamp)
                resend = time.monotonic() + RESEND_S
            rclpy.spin_once(self.node, timeout_sec=0.005)



def run(spec: EnvSpec, seeds: list[int], params: SimParams, lockstep: bool, ros_args: list[str],
        on_episode: Callable[[EpisodeResult], None] | None = None) -> tuple[list[EpisodeResult], list[float]]:
    """Drive eval's episodes of `seeds` through ROS 2 (each result to on_episode as it ends); the results and, in
    lockstep, every step's round trip (ms from the frame out to its command back)."""
    from ..envs.episodes import results_json
    from ..sim.camera import contract_camera

    with ros_session(ros_args):
        env = spec.make()
        try:
            bridge = Bridge(params, lockstep, spec.task.control_hz, contract_camera(spec.camera))
            if lockstep:
                bridge.wait_for_driver()
            results = []
            for seed in seeds:
                result = run_episode(env, bridge, seed)
                bridge.episode.publish(bridge.msgs["String"](data=json.dumps(results_json([result])[0])))
                results.append(result)
                if on_episode:
                    on_episode(result)
            return results, bridge.round_trip_ms
        finally:
            env.close()
