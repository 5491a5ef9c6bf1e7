"""ROS 2 over real DDS (Fast DDS on loopback, a ROS_DOMAIN_ID of its own per test): `depthnav ros2 drive` and
`depthnav ros2 sim` as separate processes, and this test process as a third peer that publishes frames and listens
to commands. Skipped, with the reason, where the ROS 2 packages are not installed."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from itertools import count
from pathlib import Path

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy", reason="ROS 2 (rclpy) is not installed: pip install '.[ros2]'")
import rclpy.executors  # noqa: E402
from geometry_msgs.msg import TwistStamped  # noqa: E402
from rclpy.qos import qos_profile_sensor_data  # noqa: E402
from sensor_msgs.msg import Image  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from std_srvs.srv import Empty  # noqa: E402

from depthnav.ros2.images import image_msg  # noqa: E402

DOMAINS = count(100 + os.getpid() % 50 * 2)  # distinct per test, and apart from other runs on the machine


def ros_env(domain: int) -> dict[str, str]:
    return {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def depthnav(domain: int, *args: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "depthnav.cli", *args], env=ros_env(domain), text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> Path:
    """The shipped student, exported."""
    out = tmp_path_factory.mktemp("ros2") / "export"
    done = subprocess.run([sys.executable, "-m", "depthnav.cli", "export", "--out", str(out)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return out


class Peer:
    """This process on the test's domain: publishes depth images, hears commands and status."""

    def __init__(self, domain: int, image_topic: str = "/camera/depth/image_rect_raw", cmd_topic: str = "cmd_vel"):
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node("test_peer", context=self.context)
        self.images = self.node.create_publisher(Image, image_topic, qos_profile_sensor_data)
        self.commands: list[tuple[float, tuple[int, int], tuple[float, float]]] = []  # (time received, stamp, (v, w))
        self.status: list[dict] = []
        self.node.create_subscription(TwistStamped, cmd_topic, self._on_cmd, 10)
        self.node.create_subscription(String, "/depthnav_drive/status", lambda m: self.status.append(json.loads(m.data)), 10)
        self.reset_client = self.node.create_client(Empty, "/depthnav_drive/reset")
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.domain = domain

    def _on_cmd(self, msg) -> None:
        stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        self.commands.append((time.monotonic(), stamp, (msg.twist.linear.x, msg.twist.angular.z)))

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.01)

    def wait(self, done, timeout: float = 20.0) -> None:
        end = time.monotonic() + timeout
        while not done():
            assert time.monotonic() < end, "timed out waiting over DDS"
            self.executor.spin_once(timeout_sec=0.01)

    def wait_for_drive(self) -> None:
        self.wait(lambda: self.images.get_subscription_count() > 0 and self.reset_client.service_is_ready(), 30)

    def reset(self) -> None:
        future = self.reset_client.call_async(Empty.Request())
        self.wait(future.done)

    def command_for(self, msg: Image) -> tuple[float, float]:
        """Publish an image and return the command stamped with its time (re-sent if the first was lost: sensor-data
        QoS is best effort, and a 0.9 MB 32FC1 frame's fragments are lost more often on a loaded machine)."""
        stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        for _ in range(40):
            self.images.publish(msg)
            end = time.monotonic() + 0.5
            while time.monotonic() < end:
                self.executor.spin_once(timeout_sec=0.01)
                hits = [c for _, s, c in self.commands if s == stamp]
                if hits:
                    return hits[-1]
        raise AssertionError(f"no command for the frame stamped {stamp}")

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


def stamp(sec: int):
    from builtin_interfaces.msg import Time

    return Time(sec=sec, nanosec=0)


def frames_of(export: Path) -> np.ndarray:
    return np.load(export / "frames.npz")["frames"]


def stop(proc: subprocess.Popen) -> tuple[int, str]:
    proc.send_signal(signal.SIGINT)
    try:
        _, stderr = proc.communicate(timeout=60)  # a loaded machine shuts the node down slowly
    except subprocess.TimeoutExpired:
        proc.kill()
        _, stderr = proc.communicate()
    return proc.returncode, stderr


@pytest.fixture
def drive(exported):
    """A drive node in wall time on a domain of its own, and this process as its peer."""
    domain = next(DOMAINS)
    proc = depthnav(domain, "ros2", "drive", "--export", str(exported), "--status-hz", "5")
    peer = Peer(domain)
    try:
        peer.wait_for_drive()
        yield proc, peer
    finally:
        peer.close()
        if proc.poll() is None:
            stop(proc)


def test_lockstep_sim_and_drive_give_evals_outcomes_and_steps(exported, tmp_path):
    """Two processes over DDS: the same per-episode outcomes and step counts as `depthnav eval` on the same seeds;
    the status topic's decision time fits the 100 ms control period."""
    domain = next(DOMAINS)
    driver = depthnav(domain, "ros2", "drive", "--export", str(exported), "--sim-time")
    peer = Peer(domain)
    try:
        sim = depthnav(domain, "ros2", "sim", "--world", "unseen", "--sim", "fast", "--episodes", "3", "--seed", "10003",
                       "--lockstep", "--json", str(tmp_path / "ros2.json"))
        while sim.poll() is None:
            peer.spin(0.2)
        out, errs = sim.communicate()
        assert sim.returncode == 0, errs
    finally:
        peer.close()
        code, drive_err = stop(driver)
    done = subprocess.run([sys.executable, "-m", "depthnav.cli", "eval", "--world", "unseen", "--sim", "fast",
                           "--episodes", "3", "--seed", "10003", "--json", str(tmp_path / "eval.json")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    over_ros = json.loads((tmp_path / "ros2.json").read_text())["per_episode"]
    direct = json.loads((tmp_path / "eval.json").read_text())["per_episode"]
    assert [(e["seed"], e["outcome"], e["steps"]) for e in over_ros] == [(e["seed"], e["outcome"], e["steps"]) for e in direct]
    assert sum(e["steps"] for e in direct) > 1000  # whole episodes, not a few frames
    assert peer.status and 0 < peer.status[-1]["decision_ms_p99"] < 100 and peer.status[-1]["frames_refused"] == 0
    assert code == 130 and "Traceback" not in drive_err


def test_the_watchdog_commands_zero_when_frames_stop(drive, exported):
    proc, peer = drive
    frame = frames_of(exported)[0]
    for i in range(1, 11):  # 1 s of frames at 10 Hz
        peer.command_for(image_msg(Image, frame, stamp(i), "camera"))
        peer.spin(0.1)
    assert peer.commands[-1][2][0] > 0  # driving
    last_frame = peer.commands[-1][0]
    peer.spin(1.0)
    zeros = [t for t, _, c in peer.commands if t > last_frame and c == (0.0, 0.0)]
    assert zeros and zeros[0] - last_frame < 0.3 + 0.2  # the 0.3 s timeout, its 0.1 s check, DDS


def test_padded_rows_and_32fc1_metres_give_the_plain_frames_command(drive, exported):
    proc, peer = drive
    frame = frames_of(exported)[3]
    plain = image_msg(Image, frame, stamp(1), "camera")
    padded = image_msg(Image, frame, stamp(2), "camera")
    padded.step = frame.shape[1] * 2 + 6
    padded.data = np.pad(frame.astype("<u2").view(np.uint8).reshape(frame.shape[0], -1), ((0, 0), (0, 6))).tobytes()
    metres = image_msg(Image, frame, stamp(3), "camera")
    metres.encoding, metres.step = "32FC1", frame.shape[1] * 4
    metres.data = (frame.astype(np.float32) / 1000).astype("<f4").tobytes()
    big = image_msg(Image, frame, stamp(4), "camera")
    big.is_bigendian, big.data = 1, frame.astype(">u2").tobytes()
    commands = []
    for msg in (plain, padded, metres, big):
        peer.reset()  # each as the first frame of a run
        commands.append(peer.command_for(msg))
    assert commands[0] != (0.0, 0.0) and commands == [commands[0]] * 4


def test_a_wrong_encoding_gives_zero_and_one_warning_and_the_node_keeps_driving(drive, exported):
    proc, peer = drive
    frame = frames_of(exported)[0]
    for i in range(1, 4):
        bad = image_msg(Image, frame, stamp(i), "camera")
        bad.encoding = "rgb8"
        assert peer.command_for(bad) == (0.0, 0.0)
    assert peer.command_for(image_msg(Image, frame, stamp(10), "camera"))[0] > 0
    peer.spin(0.5)
    assert peer.status[-1]["frames_refused"] == 3
    code, stderr = stop(proc)
    assert stderr.count("frame refused") == 1 and "encoding 'rgb8'" in stderr  # throttled: one warning in 5 s
    assert code == 130


def test_ctrl_c_and_sigterm_send_zero(drive, exported):
    proc, peer = drive
    frame = frames_of(exported)[0]
    peer.command_for(image_msg(Image, frame, stamp(1), "camera"))
    assert peer.commands[-1][2][0] > 0
    proc.send_signal(signal.SIGTERM)
    peer.wait(lambda: peer.commands[-1][2] == (0.0, 0.0), 10)
    proc.wait(timeout=30)  # DDS's shutdown once took over 10 s in a full suite (passes alone in ~1 s)
    assert proc.returncode == 143 and "Traceback" not in proc.stderr.read()


def test_record_a_topic_and_replay_the_bag_through_the_export(drive, exported, tmp_path):
    """`depthnav ros2 record` writes a rosbag2 of what the topic carried; `eval --replay BAG` gives the Navigator's
    actions on those frames (the same as from the frames themselves)."""
    from depthnav.runtime.deploy import replay

    _, peer = drive
    from depthnav.ros2.bag import read_frames

    frames = frames_of(exported)
    recorder = subprocess.Popen([sys.executable, "-m", "depthnav.cli", "ros2", "record", "--out", str(tmp_path / "bag"),
                                 "--frames", "6", "--timeout", "20"], env=ros_env(peer.domain), text=True,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    peer.wait(lambda: peer.images.get_subscription_count() > 1, 30)  # the drive node and the recorder
    sent = 0
    while recorder.poll() is None and sent < 200:  # until the recorder has its 6 (the first may precede discovery)
        peer.images.publish(image_msg(Image, frames[sent % len(frames)], stamp(sent + 1), "camera"))
        sent += 1
        peer.spin(0.1)
    out, errs = recorder.communicate(timeout=60)
    assert recorder.returncode == 0 and "recorded 6 frames" in out, errs
    recorded, _ = read_frames(tmp_path / "bag")
    # each frame as published, bit for bit, in publishing order (sensor-data QoS is best effort: a loaded machine
    # may drop one between two recorded ones, so the recorded are not always consecutive)
    index = [next((i for i in range(len(frames)) if np.array_equal(frames[i], r)), None) for r in recorded]
    assert len(recorded) == 6 and None not in index, index
    assert all(0 < (b - a) % len(frames) <= 2 for a, b in zip(index, index[1:])), index
    result = subprocess.run([sys.executable, "-m", "depthnav.cli", "eval", "--replay", str(tmp_path / "bag"), "--export",
                             str(exported), "--json", str(tmp_path / "replay.json")], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    from_bag = np.array(json.loads((tmp_path / "replay.json").read_text())["actions"])
    direct, _ = replay(exported, recorded, None, None, "frames")
    np.testing.assert_array_equal(from_bag, direct)


def test_without_a_driver_the_lockstep_sim_stops_with_one_line(tmp_path):
    result = subprocess.run([sys.executable, "-m", "depthnav.cli", "ros2", "sim", "--sim", "fast", "--lockstep",
                             "--command-timeout", "1"], env=ros_env(next(DOMAINS)), capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 1 and "Traceback" not in result.stderr
    assert "is a driver (`depthnav ros2 drive`) running" in result.stderr.strip().splitlines()[-1]


def test_ros_arguments_go_after_ros_args(exported):
    result = subprocess.run([sys.executable, "-m", "depthnav.cli", "ros2", "drive", "--export", str(exported), "--bogus"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "unknown argument '--bogus'" in result.stderr
    result = subprocess.run([sys.executable, "-m", "depthnav.cli", "ros2", "drive", "--export", str(exported / "nope")],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "no export contract" in result.stderr


def test_the_drive_node_loads_neither_torch_nor_pybullet():
    """What runs on the robot: the CLI and the drive node import the runtime only."""
    code = ("import sys; import depthnav.cli, depthnav.ros2.drive; "
            "bad = [m for m in ('torch', 'pybullet', 'matplotlib') if m in sys.modules]; assert not bad, bad; print('clean')")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0 and "clean" in out.stdout, out.stderr


def test_a_pointgoal_export_drives_evals_episodes_from_goal_pose_and_odom(tmp_path):
    """A pointgoal policy with a trail and a goal map that aligns its pose (untrained weights: what matters is the
    plumbing) takes its goal from /goal_pose and its pose from /odom: over DDS in lockstep, the same outcomes, steps
    and SPL as eval. Rendered at the pixel centres, as the robot's frames are: the node's aligner places its points
    at the centres, where the env's places them where a direct render sampled them (sim/camera.sample_shift)."""
    import torch

    from depthnav.config.schema import ObservationConfig, RunConfig, StageConfig, TaskConfig
    from depthnav.rl import checkpoint as ckpt
    from depthnav.rl.policy import ActorCritic

    config = RunConfig(stages=(StageConfig(name="a", world="procedural:goal-validation", max_steps=1),),
                       task=TaskConfig(kind="pointgoal"),
                       observation=ObservationConfig(action_planes=True, trail_sectors=8, goal_map_lookahead_m=1.5,
                                                     goal_map_sectors=8, goal_map_align=True))
    torch.manual_seed(3)
    ckpt.save(tmp_path / "p.pt", ckpt.policy_payload(ActorCritic(config.network, (1 + 2 + 3 + 8 + 8, 27, 64), 0.22, 0.5),
                                                     config))
    done = subprocess.run([sys.executable, "-m", "depthnav.cli", "export", "--checkpoint", str(tmp_path / "p.pt"),
                           "--out", str(tmp_path / "export"), "--no-int8"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    episodes = ["--world", "procedural:goal-validation", "--sim", "fast", "--episodes", "2", "--seed", "4",
                "--time-limit", "25", "--checkpoint", str(tmp_path / "p.pt"), "--set", "camera.pixel_centres=true"]
    domain = next(DOMAINS)
    driver = depthnav(domain, "ros2", "drive", "--export", str(tmp_path / "export"), "--sim-time")
    try:
        sim = subprocess.run([sys.executable, "-m", "depthnav.cli", "ros2", "sim", *episodes, "--lockstep", "--json",
                              str(tmp_path / "ros2.json")], env=ros_env(domain), capture_output=True, text=True, timeout=300)
        assert sim.returncode == 0, sim.stderr
    finally:
        stop(driver)
    done = subprocess.run([sys.executable, "-m", "depthnav.cli", "eval", *episodes, "--json", str(tmp_path / "eval.json")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    keys = ("seed", "outcome", "steps", "spl", "goal")
    over_ros = [tuple(e[k] for k in keys) for e in json.loads((tmp_path / "ros2.json").read_text())["per_episode"]]
    assert over_ros == [tuple(e[k] for k in keys) for e in json.loads((tmp_path / "eval.json").read_text())["per_episode"]]
    assert all(e[1] != "timeout" or e[2] == 250 for e in over_ros) and sum(e[2] for e in over_ros) > 20


def test_without_lockstep_the_world_steps_at_the_control_rate_of_wall_time(exported, tmp_path):
    """10 Hz of wall clock with the newest command, as on a robot: a 3 s episode takes about 3 s and ends on time;
    with camera.render=native the frames are the D455's 640x360."""
    domain = next(DOMAINS)
    driver = depthnav(domain, "ros2", "drive", "--export", str(exported))
    peer = Peer(domain)
    shapes = set()
    peer.node.create_subscription(Image, "/camera/depth/image_rect_raw", lambda m: shapes.add((m.width, m.height)),
                                  qos_profile_sensor_data)
    try:
        started = time.monotonic()
        sim = depthnav(domain, "ros2", "sim", "--sim", "fast", "--episodes", "1", "--time-limit", "3",
                       "--set", "camera.render=native", "--json", str(tmp_path / "r.json"))
        while sim.poll() is None:
            peer.spin(0.1)
        took = time.monotonic() - started
        _, errs = sim.communicate()
    finally:
        peer.close()
        stop(driver)
    assert sim.returncode == 0, errs
    assert shapes == {(640, 360)}
    episode = json.loads((tmp_path / "r.json").read_text())["per_episode"][0]
    assert episode["outcome"] == "timeout" and episode["steps"] == 30 and episode["path_length_m"] > 0  # it drove
    assert 0 < json.loads((tmp_path / "r.json").read_text())["decision_ms_p50"] < 100  # frame out, command back
    assert took > 3.0


def test_topics_are_ros_parameters_too(exported):
    """`--ros-args -p` overrides an option's default, as for any ROS node."""
    domain = next(DOMAINS)
    proc = depthnav(domain, "ros2", "drive", "--export", str(exported), "--ros-args", "-p", "image_topic:=/robot/depth",
                    "-p", "cmd_topic:=/robot/cmd_vel")
    peer = Peer(domain, "/robot/depth", "/robot/cmd_vel")
    try:
        peer.wait_for_drive()
        assert peer.command_for(image_msg(Image, frames_of(exported)[0], stamp(1), "camera"))[0] > 0
    finally:
        peer.close()
        stop(proc)
